#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![warn(clippy::print_stdout, clippy::print_stderr)]

pub mod autopilot;
pub mod closed_loop;
pub mod cycle;
pub mod error;
pub mod fixed;
pub mod observation;
pub mod pid;
pub mod pilot;
pub mod point_mass;
pub mod schedule;
pub mod spec;
pub mod tabulated;
pub mod tabulated_reference;
pub mod tracking;
pub mod waypoint;

use std::fmt::Debug;

use serde::{Deserialize, Serialize};

pub use autopilot::{
    Autopilot, AutopilotCommand, AutopilotConfig, CascadeState, HoldController, InnerLoop,
    LateralMode, SurfaceSigns, VerticalMode,
};
pub use cycle::{CycleConfig, CyclePhase, DsCycleController, cycle_autopilot};
pub use error::{GuidanceError, Result};
pub use fixed::{FixedControls, Interpolation, ScriptEnd, ScriptedControls};
pub use observation::{Observation, STANDARD_GRAVITY_MPS2, stall_speed_mps, upwind_heading_rad};
pub use pid::{AntiWindup, Pid, PidConfig, wrap_pi};
pub use pilot::{
    AssistedPilot, AxisMapping, AxisSource, PilotAxes, PilotInput, PilotInputConfig, StickKey,
    SyntheticAxes, VirtualStick, VirtualStickConfig, open_axis_source, open_gamepad,
};
pub use point_mass::{PointMassAirframe, PointMassAutopilot, PointMassAutopilotConfig};
pub use schedule::{
    HeadingReference, LateralAngle, LateralSchedule, ManeuverSchedule, ScheduleConfig,
    ScheduleTracker, ScheduledAngles, ScheduledManeuverController, Waveform,
};
pub use spec::{
    BuildContext, FixedPointMassControls, FixedPointMassSpec, FixedSpec, HoldSpec,
    PointMassController, PointMassControllerSpec, PointMassCycleSpec, ScheduledSpec, ScriptedSpec,
    SixDofController, SixDofControllerSpec,
};
pub use tabulated::{TabulatedPointMassControls, TabulatedPointMassSpec};
pub use tabulated_reference::TabulatedReference;
pub use tracking::{
    CycleObjective, CycleRequest, CycleSource, CycleTracker, OptimalCycleSpec,
    PointMassCycleTracker, ReferenceCycle, ReferenceSample, SIX_DOF_ALPHA_MARGIN_DEG,
    SIX_DOF_LIFT_MARGIN, SIX_DOF_TURN_COORDINATION_S, SixDofCycleTracker, SixDofLift,
    TrackingGains,
};
pub use waypoint::{
    THESIS_CAPTURE_RADIUS_M, Waypoint, WaypointConfig, WaypointController, WaypointEnd,
};

/// A controller: from the observed state to controls, called at its own rate.
///
/// Controllers are stateful (PID integrators, phases, waypoint counters); the dynamics are not.
///
/// **Controller rate and the integrator step.** The runner calls [`Controller::update`] every
/// [`Controller::period_s`] seconds of simulated time and holds the returned controls constant
/// until the next call (a zero-order hold), exactly as a sampled flight computer drives its
/// actuators. With a fixed-step integrator the period must be a whole multiple of the step (the
/// runner rounds it to the nearest multiple, at least one step); with an adaptive integrator the
/// controller instants are output times the integrator must land on, so a step never straddles a
/// change of controls. `dt_s` passed to `update` is the time since the previous call (the period,
/// except possibly for the first call).
pub trait Controller: Send + Debug {
    /// What the controller commands (surface deflections for the 6-DoF model, lift coefficient
    /// and bank or scheduled angles for the point mass).
    type Controls: Copy + Debug;

    /// Compute the controls from the observation; `dt_s` is the time since the previous call.
    /// Never fails and never allocates.
    fn update(&mut self, observation: &Observation, dt_s: f64) -> Self::Controls;

