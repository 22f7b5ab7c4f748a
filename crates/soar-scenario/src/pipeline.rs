//! A run as a pipeline of named stages: [`prepare`] validates the options and builds everything
//! a run needs — models, environment, integrator, controller, initial trim — and returns a
//! [`Prepared`] run; [`Prepared::fly`] flies it (through the runner's hooks on soar-guidance's
//! closed loop) and summarises it into a [`RunResult`]. `soar check` is `prepare` and drop, so
//! every input error that only shows when the models are built is found without flying.
//!
//! ```text
//! load_scenario ─► prepare ─► Prepared::fly(observer) ─► RunResult ─► write_outputs
//! ```

use std::path::Path;

use nalgebra::Vector3;
use soar_aero::ControlDeflections;
use soar_atmosphere::{AtmosphereModel, WindModel};
use soar_dynamics::{
    Environment, FlightCondition, FlightSnapshot, Integrator, PointMassControls, PointMassModel,
    PointMassState, Propulsion, RigidBodyState, ScheduledPointMass, ScheduledRates, SixDofModel,
    SurfaceControls, TrimRequest, trim_straight,
};
use soar_guidance::{
    BuildContext, Controller, CycleRequest, GuidanceError, PointMassAirframe, PointMassCommand,
    PointMassController, PointMassControllerSpec, SixDofControllerSpec, SurfaceCommand,
};

use crate::analysis::summarise;
use crate::error::ScenarioError;
use crate::observer::{LoggedControls, NoObserver, RunObserver};
use crate::runner::{Flight, FlightLimits, LiftRange, StallSpeed};
use crate::schedule::scheduled_rates;
use crate::schema::{InitialTrim, ModelSpec, PropulsionSchedule};
use crate::{LoadedScenario, RunOptions, RunResult};

/// Where a 6-DoF flight starts, handed to the controller factory of [`prepare_with_controller`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixDofStart {
    /// The initial controls: the trim deflections and throttle (`initial.trim`), or neutral
    /// surfaces and a closed throttle for an untrimmed start.
    pub controls: SurfaceCommand,
    /// The 1-g stall speed at the initial height, m/s.
    pub stall_speed_mps: f64,
}

/// A 6-DoF controller built by the caller once the initial trim is known.
pub type ControllerFactory<'a> = Box<
    dyn FnOnce(
            &SixDofStart,
        )
            -> Result<Box<dyn Controller<Controls = SurfaceCommand> + 'a>, GuidanceError>
        + 'a,
>;

/// A run with everything built, ready to fly.
pub struct Prepared<'a> {
    loaded: &'a LoadedScenario,
    env: Environment<'a, AtmosphereModel, WindModel>,
    integrator: Integrator,
    limits: FlightLimits,
    mass_kg: f64,
    flight: PreparedFlight<'a>,
}

impl std::fmt::Debug for Prepared<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Prepared")
            .field("scenario", &self.loaded.scenario.name)
            .field("model", &self.flight.model_name())
            .field("duration_s", &self.limits.duration_s)
            .finish_non_exhaustive()
    }
}

/// The model-specific part of a prepared run.
enum PreparedFlight<'a> {
    SixDof {
        /// Boxed: the 6-DoF model (tables, inertia) is far larger than the point mass.
        model: Box<SixDofModel>,
        state: RigidBodyState,
        controls: SurfaceControls,
        controller: Box<dyn Controller<Controls = SurfaceCommand> + 'a>,
    },
    PointMass {
        model: PointMassModel,
        state: PointMassState,
        controller: PointMassController,
        /// The inverse mode (a `Scheduled` controller): γ and ψ follow their schedule.
        scheduled: bool,
    },
}

impl PreparedFlight<'_> {
    /// The `model` of summary.json.
    fn model_name(&self) -> &'static str {
        match self {
            Self::SixDof { .. } => "six_dof",
            Self::PointMass { .. } => "point_mass",
        }
    }

    /// The controller's own period, s.
    fn controller_period_s(&self) -> f64 {
        match self {
            Self::SixDof { controller, .. } => controller.period_s(),
            Self::PointMass { controller, .. } => controller.period_s(),
        }
    }
}

/// Most integrator steps between two controller instants (assumed: a million steps of the 6-DoF
/// model take about two seconds here, so a step this small against the controller's period is a
/// typo — `1e-12` for `1e-2` — not a convergence study, which needs ten or a hundred).
pub const MAX_STEPS_PER_CONTROLLER_PERIOD: f64 = 1e6;

