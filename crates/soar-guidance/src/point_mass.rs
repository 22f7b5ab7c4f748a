//! The autopilot's targets flown on the point-mass model (forward mode: lift coefficient, bank,
//! thrust), so the thesis' guidance laws (the dynamic-soaring cycle of Joseph 2021 §4.1) run on
//! both models.
//!
//! The outer loops are the 6-DoF cascade's (altitude → ḣ → γ with the `asin(ḣ/V)` feedforward,
//! heading → ψ̇, the same gains and limits, [`AutopilotConfig`]). The point mass has no attitude
//! dynamics, so the inner loops are replaced by the inverse of its equations of motion (Barnes
//! 2015, "Equations of motion", with the wind terms left to the feedback):
//!
//! ```text
//! γ̇_c = (γ_c − γ) / τ_γ                                first-order flight-path response
//! L cos μ = m (V γ̇_c + g cos γ),  L sin μ = m V cos γ ψ̇_c
//! μ = atan2(V cos γ ψ̇_c, V γ̇_c + g cos γ)               limited to the bank limit
//! C_L = L / (½ ρ V² S)                                  limited to [C_L,min, k · C_L,max]
//! ```
//!
//! When the bank is limited, lift is recomputed from the vertical equation alone
//! (`L = m (V γ̇_c + g cos γ) / cos μ`). The `k · C_L,max` cap is the stall protection, the
//! counterpart of the cascade's α limit.

use std::f64::consts::FRAC_PI_2;

use serde::{Deserialize, Serialize};
use soar_dynamics::{AnyPropulsion, PointMassControls, PointMassModel, Propulsion};

use crate::autopilot::{
    AutopilotCommand, AutopilotConfig, CascadeState, InnerLoop, LateralMode, VerticalMode,
    climb_rate_command,
};
use crate::error::{GuidanceError, Result, in_range, positive};
use crate::observation::{Observation, STANDARD_GRAVITY_MPS2};
use crate::pid::{Pid, wrap_pi};

/// What the point-mass autopilot needs of the airframe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassAirframe {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Reference wing area (m²).
    pub wing_area_m2: f64,
    /// Smallest lift coefficient of the polar.
    pub cl_min: f64,
    /// Largest lift coefficient of the polar (stall).
    pub cl_max: f64,
    /// The propulsion: a throttle is flown as the thrust this model gives at the present
    /// airspeed and density (`T = throttle·min(P/V, T_static)` for shaft power), the 6-DoF
    /// model's throttle semantics. `None` (the default) for a glider or a bird.
    #[serde(default = "no_propulsion")]
    pub propulsion: AnyPropulsion,
}

fn no_propulsion() -> AnyPropulsion {
    AnyPropulsion::None
}

impl PointMassAirframe {
    /// The airframe of a point-mass model, its propulsion included.
    pub fn of_model(model: &PointMassModel) -> Self {
        Self {
            mass_kg: model.mass_kg(),
            wing_area_m2: model.area_m2(),
            cl_min: model.polar().cl_min,
            cl_max: model.polar().cl_max,
            propulsion: *model.propulsion(),
        }
    }

    /// Whether a throttle gives any thrust (false for [`AnyPropulsion::None`]).
    pub fn has_propulsion(&self) -> bool {
        !matches!(self.propulsion, AnyPropulsion::None)
    }

    /// The thrust of `throttle` (clamped to `0..=1`) at `airspeed_mps` in air of
    /// `density_kg_m3` (N): the propulsion model's, which the point-mass model flies unclamped
    /// because it never exceeds the model's own maximum.
    pub fn thrust_n(&self, throttle: f64, airspeed_mps: f64, density_kg_m3: f64) -> f64 {
        self.propulsion
            .thrust_n(airspeed_mps, throttle, density_kg_m3)
    }