    /// What the controller is doing now, for the trajectory log.
    fn status(&self) -> ControllerStatus;

    /// Return to the initial state (integrators, phase, waypoint index, counters).
    fn reset(&mut self);

    /// The period at which the runner calls `update` (s).
    fn period_s(&self) -> f64;
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    type Controls = C::Controls;

    fn update(&mut self, observation: &Observation, dt_s: f64) -> Self::Controls {
        (**self).update(observation, dt_s)
    }

    fn status(&self) -> ControllerStatus {
        (**self).status()
    }

    fn reset(&mut self) {
        (**self).reset()
    }

    fn period_s(&self) -> f64 {
        (**self).period_s()
    }
}

/// What a controller is doing, for the trajectory log. Copyable, no allocation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ControllerStatus {
    /// Stable name of the current phase or mode (`hold`, `climb`, `waypoint`, `scripted`, …).
    pub phase: &'static str,
    /// Heading the controller is steering to (rad), if any.
    pub target_heading_rad: Option<f64>,
    /// Altitude the controller is steering to (m), if any.
    pub target_altitude_m: Option<f64>,
    /// Commanded rate of climb (m/s), if any.
    pub target_climb_rate_mps: Option<f64>,
    /// Index of the active waypoint, if any.
    pub waypoint_index: Option<usize>,
    /// Completed cycles (dynamic-soaring or schedule cycles); 0 for other controllers.
    pub cycle_count: u32,
}

impl ControllerStatus {
    /// A status with only a phase name.
    pub const fn phase(phase: &'static str) -> Self {
        Self {
            phase,
            target_heading_rad: None,
            target_altitude_m: None,
            target_climb_rate_mps: None,
            waypoint_index: None,
            cycle_count: 0,
        }
    }
}

/// Control-surface commands of the 6-DoF airframe.
///
/// Deflections are in the aero crate's sign convention; the autopilot's
/// [`autopilot::SurfaceSigns`] states which sign produces which moment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceCommand {
    /// Elevator deflection (rad).
    pub elevator_rad: f64,
    /// Aileron deflection (rad).
    pub aileron_rad: f64,
    /// Rudder deflection (rad).
    pub rudder_rad: f64,
    /// Throttle, 0…1.
    pub throttle: f64,
    /// Wingspan for a morphing airframe (m); `None` keeps the airframe's reference span.
    #[serde(default)]
    pub wingspan_m: Option<f64>,
}

impl SurfaceCommand {
    /// Neutral surfaces, throttle closed, reference span.
    pub const NEUTRAL: Self = Self {
        elevator_rad: 0.0,
        aileron_rad: 0.0,
        rudder_rad: 0.0,
        throttle: 0.0,
        wingspan_m: None,
    };
}

impl From<SurfaceCommand> for soar_dynamics::SurfaceControls {
    fn from(c: SurfaceCommand) -> Self {
        Self {
            surfaces: soar_aero::ControlDeflections {
                elevator_rad: c.elevator_rad,
                aileron_rad: c.aileron_rad,
                rudder_rad: c.rudder_rad,
            },
            throttle: c.throttle,
            wingspan_m: c.wingspan_m,
        }
    }
}

/// What a point-mass controller commands.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PointMassCommand {
    /// Forward mode: lift coefficient, bank angle and thrust.
    Direct(soar_dynamics::PointMassControls),
    /// Inverse mode: scheduled angles and their rates (Barnes 2015).
    Scheduled {
        /// The schedule's angles and instantaneous rates at the update time.
        angles: ScheduledAngles,
        /// The constant rates that carry the observed γ and ψ onto the schedule at the end of the
        /// controller period: what `soar_dynamics::ScheduledPointMass` integrates under a
        /// zero-order hold. `None` for a bank schedule, which the dynamics' inverse mode (γ, ψ)
        /// does not take.
        hold_rates: Option<soar_dynamics::ScheduledRates>,
    },
}
