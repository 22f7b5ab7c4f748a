//! `soar optimize`: the optimal periodic cycle of a scenario's aircraft in its wind (soar-trajopt),
//! verified, written, and replayed in soar's own runner.
//!
//! A scenario maps onto soar-trajopt's [`Problem`] field by field: the airframe's drag polar,
//! mass, area and span; the scenario's atmosphere (density at height), gravity and wind; the floor
//! `stop.ground_height_m` (and the lower wingtip with `stop.wingtip_contact`); the load-factor
//! bounds of the scenario's `optimize` section (default −2..5 g, the references'), never beyond
//! `stop.max_load_factor`; the objective and turn of that section, overridden by the command
//! line. The outputs:
//!
//! - `optimal.json` ([`OptimalReport`]): the objective, convergence, the wind scale `k` and the
//!   scenario's own reference-wind field times `k`, the cycle's figures and closure errors;
//! - `optimal.csv`: the time history at the collocation points, with trajectory.csv's column
//!   names where they mean the same;
//! - `optimal.ron`: the scenario flying the optimum in soar — the point mass replaying the
//!   optimal CL(t), μ(t) (soar-guidance's `Table` controller) from the optimal start, in the scaled wind, for one
//!   period — and `replay/` (its summary.json and trajectory.csv), so `soar run optimal.ron`
//!   reproduces the optimum and `soar plot DIR/replay` draws it.

use std::fmt::Write as _;
use std::path::Path;

use std::path::PathBuf;

use serde::Serialize;
use soar_guidance::{
    CycleObjective, OptimalCycleSpec, PointMassControllerSpec, TabulatedPointMassSpec,
    TabulatedReference, TrackingGains,
};
use soar_scenario::overrides::{Override, ron_float};
use soar_scenario::schema::ModelSpec;
use soar_scenario::{LoadedScenario, RunOptions, Scenario, ScenarioError, load_scenario_str};
use soar_trajopt::{ClosureError, Objective, Problem, Solution};

/// The scenario-to-problem mapping and the solve, shared with the pipeline's tracking
/// controllers (soar-scenario's `optimal` module).
pub use soar_scenario::optimal::{
    DEFAULT_LOAD_FACTOR_RANGE, OptimizeError, OptimizeRequest, optimize, problem, scaled_wind,
    solve_options, wind_reference,
};

/// `optimal.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimalReport {
    /// The scenario's name.
    pub scenario: String,
    /// `min-wind`, `progress:<bearing>`, or `energy`.
    pub objective: String,
    /// The objective's value (k, the mean ground speed along the bearing in m/s, or J).
    pub objective_value: f64,
    /// The NLP converged on the final mesh, the mesh criterion held, and the forward
    /// verification closed within `closure_tolerance`.
    pub converged: bool,
    /// What happened.
    pub message: String,
    /// The factor k on the scenario's wind.
    pub wind_scale: f64,
    /// The dotted scenario path of the wind's reference quantity.
    pub wind_reference_field: Option<String>,
    /// That field's value times k.
    pub wind_reference_value: Option<f64>,
    /// Period, s.
    pub period_s: f64,
    /// Lowest CG height, m.
    pub altitude_min_m: f64,
    /// Highest CG height, m.
    pub altitude_max_m: f64,
    /// Lowest airspeed, m/s.
    pub airspeed_min_mps: f64,
    /// Highest airspeed, m/s.
    pub airspeed_max_mps: f64,
    /// Largest CL.
    pub lift_coefficient_max: f64,
    /// Largest load factor.
    pub load_factor_max: f64,
    /// Largest |bank|, degrees.
    pub bank_max_deg: f64,
    /// Mean ground velocity over the cycle, NED, m/s.
    pub net_velocity_ned_mps: [f64; 3],
    /// Its component towards where the wind comes from, m/s.
    pub net_upwind_mps: f64,
    /// Its component 90° right of downwind, m/s (summary.json's convention).
    pub net_crosswind_mps: f64,
    /// Air-relative energy gained over the cycle, J.
    pub energy_gain_per_cycle_j: f64,
    /// Collocation points of the final mesh.
    pub nodes: usize,
    /// SQP iterations over all meshes.
    pub iterations: usize,
    /// Wall time of the solve, s.
    pub solve_time_s: f64,
    /// Forward-integration closure error per closed state (soar-dynamics' RK4).
    pub closure_error: ClosureError,
    /// The bound each closure error must meet.
    pub closure_tolerance: ClosureError,
    /// The solves that led to the optimum (one, or a continuation's stages).
    pub stages: Vec<soar_trajopt::Stage>,
    /// The replay in soar's runner (`soar run optimal.ron`): how it ended.
    pub replay: Option<ReplayClosure>,
}

