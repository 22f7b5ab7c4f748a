//! The result of a solve: summary figures, closure errors, the time history and the collocated
//! trajectory for warm starts.

use serde::{Deserialize, Serialize};
use soar_atmosphere::WindModel;

use crate::model::Equations;
use crate::problem::{Objective, Problem};
use crate::transcription::Collocation;
use crate::verify::ClosureError;

/// Which parameter of the wind model `k` scales, and its scaled value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WindReference {
    /// Field path in the wind model, e.g. `gradient_per_s` or `w20_mps`.
    pub field: String,
    /// `k ×` the model's value of that field.
    pub value: f64,
}

impl WindReference {
    pub(crate) fn of(wind: &WindModel, k: f64) -> Option<Self> {
        let (field, v) = match wind {
            WindModel::Uniform(m) => ("speed_mps", m.spec().speed_mps),
            WindModel::LinearGradient(m) => ("gradient_per_s", m.spec().gradient_per_s),
            WindModel::LogarithmicShear(m) => ("w20_mps", m.w20_mps()),
            WindModel::PowerLaw(m) => ("reference_speed_mps", m.spec().reference_speed_mps),
            _ => return None,
        };
        Some(Self {
            field: field.into(),
            value: k * v,
        })
    }
}

/// One point of the optimal time history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time from the start of the cycle, s.
    pub t_s: f64,
    /// Position, NED, m.
    pub position_ned_m: [f64; 3],
    /// Airspeed, m/s.
    pub airspeed_mps: f64,
    /// Air-relative flight-path angle, rad.
    pub flight_path_rad: f64,
    /// Air-relative heading, rad (unwrapped).
    pub heading_rad: f64,
    /// Lift coefficient.
    pub lift_coefficient: f64,
    /// Bank angle, rad.
    pub bank_rad: f64,
    /// Normal load factor L/(m·g).
    pub load_factor: f64,
    /// Ground speed, m/s.
    pub ground_speed_mps: f64,
    /// Air-relative energy m·g·h + ½·m·V², J.
    pub energy_air_j: f64,
}

/// One mesh of the refinement sequence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeshStep {
    /// Intervals N.
    pub intervals: usize,
    /// Objective value on this mesh (physical units, see [`Solution::objective_value`]).
    pub objective_value: f64,
    /// SQP iterations on this mesh.
    pub iterations: usize,
    /// Whether the solver converged on this mesh.
    pub converged: bool,
    /// How the solver ended on this mesh.
    pub status: crate::solver::Status,
}

/// One solve of a continuation (the cold start, an easier neighbour, the warm finish): what it
/// did and how it ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stage {
    /// What this stage solved.
    pub name: String,
    /// Its mesh sequence.
    pub meshes: Vec<MeshStep>,
    /// Its solver iterations.
    pub iterations: usize,
    /// Its wall time, s.
    pub time_s: f64,
    /// Whether it ended converged and verified.
    pub converged: bool,
    /// How it ended, in words.
    pub message: String,
}

/// An optimal (or last) cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// What was optimised.
    pub objective: Objective,
    /// The objective in physical units: k for min-wind, the mean ground velocity along the
    /// bearing (m/s) for progress, the energy gain per cycle (J) for energy.
    pub objective_value: f64,
    /// NLP converged on the final mesh, the mesh criterion met, and the forward-integration
    /// closure errors within [`Solution::closure_tolerance`].
    pub converged: bool,
    /// What happened, in words.
    pub message: String,
    /// Wind scale k.
    pub wind_scale: f64,
    /// The scaled wind parameter, when the model has one.
    pub wind_reference: Option<WindReference>,
    /// Period, s.
    pub period_s: f64,
    /// Lowest height (CG), m.
    pub altitude_min_m: f64,
    /// Highest height, m.
    pub altitude_max_m: f64,
    /// Lowest airspeed, m/s.
    pub airspeed_min_mps: f64,
    /// Highest airspeed, m/s.
    pub airspeed_max_mps: f64,
    /// Largest lift coefficient.
    pub lift_coefficient_max: f64,
    /// Largest load factor.
    pub load_factor_max: f64,
    /// Largest |bank|, rad.
    pub bank_max_rad: f64,
    /// Mean ground velocity over the cycle, NED, m/s.
    pub net_velocity_ned_mps: [f64; 3],
    /// Its component towards where the wind comes from, m/s.
    pub net_upwind_mps: f64,
    /// Its component 90° right of downwind (clockwise from where the wind blows towards, seen
    /// from above), m/s — summary.json's convention.
    pub net_crosswind_mps: f64,
    /// Air-relative energy gained over the cycle, J (0 for a periodic cycle up to tolerance).
    pub energy_gain_per_cycle_j: f64,
    /// Collocation points (nodes and midpoints), 2N + 1.
    pub nodes: usize,
    /// Solver iterations over all meshes and stages.
    pub iterations: usize,
    /// Wall time of the whole solve, every stage of a continuation included, s.
    pub solve_time_s: f64,
    /// The solves that led here (one, or a continuation's stages), in order.
    pub stages: Vec<Stage>,
    /// Forward-integration closure error per closed state.
    pub closure_error: ClosureError,
    /// The tolerance each closure error must meet.
    pub closure_tolerance: ClosureError,
    /// The mesh sequence.
    pub meshes: Vec<MeshStep>,
    /// Time history at nodes and midpoints.
    pub history: Vec<Sample>,
    /// The collocated trajectory (warm starts).
    pub collocation: Collocation,
}