    /// Check every field.
    pub fn validate(&self, field: &str) -> Result<()> {
        positive(&format!("{field}.mass_kg"), self.mass_kg)?;
        positive(&format!("{field}.wing_area_m2"), self.wing_area_m2)?;
        positive(&format!("{field}.cl_max"), self.cl_max)?;
        crate::error::finite(&format!("{field}.cl_min"), self.cl_min)?;
        if self.cl_min >= self.cl_max {
            return Err(GuidanceError::Inconsistent {
                field: format!("{field}.cl_min"),
                expected: format!("less than {field}.cl_max ({})", self.cl_max),
            });
        }
        if let AnyPropulsion::PowerOverAirspeed(p) = self.propulsion {
            positive(&format!("{field}.propulsion.max_power_w"), p.max_power_w)?;
            positive(
                &format!("{field}.propulsion.static_thrust_n"),
                p.static_thrust_n,
            )?;
        }
        Ok(())
    }
}

/// The point-mass autopilot's own parameters, besides the outer-loop gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PointMassAutopilotConfig {
    /// Outer loops (altitude, climb rate, heading) and limits (turn rate, bank, flight path).
    /// By default the dynamic-soaring cycle's ([`crate::cycle_autopilot`]: 70°/s, 73.5°), the
    /// cycle being what this autopilot flies; the thesis' 25°/s and 60° of
    /// [`AutopilotConfig::default`] would cut the cycle's 70°/s turns to 25°/s.
    pub outer: AutopilotConfig,
    /// Time constant of the flight-path response τ_γ (s). Assumed 1 s, about the γ response of
    /// the 6-DoF cascade on the albatross UAV (the pitch and γ loops settle in 1–2 s).
    pub flight_path_time_constant_s: f64,
    /// Largest commanded γ̇ (rad/s). Assumed 0.5 rad/s (≈ 1.3 g extra at 25 m/s).
    pub flight_path_rate_limit_radps: f64,
    /// Stall protection: C_L is capped at this fraction of C_L,max. Assumed 0.77, the ratio of
    /// the cascade's 8° α limit to the albatross UAV's 10.4° stall angle on a linear lift curve.
    pub cl_max_fraction: f64,
    /// When an altitude (or climb-rate) hold needs more lift than the C_L cap gives (the
    /// pull-out of the cycle's lower turn, or a turn at the bottom), the bank gives way: the
    /// vertical component is flown first and the turn gets what is left
    /// (`cos μ = L_vertical / L_max`, wings level when even that is short). `false` scales both
    /// components alike. Assumed on, because an altitude hold near the surface (the
    /// cycle's lower turn) decides ground contact with its pull-out and only the turn's length
    /// with its bank. Flight-path modes always scale alike: the cycle's upper turn, short of lift
    /// at the top, must keep turning rather than level its wings.
    pub pull_out_bank_gives_way: bool,
    /// Controller period (s).
    pub period_s: f64,
}

impl Default for PointMassAutopilotConfig {
    fn default() -> Self {
        Self {
            outer: crate::cycle::cycle_autopilot(),
            flight_path_time_constant_s: 1.0,
            flight_path_rate_limit_radps: 0.5,
            cl_max_fraction: 0.77,
            pull_out_bank_gives_way: true,
            period_s: crate::waypoint::default_period_s(),
        }
    }
}

/// Flies [`AutopilotCommand`]s on the point-mass model (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct PointMassAutopilot {
    config: PointMassAutopilotConfig,
    airframe: PointMassAirframe,
    altitude: Pid,
    climb_rate: Pid,
    heading: Pid,
    state: CascadeState,
}

