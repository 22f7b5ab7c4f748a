//! Closing a scheduled maneuver into a periodic cycle (`soar periodic`).
//!
//! Barnes (2015) tunes his schedules "by trial and error until the trajectory meets the various
//! constraints, such as … maintaining the energy balance". In inverse mode the schedule fixes
//! γ(t) and ψ(t); what it leaves free is how the airspeed and the height evolve. A cycle is
//! periodic — energy closed, height closed, repeatable indefinitely — when one cycle's return map
//! takes the start back to itself:
//!
//! ```text
//! h(t_c) − h(0) = 0,   V(t_c) − V(0) = 0,
//! ```
//!
//! two equations, solved here for two unknowns: the initial height `h(0)` (where in the wind
//! gradient the cycle sits, which sets the energy it gains) and the mean `m` of the flight-path
//! schedule (which sets its net climb). The airspeed at the start and every other schedule
//! parameter stay as the scenario gives them. Newton's method with a forward-difference Jacobian
//! (each evaluation one cycle of the scenario's own runner, integrator and stop conditions
//! switched off but the ground) and a step limited to 1 m and 0.02 rad. γ(0) and ψ(0) of the
//! initial condition are set to the schedule's values, so the run starts on the schedule.
//!
//! **Bank schedules** (γ(τ), φ(τ): the talk's snaking upwind) leave the heading free too: it
//! integrates ψ̇ = tan φ (V γ̇ + g cos γ) / (V cos γ) and closes only if the bank's mean is right.
//! For them a third equation and unknown are added,
//!
//! ```text
//! ψ(t_c) − ψ(0) = 0   for the bank schedule's mean m_φ,
//! ```
//!
//! with a step limit of 0.02 rad on m_φ too. ψ(0) is then not the schedule's but the scenario's
//! `initial.heading_deg`: with the wind varying with height, it sets the direction the cycle
//! travels relative to the wind.
//!
//! **Closing on the airspeed.** In a linear gradient (`LinearGradient`, below its top) the wind's
//! gradient, and with it the energy a cycle gains, is the same at every height: the start height
//! does nothing and the return map is singular in it. [`CloseOn::Airspeed`] (`soar periodic
//! --close-on airspeed`) keeps the scenario's start height and solves for the start airspeed
//! `V(0)` and the flight-path mean instead (Zhao's linear-shear loop), with a step limit of
//! 1 m/s.
//!
//! **Limits.** A schedule fixes γ(t) and ψ(t) whatever lift that takes; the inverse mode solves
//! for the CL, unclamped. While Newton iterates, trial cycles may need any CL (the runner's
//! `stop.lift_limit` is set to `Flag`), but the cycle found is only called closed when, over the
//! drift check's cycles, its CL stays within the airframe's polar (`cl_min..=cl_max`) and its load
//! factor within the scenario's `stop.max_load_factor`; otherwise [`PeriodicCycle::closed`] is
//! false and [`PeriodicCycle::not_closed_reason`] says which limit it passed, by how much and
//! when. The largest CL and load factor and the lowest height are reported either way.
//!
//! The closure assumes a wind that varies with height only and not with time (every shipped
//! profile but Dryden turbulence): then the horizontal position does not matter, and a cycle
//! closed in (h, V) repeats exactly. A closed cycle can still be unstable (errors then grow by the
//! return map's eigenvalue each cycle); [`PeriodicCycle::drift_after`] reports how far the height
//! and airspeed have moved after the requested number of cycles.

use serde::Serialize;

use soar_atmosphere::WindField;
use soar_guidance::{
    HeadingReference, LateralAngle, LateralSchedule, ManeuverSchedule, PointMassControllerSpec,
    wrap_pi,
};
use soar_scenario::schema::{LiftLimitAction, ModelSpec};
use soar_scenario::summary::RunSummary;
use soar_scenario::{LoadedScenario, RunOptions, ScenarioError, run};

/// The start variable solved for beside the flight-path mean (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CloseOn {
    /// The start height `initial.altitude_m` (where in a curved profile the cycle sits).
    #[default]
    Height,
    /// The start airspeed `initial.airspeed_mps` (for a linear gradient, where the height does
    /// nothing).
    Airspeed,
}

impl std::str::FromStr for CloseOn {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "height" => Ok(Self::Height),
            "airspeed" => Ok(Self::Airspeed),
            other => Err(format!("`{other}`: expected `height` or `airspeed`")),
        }
    }
}