/// Summary figures of a collocated trajectory.
pub(crate) fn summarise(
    problem: &Problem,
    eq: &Equations,
    d: &Collocation,
) -> (Vec<Sample>, SummaryFigures) {
    let n = d.intervals();
    let mut pts = Vec::with_capacity(2 * n + 1);
    for i in 0..=n {
        pts.push((i as f64 / n as f64, d.x[i], d.u[i]));
        if i < n {
            pts.push((
                (i as f64 + 0.5) / n as f64,
                d.midpoint_state(eq, i),
                d.um[i],
            ));
        }
    }
    let history: Vec<Sample> = pts
        .iter()
        .map(|&(tau, x, u)| {
            let f = eq.rates(&x, &u, d.k);
            Sample {
                t_s: tau * d.period_s,
                position_ned_m: [x[0], x[1], -x[2]],
                airspeed_mps: x[3],
                flight_path_rad: x[4],
                heading_rad: x[5],
                lift_coefficient: u[0],
                bank_rad: u[1],
                load_factor: eq.load_factor(x[2], x[3], u[0]),
                ground_speed_mps: (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt(),
                energy_air_j: eq.energy_j(x[2], x[3]),
            }
        })
        .collect();
    let fold = |g: &dyn Fn(&Sample) -> f64, max: bool| {
        history.iter().map(g).fold(
            if max {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            },
            |a, b| if max { a.max(b) } else { a.min(b) },
        )
    };
    let (x0, xn) = (d.x[0], d.x[n]);
    let net = [
        (xn[0] - x0[0]) / d.period_s,
        (xn[1] - x0[1]) / d.period_s,
        0.0,
    ];
    let [dn, de] = eq.downwind;
    let figures = SummaryFigures {
        altitude_min_m: fold(&|s| -s.position_ned_m[2], false),
        altitude_max_m: fold(&|s| -s.position_ned_m[2], true),
        airspeed_min_mps: fold(&|s| s.airspeed_mps, false),
        airspeed_max_mps: fold(&|s| s.airspeed_mps, true),
        lift_coefficient_max: fold(&|s| s.lift_coefficient, true),
        load_factor_max: fold(&|s| s.load_factor, true),
        bank_max_rad: fold(&|s| s.bank_rad.abs(), true),
        net_velocity_ned_mps: net,
        net_upwind_mps: -(net[0] * dn + net[1] * de),
        // 90° right of downwind (d rotated clockwise seen from above: (−d_e, d_n) in NED),
        // the convention of soar-scenario's summary.json.
        net_crosswind_mps: -net[0] * de + net[1] * dn,
        energy_gain_per_cycle_j: eq.energy_j(xn[2], xn[3]) - eq.energy_j(x0[2], x0[3]),
        airspeed_mean_mps: history.iter().map(|s| s.airspeed_mps).sum::<f64>()
            / history.len() as f64,
    };
    let _ = problem;
    (history, figures)
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct SummaryFigures {
    pub(crate) altitude_min_m: f64,
    pub(crate) altitude_max_m: f64,
    pub(crate) airspeed_min_mps: f64,
    pub(crate) airspeed_max_mps: f64,
    pub(crate) lift_coefficient_max: f64,
    pub(crate) load_factor_max: f64,
    pub(crate) bank_max_rad: f64,
    pub(crate) net_velocity_ned_mps: [f64; 3],
    pub(crate) net_upwind_mps: f64,
    pub(crate) net_crosswind_mps: f64,
    pub(crate) energy_gain_per_cycle_j: f64,
    pub(crate) airspeed_mean_mps: f64,
}
