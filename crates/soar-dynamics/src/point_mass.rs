//! The point-mass model in wind axes (Zhao 2004; Barnes 2015, "three orthogonal accelerations"),
//! for a general wind field `W(x, t)`.
//!
//! State: airspeed `V`, air-relative flight-path angle `γ` and heading `ψ`, position NED. With
//! `e_V = (cγ·cψ, cγ·sψ, −sγ)`, `e_γ = ∂e_V/∂γ = (−sγ·cψ, −sγ·sψ, −cγ)` and
//! `e_ψ = (−sψ, cψ, 0)`, and the wind's rate along the path `Ẇ = ∂W/∂t + J·v`
//! (`v = V·e_V + W` the Earth-relative velocity, `J_ij = ∂W_i/∂x_j`):
//!
//! - `ẋ = V·e_V + W`
//! - `V̇ = (T − D)/m − g·sinγ − Ẇ·e_V`
//! - `γ̇ = (L·cosμ/m − g·cosγ − Ẇ·e_γ)/V`
//! - `ψ̇ = (L·sinμ/m − Ẇ·e_ψ)/(V·cosγ)`
//!
//! Derivation in `docs/equations.md`. For a horizontal wind `w(h)` blowing towards `ψ_w`,
//! `Ẇ·e_V = w′·ḣ·cosγ·cos(ψ − ψ_w)`, the talk's dynamic-soaring term.

use nalgebra::{SVector, Vector3};
use soar_aero::AirframeFile;
use soar_atmosphere::{Atmosphere, WindField, WindSample};

use crate::condition::FlightCondition;
use crate::environment::{Environment, height_m};
use crate::error::{DynamicsError, require_finite, require_non_negative, require_positive};
use crate::model::Dynamics;
use crate::observe::{
    AirData, EnergyState, EulerAngles, FlightSnapshot, PowerBudget, energy_state,
};
use crate::propulsion::{AnyPropulsion, Propulsion};

/// Length of [`PointMassState`] as a vector.
pub const POINT_MASS_STATE_LEN: usize = 6;

/// Smallest airspeed the wind-axis equations divide by, m/s: assumed, because the equations are
/// singular at V = 0 (the direction of flight is undefined); below 1 mm/s a point mass is not
/// flying and the guard only keeps the derivative finite. Use the 6-DoF model for such states.
pub const POINT_MASS_MIN_AIRSPEED_MPS: f64 = 1e-3;

/// Smallest |cos γ| the heading equation divides by: assumed, because ψ is undefined in
/// vertical flight (γ = ±90°); 1e-6 (γ within 0.06 mrad of vertical) keeps ψ̇ finite.
pub const POINT_MASS_MIN_COS_GAMMA: f64 = 1e-6;

/// A quadratic drag polar `CD = CD_min + k·(CL − CL_mindrag)²` with lift limits, the point-mass
/// model's aerodynamics. Built from `soar-aero`'s `DragPolar` or directly.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadraticPolar {
    /// Minimum drag coefficient.
    pub cd_min: f64,
    /// Lift coefficient at minimum drag.
    pub cl_at_min_drag: f64,
    /// Induced-drag factor k = 1/(π·e·A).
    pub k: f64,
    /// Smallest lift coefficient (negative stall).
    pub cl_min: f64,
    /// Largest lift coefficient (stall).
    pub cl_max: f64,
}

impl QuadraticPolar {
    /// Checks: all finite, `cd_min ≥ 0`, `k ≥ 0`, `cl_min < cl_max`.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        require_non_negative("aero.polar.cd_min", self.cd_min)?;
        require_finite("aero.polar.cl_at_min_drag", self.cl_at_min_drag)?;
        require_non_negative("aero.polar.k", self.k)?;
        require_finite("aero.polar.cl_min", self.cl_min)?;
        require_finite("aero.polar.cl_max", self.cl_max)?;
        if self.cl_min >= self.cl_max {
            return Err(DynamicsError::invalid(
                "aero.polar.cl_min",
                format!("a value < aero.polar.cl_max = {}", self.cl_max),
                self.cl_min,
            ));
        }
        Ok(())
    }

    /// CD at `cl` (not clamped: the inverse mode reports what a manoeuvre needs).
    #[inline]
    pub fn drag_coefficient(&self, cl: f64) -> f64 {
        let d = cl - self.cl_at_min_drag;
        self.cd_min + self.k * d * d
    }
}

