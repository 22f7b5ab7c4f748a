//! # soar-validation
//!
//! The computations behind `docs/validation.md`: every claim of the seeds and every exact result
//! soar should reproduce, next to what soar computes, as tables of
//! quantity · source value · soar value · difference · verdict, with the data of a figure per
//! section. `cargo xtask validate` renders them (Markdown, PNG, `results.json`); `cargo xtask
//! validate --check` recomputes the deterministic rows and compares them with the committed
//! `results.json` within each row's drift tolerance.
//!
//! Sections:
//! 1. [`atmosphere`]: ISA 1976 against the published tables.
//! 2. [`eom`]: NASA/NESC check cases 2 and 4, with error histories.
//! 3. [`invariants`]: Galilean invariance, energy with drag off, the power identity, RK4 order.
//! 4. [`thesis`]: Joseph (2021) §4.1 and §3.3.
//! 5. [`talk`]: Barnes (2015): tilted circle, dynamic-soaring thrust, feasibility, snaking.
//! 6. [`optimal`]: `soar optimize` against Zhao (2004) and Sachs (2005), with closure errors.
//! 7. [`performance`]: criterion medians, real-time factors, cost against duration and jobs.
//! 8. [`vlm`]: soar's vortex-lattice method against AVL (simplewing1) and the thesis' SURFACES
//!    derivatives (Appendix B).
//!
//! Sections 1–6 and 8 are deterministic (the same numbers on every run on one platform);
//! section 7 is machine-dependent and never drift-checked.
//!
//! This crate computes; it draws nothing (plots stay with the binaries, as for the CLI).
#![warn(missing_docs)]
#![warn(clippy::print_stdout, clippy::print_stderr)]

pub mod atmosphere;
pub mod check;
pub mod eom;
pub mod invariants;
pub mod optimal;
pub mod performance;
pub mod report;
pub mod talk;
pub mod thesis;
mod tracking;
mod vlm;

use std::path::{Path, PathBuf};

pub use check::{Drift, drift};
pub use report::{Digits, Figure, Row, Section, Series, Verdict};

/// Why the report could not be computed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ValidationError {
    /// A scenario did not load or run.
    #[error("{path}: {source}")]
    Scenario {
        /// The scenario file.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: Box<soar_scenario::ScenarioError>,
    },
    /// A reference data file is malformed.
    #[error("{file}:{line}: {message}")]
    Data {
        /// The file, relative to the workspace root.
        file: String,
        /// 1-based line.
        line: usize,
        /// What was expected.
        message: String,
    },
    /// A model could not be built or integrated.
    #[error("model: {0}")]
    Model(String),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
}

/// What to compute.
#[derive(Debug, Clone)]
pub struct ValidationOptions {
    /// The workspace root (holds `scenarios/`, `aircraft-data/`, `target/`).
    pub workspace_root: PathBuf,
    /// Compute section 7 (timings; slow-ish and machine-dependent). The drift check leaves it out.
    pub performance: bool,
    /// A scratch folder for sweep outputs (section 7).
    pub scratch_dir: PathBuf,
}

/// Computes every section, reporting progress through `log`.
///
/// # Errors
/// The first section that fails.
pub fn validate(
    options: &ValidationOptions,
    log: &mut dyn FnMut(&str),
) -> Result<Vec<Section>, ValidationError> {
    let root = options.workspace_root.as_path();
    let mut sections = Vec::new();
    log("1. atmosphere");
    sections.push(atmosphere::section());
    log("2. equations of motion (NESC check cases)");
    sections.push(eom::section()?);
    log("3. invariants");
    sections.push(invariants::section(root)?);
    log("4. the thesis");
    sections.push(thesis::section(root)?);
    log("5. the talk");
    sections.push(talk::section(root)?);
    log("6. optimal cycles");
    sections.push(optimal::section(root)?);
    if options.performance {
        log("7. performance");
        sections.push(performance::section(root, &options.scratch_dir)?);
    }
    log("8. vortex-lattice method");
    sections.push(vlm::section(root)?);
    log("9. flying the optimum");
    sections.push(tracking::section(root)?);
    Ok(sections)
}

/// Loads a scenario of the workspace (`scenarios/NAME`) with overrides.
pub(crate) fn load(
    root: &Path,
    relative: &str,
    overrides: &[soar_scenario::overrides::Override],
) -> Result<soar_scenario::LoadedScenario, ValidationError> {
    let path = root.join(relative);
    soar_scenario::load_scenario(&path, overrides).map_err(|source| ValidationError::Scenario {
        path,
        source: Box::new(source),
    })
}

/// Runs a loaded scenario.
pub(crate) fn run(
    loaded: &soar_scenario::LoadedScenario,
    duration_s: Option<f64>,
) -> Result<soar_scenario::RunResult, ValidationError> {
    soar_scenario::run(loaded, &soar_scenario::RunOptions { duration_s }).map_err(|source| {
        ValidationError::Scenario {
            path: loaded.path.clone(),
            source: Box::new(source),
        }
    })
}

/// An override `path=value` (paths and values are the report's own, always well-formed).
pub(crate) fn set(path: &str, value: &str) -> soar_scenario::overrides::Override {
    soar_scenario::overrides::Override {
        path: path.split('.').map(str::to_owned).collect(),
        value: value.to_owned(),
    }
}
