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
use std::time::{Duration, Instant};

use soar_atmosphere::WindModel;
use soar_dynamics::PointMassModel;
use soar_trajopt::{
    Air, Aircraft, Closure, Limits, Objective, Optimizer, Problem, ProgressObserver, Solution,
    SolveOptions, TrajoptError, Turn,
};

use soar_guidance::{
    CycleObjective, CycleRequest, OptimalCycleSpec, PointMassControllerSpec, ReferenceCycle,
    ReferenceSample, SIX_DOF_LIFT_MARGIN, SixDofControllerSpec, SixDofLift,
};

use crate::schema::{ModelSpec, OptimizeObjective, OptimizeSpec, OptimizeTurn};
use crate::{LoadedScenario, ScenarioError};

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
    let mut spec = loaded.scenario.optimize.unwrap_or_else(|| OptimizeSpec {
        // Without an `optimize` section, a tracker's scenario is about the tracker's cycle.
        objective: tracker_spec(loaded).map_or(OptimizeObjective::MinWind, |(s, _)| {
            cycle_objective(s.objective)
        }),
        ..OptimizeSpec::default()
    });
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
        OptimizeObjective::Progress(bearing_deg) => Objective::Progress {
            bearing_deg: bearing_deg.rem_euclid(360.0),
        },
        OptimizeObjective::Upwind => Objective::Progress {
            bearing_deg: from()?.rem_euclid(360.0),
        },
        OptimizeObjective::Downwind => Objective::Progress {
            bearing_deg: (from()? + 180.0).rem_euclid(360.0),
        },
        // Crosswind is 90° right of downwind (clockwise from the direction the wind blows
        // towards, seen from above): summary.json's and optimal.json's `net_crosswind_mps`.
        OptimizeObjective::Crosswind => Objective::Progress {
            bearing_deg: (from()? + 270.0).rem_euclid(360.0),
        },
    })
}

