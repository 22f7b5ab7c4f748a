//! The dynamic-soaring cycle controller of Joseph (2021) §4.1 on the §3.2.3 cascade.
//!
//! The thesis flies dynamic soaring "by controlling the desired heading and altitude. Upon
//! reaching the desired altitude, the next desired parameters are triggered", in four phases
//! after an initial powered phase:
//!
//! | phase | heading target | vertical target | ends when |
//! |---|---|---|---|
//! | `powered` | climb heading | hold the height at engagement | `powered_duration_s` elapsed (14 s at 50 % in the thesis); skipped without propulsion |
//! | `climb` | upwind + δ | flight path `climb_flight_path_rad` | height ≥ top (250 ft), or airspeed ≤ the turn threshold (and ≤ `upper_turn_speed_ratio` × its value at the climb's start) |
//! | `upper_turn` | turn at the turn rate toward the dive heading | flight path `upper_turn_flight_path_rad` | heading within tolerance of the dive heading (or, sinking, the lower turn's start height: straight to `lower_turn`) |
//! | `dive` | downwind − δ | flight path `dive_flight_path_rad` | height ≤ bottom (10 ft) + lead |
//! | `lower_turn` | turn at the turn rate toward the climb heading | altitude `bottom` | heading within tolerance of the climb heading: one cycle |
//!
//! * The thesis steers each leg to a "desired heading and altitude" and lets the rate-of-climb
//!   calculator keep it climbing or gliding rather than holding altitude (§3.2.3.1, §4.1). Here
//!   the top and bottom altitudes are the phase triggers and the legs are flown at constant
//!   air-relative flight-path angles: the same intent, without the altitude loop's asymptotic
//!   approach, which on the 6-DoF albatross UAV flattened the dive into seconds of level flight
//!   just above the surface (crossing no wind gradient) and made the pull-out too late.
//! * The wind direction is the horizontal wind at the aircraft ([`Observation::upwind_heading_rad`]),
//!   re-read every update, the last one kept in calm air.
//! * δ, `progress_heading_offset_rad`, turns both legs toward one side: climb heading
//!   `ψ_up + δ`, dive heading `ψ_up + π − δ`, so both legs make progress toward `ψ_up + π/2·sgn δ`
//!   at `V sin |δ|` relative to the air (the thesis' cycles drift roughly crosswind, §4.1.3). The
//!   upper turn turns toward that side and the lower turn back, so each turn is `π − 2|δ|`.
//! * The upper turn starts as airspeed falls to `stall_factor × V_stall` (or an absolute
//!   `upper_turn_airspeed_mps`): "a 180° turn just as it begins to stall", with a margin.
//! * The lower turn starts `lower_turn_lead_s` of sink rate above the bottom altitude, at least
//!   `lower_turn_lead_min_m`, because the altitude loop approaches the bottom only asymptotically,
//!   and at least the height the inner loop predicts it loses pulling out
//!   ([`InnerLoop::pull_out_height_m`]; the point-mass autopilot's, the 6-DoF cascade has none).
//! * Without propulsion ([`InnerLoop::has_propulsion`]) there is no powered phase: the run starts
//!   in the climb, which hands over to the upper turn at once when it is already slow.

use serde::{Deserialize, Serialize};

use crate::autopilot::{
    Autopilot, AutopilotCommand, AutopilotConfig, InnerLoop, LateralMode, VerticalMode,
};
use crate::error::{GuidanceError, Result, finite, in_range, non_negative, positive};
use crate::pid::wrap_pi;
use crate::{Controller, ControllerStatus, Observation};

use std::f64::consts::{PI, TAU};

use soar_atmosphere::FOOT_M as FT_M;

/// A phase of the cycle. Written as in Rust in a scenario file (`initial_phase: Climb`); the
/// lowercase names of the trajectory's `phase` column (`climb`, `upper_turn`) are accepted too, as
/// earlier versions read them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CyclePhase {
    /// Initial powered flight.
    #[serde(alias = "powered")]
    Powered,
    /// Windward climb (phase 1 of the thesis).
    #[serde(alias = "climb")]
    Climb,
    /// Turn near stall at the top (phase 2).
    #[serde(alias = "upper_turn")]
    UpperTurn,
    /// Leeward dive (phase 3).
    #[serde(alias = "dive")]
    Dive,
    /// Turn at the bottom (phase 4).
    #[serde(alias = "lower_turn")]
    LowerTurn,
}

impl CyclePhase {
    /// The stable name logged in the trajectory.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Powered => "powered",
            Self::Climb => "climb",
            Self::UpperTurn => "upper_turn",
            Self::Dive => "dive",
            Self::LowerTurn => "lower_turn",
        }
    }
}

