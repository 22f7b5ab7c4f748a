//! Controllers as written in a scenario file: serde enums that validate and build a boxed
//! [`Controller`].
//!
//! Every struct rejects unknown fields. A scenario names one variant, for example in RON:
//!
//! ```
//! use soar_guidance::{BuildContext, SixDofControllerSpec};
//!
//! let spec: SixDofControllerSpec = ron::from_str(
//!     "DynamicSoaring((top_altitude_m: 60.0, upper_turn_airspeed_mps: Some(14.0)))",
//! )
//! .unwrap();
//! let controller = spec.build(&BuildContext::default()).unwrap();
//! assert_eq!(controller.status().phase, "powered");
//! ```
//!
//! Files: the `scripted` variant names a CSV file, but this crate never opens files
//! (docs/ARCHITECTURE.md); the caller passes a reader in [`BuildContext::read_text`] that
//! resolves the path (relative to the scenario file, say) and returns the text.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::autopilot::{AutopilotCommand, AutopilotConfig, HoldController};
use crate::cycle::{CycleConfig, DsCycleController};
use crate::error::{GuidanceError, Result, finite, in_range, positive};
use crate::fixed::{FixedControls, Interpolation, ScriptEnd, ScriptedControls};
use crate::pilot::{PilotInput, PilotInputConfig, SyntheticAxes, open_axis_source};
use crate::point_mass::{PointMassAirframe, PointMassAutopilot, PointMassAutopilotConfig};
use crate::schedule::{ScheduleConfig, ScheduleTracker, ScheduledManeuverController};
use crate::tracking::{
    CycleSource, OptimalCycleSpec, PointMassCycleTracker, SIX_DOF_LIFT_MARGIN, SixDofCycleTracker,
    SixDofLift, reference_for,
};
use crate::waypoint::{WaypointConfig, WaypointController, default_period_s};
use crate::{Controller, ControllerStatus, Observation, PointMassCommand, SurfaceCommand};
use soar_dynamics::PointMassControls;

/// A built 6-DoF controller.
pub type SixDofController = Box<dyn Controller<Controls = SurfaceCommand>>;

/// A built point-mass controller.
pub type PointMassController = Box<dyn Controller<Controls = PointMassCommand>>;

/// Reads the text of a file named in a scenario; returns a message on failure.
pub type TextReader<'a> = &'a dyn Fn(&Path) -> std::result::Result<String, String>;

/// What building a controller may need from outside the spec.
#[derive(Clone, Copy, Default)]
pub struct BuildContext<'a> {
    /// The airframe's 1-g stall speed (m/s), for the cycle controller's stall-relative threshold.
    pub stall_speed_mps: Option<f64>,
    /// Reads files named by the spec (scripted controls).
    pub read_text: Option<TextReader<'a>>,
    /// Receives messages for the user (which pilot-input device is used).
    pub notify: Option<&'a dyn Fn(&str)>,
    /// The point-mass airframe, for the point-mass autopilot and tracker.
    pub point_mass: Option<PointMassAirframe>,
    /// The optimizer, for the `OptimalCycle` trackers (the scenario layer provides it).
    pub optimal_cycle: Option<CycleSource<'a>>,
    /// The 6-DoF airframe's lift curve, for the 6-DoF `OptimalCycle` tracker.
    pub six_dof_lift: Option<SixDofLift>,
}

impl std::fmt::Debug for BuildContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BuildContext")
            .field("stall_speed_mps", &self.stall_speed_mps)
            .field("read_text", &self.read_text.is_some())
            .field("notify", &self.notify.is_some())
            .field("point_mass", &self.point_mass)
            .field("optimal_cycle", &self.optimal_cycle.is_some())
            .field("six_dof_lift", &self.six_dof_lift)
            .finish()
    }
}

/// Constant surface commands.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedSpec {
    /// The command held.
    pub controls: SurfaceCommand,
    /// Controller period (s).
    #[serde(default = "default_period_s")]
    pub period_s: f64,
}

/// Controls replayed from a CSV file (format: [`crate::fixed`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptedSpec {
    /// The CSV file, as the scenario names it.
    pub path: PathBuf,
    /// Between samples.
    #[serde(default)]
    pub interpolation: Interpolation,
    /// After the last sample.
    #[serde(default)]
    pub end: ScriptEnd,
    /// Controller period (s).
    #[serde(default = "default_period_s")]
    pub period_s: f64,
}

