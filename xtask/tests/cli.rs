//! The `xtask` binary's command line. Being an integration test, this also makes
//! `cargo test --workspace` build `target/debug/xtask` in the tests' feature set: `.ci/run` runs
//! the validation check with that binary instead of compiling xtask's dependencies again.

use std::process::Command;

fn xtask(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("the xtask binary starts")
}

#[test]
fn help_lists_every_task() {
    let output = xtask(&["help"]);
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).unwrap();
    for task in [
        "ci",
        "validate",
        "validate --check",
        "bench",
        "bench --against",
        "bench --jsbsim",
        "bench --yapss",
        "optimize-matrix",
    ] {
        assert!(
            text.contains(&format!("  {task} ")),
            "help lacks `{task}`:\n{text}"
        );
    }
}

#[test]
fn optimize_matrix_refuses_a_bad_option_before_building() {
    let output = xtask(&["optimize-matrix", "--jobs", "0"]);
    assert_eq!(output.status.code(), Some(1));
    let text = String::from_utf8(output.stderr).unwrap();
    assert!(text.contains("--jobs expects a whole number"), "{text}");
}

#[test]
fn an_unknown_task_fails_naming_it_with_the_help() {
    let output = xtask(&["valdiate"]);
    assert_eq!(output.status.code(), Some(1));
    let text = String::from_utf8(output.stderr).unwrap();
    assert!(text.contains("unknown task `valdiate`"), "{text}");
    assert!(text.contains("tasks:"), "{text}");
}