/// Parameters of the cycle controller, as written in a scenario file. Defaults are the thesis'
/// §4.1 values where it gives one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CycleConfig {
    /// Top of the climb (m); 250 ft in Joseph (2021) §4.1.
    pub top_altitude_m: f64,
    /// Bottom of the dive (m); 10 ft in Joseph (2021) §4.1.
    pub bottom_altitude_m: f64,
    /// Air-relative flight-path angle of the windward climb (rad). Assumed 25°, steeper than the
    /// +20° pitch limit allows at low α, so that the climb is flown at the pitch limit from the
    /// pull-up on: the steeper the climb, the less time (drag) per metre of shear crossed. Measured
    /// on the 6-DoF albatross UAV in the thesis' wind with the other defaults: 15° lost 36 J per
    /// cycle after the transient, 25° about 0 (20° with the former ±20° legs: 6.3 m per cycle).
    pub climb_flight_path_rad: f64,
    /// Air-relative flight-path angle of the leeward dive (rad). Assumed −26°: a steep dive
    /// crosses the bottom of the shear, where almost all of a log profile's gradient is, in the
    /// least time; measured −20° lost about 10 J per cycle more, −30° ran 0.2 m lower (−10° flew
    /// long, low and slow near the surface: 7.6 m lost per cycle with the former cycle).
    pub dive_flight_path_rad: f64,
    /// Upper-turn threshold as a multiple of the stall speed; assumed 1.6, because the thesis
    /// turns "just as it begins to stall" while the turn itself needs margin: the upper turn
    /// climbs (`upper_turn_flight_path_rad`) and banks, so it starts higher above stall than a
    /// level turn would (the former 1.4 with a level 25°/s turn kept 1.3 V_s). Measured: 1.4 lost
    /// 60 J per cycle more, 1.46–1.6 settled energy-neutral, 1.6 at the highest energy; the
    /// turn bottoms at 1.4 V_s.
    pub stall_factor: f64,
    /// Absolute upper-turn airspeed threshold (m/s); overrides `stall_factor` when given.
    pub upper_turn_airspeed_mps: Option<f64>,
    /// The climb goes on at least until the airspeed has fallen to this fraction of its value
    /// at the start of the climb, even below the threshold above (never below
    /// [`MIN_STALL_FACTOR`] × the stall speed): a small, slow cycle still converts `1 − r²` of its
    /// kinetic energy into height instead of turning at the bottom. Assumed 0.7, because on the
    /// 6-DoF albatross UAV in the thesis' wind the climb runs from 29.8 to 18.7 m/s (0.63,
    /// ended by the 1.6 V_s threshold, which this leaves alone), while on the point-mass
    /// wandering albatross in Sachs' shear a 1.6 V_s threshold (18.9 m/s) is at or above the
    /// airspeed at the start of the climb (17–22 m/s), so the climb ended as it began.
    /// 0 disables it.
    pub upper_turn_speed_ratio: f64,
    /// Duration of the powered phase (s); ~14 s in Joseph (2021) §4.1. 0 skips it, and so does
    /// an inner loop without propulsion ([`InnerLoop::has_propulsion`]).
    pub powered_duration_s: f64,
    /// Throttle of the powered phase; 50 % in Joseph (2021) §4.1.
    pub powered_throttle: f64,
    /// Offset δ of the legs from the wind line toward the progress direction (rad); assumed 39°:
    /// the legs harvest `cos 39° = 0.78` of an aligned leg's gain but the turns are only 102°
    /// (the thesis' Fig. 4.3–4.4 travel roughly crosswind). Turn drag is the largest loss of the
    /// cycle (about 300 J per turn at 25°/s on the albatross UAV), so shorter turns paid more
    /// than the alignment: measured 30° lost about 60 J per cycle more than 39°–40°.
    pub progress_heading_offset_rad: f64,
    /// Turn rate in both turns (rad/s). Assumed 70°/s, far above the thesis' 25°/s turn-rate
    /// saturator (Table 3.5, kept in [`AutopilotConfig::default`] for the other controllers):
    /// at 25°/s the two turns cost 700 J of the cycle's drag (−660 J per cycle overall, ground
    /// contact after 5 cycles). The lower turn at ~30 m/s is flown at CL ≈ 0.5, next to the
    /// polar's minimum-drag CL of 0.33, so a harder turn costs almost no extra drag but saves
    /// seconds; the rate is then limited by the bank limit (73.5°, 3.5 g), not by this value.
    /// Measured: 40°/s lost 60 J per cycle, 60–70°/s about 10 J after the transient.
    pub turn_rate_radps: f64,
    /// A turn ends when the heading is within this angle of the next leg's (rad); assumed 23°
    /// (15°–30° measured alike within 20 J per cycle), the rest is taken up by the heading loop
    /// (0.7 s⁻¹, saturating at the turn-rate limit) while the leg is already flown.
    pub turn_tolerance_rad: f64,
    /// Flight-path angle held in the upper turn (rad); assumed +10°: the turn starts at 1.55 V_s
    /// and keeps climbing, trading the airspeed margin for height at the top of the cycle, where
    /// the gradient is weak, instead of spending it on drag. Measured on the albatross UAV: 0°
    /// (level) lost about 15 J per cycle more, and −10° lost about 20 m in the turn.
    pub upper_turn_flight_path_rad: f64,
    /// The lower turn pulls up into the climb's flight-path angle once the air-relative heading
    /// is within this angle of upwind (rad); before that it holds the bottom altitude. 0 keeps
    /// the whole turn at the bottom altitude. Assumed 60°: past that the climb gains energy at
    /// `cos ψ_rel > 0.5` of an aligned climb's rate (measured reason in [`CycleConfig::default`]).
    pub lower_turn_climb_within_rad: f64,
    /// The upper turn pushes over into the dive's flight-path angle once the air-relative
    /// heading is within this angle of downwind (rad); before that it holds
    /// `upper_turn_flight_path_rad`. 0 keeps the whole turn at `upper_turn_flight_path_rad`.
    /// Assumed 95°: the push-over starts just before crosswind, so that the dive is established
    /// when the heading gets a downwind component (measured reason in [`CycleConfig::default`]).
    pub upper_turn_dive_within_rad: f64,
    /// Lead time of the lower turn (s) applied to the sink rate. Assumed 0 s: the flight-path
    /// hold of the dive pulls out promptly, and a 1-s lead started the turn 10 m above the
    /// bottom at a 10 m/s sink rate, so the turn was flown level at 6–10 m, above the steepest
    /// part of the shear (measured −660 J per cycle with 1 s, −440 J with 0.1 s, former cycle).
    pub lower_turn_lead_s: f64,
    /// Smallest lead height of the lower turn (m); assumed 1.3 m, which keeps the wingtip
    /// 0.6 m clear of the surface in the steep bank of the lower turn (the CG bottoms at 1.9 m on
    /// the albatross UAV with the 10-ft bottom); 1.05 m left 0.5 m, 0.5 m touched the surface.
    pub lower_turn_lead_min_m: f64,
    /// Upwind heading used until a wind is observed (rad, from north).
    pub calm_upwind_heading_rad: f64,
    /// The phase to start in (and return to on reset), e.g. `initial_phase: Dive`. `None`:
    /// `Powered` when `powered_duration_s > 0`, else `Climb`. A run that starts high and fast may
    /// start in the `Dive`.
    pub initial_phase: Option<CyclePhase>,
    /// Controller period (s).
    pub period_s: f64,
    /// The cascade's gains; by default [`cycle_autopilot`].
    pub autopilot: AutopilotConfig,
}