/// The autopilot holding fixed targets.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HoldSpec {
    /// The held targets and throttle.
    pub command: AutopilotCommand,
    /// Gains (Joseph 2021 Table 3.5 as retuned, by default).
    #[serde(default)]
    pub autopilot: AutopilotConfig,
    /// Controller period (s).
    #[serde(default = "default_period_s")]
    pub period_s: f64,
}

/// A 6-DoF controller as written in a scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SixDofControllerSpec {
    /// Constant controls ([`FixedControls`]).
    Fixed(FixedSpec),
    /// A CSV time series ([`ScriptedControls`]).
    Scripted(ScriptedSpec),
    /// The cascade holding targets ([`HoldController`]).
    Autopilot(HoldSpec),
    /// Waypoint following ([`WaypointController`]).
    Waypoints(WaypointConfig),
    /// The four-phase dynamic-soaring cycle ([`DsCycleController`]).
    DynamicSoaring(CycleConfig),
    /// A human pilot ([`PilotInput`]): a gamepad with the `gamepad` feature, else centred sticks.
    Pilot(PilotInputConfig),
    /// The talk's scheduled maneuver tracked by the cascade ([`ScheduleTracker`]).
    Scheduled(ScheduledSpec),
    /// The scenario's optimal cycle (soar-trajopt), tracked through the cascade
    /// ([`SixDofCycleTracker`]); needs [`BuildContext::optimal_cycle`] and
    /// [`BuildContext::six_dof_lift`].
    OptimalCycle(OptimalCycleSpec),
}

/// A maneuver schedule tracked by the 6-DoF cascade.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduledSpec {
    /// The schedule.
    pub schedule: ScheduleConfig,
    /// Gains of the cascade.
    #[serde(default)]
    pub autopilot: AutopilotConfig,
}

impl SixDofControllerSpec {
    /// Validate and build the controller.
    pub fn build(&self, context: &BuildContext<'_>) -> Result<SixDofController> {
        Ok(match self {
            Self::Fixed(s) => Box::new(FixedControls::new(s.controls, s.period_s)?),
            Self::Scripted(s) => {
                let read = context
                    .read_text
                    .ok_or_else(|| GuidanceError::Inconsistent {
                        field: "scripted.path".to_owned(),
                        expected:
                            "a file reader in the build context (the scenario layer provides it)"
                                .to_owned(),
                    })?;
                let text = read(&s.path).map_err(|message| GuidanceError::Script {
                    line: 0,
                    message: format!("cannot read {}: {message}", s.path.display()),
                })?;
                Box::new(
                    ScriptedControls::from_csv_str(&text, s.interpolation, s.end, s.period_s)
                        .map_err(|e| match e {
                            GuidanceError::Script { line, message } => GuidanceError::Script {
                                line,
                                message: format!("{}: {message}", s.path.display()),
                            },
                            other => other,
                        })?,
                )
            }
            Self::Autopilot(s) => {
                Box::new(HoldController::new(s.autopilot, s.command, s.period_s)?)
            }
            Self::Waypoints(c) => Box::new(WaypointController::new(c)?),
            Self::DynamicSoaring(c) => {
                Box::new(DsCycleController::new(*c, context.stall_speed_mps)?)
            }
            Self::Scheduled(s) => Box::new(ScheduleTracker::new(s.schedule, s.autopilot)?),
            Self::OptimalCycle(s) => {
                let lift = context
                    .six_dof_lift
                    .ok_or_else(|| GuidanceError::Inconsistent {
                        field: "optimal_cycle".to_owned(),
                        expected: "the airframe's lift curve in the build context (the scenario \
                               layer provides it)"
                            .to_owned(),
                    })?;
                let reference = reference_for(
                    s,
                    context.optimal_cycle,
                    Some(lift.cl_max),
                    SIX_DOF_LIFT_MARGIN,
                )?;
                Box::new(SixDofCycleTracker::new(reference, s, lift)?)
            }
            Self::Pilot(c) => {
                let (source, message) = open_axis_source(Box::new(SyntheticAxes::default()));
                if let Some(notify) = context.notify {
                    notify(&message);
                }
                Box::new(PilotInput::new(*c, source)?)
            }
        })
    }
}

