//! `cargo xtask`: project chores.
//!
//! - `cargo xtask ci` runs exactly the checks `.ci/run` runs, in the same order (a test below keeps
//!   the two lists identical), among them `deploy/slurm/ci-test.sh`, the SLURM scripts on a real
//!   single-node cluster.
//! - `cargo xtask validate` regenerates the validation report `docs/validation.md`, its figures
//!   and `docs/validation/results.json`; `--check` recomputes the deterministic numbers and fails
//!   on drift from the committed ones (run by `.ci/run`).
//! - The tidy checks (`tidy.rs`, run by `cargo test --workspace`) hold the crate graph to
//!   docs/ARCHITECTURE.md and the code to rooms of a readable size.
//! - `cargo xtask bench` runs the criterion benches with short warm-up and measurement times and
//!   prints name, median and change against the baseline; `cargo xtask bench --jsbsim` times
//!   `soar run` beside JSBSim's c172x instead (`jsbsim.rs`); `cargo xtask bench --against REV`
//!   alternates the benches with those of another revision, bench by bench (`against.rs`);
//!   `cargo xtask bench --yapss` times `soar optimize` beside yapss's dynamic-soaring example on
//!   Zhao's loop (`yapss.rs`).
//! - `cargo xtask optimize-matrix` runs `soar optimize` on every shipped scenario × objective ×
//!   turn under a watchdog and records how each ended (`optimize_matrix.rs`).

mod against;
mod bench;
mod jsbsim;
mod optimize_matrix;
mod plot;
#[cfg(test)]
mod tidy;
mod validate;
mod yapss;

use std::process::Command;

use anyhow::{Context, Result, bail};

/// The CI checks, in order. `.ci/run` runs the same command lines word for word.
const CI_COMMANDS: &[&[&str]] = &[
    &["cargo", "fmt", "--all", "--", "--check"],
    &[
        "cargo",
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ],
    &["cargo", "test", "--workspace"],
    // The shipped SLURM scripts on a single-node cluster it starts and stops (installs Debian's
    // slurm-wlm and munge when missing; root). Not a cargo test: those pass without services.
    &["bash", "deploy/slurm/ci-test.sh"],
    // This task's own binary as `cargo test` built it (for tests/cli.rs), in the tests' feature
    // set: `cargo xtask` would compile xtask's dependencies again in their own. `$target_dir` is
    // cargo's target folder.
    &["$target_dir/debug/xtask", "validate", "--check"],
    // The Python package in a fresh virtual environment and its pytest suite (python/ci.sh).
    &["bash", "python/ci.sh"],
];

const HELP: &str = "cargo xtask <task>

