#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![warn(clippy::print_stdout, clippy::print_stderr)]

pub mod analysis;
mod error;
pub mod observer;
pub mod optimal;
pub mod output;
pub mod overrides;
pub mod parse;
mod pipeline;
mod runner;
mod schedule;
pub mod schema;
pub mod summary;
mod validate;

use std::path::{Path, PathBuf};

pub use error::ScenarioError;
pub use pipeline::{
    ControllerFactory, MAX_STEPS_PER_CONTROLLER_PERIOD, MAX_STEPS_PER_RUN, MAX_TRAJECTORY_SAMPLES,
    Prepared, SixDofStart, prepare, prepare_with_controller, run,
};
pub use schema::Scenario;
pub use summary::{EndReason, RunSummary};

use crate::output::{TrajectorySample, write_atomic, write_atomic_with, write_trajectory_csv};
use crate::overrides::{Override, apply_overrides};

/// A scenario read from its file, with its airframe resolved and loaded.
#[derive(Debug, Clone)]
pub struct LoadedScenario {
    /// The scenario file.
    pub path: PathBuf,
    /// The scenario (overrides applied).
    pub scenario: Scenario,
    /// Where the airframe file was found.
    pub airframe_path: PathBuf,
    /// The airframe.
    pub airframe: soar_aero::AirframeFile,
}

/// Reads a scenario file, applies `--set` overrides to its text, parses and validates it, and
/// loads its airframe.
pub fn load_scenario(path: &Path, overrides: &[Override]) -> Result<LoadedScenario, ScenarioError> {
    let text = soar_aero::read_text_file(path).map_err(|source| ScenarioError::Read {
        path: path.to_owned(),
        source,
    })?;
    load_scenario_str(&text, path, overrides)
}

/// As [`load_scenario`], for text already read; `path` names it in errors and anchors the
/// airframe path.
pub fn load_scenario_str(
    text: &str,
    path: &Path,
    overrides: &[Override],
) -> Result<LoadedScenario, ScenarioError> {
    let spliced = apply_overrides(text, overrides).map_err(|source| ScenarioError::Override {
        path: path.to_owned(),
        source,
    })?;
    let scenario: Scenario = parse::parse_ron(&spliced, path)
        .map_err(|error| blame_override(text, path, overrides, error))?;
    validate::validate(&scenario, path)?;
    let airframe_path = resolve_airframe(path, &scenario.airframe)?;
    let airframe =
        soar_aero::load_airframe(&airframe_path).map_err(|source| ScenarioError::Airframe {
            path: path.to_owned(),
            source,
        })?;
    Ok(LoadedScenario {
        path: path.to_owned(),
        scenario,
        airframe_path,
        airframe,
    })
}

/// A parse error of the overridden text, named after the first `--set` that breaks a file which
/// parses without it (a misspelt override path is the user's `--set`, not a line of the file).
/// When the file fails on its own, or no single override is to blame, `error` is kept.
fn blame_override(
    text: &str,
    path: &Path,
    overrides: &[Override],
    error: ScenarioError,
) -> ScenarioError {
    let parses = |count: usize| {
        apply_overrides(text, &overrides[..count])
            .map_err(|_| None)
            .and_then(|t| {
                parse::parse_ron::<Scenario>(&t, path)
                    .map(|_| ())
                    .map_err(Some)
            })
    };
    if overrides.is_empty() || parses(0).is_err() {
        return error;
    }
    for count in 1..=overrides.len() {
        if let Err(Some(ScenarioError::Parse { field, message, .. })) = parses(count) {
            return ScenarioError::Set {
                path: path.to_owned(),
                argument: overrides[count - 1].to_string(),
                field,
                message,
            };
        }
    }
    error
}

