//! The 6-DoF rigid-body model over a flat, non-rotating Earth.
//!
//! Equations (derivation and sign conventions in `docs/equations.md`):
//!
//! - `ṗ_ned = v_ned`
//! - `m·v̇_ned = R·(F_aero,b + T_b) + m·g(h)·e_down`
//! - `q̇ = ½·q ⊗ (0, ω)` (R = body→NED rotation of the unit quaternion q)
//! - `I·ω̇ = M_cg − ω × I·ω`, `M_cg = M_mrp + (r_mrp − r_cg) × F_aero,b`
//!
//! with aerodynamic forces from the air-relative velocity `v_air = v − W(p, t)` and the
//! air-relative body rates `ω_air = ω − ω_wind` (Etkin & Reid, *Dynamics of Flight*, 3rd ed.,
//! §13.6 on gust gradients): with `J_b = Rᵀ·J·R` the wind Jacobian in body axes,
//! `p_air = p − ∂w_b/∂y_b`, `q_air = q + ∂w_b/∂x_b`, `r_air = r − ∂v_b/∂x_b`.

use nalgebra::{Matrix3, Quaternion, Rotation3, SVector, UnitQuaternion, Vector3};
use soar_aero::{
    AeroCoefficients, AeroInput, AeroModel, AirframeFile, AnyAeroModel, BodyCoefficients,
    ControlDeflections, PropulsionData,
};
use soar_atmosphere::{Atmosphere, WindField};

use crate::environment::{Environment, height_m};
use crate::error::DynamicsError;
use crate::mass::MassProperties;
use crate::model::Dynamics;
use crate::observe::{
    AirData, EnergyState, EulerAngles, FlightSnapshot, PowerBudget, energy_state,
    flight_path_and_heading,
};
use crate::propulsion::{AnyPropulsion, PowerOverAirspeed, Propulsion};
use crate::trig;

/// Below this airspeed the aerodynamic model is not called and the aerodynamic force and moment
/// are zero: assumed, because at 1e-6 m/s the dynamic pressure is below 1e-12 Pa (forces far
/// below anything resolvable), while rate-damping terms such as p·b/(2V) become singular.
pub const MIN_AERO_AIRSPEED_MPS: f64 = 1e-6;

/// Length of [`RigidBodyState`] as a vector.
pub const RIGID_BODY_STATE_LEN: usize = 13;

/// The 6-DoF state.
///
/// As a vector (length 13): position NED (0..3), Earth-relative velocity NED (3..6), attitude
/// quaternion `(w, x, y, z)` (6..10), body rates (10..13).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBodyState {
    /// Position of the CG, NED, m.
    pub position_ned_m: Vector3<f64>,
    /// Velocity of the CG relative to the Earth, NED, m/s.
    pub velocity_ned_mps: Vector3<f64>,
    /// Attitude: rotation from body axes to NED.
    pub attitude_body_to_ned: UnitQuaternion<f64>,
    /// Body rates (p, q, r) relative to inertial space, body axes, rad/s.
    pub rates_body_radps: Vector3<f64>,
}

impl RigidBodyState {
    /// Height above the ground, m.
    pub fn height_m(&self) -> f64 {
        height_m(&self.position_ned_m)
    }

    /// 3-2-1 Euler angles of the attitude.
    pub fn euler(&self) -> EulerAngles {
        euler_from_body_to_ned(&self.attitude_body_to_ned.to_rotation_matrix().into_inner())
    }
}

