//! One file per command: each takes its argument struct from [`crate::args`], calls the library
//! crates and turns their result into output and an exit code.
//!
//! Exit codes ([`EXIT_RUNTIME`], [`EXIT_CONFIG`]; `soar --help` and the README list them): 0 for a
//! completed run — including one that ended by a physical event such as ground contact or stall,
//! which is a result — 2 for a command line that clap refuses (an unknown option, a missing or
//! unparsable argument), 3 for a configuration error (the message names the file and field: a
//! scenario or airframe file, a `--set` override, a sweep range, a shard, an option's value),
//! 1 for a failure at run time (an output that could not be written, an incomplete merge, a
//! solver that did not converge). 3 is permanent — running the same command again fails the
//! same way — so a cluster can fail the task at once instead of retrying it (a Kubernetes
//! `podFailurePolicy` rule `onExitCodes: {operator: In, values: [2, 3]}` with `action:
//! FailIndex`, deploy/README.md).

pub(crate) mod check;
pub(crate) mod feasibility;
pub(crate) mod fly;
pub(crate) mod import;
pub(crate) mod merge;
pub(crate) mod min_wind;
pub(crate) mod optimize;
pub(crate) mod periodic;
pub(crate) mod plot;
pub(crate) mod profile;
pub(crate) mod run;
pub(crate) mod sweep;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use soar_scenario::ScenarioError;
use soar_scenario::observer::{LiveFrame, ObserverAction, RunObserver};

use crate::args::Command;

/// Exit code of a failure at run time: an output that could not be written, an incomplete
/// merge, a solver that did not converge. Retrying may succeed.
pub(crate) const EXIT_RUNTIME: u8 = 1;

/// Exit code of a configuration error: the scenario or airframe file, a `--set` override, a
/// sweep range, a shard or an option's value is wrong. Permanent: a retry fails the same way.
/// (2 is clap's, for a command line it cannot parse.)
pub(crate) const EXIT_CONFIG: u8 = 3;

/// The `--help` paragraph on exit codes.
pub(crate) const EXIT_CODES_HELP: &str = "\
Exit codes:
  0  completed (a run that ended by ground contact or stall is a result, not a failure)
  1  failure at run time: an output could not be written, a merge is incomplete, a solver did
     not converge (a retry may succeed)
  2  the command line cannot be parsed (clap: unknown option, missing or malformed argument)
  3  configuration error: a scenario or airframe file, a --set override, a sweep range, a shard
     or an option's value is wrong (permanent: a retry fails the same way)";

/// Runs one command.
pub(crate) fn dispatch(command: Command) -> ExitCode {
    match command {
        Command::Run(args) => run::command(&args),
        Command::Sweep(args) => sweep::command(&args),
        Command::Merge(args) => merge::command(&args),
        Command::Periodic(args) => periodic::command(&args),
        Command::MinWind(args) => min_wind::command(&args),
        Command::Optimize(args) => optimize::command(&args),
        Command::Profile(args) => profile::command(&args),
        Command::Feasibility(args) => feasibility::command(&args),
        Command::Plot(args) => plot::command(&args),
        Command::Import { command } => import::command(command),
        Command::Check(args) => check::command(&args),
        Command::Fly(args) => fly::command(&args),
    }
}

/// `out/<prefix><file stem>`, the default output folder of a command on `file`.
pub(crate) fn default_out(prefix: &str, file: &Path) -> PathBuf {
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".to_owned());
    PathBuf::from("out").join(format!("{prefix}{stem}"))
}

/// Checks an output folder before any work starts: `dir` (the value of `option`, or its default)
/// must be a folder or not exist yet, and the nearest part of it that exists must be a folder. An
/// input file given where a folder is expected is a configuration error naming the option,
/// printed here; [`EXIT_CONFIG`].
pub(crate) fn check_out_dir(option: &str, dir: &Path) -> Result<(), ExitCode> {
    let existing = dir
        .ancestors()
        .filter(|a| !a.as_os_str().is_empty())
        .find(|a| a.exists());
    match existing {
        Some(found) if !found.is_dir() => {
            let what = if found == dir {
                "is a file".to_owned()
            } else {
                format!("lies under {}, which is a file", found.display())
            };
            eprintln!(
                "soar: {option} {}: {what}; expected a folder to write the outputs into",
                dir.display()
            );
            Err(ExitCode::from(EXIT_CONFIG))
        }
        _ => Ok(()),
    }
}

