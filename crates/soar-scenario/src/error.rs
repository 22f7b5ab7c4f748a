//! The scenario crate's error: every message names the file, and where it can, the line and the
//! field path, and says what was expected.

use std::path::PathBuf;

use crate::output::OutputError;
use crate::overrides::OverrideError;

/// Why a scenario could not be loaded, checked or run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{}: cannot read the file: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A `--set` override could not be applied.
    #[error("{}: {source}", path.display())]
    Override {
        /// The scenario file the override was applied to.
        path: PathBuf,
        /// What was wrong.
        #[source]
        source: OverrideError,
    },
    /// The scenario text parses, but not with this `--set` override spliced in: the override's
    /// path or value is wrong (a misspelt field, a value of the wrong type).
    #[error("{}: --set {argument}: {}{message}", path.display(), field_prefix(field.as_deref()))]
    Set {
        /// The scenario file the override was applied to.
        path: PathBuf,
        /// The override as the user wrote it, `PATH=VALUE`.
        argument: String,
        /// Dotted field path of the problem, when known.
        field: Option<String>,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A `--set` argument is malformed (before any file is read).
    #[error(transparent)]
    OverrideSyntax(#[from] OverrideError),
    /// The RON text does not match the schema (syntax, unknown field, wrong type, bad value).
    #[error("{}:{line}:{column}: {}{message}", path.display(), field_prefix(field.as_deref()))]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// Dotted field path, when known (`wind.speed_mps`).
        field: Option<String>,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A value parsed but is not acceptable (a negative duration, a missing airframe file, a
    /// controller that does not fit the model).
    #[error("{}: {}{message}", path.display(), field_prefix(Some(field.as_str())))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted field path (empty when the error is about the file or argument as a whole).
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// The airframe file named by the scenario is invalid.
    #[error("{}: field `airframe`: {source}", path.display())]
    Airframe {
        /// The scenario file.
        path: PathBuf,
        /// The airframe's own error (it names the airframe file).
        #[source]
        source: soar_aero::AeroError,
    },
    /// A tracking controller (`OptimalCycle`) has no optimal cycle to fly in this scenario: the
    /// optimizer's reason (the wind below the cycle's minimum, an infeasible floor, a solve that
    /// did not converge).
    #[error("{}: field `model.controller`: no optimal cycle: {reason}", path.display())]
    NoOptimalCycle {
        /// The scenario file.
        path: PathBuf,
        /// Why, in the optimizer's words, with the scenario field behind it.
        reason: String,
    },
    /// Writing an output failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

fn field_prefix(field: Option<&str>) -> String {
    match field {
        Some(field) if !field.is_empty() => format!("field `{field}`: "),
        _ => String::new(),
    }
}

impl ScenarioError {
    /// An [`ScenarioError::Invalid`] for `path` and `field`.
    pub fn invalid(
        path: impl Into<PathBuf>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            path: path.into(),
            field: field.into(),
            message: message.into(),
        }
    }

    /// Whether the error is the user's input (exit code 3) rather than the environment's.
    pub fn is_input_error(&self) -> bool {
        !matches!(self, Self::Output(_))
    }
}