impl CloseOn {
    /// Finite-difference increment, step limit per Newton iteration and unit of the variable
    /// (assumed: 1e-4 m or m/s, ~1e-5 of the quantities' scales, far above the run's round-off
    /// and far below their nonlinearity; 1 m or 1 m/s per step keeps Newton inside the region
    /// where one cycle's map is close to linear).
    fn newton(self) -> (f64, f64, &'static str) {
        match self {
            Self::Height => (1e-4, 1.0, "m"),
            Self::Airspeed => (1e-4, 1.0, "m/s"),
        }
    }

    /// What a start variable at or below zero means.
    fn lost(self) -> &'static str {
        match self {
            Self::Height => "Newton left the air (initial height",
            Self::Airspeed => "Newton stopped the bird (initial airspeed",
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Height => "h",
            Self::Airspeed => "V",
        }
    }
}

/// Most cycles of the drift check (assumed: ten thousand cycles show any drift a closed cycle
/// has; the run's length is this many periods).
pub const MAX_CHECK_CYCLES: u32 = 10_000;

/// Smallest closure tolerance, m and m/s (assumed: one cycle's round-off in height and airspeed
/// is about 1e-14 — 7e-15 m/s measured on the Barnes snaking cycle — so Newton cannot meet a
/// tolerance far below 1e-12, and would end after `max_iterations` blaming the scenario).
pub const MIN_TOLERANCE: f64 = 1e-12;

/// Newton's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicOptions {
    /// Residual at which the cycle counts as closed: height (m) and airspeed (m/s) each.
    pub tolerance: f64,
    /// Newton iterations before giving up.
    pub max_iterations: u32,
    /// Cycles flown from the closed start to measure the drift (≥ 1).
    pub check_cycles: u32,
    /// The start variable solved for beside the flight-path mean.
    pub close_on: CloseOn,
}

impl Default for PeriodicOptions {
    fn default() -> Self {
        Self {
            // Assumed: 1e-6 m and m/s, far below anything a plot shows and well above the
            // round-off of one RK4 cycle (~1e-10).
            tolerance: 1e-6,
            max_iterations: 30,
            check_cycles: 10,
            close_on: CloseOn::Height,
        }
    }
}

/// A cycle whose return map Newton closed, and whether the airframe can fly it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodicCycle {
    /// Whether the cycle is closed and flyable: the return map closes within the tolerance, and
    /// over the drift check's cycles the lift coefficient stays within the polar and the load
    /// factor within the scenario's `stop.max_load_factor`.
    pub closed: bool,
    /// Why a cycle whose return map closes is not called closed (`None` when it is).
    pub not_closed_reason: Option<String>,
    /// The start variable solved for beside the flight-path mean.
    pub closed_on: CloseOn,
    /// Cycle duration t_c, s.
    pub period_s: f64,
    /// The initial height, m (`initial.altitude_m`): solved for, or the scenario's when closing
    /// on the airspeed.
    pub initial_altitude_m: f64,
    /// The airspeed at the start, m/s (`initial.airspeed_mps`): the scenario's, or solved for when
    /// closing on the airspeed.
    pub initial_airspeed_mps: f64,
    /// The schedule's γ(0), degrees (`initial.flight_path_deg`).
    pub initial_flight_path_deg: f64,
    /// ψ(0), degrees clockwise from north (`initial.heading_deg`): the heading schedule's value,
    /// or the scenario's own for a bank schedule.
    pub initial_heading_deg: f64,
    /// The closed mean of the flight-path schedule, rad (`model.controller.flight_path.mean_rad`).
    pub flight_path_mean_rad: f64,
    /// Bank schedules only: the closed mean of the bank schedule, rad
    /// (`model.controller.lateral.mean_rad`).
    pub bank_mean_rad: Option<f64>,
    /// Residual height change over one cycle, m.
    pub residual_height_m: f64,
    /// Residual airspeed change over one cycle, m/s.
    pub residual_airspeed_mps: f64,
    /// Bank schedules only: residual heading change over one cycle, rad.
    pub residual_heading_rad: Option<f64>,
    /// Newton iterations taken.
    pub iterations: u32,
    /// Cycles flown for the drift check.
    pub drift_after: u32,
    /// Height change after `drift_after` cycles, m.
    pub drift_height_m: f64,
    /// Airspeed change after `drift_after` cycles, m/s.
    pub drift_airspeed_mps: f64,
    /// Bank schedules only: heading change after `drift_after` cycles, rad.
    pub drift_heading_rad: Option<f64>,
    /// Greatest lift coefficient over the `drift_after` cycles (the one the schedule needs).
    pub lift_coefficient_max: f64,
    /// The airframe's polar limits, `[cl_min, cl_max]`.
    pub lift_coefficient_range: [f64; 2],
    /// Greatest load factor over the `drift_after` cycles, g.
    pub max_load_factor: f64,
    /// Lowest height over the `drift_after` cycles, m.
    pub altitude_min_m: f64,
}

