//! The crate's error type.

/// Everything that can go wrong in `soar-dynamics`: invalid parameters at construction, trim
/// failures, and divergence of an integration (reported as a value, never a panic).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// A parameter is out of range or not finite.
    #[error("{field}: expected {expected}, got {value}")]
    InvalidParameter {
        /// Field path, e.g. `integrator.dt_s` or `mass.inertia_body_kgm2`.
        field: String,
        /// What was expected.
        expected: String,
        /// What was found (formatted).
        value: String,
    },
    /// The inertia tensor is not that of a physical rigid body.
    #[error("{field}: expected a physically realizable inertia tensor, {reason}")]
    InvalidInertia {
        /// Field path of the tensor.
        field: String,
        /// Which condition failed.
        reason: String,
    },
    /// The integrated state became non-finite.
    #[error("integration diverged at t = {time_s} s: state is not finite")]
    NonFiniteState {
        /// Time at which the non-finite state appeared, s.
        time_s: f64,
    },
    /// The adaptive step size fell below its minimum.
    #[error(
        "integration stalled at t = {time_s} s: step {dt_s} s is below integrator.dt_min_s = {dt_min_s} s"
    )]
    StepSizeUnderflow {
        /// Time of the failed step, s.
        time_s: f64,
        /// Step size that would have been needed, s.
        dt_s: f64,
        /// The configured minimum, s.
        dt_min_s: f64,
    },
    /// The adaptive integrator took more steps in one call than it may (its tolerances ask for
    /// more than the state's precision gives, or the dynamics are stiff there).
    #[error(
        "integration stalled at t = {time_s} s: {steps} steps (accepted and rejected) on the \
         way from {start_s} s to {end_s} s, more than the {max_steps} one interval may take; \
         loosen integrator.rtol and integrator.atol"
    )]
    TooManySteps {
        /// Time reached, s.
        time_s: f64,
        /// Start of the interval, s.
        start_s: f64,
        /// End of the interval, s.
        end_s: f64,
        /// Steps taken.
        steps: u64,
        /// The limit.
        max_steps: u64,
    },
    /// An integration was asked to run backwards or over a non-finite interval.
    #[error(
        "integration interval: expected finite times with end >= start, got {start_s} s to {end_s} s"
    )]
    InvalidInterval {
        /// Start, s.
        start_s: f64,
        /// End, s.
        end_s: f64,
    },
    /// No trim exists (or none was found) for the requested condition.
    #[error("no trim at airspeed {airspeed_mps} m/s: {reason}")]
    TrimNotFound {
        /// Requested airspeed, m/s.
        airspeed_mps: f64,
        /// Why: which limit was hit or what did not converge.
        reason: String,
    },
}

impl DynamicsError {
    /// Shorthand for [`DynamicsError::InvalidParameter`].
    pub(crate) fn invalid(
        field: impl Into<String>,
        expected: impl Into<String>,
        value: impl std::fmt::Display,
    ) -> Self {
        Self::InvalidParameter {
            field: field.into(),
            expected: expected.into(),
            value: value.to_string(),
        }
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn require_positive(field: &str, value: f64) -> Result<(), DynamicsError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DynamicsError::invalid(field, "a finite value > 0", value))
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn require_non_negative(field: &str, value: f64) -> Result<(), DynamicsError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(DynamicsError::invalid(field, "a finite value >= 0", value))
    }
}

/// Checks that `value` is finite.
pub(crate) fn require_finite(field: &str, value: f64) -> Result<(), DynamicsError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(DynamicsError::invalid(field, "a finite value", value))
    }
}

/// A failed integration: the error and the last state that was good.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{error} (last good state at t = {last_good_time_s} s)")]
pub struct IntegrationFailure<S: std::fmt::Debug> {
    /// What went wrong.
    #[source]
    pub error: DynamicsError,
    /// Time of the last good state, s.
    pub last_good_time_s: f64,
    /// The last good state.
    pub last_good_state: S,
}

impl<S: std::fmt::Debug> IntegrationFailure<S> {
    /// The same failure with the state mapped (e.g. from a vector to a typed state).
    pub fn map_state<T: std::fmt::Debug>(self, f: impl FnOnce(S) -> T) -> IntegrationFailure<T> {
        IntegrationFailure {
            error: self.error,
            last_good_time_s: self.last_good_time_s,
            last_good_state: f(self.last_good_state),
        }
    }
}