/// A point-mass controller as written in a scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum PointMassControllerSpec {
    /// Constant lift coefficient, bank and thrust ([`FixedPointMassControls`]).
    Fixed(FixedPointMassSpec),
    /// Scheduled maneuver angles for the inverse mode ([`ScheduledManeuverController`]).
    Scheduled(ScheduleConfig),
    /// The four-phase dynamic-soaring cycle ([`DsCycleController`]) through the point-mass
    /// autopilot ([`PointMassAutopilot`]); needs [`BuildContext::point_mass`].
    DynamicSoaring(Box<PointMassCycleSpec>),
    /// Lift coefficient and bank from a table, open loop
    /// ([`crate::TabulatedPointMassControls`]): an optimal cycle replayed.
    Table(crate::TabulatedPointMassSpec),
    /// The scenario's optimal cycle (soar-trajopt), tracked in closed loop
    /// ([`PointMassCycleTracker`]); needs [`BuildContext::optimal_cycle`] and
    /// [`BuildContext::point_mass`]. Boxed: the spec carries an optional 6-DoF autopilot.
    OptimalCycle(Box<OptimalCycleSpec>),
}

/// The dynamic-soaring cycle on the point-mass model.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PointMassCycleSpec {
    /// The cycle (its `autopilot` field is not used: the outer gains are `autopilot.outer`).
    pub cycle: CycleConfig,
    /// The point-mass autopilot.
    pub autopilot: PointMassAutopilotConfig,
}

impl PointMassControllerSpec {
    /// Validate and build the controller.
    pub fn build(&self, context: &BuildContext<'_>) -> Result<PointMassController> {
        Ok(match self {
            Self::Fixed(s) => Box::new(FixedPointMassControls::new(*s)?),
            Self::Table(s) => Box::new(crate::TabulatedPointMassControls::new(s.clone())?),
            Self::Scheduled(c) => Box::new(ScheduledManeuverController::new(*c)?),
            Self::DynamicSoaring(s) => {
                let airframe = context.point_mass.ok_or_else(|| GuidanceError::Inconsistent {
                    field: "dynamic_soaring".to_owned(),
                    expected: "the point-mass airframe in the build context (the scenario layer provides it)".to_owned(),
                })?;
                let inner = PointMassAutopilot::new(s.autopilot, airframe)?;
                Box::new(CycleOnPointMass(DsCycleController::with_inner_loop(
                    s.cycle,
                    context.stall_speed_mps,
                    inner,
                )?))
            }
            Self::OptimalCycle(s) => {
                let airframe = context
                    .point_mass
                    .ok_or_else(|| GuidanceError::Inconsistent {
                        field: "optimal_cycle".to_owned(),
                        expected:
                            "the point-mass airframe in the build context (the scenario layer \
                               provides it)"
                                .to_owned(),
                    })?;
                let reference =
                    reference_for(s, context.optimal_cycle, Some(airframe.cl_max), 0.0)?;
                Box::new(PointMassCycleTracker::new(
                    reference,
                    s,
                    (airframe.cl_min, airframe.cl_max),
                    airframe.propulsion,
                )?)
            }
        })
    }
}

/// The cycle on the point-mass autopilot, with its controls wrapped as a [`PointMassCommand`].
#[derive(Debug)]
struct CycleOnPointMass(DsCycleController<PointMassAutopilot>);

impl Controller for CycleOnPointMass {
    type Controls = PointMassCommand;

    fn update(&mut self, observation: &Observation, dt_s: f64) -> PointMassCommand {
        PointMassCommand::Direct(self.0.update(observation, dt_s))
    }

    fn status(&self) -> ControllerStatus {
        self.0.status()
    }

    fn reset(&mut self) {
        self.0.reset();
    }

    fn period_s(&self) -> f64 {
        self.0.period_s()
    }
}

/// Constant point-mass controls.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedPointMassSpec {
    /// Lift coefficient.
    pub lift_coefficient: f64,
    /// Bank angle (rad).
    #[serde(default)]
    pub bank_rad: f64,
    /// Thrust along the air-relative velocity (N).
    #[serde(default)]
    pub thrust_n: f64,
    /// Controller period (s).
    #[serde(default = "default_period_s")]
    pub period_s: f64,
}

/// Constant lift coefficient, bank and thrust for the point-mass model's forward mode (Barnes
/// 2015, "Equations of motion": CL and bank as the inputs): a steady glide or a steady turn, for
/// open-loop tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedPointMassControls {
    spec: FixedPointMassSpec,
}