/// Most integrator steps (or, for the adaptive integrator, controller instants) one run takes
/// (assumed: 10⁸ steps of the 6-DoF model take about three minutes here; the thesis' longest
/// scenario takes 33 000).
pub const MAX_STEPS_PER_RUN: f64 = 1e8;

/// Most trajectory samples one run records (assumed: 10⁷ samples hold about 3 GB in memory and
/// in trajectory.csv; the thesis' longest scenario records 3 300).
pub const MAX_TRAJECTORY_SAMPLES: f64 = 1e7;

/// Refuses a run whose size the input alone makes unbounded: more integrator steps per
/// controller period than [`MAX_STEPS_PER_CONTROLLER_PERIOD`], more steps (or controller
/// instants) per run than [`MAX_STEPS_PER_RUN`], more samples than [`MAX_TRAJECTORY_SAMPLES`]. Each
/// error names the fields that set the size and what they would give.
fn check_run_size(
    path: &Path,
    limits: &FlightLimits,
    integrator: &soar_dynamics::IntegratorSpec,
    controller_period_s: f64,
    duration_overridden: bool,
) -> Result<(), ScenarioError> {
    let duration_s = limits.duration_s;
    let duration = if duration_overridden {
        format!(
            "the run's duration {} s (set by the command: --duration)",
            shown(duration_s)
        )
    } else {
        format!("duration_s = {} s", shown(duration_s))
    };
    let period_s = crate::runner::effective_period_s(controller_period_s, integrator);
    match *integrator {
        soar_dynamics::IntegratorSpec::Rk4 { dt_s }
        | soar_dynamics::IntegratorSpec::Euler { dt_s } => {
            // A period longer than the run is one interval: the run's own steps.
            let per_period = (controller_period_s.min(duration_s) / dt_s).round();
            if per_period > MAX_STEPS_PER_CONTROLLER_PERIOD {
                return Err(ScenarioError::invalid(
                    path,
                    "integrator.dt_s",
                    format!(
                        "a step of {} s is {per_period:.3e} steps per controller period of {} s; \
                         expected at most {MAX_STEPS_PER_CONTROLLER_PERIOD:.0e} steps per period, \
                         a step of at least {:.3e} s",
                        shown(dt_s),
                        shown(controller_period_s),
                        controller_period_s / MAX_STEPS_PER_CONTROLLER_PERIOD
                    ),
                ));
            }
            let steps = (duration_s / dt_s).ceil();
            if steps > MAX_STEPS_PER_RUN {
                return Err(ScenarioError::invalid(
                    path,
                    "duration_s",
                    format!(
                        "{duration} at integrator.dt_s = {} s is {steps:.3e} integrator steps; a \
                         run takes at most {MAX_STEPS_PER_RUN:.0e}: shorten the run to at most \
                         {:.6e} s or lengthen the step",
                        shown(dt_s),
                        MAX_STEPS_PER_RUN * dt_s
                    ),
                ));
            }
        }
        _ => {
            let instants = (duration_s / period_s).ceil();
            if instants > MAX_STEPS_PER_RUN {
                return Err(ScenarioError::invalid(
                    path,
                    "duration_s",
                    format!(
                        "{duration} at the controller's period of {} s is {instants:.3e} \
                         controller instants; a run takes at most {MAX_STEPS_PER_RUN:.0e}: \
                         shorten the run to at most {:.6e} s",
                        shown(period_s),
                        MAX_STEPS_PER_RUN * period_s
                    ),
                ));
            }
        }
    }
    let sample_every = (limits.sample_interval_s / period_s).round().max(1.0);
    let samples = (duration_s / period_s).ceil() / sample_every + 2.0;
    if samples > MAX_TRAJECTORY_SAMPLES {
        return Err(ScenarioError::invalid(
            path,
            "duration_s",
            format!(
                "{duration} sampled every output.sample_interval_s = {} s (at least the \
                 controller's period, {} s) is {samples:.3e} trajectory samples; a run records at \
                 most {MAX_TRAJECTORY_SAMPLES:.0e}: shorten the run or lengthen \
                 output.sample_interval_s",
                shown(limits.sample_interval_s),
                shown(period_s)
            ),
        ));
    }
    Ok(())
}