/// 3-2-1 Euler angles of a body→NED rotation matrix `R`: φ = atan2(R₃₂, R₃₃), θ = −asin(R₃₁),
/// ψ = atan2(R₂₁, R₁₁), the angles of nalgebra's `Rotation3::euler_angles` to rounding. That
/// divides the four entries by cos θ > 0 first, which leaves both arctangents unchanged; they are
/// taken here without it and in quotient form ([`trig::atan2`]). At the poles (|R₃₁| = 1,
/// where roll and yaw are one angle) nalgebra's convention is kept by calling it.
#[inline]
fn euler_from_body_to_ned(r: &Matrix3<f64>) -> EulerAngles {
    let sin_pitch = -r[(2, 0)];
    if sin_pitch.abs() < 1.0 {
        EulerAngles {
            roll_rad: trig::atan2(r[(2, 1)], r[(2, 2)]),
            pitch_rad: sin_pitch.asin(),
            yaw_rad: trig::atan2(r[(1, 0)], r[(0, 0)]),
        }
    } else {
        let (roll_rad, pitch_rad, yaw_rad) = Rotation3::from_matrix_unchecked(*r).euler_angles();
        EulerAngles {
            roll_rad,
            pitch_rad,
            yaw_rad,
        }
    }
}

/// Controls of the 6-DoF airframe.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceControls {
    /// Control-surface deflections.
    pub surfaces: ControlDeflections,
    /// Throttle, 0..=1 (clamped at evaluation).
    pub throttle: f64,
    /// Wingspan of a morphing wing, m; `None` for the reference span.
    pub wingspan_m: Option<f64>,
}

/// A rigid airframe: mass properties, an aerodynamic model and a propulsion model.
#[derive(Debug, Clone)]
pub struct Airframe<A, P = AnyPropulsion> {
    mass: MassProperties,
    inertia_inverse_body: Matrix3<f64>,
    /// 1/m, kg⁻¹: the specific force is the force times it, three multiplications where three
    /// divisions (each several times slower) would be in every derivative.
    inverse_mass_per_kg: f64,
    aero: A,
    propulsion: P,
}

/// The 6-DoF model the scenario runner builds from an airframe file.
pub type SixDofModel = Airframe<AnyAeroModel, AnyPropulsion>;

impl SixDofModel {
    /// The 6-DoF model of a loaded airframe file: its mass properties (realizability checked
    /// here), its built aerodynamic model and its propulsion.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidInertia`] / [`DynamicsError::InvalidParameter`] when the mass
    /// properties or propulsion are not physical (field paths as in the file, `mass.…`).
    pub fn from_airframe(file: &AirframeFile) -> Result<Self, DynamicsError> {
        let m = file.mass();
        let mass = MassProperties::new(
            m.mass_kg,
            Vector3::from(m.cg_body_m),
            m.inertia_kgm2.tensor_kgm2(),
        )?;
        Airframe::new(
            mass,
            file.aero_model(),
            propulsion_from_data(file.propulsion())?,
        )
    }
}

/// The propulsion model of an airframe file's propulsion data.
pub fn propulsion_from_data(data: &PropulsionData) -> Result<AnyPropulsion, DynamicsError> {
    Ok(match *data {
        PropulsionData::ShaftPower {
            max_power_w,
            static_thrust_n,
        } => {
            AnyPropulsion::PowerOverAirspeed(PowerOverAirspeed::new(max_power_w, static_thrust_n)?)
        }
        PropulsionData::None => AnyPropulsion::None,
    })
}

/// Forces and moments at one instant, with the air data they came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBodyLoads {
    /// Air data.
    pub air: AirData,
    /// Aerodynamic coefficients (all zero below [`MIN_AERO_AIRSPEED_MPS`]).
    pub coefficients: AeroCoefficients,
    /// Aerodynamic force, body axes, N.
    pub aero_force_body_n: Vector3<f64>,
    /// Aerodynamic moment about the CG, body axes, N·m.
    pub aero_moment_cg_body_nm: Vector3<f64>,
    /// Thrust along body x, N.
    pub thrust_n: f64,
    /// Local gravity, m/s².
    pub gravity_mps2: f64,
    /// Rotation body → NED as a matrix.
    pub body_to_ned: Matrix3<f64>,
}