/// The point-mass state. Airspeed, γ and ψ are relative to the air mass.
///
/// As a vector (length 6): position NED (0..3), V (3), γ (4), ψ (5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMassState {
    /// Position, NED, m.
    pub position_ned_m: Vector3<f64>,
    /// True airspeed V, m/s.
    pub airspeed_mps: f64,
    /// Air-relative flight-path angle γ, rad, climb positive.
    pub flight_path_rad: f64,
    /// Air-relative heading ψ, rad, clockwise from north.
    pub heading_rad: f64,
}

impl PointMassState {
    /// The state of a flight condition (bank is a control of this model and is ignored).
    pub fn from_condition(condition: &FlightCondition) -> Result<Self, DynamicsError> {
        condition.validate()?;
        Ok(Self {
            position_ned_m: condition.position_ned_m,
            airspeed_mps: condition.airspeed_mps,
            flight_path_rad: condition.flight_path_rad,
            heading_rad: condition.heading_rad,
        })
    }

    /// Unit vectors `(e_V, e_γ, e_ψ)` of the wind axes before bank, NED.
    #[inline]
    pub fn wind_axes(&self) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let axes = PathAxes::of(self);
        (axes.e_v, axes.e_g, axes.e_p)
    }

    /// Air-relative velocity `V·e_V`, NED, m/s.
    #[inline]
    pub fn velocity_air_ned_mps(&self) -> Vector3<f64> {
        self.wind_axes().0 * self.airspeed_mps
    }

    /// The jump map across a wind discontinuity (docs/equations.md §4.4): the state just past a
    /// surface across which the wind jumps by `jump_ned_mps` (past minus before). The
    /// Earth-relative velocity `V·e_V + W` is continuous, so `v_air ← v_air − ΔW`, and V, γ, ψ
    /// are read back from it: `V = |v_air|`, `γ = atan2(−v_d, √(v_n² + v_e²))`,
    /// `ψ = atan2(v_e, v_n)` taken on the branch nearest the old ψ (a heading that has wound
    /// past ±π stays continuous). The position is unchanged.
    ///
    /// If the new airspeed is below [`POINT_MASS_MIN_AIRSPEED_MPS`] (the step equals the
    /// air-relative velocity) the direction is undefined and γ, ψ are kept.
    #[must_use]
    pub fn across_wind_jump(&self, jump_ned_mps: &Vector3<f64>) -> Self {
        let v_air = self.velocity_air_ned_mps() - jump_ned_mps;
        let airspeed_mps = v_air.norm();
        if airspeed_mps < POINT_MASS_MIN_AIRSPEED_MPS || airspeed_mps.is_nan() {
            return Self {
                airspeed_mps,
                ..*self
            };
        }
        let flight_path_rad = (-v_air.z).atan2(v_air.x.hypot(v_air.y));
        let raw = v_air.y.atan2(v_air.x);
        let turn = (raw - self.heading_rad + std::f64::consts::PI)
            .rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        Self {
            position_ned_m: self.position_ned_m,
            airspeed_mps,
            flight_path_rad,
            heading_rad: self.heading_rad + turn,
        }
    }
}

/// Controls of the point-mass model (forward mode).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMassControls {
    /// Lift coefficient CL, clamped to the polar's `cl_min..=cl_max` at evaluation.
    pub lift_coefficient: f64,
    /// Bank angle μ, rad (right wing down positive: turns right).
    pub bank_rad: f64,
    /// Thrust along the air-relative velocity, N, clamped to `0..=` the propulsion's maximum.
    pub thrust_n: f64,
}