/// How `soar run optimal.ron` went: its ending, whether it sustained soaring, and how far it
/// is from its start after one period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReplayClosure {
    /// Why the replay ended (`completed` unless it hit the ground or a limit).
    pub end_reason: &'static str,
    /// summary.json's `sustained`.
    pub sustained: bool,
    /// Periods flown.
    pub periods: f64,
    /// |h(T) − h(0)|, m.
    pub height_m: f64,
    /// |V(T) − V(0)|, m/s.
    pub airspeed_mps: f64,
    /// Air-relative energy at the end minus at the start, J.
    pub energy_change_j: f64,
}

impl OptimalReport {
    /// The report of a solution of `loaded`'s problem.
    pub fn new(loaded: &LoadedScenario, solution: &Solution) -> Self {
        let reference = wind_reference(&loaded.scenario.wind, solution.wind_scale);
        let objective = match solution.objective {
            Objective::Progress { bearing_deg } => {
                format!("progress:{}", ron_float(bearing_deg.rem_euclid(360.0)))
            }
            other => other.name().to_owned(),
        };
        Self {
            scenario: loaded.scenario.name.clone(),
            objective,
            objective_value: solution.objective_value,
            converged: solution.converged,
            message: solution.message.clone(),
            wind_scale: solution.wind_scale,
            wind_reference_field: reference.as_ref().map(|r| r.0.clone()),
            wind_reference_value: reference.map(|r| r.1),
            period_s: solution.period_s,
            altitude_min_m: solution.altitude_min_m,
            altitude_max_m: solution.altitude_max_m,
            airspeed_min_mps: solution.airspeed_min_mps,
            airspeed_max_mps: solution.airspeed_max_mps,
            lift_coefficient_max: solution.lift_coefficient_max,
            load_factor_max: solution.load_factor_max,
            bank_max_deg: solution.bank_max_rad.to_degrees(),
            net_velocity_ned_mps: solution.net_velocity_ned_mps,
            net_upwind_mps: solution.net_upwind_mps,
            net_crosswind_mps: solution.net_crosswind_mps,
            energy_gain_per_cycle_j: solution.energy_gain_per_cycle_j,
            nodes: solution.nodes,
            iterations: solution.iterations,
            solve_time_s: solution.solve_time_s,
            closure_error: solution.closure_error,
            closure_tolerance: solution.closure_tolerance,
            stages: solution.stages.clone(),
            replay: None,
        }
    }
}

/// The header of `optimal.csv`.
pub const OPTIMAL_CSV_HEADER: &str = "t_s,north_m,east_m,altitude_m,airspeed_mps,groundspeed_mps,\
flight_path_deg,heading_deg,lift_coefficient,bank_deg,load_factor,energy_air_j";

/// `optimal.csv`: the time history at the collocation points, numbers written as in
/// trajectory.csv (`soar_scenario::output::CsvNumber`).
pub fn optimal_csv(solution: &Solution) -> String {
    let mut out = String::from(OPTIMAL_CSV_HEADER);
    out.push('\n');
    for s in &solution.history {
        let row = [
            s.t_s,
            s.position_ned_m[0],
            s.position_ned_m[1],
            -s.position_ned_m[2],
            s.airspeed_mps,
            s.ground_speed_mps,
            s.flight_path_rad.to_degrees(),
            s.heading_rad.to_degrees(),
            s.lift_coefficient,
            s.bank_rad.to_degrees(),
            s.load_factor,
            s.energy_air_j,
        ];
        for (i, value) in row.into_iter().enumerate() {
            let separator = if i == 0 { "" } else { "," };
            let _ = write!(
                out,
                "{separator}{}",
                soar_scenario::output::CsvNumber(value)
            );
        }
        out.push('\n');
    }
    out
}