impl PeriodicCycle {
    /// The `--set` overrides that put the closed cycle into the scenario.
    pub fn overrides(&self) -> Vec<String> {
        let mut sets = vec![
            format!("initial.altitude_m={}", self.initial_altitude_m),
            format!("initial.airspeed_mps={}", self.initial_airspeed_mps),
            format!("initial.flight_path_deg={}", self.initial_flight_path_deg),
            format!("initial.heading_deg={}", self.initial_heading_deg),
            format!(
                "model.controller.flight_path.mean_rad={}",
                self.flight_path_mean_rad
            ),
        ];
        if let Some(bank_mean_rad) = self.bank_mean_rad {
            sets.push(format!("model.controller.lateral.mean_rad={bank_mean_rad}"));
        }
        sets
    }
}

/// The unknowns and what one cycle does to the start.
struct ReturnMap<'a> {
    base: &'a LoadedScenario,
    period_s: f64,
    heading_origin_rad: f64,
    /// A bank schedule: the heading is a third residual, the bank mean a third unknown.
    bank: bool,
    /// What `x[0]` is.
    close_on: CloseOn,
}

impl ReturnMap<'_> {
    /// The scenario with the unknowns `x = [h or V, m_γ, (m_φ)]` applied and γ(0) (and ψ(0) for
    /// a heading schedule) set from the schedule.
    fn scenario(&self, x: &[f64]) -> Result<LoadedScenario, ScenarioError> {
        let mut loaded = self.base.clone();
        let path = loaded.path.clone();
        match self.close_on {
            CloseOn::Height => loaded.scenario.initial.altitude_m = x[0],
            CloseOn::Airspeed => loaded.scenario.initial.airspeed_mps = x[0],
        }
        let ModelSpec::PointMass {
            controller: PointMassControllerSpec::Scheduled(config),
        } = &mut loaded.scenario.model
        else {
            unreachable!("checked in close_scheduled_cycle");
        };
        config.flight_path.mean_rad = x[1];
        if let (LateralSchedule::Bank(w), Some(&bank_mean_rad)) = (&mut config.lateral, x.get(2)) {
            w.mean_rad = bank_mean_rad;
        }
        let schedule = ManeuverSchedule::new(*config)
            .map_err(|e| ScenarioError::invalid(&path, "model.controller", e.to_string()))?;
        let angles = schedule.angles_at(0.0, self.heading_origin_rad);
        loaded.scenario.initial.flight_path_deg = angles.flight_path_rad.to_degrees();
        if let LateralAngle::Heading { heading_rad, .. } = angles.lateral {
            loaded.scenario.initial.heading_deg = heading_rad.to_degrees();
        }
        Ok(loaded)
    }

    /// (Δh, ΔV, and Δψ for a bank schedule) after `cycles` cycles, or why the flight ended early.
    fn residual(&self, x: &[f64], cycles: u32, through_ground: bool) -> Result<Vec<f64>, String> {
        self.fly(x, cycles, through_ground)
            .map(|(residual, _)| residual)
    }

    /// The forward-difference Jacobian of the one-cycle residual at `x`, whose residual is `r`.
    fn jacobian(
        &self,
        x: &[f64],
        r: &[f64],
        increments: &[f64],
    ) -> Result<nalgebra::DMatrix<f64>, String> {
        let n = x.len();
        let mut jacobian = nalgebra::DMatrix::<f64>::zeros(n, n);
        for k in 0..n {
            let mut probe = x.to_vec();
            probe[k] += increments[k];
            let rk = self.residual(&probe, 1, true)?;
            for i in 0..n {
                jacobian[(i, k)] = (rk[i] - r[i]) / increments[k];
            }
        }
        Ok(jacobian)
    }

    /// The residual after `cycles` cycles and the run's summary; the lift limit is flagged, not
    /// a stop, and the load factor unchecked (the caller judges the closed cycle).
    fn fly(
        &self,
        x: &[f64],
        cycles: u32,
        through_ground: bool,
    ) -> Result<(Vec<f64>, RunSummary), String> {
        let mut loaded = self.scenario(x).map_err(|e| e.to_string())?;
        let stop = &mut loaded.scenario.stop;
        stop.wingtip_contact = false;
        stop.stall_duration_s = None;
        stop.max_load_factor = None;
        stop.lift_limit = LiftLimitAction::Flag;
        if through_ground {
            // While iterating, a trial cycle may pass below the surface (the profiles are defined
            // there: calm air); only the closed cycle must stay above it.
            stop.ground_height_m = f64::NEG_INFINITY;
        }
        let duration_s = f64::from(cycles) * self.period_s;
        let result = run(
            &loaded,
            &RunOptions {
                duration_s: Some(duration_s),
            },
        )
        .map_err(|e| e.to_string())?;
        if !result.summary.end_reason.is_completed() {
            return Err(result.summary.end_reason.describe());
        }
        let first = result.trajectory.first().ok_or("no trajectory")?;
        let last = result.trajectory.last().ok_or("no trajectory")?;
        let mut residual = vec![
            last.altitude_m - first.altitude_m,
            last.airspeed_mps - first.airspeed_mps,
        ];
        if self.bank {
            // The logged heading is wrapped to [0, 360°); a closed cycle's change is near 0, so
            // the wrapped difference is the change itself.
            residual.push(wrap_pi((last.heading_deg - first.heading_deg).to_radians()));
        }
        Ok((residual, result.summary))
    }
}