/// A number as a user writes it: `1e7` and `1e-12` in exponent form, `330` and `0.01` plain
/// (both forms Rust's shortest round-trip digits).
fn shown(value: f64) -> String {
    if value != 0.0 && !(1e-3..1e6).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// Stage 1 of a run: validates `options` against the scenario and builds the models, the
/// environment, the integrator, the controller and the initial state (trimmed if the scenario
/// asks).
///
/// # Errors
/// Input that only shows when the models are built: a duration that is not positive, a
/// controller that does not validate, an airframe whose mass properties are not physical, a trim
/// that does not exist, an integrator that does not validate.
pub fn prepare<'a>(
    loaded: &'a LoadedScenario,
    options: &RunOptions,
) -> Result<Prepared<'a>, ScenarioError> {
    prepare_inner(loaded, options, None)
}

/// As [`prepare`], with the scenario's 6-DoF controller replaced by the one `factory` builds
/// from the initial trim (`soar fly`: a pilot, assisted or not). Everything else — model, wind,
/// trim, stop conditions, throttle schedule, recording — is the scenario's, and the scenario's
/// own controller is not built (a `Pilot` spec would open a device, a script would read its
/// file).
///
/// # Errors
/// As [`prepare`]; a point-mass scenario (`model: PointMass`) is an error at `model`, because the
/// override flies surfaces; an error of the factory is reported at `model.controller`.
pub fn prepare_with_controller<'a>(
    loaded: &'a LoadedScenario,
    options: &RunOptions,
    factory: ControllerFactory<'a>,
) -> Result<Prepared<'a>, ScenarioError> {
    prepare_inner(loaded, options, Some(factory))
}

/// Flies a loaded scenario: [`prepare`] then [`Prepared::fly`] with no observer.
///
/// # Errors
/// As [`prepare`].
pub fn run(loaded: &LoadedScenario, options: &RunOptions) -> Result<RunResult, ScenarioError> {
    Ok(prepare(loaded, options)?.fly(&mut NoObserver))
}

/// Builds everything a run needs without flying (`soar check`).
pub(crate) fn check(loaded: &LoadedScenario) -> Result<(), ScenarioError> {
    prepare(loaded, &RunOptions::default()).map(drop)
}

fn dynamics_error(path: &Path, field: &str, error: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::invalid(path, field, error.to_string())
}

/// A controller that does not build: its own error at `model.controller`, or, for a tracker
/// whose optimal cycle does not exist, [`ScenarioError::NoOptimalCycle`] (so that a minimum-wind
/// search counts it as a wind that does not sustain).
fn controller_error(path: &Path, error: GuidanceError) -> ScenarioError {
    match error {
        GuidanceError::NoOptimalCycle { reason, .. } => ScenarioError::NoOptimalCycle {
            path: path.to_owned(),
            reason,
        },
        other => dynamics_error(path, "model.controller", other),
    }
}

/// What every model's preparation shares.
struct Common<'a> {
    env: Environment<'a, AtmosphereModel, WindModel>,
    limits: FlightLimits,
    condition: FlightCondition,
    /// The 1-g stall speed at the initial height, m/s.
    stall_speed_mps: f64,
}

