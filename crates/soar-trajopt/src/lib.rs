#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![warn(clippy::print_stdout, clippy::print_stderr)]

mod error;
mod guess;
mod model;
mod optimize;
mod problem;
mod solution;
pub mod solver;
mod transcription;
mod verify;

pub use error::TrajoptError;
pub use optimize::{MAX_INTERVALS, ProgressObserver, SolveProgress};
pub use optimize::{Optimizer, SolveOptions};
pub use problem::{Air, Aircraft, Closure, Limits, Objective, Problem, Turn};
pub use solution::{MeshStep, Sample, Solution, Stage, WindReference};
pub use transcription::{Collocation, NU, NX};
pub use verify::{ClosureError, ConstantDensity, ScaledWind};

/// The collocation's form of the point-mass equations, exposed so that tests can compare it
/// with soar-dynamics' `PointMassModel` (not a stable API).
#[doc(hidden)]
pub mod equations {
    use crate::{Problem, TrajoptError};

    /// `dx/dt` for state `(n, e, h, V, γ, ψ)` and controls `(CL, μ)` at wind scale `k`, in the
    /// collocation's own form.
    ///
    /// # Errors
    /// When the problem's wind is not supported.
    pub fn rates(
        problem: &Problem,
        x: &[f64; 6],
        u: &[f64; 2],
        k: f64,
    ) -> Result<[f64; 6], TrajoptError> {
        Ok(crate::model::Equations::new(problem)?.rates(x, u, k))
    }
}