impl FixedPointMassControls {
    /// Validate and build.
    pub fn new(spec: FixedPointMassSpec) -> Result<Self> {
        finite("fixed.lift_coefficient", spec.lift_coefficient)?;
        in_range(
            "fixed.bank_rad",
            spec.bank_rad,
            -1.5,
            1.5,
            "in [−1.5, 1.5] (bank below 86°)",
        )?;
        crate::error::non_negative("fixed.thrust_n", spec.thrust_n)?;
        positive("fixed.period_s", spec.period_s)?;
        Ok(Self { spec })
    }
}

impl Controller for FixedPointMassControls {
    type Controls = PointMassCommand;

    fn update(&mut self, _observation: &Observation, _dt_s: f64) -> PointMassCommand {
        PointMassCommand::Direct(PointMassControls {
            lift_coefficient: self.spec.lift_coefficient,
            bank_rad: self.spec.bank_rad,
            thrust_n: self.spec.thrust_n,
        })
    }

    fn status(&self) -> ControllerStatus {
        ControllerStatus::phase("fixed")
    }

    fn reset(&mut self) {}

    fn period_s(&self) -> f64 {
        self.spec.period_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn six(text: &str) -> SixDofControllerSpec {
        ron::from_str(text).unwrap_or_else(|e| panic!("{text}: {e}"))
    }

    #[test]
    fn every_six_dof_variant_parses_and_builds() {
        let csv = "time_s, elevator_rad, throttle\n0, -0.02, 0.2\n1, -0.03, 0.2\n";
        let reader = |p: &Path| {
            if p == Path::new("stick.csv") {
                Ok(csv.to_owned())
            } else {
                Err("not found".to_owned())
            }
        };
        let messages = std::cell::RefCell::new(Vec::new());
        let notify = |m: &str| messages.borrow_mut().push(m.to_owned());
        let ctx = BuildContext {
            stall_speed_mps: Some(12.0),
            read_text: Some(&reader),
            notify: Some(&notify),
            ..BuildContext::default()
        };
        let o = Observation::level(0.0, 20.0, 20.0);
        for (text, phase) in [
            (
                "Fixed((controls: (elevator_rad: -0.02, aileron_rad: 0.0, rudder_rad: 0.0, throttle: 0.0)))",
                "fixed",
            ),
            (
                "Scripted((path: \"stick.csv\", interpolation: Hold))",
                "scripted",
            ),
            (
                "Autopilot((command: (vertical: Altitude(altitude_m: 50.0), lateral: Heading(heading_rad: 1.0))))",
                "hold",
            ),
            (
                "Waypoints((waypoints: [Ned(north_m: 100.0, east_m: 0.0, altitude_m: 30.0)], end: Loop))",
                "waypoint",
            ),
            ("DynamicSoaring(())", "powered"),
            ("Pilot(())", "pilot"),
            (
                "Scheduled((schedule: (cycle_period_s: 10.0, flight_path: (amplitude_rad: 0.3), lateral: Heading((amplitude_rad: 1.0)))))",
                "scheduled",
            ),
        ] {
            let mut c = six(text)
                .build(&ctx)
                .unwrap_or_else(|e| panic!("{text}: {e}"));
            let u = c.update(&o, c.period_s());
            assert!(u.elevator_rad.is_finite() && u.throttle >= 0.0);
            assert_eq!(c.status().phase, phase, "{text}");
        }
        assert_eq!(
            messages.borrow().len(),
            1,
            "the pilot variant reports its input device"
        );
    }

    #[test]
    fn build_errors_name_the_field_or_file() {
        let e = six("Scripted((path: \"x.csv\"))")
            .build(&BuildContext::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("scripted.path: expected a file reader"),
            "{e}"
        );
        let reader = |_: &Path| Ok("time_s, throttle\n0, 2\n".to_owned());
        let ctx = BuildContext {
            read_text: Some(&reader),
            ..BuildContext::default()
        };
        let e = six("Scripted((path: \"x.csv\"))")
            .build(&ctx)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "script line 2: x.csv: expected throttle in [0, 1], got 2"
        );
        let e = six("DynamicSoaring(())")
            .build(&BuildContext::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("cycle.upper_turn_airspeed_mps"), "{e}");
        assert!(ron::from_str::<SixDofControllerSpec>("Fixed((controls: (elevator_rad: 0.0, aileron_rad: 0.0, rudder_rad: 0.0, throttle: 0.0), gain: 1.0))").is_err());
        assert!(ron::from_str::<SixDofControllerSpec>("Hover(())").is_err());
    }