impl<A: AeroModel, P: Propulsion> Airframe<A, P> {
    /// An airframe from validated mass properties and models. The inertia tensor is inverted
    /// here, once.
    pub fn new(mass: MassProperties, aero: A, propulsion: P) -> Result<Self, DynamicsError> {
        // MassProperties can be built with a struct literal; validate again.
        let mass = MassProperties::new(mass.mass_kg, mass.cg_body_m, mass.inertia_body_kgm2)?;
        let inertia_inverse_body =
            mass.inertia_body_kgm2
                .try_inverse()
                .ok_or_else(|| DynamicsError::InvalidInertia {
                    field: "mass.inertia_body_kgm2".to_string(),
                    reason: "got a singular tensor".to_string(),
                })?;
        Ok(Self {
            mass,
            inertia_inverse_body,
            inverse_mass_per_kg: 1.0 / mass.mass_kg,
            aero,
            propulsion,
        })
    }

    /// Mass properties.
    pub fn mass(&self) -> &MassProperties {
        &self.mass
    }

    /// The aerodynamic model.
    pub fn aero(&self) -> &A {
        &self.aero
    }

    /// The propulsion model.
    pub fn propulsion(&self) -> &P {
        &self.propulsion
    }

    /// Air data of a state: air-relative velocity, α, β, q̄, Mach and air-relative rates.
    #[inline]
    pub fn air_data<At: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &RigidBodyState,
        env: &Environment<'_, At, W>,
    ) -> AirData {
        let r = state.attitude_body_to_ned.to_rotation_matrix().into_inner();
        air_data_with_rotation(time_s, state, env, &r)
    }

    /// Forces and moments at a state.
    #[inline]
    pub fn loads<At: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &RigidBodyState,
        controls: &SurfaceControls,
        env: &Environment<'_, At, W>,
    ) -> RigidBodyLoads {
        let r = state.attitude_body_to_ned.to_rotation_matrix().into_inner();
        let air = air_data_with_rotation(time_s, state, env, &r);
        self.loads_in_air(state, controls, env, air, r)
    }

    /// Forces and moments at a state whose air data (a function of the state alone) are `air`
    /// and whose body→NED rotation is `r`.
    #[inline]
    fn loads_in_air<At: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        state: &RigidBodyState,
        controls: &SurfaceControls,
        env: &Environment<'_, At, W>,
        air: AirData,
        r: Matrix3<f64>,
    ) -> RigidBodyLoads {
        let h = state.height_m();
        let mut coefficients = AeroCoefficients::default();
        let mut force = Vector3::zeros();
        let mut moment = Vector3::zeros();
        if air.airspeed_mps > MIN_AERO_AIRSPEED_MPS {
            // Roll of the 3-2-1 sequence from the rotation matrix: φ = atan2(R₃₂, R₃₃) (one atan2
            // instead of the full Euler-angle extraction), only for a model that reads it.
            let roll_rad = if self.aero.uses_bank() {
                trig::atan2(r[(2, 1)], r[(2, 2)])
            } else {
                f64::NAN
            };
            let input = AeroInput {
                airspeed_mps: air.airspeed_mps,
                alpha_rad: air.alpha_rad,
                beta_rad: air.beta_rad,
                rates_air_body_radps: air.rates_air_body_radps,
                controls: controls.surfaces,
                wingspan_m: controls.wingspan_m,
                bank_rad: roll_rad,
            };
            coefficients = self.aero.coefficients(&input);
            let geometry = self.aero.reference_geometry(controls.wingspan_m);
            let body = body_coefficients(&coefficients, &air.velocity_air_body_mps);
            let qs = air.dynamic_pressure_pa * geometry.area_m2;
            force = Vector3::new(qs * body.cx, qs * body.cy, qs * body.cz);
            let moment_mrp = Vector3::new(
                qs * geometry.span_m * body.cl,
                qs * geometry.chord_m * body.cm,
                qs * geometry.span_m * body.cn,
            );
            moment =
                moment_mrp + (geometry.moment_reference_body_m - self.mass.cg_body_m).cross(&force);
        }
        let thrust_n =
            self.propulsion
                .thrust_n(air.airspeed_mps, controls.throttle, air.density_kg_m3);
        RigidBodyLoads {
            air,
            coefficients,
            aero_force_body_n: force,
            aero_moment_cg_body_nm: moment,
            thrust_n,
            gravity_mps2: env.gravity.acceleration_mps2(h),
            body_to_ned: r,
        }
    }

    // Inlined into the derivative: its inputs are the loads just computed there, and a call
    // would pass the whole `RigidBodyLoads` (35 floats) through memory.
    #[inline]
    fn derivative_from_loads(
        &self,
        state: &RigidBodyState,
        loads: &RigidBodyLoads,
    ) -> SVector<f64, 13> {
        let specific_force_body = (loads.aero_force_body_n
            + Vector3::new(loads.thrust_n, 0.0, 0.0))
            * self.inverse_mass_per_kg;
        let accel =
            loads.body_to_ned * specific_force_body + Vector3::new(0.0, 0.0, loads.gravity_mps2);
        let w = state.rates_body_radps;
        let i = &self.mass.inertia_body_kgm2;
        let w_dot = self.inertia_inverse_body * (loads.aero_moment_cg_body_nm - w.cross(&(i * w)));
        let q = state.attitude_body_to_ned.quaternion();
        let q_dot = q * Quaternion::from_imag(w) * 0.5;
        let v = state.velocity_ned_mps;
        SVector::<f64, 13>::from_column_slice(&[
            v.x, v.y, v.z, accel.x, accel.y, accel.z, q_dot.w, q_dot.i, q_dot.j, q_dot.k, w_dot.x,
            w_dot.y, w_dot.z,
        ])
    }

    fn power_from_loads(&self, loads: &RigidBodyLoads) -> PowerBudget {
        let m = self.mass.mass_kg;
        let v_air_b = loads.air.velocity_air_body_mps;
        let v_air = loads.air.velocity_air_ned_mps;
        let wind = &loads.air.wind;
        let v_earth = v_air + wind.velocity_ned_mps;
        let wind_rate = wind.jacobian_ned_per_s * v_earth + wind.time_rate_ned_mps2;
        PowerBudget {
            drag_power_w: v_air_b.dot(&loads.aero_force_body_n),
            thrust_power_w: v_air_b.x * loads.thrust_n,
            wind_gradient_power_w: -m * v_air.dot(&wind_rate),
            wind_vertical_power_w: -m * loads.gravity_mps2 * wind.velocity_ned_mps.z,
        }
    }
}

