//! The CLI as a user meets it: exit codes, messages, outputs.

use std::path::PathBuf;
use std::process::Output;

mod common;

use common::{soar, workspace_root};

fn scratch_dir(name: &str) -> PathBuf {
    common::scratch_dir("cli", name)
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

const BASE: &str = "thesis-albatross-uav-log-shear.ron";

fn base_text() -> String {
    std::fs::read_to_string(workspace_root().join("scenarios").join(BASE)).unwrap()
}

/// Writes `text` as a scenario next to the shipped ones' airframe lookup (the workspace root is
/// found from the current directory) and runs `soar check` on it.
fn check_text(name: &str, text: &str) -> Output {
    let dir = scratch_dir(&format!("malformed-{name}"));
    let path = dir.join(format!("{name}.ron"));
    std::fs::write(&path, text).unwrap();
    soar(&["check", path.to_str().unwrap()])
}

fn assert_input_error(output: &Output, expected: &[&str]) {
    let message = stderr(output);
    assert_eq!(
        output.status.code(),
        Some(3),
        "exit code, stderr: {message}"
    );
    assert!(!message.contains("panicked"), "panicked: {message}");
    for fragment in expected {
        assert!(
            message.contains(fragment),
            "expected `{fragment}` in: {message}"
        );
    }
}

#[test]
fn check_accepts_every_shipped_scenario_and_airframe() {
    let root = workspace_root();
    let mut files: Vec<String> = Vec::new();
    for folder in ["scenarios", "aircraft-data"] {
        for entry in std::fs::read_dir(root.join(folder)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "ron") {
                files.push(path.to_str().unwrap().to_owned());
            }
        }
    }
    assert!(
        files.len() >= 7,
        "expected the 4 scenarios and 3 airframes, found {files:?}"
    );
    let args: Vec<&str> = std::iter::once("check")
        .chain(files.iter().map(String::as_str))
        .collect();
    let output = soar(&args);
    assert!(output.status.success(), "{}", stderr(&output));
}

#[test]
fn truncated_file_is_an_input_error_with_position() {
    let text = base_text();
    let truncated = &text[..text.len() / 2];
    assert_input_error(&check_text("truncated", truncated), &["truncated.ron:"]);
}

#[test]
fn unknown_field_is_named() {
    let text = base_text().replacen("duration_s:", "durration_s: 1.0,\n    duration_s:", 1);
    assert_input_error(
        &check_text("unknown", &text),
        &["unknown.ron:", "durration_s"],
    );
}

#[test]
fn wrong_type_is_named() {
    let text = set_field(&base_text(), "duration_s", "\"long\"");
    assert_input_error(
        &check_text("wrongtype", &text),
        &["wrongtype.ron:", "duration_s"],
    );
}

#[test]
fn missing_airframe_is_named() {
    let text = base_text().replace("albatross-uav.ron", "no-such-airframe.ron");
    assert_input_error(
        &check_text("noairframe", &text),
        &["airframe", "no-such-airframe.ron"],
    );
}

#[test]
fn negative_duration_is_rejected() {
    let text = set_field(&base_text(), "duration_s", "-5.0");
    assert_input_error(&check_text("negative", &text), &["duration_s", "> 0"]);
}

#[test]
fn non_positive_step_is_rejected() {
    let dir = scratch_dir("dt");
    let output = soar(&[
        "run",
        &format!("scenarios/{BASE}"),
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "integrator=Rk4(dt_s: 0.0)",
    ]);
    assert_input_error(&output, &["integrator"]);
}

#[test]
fn nan_is_rejected() {
    let text = set_field(&base_text(), "duration_s", "NaN");
    assert_input_error(&check_text("nan", &text), &["duration_s"]);
}

#[test]
fn malformed_override_is_an_input_error() {
    // Malformed before any file is read: clap refuses it, with its usage code 2.
    let output = soar(&["run", &format!("scenarios/{BASE}"), "--set", "duration_s"]);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("PATH=VALUE"),
        "{}",
        stderr(&output)
    );
}

#[test]
fn run_writes_summary_and_trajectory() {
    let dir = scratch_dir("run");
    let output = soar(&[
        "run",
        &format!("scenarios/{BASE}"),
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "duration_s=20.0",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let printed = String::from_utf8_lossy(&output.stdout);
    assert!(printed.contains("real time"), "{printed}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "scenario",
        "model",
        "end_reason",
        "sim_time_s",
        "steps",
        "wall_time_s",
        "steps_per_second",
        "realtime_factor",
        "cycles",
        "sustained",
        "distance_travelled_m",
        "net_velocity_ned_mps",
        "net_upwind_mps",
        "net_crosswind_mps",
        "max_load_factor",
        "energy_air_initial_j",
        "energy_air_final_j",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks `{key}`");
    }
    assert!((summary["sim_time_s"].as_f64().unwrap() - 20.0).abs() < 1e-6);
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("t_s,north_m,east_m,altitude_m")
    );
    // 20 s at the default 0.1-s sampling: 201 rows (both ends included).
    assert_eq!(lines.count(), 201);
}

/// Replaces the value of a top-level `field: value,` line.
fn set_field(text: &str, field: &str, value: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with(&format!("{field}:")) {
            let indent = &line[..line.len() - trimmed.len()];
            out.push_str(&format!("{indent}{field}: {value},\n"));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

#[test]
fn a_misspelt_override_is_named_as_the_set_not_a_line_of_the_file() {
    // Before: `…ron:20:…: field `wind.reference`: data did not match any variant of untagged
    // enum ReferenceWindForm`.
    let output = soar(&[
        "profile",
        &format!("scenarios/{BASE}"),
        "--set",
        "wind.reference.sped_mps=8",
    ]);
    assert_input_error(
        &output,
        &["--set wind.reference.sped_mps=8", "sped_mps", "speed_mps"],
    );
    let message = stderr(&output);
    assert!(!message.contains("untagged"), "{message}");
    // The override is named where the file's line and column used to be.
    assert!(message.contains(&format!("{BASE}: --set")), "{message}");
    // A wrong type in an override is the override's too.
    let output = soar(&[
        "profile",
        &format!("scenarios/{BASE}"),
        "--set",
        "duration_s=\"long\"",
    ]);
    assert_input_error(&output, &["--set duration_s=\"long\"", "duration_s"]);
}

#[test]
fn a_copied_scenario_without_its_airframe_lists_the_absolute_folders_searched() {
    let dir = scratch_dir("copied").canonicalize().unwrap();
    std::fs::write(dir.join("copy.ron"), base_text()).unwrap();
    // Run from the copy's folder with a relative path: before, the message said only
    // `looked for ../aircraft-data/albatross-uav.ron`.
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_soar"))
        .args(["check", "copy.ron"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let expected = dir.join("../aircraft-data/albatross-uav.ron");
    assert_input_error(
        &output,
        &[
            "airframe",
            &expected.display().to_string(),
            "aircraft-data/",
        ],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