impl Default for CycleConfig {
    fn default() -> Self {
        Self {
            top_altitude_m: 250.0 * FT_M,
            bottom_altitude_m: 10.0 * FT_M,
            climb_flight_path_rad: 25f64.to_radians(),
            dive_flight_path_rad: -26f64.to_radians(),
            stall_factor: 1.6,
            upper_turn_airspeed_mps: None,
            upper_turn_speed_ratio: 0.7,
            powered_duration_s: 14.0,
            powered_throttle: 0.5,
            progress_heading_offset_rad: 39f64.to_radians(),
            turn_rate_radps: 70f64.to_radians(),
            turn_tolerance_rad: 23f64.to_radians(),
            upper_turn_flight_path_rad: 10f64.to_radians(),
            // Measured on the albatross UAV in the thesis' wind: pulling up from 60° off upwind
            // and pushing over from 95° off downwind (just before crosswind) ended the 20th cycle
            // 120 J higher than holding each turn's own vertical target to its end.
            lower_turn_climb_within_rad: 60f64.to_radians(),
            upper_turn_dive_within_rad: 95f64.to_radians(),
            lower_turn_lead_s: 0.0,
            lower_turn_lead_min_m: 1.3,
            calm_upwind_heading_rad: 0.0,
            initial_phase: None,
            period_s: crate::waypoint::default_period_s(),
            autopilot: cycle_autopilot(),
        }
    }
}

/// The lowest multiple of the stall speed [`CycleConfig::upper_turn_speed_ratio`] may lower the
/// upper-turn threshold to; assumed 1.1, because the point-mass autopilot's C_L cap
/// (0.77 C_L,max) holds 1 g down to 1.14 V_s and the upper turn is flown at 0.75–0.9 g, so the
/// turn still has lift to turn with.
pub const MIN_STALL_FACTOR: f64 = 1.1;

/// The cascade of [`AutopilotConfig::default`] with the two limits that bound the cycle's turns
/// raised: the turn-rate saturator to the cycle's 70°/s (see [`CycleConfig::turn_rate_radps`];
/// the thesis' 25°/s made the turns the largest loss of the cycle) and the bank limit from 60° to
/// 73.5° (assumed: 3.5 g in a level turn, inside the stop's 12 g and a sailplane's usual +5.3 g
/// limit load; measured 60° lost about 30 J per cycle more on the albatross UAV, 65°–73.5° alike
/// within 10 J).
pub fn cycle_autopilot() -> AutopilotConfig {
    AutopilotConfig {
        turn_rate_limit_radps: 70f64.to_radians(),
        bank_limit_rad: 73.5f64.to_radians(),
        ..AutopilotConfig::default()
    }
}