/// Inverse mode, as in the talk: "schedule any two angles, γ(t) and ψ(t); the equations yield all
/// other parameters". The angles at this instant and their rates.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InverseModeAngles {
    /// γ, rad.
    pub flight_path_rad: f64,
    /// ψ, rad.
    pub heading_rad: f64,
    /// γ̇, rad/s.
    pub flight_path_rate_radps: f64,
    /// ψ̇, rad/s.
    pub heading_rate_radps: f64,
    /// Thrust, N (0 for a bird).
    pub thrust_n: f64,
}

/// What a scheduled (γ, ψ) manoeuvre requires at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduledSolution {
    /// Lift, N.
    pub lift_n: f64,
    /// Normal load factor n = L/(m·g).
    pub load_factor: f64,
    /// Bank angle μ, rad.
    pub bank_rad: f64,
    /// Required CL (not clamped; see `within_lift_limits`). 0 at zero dynamic pressure.
    pub lift_coefficient: f64,
    /// CD from the polar at that CL.
    pub drag_coefficient: f64,
    /// D/L (0 when L = 0).
    pub drag_to_lift: f64,
    /// Drag, N.
    pub drag_n: f64,
    /// V̇, m/s²: what the airspeed does under this manoeuvre.
    pub airspeed_rate_mps2: f64,
    /// Whether the required CL lies within `cl_min..=cl_max` (and lift is available at all).
    pub within_lift_limits: bool,
    /// The forward-mode controls that reproduce the manoeuvre (CL clamped).
    pub controls: PointMassControls,
}

/// The point-mass model: mass, wing area, drag polar and propulsion.
#[derive(Debug, Clone, PartialEq)]
pub struct PointMassModel {
    mass_kg: f64,
    /// 1/m, kg⁻¹: forces become accelerations by a multiplication, where three divisions (each
    /// several times slower) would be in every derivative.
    inverse_mass_per_kg: f64,
    area_m2: f64,
    polar: QuadraticPolar,
    propulsion: AnyPropulsion,
}

/// Forces and air data of the point mass at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PointMassLoads {
    wind: WindSample,
    density_kg_m3: f64,
    speed_of_sound_mps: f64,
    gravity_mps2: f64,
    cl: f64,
    cd: f64,
    lift_n: f64,
    drag_n: f64,
    thrust_n: f64,
    bank_rad: f64,
    wind_rate_ned_mps2: Vector3<f64>,
    axes: PathAxes,
}

/// The wind axes of a state with the sine and cosine of γ they came from: one `sin_cos` of γ
/// and one of ψ per derivative evaluation, shared by the air data, the loads and the rates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PathAxes {
    sin_gamma: f64,
    cos_gamma: f64,
    /// Along the air-relative velocity.
    e_v: Vector3<f64>,
    /// Normal to it in the vertical plane, pointing "up" for γ = 0 (−z).
    e_g: Vector3<f64>,
    /// Horizontal, to the right of the heading.
    e_p: Vector3<f64>,
}

impl PathAxes {
    #[inline]
    fn of(state: &PointMassState) -> Self {
        let (sg, cg) = state.flight_path_rad.sin_cos();
        let (sp, cp) = state.heading_rad.sin_cos();
        Self {
            sin_gamma: sg,
            cos_gamma: cg,
            e_v: Vector3::new(cg * cp, cg * sp, -sg),
            e_g: Vector3::new(-sg * cp, -sg * sp, -cg),
            e_p: Vector3::new(-sp, cp, 0.0),
        }
    }
}