/// The controller period of the replay, s: the scenario's fixed step (so that a period is a
/// whole number of steps), else 0.01 s (assumed: 1 % of the fastest soaring cycle's quarter).
fn replay_period_s(loaded: &LoadedScenario) -> f64 {
    match loaded.scenario.integrator {
        soar_dynamics::IntegratorSpec::Rk4 { dt_s }
        | soar_dynamics::IntegratorSpec::Euler { dt_s } => dt_s,
        _ => 0.01,
    }
}

/// The periods `soar run optimal.ron` flies by default: the summary judges a run sustained
/// over at least four complete cycles, and its cycle detection (from one lowest point to the
/// next) counts fewer cycles than periods flown (measured: six periods of Zhao's loop give five
/// complete cycles, of Sachs' weave three; eight give Sachs the four, test
/// `the_optimum_replays_in_soars_runner_and_is_sustained`).
pub const DEFAULT_REPLAY_PERIODS: u32 = 8;

/// How far beyond the optimum's own extremes the replay's stops sit: the floor by the height
/// closure tolerance (1 % of the swing + 0.1 m), the load factor by 20 %, and the stall speed
/// by 10 % of the optimum's lowest airspeed (assumed: a tracker's corrections, and the
/// open-loop energy replay's drift, stay inside; with 5 % the energy replays of Barnes'
/// albatross ended on the load-factor stop in their last seconds).
const REPLAY_LOAD_MARGIN: f64 = 1.2;
const REPLAY_STALL_MARGIN: f64 = 0.9;

/// `to` relative to the folder `from_dir` (both made absolute), e.g. `../aircraft-data/x.ron`;
/// `to` as given when they share no root.
pub fn relative_path(from_dir: &Path, to: &Path) -> PathBuf {
    let (Ok(from), Ok(to_abs)) = (std::path::absolute(from_dir), std::path::absolute(to)) else {
        return to.to_owned();
    };
    let from: Vec<_> = from.components().collect();
    let target: Vec<_> = to_abs.components().collect();
    let common = from.iter().zip(&target).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return to_abs;
    }
    let mut out = PathBuf::new();
    for _ in common..from.len() {
        out.push("..");
    }
    for c in &target[common..] {
        out.push(c.as_os_str());
    }
    out
}

