//! The scenario as soar-trajopt's optimal-control problem, and its solve: the mapping that
//! `soar optimize` (soar-research) and the `OptimalCycle` tracking controllers (built in the
//! pipeline) share.
//!
//! A scenario maps onto soar-trajopt's [`Problem`] field by field: the airframe's drag polar,
//! mass, area and span; the scenario's atmosphere (density at height), gravity and wind; the floor
//! `stop.ground_height_m` (and the lower wingtip with `stop.wingtip_contact`); the load-factor
//! bounds of the scenario's `optimize` section (default −2..5 g, the references'), never beyond
//! `stop.max_load_factor`; the objective and turn of that section, overridden by the request.

use std::path::{Path, PathBuf};

use soar_atmosphere::WindModel;
use soar_dynamics::PointMassModel;
use soar_trajopt::{
    Air, Aircraft, Closure, Limits, Objective, Optimizer, Problem, Solution, SolveOptions,
    TrajoptError, Turn,
};

use soar_guidance::{CycleObjective, CycleRequest, ReferenceCycle, ReferenceSample, SixDofLift};

use crate::schema::{OptimizeObjective, OptimizeSpec, OptimizeTurn};
use crate::{LoadedScenario, ScenarioError};

/// Default load-factor bounds, g: the bounds of the published formulations (Zhao 2004, Darby
/// et al. 2011: −2..5).
pub const DEFAULT_LOAD_FACTOR_RANGE: (f64, f64) = (-2.0, 5.0);