impl PointMassModel {
    /// A validated model: mass and area finite and > 0, a valid polar.
    pub fn new(
        mass_kg: f64,
        area_m2: f64,
        polar: QuadraticPolar,
        propulsion: AnyPropulsion,
    ) -> Result<Self, DynamicsError> {
        require_positive("mass.mass_kg", mass_kg)?;
        require_positive("aero.reference.area_m2", area_m2)?;
        polar.validate()?;
        if let AnyPropulsion::PowerOverAirspeed(p) = propulsion {
            crate::propulsion::PowerOverAirspeed::new(p.max_power_w, p.static_thrust_n)?;
        }
        Ok(Self {
            mass_kg,
            inverse_mass_per_kg: 1.0 / mass_kg,
            area_m2,
            polar,
            propulsion,
        })
    }

    /// The point-mass model of a loaded airframe file: its mass, the reference area and drag
    /// polar (CD(CL), CL_min, CL_max) of its aerodynamic model, and its propulsion.
    ///
    /// # Errors
    /// As [`PointMassModel::new`]; [`DynamicsError::InvalidParameter`] naming `aero` when the
    /// model has no drag polar (hybrid tables that are not polar-like).
    pub fn from_airframe(file: &AirframeFile) -> Result<Self, DynamicsError> {
        let polar = file.drag_polar().ok_or_else(|| {
            DynamicsError::invalid(
                format!("{}: aero", file.name()),
                "an aerodynamic model with a drag polar CD(CL) for the point-mass model",
                "hybrid tables whose polar fit failed",
            )
        })?;
        Self::new(
            file.mass().mass_kg,
            file.reference_geometry().area_m2,
            QuadraticPolar {
                cd_min: polar.cd_min(),
                cl_at_min_drag: polar.cl_at_min_drag(),
                k: polar.k(),
                cl_min: polar.cl_min(),
                cl_max: polar.cl_max(),
            },
            crate::rigid_body::propulsion_from_data(file.propulsion())?,
        )
    }

    /// Mass, kg.
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Reference (wing) area, m².
    pub fn area_m2(&self) -> f64 {
        self.area_m2
    }

    /// The drag polar.
    pub fn polar(&self) -> &QuadraticPolar {
        &self.polar
    }

    /// The propulsion model.
    pub fn propulsion(&self) -> &AnyPropulsion {
        &self.propulsion
    }

    #[inline]
    fn clamp_thrust(&self, thrust_n: f64, airspeed_mps: f64, density_kg_m3: f64) -> f64 {
        let max = self.propulsion.max_thrust_n(airspeed_mps, density_kg_m3);
        if thrust_n > max {
            max
        } else if thrust_n > 0.0 {
            thrust_n
        } else {
            0.0
        }
    }

