//! The cascaded autopilot of Joseph (2021) §3.2.3.2 (Fig. 3.32, 3.36–3.38, Table 3.5).
//!
//! Longitudinal chain (outer to inner), each arrow one PID loop:
//!
//! ```text
//! altitude hold → rate of climb ḣ_c → flight-path angle γ_c → pitch θ_c (−17°…+20°) → elevator
//! ```
//!
//! Lateral-directional chain:
//!
//! ```text
//! heading → turn rate ψ̇_c (±25°/s) → bank φ_c → aileron;   sideslip β → rudder
//! ```
//!
//! Each loop can be entered at any level through [`VerticalMode`] and [`LateralMode`]. Where a
//! loop has an exact kinematic relation it is used as a feedforward and the PID only corrects it:
//!
//! * `γ_c = asin(ḣ_c / V) + PID_ḣ(ḣ_c − ḣ)` (ḣ = V sin γ with the air at rest vertically);
//! * `θ_c = γ_c + α cos φ + PID_γ(γ_c − γ)` (θ ≈ γ + α cos φ for small sideslip);
//! * `φ_c = atan(V ψ̇_c / g) + PID_ψ̇(ψ̇_c − ψ̇)` (the coordinated level turn).
//!
//! The thesis' Table 3.5 gains were tuned in feet and degrees for its Simulink model; the values
//! used here, their conversion and every retuning are listed on [`AutopilotConfig::default`] and
//! in the crate README.
//!
//! The pitch command is also capped so that α stays below `alpha_limit_rad` (stall protection,
//! see [`AutopilotConfig::alpha_limit_rad`]).

use serde::{Deserialize, Serialize};

use crate::error::{GuidanceError, Result, in_range, positive};
use crate::observation::{Observation, STANDARD_GRAVITY_MPS2};
use crate::pid::{Pid, PidConfig, wrap_pi};
use crate::{Controller, ControllerStatus, SurfaceCommand};

/// Which level of the longitudinal chain is commanded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum VerticalMode {
    /// Hold an altitude (m above ground) through the whole chain.
    Altitude {
        /// Target height (m).
        altitude_m: f64,
    },
    /// Hold a rate of climb (m/s, positive up).
    ClimbRate {
        /// Commanded rate of climb (m/s).
        climb_rate_mps: f64,
    },
    /// Hold an air-relative flight-path angle (rad).
    FlightPath {
        /// Commanded flight-path angle (rad).
        flight_path_rad: f64,
    },
    /// Hold a pitch attitude (rad); still limited to the pitch limits.
    Pitch {
        /// Commanded pitch angle (rad).
        pitch_rad: f64,
    },
}

/// Which level of the lateral chain is commanded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum LateralMode {
    /// Hold an air-relative heading (rad, clockwise from north).
    Heading {
        /// Target heading (rad).
        heading_rad: f64,
    },
    /// Hold a turn rate (rad/s, positive clockwise seen from above); limited to the turn-rate limit.
    TurnRate {
        /// Commanded heading rate (rad/s).
        turn_rate_radps: f64,
    },
    /// Hold a bank angle (rad, positive right wing down); limited to the bank limit.
    Bank {
        /// Commanded bank angle (rad).
        bank_rad: f64,
    },
}

/// One autopilot command: the two modes and the throttle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutopilotCommand {
    /// Longitudinal mode and target.
    pub vertical: VerticalMode,
    /// Lateral mode and target.
    pub lateral: LateralMode,
    /// Throttle 0…1, passed through.
    #[serde(default)]
    pub throttle: f64,
}

/// Surface sign conventions: the deflection sign that produces a positive body moment.
///
/// The aero model decides which way a positive deflection moves the aircraft; the autopilot needs
/// only to know the sign of each control derivative.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSigns {
    /// Sign of `Cm_δe` (+1 if a positive elevator pitches the nose up).
    pub elevator_pitch_up: f64,
    /// Sign of `Cl_δa` (+1 if a positive aileron rolls right wing down).
    pub aileron_roll_right: f64,
    /// Sign of `Cn_δr` (+1 if a positive rudder yaws the nose right).
    pub rudder_yaw_right: f64,
}