/// optimal.ron as a scenario, built from the scenario as loaded (every `--set` applied, any
/// wind and airframe): the point mass flying the optimum from its start in the scaled wind
/// `k·W`, for `periods` periods — tracked in closed loop by the `OptimalCycle` controller with
/// the optimum as its tabulated reference (a soaring cycle is unstable, so open-loop controls
/// drift off it within a few periods), or, for the energy objective (not periodic in
/// airspeed), its controls replayed open loop for one period. The airframe path is relative to
/// `ron_path`'s folder, so the folder can be moved with its airframe.
pub fn replay_scenario(
    loaded: &LoadedScenario,
    problem: &Problem,
    solution: &Solution,
    periods: u32,
    ron_path: &Path,
) -> Scenario {
    let mut scenario = loaded.scenario.clone();
    let history = &solution.history;
    let start = history.first().copied().unwrap_or(soar_trajopt::Sample {
        t_s: 0.0,
        position_ned_m: [0.0; 3],
        airspeed_mps: 0.0,
        flight_path_rad: 0.0,
        heading_rad: 0.0,
        lift_coefficient: 0.0,
        bank_rad: 0.0,
        load_factor: 0.0,
        ground_speed_mps: 0.0,
        energy_air_j: 0.0,
    });
    let folder = ron_path.parent().unwrap_or_else(|| Path::new("."));
    scenario.airframe = relative_path(folder, &loaded.airframe_path);
    scenario.description = format!(
        "Written by `soar optimize {}`: the optimal cycle ({}, k = {}) flown by the point mass \
         from the optimal start. {}",
        loaded.path.display(),
        solution.objective.name(),
        ron_float(solution.wind_scale),
        loaded.scenario.description
    );
    if solution.wind_scale != 1.0
        && let Some(wind) = scaled_wind(&loaded.scenario.wind, solution.wind_scale)
    {
        scenario.wind = wind;
    }
    let energy = matches!(solution.objective, Objective::Energy);
    let controller = if energy {
        PointMassControllerSpec::Table(TabulatedPointMassSpec {
            time_s: history.iter().map(|s| s.t_s).collect(),
            lift_coefficient: history.iter().map(|s| s.lift_coefficient).collect(),
            bank_rad: history.iter().map(|s| s.bank_rad).collect(),
            cycle_period_s: Some(solution.period_s),
            period_s: replay_period_s(loaded),
        })
    } else {
        let density = |h: f64| match &problem.air {
            soar_trajopt::Air::ConstantDensity { density_kg_m3 } => *density_kg_m3,
            soar_trajopt::Air::Atmosphere(m) => {
                soar_atmosphere::Atmosphere::state(m, h).density_kg_m3
            }
        };
        // The last sample is the first one period later: a reference holds one period.
        let samples = &history[..history.len().saturating_sub(1).max(1).min(history.len())];
        let column = |f: &dyn Fn(&soar_trajopt::Sample) -> f64| samples.iter().map(f).collect();
        let reference = TabulatedReference {
            period_s: solution.period_s,
            time_s: column(&|s| s.t_s),
            height_m: column(&|s| -s.position_ned_m[2]),
            airspeed_mps: column(&|s| s.airspeed_mps),
            flight_path_rad: column(&|s| s.flight_path_rad),
            heading_rad: column(&|s| s.heading_rad),
            lift_coefficient: column(&|s| s.lift_coefficient),
            bank_rad: column(&|s| s.bank_rad),
            load_factor: column(&|s| s.load_factor),
            density_kg_m3: column(&|s| density(-s.position_ned_m[2])),
        };
        let objective = match solution.objective {
            Objective::Progress { bearing_deg } => {
                CycleObjective::Progress(bearing_deg.rem_euclid(360.0))
            }
            _ => CycleObjective::MinWind,
        };
        PointMassControllerSpec::OptimalCycle(Box::new(OptimalCycleSpec {
            objective,
            lowest_altitude_m: problem.limits.floor_height_m,
            wingtip_clearance: problem.limits.wingtip_clearance,
            lift_margin: Some(0.0),
            // The reference was solved within the problem's bank limit: ten degrees more (the
            // tracker's own margin, soar-guidance's BANK_MARGIN_DEG) to correct with.
            bank_max_deg: (solution.bank_max_rad.to_degrees() + 10.0).clamp(20.0, 85.0),
            powered_duration_s: 0.0,
            powered_throttle: 0.0,
            gains: TrackingGains::default(),
            preview_s: None,
            autopilot: None,
            alpha_max_rad: None,
            // The tracker's default rate, 50 Hz.
            period_s: 0.02,
            reference: Some(reference),
        }))
    };
    scenario.model = ModelSpec::PointMass { controller };
    scenario.duration_s = solution.period_s * f64::from(if energy { 1 } else { periods.max(1) });
    scenario.initial.north_m = start.position_ned_m[0];
    scenario.initial.east_m = start.position_ned_m[1];
    scenario.initial.altitude_m = -start.position_ned_m[2];
    scenario.initial.airspeed_mps = start.airspeed_mps;
    scenario.initial.heading_deg = start.heading_rad.to_degrees().rem_euclid(360.0);
    scenario.initial.flight_path_deg = start.flight_path_rad.to_degrees();
    let stop = &mut scenario.stop;
    let swing = solution.altitude_max_m - solution.altitude_min_m;
    stop.ground_height_m = problem.limits.floor_height_m - (0.01 * swing + 0.1);
    stop.wingtip_contact = stop.wingtip_contact && problem.limits.wingtip_clearance;
    if let Some(limit) = stop.max_load_factor {
        stop.max_load_factor = Some(limit.max(REPLAY_LOAD_MARGIN * solution.load_factor_max));
    }
    let weight = problem.aircraft.mass_kg * problem.gravity_mps2;
    let rho = match &problem.air {
        soar_trajopt::Air::ConstantDensity { density_kg_m3 } => *density_kg_m3,
        soar_trajopt::Air::Atmosphere(m) => {
            soar_atmosphere::Atmosphere::state(m, solution.altitude_max_m).density_kg_m3
        }
    };
    let stall_1g = (2.0 * weight
        / (rho * problem.aircraft.wing_area_m2 * problem.aircraft.polar.cl_max))
        .sqrt();
    if stall_1g.is_finite() && stall_1g > 0.0 {
        stop.stall_speed_factor = stop
            .stall_speed_factor
            .min(REPLAY_STALL_MARGIN * solution.airspeed_min_mps / stall_1g);
    }
    scenario
}