/// [`AeroCoefficients::to_body`] with cos α and sin α taken from the air-relative velocity
/// `(u, v, w)` in body axes (`cos α = u/√(u² + w²)`, `sin α = w/√(u² + w²)`, exactly the cosine
/// and sine of `α = atan2(w, u)`), which saves a `sin_cos` per evaluation. α = 0 when
/// `u = w = 0`.
#[inline]
fn body_coefficients(
    c: &AeroCoefficients,
    velocity_air_body_mps: &Vector3<f64>,
) -> BodyCoefficients {
    let (u, w) = (velocity_air_body_mps.x, velocity_air_body_mps.z);
    // √(u² + w²) rather than `hypot`: airspeeds are far from overflow and underflow, and the
    // square root costs a third of glibc's `hypot`, which guards both (3.2 against 9.5 ns a
    // call in a loop of 2·10⁷ calls).
    let uw = (u * u + w * w).sqrt();
    let (cos_a, sin_a) = if uw > 0.0 {
        let inverse = 1.0 / uw;
        (u * inverse, w * inverse)
    } else {
        (1.0, 0.0)
    };
    BodyCoefficients {
        cx: -c.drag * cos_a + c.lift * sin_a,
        cy: c.side_force,
        cz: -c.drag * sin_a - c.lift * cos_a,
        cl: c.roll,
        cm: c.pitch,
        cn: c.yaw,
    }
}

