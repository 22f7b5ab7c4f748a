//! What controllers and logs see of a state: [`FlightSnapshot`], with air data, energies and the
//! power budget.

use nalgebra::Vector3;
use soar_atmosphere::WindSample;

/// Euler angles of the 3-2-1 (yaw, pitch, roll) sequence, rad.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct EulerAngles {
    /// Roll φ about body x, rad.
    pub roll_rad: f64,
    /// Pitch θ, rad.
    pub pitch_rad: f64,
    /// Yaw ψ, rad.
    pub yaw_rad: f64,
}

/// Air data: the motion relative to the air mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirData {
    /// True airspeed |v − W|, m/s.
    pub airspeed_mps: f64,
    /// Angle of attack atan2(w, u) of the air-relative velocity in body axes, rad (0 at zero
    /// airspeed).
    pub alpha_rad: f64,
    /// Sideslip asin(v/V), rad (0 at zero airspeed).
    pub beta_rad: f64,
    /// Dynamic pressure ½ρV², Pa.
    pub dynamic_pressure_pa: f64,
    /// Mach number V/a.
    pub mach: f64,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Body rates relative to the air mass (p, q, r), rad/s, including the rotation a wind
    /// gradient imposes (see `docs/equations.md`).
    pub rates_air_body_radps: Vector3<f64>,
    /// Air-relative velocity v − W, NED, m/s.
    pub velocity_air_ned_mps: Vector3<f64>,
    /// Air-relative velocity in body axes (u, v, w), m/s.
    pub velocity_air_body_mps: Vector3<f64>,
    /// The wind at the vehicle.
    pub wind: WindSample,
}

/// Specific energies, per state. The air-relative ones are what a soaring bird can use; the
/// inertial ones are what a ground observer sees. The potential is the gravity model's
/// (`g·h` for constant g); "height" forms divide by `m·g₀` with g₀ the gravity at h = 0, so for
/// constant g they are `h + V²/2g`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct EnergyState {
    /// `m·Φ(h) + ½·m·|v − W|²`, J.
    pub air_relative_j: f64,
    /// `m·Φ(h) + ½·m·|v|²`, J.
    pub inertial_j: f64,
    /// `air_relative_j / (m·g₀)` ≈ `h + V_air²/2g`, m.
    pub air_relative_height_m: f64,
    /// `inertial_j / (m·g₀)` ≈ `h + V_ground²/2g`, m.
    pub inertial_height_m: f64,
}

/// The power budget of the air-relative energy `E = m·Φ(h) + ½·m·|v_air|²`:
///
/// `dE/dt = drag_power_w + thrust_power_w + wind_gradient_power_w + wind_vertical_power_w`
///
/// with `drag_power_w = v_air·F_aero` (minus the drag power), `thrust_power_w = v_air·T`,
/// `wind_gradient_power_w = −m·v_air·Ẇ` (Ẇ = J·v + ∂W/∂t along the path: the dynamic-soaring power,
/// including unsteady wind) and `wind_vertical_power_w = −m·g·W_d` (static soaring in rising air).
/// Derivation: `docs/equations.md`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct PowerBudget {
    /// `v_air·F_aero`, W (negative: drag).
    pub drag_power_w: f64,
    /// `v_air·T`, W.
    pub thrust_power_w: f64,
    /// `−m·v_air·Ẇ`, W: the wind-gradient ("dynamic-soaring") and unsteady-wind power.
    pub wind_gradient_power_w: f64,
    /// `−m·g·W_d`, W: the power of a vertical wind (updraft positive).
    pub wind_vertical_power_w: f64,
}

impl PowerBudget {
    /// Sum of all terms: `dE_air/dt`, W.
    pub fn total_w(&self) -> f64 {
        self.drag_power_w
            + self.thrust_power_w
            + self.wind_gradient_power_w
            + self.wind_vertical_power_w
    }
}

/// Everything a controller or a log needs about one instant, for either model.
///
/// For the point-mass model the attitude is that of the wind axes (roll = bank μ, pitch = γ,
/// yaw = ψ; α = β = 0) and the rates are the wind-axis rates with μ̇ = 0 (bank is an input).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightSnapshot {
    /// Time, s.
    pub time_s: f64,
    /// Position of the CG, NED, m.
    pub position_ned_m: Vector3<f64>,
    /// Height above the ground, −z, m.
    pub height_m: f64,
    /// Velocity relative to the Earth, NED, m/s.
    pub velocity_ned_mps: Vector3<f64>,
    /// |v|, m/s.
    pub ground_speed_mps: f64,
    /// Attitude, 3-2-1 Euler angles, rad.
    pub euler: EulerAngles,
    /// Body rates relative to inertial space, rad/s.
    pub rates_body_radps: Vector3<f64>,
    /// Air data.
    pub air: AirData,
    /// Air-relative flight-path angle γ = asin(−v_air,d/V), rad (climb positive).
    pub flight_path_air_rad: f64,
    /// Air-relative heading ψ = atan2(v_air,e, v_air,n), rad.
    pub heading_air_rad: f64,
    /// Lift coefficient in use.
    pub lift_coefficient: f64,
    /// Drag coefficient in use.
    pub drag_coefficient: f64,
    /// Load factor |F_aero + T|/(m·g) with g the local gravity: what the structure carries.
    pub load_factor: f64,
    /// Lift-axis load factor L/(m·g).
    pub load_factor_lift: f64,
    /// Body-z load factor −(F_aero + T)_z,b/(m·g) (what an accelerometer on the z axis reads).
    pub load_factor_body_z: f64,
    /// Thrust, N.
    pub thrust_n: f64,
    /// Energies.
    pub energy: EnergyState,
    /// Power budget.
    pub power: PowerBudget,
}

impl FlightSnapshot {
    /// Wind at the vehicle, NED, m/s.
    pub fn wind_ned_mps(&self) -> Vector3<f64> {
        self.air.wind.velocity_ned_mps
    }
    /// True airspeed, m/s.
    pub fn airspeed_mps(&self) -> f64 {
        self.air.airspeed_mps
    }
}

/// Energies of a body of `mass_kg` at `height_m` with air-relative and Earth-relative speeds.
pub(crate) fn energy_state(
    gravity: &crate::GravityModel,
    mass_kg: f64,
    height_m: f64,
    airspeed_mps: f64,
    ground_speed_mps: f64,
) -> EnergyState {
    let potential = mass_kg * gravity.potential_j_per_kg(height_m);
    let air = potential + 0.5 * mass_kg * airspeed_mps * airspeed_mps;
    let inertial = potential + 0.5 * mass_kg * ground_speed_mps * ground_speed_mps;
    let weight0 = mass_kg * gravity.surface_mps2();
    EnergyState {
        air_relative_j: air,
        inertial_j: inertial,
        air_relative_height_m: air / weight0,
        inertial_height_m: inertial / weight0,
    }
}

/// Air-relative flight-path angle and heading of an air-relative NED velocity (0 at rest).
pub(crate) fn flight_path_and_heading(velocity_air_ned_mps: &Vector3<f64>) -> (f64, f64) {
    let speed = velocity_air_ned_mps.norm();
    if speed > 0.0 {
        let gamma = (-velocity_air_ned_mps.z / speed).clamp(-1.0, 1.0).asin();
        (
            gamma,
            crate::trig::atan2(velocity_air_ned_mps.y, velocity_air_ned_mps.x),
        )
    } else {
        (0.0, 0.0)
    }
}