fn prepare_inner<'a>(
    loaded: &'a LoadedScenario,
    options: &RunOptions,
    controller_override: Option<ControllerFactory<'a>>,
) -> Result<Prepared<'a>, ScenarioError> {
    let scenario = &loaded.scenario;
    let path = loaded.path.as_path();
    if controller_override.is_some() && matches!(scenario.model, ModelSpec::PointMass { .. }) {
        return Err(ScenarioError::invalid(
            path,
            "model",
            "expected a 6-DoF model (`SixDof(...)`) to fly by stick and surfaces; this scenario \
             uses the point-mass model, which has no control surfaces",
        ));
    }
    let common = common(loaded, options)?;
    let integrator =
        Integrator::new(scenario.integrator).map_err(|e| dynamics_error(path, "integrator", e))?;
    let scenario_folder = path.parent().unwrap_or(Path::new(".")).to_owned();
    let read_text = move |file: &Path| -> Result<String, String> {
        let file = if file.is_absolute() {
            file.to_owned()
        } else {
            scenario_folder.join(file)
        };
        soar_aero::read_text_file(&file).map_err(|e| format!("{}: {e}", file.display()))
    };
    #[allow(clippy::print_stderr)] // the user's only channel for a controller's notices
    let notify = |message: &str| eprintln!("soar: {message}");
    for warning in crate::validate::warnings(scenario, path) {
        notify(&format!("warning: {warning}"));
    }
    let cycle_source = |request: &CycleRequest| crate::optimal::reference_cycle(loaded, request);
    let context = BuildContext {
        stall_speed_mps: Some(common.stall_speed_mps),
        read_text: Some(&read_text),
        notify: Some(&notify),
        point_mass: None,
        optimal_cycle: Some(&cycle_source),
        six_dof_lift: crate::optimal::six_dof_lift(&loaded.airframe),
    };
    let (flight, limits) = match &scenario.model {
        ModelSpec::SixDof { controller } => {
            let limits = FlightLimits {
                stall_alpha_rad: Some(loaded.airframe.stall_alpha_rad()),
                ..common.limits.clone()
            };
            let built =
                prepare_six_dof(loaded, &common, controller, &context, controller_override)?;
            (built, limits)
        }
        ModelSpec::PointMass { controller } => {
            let built = prepare_point_mass(loaded, &common, controller, &context)?;
            let lift_range = match &built {
                // The inverse mode solves for the CL its schedule needs, unclamped.
                PreparedFlight::PointMass {
                    model,
                    scheduled: true,
                    ..
                } => Some(LiftRange {
                    cl_min: model.polar().cl_min,
                    cl_max: model.polar().cl_max,
                }),
                _ => None,
            };
            let limits = FlightLimits {
                lift_range,
                ..common.limits.clone()
            };
            (built, limits)
        }
    };
    check_run_size(
        path,
        &limits,
        &scenario.integrator,
        flight.controller_period_s(),
        options.duration_s.is_some(),
    )?;
    Ok(Prepared {
        loaded,
        env: common.env,
        integrator,
        limits,
        mass_kg: loaded.airframe.mass().mass_kg,
        flight,
    })
}

/// The environment, the stop limits and the initial condition.
fn common<'a>(
    loaded: &'a LoadedScenario,
    options: &RunOptions,
) -> Result<Common<'a>, ScenarioError> {
    let scenario = &loaded.scenario;
    let duration_s = options.duration_s.unwrap_or(scenario.duration_s);
    if !(duration_s.is_finite() && duration_s > 0.0) {
        return Err(ScenarioError::invalid(
            &loaded.path,
            "duration_s",
            "expected a finite number > 0",
        ));
    }
    let airframe = &loaded.airframe;
    let geometry = airframe.reference_geometry();
    let stall = StallSpeed {
        mass_kg: airframe.mass().mass_kg,
        area_m2: geometry.area_m2,
        cl_max: airframe.cl_max(),
    };
    let initial = &scenario.initial;
    let density0 =
        soar_atmosphere::Atmosphere::state(&scenario.atmosphere, initial.altitude_m).density_kg_m3;
    Ok(Common {
        env: Environment::new(&scenario.atmosphere, &scenario.wind, scenario.gravity),
        limits: FlightLimits {
            duration_s,
            sample_interval_s: scenario.output.sample_interval_s,
            stop: scenario.stop.clone(),
            stall_alpha_rad: None,
            stall_speed: Some(stall),
            half_span_m: 0.5 * geometry.span_m,
            lift_range: None,
        },
        condition: FlightCondition {
            position_ned_m: Vector3::new(initial.north_m, initial.east_m, -initial.altitude_m),
            airspeed_mps: initial.airspeed_mps,
            heading_rad: initial.heading_deg.to_radians(),
            flight_path_rad: initial.flight_path_deg.to_radians(),
            bank_rad: 0.0,
        },
        stall_speed_mps: stall.at_density(density0),
    })
}