    /// Wind, atmosphere and gravity at a state, and the wind rate along the path.
    #[inline]
    fn air<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        axes: &PathAxes,
        env: &Environment<'_, A, W>,
    ) -> (WindSample, f64, f64, f64, Vector3<f64>) {
        let h = height_m(&state.position_ned_m);
        let atm = env.atmosphere.state(h);
        let wind = env.wind.sample(&state.position_ned_m, time_s);
        let v_earth = axes.e_v * state.airspeed_mps + wind.velocity_ned_mps;
        let wind_rate = wind.time_rate_ned_mps2 + wind.jacobian_ned_per_s * v_earth;
        (
            wind,
            atm.density_kg_m3,
            atm.speed_of_sound_mps,
            env.gravity.acceleration_mps2(h),
            wind_rate,
        )
    }

    #[inline]
    fn loads<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        controls: &PointMassControls,
        env: &Environment<'_, A, W>,
    ) -> PointMassLoads {
        let axes = PathAxes::of(state);
        let (wind, rho, a, g, wind_rate) = self.air(time_s, state, &axes, env);
        let v = state.airspeed_mps;
        let qs = 0.5 * rho * v * v * self.area_m2;
        let cl = clamp_or_zero(
            controls.lift_coefficient,
            self.polar.cl_min,
            self.polar.cl_max,
        );
        let cd = self.polar.drag_coefficient(cl);
        let bank_rad = if controls.bank_rad.is_finite() {
            controls.bank_rad
        } else {
            0.0
        };
        PointMassLoads {
            wind,
            density_kg_m3: rho,
            speed_of_sound_mps: a,
            gravity_mps2: g,
            cl,
            cd,
            lift_n: qs * cl,
            drag_n: qs * cd,
            thrust_n: self.clamp_thrust(controls.thrust_n, v, rho),
            bank_rad,
            wind_rate_ned_mps2: wind_rate,
            axes,
        }
    }

    /// The right-hand side given lift, bank, drag and thrust.
    #[inline]
    fn rates(
        &self,
        state: &PointMassState,
        loads: &PointMassLoads,
    ) -> (Vector3<f64>, f64, f64, f64) {
        let PathAxes {
            sin_gamma: sg,
            cos_gamma: cg,
            e_v,
            e_g,
            e_p,
        } = loads.axes;
        let inverse_mass = self.inverse_mass_per_kg;
        let g = loads.gravity_mps2;
        let (smu, cmu) = loads.bank_rad.sin_cos();
        let wr = loads.wind_rate_ned_mps2;
        let v = state.airspeed_mps;
        let v_div = v.max(POINT_MASS_MIN_AIRSPEED_MPS);
        let cg_div = if cg >= 0.0 {
            cg.max(POINT_MASS_MIN_COS_GAMMA)
        } else {
            cg.min(-POINT_MASS_MIN_COS_GAMMA)
        };
        let v_dot = (loads.thrust_n - loads.drag_n) * inverse_mass - g * sg - wr.dot(&e_v);
        let gamma_dot = (loads.lift_n * cmu * inverse_mass - g * cg - wr.dot(&e_g)) / v_div;
        let psi_dot = (loads.lift_n * smu * inverse_mass - wr.dot(&e_p)) / (v_div * cg_div);
        (
            e_v * v + loads.wind.velocity_ned_mps,
            v_dot,
            gamma_dot,
            psi_dot,
        )
    }

    /// Inverse mode: the lift, bank, CL and D/L that make γ and ψ follow `schedule` at `state`'s
    /// position and airspeed (the state's own γ and ψ are replaced by the schedule's), and the
    /// resulting V̇.
    ///
    /// From the γ and ψ equations: `L·cosμ = m·(V·γ̇ + g·cosγ + Ẇ·e_γ)`,
    /// `L·sinμ = m·(V·cosγ·ψ̇ + Ẇ·e_ψ)`, so `L = m·√(…² + …²)`, `μ = atan2(…)`,
    /// `CL = L/(q̄·S)`, `D = q̄·S·CD(CL)`. (Barnes 2015 slide "Equations of motion", eqs. 1–6,
    /// generalised to a 3-D wind.)
    pub fn solve_scheduled<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        position_ned_m: &Vector3<f64>,
        airspeed_mps: f64,
        schedule: &InverseModeAngles,
        env: &Environment<'_, A, W>,
    ) -> ScheduledSolution {
        let state = PointMassState {
            position_ned_m: *position_ned_m,
            airspeed_mps,
            flight_path_rad: schedule.flight_path_rad,
            heading_rad: schedule.heading_rad,
        };
        self.solve_scheduled_loads(time_s, &state, schedule, env).0
    }

    /// [`Self::solve_scheduled`] at a state whose γ and ψ are the schedule's, with the loads it
    /// implies (one atmosphere and wind sample for both).
    #[inline]
    fn solve_scheduled_loads<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        schedule: &InverseModeAngles,
        env: &Environment<'_, A, W>,
    ) -> (ScheduledSolution, PointMassLoads) {
        let axes = PathAxes::of(state);
        let (wind, rho, a, g, wr) = self.air(time_s, state, &axes, env);
        let (e_g, e_p) = (axes.e_g, axes.e_p);
        let m = self.mass_kg;
        let v = state.airspeed_mps;
        let cg = axes.cos_gamma;
        let vertical = m * (v * schedule.flight_path_rate_radps + g * cg + wr.dot(&e_g));
        let lateral = m * (v * cg * schedule.heading_rate_radps + wr.dot(&e_p));
        let lift_n = vertical.hypot(lateral);
        let bank_rad = if lift_n > 0.0 {
            lateral.atan2(vertical)
        } else {
            0.0
        };
        let qs = 0.5 * rho * v * v * self.area_m2;
        let (cl, within) = if qs > 0.0 {
            let cl = lift_n / qs;
            (cl, cl <= self.polar.cl_max && cl >= self.polar.cl_min)
        } else {
            (0.0, lift_n == 0.0)
        };
        let cd = self.polar.drag_coefficient(cl);
        let drag_n = qs * cd;
        let thrust_n = self.clamp_thrust(schedule.thrust_n, v, rho);
        let controls = PointMassControls {
            lift_coefficient: cl.clamp(self.polar.cl_min, self.polar.cl_max),
            bank_rad,
            thrust_n,
        };
        let loads = PointMassLoads {
            wind,
            density_kg_m3: rho,
            speed_of_sound_mps: a,
            gravity_mps2: g,
            cl,
            cd,
            lift_n,
            drag_n,
            thrust_n,
            bank_rad,
            wind_rate_ned_mps2: wr,
            axes,
        };
        let (_, v_dot, _, _) = self.rates(state, &loads);
        let solution = ScheduledSolution {
            lift_n,
            load_factor: lift_n / (m * g),
            bank_rad,
            lift_coefficient: cl,
            drag_coefficient: cd,
            drag_to_lift: if lift_n > 0.0 { drag_n / lift_n } else { 0.0 },
            drag_n,
            airspeed_rate_mps2: v_dot,
            within_lift_limits: within,
            controls,
        };
        (solution, loads)
    }

    fn power_from_loads(&self, state: &PointMassState, loads: &PointMassLoads) -> PowerBudget {
        let v = state.airspeed_mps;
        PowerBudget {
            drag_power_w: -loads.drag_n * v,
            thrust_power_w: loads.thrust_n * v,
            wind_gradient_power_w: -self.mass_kg
                * (loads.axes.e_v * v).dot(&loads.wind_rate_ned_mps2),
            wind_vertical_power_w: -self.mass_kg
                * loads.gravity_mps2
                * loads.wind.velocity_ned_mps.z,
        }
    }

    fn snapshot_from_loads(
        &self,
        time_s: f64,
        state: &PointMassState,
        loads: &PointMassLoads,
        gravity: &crate::GravityModel,
    ) -> FlightSnapshot {
        let (_, _, gamma_dot, psi_dot) = self.rates(state, loads);
        let v = state.airspeed_mps;
        let v_air = loads.axes.e_v * v;
        let v_earth = v_air + loads.wind.velocity_ned_mps;
        let (sg, cg) = (loads.axes.sin_gamma, loads.axes.cos_gamma);
        let (smu, cmu) = loads.bank_rad.sin_cos();
        // Wind-axis rates from the 3-2-1 kinematics with φ = μ, θ = γ and μ̇ = 0.
        let rates = Vector3::new(
            -psi_dot * sg,
            gamma_dot * cmu + psi_dot * cg * smu,
            -gamma_dot * smu + psi_dot * cg * cmu,
        );
        let weight = self.mass_kg * loads.gravity_mps2;
        let q = 0.5 * loads.density_kg_m3 * v * v;
        let h = height_m(&state.position_ned_m);
        let aero_thrust = Vector3::new(loads.thrust_n - loads.drag_n, 0.0, -loads.lift_n);
        FlightSnapshot {
            time_s,
            position_ned_m: state.position_ned_m,
            height_m: h,
            velocity_ned_mps: v_earth,
            ground_speed_mps: v_earth.norm(),
            euler: EulerAngles {
                roll_rad: loads.bank_rad,
                pitch_rad: state.flight_path_rad,
                yaw_rad: state.heading_rad,
            },
            rates_body_radps: rates,
            air: AirData {
                airspeed_mps: v,
                alpha_rad: 0.0,
                beta_rad: 0.0,
                dynamic_pressure_pa: q,
                mach: v / loads.speed_of_sound_mps,
                density_kg_m3: loads.density_kg_m3,
                rates_air_body_radps: rates,
                velocity_air_ned_mps: v_air,
                velocity_air_body_mps: Vector3::new(v, 0.0, 0.0),
                wind: loads.wind,
            },
            flight_path_air_rad: state.flight_path_rad,
            heading_air_rad: state.heading_rad,
            lift_coefficient: loads.cl,
            drag_coefficient: loads.cd,
            load_factor: aero_thrust.norm() / weight,
            load_factor_lift: loads.lift_n / weight,
            load_factor_body_z: loads.lift_n / weight,
            thrust_n: loads.thrust_n,
            energy: energy_state(gravity, self.mass_kg, h, v, v_earth.norm()),
            power: self.power_from_loads(state, loads),
        }
    }
}

