#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![warn(clippy::print_stdout, clippy::print_stderr)]

pub mod acmi;
pub mod avl;
pub mod flightgear;
pub mod geometry;
pub mod realtime;

use std::path::{Path, PathBuf};

use soar_scenario::output::write_atomic;
use soar_scenario::{LoadedScenario, RunResult, ScenarioError, write_outputs};

/// Outputs asked for besides the scenario's own `output` settings (the CLI's `--acmi`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ExtraOutputs {
    /// Write `trajectory.acmi` even when the scenario does not ask for it.
    pub acmi: bool,
}

/// Writes everything a run of `loaded` produces into `dir`: soar-scenario's `summary.json` and
/// `trajectory.csv` ([`write_outputs`]), and `trajectory.acmi` (a Tacview recording about the
/// scenario's `origin`, [`acmi`]) when the scenario's `output.acmi` or `extra.acmi` asks for it.
/// Returns the files written.
///
/// # Errors
/// [`ScenarioError::Output`] naming the file that could not be written.
pub fn write_run_outputs(
    loaded: &LoadedScenario,
    result: &RunResult,
    dir: &Path,
    extra: &ExtraOutputs,
) -> Result<Vec<PathBuf>, ScenarioError> {
    write_outputs(result, dir)?;
    let mut written = vec![dir.join("summary.json"), dir.join("trajectory.csv")];
    if loaded.scenario.output.acmi || extra.acmi {
        let metadata = acmi::AcmiMetadata::new(&result.summary.scenario, loaded.airframe.name());
        let text = acmi::trajectory_acmi(&result.trajectory, &loaded.scenario.origin, &metadata);
        let path = dir.join(acmi::ACMI_FILE_NAME);
        write_atomic(&path, text.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}