/// optimal.ron's text: [`replay_scenario`] as RON, with a first line saying what it is.
///
/// # Errors
/// [`ScenarioError::Invalid`] when the scenario cannot be written as RON.
pub fn replay_scenario_text(
    loaded: &LoadedScenario,
    scenario: &Scenario,
) -> Result<String, ScenarioError> {
    // The scenario format's own extensions (soar_scenario::parse::options): `LinearGradient(…)`
    // for a newtype variant, a bare value for `Some`.
    let body = soar_scenario::parse::options()
        .to_string_pretty(
            scenario,
            ron::ser::PrettyConfig::default()
                .extensions(ron::extensions::Extensions::empty())
                .struct_names(false),
        )
        .map_err(|e| ScenarioError::invalid(&loaded.path, "optimal.ron", e.to_string()))?;
    Ok(format!(
        "// Written by `soar optimize {}`: the optimal cycle flown by the point mass from the\n\
         // optimal start (`soar run` this file).\n{body}\n",
        loaded.path.display()
    ))
}

/// Flies `optimal.ron` (its text, as if at `path`) in soar's runner and measures how it closes
/// after one period; returns the replay as loaded (for its outputs), its run and the closure.
///
/// # Errors
/// [`ScenarioError`] when the replay scenario does not load or build.
pub fn replay(
    text: &str,
    path: &Path,
    period_s: f64,
) -> Result<(LoadedScenario, soar_scenario::RunResult, ReplayClosure), ScenarioError> {
    let replayed = load_scenario_str(text, path, &[])?;
    let result = soar_scenario::run(&replayed, &RunOptions::default())?;
    let first = result.trajectory.first();
    let after_one = result.trajectory.iter().min_by(|a, b| {
        (a.t_s - period_s)
            .abs()
            .total_cmp(&(b.t_s - period_s).abs())
    });
    let closure = match (first, after_one) {
        (Some(a), Some(b)) => ReplayClosure {
            end_reason: result.summary.end_reason.name(),
            sustained: result.summary.sustained,
            height_m: (b.altitude_m - a.altitude_m).abs(),
            airspeed_mps: (b.airspeed_mps - a.airspeed_mps).abs(),
            energy_change_j: b.energy_air_j - a.energy_air_j,
            periods: result.summary.sim_time_s / period_s,
        },
        _ => ReplayClosure {
            end_reason: result.summary.end_reason.name(),
            sustained: false,
            height_m: f64::NAN,
            airspeed_mps: f64::NAN,
            energy_change_j: f64::NAN,
            periods: 0.0,
        },
    };
    Ok((replayed, result, closure))
}

/// One member of a family: the parameter's value and its optimum (or why none).
#[derive(Debug)]
pub struct FamilyMember {
    /// The parameter's value.
    pub value: f64,
    /// The optimum's report, or the error.
    pub outcome: Result<OptimalReport, OptimizeError>,
}

