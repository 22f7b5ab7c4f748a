//! The scenario file: one RON document that says everything a run needs.
//!
//! Every struct denies unknown fields, so a misspelt field is an error with its line and path,
//! never a silently ignored setting. Angles in the file are in degrees (`_deg`), everything else
//! SI; the runner converts to radians at load. The full reference with defaults is
//! `docs/scenario-format.md`.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use soar_atmosphere::{AtmosphereModel, WindModel};
use soar_dynamics::{GravityModel, IntegratorSpec};
use soar_guidance::{PointMassControllerSpec, SixDofControllerSpec};

pub use soar_dynamics::GeodeticOrigin;

/// A scenario file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name, used in the summary.
    pub name: String,
    /// What the scenario reproduces or tests, with its source.
    #[serde(default)]
    pub description: String,
    /// Airframe file (RON), relative to the scenario file's folder, else to the workspace root
    /// (the first ancestor folder holding `aircraft-data/`).
    pub airframe: PathBuf,
    /// The atmosphere. Default: `Isa1976()`, the U.S. Standard Atmosphere 1976.
    #[serde(default)]
    pub atmosphere: AtmosphereModel,
    /// The wind field. Default: `Still`.
    #[serde(default)]
    pub wind: WindModel,
    /// The flight model and the controller that flies it.
    pub model: ModelSpec,
    /// Where and how the flight starts.
    pub initial: InitialCondition,
    /// Throttle schedule overriding the controller's throttle, if any.
    #[serde(default)]
    pub propulsion: PropulsionSchedule,
    /// Integrator and step. Default: `Rk4(dt_s: 0.01)`.
    #[serde(default = "default_integrator")]
    pub integrator: IntegratorSpec,
    /// Simulated duration, s (> 0).
    pub duration_s: f64,
    /// Conditions that end a run early.
    #[serde(default)]
    pub stop: StopConditions,
    /// What is recorded.
    #[serde(default)]
    pub output: OutputSpec,
    /// Where the NED origin lies on the globe, for geodetic outputs (FlightGear, Tacview).
    /// Default: the Drake Passage, 58° S 64° W at sea level ([`GeodeticOrigin::DRAKE_PASSAGE`]).
    #[serde(default)]
    pub origin: GeodeticOrigin,
    /// Gravity. Default: `Constant(g_mps2: 9.80665)`, standard gravity.
    #[serde(default)]
    pub gravity: GravityModel,
    /// The optimal-cycle problem of `soar optimize` for this scenario (objective, turn, limits);
    /// command-line options override it. Default: none (the command's defaults).
    #[serde(default)]
    pub optimize: Option<OptimizeSpec>,
}

/// What `soar optimize` optimises and under which limits beyond the scenario's own (airframe
/// polar, `stop.ground_height_m`, `stop.wingtip_contact`, `stop.max_load_factor`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OptimizeSpec {
    /// The objective. Default `MinWind`.
    pub objective: OptimizeObjective,
    /// How the heading closes. Default `Weave`.
    pub turn: OptimizeTurn,
    /// Whether the ground track returns to its start (a loop in place). Default false: the cycle
    /// travels.
    pub closed: bool,
    /// Smallest load factor. Default −2 (the references' bound).
    pub load_factor_min: Option<f64>,
    /// Largest load factor. Default 5 (the references' bound), never above
    /// `stop.max_load_factor`.
    pub load_factor_max: Option<f64>,
    /// Shortest period, s. Default 1.
    pub period_min_s: Option<f64>,
    /// Longest period, s. Default 120.
    pub period_max_s: Option<f64>,
    /// Largest |bank|, degrees. Default 80.
    pub bank_max_deg: Option<f64>,
    /// Largest |flight-path angle|, degrees. Default 80.
    pub flight_path_max_deg: Option<f64>,
    /// Largest airspeed, m/s. Default `stop.max_airspeed_mps`.
    pub airspeed_max_mps: Option<f64>,
}

/// The objective of `soar optimize`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum OptimizeObjective {
    /// The weakest wind (a factor on the scenario's wind) that admits a periodic cycle.
    #[default]
    MinWind,
    /// The fastest mean ground speed towards where the wind comes from, energy-neutral.
    Upwind,
    /// The fastest mean ground speed downwind, energy-neutral.
    Downwind,
    /// The fastest mean ground speed 90° right of downwind (summary.json's positive
    /// crosswind), energy-neutral.
    Crosswind,
    /// The fastest mean ground speed along a bearing (degrees clockwise from north).
    Progress(f64),
    /// The largest air-relative energy gain per cycle.
    Energy,
}

/// How the heading of an optimal cycle closes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum OptimizeTurn {
    /// ψ returns to its start: a weave.
    #[default]
    Weave,
    /// ψ gains 2π·N: N full turns (negative: to the left).
    Loops(i32),
}

fn default_integrator() -> IntegratorSpec {
    IntegratorSpec::Rk4 { dt_s: 0.01 }
}

/// The equations of motion, each with the controllers that can fly it.
// The 6-DoF spec is large (the cascade's gains inline); a scenario holds one, so boxing would only
// complicate the file format's types.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ModelSpec {
    /// The 6-DoF rigid body (soar-dynamics), flown by surface deflections and throttle.
    SixDof {
        /// The controller.
        controller: SixDofControllerSpec,
    },
    /// The point-mass model (soar-dynamics), flown by lift coefficient and bank, or by scheduled
    /// flight-path and heading angles (inverse mode).
    PointMass {
        /// The controller.
        controller: PointMassControllerSpec,
    },
}