impl Default for SurfaceSigns {
    /// The aero crate's convention (Stevens, Lewis & Johnson, *Aircraft Control and Simulation*,
    /// 3rd ed. §2.3): positive elevator trailing edge down (`Cm_δe < 0`), positive aileron right
    /// trailing edge down (`Cl_δa < 0`), positive rudder trailing edge left (`Cn_δr < 0`).
    fn default() -> Self {
        Self {
            elevator_pitch_up: -1.0,
            aileron_roll_right: -1.0,
            rudder_yaw_right: -1.0,
        }
    }
}

/// Gains and limits of the whole cascade.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AutopilotConfig {
    /// Altitude error (m) → commanded rate of climb (m/s).
    pub altitude: PidConfig,
    /// Rate-of-climb error (m/s) → flight-path angle correction (rad).
    pub climb_rate: PidConfig,
    /// Flight-path angle error (rad) → pitch correction (rad).
    pub flight_path: PidConfig,
    /// Pitch error (rad) → elevator (rad, before the sign convention).
    pub pitch: PidConfig,
    /// Heading error (rad) → commanded turn rate (rad/s).
    pub heading: PidConfig,
    /// Turn-rate error (rad/s) → bank correction (rad).
    pub turn_rate: PidConfig,
    /// Bank error (rad) → aileron (rad, before the sign convention).
    pub bank: PidConfig,
    /// Sideslip error (rad) → rudder (rad, before the sign convention).
    pub sideslip: PidConfig,
    /// Lowest commanded pitch (rad); −17° in Joseph (2021) Table 3.5.
    pub pitch_min_rad: f64,
    /// Highest commanded pitch (rad); +20° in Joseph (2021) Table 3.5.
    pub pitch_max_rad: f64,
    /// Largest commanded turn rate (rad/s); 25°/s in Joseph (2021) Table 3.5.
    pub turn_rate_limit_radps: f64,
    /// Largest commanded bank (rad).
    pub bank_limit_rad: f64,
    /// Largest commanded flight-path angle magnitude (rad).
    pub flight_path_limit_rad: f64,
    /// Angle-of-attack limit of the pitch command (rad), the stall protection; `None` disables.
    pub alpha_limit_rad: Option<f64>,
    /// Surface sign conventions.
    pub signs: SurfaceSigns,
}