fn prepare_six_dof<'a>(
    loaded: &'a LoadedScenario,
    common: &Common<'a>,
    spec: &SixDofControllerSpec,
    context: &BuildContext<'_>,
    controller_override: Option<ControllerFactory<'a>>,
) -> Result<PreparedFlight<'a>, ScenarioError> {
    let path = loaded.path.as_path();
    let model = SixDofModel::from_airframe(&loaded.airframe)
        .map_err(|e| dynamics_error(path, "airframe", e))?;
    // The scenario's own controller is not built when it is replaced.
    let built = match controller_override {
        None => Ok(spec.build(context).map_err(|e| controller_error(path, e))?),
        Some(factory) => Err(factory),
    };
    let (state, controls) = six_dof_start(loaded, common, &model)?;
    let controller: Box<dyn Controller<Controls = SurfaceCommand> + 'a> = match built {
        Ok(controller) => controller,
        Err(factory) => {
            let start = SixDofStart {
                controls: SurfaceCommand {
                    elevator_rad: controls.surfaces.elevator_rad,
                    aileron_rad: controls.surfaces.aileron_rad,
                    rudder_rad: controls.surfaces.rudder_rad,
                    throttle: controls.throttle,
                    wingspan_m: controls.wingspan_m,
                },
                stall_speed_mps: common.stall_speed_mps,
            };
            factory(&start).map_err(|e| dynamics_error(path, "model.controller", e))?
        }
    };
    Ok(PreparedFlight::SixDof {
        model: Box::new(model),
        state,
        controls,
        controller,
    })
}

/// The initial rigid-body state and controls: trimmed as `initial.trim` asks, or untrimmed with
/// neutral surfaces and a closed throttle.
fn six_dof_start(
    loaded: &LoadedScenario,
    common: &Common<'_>,
    model: &SixDofModel,
) -> Result<(RigidBodyState, SurfaceControls), ScenarioError> {
    let path = loaded.path.as_path();
    let scenario = &loaded.scenario;
    let condition = &common.condition;
    match scenario.initial.trim {
        InitialTrim::Untrimmed => Ok((
            condition
                .rigid_body_state(0.0, &scenario.wind, 0.0)
                .map_err(|e| dynamics_error(path, "initial", e))?,
            SurfaceControls {
                surfaces: ControlDeflections::default(),
                throttle: 0.0,
                wingspan_m: None,
            },
        )),
        trim_kind => {
            let request = TrimRequest {
                position_ned_m: condition.position_ned_m,
                airspeed_mps: condition.airspeed_mps,
                heading_rad: condition.heading_rad,
                flight_path_rad: (trim_kind == InitialTrim::Powered)
                    .then_some(condition.flight_path_rad),
                time_s: 0.0,
            };
            let trim = trim_straight(model, &common.env, &request)
                .map_err(|e| dynamics_error(path, "initial.trim", e))?;
            Ok((trim.state, trim.controls))
        }
    }
}

fn prepare_point_mass<'a>(
    loaded: &'a LoadedScenario,
    common: &Common<'a>,
    spec: &PointMassControllerSpec,
    context: &BuildContext<'_>,
) -> Result<PreparedFlight<'a>, ScenarioError> {
    let path = loaded.path.as_path();
    let model = PointMassModel::from_airframe(&loaded.airframe)
        .map_err(|e| dynamics_error(path, "airframe", e))?;
    let context = BuildContext {
        point_mass: Some(PointMassAirframe::of_model(&model)),
        ..*context
    };
    let controller = spec
        .build(&context)
        .map_err(|e| controller_error(path, e))?;
    let state = PointMassState::from_condition(&common.condition)
        .map_err(|e| dynamics_error(path, "initial", e))?;
    Ok(PreparedFlight::PointMass {
        model,
        state,
        controller,
        scheduled: matches!(spec, PointMassControllerSpec::Scheduled(_)),
    })
}