/// `x` clamped to `lo..=hi`, NaN mapped to 0 clamped (the hot path never fails).
#[inline]
fn clamp_or_zero(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() {
        0.0_f64.clamp(lo, hi)
    } else {
        x.clamp(lo, hi)
    }
}

#[inline]
fn pack(d: (Vector3<f64>, f64, f64, f64)) -> SVector<f64, 6> {
    let (x, v, g, p) = d;
    SVector::<f64, 6>::new(x.x, x.y, x.z, v, g, p)
}

impl Dynamics for PointMassModel {
    type State = PointMassState;
    type Vector = SVector<f64, 6>;
    type Controls = PointMassControls;

    #[inline]
    fn to_vector(&self, s: &PointMassState) -> SVector<f64, 6> {
        let p = s.position_ned_m;
        SVector::<f64, 6>::new(
            p.x,
            p.y,
            p.z,
            s.airspeed_mps,
            s.flight_path_rad,
            s.heading_rad,
        )
    }

    #[inline]
    fn state_from_vector(&self, y: &SVector<f64, 6>) -> PointMassState {
        PointMassState {
            position_ned_m: Vector3::new(y[0], y[1], y[2]),
            airspeed_mps: y[3],
            flight_path_rad: y[4],
            heading_rad: y[5],
        }
    }

