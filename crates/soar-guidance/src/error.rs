//! The crate's error type: everything that can be wrong with a controller's parameters.
//!
//! Controllers are validated once, when they are built; `update` never fails.

/// What went wrong building a controller. Every message names the field path and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GuidanceError {
    /// A parameter is outside its valid range (or not finite).
    #[error("{field}: expected {expected}, got {value}")]
    InvalidParameter {
        /// Field path, for example `cycle.top_altitude_m`.
        field: String,
        /// What the field must be, for example `a finite number > 0`.
        expected: &'static str,
        /// The value that was given.
        value: f64,
    },
    /// Two parameters are inconsistent with each other.
    #[error("{field}: expected {expected}")]
    Inconsistent {
        /// Field path of the parameter that breaks the relation.
        field: String,
        /// The relation that must hold, for example `less than cycle.top_altitude_m (76.2)`.
        expected: String,
    },
    /// A list that must not be empty is empty.
    #[error("{field}: expected at least {min} entries, got {len}")]
    TooFew {
        /// Field path of the list.
        field: String,
        /// Smallest accepted length.
        min: usize,
        /// Length given.
        len: usize,
    },
    /// A line of a CSV control script could not be read.
    #[error("script line {line}: {message}")]
    Script {
        /// One-based line number in the CSV text.
        line: usize,
        /// What is wrong with the line.
        message: String,
    },
    /// The optimizer found no optimal cycle for a tracking controller.
    #[error("{field}: no optimal cycle: {reason}")]
    NoOptimalCycle {
        /// Field path of the controller.
        field: String,
        /// Why, in the optimizer's words.
        reason: String,
    },
    /// A gamepad could not be opened (feature `gamepad`).
    #[error("gamepad: {0}")]
    Gamepad(String),
}

/// Result alias for this crate.
pub type Result<T, E = GuidanceError> = std::result::Result<T, E>;

/// Check that `value` is finite and strictly positive.
pub(crate) fn positive(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(GuidanceError::InvalidParameter {
            field: field.to_owned(),
            expected: "a finite number > 0",
            value,
        })
    }
}

/// Check that `value` is finite and not negative.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(GuidanceError::InvalidParameter {
            field: field.to_owned(),
            expected: "a finite number >= 0",
            value,
        })
    }
}

/// Check that `value` is finite.
pub(crate) fn finite(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(GuidanceError::InvalidParameter {
            field: field.to_owned(),
            expected: "a finite number",
            value,
        })
    }
}

/// Check that `value` lies in `[lo, hi]`.
pub(crate) fn in_range(
    field: &str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<f64> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(GuidanceError::InvalidParameter {
            field: field.to_owned(),
            expected,
            value,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_field_and_expectation_without_trailing_period() {
        let e = positive("cycle.top_altitude_m", -1.0).unwrap_err();
        let s = e.to_string();
        assert_eq!(
            s,
            "cycle.top_altitude_m: expected a finite number > 0, got -1"
        );
        assert!(!s.ends_with('.'));
        assert!(!s.starts_with("error"));
    }

    #[test]
    fn nan_is_rejected_everywhere() {
        assert!(positive("a", f64::NAN).is_err());
        assert!(non_negative("a", f64::NAN).is_err());
        assert!(finite("a", f64::NAN).is_err());
        assert!(in_range("a", f64::NAN, 0.0, 1.0, "in [0, 1]").is_err());
        assert!(non_negative("a", 0.0).is_ok());
    }
}
