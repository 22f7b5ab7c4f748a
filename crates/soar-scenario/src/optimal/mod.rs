//! The scenario as soar-trajopt's optimal-control problem, and its solve: the mapping that
//! `soar optimize` (soar-research) and the `OptimalCycle` tracking controllers (built in the
//! pipeline) share.
//!
//! A scenario maps onto soar-trajopt's [`Problem`] field by field: the airframe's drag polar,
//! mass, area and span; the scenario's atmosphere (density at height), gravity and wind; the floor
//! `stop.ground_height_m` (and the lower wingtip with `stop.wingtip_contact`); the load-factor
//! bounds of the scenario's `optimize` section (default −2..5 g, the references'), never beyond
//! `stop.max_load_factor`; the objective and turn of that section, overridden by the request.

mod problem;
mod reference;
mod solve;

pub use problem::{problem, scaled_wind, six_dof_lift, wind_reference};
pub use reference::reference_cycle;
pub use solve::{optimize, solve_options};

// Shared by the submodules (through their `use super::*`).
use problem::{apply_cycle_request, cycle_objective, wind_needed};

use std::path::PathBuf;

use soar_trajopt::{ProgressObserver, Solution, TrajoptError};

use crate::ScenarioError;
use crate::schema::{OptimizeObjective, OptimizeTurn};

/// Default load-factor bounds, g: the bounds of the published formulations (Zhao 2004, Darby
/// et al. 2011: −2..5).
pub const DEFAULT_LOAD_FACTOR_RANGE: (f64, f64) = (-2.0, 5.0);

/// What the command line asks beyond the scenario's `optimize` section.
#[derive(Clone, Default)]
pub struct OptimizeRequest {
    /// The objective (overrides the section's).
    pub objective: Option<OptimizeObjective>,
    /// The turn (overrides the section's).
    pub turn: Option<OptimizeTurn>,
    /// Intervals of the first collocation mesh (the refinement doubles them).
    pub initial_intervals: Option<usize>,
    /// Wall-time limit of the whole solve (every stage of a continuation), s.
    pub time_limit_s: Option<f64>,
    /// Receives every solver iteration.
    pub progress: Option<ProgressObserver>,
}

impl std::fmt::Debug for OptimizeRequest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OptimizeRequest")
            .field("objective", &self.objective)
            .field("turn", &self.turn)
            .field("initial_intervals", &self.initial_intervals)
            .field("time_limit_s", &self.time_limit_s)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

/// Why an optimisation gave no verified optimum.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    /// The scenario (or an override) is not valid for the optimizer.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The problem is invalid or infeasible; the message names the constraint that binds, and
    /// the scenario field that sets it.
    #[error("{}: {source}{}", path.display(), scenario_field_hint(source))]
    Problem {
        /// The scenario file.
        path: PathBuf,
        /// The optimizer's error.
        #[source]
        source: TrajoptError,
    },
    /// The solve did not converge (or failed its forward check); the last iterate is kept.
    #[error("{}: {reason}", path.display())]
    NotConverged {
        /// The scenario file.
        path: PathBuf,
        /// What failed.
        reason: String,
        /// The last iterate.
        last: Box<Solution>,
    },
}

/// The optimizer's problem fields and the scenario fields they come from (module docs).
pub(super) const SCENARIO_FIELDS: [(&str, &str); 14] = [
    ("limits.floor_height_m", "stop.ground_height_m"),
    ("limits.wingtip_clearance", "stop.wingtip_contact"),
    ("limits.load_factor_min", "optimize.load_factor_min"),
    (
        "limits.load_factor_max",
        "optimize.load_factor_max (and stop.max_load_factor)",
    ),
    ("limits.period_min_s", "optimize.period_min_s"),
    ("limits.period_max_s", "optimize.period_max_s"),
    ("limits.bank_max_rad", "optimize.bank_max_deg"),
    ("limits.flight_path_max_rad", "optimize.flight_path_max_deg"),
    (
        "limits.airspeed_max_mps",
        "optimize.airspeed_max_mps (default stop.max_airspeed_mps)",
    ),
    ("aircraft.polar", "the airframe's aero polar"),
    ("aircraft", "the airframe's mass and reference geometry"),
    ("gravity_mps2", "gravity"),
    ("air", "atmosphere"),
    ("wind", "wind"),
];

/// `; set by the scenario's <field>` for the first optimizer field the error names.
pub(super) fn scenario_field_hint(error: &TrajoptError) -> String {
    let field = match error {
        TrajoptError::InvalidProblem { field, .. } => field.clone(),
        TrajoptError::Infeasible { constraint, .. } => constraint.clone(),
        _ => return String::new(),
    };
    SCENARIO_FIELDS
        .iter()
        .find(|(optimizer, _)| field.starts_with(optimizer))
        .map(|(_, scenario)| format!(" (the scenario's `{scenario}`)"))
        .unwrap_or_default()
}

impl OptimizeError {
    /// Whether the error is the user's input (exit code 3): an invalid or infeasible problem.
    pub fn is_input_error(&self) -> bool {
        match self {
            Self::Scenario(e) => e.is_input_error(),
            Self::Problem { .. } => true,
            Self::NotConverged { .. } => false,
        }
    }
}
