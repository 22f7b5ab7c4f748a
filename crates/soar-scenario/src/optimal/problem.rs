//! The scenario → problem mapping: the airframe, air, gravity and wind of a loaded scenario,
//! its stop conditions, `optimize` section and `OptimalCycle` tracker as soar-trajopt's
//! [`Problem`], and the wind scaled by the optimum's factor.

use std::path::Path;

use soar_atmosphere::WindModel;
use soar_dynamics::PointMassModel;
use soar_trajopt::{Air, Aircraft, Closure, Limits, Objective, Problem, Turn};

use soar_guidance::{
    CycleObjective, CycleRequest, OptimalCycleSpec, PointMassControllerSpec, SIX_DOF_LIFT_MARGIN,
    SixDofControllerSpec, SixDofLift,
};

use crate::schema::{ModelSpec, OptimizeObjective, OptimizeSpec, OptimizeTurn};
use crate::{LoadedScenario, ScenarioError};

use super::*;

/// The effective `optimize` section: the scenario's, with the request's overrides.
pub(super) fn effective_spec(loaded: &LoadedScenario, request: &OptimizeRequest) -> OptimizeSpec {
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
pub(super) fn wind_from_deg(wind: &WindModel) -> Option<f64> {
    Some(match wind {
        WindModel::Uniform(m) => m.spec().from_deg,
        WindModel::LinearGradient(m) => m.spec().from_deg,
        WindModel::LogarithmicShear(m) => m.spec().from_deg,
        WindModel::PowerLaw(m) => m.spec().from_deg,
        _ => return None,
    })
}

pub(super) fn objective(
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
pub(super) fn shortest_period_s(model: &PointMassModel, scenario: &crate::Scenario) -> f64 {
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
pub(super) fn tracker_spec(loaded: &LoadedScenario) -> Option<(&OptimalCycleSpec, bool)> {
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
pub(super) fn tracker_request(loaded: &LoadedScenario) -> Option<CycleRequest> {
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
pub(super) fn apply_cycle_request(
    limits: &mut Limits,
    aircraft: &mut Aircraft,
    cycle: &CycleRequest,
) {
    limits.floor_height_m = cycle.lowest_altitude_m;
    limits.wingtip_clearance = cycle.wingtip_clearance;
    limits.bank_max_rad = limits.bank_max_rad.min(cycle.bank_max_rad);
    if let Some(cl_max) = cycle.lift_coefficient_max {
        aircraft.polar.cl_max = aircraft.polar.cl_max.min(cl_max);
    }
}

/// The tracker's objective as the optimizer's.
pub(super) fn cycle_objective(objective: CycleObjective) -> OptimizeObjective {
    match objective {
        CycleObjective::MinWind => OptimizeObjective::MinWind,
        CycleObjective::Upwind => OptimizeObjective::Upwind,
        CycleObjective::Crosswind => OptimizeObjective::Crosswind,
        CycleObjective::Downwind => OptimizeObjective::Downwind,
        CycleObjective::Progress(bearing) => OptimizeObjective::Progress(bearing),
    }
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
pub(super) fn wind_needed(wind: &WindModel, k: f64) -> String {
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
