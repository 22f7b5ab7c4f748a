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

use serde::Serialize;
use soar_scenario::overrides::{Override, apply_overrides, ron_float};
use soar_scenario::{LoadedScenario, RunOptions, ScenarioError, load_scenario_str};
use soar_trajopt::{ClosureError, Objective, Solution};

/// The scenario-to-problem mapping and the solve, shared with the pipeline's tracking
/// controllers (soar-scenario's `optimal` module).
pub use soar_scenario::optimal::{
    DEFAULT_LOAD_FACTOR_RANGE, OptimizeError, OptimizeRequest, optimize, problem, solve_options,
    wind_reference,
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
    /// Its component 90° right of upwind, m/s.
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
    /// The replay in soar's runner (`optimal.ron`, one period): how far it ends from its start.
    pub replay: Option<ReplayClosure>,
}

/// How far `soar run optimal.ron` ends from where it started, after one period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReplayClosure {
    /// Why the replay ended (`completed` unless it hit the ground or a limit).
    pub end_reason: &'static str,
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

/// The `--set` overrides that turn `loaded`'s file into `optimal.ron`.
pub fn replay_overrides(loaded: &LoadedScenario, solution: &Solution) -> Vec<Override> {
    let history = &solution.history;
    let list = |f: &dyn Fn(&soar_trajopt::Sample) -> f64| {
        let cells: Vec<String> = history.iter().map(|s| ron_float(f(s))).collect();
        format!("[{}]", cells.join(", "))
    };
    let controller = format!(
        "PointMass(controller: Table(time_s: {}, lift_coefficient: {}, bank_rad: {}, \
         cycle_period_s: {}, period_s: {}))",
        list(&|s| s.t_s),
        list(&|s| s.lift_coefficient),
        list(&|s| s.bank_rad),
        ron_float(solution.period_s),
        ron_float(replay_period_s(loaded))
    );
    // A solution always has its start (the collocation's first node); an empty history would
    // be a solver bug, replayed here as a start at rest rather than a panic.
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
    let airframe =
        std::path::absolute(&loaded.airframe_path).unwrap_or_else(|_| loaded.airframe_path.clone());
    let set = |path: &str, value: String| Override {
        path: path.split('.').map(str::to_owned).collect(),
        value,
    };
    let mut overrides = vec![
        set("airframe", format!("{:?}", airframe.display().to_string())),
        set("model", controller),
        set("duration_s", ron_float(solution.period_s)),
        set("initial.north_m", ron_float(start.position_ned_m[0])),
        set("initial.east_m", ron_float(start.position_ned_m[1])),
        set("initial.altitude_m", ron_float(-start.position_ned_m[2])),
        set("initial.airspeed_mps", ron_float(start.airspeed_mps)),
        set(
            "initial.heading_deg",
            ron_float(start.heading_rad.to_degrees()),
        ),
        set(
            "initial.flight_path_deg",
            ron_float(start.flight_path_rad.to_degrees()),
        ),
    ];
    // The optimum touches its floor and its load-factor bound: the replay's stop conditions sit
    // just beyond them (by the closure tolerance of the height, 1 % of the swing + 0.1 m, and by
    // 5 % of the load factor, assumed), so that flying exactly the optimum is not a stop.
    let stop = &loaded.scenario.stop;
    let swing = solution.altitude_max_m - solution.altitude_min_m;
    overrides.push(set(
        "stop.ground_height_m",
        ron_float(stop.ground_height_m - (0.01 * swing + 0.1)),
    ));
    if stop.max_load_factor.is_some() {
        overrides.push(set(
            "stop.max_load_factor",
            ron_float(
                stop.max_load_factor
                    .unwrap_or(0.0)
                    .max(1.05 * solution.load_factor_max),
            ),
        ));
    }
    if solution.wind_scale != 1.0
        && let Some((field, value)) = wind_reference(&loaded.scenario.wind, solution.wind_scale)
    {
        overrides.push(set(&field, ron_float(value)));
    }
    overrides
}

/// `optimal.ron`'s text: the scenario file with the replay's overrides spliced in (its comments
/// and layout kept), and a first line saying what it is.
///
/// # Errors
/// [`ScenarioError`] when the file cannot be read or an override does not apply.
pub fn replay_scenario_text(
    loaded: &LoadedScenario,
    solution: &Solution,
) -> Result<String, ScenarioError> {
    let text = std::fs::read_to_string(&loaded.path).map_err(|source| ScenarioError::Read {
        path: loaded.path.clone(),
        source,
    })?;
    let spliced =
        apply_overrides(&text, &replay_overrides(loaded, solution)).map_err(|source| {
            ScenarioError::Override {
                path: loaded.path.clone(),
                source,
            }
        })?;
    Ok(format!(
        "// Written by `soar optimize {}`: the optimal cycle ({}, k = {}), flown open loop by the\n\
         // point mass from the optimal start for one period (`soar run` this file).\n{spliced}",
        loaded.path.display(),
        solution.objective.name(),
        ron_float(solution.wind_scale)
    ))
}

/// Flies `optimal.ron` (its text, as if at `path`) in soar's runner and measures how it closes.
///
/// # Errors
/// [`ScenarioError`] when the replay scenario does not load or build.
pub fn replay(
    text: &str,
    path: &Path,
) -> Result<(soar_scenario::RunResult, ReplayClosure), ScenarioError> {
    let replayed = load_scenario_str(text, path, &[])?;
    let result = soar_scenario::run(&replayed, &RunOptions::default())?;
    let (first, last) = (result.trajectory.first(), result.trajectory.last());
    let closure = match (first, last) {
        (Some(a), Some(b)) => ReplayClosure {
            end_reason: result.summary.end_reason.name(),
            height_m: (b.altitude_m - a.altitude_m).abs(),
            airspeed_mps: (b.airspeed_mps - a.airspeed_mps).abs(),
            energy_change_j: b.energy_air_j - a.energy_air_j,
        },
        _ => ReplayClosure {
            end_reason: result.summary.end_reason.name(),
            height_m: f64::NAN,
            airspeed_mps: f64::NAN,
            energy_change_j: f64::NAN,
        },
    };
    Ok((result, closure))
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
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
        path: path.to_owned(),
        source,
    })?;
    let mut members = Vec::new();
    let mut previous: Option<Solution> = None;
    for value in range.values() {
        let mut overrides = base.to_vec();
        overrides.push(Override {
            path: range.path.split('.').map(str::to_owned).collect(),
            value: ron_float(value),
        });
        let outcome = load_scenario_str(&text, path, &overrides)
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