/// What the command line asks beyond the scenario's `optimize` section.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OptimizeRequest {
    /// The objective (overrides the section's).
    pub objective: Option<OptimizeObjective>,
    /// The turn (overrides the section's).
    pub turn: Option<OptimizeTurn>,
    /// Intervals of the first collocation mesh (the refinement doubles them).
    pub initial_intervals: Option<usize>,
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
const SCENARIO_FIELDS: [(&str, &str); 14] = [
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
fn scenario_field_hint(error: &TrajoptError) -> String {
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

/// The effective `optimize` section: the scenario's, with the request's overrides.
fn effective_spec(loaded: &LoadedScenario, request: &OptimizeRequest) -> OptimizeSpec {
    let mut spec = loaded.scenario.optimize.unwrap_or_default();
    if let Some(objective) = request.objective {
        spec.objective = objective;
    }
    if let Some(turn) = request.turn {
        spec.turn = turn;
    }
    spec
}

/// The direction the wind comes from, degrees clockwise from north, for the progress
/// objectives; `None` for a wind without one.
fn wind_from_deg(wind: &WindModel) -> Option<f64> {
    Some(match wind {
        WindModel::Uniform(m) => m.spec().from_deg,
        WindModel::LinearGradient(m) => m.spec().from_deg,
        WindModel::LogarithmicShear(m) => m.spec().from_deg,
        WindModel::PowerLaw(m) => m.spec().from_deg,
        _ => return None,
    })
}

fn objective(
    spec: &OptimizeSpec,
    wind: &WindModel,
    path: &Path,
) -> Result<Objective, ScenarioError> {
    let from = || {
        wind_from_deg(wind).ok_or_else(|| {
            ScenarioError::invalid(
                path,
                "wind",
                "a wind with a direction (Uniform, LinearGradient, LogarithmicShear, PowerLaw) \
                 for an upwind, downwind or crosswind objective",
            )
        })
    };
    Ok(match spec.objective {
        OptimizeObjective::MinWind => Objective::MinWind,
        OptimizeObjective::Energy => Objective::Energy,
        OptimizeObjective::Progress(bearing_deg) => Objective::Progress { bearing_deg },
        OptimizeObjective::Upwind => Objective::Progress {
            bearing_deg: from()?,
        },
        OptimizeObjective::Downwind => Objective::Progress {
            bearing_deg: from()? + 180.0,
        },
        OptimizeObjective::Crosswind => Objective::Progress {
            bearing_deg: from()? + 90.0,
        },
    })
}

/// The optimizer's problem for a loaded scenario (module docs: the mapping).
///
/// # Errors
/// [`ScenarioError::Invalid`] naming `airframe` when it has no drag polar, `optimize` when the
/// load-factor bounds are inverted, `wind` for a progress objective in a wind without a
/// direction.
pub fn problem(
    loaded: &LoadedScenario,
    request: &OptimizeRequest,
) -> Result<Problem, ScenarioError> {
    let scenario = &loaded.scenario;
    let path = loaded.path.as_path();
    let model = PointMassModel::from_airframe(&loaded.airframe)
        .map_err(|e| ScenarioError::invalid(path, "airframe", e.to_string()))?;
    let span_m = loaded.airframe.reference_geometry().span_m;
    let spec = effective_spec(loaded, request);
    let stop = &scenario.stop;
    let structural = stop.max_load_factor.unwrap_or(f64::INFINITY);
    let load_factor_max = spec
        .load_factor_max
        .unwrap_or(DEFAULT_LOAD_FACTOR_RANGE.1)
        .min(structural);
    let load_factor_min = spec
        .load_factor_min
        .unwrap_or(DEFAULT_LOAD_FACTOR_RANGE.0)
        .max(-structural);
    if load_factor_min.partial_cmp(&load_factor_max) != Some(std::cmp::Ordering::Less) {
        return Err(ScenarioError::invalid(
            path,
            "optimize.load_factor_min",
            format!(
                "a bound below the largest load factor {load_factor_max} (optimize.load_factor_max, \
                 stop.max_load_factor), found {load_factor_min}"
            ),
        ));
    }
    let defaults = Limits::default();
    let limits = Limits {
        load_factor_min,
        load_factor_max,
        floor_height_m: stop.ground_height_m,
        wingtip_clearance: stop.wingtip_contact,
        period_min_s: spec.period_min_s.unwrap_or(defaults.period_min_s),
        period_max_s: spec.period_max_s.unwrap_or(defaults.period_max_s),
        bank_max_rad: spec
            .bank_max_deg
            .map_or(defaults.bank_max_rad, f64::to_radians),
        flight_path_max_rad: spec
            .flight_path_max_deg
            .map_or(defaults.flight_path_max_rad, f64::to_radians),
        airspeed_max_mps: spec.airspeed_max_mps.unwrap_or(stop.max_airspeed_mps),
    };
    Ok(Problem {
        aircraft: Aircraft::from_point_mass(&model, span_m),
        air: Air::Atmosphere(scenario.atmosphere.clone()),
        gravity_mps2: scenario.gravity.acceleration_mps2(0.0),
        wind: scenario.wind.clone(),
        turn: match spec.turn {
            OptimizeTurn::Weave => Turn::Weave,
            OptimizeTurn::Loops(n) => Turn::Loops(n),
        },
        closure: if spec.closed {
            Closure::Closed
        } else {
            Closure::Travelling
        },
        objective: objective(&spec, &scenario.wind, path)?,
        limits,
    })
}

/// The solver settings of a request.
pub fn solve_options(request: &OptimizeRequest) -> SolveOptions {
    let defaults = SolveOptions::default();
    let initial_intervals = request
        .initial_intervals
        .unwrap_or(defaults.initial_intervals);
    SolveOptions {
        initial_intervals,
        max_intervals: defaults.max_intervals.max(initial_intervals),
        ..defaults
    }
}

/// Solves the scenario's optimal cycle, cold or warm from a neighbour's optimum.
///
/// # Errors
/// [`OptimizeError::Scenario`] for a scenario the optimizer cannot take,
/// [`OptimizeError::Problem`] for an invalid or infeasible problem (naming the constraint),
/// [`OptimizeError::NotConverged`] with the last iterate.
pub fn optimize(
    loaded: &LoadedScenario,
    request: &OptimizeRequest,
    warm: Option<&Solution>,
) -> Result<Solution, OptimizeError> {
    solve(
        loaded.path.as_path(),
        problem(loaded, request)?,
        request,
        warm,
    )
}

/// Solves `problem` (the scenario's, possibly changed), cold with continuation or warm.
fn solve(
    path: &Path,
    problem: Problem,
    request: &OptimizeRequest,
    warm: Option<&Solution>,
) -> Result<Solution, OptimizeError> {
    let path = path.to_owned();
    let optimizer = Optimizer::new(problem, solve_options(request)).map_err(|source| {
        OptimizeError::Problem {
            path: path.clone(),
            source,
        }
    })?;
    let solved = match warm {
        Some(previous) => optimizer.solve_from(previous),
        None => optimizer
            .solve()
            .or_else(|error| continuation(&optimizer, request, error)),
    };
    match solved {
        Ok(solution) => Ok(solution),
        Err(TrajoptError::NotConverged { reason, last }) => {
            Err(OptimizeError::NotConverged { path, reason, last })
        }
        Err(source) => Err(OptimizeError::Problem { path, source }),
    }
}

/// The optimal cycle a tracking controller (`OptimalCycle`) asks for, as its reference: the
/// scenario's problem (module docs) with the tracker's floor, wingtip clearance, bank and lift
/// limits, solved and verified.
///
/// For the minimum-wind objective the cycle is the one of the scenario's wind profile scaled by
/// the least factor `k`; its path is flown in the scenario's own wind, which must be at least
/// that strong (`k ≤ 1`). The progress objectives solve at the scenario's wind (`k = 1`).
///
/// # Errors
/// Why there is no cycle to fly, in words naming the scenario field behind it: a problem the
/// optimizer refuses, a solve that did not converge, or a wind weaker than the cycle's minimum.
pub fn reference_cycle(
    loaded: &LoadedScenario,
    request: &CycleRequest,
) -> Result<ReferenceCycle, String> {
    let objective = match request.objective {
        CycleObjective::MinWind => OptimizeObjective::MinWind,
        CycleObjective::Upwind => OptimizeObjective::Upwind,
        CycleObjective::Crosswind => OptimizeObjective::Crosswind,
        CycleObjective::Downwind => OptimizeObjective::Downwind,
        CycleObjective::Progress(bearing) => OptimizeObjective::Progress(bearing),
    };
    let optimize_request = OptimizeRequest {
        objective: Some(objective),
        ..OptimizeRequest::default()
    };
    let mut problem = problem(loaded, &optimize_request).map_err(|e| e.to_string())?;
    problem.limits.floor_height_m = request.lowest_altitude_m;
    problem.limits.wingtip_clearance = request.wingtip_clearance;
    problem.limits.bank_max_rad = problem.limits.bank_max_rad.min(request.bank_max_rad);
    if let Some(cl_max) = request.lift_coefficient_max {
        problem.aircraft.polar.cl_max = problem.aircraft.polar.cl_max.min(cl_max);
    }
    let air = problem.air.clone();
    let solution =
        solve(loaded.path.as_path(), problem, &optimize_request, None).map_err(|e| match e {
            OptimizeError::Problem { source, .. } => {
                format!("{source}{}", scenario_field_hint(&source))
            }
            OptimizeError::NotConverged { reason, .. } => {
                format!("the optimizer did not converge ({reason})")
            }
            OptimizeError::Scenario(e) => e.to_string(),
        })?;
    if matches!(request.objective, CycleObjective::MinWind) && solution.wind_scale > 1.0 {
        let needed = wind_needed(&loaded.scenario.wind, solution.wind_scale);
        return Err(format!(
            "the wind is below the cycle's minimum: the weakest wind with a cycle whose lowest \
             point is {} m needs {:.4} times the scenario's{needed}",
            request.lowest_altitude_m, solution.wind_scale
        ));
    }
    let density = |h: f64| match &air {
        Air::ConstantDensity { density_kg_m3 } => *density_kg_m3,
        Air::Atmosphere(model) => soar_atmosphere::Atmosphere::state(model, h).density_kg_m3,
    };
    let samples = solution
        .history
        .iter()
        .map(|s| ReferenceSample {
            t_s: s.t_s,
            height_m: -s.position_ned_m[2],
            airspeed_mps: s.airspeed_mps,
            flight_path_rad: s.flight_path_rad,
            heading_rad: s.heading_rad,
            lift_coefficient: s.lift_coefficient,
            bank_rad: s.bank_rad,
            load_factor: s.load_factor,
            density_kg_m3: density(-s.position_ned_m[2]),
        })
        .collect();
    let description = format!(
        "{} cycle: period {:.2} s, lowest point {:.2} m, wind scale {:.4}",
        solution.objective.name(),
        solution.period_s,
        solution.altitude_min_m,
        solution.wind_scale
    );
    ReferenceCycle::new(samples, solution.period_s, description).map_err(|e| e.to_string())
}

/// The scenario field the wind scale multiplies, as a `--set` path, and its scaled value.
pub fn wind_reference(wind: &WindModel, k: f64) -> Option<(String, f64)> {
    let (field, value) = match wind {
        WindModel::Uniform(m) => ("wind.speed_mps", m.spec().speed_mps),
        WindModel::LinearGradient(m) => ("wind.gradient_per_s", m.spec().gradient_per_s),
        WindModel::LogarithmicShear(m) => match (&m.spec().reference, m.spec().w20_mps) {
            (Some(reference), _) => ("wind.reference.speed_mps", reference.speed_mps),
            (None, Some(w20)) => ("wind.w20_mps", w20),
            (None, None) => return None,
        },
        WindModel::PowerLaw(m) => ("wind.reference_speed_mps", m.spec().reference_speed_mps),
        _ => return None,
    };
    Some((field.to_owned(), k * value))
}

/// `; the wind.reference.speed_mps of at least X` for the scenario's reference-wind field.
fn wind_needed(wind: &WindModel, k: f64) -> String {
    wind_reference(wind, k).map_or_else(String::new, |(field, value)| {
        format!(" ({field} of at least {value:.4})")
    })
}

/// The 6-DoF airframe's lift curve and pitch trim for the tracker: the lift and pitching-moment
/// slopes between α = 0 and 4° and elevator 0 and 4° at 20 m/s with no rotation (the linear
/// range of every shipped airframe), its largest CL and stall angle. `None` when the lift slope
/// is not positive or the elevator has no pitching moment.
pub fn six_dof_lift(airframe: &soar_aero::AirframeFile) -> Option<SixDofLift> {
    use soar_aero::{AeroInput, AeroModel, ControlDeflections};
    let model = airframe.aero_model_ref();
    let at = |alpha_rad: f64, elevator_rad: f64| {
        model.coefficients(&AeroInput {
            airspeed_mps: 20.0,
            alpha_rad,
            beta_rad: 0.0,
            rates_air_body_radps: nalgebra::Vector3::zeros(),
            controls: ControlDeflections {
                elevator_rad,
                ..ControlDeflections::default()
            },
            wingspan_m: None,
            bank_rad: 0.0,
        })
    };
    let step = 4f64.to_radians();
    let (zero, alpha, elevator) = (at(0.0, 0.0), at(step, 0.0), at(0.0, step));
    let slope = (alpha.lift - zero.lift) / step;
    let cm_alpha = (alpha.pitch - zero.pitch) / step;
    let cm_elevator = (elevator.pitch - zero.pitch) / step;
    let usable = slope.is_finite() && slope > 0.0 && cm_elevator.is_finite() && cm_elevator != 0.0;
    usable.then(|| SixDofLift {
        lift_slope_per_rad: slope,
        cl_max: airframe.cl_max(),
        stall_alpha_rad: airframe.stall_alpha_rad(),
        trim_elevator_at_zero_alpha_rad: -zero.pitch / cm_elevator,
        trim_elevator_per_alpha: -cm_alpha / cm_elevator,
    })
}

/// When a cold solve fails, the same problem by continuation from easier neighbours, each
/// solved cold and its optimum the warm start of the next: the lower wingtip's clearance relaxed
/// (a bank-dependent floor is the hardest constraint for the SQP when the optimum rides it), then
/// the floor raised by a metre (assumed: enough to lift a cycle off a floor it grazes). The
/// original error stands when no path converges.
fn continuation(
    optimizer: &Optimizer,
    request: &OptimizeRequest,
    error: TrajoptError,
) -> Result<Solution, TrajoptError> {
    if !matches!(error, TrajoptError::NotConverged { .. }) {
        return Err(error);
    }
    let problem = optimizer.problem();
    let mut easier = Vec::new();
    if problem.limits.wingtip_clearance {
        let mut relaxed = problem.clone();
        relaxed.limits.wingtip_clearance = false;
        easier.push(relaxed);
    }
    let mut raised = problem.clone();
    raised.limits.floor_height_m += 1.0;
    raised.limits.wingtip_clearance = false;
    easier.push(raised);
    for start in easier {
        let Ok(step) = Optimizer::new(start, solve_options(request)) else {
            continue;
        };
        let Ok(first) = step.solve() else {
            continue;
        };
        if let Ok(solution) = optimizer.solve_from(&first) {
            return Ok(solution);
        }
    }
    Err(error)
}