impl Prepared<'_> {
    /// Stage 2 of a run: flies the prepared run, `observer` called at every controller instant
    /// (live displays, streaming, real-time pacing; see [`crate::observer`]), and summarises it.
    /// Infallible: a run that goes numerically wrong ends with that reason and keeps what it
    /// computed.
    pub fn fly(self, observer: &mut dyn RunObserver) -> RunResult {
        let Prepared {
            loaded,
            env,
            integrator,
            limits,
            mass_kg,
            flight,
        } = self;
        let model_name = flight.model_name();
        let schedule = &loaded.scenario.propulsion;
        let flown = match flight {
            PreparedFlight::SixDof {
                model,
                state,
                controls,
                mut controller,
            } => Flight {
                model: &*model,
                env: &env,
                integrator,
                limits: &limits,
                mass_kg,
            }
            .fly(
                &mut controller,
                (state, controls),
                |command: &SurfaceCommand, snapshot: &FlightSnapshot| {
                    let controls = surface_controls(command, schedule, snapshot.time_s);
                    let logged = LoggedControls {
                        elevator_rad: controls.surfaces.elevator_rad,
                        aileron_rad: controls.surfaces.aileron_rad,
                        rudder_rad: controls.surfaces.rudder_rad,
                        throttle: controls.throttle,
                    };
                    (controls, logged)
                },
                observer,
            ),
            PreparedFlight::PointMass {
                model,
                state,
                mut controller,
                scheduled,
            } => {
                let throttle = Throttle {
                    schedule,
                    propulsion: *model.propulsion(),
                };
                if scheduled {
                    let gravity = env.gravity;
                    Flight {
                        model: &ScheduledPointMass { model: &model },
                        env: &env,
                        integrator,
                        limits: &limits,
                        mass_kg,
                    }
                    .fly(
                        &mut controller,
                        (state, ScheduledRates::default()),
                        |command: &PointMassCommand, snapshot: &FlightSnapshot| {
                            let rates = scheduled_rates(
                                command,
                                snapshot,
                                gravity.acceleration_mps2(snapshot.height_m),
                            );
                            let (thrust_n, throttle) = throttle.apply(rates.thrust_n, snapshot);
                            (
                                ScheduledRates { thrust_n, ..rates },
                                LoggedControls {
                                    throttle,
                                    ..LoggedControls::default()
                                },
                            )
                        },
                        observer,
                    )
                } else {
                    Flight {
                        model: &model,
                        env: &env,
                        integrator,
                        limits: &limits,
                        mass_kg,
                    }
                    .fly(
                        &mut controller,
                        (state, PointMassControls::default()),
                        |command: &PointMassCommand, snapshot: &FlightSnapshot| {
                            forward_controls(command, snapshot, &throttle)
                        },
                        observer,
                    )
                }
            }
        };
        let half_span_m = 0.5 * loaded.airframe.reference_geometry().span_m;
        summarise(&loaded.scenario, model_name, flown, (mass_kg, half_span_m))
    }
}

/// The point-mass controllers command thrust; a throttle schedule replaces it, and the log shows
/// the throttle as thrust over the thrust available.
struct Throttle<'a, P> {
    schedule: &'a PropulsionSchedule,
    propulsion: P,
}

impl<P: Propulsion> Throttle<'_, P> {
    /// The thrust flown (N) and the throttle logged.
    fn apply(&self, thrust_n: f64, snapshot: &FlightSnapshot) -> (f64, f64) {
        let (v, rho) = (snapshot.air.airspeed_mps, snapshot.air.density_kg_m3);
        let available_n = self.propulsion.max_thrust_n(v, rho);
        match self.schedule.throttle_at(snapshot.time_s) {
            Some(throttle) => (self.propulsion.thrust_n(v, throttle, rho), throttle),
            None if available_n > 0.0 => (thrust_n, (thrust_n / available_n).clamp(0.0, 1.0)),
            None => (thrust_n, 0.0),
        }
    }
}

/// The forward-mode point-mass controls of a command, with the throttle schedule applied.
fn forward_controls<P: Propulsion>(
    command: &PointMassCommand,
    snapshot: &FlightSnapshot,
    throttle: &Throttle<'_, P>,
) -> (PointMassControls, LoggedControls) {
    let controls = match *command {
        PointMassCommand::Direct(controls) => controls,
        // Not produced by the forward-mode controllers; hold the present CL.
        PointMassCommand::Scheduled { .. } => PointMassControls {
            lift_coefficient: snapshot.lift_coefficient,
            bank_rad: 0.0,
            thrust_n: 0.0,
        },
    };
    let (thrust_n, throttle) = throttle.apply(controls.thrust_n, snapshot);
    (
        PointMassControls {
            thrust_n,
            ..controls
        },
        LoggedControls {
            throttle,
            ..LoggedControls::default()
        },
    )
}

fn surface_controls(
    command: &SurfaceCommand,
    schedule: &PropulsionSchedule,
    time_s: f64,
) -> SurfaceControls {
    SurfaceControls {
        surfaces: ControlDeflections {
            elevator_rad: command.elevator_rad,
            aileron_rad: command.aileron_rad,
            rudder_rad: command.rudder_rad,
        },
        throttle: schedule.throttle_at(time_s).unwrap_or(command.throttle),
        wingspan_m: command.wingspan_m,
    }
}
