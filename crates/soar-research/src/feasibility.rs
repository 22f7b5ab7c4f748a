//! `soar feasibility`: the talk's first test of dynamic-soaring feasibility (seed 000, "Basic
//! feasibility test"), evaluated over height for the scenario's airframe and wind:
//!
//! ```text
//! F = w′ · (V/g) · (L/D) · sin γ  > 1
//! ```
//!
//! with `w′` the wind gradient dW/dh along the wind (from [`crate::profile`]), `V` the airspeed,
//! `L/D` the lift-to-drag ratio and `γ` the climb angle. From the along-path equation of the
//! point-mass model, m·dV/dt = −D − m·g·sin γ − m·(dW/dt)·cos γ·cos ψ: the gradient term
//! m·w′·V·sin γ·cos γ (climbing into the wind, cos ψ = −1) is the "dynamic-soaring thrust", and
//! `F` is its ratio to the drag D = m·g/(L/D), the cosine product taken as one. The talk asks for
//! `F` to exceed one "by a sufficient margin to accommodate crosswind turns and other losses": `F >
//! 1` is necessary, not sufficient.
//!
//! **Choices** (the test leaves them open): `L/D` is the polar's maximum E_max; `V` is the speed of
//! that lift coefficient in 1-g flight at the height's density, V* = √(2·m·g/(ρ·S·CL*)), unless the
//! caller gives one; `γ` defaults to [`DEFAULT_CLIMB_DEG`]. Also reported: the gradient that makes
//! `F = 1`, w′_min = g/(V·(L/D)·sin γ).

use std::fmt::Write as _;

use serde::Serialize;

use crate::profile::sample;
use soar_scenario::output::CsvNumber;
use soar_scenario::{LoadedScenario, ScenarioError};

/// Default climb angle γ, degrees (assumed: 30°, a moderate windward climb; the talk's test
/// leaves γ open and its snaking schedules climb at a few tens of degrees; set `--climb-deg`).
pub const DEFAULT_CLIMB_DEG: f64 = 30.0;

/// The test at one height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeasibilityRow {
    /// Height above ground, m.
    pub altitude_m: f64,
    /// Wind gradient along the wind, 1/s.
    pub gradient_per_s: f64,
    /// Airspeed used, m/s.
    pub airspeed_mps: f64,
    /// Lift-to-drag ratio used.
    pub lift_to_drag: f64,
    /// Climb angle used, rad.
    pub climb_rad: f64,
    /// F = w′·(V/g)·(L/D)·sin γ.
    pub feasibility: f64,
    /// The gradient at which F = 1, 1/s.
    pub gradient_required_per_s: f64,
    /// F > 1.
    pub feasible: bool,
}

/// Options of [`feasibility`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeasibilityOptions {
    /// Airspeed, m/s; `None`: the best-glide speed at each height's density.
    pub airspeed_mps: Option<f64>,
    /// Climb angle, degrees, in (0, 90].
    pub climb_deg: f64,
}

impl Default for FeasibilityOptions {
    fn default() -> Self {
        Self {
            airspeed_mps: None,
            climb_deg: DEFAULT_CLIMB_DEG,
        }
    }
}

/// Evaluates the test at each height.
///
/// # Errors
/// An airframe without a drag polar (hybrid tables that are not polar-like), or options out of
/// range.
pub fn feasibility(
    loaded: &LoadedScenario,
    altitudes_m: &[f64],
    options: &FeasibilityOptions,
) -> Result<Vec<FeasibilityRow>, ScenarioError> {
    if !(options.climb_deg > 0.0 && options.climb_deg <= 90.0) {
        return Err(ScenarioError::invalid(
            "--climb-deg",
            "",
            "expected a climb angle in (0, 90] degrees",
        ));
    }
    if let Some(v) = options.airspeed_mps
        && !(v.is_finite() && v > 0.0)
    {
        return Err(ScenarioError::invalid(
            "--airspeed",
            "",
            "expected a finite airspeed > 0 m/s",
        ));
    }
    let polar = loaded.airframe.drag_polar().ok_or_else(|| {
        ScenarioError::invalid(
            &loaded.airframe_path,
            "aero",
            "the feasibility test needs a drag polar (L/D); this airframe's tables have none",
        )
    })?;
    let g = soar_dynamics::STANDARD_GRAVITY_MPS2;
    let weight_n = loaded.airframe.mass().mass_kg * g;
    let area_m2 = loaded.airframe.reference_geometry().area_m2;
    let lift_to_drag = polar.max_lift_to_drag();
    let cl_star = polar.cl_at_max_lift_to_drag();
    let gamma = options.climb_deg.to_radians();
    Ok(altitudes_m
        .iter()
        .map(|&h| {
            let air = sample(loaded, h);
            let v = options.airspeed_mps.unwrap_or_else(|| {
                (2.0 * weight_n / (air.density_kg_m3 * area_m2 * cl_star)).sqrt()
            });
            let f = air.gradient_per_s * (v / g) * lift_to_drag * gamma.sin();
            FeasibilityRow {
                altitude_m: h,
                gradient_per_s: air.gradient_per_s,
                airspeed_mps: v,
                lift_to_drag,
                climb_rad: gamma,
                feasibility: f,
                gradient_required_per_s: g / (v * lift_to_drag * gamma.sin()),
                feasible: f > 1.0,
            }
        })
        .collect())
}

/// The header of [`feasibility_csv`].
pub const FEASIBILITY_HEADER: &str = "altitude_m,gradient_per_s,airspeed_mps,lift_to_drag,climb_deg,feasibility,gradient_required_per_s,feasible";

/// The rows as CSV.
pub fn feasibility_csv(rows: &[FeasibilityRow]) -> String {
    let mut csv = format!("{FEASIBILITY_HEADER}\n");
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{}",
            CsvNumber(r.altitude_m),
            CsvNumber(r.gradient_per_s),
            CsvNumber(r.airspeed_mps),
            CsvNumber(r.lift_to_drag),
            CsvNumber(r.climb_rad.to_degrees()),
            CsvNumber(r.feasibility),
            CsvNumber(r.gradient_required_per_s),
            r.feasible
        );
    }
    csv
}