    fn position_ned_m(&self, state: &PointMassState) -> Option<Vector3<f64>> {
        Some(state.position_ned_m)
    }

    /// [`PointMassState::across_wind_jump`]: the state is air-relative, so it jumps.
    fn across_wind_jump(
        &self,
        state: &PointMassState,
        jump_ned_mps: &Vector3<f64>,
    ) -> PointMassState {
        state.across_wind_jump(jump_ned_mps)
    }

    #[inline]
    fn derivative<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        controls: &PointMassControls,
        env: &Environment<'_, A, W>,
    ) -> SVector<f64, 6> {
        let loads = self.loads(time_s, state, controls, env);
        pack(self.rates(state, &loads))
    }

    fn power_budget<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        controls: &PointMassControls,
        env: &Environment<'_, A, W>,
    ) -> PowerBudget {
        self.power_from_loads(state, &self.loads(time_s, state, controls, env))
    }

    fn energy<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        env: &Environment<'_, A, W>,
    ) -> EnergyState {
        let wind = env.wind.velocity_ned_mps(&state.position_ned_m, time_s);
        let v_earth = state.velocity_air_ned_mps() + wind;
        energy_state(
            &env.gravity,
            self.mass_kg,
            height_m(&state.position_ned_m),
            state.airspeed_mps,
            v_earth.norm(),
        )
    }

    fn snapshot<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        controls: &PointMassControls,
        env: &Environment<'_, A, W>,
    ) -> FlightSnapshot {
        let loads = self.loads(time_s, state, controls, env);
        self.snapshot_from_loads(time_s, state, &loads, &env.gravity)
    }
}