/// The initial condition. The velocity is given relative to the air at the start point; the
/// earth-relative velocity follows from the wind there.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialCondition {
    /// North, m. Default 0.
    #[serde(default)]
    pub north_m: f64,
    /// East, m. Default 0.
    #[serde(default)]
    pub east_m: f64,
    /// Height above the ground, m (> 0).
    pub altitude_m: f64,
    /// Airspeed, m/s (> 0).
    pub airspeed_mps: f64,
    /// Heading of the air-relative velocity, degrees clockwise from north. Default 0.
    #[serde(default)]
    pub heading_deg: f64,
    /// Air-relative flight-path angle, degrees, positive up. Default 0.
    #[serde(default)]
    pub flight_path_deg: f64,
    /// 6-DoF only: how the body starts. Default `Powered`.
    #[serde(default)]
    pub trim: InitialTrim,
}

/// How a 6-DoF flight starts (the point-mass model needs no trim).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum InitialTrim {
    /// Trimmed straight, wings-level flight at the given airspeed and flight-path angle: α,
    /// pitch, elevator and throttle are solved (soar-dynamics' `trim_straight`). Fails clearly
    /// when that needs a throttle outside 0..=1.
    #[default]
    Powered,
    /// Trimmed unpowered glide at the given airspeed: α, elevator and the flight-path angle are
    /// solved, throttle 0 (`flight_path_deg` is ignored).
    Glide,
    /// No trim: zero α and β, wings level, zero rates, controls neutral.
    Untrimmed,
}

/// A throttle schedule: piecewise constant, `(from_s, throttle)` pairs in increasing time. When
/// present it replaces the controller's throttle command (the thesis' "50 % throttle for the first
/// 14 s, then gliding" is `[(0.0, 0.5), (14.0, 0.0)]`).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PropulsionSchedule {
    /// `(from_s, throttle 0..1)` steps; empty: the controller sets the throttle.
    #[serde(default)]
    pub throttle: Vec<(f64, f64)>,
}

impl PropulsionSchedule {
    /// The scheduled throttle at `time_s`, if a schedule is set.
    pub fn throttle_at(&self, time_s: f64) -> Option<f64> {
        self.throttle
            .iter()
            .take_while(|(from_s, _)| *from_s <= time_s)
            .last()
            .map(|(_, throttle)| *throttle)
            .or_else(|| self.throttle.first().map(|_| 0.0))
    }
}

/// Conditions that end a run before `duration_s`. The end reason is recorded in the summary; a
/// run ended by a physical event is a result, not an error.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopConditions {
    /// End when the height above ground falls to this value, m. Default 0 (ground contact).
    #[serde(default)]
    pub ground_height_m: f64,
    /// Count a wingtip reaching the ground height as ground contact too, from the airframe's
    /// span and the bank and pitch angles. Default true.
    #[serde(default = "yes")]
    pub wingtip_contact: bool,
    /// End when the aircraft stays stalled (α above the airframe's stall angle, or airspeed below
    /// `stall_speed_factor` × the 1-g stall speed) longer than this, s. Default 2 s; `None` never.
    #[serde(default = "default_stall_duration")]
    pub stall_duration_s: Option<f64>,
    /// Fraction of the 1-g stall speed below which the airframe counts as stalled. Default 1.0.
    #[serde(default = "one")]
    pub stall_speed_factor: f64,
    /// End when the load factor exceeds this. Default 12 g (structural limit assumed for a
    /// 12 kg composite UAV; an albatross pulls 2–3 g, the talk).
    #[serde(default = "default_load_limit")]
    pub max_load_factor: Option<f64>,
    /// End as diverged when the airspeed exceeds this, m/s. Default 150 m/s.
    #[serde(default = "default_divergence_speed")]
    pub max_airspeed_mps: f64,
    /// What a point-mass `Scheduled` (inverse-mode) run does when its schedule needs a lift
    /// coefficient outside the airframe's polar (`cl_min..=cl_max`): `End` (the default) ends it
    /// with `lift_limit`; `Flag` flies on and records the first excess in `summary.json`'s
    /// `lift_limit_exceeded` (such a run is not sustained). The forward modes never exceed the
    /// polar: the point mass clamps CL, the 6-DoF model stalls.
    #[serde(default)]
    pub lift_limit: LiftLimitAction,
}

/// What to do when an inverse-mode schedule needs a lift coefficient beyond the polar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum LiftLimitAction {
    /// End the run (`end_reason` `lift_limit`).
    #[default]
    End,
    /// Fly on; record the first excess (`lift_limit_exceeded`).
    Flag,
}

fn yes() -> bool {
    true
}

fn default_stall_duration() -> Option<f64> {
    Some(2.0)
}
fn one() -> f64 {
    1.0
}
fn default_load_limit() -> Option<f64> {
    Some(12.0)
}
fn default_divergence_speed() -> f64 {
    150.0
}

impl Default for StopConditions {
    fn default() -> Self {
        Self {
            ground_height_m: 0.0,
            wingtip_contact: true,
            stall_duration_s: default_stall_duration(),
            stall_speed_factor: 1.0,
            max_load_factor: default_load_limit(),
            max_airspeed_mps: default_divergence_speed(),
            lift_limit: LiftLimitAction::End,
        }
    }
}

/// What is recorded.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Interval between trajectory samples, s (rounded to whole controller periods). Default 0.1.
    #[serde(default = "default_sample_interval")]
    pub sample_interval_s: f64,
    /// Also write `trajectory.acmi`, the trajectory as a Tacview recording (docs/tacview.md).
    /// Default false.
    #[serde(default)]
    pub acmi: bool,
}

fn default_sample_interval() -> f64 {
    0.1
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            sample_interval_s: default_sample_interval(),
            acmi: false,
        }
    }
}
