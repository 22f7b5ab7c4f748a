//! Errors of the vortex-lattice method.

/// A configuration the lattice cannot be built from. Each message names the field path
/// (`surfaces[0].sections[1].chord_m`) and what was expected.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VlmError {
    /// A geometry field is out of range.
    #[error("{field}: {expected}, got {value}")]
    Field {
        /// The field path.
        field: String,
        /// What was expected.
        expected: String,
        /// The value found, as text.
        value: String,
    },
    /// The influence matrix is singular (coincident control points, a zero-area panel).
    #[error(
        "the vortex-lattice influence matrix is singular ({panels} panels): check for coincident or overlapping surfaces"
    )]
    Singular {
        /// Number of panels.
        panels: usize,
    },
}

impl VlmError {
    pub(crate) fn field(
        field: impl Into<String>,
        expected: impl Into<String>,
        value: impl std::fmt::Display,
    ) -> Self {
        VlmError::Field {
            field: field.into(),
            expected: expected.into(),
            value: value.to_string(),
        }
    }
}