impl Default for AutopilotConfig {
    /// Table 3.5 of Joseph (2021), converted to SI and radians, retuned where stated.
    ///
    /// | loop | Table 3.5 (ft, deg) P / I / D | here (SI, rad) P / I / D | why |
    /// |---|---|---|---|
    /// | altitude → ḣ | 0.07 / 0.0005 / 0.0001 | 0.25 / 0.0 / 0.0 | 1/s in both unit systems; raised because the thesis' 0.07 s⁻¹ (14 s time constant) is too slow for a 15 s cycle; the integral is dropped because the ḣ loop below already removes steady error |
    /// | ḣ → γ | 0.02 / 0.1 / 0.001 | 0.02 / 0.02 / 0 | deg per ft/s → rad per m/s is ×0.0573, but a feedforward `asin(ḣ/V)` now carries the bulk, so only a small correction is left |
    /// | γ → θ | 0.8 / 0.5 / 0 | 0.8 / 0.5 / 0 | deg/deg = rad/rad; kept, on top of the `γ + α cos φ` feedforward |
    /// | θ → δe | 1 / 0.0025 / 0.0007 | 1.0 / 0.5 / 0.1 | rad/rad; P kept; I and D raised: the thesis' near-zero integral leaves no way to find the trim elevator, and the 6-DoF albatross UAV needs pitch-rate damping. (Kp 2, Kd 0.3 drove a rate-limited elevator limit cycle at 2.5 Hz.) |
    /// | ψ → ψ̇ | 0.7 / 0 / 0 | 0.7 / 0 / 0 | deg/s per deg = 1/s; kept |
    /// | ψ̇ → φ | 0.2 / 0 / 0.04 | 0.3 / 0.1 / 0 | the thesis drove the aileron directly; here the loop corrects the coordinated-turn bank feedforward |
    /// | φ → δa | (none) | 0.5 / 0.1 / 0.3 | assumed: the thesis has no bank loop; tuned on the 6-DoF albatross UAV (Kp 1, Kd 0.1 left a ±15° roll wobble after a 180° turn, these leave ±1°) |
    /// | β → δr | "yaw hold" 8 / 1.2 / 1.8 | 1.0 / 0.5 / 0 | the thesis' yaw-hold input is not defined; a sideslip loop is used, gain assumed |
    fn default() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        // Surface travel ±25° is assumed, because the thesis does not list surface limits.
        let surface = 25.0 * deg;
        let mut pitch = PidConfig::new(1.0, 0.5, 0.1, -surface, surface);
        // assumed, because the thesis gives no actuator model: 120°/s is a typical hobby servo
        pitch.rate_limit_per_s = Some(120.0 * deg);
        let mut bank = PidConfig::new(0.5, 0.1, 0.3, -surface, surface);
        bank.rate_limit_per_s = Some(120.0 * deg);
        let mut sideslip = PidConfig::new(1.0, 0.5, 0.0, -surface, surface);
        // ḣ limits ±10 m/s: assumed, about half the airframe's cruise speed. The slew limit of
        // 2 m/s² (assumed, 0.2 g of vertical acceleration) turns an altitude step into a smooth
        // pull-up instead of a jump of γ_c that spikes α (seen on the albatross UAV closed loop).
        let mut altitude = PidConfig::new(0.25, 0.0, 0.0, -10.0, 10.0);
        altitude.rate_limit_per_s = Some(2.0);
        sideslip.rate_limit_per_s = Some(120.0 * deg);
        Self {
            // ḣ limits ±10 m/s: assumed, about half the airframe's cruise speed
            altitude,
            climb_rate: PidConfig::new(0.02, 0.02, 0.0, -10.0 * deg, 10.0 * deg),
            flight_path: PidConfig::new(0.8, 0.5, 0.0, -15.0 * deg, 15.0 * deg),
            pitch,
            heading: PidConfig::new(0.7, 0.0, 0.0, -25.0 * deg, 25.0 * deg),
            turn_rate: PidConfig::new(0.3, 0.1, 0.0, -20.0 * deg, 20.0 * deg),
            bank,
            sideslip,
            pitch_min_rad: -17.0 * deg,
            pitch_max_rad: 20.0 * deg,
            turn_rate_limit_radps: 25.0 * deg,
            // assumed, because Table 3.5 limits the turn rate only: 60° bank = 2 g level turn
            bank_limit_rad: 60.0 * deg,
            // assumed: ±30° keeps the γ loop inside the pitch limits with α up to ~10°
            flight_path_limit_rad: 30.0 * deg,
            // assumed: the thesis' saturators exist "to prevent the outer loops from steering the
            // UAV into unrecoverable stall conditions" (§3.2.3.2) but no α limit is given; the
            // albatross-uav file stalls at 10.4°, and 8° leaves 2.4° for overshoot and gusts
            alpha_limit_rad: Some(8.0 * deg),
            signs: SurfaceSigns::default(),
        }
    }
}