/// Air data given the body→NED rotation matrix.
#[inline]
fn air_data_with_rotation<At: Atmosphere + ?Sized, W: WindField + ?Sized>(
    time_s: f64,
    state: &RigidBodyState,
    env: &Environment<'_, At, W>,
    r: &Matrix3<f64>,
) -> AirData {
    let h = state.height_m();
    let atm = env.atmosphere.state(h);
    let wind = env.wind.sample(&state.position_ned_m, time_s);
    let v_air_ned = state.velocity_ned_mps - wind.velocity_ned_mps;
    let v_air_b = r.transpose() * v_air_ned;
    let speed = v_air_b.norm();
    let (alpha, beta) = if speed > 0.0 {
        (
            // The quotient form of atan2 (crate::trig): glibc's atan2 was the costliest call of
            // the derivative.
            trig::atan2(v_air_b.z, v_air_b.x),
            (v_air_b.y / speed).clamp(-1.0, 1.0).asin(),
        )
    } else {
        (0.0, 0.0)
    };
    // Only three entries of J_b = Rᵀ·J·R are needed: J_b[i][j] = r_iᵀ·J·r_j with r_i the body
    // axes in NED (columns of R).
    let j_x = wind.jacobian_ned_per_s * r.column(0);
    let j_y = wind.jacobian_ned_per_s * r.column(1);
    let (jb_21, jb_20, jb_10) = (
        r.column(2).dot(&j_y),
        r.column(2).dot(&j_x),
        r.column(1).dot(&j_x),
    );
    let w = state.rates_body_radps;
    let rates_air = Vector3::new(w.x - jb_21, w.y + jb_20, w.z - jb_10);
    AirData {
        airspeed_mps: speed,
        alpha_rad: alpha,
        beta_rad: beta,
        dynamic_pressure_pa: 0.5 * atm.density_kg_m3 * speed * speed,
        mach: speed / atm.speed_of_sound_mps,
        density_kg_m3: atm.density_kg_m3,
        rates_air_body_radps: rates_air,
        velocity_air_ned_mps: v_air_ned,
        velocity_air_body_mps: v_air_b,
        wind,
    }
}

impl<A: AeroModel, P: Propulsion> Dynamics for Airframe<A, P> {
    type State = RigidBodyState;
    type Vector = SVector<f64, 13>;
    type Controls = SurfaceControls;

    #[inline]
    fn to_vector(&self, s: &RigidBodyState) -> SVector<f64, 13> {
        let q = s.attitude_body_to_ned.quaternion();
        let (p, v, w) = (s.position_ned_m, s.velocity_ned_mps, s.rates_body_radps);
        SVector::<f64, 13>::from_column_slice(&[
            p.x, p.y, p.z, v.x, v.y, v.z, q.w, q.i, q.j, q.k, w.x, w.y, w.z,
        ])
    }

    /// Used to locate wind discontinuities; the jump map is the default identity, because this
    /// state holds the Earth-relative velocity, which is continuous across a jump of the wind.
    fn position_ned_m(&self, state: &RigidBodyState) -> Option<Vector3<f64>> {
        Some(state.position_ned_m)
    }

    /// Renormalises the quaternion, `q·(1/|q|)` (one division and four products, where
    /// `UnitQuaternion::new_normalize` divides four times: the same unit quaternion to rounding);
    /// the integrators call this after every accepted step, and every derivative evaluation sees
    /// a unit quaternion.
    #[inline]
    fn state_from_vector(&self, y: &SVector<f64, 13>) -> RigidBodyState {
        let q = Quaternion::new(y[6], y[7], y[8], y[9]);
        RigidBodyState {
            position_ned_m: Vector3::new(y[0], y[1], y[2]),
            velocity_ned_mps: Vector3::new(y[3], y[4], y[5]),
            attitude_body_to_ned: UnitQuaternion::new_unchecked(q * (1.0 / q.norm())),
            rates_body_radps: Vector3::new(y[10], y[11], y[12]),
        }
    }