    #[test]
    fn point_mass_variants_build() {
        let ctx = BuildContext::default();
        let o = Observation::level(0.0, 20.0, 20.0);
        let s: PointMassControllerSpec =
            ron::from_str("Fixed((lift_coefficient: 0.6, bank_rad: 0.3))").unwrap();
        let mut c = s.build(&ctx).unwrap();
        assert_eq!(
            c.update(&o, 0.02),
            PointMassCommand::Direct(PointMassControls {
                lift_coefficient: 0.6,
                bank_rad: 0.3,
                thrust_n: 0.0
            })
        );
        let s: PointMassControllerSpec =
            ron::from_str("Scheduled((cycle_period_s: 10.0, flight_path: (amplitude_rad: 0.4), lateral: Heading((mean_rad: 1.57, amplitude_rad: -1.57))))").unwrap();
        let mut c = s.build(&ctx).unwrap();
        assert!(matches!(
            c.update(&o, 0.02),
            PointMassCommand::Scheduled {
                hold_rates: Some(_),
                ..
            }
        ));
        assert_eq!(c.status().phase, "scheduled");
        let s: PointMassControllerSpec =
            ron::from_str("DynamicSoaring((cycle: (powered_duration_s: 0.0)))").unwrap();
        let e = s.build(&ctx).unwrap_err().to_string();
        assert!(
            e.starts_with("dynamic_soaring: expected the point-mass airframe"),
            "{e}"
        );
        let airframe = PointMassAirframe {
            mass_kg: 11.8,
            wing_area_m2: 1.08,
            cl_min: -0.8,
            cl_max: 1.3,
            propulsion: soar_dynamics::AnyPropulsion::None,
        };
        let with = BuildContext {
            point_mass: Some(airframe),
            stall_speed_mps: Some(11.6),
            ..BuildContext::default()
        };
        let mut c = s.build(&with).unwrap();
        assert!(matches!(c.update(&o, 0.02), PointMassCommand::Direct(_)));
        assert_eq!(c.status().phase, "climb");
        let bad: PointMassControllerSpec =
            ron::from_str("Fixed((lift_coefficient: 0.6, thrust_n: -3.0))").unwrap();
        assert_eq!(
            bad.build(&ctx).unwrap_err().to_string(),
            "fixed.thrust_n: expected a finite number >= 0, got -3"
        );
    }

    /// The point-mass cycle's powered phase flies the propulsion's thrust, and a glider skips
    /// it.
    #[test]
    fn the_point_mass_powered_phase_has_thrust_or_is_skipped() {
        let glider = PointMassAirframe {
            mass_kg: 11.8,
            wing_area_m2: 1.08,
            cl_min: -0.8,
            cl_max: 1.3,
            propulsion: soar_dynamics::AnyPropulsion::None,
        };
        // aircraft-data/albatross-uav.ron: 600 W shaft power, 40 N static thrust.
        let motor = soar_dynamics::PowerOverAirspeed::new(600.0, 40.0).unwrap();
        let powered = PointMassAirframe {
            propulsion: soar_dynamics::AnyPropulsion::PowerOverAirspeed(motor),
            ..glider
        };
        let spec: PointMassControllerSpec = ron::from_str("DynamicSoaring(())").unwrap();
        let o = Observation::level(0.0, 20.0, 20.0);
        let build = |airframe| {
            spec.build(&BuildContext {
                point_mass: Some(airframe),
                stall_speed_mps: Some(11.6),
                ..BuildContext::default()
            })
            .unwrap()
        };
        let mut c = build(powered);
        assert_eq!(c.status().phase, "powered");
        let PointMassCommand::Direct(u) = c.update(&o, 0.02) else {
            panic!("forward mode")
        };
        assert_eq!(c.status().phase, "powered");
        // The thesis' 50 % at 20 m/s: T = 0.5 · 600 W / 20 m/s = 15 N (below the 40 N cap).
        assert!((u.thrust_n - 15.0).abs() < 1e-12, "{u:?}");
        let mut c = build(glider);
        assert_eq!(c.status().phase, "climb", "no propulsion: no powered phase");
        let PointMassCommand::Direct(u) = c.update(&o, 0.02) else {
            panic!("forward mode")
        };
        assert_eq!((c.status().phase, u.thrust_n), ("climb", 0.0));
        c.reset();
        assert_eq!(c.status().phase, "climb");
    }
}