impl AutopilotConfig {
    /// Check every gain and limit; `field` prefixes error paths (for example `autopilot`).
    pub fn validate(&self, field: &str) -> Result<()> {
        self.altitude.validate(&format!("{field}.altitude"))?;
        self.climb_rate.validate(&format!("{field}.climb_rate"))?;
        self.flight_path.validate(&format!("{field}.flight_path"))?;
        self.pitch.validate(&format!("{field}.pitch"))?;
        self.heading.validate(&format!("{field}.heading"))?;
        self.turn_rate.validate(&format!("{field}.turn_rate"))?;
        self.bank.validate(&format!("{field}.bank"))?;
        self.sideslip.validate(&format!("{field}.sideslip"))?;
        let half_pi = std::f64::consts::FRAC_PI_2;
        in_range(
            &format!("{field}.pitch_min_rad"),
            self.pitch_min_rad,
            -half_pi,
            0.0,
            "in [−π/2, 0]",
        )?;
        in_range(
            &format!("{field}.pitch_max_rad"),
            self.pitch_max_rad,
            0.0,
            half_pi,
            "in [0, π/2]",
        )?;
        positive(
            &format!("{field}.turn_rate_limit_radps"),
            self.turn_rate_limit_radps,
        )?;
        in_range(
            &format!("{field}.bank_limit_rad"),
            self.bank_limit_rad,
            0.0,
            1.5,
            "in (0, 1.5]",
        )?;
        positive(&format!("{field}.bank_limit_rad"), self.bank_limit_rad)?;
        in_range(
            &format!("{field}.flight_path_limit_rad"),
            self.flight_path_limit_rad,
            0.0,
            half_pi,
            "in (0, π/2]",
        )?;
        positive(
            &format!("{field}.flight_path_limit_rad"),
            self.flight_path_limit_rad,
        )?;
        for (name, s) in [
            ("elevator_pitch_up", self.signs.elevator_pitch_up),
            ("aileron_roll_right", self.signs.aileron_roll_right),
            ("rudder_yaw_right", self.signs.rudder_yaw_right),
        ] {
            if s != 1.0 && s != -1.0 {
                return Err(GuidanceError::InvalidParameter {
                    field: format!("{field}.signs.{name}"),
                    expected: "+1 or −1",
                    value: s,
                });
            }
        }
        Ok(())
    }
}

/// The intermediate commands of the cascade at the last update, for logs and tests.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct CascadeState {
    /// Commanded rate of climb (m/s), when the altitude or climb-rate loop is active.
    pub climb_rate_mps: Option<f64>,
    /// Commanded flight-path angle (rad), when a loop above pitch is active.
    pub flight_path_rad: Option<f64>,
    /// Commanded pitch (rad).
    pub pitch_rad: f64,
    /// Commanded turn rate (rad/s), when the heading or turn-rate loop is active.
    pub turn_rate_radps: Option<f64>,
    /// Commanded bank (rad).
    pub bank_rad: f64,
}

/// The running cascade of Joseph (2021) §3.2.3.2: eight PID loops and their limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Autopilot {
    config: AutopilotConfig,
    altitude: Pid,
    climb_rate: Pid,
    flight_path: Pid,
    pitch: Pid,
    heading: Pid,
    turn_rate: Pid,
    bank: Pid,
    sideslip: Pid,
    state: CascadeState,
}