impl CycleConfig {
    /// Check every parameter and work out the upper-turn airspeed from `stall_speed_mps` when no
    /// absolute threshold is given.
    pub fn validate(&self, stall_speed_mps: Option<f64>) -> Result<f64> {
        let f = |name: &str| format!("cycle.{name}");
        let bottom = non_negative(&f("bottom_altitude_m"), self.bottom_altitude_m)?;
        let top = positive(&f("top_altitude_m"), self.top_altitude_m)?;
        if top <= bottom {
            return Err(GuidanceError::Inconsistent {
                field: f("top_altitude_m"),
                expected: format!("greater than cycle.bottom_altitude_m ({bottom})"),
            });
        }
        in_range(
            &f("climb_flight_path_rad"),
            self.climb_flight_path_rad,
            0.0,
            PI / 2.0,
            "in (0, π/2)",
        )?;
        positive(&f("climb_flight_path_rad"), self.climb_flight_path_rad)?;
        in_range(
            &f("dive_flight_path_rad"),
            self.dive_flight_path_rad,
            -PI / 2.0,
            0.0,
            "in (−π/2, 0)",
        )?;
        if self.dive_flight_path_rad >= 0.0 {
            return Err(GuidanceError::InvalidParameter {
                field: f("dive_flight_path_rad"),
                expected: "in (−π/2, 0)",
                value: self.dive_flight_path_rad,
            });
        }
        non_negative(&f("powered_duration_s"), self.powered_duration_s)?;
        in_range(
            &f("powered_throttle"),
            self.powered_throttle,
            0.0,
            1.0,
            "in [0, 1]",
        )?;
        in_range(
            &f("progress_heading_offset_rad"),
            self.progress_heading_offset_rad,
            -PI / 2.0,
            PI / 2.0,
            "in [−π/2, π/2]",
        )?;
        positive(&f("turn_rate_radps"), self.turn_rate_radps)?;
        in_range(
            &f("turn_tolerance_rad"),
            self.turn_tolerance_rad,
            0.0,
            PI / 2.0,
            "in (0, π/2]",
        )?;
        positive(&f("turn_tolerance_rad"), self.turn_tolerance_rad)?;
        in_range(
            &f("upper_turn_flight_path_rad"),
            self.upper_turn_flight_path_rad,
            -PI / 2.0,
            PI / 2.0,
            "in [−π/2, π/2]",
        )?;
        in_range(
            &f("lower_turn_climb_within_rad"),
            self.lower_turn_climb_within_rad,
            0.0,
            PI,
            "in [0, π]",
        )?;
        in_range(
            &f("upper_turn_dive_within_rad"),
            self.upper_turn_dive_within_rad,
            0.0,
            PI,
            "in [0, π]",
        )?;
        in_range(
            &f("upper_turn_speed_ratio"),
            self.upper_turn_speed_ratio,
            0.0,
            1.0,
            "in [0, 1]",
        )?;
        non_negative(&f("lower_turn_lead_s"), self.lower_turn_lead_s)?;
        non_negative(&f("lower_turn_lead_min_m"), self.lower_turn_lead_min_m)?;
        finite(&f("calm_upwind_heading_rad"), self.calm_upwind_heading_rad)?;
        positive(&f("period_s"), self.period_s)?;
        self.autopilot.validate("cycle.autopilot")?;
        match (self.upper_turn_airspeed_mps, stall_speed_mps) {
            (Some(v), _) => positive(&f("upper_turn_airspeed_mps"), v),
            (None, Some(stall)) => {
                positive(&f("stall_factor"), self.stall_factor)?;
                if self.stall_factor < 1.0 {
                    return Err(GuidanceError::InvalidParameter {
                        field: f("stall_factor"),
                        expected: "at least 1 (the turn must start above the stall speed)",
                        value: self.stall_factor,
                    });
                }
                Ok(positive("stall speed of the airframe", stall)? * self.stall_factor)
            }
            (None, None) => Err(GuidanceError::Inconsistent {
                field: f("upper_turn_airspeed_mps"),
                expected: "a value, or an airframe whose stall speed is known so that cycle.stall_factor applies".to_owned(),
            }),
        }
    }
}

/// The four-phase dynamic-soaring cycle of Joseph (2021) §4.1 (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct DsCycleController<L: InnerLoop = Autopilot> {
    config: CycleConfig,
    upper_turn_airspeed_mps: f64,
    /// The lowest upper-turn threshold the speed ratio may set (m/s).
    upper_turn_floor_mps: f64,
    /// Airspeed at the start of the present climb (m/s).
    climb_start_airspeed_mps: Option<f64>,
    autopilot: L,
    phase: CyclePhase,
    cycle_count: u32,
    start_time_s: Option<f64>,
    powered_altitude_m: f64,
    upwind_heading_rad: f64,
    last_command: Option<AutopilotCommand>,
    target_heading_rad: f64,
}

impl DsCycleController {
    /// Validate and build on the 6-DoF cascade with `config.autopilot`; `stall_speed_mps` is the
    /// airframe's 1-g stall speed at the density of the cycle (needed unless
    /// `upper_turn_airspeed_mps` is given).
    pub fn new(config: CycleConfig, stall_speed_mps: Option<f64>) -> Result<Self> {
        let inner = Autopilot::new(config.autopilot, "cycle.autopilot")?;
        Self::with_inner_loop(config, stall_speed_mps, inner)
    }
}