impl PointMassAutopilot {
    /// Validate and build.
    pub fn new(config: PointMassAutopilotConfig, airframe: PointMassAirframe) -> Result<Self> {
        config.outer.validate("point_mass_autopilot.outer")?;
        positive(
            "point_mass_autopilot.flight_path_time_constant_s",
            config.flight_path_time_constant_s,
        )?;
        positive(
            "point_mass_autopilot.flight_path_rate_limit_radps",
            config.flight_path_rate_limit_radps,
        )?;
        in_range(
            "point_mass_autopilot.cl_max_fraction",
            config.cl_max_fraction,
            0.1,
            1.0,
            "in [0.1, 1]",
        )?;
        positive("point_mass_autopilot.period_s", config.period_s)?;
        airframe.validate("point_mass_autopilot.airframe")?;
        Ok(Self {
            altitude: Pid::new(config.outer.altitude, "point_mass_autopilot.outer.altitude")?,
            climb_rate: Pid::new(
                config.outer.climb_rate,
                "point_mass_autopilot.outer.climb_rate",
            )?,
            heading: Pid::new(config.outer.heading, "point_mass_autopilot.outer.heading")?,
            config,
            airframe,
            state: CascadeState::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PointMassAutopilotConfig {
        &self.config
    }

    /// The largest lift per unit mass the C_L cap allows at `airspeed_mps` (m/s²).
    fn lift_max_per_mass(&self, airspeed_mps: f64, density_kg_m3: f64) -> f64 {
        let q_s = 0.5 * density_kg_m3 * airspeed_mps * airspeed_mps * self.airframe.wing_area_m2;
        q_s * self.config.cl_max_fraction * self.airframe.cl_max / self.airframe.mass_kg
    }

    /// The bank and lift per mass of a pull-out short of lift, when the bank gives way
    /// ([`PointMassAutopilotConfig::pull_out_bank_gives_way`]); otherwise the pair unchanged.
    fn give_way(
        &self,
        pair: (f64, f64),
        vertical: f64,
        holds_height: bool,
        o: &Observation,
    ) -> (f64, f64) {
        let (bank, lift) = pair;
        let lift_max = self.lift_max_per_mass(o.airspeed_mps.max(1.0), o.air_density_kg_m3);
        if !self.config.pull_out_bank_gives_way || !holds_height || lift <= lift_max {
            return pair;
        }
        if vertical >= lift_max {
            (0.0, vertical)
        } else {
            let level = (vertical / lift_max).acos().min(bank.abs());
            (level.copysign(bank), lift_max)
        }
    }
}

/// Step of the pull-out prediction (s); assumed 0.02 s, the controller period: the explicit
/// steps overstate the height lost by 1–2 % (measured against 1-ms steps on the albatross'
/// dives, 5–9 m), on the safe side.
const PULL_OUT_STEP_S: f64 = 0.02;
/// Longest pull-out predicted: 10 s in steps of [`PULL_OUT_STEP_S`] (assumed: a pull-out from a
/// vertical dive at the rate limit takes about 3 s plus 4 τ_γ).
const PULL_OUT_STEPS: usize = 500;
/// Flight path counted as level at the end of a pull-out (rad); assumed 0.5°: from there the law
/// (aiming 10° above level) loses a few millimetres more.
const PULL_OUT_LEVEL_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;

impl InnerLoop for PointMassAutopilot {
    type Controls = PointMassControls;

    fn command(
        &mut self,
        command: &AutopilotCommand,
        o: &Observation,
        dt_s: f64,
    ) -> PointMassControls {
        let c = self.config.outer;
        let g = STANDARD_GRAVITY_MPS2;
        let v = o.airspeed_mps.max(1.0);
        let gamma = o.flight_path_air_rad;
        let mut state = CascadeState::default();

        // Vertical: a flight-path target, then γ̇.
        let climb_rate_cmd =
            climb_rate_command(&mut self.altitude, command.vertical, o.height_m(), dt_s);
        state.climb_rate_mps = climb_rate_cmd;
        let holds_height = climb_rate_cmd.is_some();
        let gamma_cmd = match (command.vertical, climb_rate_cmd) {
            (_, Some(hdot)) => {
                (hdot / v).clamp(-0.9, 0.9).asin()
                    + self.climb_rate.update(hdot, o.climb_rate_mps(), dt_s)
            }
            (VerticalMode::FlightPath { flight_path_rad }, None) => {
                self.climb_rate.reset();
                flight_path_rad
            }
            // Pitch mode: the point mass has no attitude; pitch is read as the flight path.
            (VerticalMode::Pitch { pitch_rad }, None) => {
                self.climb_rate.reset();
                pitch_rad
            }
            _ => gamma,
        }
        .clamp(-c.flight_path_limit_rad, c.flight_path_limit_rad);
        state.flight_path_rad = Some(gamma_cmd);
        state.pitch_rad = gamma_cmd;
        let rate_limit = self.config.flight_path_rate_limit_radps;
        let gamma_dot = ((gamma_cmd - gamma) / self.config.flight_path_time_constant_s)
            .clamp(-rate_limit, rate_limit);

        // Lateral: ψ̇ (or a bank).
        let vertical_force = v * gamma_dot + g * gamma.cos();
        let bank_limit = c.bank_limit_rad;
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
        let (bank, lift_per_mass) = match (command.lateral, turn_rate_cmd) {
            (_, Some(rate)) => {
                let horizontal = v * gamma.cos() * rate;
                let bank = horizontal.atan2(vertical_force);
                if bank.abs() <= bank_limit {
                    (bank, horizontal.hypot(vertical_force))
                } else {
                    let bank = bank.clamp(-bank_limit, bank_limit);
                    (bank, vertical_force / bank.cos())
                }
            }
            (LateralMode::Bank { bank_rad }, None) => {
                let bank = wrap_pi(bank_rad).clamp(-bank_limit, bank_limit);
                (bank, vertical_force / bank.cos())
            }
            _ => (0.0, vertical_force),
        };
        let (bank, lift_per_mass) =
            self.give_way((bank, lift_per_mass), vertical_force, holds_height, o);
        state.bank_rad = bank;
        let q_s = 0.5 * o.air_density_kg_m3.max(1e-6) * v * v * self.airframe.wing_area_m2;
        let cl = (self.airframe.mass_kg * lift_per_mass / q_s).clamp(
            self.airframe.cl_min,
            self.config.cl_max_fraction * self.airframe.cl_max,
        );
        self.state = state;
        PointMassControls {
            lift_coefficient: if cl.is_finite() { cl } else { 0.0 },
            bank_rad: if bank.is_finite() { bank } else { 0.0 },
            thrust_n: self
                .airframe
                .thrust_n(command.throttle, o.airspeed_mps, o.air_density_kg_m3),
        }
    }

    fn cascade_state(&self) -> CascadeState {
        self.state
    }

    fn reset(&mut self) {
        self.altitude.reset();
        self.climb_rate.reset();
        self.heading.reset();
        self.state = CascadeState::default();
    }

    fn has_propulsion(&self) -> bool {
        self.airframe.has_propulsion()
    }

    /// The pull-out of this autopilot from the present flight path γ < 0 to level flight in an
    /// altitude hold, integrated with its own law (module docs) wings level (the bank gives
    /// way): `γ̇ = min(γ̇_max, (L_max(V)/m − g cos γ)/V, (γ_b − γ)/τ_γ)` with `L_max` the
    /// capped lift and `γ_b` the climb-rate loop's output limit (10°), which a hold sinking
    /// faster than it asks adds to its flight-path target; `V̇ = −g sin γ` (drag left out: below
    /// a tenth of the dive's acceleration at the polar's best L/D). The height lost is
    /// ∫ −V sin γ dt until γ is within 0.5° of level (0 when climbing or level). Measured on the
    /// wandering albatross (`scenarios/sachs-albatross-dynamic-soaring.ron`): the CG bottoms
    /// 0.4–0.5 m below the bottom altitude the prediction aims at.
    fn pull_out_height_m(&self, o: &Observation) -> Option<f64> {
        let g = STANDARD_GRAVITY_MPS2;
        let rate_limit = self.config.flight_path_rate_limit_radps;
        let tau = self.config.flight_path_time_constant_s;
        // An altitude hold sinking faster than it asks adds up to the climb-rate loop's output
        // limit to the flight-path target: the pull-out aims that far above level.
        let boost = self.config.outer.climb_rate.output_max.max(0.0);
        let rho = o.air_density_kg_m3;
        let mut gamma = o.flight_path_air_rad.max(-FRAC_PI_2);
        let mut v = o.airspeed_mps.max(1.0);
        let mut lost_m = 0.0;
        for _ in 0..PULL_OUT_STEPS {
            if gamma > -PULL_OUT_LEVEL_RAD {
                return Some(lost_m);
            }
            // Below the speed at which the capped lift holds 1 g the path steepens at first
            // (a negative rate) while the dive gains the speed to pull out.
            let lift_rate = (self.lift_max_per_mass(v, rho) - g * gamma.cos()) / v;
            let gamma_dot = rate_limit.min(lift_rate).min((boost - gamma) / tau);
            lost_m -= v * gamma.sin() * PULL_OUT_STEP_S;
            v -= g * gamma.sin() * PULL_OUT_STEP_S;
            gamma = (gamma + gamma_dot * PULL_OUT_STEP_S).max(-FRAC_PI_2);
        }
        Some(lost_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn airframe() -> PointMassAirframe {
        // The albatross UAV (Joseph 2021 Tables 3.6–3.7, as in aircraft-data/albatross-uav.ron).
        PointMassAirframe {
            mass_kg: 11.793,
            wing_area_m2: 1.0795,
            cl_min: -0.8,
            cl_max: 1.3,
            propulsion: AnyPropulsion::None,
        }
    }

    fn pilot() -> PointMassAutopilot {
        PointMassAutopilot::new(PointMassAutopilotConfig::default(), airframe()).unwrap()
    }

    #[test]
    fn level_flight_needs_weight_over_dynamic_pressure() {
        let mut p = pilot();
        let o = Observation::level(0.0, 50.0, 25.0);
        let u = p.command(
            &AutopilotCommand {
                vertical: VerticalMode::FlightPath {
                    flight_path_rad: 0.0,
                },
                lateral: LateralMode::Bank { bank_rad: 0.0 },
                throttle: 0.0,
            },
            &o,
            0.02,
        );
        let expected = 11.793 * STANDARD_GRAVITY_MPS2 / (0.5 * 1.225 * 625.0 * 1.0795);
        assert!(
            (u.lift_coefficient - expected).abs() < 1e-12 && u.bank_rad == 0.0,
            "{u:?}"
        );
    }

    #[test]
    fn a_turn_rate_gives_the_coordinated_bank_and_load() {
        let mut p = pilot();
        let o = Observation::level(0.0, 50.0, 25.0);
        let rate = 0.3;
        let u = p.command(
            &AutopilotCommand {
                vertical: VerticalMode::FlightPath {
                    flight_path_rad: 0.0,
                },
                lateral: LateralMode::TurnRate {
                    turn_rate_radps: rate,
                },
                throttle: 0.0,
            },
            &o,
            0.02,
        );
        // tan μ = V ψ̇ / g, n = 1/cos μ for a level turn.
        let bank = (25.0 * rate / STANDARD_GRAVITY_MPS2).atan();
        assert!((u.bank_rad - bank).abs() < 1e-12);
        let level = 11.793 * STANDARD_GRAVITY_MPS2 / (0.5 * 1.225 * 625.0 * 1.0795);
        assert!((u.lift_coefficient - level / bank.cos()).abs() < 1e-12);
    }

    #[test]
    fn bank_and_lift_are_limited() {
        let mut p = pilot();
        let o = Observation::level(0.0, 50.0, 12.0);
        let u = p.command(
            &AutopilotCommand {
                vertical: VerticalMode::Altitude { altitude_m: 500.0 },
                lateral: LateralMode::Heading { heading_rad: 3.0 },
                throttle: 0.0,
            },
            &o,
            0.02,
        );
        assert!(u.bank_rad.abs() <= 60f64.to_radians() + 1e-12);
        assert!(
            (u.lift_coefficient - 0.77 * 1.3).abs() < 1e-12,
            "stall protection caps C_L at {}",
            u.lift_coefficient
        );
        let bad = PointMassAirframe {
            cl_min: 2.0,
            ..airframe()
        };
        let e = PointMassAutopilot::new(PointMassAutopilotConfig::default(), bad)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "point_mass_autopilot.airframe.cl_min: expected less than point_mass_autopilot.airframe.cl_max (1.3)"
        );
    }

    /// The albatross UAV's motor (aircraft-data/albatross-uav.ron: 600 W, 40 N static).
    fn powered() -> PointMassAirframe {
        PointMassAirframe {
            propulsion: AnyPropulsion::PowerOverAirspeed(
                soar_dynamics::PowerOverAirspeed::new(600.0, 40.0).unwrap(),
            ),
            ..airframe()
        }
    }

    fn level_command(throttle: f64) -> AutopilotCommand {
        AutopilotCommand {
            vertical: VerticalMode::FlightPath {
                flight_path_rad: 0.0,
            },
            lateral: LateralMode::Bank { bank_rad: 0.0 },
            throttle,
        }
    }

    #[test]
    fn a_throttle_is_flown_as_shaft_power_over_airspeed() {
        let mut p =
            PointMassAutopilot::new(PointMassAutopilotConfig::default(), powered()).unwrap();
        assert!(p.has_propulsion());
        // T = throttle·P/V above the knee P/T_static = 15 m/s …
        let u = p.command(
            &level_command(0.5),
            &Observation::level(0.0, 50.0, 25.0),
            0.02,
        );
        assert!((u.thrust_n - 0.5 * 600.0 / 25.0).abs() < 1e-12, "{u:?}");
        // … and capped by the static thrust below it.
        let u = p.command(
            &level_command(0.5),
            &Observation::level(0.0, 50.0, 10.0),
            0.02,
        );
        assert!((u.thrust_n - 0.5 * 40.0).abs() < 1e-12, "{u:?}");
        // A glider gives none at any throttle.
        let mut glider = pilot();
        assert!(!glider.has_propulsion());
        let u = glider.command(
            &level_command(1.0),
            &Observation::level(0.0, 50.0, 25.0),
            0.02,
        );
        assert_eq!(u.thrust_n, 0.0);
    }

    #[test]
    fn in_an_altitude_hold_short_of_lift_the_bank_gives_way() {
        let mut p = pilot();
        // 20° below level at 14 m/s, asked to hold the present 40 m and turn at 70°/s.
        let mut o = Observation::level(0.0, 40.0, 14.0);
        o.flight_path_air_rad = -20f64.to_radians();
        let command = AutopilotCommand {
            vertical: VerticalMode::Altitude { altitude_m: 40.0 },
            lateral: LateralMode::TurnRate {
                turn_rate_radps: 70f64.to_radians(),
            },
            throttle: 0.0,
        };
        let u = p.command(&command, &o, 0.02);
        let cap = 0.77 * 1.3;
        assert!((u.lift_coefficient - cap).abs() < 1e-12, "{u:?}");
        // The pull-out to level (γ̇ = 20°/τ_γ = 0.35 rad/s) needs V γ̇ + g cos γ = 14.1 m/s² of
        // vertical lift, more than the cap's 11.0: all of it is vertical, the wings level.
        assert_eq!(u.bank_rad, 0.0, "{u:?}");
        // Scaled alike instead, the turn keeps its bank.
        let mut scaled = PointMassAutopilot::new(
            PointMassAutopilotConfig {
                pull_out_bank_gives_way: false,
                ..PointMassAutopilotConfig::default()
            },
            airframe(),
        )
        .unwrap();
        assert!(scaled.command(&command, &o, 0.02).bank_rad > 0.5);
    }

    #[test]
    fn the_pull_out_prediction_grows_with_the_dive_and_is_zero_climbing() {
        let p = pilot();
        let at = |gamma_deg: f64, v: f64| {
            let mut o = Observation::level(0.0, 40.0, v);
            o.flight_path_air_rad = gamma_deg.to_radians();
            p.pull_out_height_m(&o).unwrap()
        };
        assert_eq!(at(5.0, 20.0), 0.0);
        let (shallow, steep) = (at(-10.0, 20.0), at(-30.0, 20.0));
        assert!(0.0 < shallow && shallow < steep, "{shallow} {steep}");
        // Rate-limited at 0.5 rad/s from −30° at 20 m/s: at least V (1 − cos γ₀)/γ̇ = 5.4 m,
        // and a slow dive with little lift to spare loses more than a fast one.
        assert!(steep > 20.0 * (1.0 - 30f64.to_radians().cos()) / 0.5);
        assert!(at(-30.0, 13.0) > steep);
        assert!(at(-30.0, 13.0).is_finite());
    }
}