    #[inline]
    fn derivative<At: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &RigidBodyState,
        controls: &SurfaceControls,
        env: &Environment<'_, At, W>,
    ) -> SVector<f64, 13> {
        let loads = self.loads(time_s, state, controls, env);
        self.derivative_from_loads(state, &loads)
    }

    fn power_budget<At: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &RigidBodyState,
        controls: &SurfaceControls,
        env: &Environment<'_, At, W>,
    ) -> PowerBudget {
        self.power_from_loads(&self.loads(time_s, state, controls, env))
    }

    fn energy<At: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &RigidBodyState,
        env: &Environment<'_, At, W>,
    ) -> EnergyState {
        let wind = env.wind.velocity_ned_mps(&state.position_ned_m, time_s);
        energy_state(
            &env.gravity,
            self.mass.mass_kg,
            state.height_m(),
            (state.velocity_ned_mps - wind).norm(),
            state.velocity_ned_mps.norm(),
        )
    }

    fn snapshot<At: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &RigidBodyState,
        controls: &SurfaceControls,
        env: &Environment<'_, At, W>,
    ) -> FlightSnapshot {
        let loads = self.loads(time_s, state, controls, env);
        let (gamma, psi) = flight_path_and_heading(&loads.air.velocity_air_ned_mps);
        let attitude = StateAttitude {
            euler: euler_from_body_to_ned(&loads.body_to_ned),
            flight_path_air_rad: gamma,
            heading_air_rad: psi,
            energy: energy_state(
                &env.gravity,
                self.mass.mass_kg,
                state.height_m(),
                loads.air.airspeed_mps,
                state.velocity_ned_mps.norm(),
            ),
        };
        self.snapshot_from_loads(time_s, state, controls, &loads, &attitude)
    }

    /// The air data, attitude and energy of `observed` are the state's, whatever the controls:
    /// only the coefficients, forces and power are evaluated again (the derivative the pair
    /// below also returns is dropped, and with it its arithmetic once inlined).
    fn snapshot_with_controls<At: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        observed: &FlightSnapshot,
        time_s: f64,
        state: &RigidBodyState,
        controls: &SurfaceControls,
        env: &Environment<'_, At, W>,
    ) -> FlightSnapshot {
        self.snapshot_and_derivative_with_controls(observed, time_s, state, controls, env)
            .0
    }

    /// The snapshot's loads are the derivative's: one evaluation serves both.
    #[inline]
    fn snapshot_and_derivative_with_controls<At: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        observed: &FlightSnapshot,
        time_s: f64,
        state: &RigidBodyState,
        controls: &SurfaceControls,
        env: &Environment<'_, At, W>,
    ) -> (FlightSnapshot, SVector<f64, 13>) {
        let r = state.attitude_body_to_ned.to_rotation_matrix().into_inner();
        let loads = self.loads_in_air(state, controls, env, observed.air, r);
        let attitude = StateAttitude {
            euler: observed.euler,
            flight_path_air_rad: observed.flight_path_air_rad,
            heading_air_rad: observed.heading_air_rad,
            energy: observed.energy,
        };
        (
            self.snapshot_from_loads(time_s, state, controls, &loads, &attitude),
            self.derivative_from_loads(state, &loads),
        )
    }
}

/// The parts of a 6-DoF snapshot that depend on the state alone.
struct StateAttitude {
    euler: EulerAngles,
    flight_path_air_rad: f64,
    heading_air_rad: f64,
    energy: EnergyState,
}