/// A family of optima over one parameter (`--param PATH=A..B:S`): each member's scenario is the
/// file with `PATH=value` spliced in, solved warm from its converged neighbour (cold for the
/// first, and after a member that failed). `progress` sees each member as it is done.
///
/// # Errors
/// [`ScenarioError`] when the file cannot be read; each member's own errors are in its outcome.
pub fn family(
    path: &Path,
    base: &[Override],
    range: &crate::sweep::ParamRange,
    request: &OptimizeRequest,
    progress: &mut dyn FnMut(&FamilyMember),
) -> Result<Vec<FamilyMember>, ScenarioError> {
    let text = soar_aero::read_text_file(path).map_err(|source| ScenarioError::Read {
        path: path.to_owned(),
        source,
    })?;
    // The parameter's path is checked before any solve, as `soar sweep` checks it: a misspelt
    // path is the user's input error, not one member's failure after minutes of solving.
    let member_overrides = |value: f64| {
        let mut overrides = base.to_vec();
        overrides.push(Override {
            path: range.path.split('.').map(str::to_owned).collect(),
            value: ron_float(value),
        });
        overrides
    };
    if let Some(first) = range.values().first() {
        load_scenario_str(&text, path, &member_overrides(*first))?;
    }
    let mut members = Vec::new();
    let mut previous: Option<Solution> = None;
    for value in range.values() {
        let outcome = load_scenario_str(&text, path, &member_overrides(value))
            .map_err(OptimizeError::from)
            .and_then(|loaded| {
                let solution = optimize(&loaded, request, previous.as_ref())?;
                let report = OptimalReport::new(&loaded, &solution);
                previous = solution.converged.then_some(solution);
                Ok(report)
            });
        if outcome.is_err() {
            previous = None;
        }
        let member = FamilyMember { value, outcome };
        progress(&member);
        members.push(member);
    }
    Ok(members)
}

/// The columns of `family.csv` after the parameter's.
pub const FAMILY_COLUMNS: [&str; 25] = [
    "objective",
    "converged",
    "wind_scale",
    "wind_reference_field",
    "wind_reference_value",
    "period_s",
    "altitude_min_m",
    "altitude_max_m",
    "airspeed_min_mps",
    "airspeed_max_mps",
    "lift_coefficient_max",
    "load_factor_max",
    "bank_max_deg",
    "net_velocity_n_mps",
    "net_velocity_e_mps",
    "net_velocity_d_mps",
    "net_upwind_mps",
    "net_crosswind_mps",
    "energy_gain_per_cycle_j",
    "nodes",
    "iterations",
    "solve_time_s",
    "closure_height_m",
    "closure_airspeed_mps",
    "error",
];

/// `family.csv`: one row per member, the parameter's path as the first column's name, then
/// [`FAMILY_COLUMNS`] in full precision (shortest round-trip text: the closure errors and
/// gradients are far below trajectory.csv's six decimals) (an `error` cell, quoted, for a member without a verified optimum).
pub fn family_csv(parameter: &str, members: &[FamilyMember]) -> String {
    let mut out = format!("{parameter},{}\n", FAMILY_COLUMNS.join(","));
    let number = |v: f64| ron_float(v);
    let option = |v: Option<f64>| v.map_or(String::new(), number);
    for m in members {
        let mut cells = vec![number(m.value)];
        match &m.outcome {
            Ok(r) => {
                cells.extend([
                    r.objective.clone(),
                    r.converged.to_string(),
                    number(r.wind_scale),
                    r.wind_reference_field.clone().unwrap_or_default(),
                    option(r.wind_reference_value),
                    number(r.period_s),
                    number(r.altitude_min_m),
                    number(r.altitude_max_m),
                    number(r.airspeed_min_mps),
                    number(r.airspeed_max_mps),
                    number(r.lift_coefficient_max),
                    number(r.load_factor_max),
                    number(r.bank_max_deg),
                    number(r.net_velocity_ned_mps[0]),
                    number(r.net_velocity_ned_mps[1]),
                    number(r.net_velocity_ned_mps[2]),
                    number(r.net_upwind_mps),
                    number(r.net_crosswind_mps),
                    number(r.energy_gain_per_cycle_j),
                    r.nodes.to_string(),
                    r.iterations.to_string(),
                    number(r.solve_time_s),
                    option(r.closure_error.height_m),
                    option(r.closure_error.airspeed_mps),
                    "\"\"".to_owned(),
                ]);
            }
            Err(error) => {
                cells.extend(std::iter::repeat_n(String::new(), FAMILY_COLUMNS.len() - 1));
                let message = error.to_string().replace('"', "'").replace('\n', " ");
                cells.push(format!("\"{message}\""));
            }
        }
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}