impl<L: InnerLoop> DsCycleController<L> {
    /// Validate and build on any inner loop (for example the point-mass autopilot).
    pub fn with_inner_loop(
        config: CycleConfig,
        stall_speed_mps: Option<f64>,
        inner: L,
    ) -> Result<Self> {
        let upper_turn_airspeed_mps = config.validate(stall_speed_mps)?;
        let phase = initial_phase(&config, inner.has_propulsion());
        let upper_turn_floor_mps = stall_speed_mps.map_or(upper_turn_airspeed_mps, |stall| {
            upper_turn_airspeed_mps.min(MIN_STALL_FACTOR * stall)
        });
        Ok(Self {
            autopilot: inner,
            upper_turn_airspeed_mps,
            upper_turn_floor_mps,
            climb_start_airspeed_mps: None,
            phase,
            cycle_count: 0,
            start_time_s: None,
            powered_altitude_m: 0.0,
            upwind_heading_rad: config.calm_upwind_heading_rad,
            last_command: None,
            target_heading_rad: 0.0,
            config,
        })
    }

    /// The current phase.
    pub fn phase(&self) -> CyclePhase {
        self.phase
    }

    /// Completed cycles.
    pub fn cycle_count(&self) -> u32 {
        self.cycle_count
    }

    /// The airspeed at which the upper turn starts (m/s).
    pub fn upper_turn_airspeed_mps(&self) -> f64 {
        self.upper_turn_airspeed_mps
    }

    /// The inner loop, for bumpless engagement and inspection.
    pub fn inner_loop_mut(&mut self) -> &mut L {
        &mut self.autopilot
    }

    /// The configuration.
    pub fn config(&self) -> &CycleConfig {
        &self.config
    }

    fn climb_heading(&self) -> f64 {
        wrap_pi(self.upwind_heading_rad + self.config.progress_heading_offset_rad)
    }

    fn dive_heading(&self) -> f64 {
        wrap_pi(self.upwind_heading_rad + PI - self.config.progress_heading_offset_rad)
    }

    /// +1 (right) or −1 (left): the upper turn turns toward the progress side.
    fn upper_turn_sign(&self) -> f64 {
        if self.config.progress_heading_offset_rad >= 0.0 {
            1.0
        } else {
            -1.0
        }
    }

    /// Whether a turn with `sign` toward `target_rad` has finished at `heading_rad`: the angle
    /// still to turn in the turn's direction is below the tolerance, or the turn went past the
    /// target (less than −¼ turn remaining is read as overshoot).
    fn turn_done(&self, heading_rad: f64, target_rad: f64, sign: f64) -> bool {
        let remaining = (sign * (target_rad - heading_rad)).rem_euclid(TAU);
        remaining < self.config.turn_tolerance_rad || remaining > 1.5 * PI
    }

    /// Height above the bottom altitude at which the lower turn starts (m): the sink rate times
    /// `lower_turn_lead_s`, at least `lower_turn_lead_min_m`, and at least the height the inner
    /// loop predicts it loses pulling out of the present descent
    /// ([`InnerLoop::pull_out_height_m`]).
    fn lower_turn_lead_m(&self, o: &Observation) -> f64 {
        let c = &self.config;
        let pull_out = self.autopilot.pull_out_height_m(o).unwrap_or(0.0);
        (c.lower_turn_lead_s * o.climb_rate_mps().min(0.0).abs())
            .max(c.lower_turn_lead_min_m)
            .max(pull_out)
    }

    /// Advance the phase machine at most one transition.
    fn step_phase(&mut self, o: &Observation) {
        let c = &self.config;
        let h = o.height_m();
        let next = match self.phase {
            CyclePhase::Powered => {
                let start = self.start_time_s.unwrap_or(o.time_s);
                (o.time_s - start >= c.powered_duration_s).then_some(CyclePhase::Climb)
            }
            CyclePhase::Climb => {
                let start = *self.climb_start_airspeed_mps.get_or_insert(o.airspeed_mps);
                let threshold = if c.upper_turn_speed_ratio > 0.0 {
                    let ratio = (c.upper_turn_speed_ratio * start).max(self.upper_turn_floor_mps);
                    self.upper_turn_airspeed_mps.min(ratio)
                } else {
                    self.upper_turn_airspeed_mps
                };
                (h >= c.top_altitude_m || o.airspeed_mps <= threshold)
                    .then_some(CyclePhase::UpperTurn)
            }
            // An upper turn that sinks to the lower turn's start height (a low top, a steep
            // push-over) hands over to the lower turn at once: the floor comes first.
            CyclePhase::UpperTurn
                if o.climb_rate_mps() < 0.0
                    && h <= c.bottom_altitude_m + self.lower_turn_lead_m(o) =>
            {
                Some(CyclePhase::LowerTurn)
            }
            CyclePhase::UpperTurn => self
                .turn_done(
                    o.heading_air_rad,
                    self.dive_heading(),
                    self.upper_turn_sign(),
                )
                .then_some(CyclePhase::Dive),
            CyclePhase::Dive => (h <= c.bottom_altitude_m + self.lower_turn_lead_m(o))
                .then_some(CyclePhase::LowerTurn),
            CyclePhase::LowerTurn => self
                .turn_done(
                    o.heading_air_rad,
                    self.climb_heading(),
                    -self.upper_turn_sign(),
                )
                .then_some(CyclePhase::Climb),
        };
        if let Some(next) = next {
            self.climb_start_airspeed_mps = None;
            if self.phase == CyclePhase::LowerTurn {
                self.cycle_count = self.cycle_count.saturating_add(1);
            }
            self.phase = next;
        }
    }