impl<A: AeroModel, P: Propulsion> Airframe<A, P> {
    fn snapshot_from_loads(
        &self,
        time_s: f64,
        state: &RigidBodyState,
        controls: &SurfaceControls,
        loads: &RigidBodyLoads,
        attitude: &StateAttitude,
    ) -> FlightSnapshot {
        let weight = self.mass.mass_kg * loads.gravity_mps2;
        let geometry_area = if loads.air.airspeed_mps > MIN_AERO_AIRSPEED_MPS {
            self.aero.reference_geometry(controls.wingspan_m).area_m2
        } else {
            0.0
        };
        let lift_n = loads.air.dynamic_pressure_pa * geometry_area * loads.coefficients.lift;
        FlightSnapshot {
            time_s,
            position_ned_m: state.position_ned_m,
            height_m: state.height_m(),
            velocity_ned_mps: state.velocity_ned_mps,
            ground_speed_mps: state.velocity_ned_mps.norm(),
            euler: attitude.euler,
            rates_body_radps: state.rates_body_radps,
            air: loads.air,
            flight_path_air_rad: attitude.flight_path_air_rad,
            heading_air_rad: attitude.heading_air_rad,
            lift_coefficient: loads.coefficients.lift,
            drag_coefficient: loads.coefficients.drag,
            load_factor: (loads.aero_force_body_n + Vector3::new(loads.thrust_n, 0.0, 0.0)).norm()
                / weight,
            load_factor_lift: lift_n / weight,
            load_factor_body_z: -(loads.aero_force_body_n.z) / weight,
            thrust_n: loads.thrust_n,
            energy: attitude.energy,
            power: self.power_from_loads(loads),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;
    use soar_atmosphere::{AtmosphereState, WindSample};

    #[derive(Debug)]
    struct Air;
    impl Atmosphere for Air {
        fn state(&self, _h: f64) -> soar_atmosphere::AtmosphereState {
            AtmosphereState {
                temperature_k: 288.15,
                pressure_pa: 101_325.0,
                density_kg_m3: 1.225,
                speed_of_sound_mps: 340.294,
                dynamic_viscosity_pa_s: 1.79e-5,
            }
        }
    }

    /// W(x) = J·x.
    #[derive(Debug)]
    struct Linear(Matrix3<f64>);
    impl WindField for Linear {
        fn velocity_ned_mps(&self, x: &Vector3<f64>, _t: f64) -> Vector3<f64> {
            self.0 * x
        }
        fn sample(&self, x: &Vector3<f64>, t: f64) -> WindSample {
            WindSample {
                velocity_ned_mps: self.velocity_ned_mps(x, t),
                jacobian_ned_per_s: self.0,
                time_rate_ned_mps2: Vector3::zeros(),
            }
        }
    }

    fn state(attitude: UnitQuaternion<f64>, rates: Vector3<f64>) -> RigidBodyState {
        RigidBodyState {
            position_ned_m: Vector3::new(3.0, -2.0, -40.0),
            velocity_ned_mps: Vector3::new(15.0, 1.0, -0.5),
            attitude_body_to_ned: attitude,
            rates_body_radps: rates,
        }
    }

    fn air_rates(s: &RigidBodyState, j: Matrix3<f64>) -> Vector3<f64> {
        let wind = Linear(j);
        let env = Environment::new(&Air, &wind, crate::GravityModel::default());
        let r = s.attitude_body_to_ned.to_rotation_matrix().into_inner();
        air_data_with_rotation(0.0, s, &env, &r).rates_air_body_radps
    }

    #[test]
    fn euler_angles_match_nalgebra_to_rounding() {
        // Over a grid of attitudes, pitch up to 89.9° and the poles themselves.
        for roll_deg in (-180..=180).step_by(15) {
            for pitch_deg in [-90.0, -89.9, -60.0, -5.0, 0.0, 30.0, 89.9, 90.0] {
                for yaw_deg in (-180..=180).step_by(20) {
                    let q = UnitQuaternion::from_euler_angles(
                        f64::from(roll_deg).to_radians(),
                        f64::to_radians(pitch_deg),
                        f64::from(yaw_deg).to_radians(),
                    );
                    let s = state(q, Vector3::zeros());
                    let (roll, pitch, yaw) = q.euler_angles();
                    let e = s.euler();
                    for (ours, theirs) in
                        [(e.roll_rad, roll), (e.pitch_rad, pitch), (e.yaw_rad, yaw)]
                    {
                        // 1e-12 rad: roll and yaw are ill-conditioned next to the poles (at ±90°
                        // the quaternion's own rounding decides the branch of both codes alike).
                        assert!(
                            (ours - theirs).abs() < 1e-12,
                            "{e:?} vs {roll} {pitch} {yaw}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn body_coefficients_equal_soar_aeros_rotation() {
        let c = AeroCoefficients {
            lift: 0.9,
            drag: 0.05,
            side_force: -0.1,
            roll: 0.01,
            pitch: -0.02,
            yaw: 0.03,
        };
        for v in [
            Vector3::<f64>::new(20.0, 1.0, 2.0),
            Vector3::new(-3.0, 0.5, -4.0),
            Vector3::new(0.0, 1.0, 0.0),
        ] {
            let alpha = v.z.atan2(v.x);
            let a = body_coefficients(&c, &v);
            let b = c.to_body(alpha);
            for (x, y) in [
                (a.cx, b.cx),
                (a.cy, b.cy),
                (a.cz, b.cz),
                (a.cl, b.cl),
                (a.cm, b.cm),
                (a.cn, b.cn),
            ] {
                assert!((x - y).abs() < 1e-15, "{a:?} vs {b:?}");
            }
        }
    }

    #[test]
    fn downdraft_growing_ahead_reads_as_a_nose_up_air_relative_pitch_rate() {
        // Level, heading north, q = 0, in W_d = c·x_n (the downdraft grows ahead, c > 0). At a
        // station x ahead of the CG the air moves down faster than at the CG, so relative to the
        // air the nose sees flow from above as if the aircraft pitched up: q_air = q + ∂w/∂x
        // = +c (Etkin & Reid, *Dynamics of Flight*, 3rd ed., §13.6 eq. for q_g with its
        // sign convention of gust velocity = air velocity).
        let c = 0.05;
        let mut j = Matrix3::zeros();
        j[(2, 0)] = c;
        let q_air = air_rates(&state(UnitQuaternion::identity(), Vector3::zeros()), j);
        assert!(
            (q_air - Vector3::new(0.0, c, 0.0)).norm() < 1e-15,
            "{q_air}"
        );
        // An eastward wind growing to the north (W_e = s·x_n): ahead of the CG the air moves
        // right faster, so relative to the air the nose swings left: r_air = r − s.
        let mut j = Matrix3::zeros();
        j[(1, 0)] = 0.03;
        let r_air = air_rates(
            &state(UnitQuaternion::identity(), Vector3::new(0.0, 0.0, 0.1)),
            j,
        );
        assert!(
            (r_air - Vector3::new(0.0, 0.0, 0.07)).norm() < 1e-15,
            "{r_air}"
        );
    }

    #[test]
    fn air_relative_rates_match_the_relative_velocity_field_for_any_attitude() {
        // The velocity of the air relative to a body point r_b is
        // v_b + ω × r_b − Rᵀ·W(p + R·r_b); its gradient is [ω]× − J_b. The air-relative rates
        // are the rotation part read off as p = ∂w/∂y, q = −∂w/∂x, r = ∂v/∂x (Etkin's choice of
        // components), checked by central differences of that field.
        let j = Matrix3::new(0.01, -0.03, -0.2, 0.04, 0.02, 0.07, -0.05, 0.06, -0.01);
        let attitude = UnitQuaternion::from_euler_angles(0.4, -0.3, 2.0);
        let w = Vector3::new(0.3, -0.2, 0.5);
        let s = state(attitude, w);
        let wind = Linear(j);
        let r = attitude.to_rotation_matrix().into_inner();
        let rel = |rb: Vector3<f64>| -> Vector3<f64> {
            r.transpose() * s.velocity_ned_mps + w.cross(&rb)
                - r.transpose() * wind.velocity_ned_mps(&(s.position_ned_m + r * rb), 0.0)
        };
        let d = 1e-3;
        let ddx = (rel(Vector3::new(d, 0.0, 0.0)) - rel(Vector3::new(-d, 0.0, 0.0))) / (2.0 * d);
        let ddy = (rel(Vector3::new(0.0, d, 0.0)) - rel(Vector3::new(0.0, -d, 0.0))) / (2.0 * d);
        let expected = Vector3::new(ddy.z, -ddx.z, ddx.y);
        // The field is linear: central differences are exact up to rounding (1e-12).
        assert!(
            (air_rates(&s, j) - expected).norm() < 1e-12,
            "{} vs {expected}",
            air_rates(&s, j)
        );
    }
}