/// Finds the airframe file: relative to the scenario's folder, else relative to the workspace
/// root (the nearest ancestor of the scenario, or of the current directory, holding
/// `aircraft-data/`). The error lists every place looked at as an absolute path, so a scenario
/// copied out of the workspace says where it looked.
fn resolve_airframe(scenario_path: &Path, airframe: &Path) -> Result<PathBuf, ScenarioError> {
    if airframe.is_absolute() {
        return if airframe.is_file() {
            Ok(airframe.to_owned())
        } else {
            Err(missing_airframe(
                scenario_path,
                airframe,
                &[airframe.to_owned()],
                "",
            ))
        };
    }
    let absolute = |p: &Path| {
        let p = if p.as_os_str().is_empty() {
            Path::new(".")
        } else {
            p
        };
        p.canonicalize()
            .or_else(|_| std::path::absolute(p))
            .unwrap_or_else(|_| p.to_owned())
    };
    let folder = absolute(scenario_path.parent().unwrap_or(Path::new(".")));
    let current = absolute(Path::new("."));
    let mut tried = vec![folder.join(airframe)];
    for start in [&folder, &current] {
        if let Some(root) = start.ancestors().find(|a| a.join("aircraft-data").is_dir()) {
            let candidate = root.join(airframe);
            if !tried.contains(&candidate) {
                tried.push(candidate);
            }
        }
    }
    let no_root = if tried.len() == 1 {
        format!(
            "; no folder above {} or {} holds aircraft-data/, so there is no workspace root to \
             look in: give the airframe's path relative to the scenario, or an absolute one",
            folder.display(),
            current.display()
        )
    } else {
        String::new()
    };
    match tried.iter().find(|candidate| candidate.is_file()) {
        Some(found) => Ok(found.clone()),
        None => Err(missing_airframe(scenario_path, airframe, &tried, &no_root)),
    }
}

fn missing_airframe(
    scenario_path: &Path,
    airframe: &Path,
    tried: &[PathBuf],
    note: &str,
) -> ScenarioError {
    let tried: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
    ScenarioError::invalid(
        scenario_path,
        "airframe",
        format!(
            "airframe file `{}` not found (looked for {}){note}",
            airframe.display(),
            tried.join(", ")
        ),
    )
}

/// What `soar check` found a file to be.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CheckedFile {
    /// A valid scenario, with its name.
    Scenario(String),
    /// A valid airframe, with its name.
    Airframe(String),
}

/// Validates a scenario file (and its airframe) or an airframe file without running anything.
/// The kind is told by the document's top-level struct name (`Scenario(` or `Airframe(`); a
/// document without one is read as a scenario.
pub fn check_file(path: &Path) -> Result<CheckedFile, ScenarioError> {
    let text = soar_aero::read_text_file(path).map_err(|source| ScenarioError::Read {
        path: path.to_owned(),
        source,
    })?;
    if first_identifier(&text) == Some("Airframe") {
        let airframe = soar_aero::AirframeFile::from_ron_str(&text, &path.display().to_string())
            .map_err(|source| ScenarioError::Airframe {
                path: path.to_owned(),
                source,
            })?;
        return Ok(CheckedFile::Airframe(airframe.name().to_owned()));
    }
    let loaded = load_scenario_str(&text, path, &[])?;
    pipeline::check(&loaded)?;
    Ok(CheckedFile::Scenario(loaded.scenario.name))
}

/// The first identifier of a RON document, skipping whitespace, comments and `#![enable(..)]`.
fn first_identifier(text: &str) -> Option<&str> {
    let mut rest = text;
    loop {
        rest = rest.trim_start();
        if let Some(after) = rest.strip_prefix("//") {
            rest = after.split_once('\n').map_or("", |(_, tail)| tail);
        } else if let Some(after) = rest.strip_prefix("/*") {
            rest = after.split_once("*/").map_or("", |(_, tail)| tail);
        } else if let Some(after) = rest.strip_prefix("#!") {
            rest = after.split_once(']').map_or("", |(_, tail)| tail);
        } else {
            break;
        }
    }
    let end = rest
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    (end > 0).then(|| &rest[..end])
}

/// Options of a run that are not part of the scenario.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Override the scenario's duration (s), e.g. to shorten a test.
    pub duration_s: Option<f64>,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The summary (`summary.json`).
    pub summary: RunSummary,
    /// The recorded time history (`trajectory.csv`).
    pub trajectory: Vec<TrajectorySample>,
}

/// Writes `summary.json` and `trajectory.csv` into `dir` (created if needed), each atomically.
pub fn write_outputs(result: &RunResult, dir: &Path) -> Result<(), ScenarioError> {
    std::fs::create_dir_all(dir).map_err(|source| output::OutputError {
        path: dir.to_owned(),
        source,
    })?;
    let json = serde_json::to_string_pretty(&result.summary).expect("summary is plain data");
    write_atomic(&dir.join("summary.json"), json.as_bytes())?;
    write_atomic_with(&dir.join("trajectory.csv"), |file| {
        write_trajectory_csv(file, &result.trajectory)
    })?;
    Ok(())
}