/// Checks an output file before any work starts: `file` (the value of `option`) must not be a
/// folder, nor lie under a file; [`EXIT_CONFIG`] with a message naming the option.
pub(crate) fn check_out_file(option: &str, file: &Path) -> Result<(), ExitCode> {
    if file.is_dir() {
        eprintln!(
            "soar: {option} {}: is a folder; expected the file to write",
            file.display()
        );
        return Err(ExitCode::from(EXIT_CONFIG));
    }
    match file.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => check_out_dir(option, parent),
        _ => Ok(()),
    }
}

/// Prints an input error with its causes; [`EXIT_CONFIG`].
pub(crate) fn input_error(error: &ScenarioError) -> ExitCode {
    eprint!("{}", error_report(error));
    ExitCode::from(EXIT_CONFIG)
}

/// `soar: MESSAGE` and a `caused by:` line for each cause whose text is not already contained in
/// what was printed (a wrapping error often repeats its source's message in its own).
pub(crate) fn error_report(error: &dyn std::error::Error) -> String {
    let mut printed = error.to_string();
    let mut report = format!("soar: {printed}\n");
    let mut source = error.source();
    while let Some(cause) = source {
        let text = cause.to_string();
        if !printed.contains(&text) {
            report.push_str(&format!("  caused by: {text}\n"));
            printed.push('\n');
            printed.push_str(&text);
        }
        source = cause.source();
    }
    report
}

/// Prints an error; [`EXIT_CONFIG`] for the user's input, [`EXIT_RUNTIME`] for the environment's.
pub(crate) fn exit_for(error: &ScenarioError) -> ExitCode {
    if error.is_input_error() {
        input_error(error)
    } else {
        eprintln!("soar: {error}");
        ExitCode::from(EXIT_RUNTIME)
    }
}

/// Prints an output error; [`EXIT_RUNTIME`].
pub(crate) fn output_error(error: &impl std::fmt::Display) -> ExitCode {
    eprintln!("soar: {error}");
    ExitCode::from(EXIT_RUNTIME)
}

/// Writes `csv` to `out`, or to standard output when no file is given.
pub(crate) fn emit(csv: &str, out: Option<&Path>) -> ExitCode {
    match out {
        Some(path) => match soar_scenario::output::write_atomic(path, csv.as_bytes()) {
            Ok(()) => ExitCode::SUCCESS,
            Err(error) => output_error(&error),
        },
        None => {
            print!("{csv}");
            ExitCode::SUCCESS
        }
    }
}

/// Several observers as one: the runner takes a single `&mut dyn RunObserver`.
pub(crate) struct Observers<'a>(pub(crate) Vec<&'a mut dyn RunObserver>);

impl RunObserver for Observers<'_> {
    fn on_frame(&mut self, frame: &LiveFrame<'_>) -> ObserverAction {
        self.0.as_mut_slice().on_frame(frame)
    }

    fn on_end(&mut self, sim_time_s: f64) {
        self.0.as_mut_slice().on_end(sim_time_s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_folder_that_is_a_file_is_refused_before_the_work() {
        let dir = std::env::temp_dir().join(format!("soar-out-check-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("file.txt");
        std::fs::write(&file, "").unwrap();
        assert!(check_out_dir("--out", &dir).is_ok());
        assert!(check_out_dir("--out", &dir.join("new/deeper")).is_ok());
        assert!(check_out_dir("--out", &file).is_err());
        assert!(check_out_dir("--out", &file.join("below")).is_err());
        assert!(check_out_dir("--out", Path::new("relative-new-folder")).is_ok());
        assert!(check_out_file("--out", &dir.join("table.csv")).is_ok());
        assert!(check_out_file("--out", &dir).is_err());
        assert!(check_out_file("--out", &file.join("table.csv")).is_err());
        assert!(check_out_file("--out", Path::new("table.csv")).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_cause_already_printed_is_not_repeated() {
        // An airframe error wraps the aero error whose text it prints in full; before, the same
        // text came again on a `caused by:` line.
        let source = soar_aero::AirframeFile::from_ron_str("Airframe(", "a.ron").unwrap_err();
        let error = ScenarioError::Airframe {
            path: PathBuf::from("s.ron"),
            source,
        };
        let report = error_report(&error);
        assert!(
            report.starts_with("soar: s.ron: field `airframe`: a.ron"),
            "{report}"
        );
        assert!(!report.contains("caused by"), "{report}");
        let io = ScenarioError::Read {
            path: PathBuf::from("s.ron"),
            source: std::io::Error::other("disk on fire"),
        };
        assert_eq!(error_report(&io).matches("disk on fire").count(), 1);
    }
}