/// Why a cycle is not flyable: a lift coefficient beyond the polar, a load factor beyond the
/// scenario's stop (the first found), or `None`.
fn limit_violation(
    summary: &RunSummary,
    polar: &soar_dynamics::QuadraticPolar,
    max_load_factor: Option<f64>,
) -> Option<String> {
    if let Some(flag) = &summary.lift_limit_exceeded {
        return Some(format!(
            "the schedule needs CL up to {:.3}, beyond the polar's range {}..={} (first at t = \
             {:.2} s, CL {:.3}): the airframe cannot fly this cycle",
            summary.lift_coefficient_max,
            polar.cl_min,
            polar.cl_max,
            flag.time_s,
            flag.lift_coefficient
        ));
    }
    match max_load_factor {
        Some(limit) if summary.max_load_factor > limit => Some(format!(
            "the cycle pulls {:.2} g, beyond the scenario's stop.max_load_factor {limit} g",
            summary.max_load_factor
        )),
        _ => None,
    }
}

/// Checks the options that need no run, each error naming the command's option.
fn check_options(options: &PeriodicOptions) -> Result<(), ScenarioError> {
    if !(options.tolerance.is_finite() && options.tolerance >= MIN_TOLERANCE) {
        return Err(ScenarioError::invalid(
            "periodic",
            "--tolerance",
            format!(
                "expected a residual of at least {MIN_TOLERANCE:e} m and m/s (one cycle's \
                 round-off is about 1e-14, so Newton could not meet less), found {:e}",
                options.tolerance
            ),
        ));
    }
    if !(1..=MAX_CHECK_CYCLES).contains(&options.check_cycles) {
        return Err(ScenarioError::invalid(
            "periodic",
            "--cycles",
            format!(
                "expected 1 to {MAX_CHECK_CYCLES} cycles for the drift check, found {}",
                options.check_cycles
            ),
        ));
    }
    Ok(())
}