    fn command(&mut self, o: &Observation) -> AutopilotCommand {
        if self.start_time_s.is_none() {
            self.start_time_s = Some(o.time_s);
            self.powered_altitude_m = o.height_m();
        }
        if let Some(up) = o.upwind_heading_rad() {
            self.upwind_heading_rad = up;
        }
        self.step_phase(o);
        let c = &self.config;
        // Angle of the air-relative heading off the upwind direction, 0…π.
        let off_upwind_rad = wrap_pi(o.heading_air_rad - self.upwind_heading_rad).abs();
        let throttle = if self.phase == CyclePhase::Powered {
            c.powered_throttle
        } else {
            0.0
        };
        let (vertical, lateral, target_heading) = match self.phase {
            CyclePhase::Powered => {
                let hdg = self.climb_heading();
                (
                    VerticalMode::Altitude {
                        altitude_m: self.powered_altitude_m,
                    },
                    LateralMode::Heading { heading_rad: hdg },
                    hdg,
                )
            }
            CyclePhase::Climb => {
                let hdg = self.climb_heading();
                (
                    VerticalMode::FlightPath {
                        flight_path_rad: c.climb_flight_path_rad,
                    },
                    LateralMode::Heading { heading_rad: hdg },
                    hdg,
                )
            }
            CyclePhase::UpperTurn => (
                VerticalMode::FlightPath {
                    flight_path_rad: if off_upwind_rad > PI - c.upper_turn_dive_within_rad {
                        c.dive_flight_path_rad
                    } else {
                        c.upper_turn_flight_path_rad
                    },
                },
                LateralMode::TurnRate {
                    turn_rate_radps: self.upper_turn_sign() * c.turn_rate_radps,
                },
                self.dive_heading(),
            ),
            CyclePhase::Dive => {
                let hdg = self.dive_heading();
                (
                    VerticalMode::FlightPath {
                        flight_path_rad: c.dive_flight_path_rad,
                    },
                    LateralMode::Heading { heading_rad: hdg },
                    hdg,
                )
            }
            CyclePhase::LowerTurn => (
                if off_upwind_rad < c.lower_turn_climb_within_rad {
                    VerticalMode::FlightPath {
                        flight_path_rad: c.climb_flight_path_rad,
                    }
                } else {
                    VerticalMode::Altitude {
                        altitude_m: c.bottom_altitude_m,
                    }
                },
                LateralMode::TurnRate {
                    turn_rate_radps: -self.upper_turn_sign() * c.turn_rate_radps,
                },
                self.climb_heading(),
            ),
        };
        self.target_heading_rad = target_heading;
        AutopilotCommand {
            vertical,
            lateral,
            throttle,
        }
    }
}

/// The phase a run starts in: `initial_phase`, else `Powered` when there is a powered phase;
/// without propulsion the powered phase is skipped (the climb instead): flown unpowered it is
/// an altitude hold that bleeds energy (measured on the wandering albatross: 2756 → 1802 J and
/// 7.5 m lost in the 14 s, then ground contact in the first dive).
fn initial_phase(config: &CycleConfig, has_propulsion: bool) -> CyclePhase {
    match config.initial_phase {
        Some(CyclePhase::Powered) | None if !has_propulsion => CyclePhase::Climb,
        Some(phase) => phase,
        None if config.powered_duration_s > 0.0 => CyclePhase::Powered,
        None => CyclePhase::Climb,
    }
}

impl<L: InnerLoop> Controller for DsCycleController<L> {
    type Controls = L::Controls;

    fn update(&mut self, observation: &Observation, dt_s: f64) -> L::Controls {
        let command = self.command(observation);
        self.last_command = Some(command);
        self.autopilot.command(&command, observation, dt_s)
    }

    fn status(&self) -> ControllerStatus {
        let mut s = ControllerStatus::phase(self.phase.name());
        s.cycle_count = self.cycle_count;
        if let Some(c) = self.last_command {
            s.target_heading_rad = Some(self.target_heading_rad);
            if let VerticalMode::Altitude { altitude_m } = c.vertical {
                s.target_altitude_m = Some(altitude_m);
            }
            s.target_climb_rate_mps = self.autopilot.cascade_state().climb_rate_mps;
        }
        s
    }

    fn reset(&mut self) {
        self.autopilot.reset();
        self.phase = initial_phase(&self.config, self.autopilot.has_propulsion());
        self.cycle_count = 0;
        self.climb_start_airspeed_mps = None;
        self.start_time_s = None;
        self.powered_altitude_m = 0.0;
        self.upwind_heading_rad = self.config.calm_upwind_heading_rad;
        self.last_command = None;
        self.target_heading_rad = 0.0;
    }