/// Rates commanded in inverse mode, held over an integration interval: γ and ψ follow them
/// exactly, and lift, bank and V̇ are solved at every evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduledRates {
    /// γ̇, rad/s.
    pub flight_path_rate_radps: f64,
    /// ψ̇, rad/s.
    pub heading_rate_radps: f64,
    /// Thrust, N.
    pub thrust_n: f64,
}

/// The point-mass model driven in inverse mode: the controls are the rates of γ and ψ
/// ([`ScheduledRates`]); at each evaluation [`PointMassModel::solve_scheduled`] gives the lift,
/// bank and drag, so V is integrated while γ(t) and ψ(t) follow the schedule. The required CL is
/// not clamped here (a schedule beyond CL_max is reported by `solve_scheduled`'s
/// `within_lift_limits`, and guidance decides).
#[derive(Debug, Clone, Copy)]
pub struct ScheduledPointMass<'m> {
    /// The model.
    pub model: &'m PointMassModel,
}

impl ScheduledPointMass<'_> {
    fn schedule(state: &PointMassState, rates: &ScheduledRates) -> InverseModeAngles {
        InverseModeAngles {
            flight_path_rad: state.flight_path_rad,
            heading_rad: state.heading_rad,
            flight_path_rate_radps: rates.flight_path_rate_radps,
            heading_rate_radps: rates.heading_rate_radps,
            thrust_n: rates.thrust_n,
        }
    }

    fn loads<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        rates: &ScheduledRates,
        env: &Environment<'_, A, W>,
    ) -> PointMassLoads {
        // The state's γ and ψ are the schedule's: the solution's loads are the state's.
        self.model
            .solve_scheduled_loads(time_s, state, &Self::schedule(state, rates), env)
            .1
    }
}

impl Dynamics for ScheduledPointMass<'_> {
    type State = PointMassState;
    type Vector = SVector<f64, 6>;
    type Controls = ScheduledRates;

    fn to_vector(&self, s: &PointMassState) -> SVector<f64, 6> {
        self.model.to_vector(s)
    }

    fn state_from_vector(&self, y: &SVector<f64, 6>) -> PointMassState {
        self.model.state_from_vector(y)
    }

    fn position_ned_m(&self, state: &PointMassState) -> Option<Vector3<f64>> {
        Some(state.position_ned_m)
    }

    /// [`PointMassState::across_wind_jump`], as for [`PointMassModel`]: the jump changes the
    /// air-relative γ and ψ, which the schedule's tracking then pulls back to γ(t), ψ(t).
    fn across_wind_jump(
        &self,
        state: &PointMassState,
        jump_ned_mps: &Vector3<f64>,
    ) -> PointMassState {
        state.across_wind_jump(jump_ned_mps)
    }

    #[inline]
    fn derivative<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        rates: &ScheduledRates,
        env: &Environment<'_, A, W>,
    ) -> SVector<f64, 6> {
        let loads = self.loads(time_s, state, rates, env);
        let (x_dot, v_dot, _, _) = self.model.rates(state, &loads);
        SVector::<f64, 6>::new(
            x_dot.x,
            x_dot.y,
            x_dot.z,
            v_dot,
            rates.flight_path_rate_radps,
            rates.heading_rate_radps,
        )
    }

    fn power_budget<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        rates: &ScheduledRates,
        env: &Environment<'_, A, W>,
    ) -> PowerBudget {
        self.model
            .power_from_loads(state, &self.loads(time_s, state, rates, env))
    }

    fn energy<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        env: &Environment<'_, A, W>,
    ) -> EnergyState {
        self.model.energy(time_s, state, env)
    }

    fn snapshot<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &PointMassState,
        rates: &ScheduledRates,
        env: &Environment<'_, A, W>,
    ) -> FlightSnapshot {
        let loads = self.loads(time_s, state, rates, env);
        self.model
            .snapshot_from_loads(time_s, state, &loads, &env.gravity)
    }
}