tasks:
  ci                          run the checks of .ci/run
  validate [--no-performance] regenerate docs/validation.md, docs/validation/*.png and
                              docs/validation/results.json (representative timings:
                              cargo run --release -p xtask -- validate)
  validate --check            recompute the deterministic numbers of the report and fail if any
                              drifted from the committed results.json beyond its tolerance
  bench [--warm-up S] [--measurement S] [--save-baseline NAME | --baseline NAME]
        [-p PACKAGE]... [FILTER]
                              run the criterion benches (default 1 s warm-up, 2 s measurement)
                              and print name, median and change against the previous run or
                              the named baseline
  bench --against REV [--rounds N] [--warm-up S] [--measurement S] [-p PACKAGE]... [FILTER]
                              the same benches of the working tree and of revision REV
                              (exported and built under target/bench-against), alternating
                              bench by bench for N rounds (default 7); prints each side's
                              median and the median of the rounds' time ratios
  bench --jsbsim              time `soar run` of the thesis scenario beside JSBSim's c172x under
                              its autopilot (pip-installed into target/jsbsim-venv), median of
                              11 each, whole process and loop only; writes
                              target/jsbsim-bench/results.json for the report's section 7
  bench --yapss [--rounds N]  time the `soar optimize` process on Zhao's loop beside yapss's own
                              dynamic_soaring example (LGL 50 × 6, IPOPT; pip-installed into
                              target/yapss-venv), alternating for N rounds (default 7); writes
                              target/bench-yapss/results.json for the report's section 7
  optimize-matrix [--time-limit S] [--jobs N] [--filter SUBSTRING]...
                              the release `soar optimize` on every scenarios/*.ron (or those
                              whose name contains a SUBSTRING) × min-wind, progress:upwind,
                              energy × weave, loop under a 90-s watchdog, N cases at a time
                              (default 1); prints each case's exit code, wall time and result
                              and writes target/optimize-matrix/results.json for the report's
                              section 7";

fn main() -> std::process::ExitCode {
    // The error chain in one message, without a backtrace even when RUST_BACKTRACE is set.
    match run_task() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run_task() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("ci") => run_ci(),
        Some("validate") => validate::run(
            &workspace_root(),
            validate::ValidateArgs::parse(&args[1..])?,
        ),
        Some("bench") => bench::run(&workspace_root(), &bench::BenchArgs::parse(&args[1..])?),
        Some("optimize-matrix") => optimize_matrix::run(
            &workspace_root(),
            &optimize_matrix::MatrixArgs::parse(&args[1..])?,
        ),
        Some("help" | "--help" | "-h") | None => {
            println!("{HELP}");
            Ok(())
        }
        Some(other) => bail!("unknown task `{other}`\n\n{HELP}"),
    }
}

fn run_ci() -> Result<()> {
    let root = workspace_root();
    let target_dir = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root.join("target"), std::path::PathBuf::from);
    for command in CI_COMMANDS {
        println!("+ {}", command.join(" "));
        let program = match command[0].strip_prefix("$target_dir/") {
            Some(relative) => target_dir.join(relative),
            None => std::path::PathBuf::from(command[0]),
        };
        let status = Command::new(program)
            .args(&command[1..])
            .current_dir(&root)
            .status()
            .with_context(|| format!("could not start `{}`", command.join(" ")))?;
        if !status.success() {
            bail!("`{}` failed ({status})", command.join(" "));
        }
    }
    Ok(())
}

fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The help states the JSBSim bench's run count as the bench uses it.
    #[test]
    fn help_states_the_jsbsim_run_count() {
        let flat = HELP.split_whitespace().collect::<Vec<_>>().join(" ");
        let stated = format!("median of {} each", jsbsim::RUNS);
        assert!(flat.contains(&stated), "help lacks `{stated}`: {flat}");
    }

    /// The help states the default rounds of `--against` as the bench uses them.
    #[test]
    fn help_states_the_default_rounds() {
        let flat = HELP.split_whitespace().collect::<Vec<_>>().join(" ");
        let stated = format!("for N rounds (default {})", bench::DEFAULT_ROUNDS);
        assert!(flat.contains(&stated), "help lacks `{stated}`: {flat}");
    }

    /// The help states the optimize matrix as the task runs it: its objectives, turns and
    /// watchdog.
    #[test]
    fn help_states_the_optimize_matrix() {
        let flat = HELP.split_whitespace().collect::<Vec<_>>().join(" ");
        let stated = format!(
            "{} × {} under a {:.0}-s watchdog",
            optimize_matrix::OBJECTIVES.join(", "),
            optimize_matrix::TURNS.join(", "),
            optimize_matrix::WATCHDOG_S
        );
        assert!(flat.contains(&stated), "help lacks `{stated}`: {flat}");
    }

    /// `.ci/run` and `cargo xtask ci` must not drift apart.
    #[test]
    fn ci_script_runs_the_same_commands() {
        let script = std::fs::read_to_string(workspace_root().join(".ci/run")).unwrap();
        let script_commands: Vec<String> = script
            .lines()
            .map(str::trim)
            .filter(|line| {
                ["cargo ", "bash ", "\"$target_dir/"]
                    .iter()
                    .any(|start| line.starts_with(start))
            })
            .map(|line| line.replace('"', ""))
            .collect();
        let expected: Vec<String> = CI_COMMANDS.iter().map(|c| c.join(" ")).collect();
        assert_eq!(script_commands, expected);
    }
}