    fn period_s(&self) -> f64 {
        self.config.period_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// Wind from the east (the thesis §4.1.3), air moving west; upwind heading = 90°.
    fn obs(t: f64, h: f64, v: f64, heading_deg: f64) -> Observation {
        let mut o = Observation::level(t, h, v);
        o.wind_ned_mps = Vector3::new(0.0, -5.0, 0.0);
        o.heading_air_rad = wrap_pi(heading_deg.to_radians());
        o
    }

    /// The defaults with round numbers that make the expected headings easy to read.
    fn cfg() -> CycleConfig {
        CycleConfig {
            stall_factor: 1.25,
            upper_turn_speed_ratio: 0.0,
            progress_heading_offset_rad: 20f64.to_radians(),
            dive_flight_path_rad: -15f64.to_radians(),
            ..CycleConfig::default()
        }
    }

    fn controller() -> DsCycleController {
        DsCycleController::new(cfg(), Some(12.0)).unwrap()
    }

    #[test]
    fn runs_through_the_four_phases_and_counts_a_cycle() {
        let mut c = controller();
        assert_eq!(c.upper_turn_airspeed_mps(), 15.0);
        c.update(&obs(0.0, 10.0, 20.0, 110.0), 0.02);
        assert_eq!(c.status().phase, "powered");
        assert_eq!(c.status().target_altitude_m, Some(10.0));
        c.update(&obs(14.0, 10.0, 20.0, 110.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Climb);
        // climb heading: upwind 90° + δ 20° = 110°
        assert!((c.status().target_heading_rad.unwrap() - 110f64.to_radians()).abs() < 1e-12);
        c.update(&obs(15.0, 40.0, 15.5, 110.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Climb);
        c.update(&obs(16.0, 45.0, 14.9, 110.0), 0.02);
        assert_eq!(
            c.phase(),
            CyclePhase::UpperTurn,
            "airspeed at 1.25 V_s starts the turn"
        );
        // the turn is to the right (toward the progress side): commanded positive rate
        assert!(c.autopilot.cascade_state().turn_rate_radps.unwrap() > 0.0);
        // dive heading: 90° + 180° − 20° = 250°; 200° is still 50° to go
        c.update(&obs(17.0, 45.0, 16.0, 200.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::UpperTurn);
        c.update(&obs(18.0, 44.0, 17.0, 240.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Dive);
        assert_eq!(
            c.autopilot.cascade_state().flight_path_rad,
            Some(-15f64.to_radians())
        );
        c.update(&obs(19.0, 20.0, 25.0, 250.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Dive);
        c.update(&obs(20.0, 3.5, 25.0, 250.0), 0.02);
        assert_eq!(
            c.phase(),
            CyclePhase::LowerTurn,
            "within the 1 m minimum lead of 3.05 m"
        );
        assert!(
            c.autopilot.cascade_state().turn_rate_radps.unwrap() < 0.0,
            "lower turn to the left"
        );
        assert_eq!(c.cycle_count(), 0);
        c.update(&obs(21.0, 3.5, 25.0, 180.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::LowerTurn);
        c.update(&obs(22.0, 3.5, 25.0, 120.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Climb);
        assert_eq!(c.status().cycle_count, 1);
        c.reset();
        assert_eq!((c.phase(), c.cycle_count()), (CyclePhase::Powered, 0));
    }

    #[test]
    fn top_altitude_also_starts_the_upper_turn_and_lead_scales_with_sink_rate() {
        let mut config = CycleConfig {
            powered_duration_s: 0.0,
            lower_turn_lead_s: 1.0,
            ..cfg()
        };
        config.upper_turn_airspeed_mps = Some(10.0);
        let mut c = DsCycleController::new(config, None).unwrap();
        c.update(&obs(0.0, 76.3, 30.0, 110.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::UpperTurn);
        c.update(&obs(1.0, 70.0, 30.0, 245.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Dive);
        // sinking at 8 m/s with a 1 s lead: the turn starts 8 m above the bottom
        let mut o = obs(2.0, 11.5, 30.0, 250.0);
        o.velocity_ned_mps.z = 8.0;
        c.update(&o, 0.02);
        assert_eq!(c.phase(), CyclePhase::Dive);
        o.position_ned_m.z = -10.9;
        c.update(&o, 0.02);
        assert_eq!(c.phase(), CyclePhase::LowerTurn);
    }

    #[test]
    fn turns_blend_into_the_next_leg_past_crosswind() {
        let config = CycleConfig {
            powered_duration_s: 0.0,
            lower_turn_climb_within_rad: 90f64.to_radians(),
            upper_turn_dive_within_rad: 90f64.to_radians(),
            upper_turn_airspeed_mps: Some(10.0),
            ..cfg()
        };
        let mut c = DsCycleController::new(config, None).unwrap();
        // upper turn, heading 150° is 60° off upwind (90°): still the upper turn's +10°
        c.update(&obs(0.0, 80.0, 20.0, 150.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::UpperTurn);
        let gamma = |c: &DsCycleController| c.autopilot.cascade_state().flight_path_rad.unwrap();
        assert!((gamma(&c) - 10f64.to_radians()).abs() < 1e-12);
        // 200° is 110° off upwind, 70° off downwind: the dive's flight path
        c.update(&obs(0.1, 80.0, 20.0, 200.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::UpperTurn);
        assert!((gamma(&c) + 15f64.to_radians()).abs() < 1e-12);
        c.update(&obs(0.2, 60.0, 25.0, 245.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Dive);
        c.update(&obs(0.3, 3.0, 25.0, 250.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::LowerTurn);
        // 150° off upwind: hold the bottom altitude
        assert_eq!(c.status().target_altitude_m, Some(10.0 * FT_M));
        // 60° off upwind (heading 150°, turning left toward 110°): the climb's flight path
        c.update(&obs(0.4, 3.0, 25.0, 150.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::LowerTurn);
        assert_eq!(c.status().target_altitude_m, None);
        assert!((gamma(&c) - c.config().climb_flight_path_rad).abs() < 1e-12);
    }

    #[test]
    fn a_slow_climb_goes_on_to_its_speed_ratio_and_the_floor_hands_over_early() {
        let config = CycleConfig {
            powered_duration_s: 0.0,
            upper_turn_speed_ratio: 0.7,
            stall_factor: 1.6,
            ..cfg()
        };
        // V_s 12 m/s: the threshold 19.2 m/s is above the 20 m/s at the start of the climb …
        let mut c = DsCycleController::new(config, Some(12.0)).unwrap();
        c.update(&obs(0.0, 10.0, 20.0, 110.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Climb);
        // … so the climb goes on below it, to 0.7 · 20 = 14 m/s …
        c.update(&obs(1.0, 20.0, 14.5, 110.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Climb);
        c.update(&obs(2.0, 25.0, 13.9, 110.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::UpperTurn);
        // … but never below 1.1 V_s = 13.2 m/s: a climb from 16 m/s turns at 13.2, not 11.2.
        let mut c = DsCycleController::new(config, Some(12.0)).unwrap();
        c.update(&obs(0.0, 10.0, 16.0, 110.0), 0.02);
        c.update(&obs(1.0, 14.0, 13.3, 110.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Climb);
        c.update(&obs(2.0, 15.0, 13.1, 110.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::UpperTurn);
        // An upper turn that falls to the lower turn's start (3.05 m + the 1.3-m lead) hands
        // over to the lower turn before it has reached the dive heading.
        let mut low = obs(3.0, 4.0, 15.0, 150.0);
        c.update(&low, 0.02);
        assert_eq!(c.phase(), CyclePhase::UpperTurn, "level: no hand-over");
        low.velocity_ned_mps.z = 3.0;
        c.update(&low, 0.02);
        assert_eq!(c.phase(), CyclePhase::LowerTurn, "sinking: the lower turn");
    }

    #[test]
    fn an_overshot_turn_still_ends() {
        let mut c = DsCycleController::new(
            CycleConfig {
                powered_duration_s: 0.0,
                ..cfg()
            },
            Some(12.0),
        )
        .unwrap();
        c.update(&obs(0.0, 80.0, 20.0, 110.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::UpperTurn);
        // target 250°, the heading jumped past it to 280° between two updates
        c.update(&obs(1.0, 70.0, 20.0, 280.0), 0.02);
        assert_eq!(c.phase(), CyclePhase::Dive);
    }

    #[test]
    fn negative_offset_mirrors_the_cycle() {
        let config = CycleConfig {
            powered_duration_s: 0.0,
            progress_heading_offset_rad: -0.3,
            ..cfg()
        };
        let mut c = DsCycleController::new(config, Some(12.0)).unwrap();
        c.update(&obs(0.0, 80.0, 20.0, 90.0), 0.02);
        assert!(
            c.autopilot.cascade_state().turn_rate_radps.unwrap() < 0.0,
            "upper turn to the left"
        );
    }

    #[test]
    fn validation() {
        let e = DsCycleController::new(cfg(), None).unwrap_err().to_string();
        assert!(
            e.starts_with("cycle.upper_turn_airspeed_mps: expected a value"),
            "{e}"
        );
        let bad = CycleConfig {
            bottom_altitude_m: 100.0,
            ..cfg()
        };
        let e = DsCycleController::new(bad, Some(12.0))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "cycle.top_altitude_m: expected greater than cycle.bottom_altitude_m (100)"
        );
        let bad = CycleConfig {
            stall_factor: 0.9,
            ..cfg()
        };
        assert!(DsCycleController::new(bad, Some(12.0)).is_err());
        let c: CycleConfig =
            ron::from_str("(top_altitude_m: 60.0, powered_duration_s: 0.0)").unwrap();
        assert_eq!(c.bottom_altitude_m, 10.0 * FT_M);
        assert!(ron::from_str::<CycleConfig>("(top_m: 60.0)").is_err());
    }
}