/// The default shortest period, s: the airframe's own time scale `V/g`, with `V` its 1-g
/// minimum-drag airspeed at sea level (a phugoid's period is `π·√2·V/g`; a "cycle" shorter
/// than `V/g` cannot trade height for speed and back, and without a floor the optimizer would
/// accept a degenerate cycle of a few nanoseconds whose closure is trivially exact).
fn shortest_period_s(model: &PointMassModel, scenario: &crate::Scenario) -> f64 {
    let polar = model.polar();
    let cl = if polar.k > 0.0 {
        (polar.cd_min / polar.k + polar.cl_at_min_drag.powi(2)).sqrt()
    } else {
        polar.cl_max
    }
    .clamp(0.1 * polar.cl_max.max(0.1), polar.cl_max.max(0.1));
    let g = scenario.gravity.acceleration_mps2(0.0);
    let rho = soar_atmosphere::Atmosphere::state(&scenario.atmosphere, 0.0).density_kg_m3;
    let v = (2.0 * model.mass_kg() * g / (rho * model.area_m2() * cl)).sqrt();
    let t = v / g;
    if t.is_finite() && t > 0.0 {
        t
    } else {
        Limits::default().period_min_s
    }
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
    for (field, value) in [
        ("optimize.load_factor_min", spec.load_factor_min),
        ("optimize.load_factor_max", spec.load_factor_max),
        ("optimize.period_min_s", spec.period_min_s),
        ("optimize.period_max_s", spec.period_max_s),
        ("optimize.bank_max_deg", spec.bank_max_deg),
        ("optimize.flight_path_max_deg", spec.flight_path_max_deg),
        ("optimize.airspeed_max_mps", spec.airspeed_max_mps),
    ] {
        if let Some(v) = value
            && !v.is_finite()
        {
            return Err(ScenarioError::invalid(
                path,
                field,
                format!("a finite number, found {v}"),
            ));
        }
    }
    // Angle limits in the unit the user wrote them in (the optimizer's own check is in radians).
    for (field, value) in [
        ("optimize.bank_max_deg", spec.bank_max_deg),
        ("optimize.flight_path_max_deg", spec.flight_path_max_deg),
    ] {
        if let Some(v) = value
            && !(v > 0.0 && v <= 85.0)
        {
            return Err(ScenarioError::invalid(
                path,
                field,
                format!(
                    "an angle in degrees in (0, 85] (the equations are singular at 90°), found {v}"
                ),
            ));
        }
    }
    if let OptimizeObjective::Progress(bearing) = spec.objective
        && !bearing.is_finite()
    {
        return Err(ScenarioError::invalid(
            path,
            "optimize.objective",
            format!("a finite bearing in degrees, found {bearing}"),
        ));
    }
    if spec.closed
        && matches!(
            spec.objective,
            OptimizeObjective::Progress(_)
                | OptimizeObjective::Upwind
                | OptimizeObjective::Downwind
                | OptimizeObjective::Crosswind
        )
    {
        return Err(ScenarioError::invalid(
            path,
            "optimize.closed",
            "false for a progress objective (a ground track that returns to its start makes \
             no progress: every closed cycle is optimal with 0 m/s)",
        ));
    }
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
    let mut limits = Limits {
        load_factor_min,
        load_factor_max,
        floor_height_m: stop.ground_height_m,
        wingtip_clearance: stop.wingtip_contact,
        period_min_s: spec
            .period_min_s
            .unwrap_or_else(|| shortest_period_s(&model, scenario)),
        period_max_s: spec.period_max_s.unwrap_or(defaults.period_max_s),
        bank_max_rad: spec
            .bank_max_deg
            .map_or(defaults.bank_max_rad, f64::to_radians),
        flight_path_max_rad: spec
            .flight_path_max_deg
            .map_or(defaults.flight_path_max_rad, f64::to_radians),
        airspeed_max_mps: spec.airspeed_max_mps.unwrap_or(stop.max_airspeed_mps),
    };
    let mut aircraft = Aircraft::from_point_mass(&model, span_m);
    if let Some(cycle) = tracker_request(loaded) {
        apply_cycle_request(&mut limits, &mut aircraft, &cycle);
    }
    Ok(Problem {
        aircraft,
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

/// The `OptimalCycle` tracker of the scenario, if its controller is one.
fn tracker_spec(loaded: &LoadedScenario) -> Option<(&OptimalCycleSpec, bool)> {
    match &loaded.scenario.model {
        ModelSpec::PointMass {
            controller: PointMassControllerSpec::OptimalCycle(spec),
        } => Some((spec, false)),
        ModelSpec::SixDof {
            controller: SixDofControllerSpec::OptimalCycle(spec),
        } => Some((spec, true)),
        _ => None,
    }
}

/// The optimizer request of the scenario's `OptimalCycle` tracker, exactly as its build makes
/// it (soar-guidance's `OptimalCycleSpec::request`): the 6-DoF tracker with the lift curve's
/// CL max less [`SIX_DOF_LIFT_MARGIN`], the point mass with the polar's.
fn tracker_request(loaded: &LoadedScenario) -> Option<CycleRequest> {
    let (spec, six_dof) = tracker_spec(loaded)?;
    Some(if six_dof {
        let cl_max = six_dof_lift(&loaded.airframe).map(|lift| lift.cl_max);
        spec.request(cl_max, SIX_DOF_LIFT_MARGIN)
    } else {
        let cl_max = PointMassModel::from_airframe(&loaded.airframe)
            .ok()
            .map(|m| m.polar().cl_max);
        spec.request(cl_max, 0.0)
    })
}

/// The tracker's limits on the problem: its floor and wingtip clearance replace the
/// scenario's stop conditions, its bank and lift limits cap the optimizer's.
fn apply_cycle_request(limits: &mut Limits, aircraft: &mut Aircraft, cycle: &CycleRequest) {
    limits.floor_height_m = cycle.lowest_altitude_m;
    limits.wingtip_clearance = cycle.wingtip_clearance;
    limits.bank_max_rad = limits.bank_max_rad.min(cycle.bank_max_rad);
    if let Some(cl_max) = cycle.lift_coefficient_max {
        aircraft.polar.cl_max = aircraft.polar.cl_max.min(cl_max);
    }
}

/// The tracker's objective as the optimizer's.
fn cycle_objective(objective: CycleObjective) -> OptimizeObjective {
    match objective {
        CycleObjective::MinWind => OptimizeObjective::MinWind,
        CycleObjective::Upwind => OptimizeObjective::Upwind,
        CycleObjective::Crosswind => OptimizeObjective::Crosswind,
        CycleObjective::Downwind => OptimizeObjective::Downwind,
        CycleObjective::Progress(bearing) => OptimizeObjective::Progress(bearing),
    }
}

/// The solver settings of a request.
pub fn solve_options(request: &OptimizeRequest) -> SolveOptions {
    let defaults = SolveOptions::default();
    SolveOptions {
        initial_intervals: request
            .initial_intervals
            .unwrap_or(defaults.initial_intervals),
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

/// An optimizer for `problem` with the request's options, progress observer and `deadline`.
fn optimizer(
    problem: Problem,
    request: &OptimizeRequest,
    deadline: Option<Instant>,
) -> Result<Optimizer, TrajoptError> {
    let mut optimizer = Optimizer::new(problem, solve_options(request))?;
    if let Some(deadline) = deadline {
        optimizer = optimizer.with_deadline(deadline);
    }
    if let Some(progress) = &request.progress {
        optimizer = optimizer.with_observer(progress.clone());
    }
    Ok(optimizer)
}

/// Solves `problem` (the scenario's, possibly changed), cold with continuation or warm, within
/// the request's time limit; the solution's `solve_time_s` is the whole time.
fn solve(
    path: &Path,
    problem: Problem,
    request: &OptimizeRequest,
    warm: Option<&Solution>,
) -> Result<Solution, OptimizeError> {
    let start = Instant::now();
    let path = path.to_owned();
    let deadline = request
        .time_limit_s
        .map(|limit| start + Duration::from_secs_f64(limit));
    let optimizer =
        optimizer(problem, request, deadline).map_err(|source| OptimizeError::Problem {
            path: path.clone(),
            source,
        })?;
    let solved = match warm {
        Some(previous) => optimizer.solve_from(previous),
        None => optimizer
            .solve()
            .or_else(|error| continuation(&optimizer, request, deadline, error)),
    };
    let solved = match solved {
        Err(TrajoptError::NotConverged { reason, last })
            if !matches!(optimizer.problem().objective, Objective::MinWind) =>
        {
            Err(too_weak_a_wind(&optimizer, request, deadline)
                .unwrap_or(TrajoptError::NotConverged { reason, last }))
        }
        other => other,
    };
    let elapsed = start.elapsed().as_secs_f64();
    match solved {
        Ok(mut solution) => {
            solution.solve_time_s = elapsed;
            Ok(solution)
        }
        Err(TrajoptError::NotConverged { reason, mut last }) => {
            last.solve_time_s = elapsed;
            Err(OptimizeError::NotConverged { path, reason, last })
        }
        Err(source) => Err(OptimizeError::Problem { path, source }),
    }
}

/// The proof that a progress or energy problem at the scenario's wind (`k = 1`) has no cycle:
/// the minimum-wind problem of the same limits converges with `k > 1`, so every periodic cycle
/// under these limits needs a stronger wind. `None` when that solve does not converge or its
/// `k` is at most 1 (then the failure was the solver's, not the problem's).
fn too_weak_a_wind(
    optimizer: &Optimizer,
    request: &OptimizeRequest,
    deadline: Option<Instant>,
) -> Option<TrajoptError> {
    let mut problem = optimizer.problem().clone();
    problem.objective = Objective::MinWind;
    let minimum = self::optimizer(problem, request, deadline)
        .ok()?
        .solve()
        .ok()?;
    (minimum.wind_scale > 1.0).then(|| TrajoptError::Infeasible {
        constraint: "wind".to_owned(),
        reason: format!(
            "no periodic cycle under these limits at the scenario's wind: the weakest wind \
                 with one is {:.4} times as strong{} (the min-wind objective's optimum)",
            minimum.wind_scale,
            wind_needed(&optimizer.problem().wind, minimum.wind_scale)
        ),
    })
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
    let optimize_request = OptimizeRequest {
        objective: Some(cycle_objective(request.objective)),
        ..OptimizeRequest::default()
    };
    let mut problem = problem(loaded, &optimize_request).map_err(|e| e.to_string())?;
    apply_cycle_request(&mut problem.limits, &mut problem.aircraft, request);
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

/// The wind `k·W`: the model with its reference quantity ([`wind_reference`]) scaled by `k`;
/// `None` for a model without one.
pub fn scaled_wind(wind: &WindModel, k: f64) -> Option<WindModel> {
    use soar_atmosphere::{LinearGradient, LogarithmicShear, PowerLaw, Uniform};
    Some(match wind {
        WindModel::Uniform(m) => {
            let mut spec = *m.spec();
            spec.speed_mps *= k;
            WindModel::Uniform(Uniform::new(spec).ok()?)
        }
        WindModel::LinearGradient(m) => {
            let mut spec = *m.spec();
            spec.gradient_per_s *= k;
            WindModel::LinearGradient(LinearGradient::new(spec).ok()?)
        }
        WindModel::LogarithmicShear(m) => {
            let mut spec = *m.spec();
            if let Some(reference) = spec.reference.as_mut() {
                reference.speed_mps *= k;
            } else if let Some(w20) = spec.w20_mps.as_mut() {
                *w20 *= k;
            } else {
                return None;
            }
            WindModel::LogarithmicShear(LogarithmicShear::new(spec).ok()?)
        }
        WindModel::PowerLaw(m) => {
            let mut spec = *m.spec();
            spec.reference_speed_mps *= k;
            WindModel::PowerLaw(PowerLaw::new(spec).ok()?)
        }
        _ => return None,
    })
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
/// (a bank-dependent floor is the hardest constraint when the optimum rides it), then the floor
/// raised by a metre (assumed: enough to lift a cycle off a floor it grazes). Every stage is
/// listed in the solution's `stages`; all share the request's deadline. The original error
/// stands, with every stage tried, when no path converges.
fn continuation(
    optimizer: &Optimizer,
    request: &OptimizeRequest,
    deadline: Option<Instant>,
    error: TrajoptError,
) -> Result<Solution, TrajoptError> {
    let TrajoptError::NotConverged { reason, mut last } = error else {
        return Err(error);
    };
    let problem = optimizer.problem();
    let mut easier = Vec::new();
    if problem.limits.wingtip_clearance {
        let mut relaxed = problem.clone();
        relaxed.limits.wingtip_clearance = false;
        easier.push(("wingtip clearance relaxed", relaxed));
    }
    let mut raised = problem.clone();
    raised.limits.floor_height_m += 1.0;
    raised.limits.wingtip_clearance = false;
    easier.push(("floor raised by 1 m, wingtip clearance relaxed", raised));
    let mut stages = last.stages.clone();
    let timed_out = || deadline.is_some_and(|d| Instant::now() >= d);
    for (name, start) in easier {
        if timed_out() {
            break;
        }
        let Ok(step) = self::optimizer(start, request, deadline) else {
            continue;
        };
        let first = match step.solve() {
            Ok(first) => first,
            Err(TrajoptError::NotConverged { last: failed, .. }) => {
                stages.extend(failed.stages.iter().cloned().map(|mut s| {
                    s.name = format!("{name}: {}", s.name);
                    s
                }));
                continue;
            }
            Err(_) => continue,
        };
        stages.extend(first.stages.iter().cloned().map(|mut s| {
            s.name = format!("{name}: {}", s.name);
            s
        }));
        if timed_out() {
            break;
        }
        match optimizer.solve_from(&first) {
            Ok(mut solution) => {
                stages.extend(solution.stages.drain(..).map(|mut s| {
                    s.name = format!("the problem itself, from that optimum: {}", s.name);
                    s
                }));
                solution.iterations = stages.iter().map(|s| s.iterations).sum();
                solution.stages = stages;
                return Ok(solution);
            }
            Err(TrajoptError::NotConverged { last: failed, .. }) => {
                stages.extend(failed.stages.iter().cloned().map(|mut s| {
                    s.name = format!("the problem itself, from that optimum: {}", s.name);
                    s
                }));
            }
            Err(_) => {}
        }
    }
    last.iterations = stages.iter().map(|s| s.iterations).sum();
    last.stages = stages;
    let reason = if timed_out() {
        format!("{reason}; the time limit ended the continuation")
    } else if last.stages.len() > 1 {
        format!("{reason}; no easier neighbour led to a solution either")
    } else {
        reason
    };
    Err(TrajoptError::NotConverged { reason, last })
}