impl Autopilot {
    /// Build the cascade after validating `config`; `field` prefixes error paths.
    pub fn new(config: AutopilotConfig, field: &str) -> Result<Self> {
        config.validate(field)?;
        Ok(Self {
            altitude: Pid::new(config.altitude, field)?,
            climb_rate: Pid::new(config.climb_rate, field)?,
            flight_path: Pid::new(config.flight_path, field)?,
            pitch: Pid::new(config.pitch, field)?,
            heading: Pid::new(config.heading, field)?,
            turn_rate: Pid::new(config.turn_rate, field)?,
            bank: Pid::new(config.bank, field)?,
            sideslip: Pid::new(config.sideslip, field)?,
            config,
            state: CascadeState::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &AutopilotConfig {
        &self.config
    }

    /// The intermediate commands of the last update.
    pub fn cascade_state(&self) -> CascadeState {
        self.state
    }

    /// Zero every loop.
    pub fn reset(&mut self) {
        for pid in [
            &mut self.altitude,
            &mut self.climb_rate,
            &mut self.flight_path,
            &mut self.pitch,
            &mut self.heading,
            &mut self.turn_rate,
            &mut self.bank,
            &mut self.sideslip,
        ] {
            pid.reset();
        }
        self.state = CascadeState::default();
    }

    /// Bumpless engagement: preload the surface loops so that, at the observed attitude, the first
    /// update returns `elevator_rad`, `aileron_rad` and `rudder_rad` (for example the trim
    /// deflections). The outer loops start from zero integral.
    pub fn engage(
        &mut self,
        observation: &Observation,
        elevator_rad: f64,
        aileron_rad: f64,
        rudder_rad: f64,
    ) {
        self.reset();
        let s = self.config.signs;
        self.pitch.reset_bumpless(
            observation.pitch_rad,
            observation.pitch_rad,
            elevator_rad * s.elevator_pitch_up,
        );
        self.bank.reset_bumpless(
            observation.roll_rad,
            observation.roll_rad,
            aileron_rad * s.aileron_roll_right,
        );
        // The rudder loop sees −β: a positive sideslip (air from the right) needs nose-right yaw.
        self.sideslip
            .reset_bumpless(0.0, -observation.beta_rad, rudder_rad * s.rudder_yaw_right);
    }

    /// One step: surface deflections for `command` given `observation`.
    pub fn update(
        &mut self,
        command: &AutopilotCommand,
        observation: &Observation,
        dt_s: f64,
    ) -> SurfaceCommand {
        let c = self.config;
        let o = observation;
        let v = o.airspeed_mps.max(1.0);

        // Longitudinal chain.
        let mut state = CascadeState::default();
        let climb_rate_cmd =
            climb_rate_command(&mut self.altitude, command.vertical, o.height_m(), dt_s);
        state.climb_rate_mps = climb_rate_cmd;
        let flight_path_cmd = match (command.vertical, climb_rate_cmd) {
            (_, Some(hdot)) => {
                let feedforward = (hdot / v).clamp(-0.9, 0.9).asin();
                Some(feedforward + self.climb_rate.update(hdot, o.climb_rate_mps(), dt_s))
            }
            (VerticalMode::FlightPath { flight_path_rad }, None) => {
                self.climb_rate.reset();
                Some(flight_path_rad)
            }
            _ => {
                self.climb_rate.reset();
                None
            }
        }
        .map(|g| g.clamp(-c.flight_path_limit_rad, c.flight_path_limit_rad));
        state.flight_path_rad = flight_path_cmd;
        let pitch_cmd = match (command.vertical, flight_path_cmd) {
            (_, Some(gamma)) => {
                let feedforward = gamma + o.alpha_rad * o.roll_rad.cos();
                feedforward + self.flight_path.update(gamma, o.flight_path_air_rad, dt_s)
            }
            (VerticalMode::Pitch { pitch_rad }, None) => {
                self.flight_path.reset();
                pitch_rad
            }
            _ => unreachable_pitch(o),
        }
        .clamp(c.pitch_min_rad, c.pitch_max_rad);
        // Stall protection: no pitch command that would raise α above the limit at the present
        // flight path (θ ≈ γ + α cos φ, so Δθ = Δα cos φ); it wins over the pitch limits.
        let pitch_cmd = match c.alpha_limit_rad {
            Some(limit) => {
                pitch_cmd.min(o.pitch_rad + (limit - o.alpha_rad) * o.roll_rad.cos().max(0.0))
            }
            None => pitch_cmd,
        };
        state.pitch_rad = pitch_cmd;
        let elevator = c.signs.elevator_pitch_up * self.pitch.update(pitch_cmd, o.pitch_rad, dt_s);

        // Lateral chain.
        let turn_rate_cmd = match command.lateral {
            LateralMode::Heading { heading_rad } => Some(self.heading.update_angle(
                heading_rad,
                o.heading_air_rad,
                dt_s,
            )),
            LateralMode::TurnRate { turn_rate_radps } => {
                self.heading.reset();
                Some(turn_rate_radps)
            }
            LateralMode::Bank { .. } => {
                self.heading.reset();
                None
            }
        }
        .map(|r| r.clamp(-c.turn_rate_limit_radps, c.turn_rate_limit_radps));
        state.turn_rate_radps = turn_rate_cmd;
        let bank_cmd = match (command.lateral, turn_rate_cmd) {
            (_, Some(rate)) => {
                let feedforward = (v * rate / STANDARD_GRAVITY_MPS2).atan();
                feedforward + self.turn_rate.update(rate, o.yaw_rate_radps(), dt_s)
            }
            (LateralMode::Bank { bank_rad }, None) => {
                self.turn_rate.reset();
                bank_rad
            }
            _ => 0.0,
        }
        .clamp(-c.bank_limit_rad, c.bank_limit_rad);
        state.bank_rad = bank_cmd;
        let aileron =
            c.signs.aileron_roll_right * self.bank.update_angle(bank_cmd, o.roll_rad, dt_s);
        let rudder = c.signs.rudder_yaw_right * self.sideslip.update(0.0, -o.beta_rad, dt_s);

        self.state = state;
        SurfaceCommand {
            elevator_rad: elevator,
            aileron_rad: aileron,
            rudder_rad: rudder,
            throttle: command.throttle.clamp(0.0, 1.0),
            wingspan_m: None,
        }
    }

    /// Rate-of-climb calculator of Joseph (2021) §3.2.3.1 (Fig. 3.35): the rate of climb that
    /// reaches `target_altitude_m` exactly when the aircraft covers `horizontal_distance_m` at
    /// its present ground speed, so that it keeps climbing or gliding instead of levelling off
    /// early. Limited to the altitude loop's output range.
    pub fn climb_rate_to_reach(
        &self,
        observation: &Observation,
        target_altitude_m: f64,
        horizontal_distance_m: f64,
    ) -> f64 {
        let c = &self.config.altitude;
        let dh = target_altitude_m - observation.height_m();
        let speed = observation.ground_speed_mps().max(1.0);
        let time_to_go_s = (horizontal_distance_m / speed).max(1e-3);
        (dh / time_to_go_s).clamp(c.output_min, c.output_max)
    }
}

/// The inner loops a guidance law (the dynamic-soaring cycle) drives: from an
/// [`AutopilotCommand`] to a model's controls. [`Autopilot`] is the 6-DoF cascade;
/// [`crate::point_mass::PointMassAutopilot`] inverts the point-mass equations.
pub trait InnerLoop: Send + std::fmt::Debug {
    /// The model's controls.
    type Controls: Copy + std::fmt::Debug;

    /// Controls that fly `command` from `observation`; never fails.
    fn command(
        &mut self,
        command: &AutopilotCommand,
        observation: &Observation,
        dt_s: f64,
    ) -> Self::Controls;

    /// The intermediate commands of the last call.
    fn cascade_state(&self) -> CascadeState;

    /// Forget all loop state.
    fn reset(&mut self);

    /// Whether a throttle gives thrust: false for an airframe without propulsion, on which a
    /// guidance law skips its powered phases. `true` unless the inner loop knows better (the
    /// 6-DoF cascade does not see the airframe's propulsion).
    fn has_propulsion(&self) -> bool {
        true
    }

    /// The height (m) this inner loop loses pulling out of the present descent to level
    /// flight, if it can predict it; `None` (the default) when it cannot, and a guidance law
    /// then keeps its own lead.
    fn pull_out_height_m(&self, _observation: &Observation) -> Option<f64> {
        None
    }
}

impl InnerLoop for Autopilot {
    type Controls = SurfaceCommand;

    fn command(
        &mut self,
        command: &AutopilotCommand,
        observation: &Observation,
        dt_s: f64,
    ) -> SurfaceCommand {
        self.update(command, observation, dt_s)
    }

    fn cascade_state(&self) -> CascadeState {
        self.state
    }

    fn reset(&mut self) {
        Autopilot::reset(self);
    }
}

/// Pitch mode always yields a pitch target; the other vertical modes always yield a flight-path
/// target. This arm is kept total (no panic) by holding the present pitch.
fn unreachable_pitch(observation: &Observation) -> f64 {
    observation.pitch_rad
}

/// The autopilot holding a fixed command (altitude / climb rate / pitch and heading / bank):
/// Joseph (2021) §3.2.3.2 without a waypoint controller on top.
#[derive(Debug, Clone, PartialEq)]
pub struct HoldController {
    autopilot: Autopilot,
    command: AutopilotCommand,
    period_s: f64,
}

impl HoldController {
    /// Build a hold controller calling the cascade every `period_s`.
    pub fn new(config: AutopilotConfig, command: AutopilotCommand, period_s: f64) -> Result<Self> {
        positive("hold.period_s", period_s)?;
        for (field, value) in match command.vertical {
            VerticalMode::Altitude { altitude_m } => {
                [("hold.command.vertical.altitude_m", altitude_m)]
            }
            VerticalMode::ClimbRate { climb_rate_mps } => {
                [("hold.command.vertical.climb_rate_mps", climb_rate_mps)]
            }
            VerticalMode::FlightPath { flight_path_rad } => {
                [("hold.command.vertical.flight_path_rad", flight_path_rad)]
            }
            VerticalMode::Pitch { pitch_rad } => [("hold.command.vertical.pitch_rad", pitch_rad)],
        } {
            crate::error::finite(field, value)?;
        }
        let lateral = match command.lateral {
            LateralMode::Heading { heading_rad } => {
                ("hold.command.lateral.heading_rad", heading_rad)
            }
            LateralMode::TurnRate { turn_rate_radps } => {
                ("hold.command.lateral.turn_rate_radps", turn_rate_radps)
            }
            LateralMode::Bank { bank_rad } => ("hold.command.lateral.bank_rad", bank_rad),
        };
        crate::error::finite(lateral.0, lateral.1)?;
        in_range(
            "hold.command.throttle",
            command.throttle,
            0.0,
            1.0,
            "in [0, 1]",
        )?;
        Ok(Self {
            autopilot: Autopilot::new(config, "hold.autopilot")?,
            command,
            period_s,
        })
    }

    /// The cascade, for bumpless engagement and inspection.
    pub fn autopilot_mut(&mut self) -> &mut Autopilot {
        &mut self.autopilot
    }

    /// Change the held command.
    pub fn set_command(&mut self, command: AutopilotCommand) {
        self.command = command;
    }
}

impl Controller for HoldController {
    type Controls = SurfaceCommand;

    fn update(&mut self, observation: &Observation, dt_s: f64) -> SurfaceCommand {
        self.autopilot.update(&self.command, observation, dt_s)
    }

    fn status(&self) -> ControllerStatus {
        let mut s = ControllerStatus::phase("hold");
        if let VerticalMode::Altitude { altitude_m } = self.command.vertical {
            s.target_altitude_m = Some(altitude_m);
        }
        if let LateralMode::Heading { heading_rad } = self.command.lateral {
            s.target_heading_rad = Some(wrap_pi(heading_rad));
        }
        s.target_climb_rate_mps = self.autopilot.cascade_state().climb_rate_mps;
        s
    }

    fn reset(&mut self) {
        self.autopilot.reset();
    }

    fn period_s(&self) -> f64 {
        self.period_s
    }
}

/// The climb rate the vertical mode asks for (m/s): the altitude loop's output when holding an
/// altitude, the commanded rate itself, or none (attitude and flight-path modes). The altitude
/// loop is reset whenever it is not the one in charge, so it re-engages without a stale integral.
pub(crate) fn climb_rate_command(
    altitude: &mut Pid,
    vertical: VerticalMode,
    height_m: f64,
    dt_s: f64,
) -> Option<f64> {
    match vertical {
        VerticalMode::Altitude { altitude_m } => Some(altitude.update(altitude_m, height_m, dt_s)),
        VerticalMode::ClimbRate { climb_rate_mps } => {
            altitude.reset();
            Some(climb_rate_mps)
        }
        _ => {
            altitude.reset();
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn autopilot() -> Autopilot {
        Autopilot::new(AutopilotConfig::default(), "autopilot").unwrap()
    }

    #[test]
    fn default_gains_are_valid_and_keep_thesis_limits() {
        let c = AutopilotConfig::default();
        c.validate("autopilot").unwrap();
        assert!((c.pitch_min_rad.to_degrees() + 17.0).abs() < 1e-12);
        assert!((c.pitch_max_rad.to_degrees() - 20.0).abs() < 1e-12);
        assert!((c.turn_rate_limit_radps.to_degrees() - 25.0).abs() < 1e-12);
    }

    #[test]
    fn pitch_command_is_limited_to_thesis_range() {
        let mut ap = autopilot();
        let o = Observation::level(0.0, 10.0, 20.0);
        let up = AutopilotCommand {
            vertical: VerticalMode::Altitude { altitude_m: 1000.0 },
            lateral: LateralMode::Heading { heading_rad: 0.0 },
            throttle: 0.0,
        };
        ap.update(&up, &o, 0.02);
        assert!(ap.cascade_state().pitch_rad <= 20f64.to_radians() + 1e-12);
        let down = AutopilotCommand {
            vertical: VerticalMode::Pitch { pitch_rad: -1.0 },
            ..up
        };
        ap.update(&down, &o, 0.02);
        assert!((ap.cascade_state().pitch_rad + 17f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn turn_rate_is_limited_and_bank_follows_coordinated_turn() {
        let mut ap = autopilot();
        let o = Observation::level(0.0, 10.0, 20.0);
        let cmd = AutopilotCommand {
            vertical: VerticalMode::Pitch { pitch_rad: 0.0 },
            lateral: LateralMode::Heading { heading_rad: 3.0 },
            throttle: 0.0,
        };
        ap.update(&cmd, &o, 0.02);
        let s = ap.cascade_state();
        let rate = s.turn_rate_radps.unwrap();
        assert!(
            (rate - 25f64.to_radians()).abs() < 1e-12,
            "0.7·3 rad/s is clipped to 25°/s"
        );
        // First step: the turn-rate PID adds Kp·(ψ̇_c − 0) + Ki·ψ̇_c·dt to atan(V ψ̇_c / g).
        let ff = (20.0 * rate / STANDARD_GRAVITY_MPS2).atan();
        let expected = ff + 0.3 * rate + 0.1 * rate * 0.02;
        assert!(
            (s.bank_rad - expected.min(60f64.to_radians())).abs() < 1e-9,
            "{} vs {expected}",
            s.bank_rad
        );
    }

    #[test]
    fn nose_up_command_gives_nose_up_elevator() {
        let mut ap = autopilot();
        let o = Observation::level(0.0, 10.0, 20.0);
        let cmd = AutopilotCommand {
            vertical: VerticalMode::Pitch { pitch_rad: 0.1 },
            lateral: LateralMode::Bank { bank_rad: 0.2 },
            throttle: 2.0,
        };
        let u = ap.update(&cmd, &o, 0.02);
        let s = AutopilotConfig::default().signs;
        assert!(u.elevator_rad * s.elevator_pitch_up > 0.0);
        assert!(u.aileron_rad * s.aileron_roll_right > 0.0);
        assert_eq!(u.throttle, 1.0, "throttle is clamped to [0, 1]");
    }

    #[test]
    fn engage_is_bumpless() {
        let mut ap = autopilot();
        let mut o = Observation::level(0.0, 10.0, 20.0);
        o.pitch_rad = 0.05;
        o.roll_rad = 0.0;
        ap.engage(&o, -0.03, 0.0, 0.0);
        let cmd = AutopilotCommand {
            vertical: VerticalMode::Pitch { pitch_rad: 0.05 },
            lateral: LateralMode::Bank { bank_rad: 0.0 },
            throttle: 0.0,
        };
        let u = ap.update(&cmd, &o, 0.02);
        assert!((u.elevator_rad + 0.03).abs() < 1e-12, "{}", u.elevator_rad);
        assert!(u.aileron_rad.abs() < 1e-12);
    }

    #[test]
    fn climb_rate_calculator_reaches_target_at_the_waypoint() {
        let ap = autopilot();
        let o = Observation::level(0.0, 10.0, 20.0);
        // 20 m to climb over 200 m at 20 m/s: 10 s to go, so 2 m/s.
        assert!((ap.climb_rate_to_reach(&o, 30.0, 200.0) - 2.0).abs() < 1e-12);
        // Far below a near waypoint: limited to the altitude loop's 10 m/s.
        assert_eq!(ap.climb_rate_to_reach(&o, 500.0, 10.0), 10.0);
    }

    #[test]
    fn hold_controller_rejects_bad_throttle() {
        let cmd = AutopilotCommand {
            vertical: VerticalMode::Altitude { altitude_m: 30.0 },
            lateral: LateralMode::Heading { heading_rad: 0.0 },
            throttle: 1.5,
        };
        let e = HoldController::new(AutopilotConfig::default(), cmd, 0.02).unwrap_err();
        assert_eq!(
            e.to_string(),
            "hold.command.throttle: expected in [0, 1], got 1.5"
        );
    }
}