/// Solves for the initial height and flight-path mean (and, for a bank schedule, the bank mean)
/// that make the scenario's scheduled cycle periodic (see the module docs).
///
/// # Errors
/// The scenario is not a point-mass `Scheduled` scenario; a cycle ends before its period (ground
/// contact, numerical failure) during the iteration; Newton does not converge within
/// `max_iterations`.
pub fn close_scheduled_cycle(
    loaded: &LoadedScenario,
    options: &PeriodicOptions,
) -> Result<PeriodicCycle, ScenarioError> {
    let path = loaded.path.as_path();
    let field = "model.controller";
    check_options(options)?;
    let ModelSpec::PointMass {
        controller: PointMassControllerSpec::Scheduled(config),
    } = &loaded.scenario.model
    else {
        return Err(ScenarioError::invalid(
            path,
            "model",
            "`soar periodic` closes a point-mass `Scheduled` cycle; this scenario has another model or controller",
        ));
    };
    let bank_mean_rad = match config.lateral {
        LateralSchedule::Heading(_) => None,
        LateralSchedule::Bank(w) => Some(w.mean_rad),
    };
    let bank = bank_mean_rad.is_some();
    let initial = &loaded.scenario.initial;
    let position = nalgebra::Vector3::new(initial.north_m, initial.east_m, -initial.altitude_m);
    let wind = loaded.scenario.wind.velocity_ned_mps(&position, 0.0);
    let heading_origin_rad = match config.heading_reference {
        HeadingReference::North => 0.0,
        // As the controller latches it at its first update (soar-guidance).
        HeadingReference::Upwind => soar_guidance::upwind_heading_rad(&wind).unwrap_or(0.0),
    };
    let close_on = options.close_on;
    let map = ReturnMap {
        base: loaded,
        period_s: config.cycle_period_s,
        heading_origin_rad,
        bank,
        close_on,
    };
    let failed = |message: String| ScenarioError::invalid(path, field, message);
    let (increment, step_limit, unit) = close_on.newton();
    let describe = |x: &[f64]| {
        let start = format!(
            "{} = {:.3} {unit}, mean {:.5} rad",
            close_on.name(),
            x[0],
            x[1]
        );
        match x.get(2) {
            Some(bank_mean) => format!("{start}, bank mean {bank_mean:.5} rad"),
            None => start,
        }
    };

    let start = match close_on {
        CloseOn::Height => initial.altitude_m,
        CloseOn::Airspeed => initial.airspeed_mps,
    };
    let mut x = vec![start, config.flight_path.mean_rad];
    x.extend(bank_mean_rad);
    let n = x.len();
    // Finite-difference steps and step limits per Newton iteration: the start variable's
    // (`CloseOn::newton`), and for the means (assumed: 1e-6 rad, ~1e-5 of a schedule's angles,
    // and 0.02 rad, for the same reasons).
    let increments = [increment, 1e-6, 1e-6];
    let step_limits = [step_limit, 0.02, 0.02];
    let mut iterations = 0;
    let residual = loop {
        let r = map
            .residual(&x, 1, true)
            .map_err(|e| failed(format!("cycle from {}: {e}", describe(&x))))?;
        if r.iter().all(|v| v.abs() < options.tolerance) {
            break r;
        }
        if iterations >= options.max_iterations {
            let shown: Vec<String> = r.iter().map(|v| format!("{v:.2e}")).collect();
            return Err(failed(format!(
                "no periodic cycle found in {iterations} Newton iterations (last residual: \
                 {} (m, m/s{}), at {}); try another start height or airspeed",
                shown.join(", "),
                if bank { ", rad" } else { "" },
                describe(&x)
            )));
        }
        iterations += 1;
        let jacobian = map.jacobian(&x, &r, &increments).map_err(failed)?;
        let rhs = -nalgebra::DVector::from_column_slice(&r);
        let step = jacobian
            .lu()
            .solve(&rhs)
            .filter(|s| s.iter().all(|v| v.is_finite()))
            .ok_or_else(|| {
                failed(format!(
                    "the return map is singular at {}: the unknowns do not control the cycle's \
                     closure there",
                    describe(&x)
                ))
            })?;
        let scale = (0..n).fold(1.0f64, |scale, k| {
            scale.min(step_limits[k] / step[k].abs().max(1e-300))
        });
        for k in 0..n {
            x[k] += scale * step[k];
        }
        if x[0] <= 0.0 {
            return Err(failed(format!(
                "{} {:.3} {unit}): no periodic cycle near this start; try another start \
                 height or airspeed",
                close_on.lost(),
                x[0]
            )));
        }
    };
    let check = options.check_cycles.max(1);
    let (drift, flown) = map.fly(&x, check, false).map_err(|e| {
        failed(format!(
            "the closed cycle (start {}) does not fly {check} cycles: {e}",
            describe(&x)
        ))
    })?;
    let model = soar_dynamics::PointMassModel::from_airframe(&loaded.airframe)
        .map_err(|e| ScenarioError::invalid(path, "airframe", e.to_string()))?;
    let polar = model.polar();
    let not_closed_reason = limit_violation(&flown, polar, loaded.scenario.stop.max_load_factor);
    let closed = map.scenario(&x)?;
    Ok(PeriodicCycle {
        closed: not_closed_reason.is_none(),
        not_closed_reason,
        closed_on: close_on,
        period_s: config.cycle_period_s,
        initial_altitude_m: closed.scenario.initial.altitude_m,
        initial_airspeed_mps: closed.scenario.initial.airspeed_mps,
        initial_flight_path_deg: closed.scenario.initial.flight_path_deg,
        initial_heading_deg: closed.scenario.initial.heading_deg,
        flight_path_mean_rad: x[1],
        bank_mean_rad: x.get(2).copied(),
        residual_height_m: residual[0],
        residual_airspeed_mps: residual[1],
        residual_heading_rad: residual.get(2).copied(),
        iterations,
        drift_after: check,
        drift_height_m: drift[0],
        drift_airspeed_mps: drift[1],
        drift_heading_rad: drift.get(2).copied(),
        lift_coefficient_max: flown.lift_coefficient_max,
        lift_coefficient_range: [polar.cl_min, polar.cl_max],
        max_load_factor: flown.max_load_factor,
        altitude_min_m: flown.altitude_min_m,
    })
}
