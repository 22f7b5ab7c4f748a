//! `soar profile`: a scenario's atmosphere and wind tabulated over height, exactly as the runner
//! sees them (the same [`soar_atmosphere::Atmosphere`] and [`soar_atmosphere::WindField`] values,
//! sampled at the scenario origin's north/east, at t = 0).
//!
//! Columns: height above ground `altitude_m`; temperature, pressure, density; the wind's NED
//! velocity; its horizontal speed and the direction it blows from (meteorological, degrees
//! clockwise from north); and the gradient with height,
//! `dW/dh = −∂W/∂x_down` (the third column of the field's Jacobian, negated), given as the rate of
//! change of the horizontal speed along the wind, `gradient_per_s = ŵ·dW/dh`, and as the magnitude
//! of the whole shear vector, `shear_per_s = |dW/dh|`. Heights are also the altitudes given to the
//! atmosphere model: the runner puts the ground at sea level.

use std::fmt::Write as _;

use nalgebra::Vector3;
use serde::Serialize;
use soar_atmosphere::{Atmosphere, WindField};

use crate::sweep::ParamRange;
use soar_scenario::output::CsvNumber;
use soar_scenario::{LoadedScenario, ScenarioError};

/// The air at one height.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ProfileRow {
    /// Height above ground, m.
    pub altitude_m: f64,
    /// Static temperature, K.
    pub temperature_k: f64,
    /// Static pressure, Pa.
    pub pressure_pa: f64,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Wind velocity, NED, m/s.
    pub wind_ned_mps: [f64; 3],
    /// Horizontal wind speed, m/s.
    pub wind_speed_mps: f64,
    /// Direction the wind blows from, degrees clockwise from north in [0, 360) (0 in still air).
    pub wind_from_deg: f64,
    /// Rate of change of the horizontal speed with height along the wind, 1/s.
    pub gradient_per_s: f64,
    /// Magnitude of dW/dh, 1/s.
    pub shear_per_s: f64,
}

/// Most heights one table holds (assumed: a million rows, about 100 MB of CSV, resolve any
/// profile to a millimetre over a kilometre).
pub const MAX_HEIGHTS: usize = 1_000_000;

/// Parses `A..B:STEP` (heights, m) into the heights, B included.
///
/// Every wind model is defined from the ground up (the logarithmic and power laws go linearly to
/// zero below their floor), so the ground itself may be sampled.
///
/// # Errors
/// A malformed range, a height below the ground, or more than [`MAX_HEIGHTS`] heights.
pub fn parse_altitudes(text: &str) -> Result<Vec<f64>, ScenarioError> {
    let range: ParamRange = format!("altitudes={text}").parse().map_err(|_| {
        ScenarioError::invalid(
            "--altitudes",
            text,
            "expected A..B:STEP in metres with 0 ≤ A ≤ B and STEP > 0, e.g. 0..100:1",
        )
    })?;
    if range.start < 0.0 {
        return Err(ScenarioError::invalid(
            "--altitudes",
            text,
            "expected heights ≥ 0 m (heights above the ground; the wind is not defined below it)",
        ));
    }
    let count = ((range.end - range.start) / range.step).floor() + 1.0;
    if count > MAX_HEIGHTS as f64 {
        return Err(ScenarioError::invalid(
            "--altitudes",
            text,
            format!("expected at most {MAX_HEIGHTS} heights, found {count:.0}; use a larger STEP"),
        ));
    }
    Ok(range.values())
}

/// The air at height `altitude_m` over the scenario's origin.
pub fn sample(loaded: &LoadedScenario, altitude_m: f64) -> ProfileRow {
    let scenario = &loaded.scenario;
    let air = scenario.atmosphere.state(altitude_m);
    let position = Vector3::new(
        scenario.initial.north_m,
        scenario.initial.east_m,
        -altitude_m,
    );
    let wind = scenario.wind.sample(&position, 0.0);
    let v = wind.velocity_ned_mps;
    let horizontal = Vector3::new(v.x, v.y, 0.0);
    let speed = horizontal.norm();
    let d_dh = -wind.jacobian_ned_per_s.column(2).into_owned();
    let (from_deg, gradient) = if speed > 0.0 {
        let from = (-v.y).atan2(-v.x).to_degrees().rem_euclid(360.0);
        (from, horizontal.dot(&d_dh) / speed)
    } else {
        (0.0, Vector3::new(d_dh.x, d_dh.y, 0.0).norm())
    };
    ProfileRow {
        altitude_m,
        temperature_k: air.temperature_k,
        pressure_pa: air.pressure_pa,
        density_kg_m3: air.density_kg_m3,
        wind_ned_mps: [v.x, v.y, v.z],
        wind_speed_mps: speed,
        wind_from_deg: from_deg,
        gradient_per_s: gradient,
        shear_per_s: d_dh.norm(),
    }
}

/// The profile at each height.
pub fn profile(loaded: &LoadedScenario, altitudes_m: &[f64]) -> Vec<ProfileRow> {
    altitudes_m.iter().map(|&h| sample(loaded, h)).collect()
}

/// The header of [`profile_csv`].
pub const PROFILE_HEADER: &str = "altitude_m,temperature_k,pressure_pa,density_kg_m3,wind_north_mps,wind_east_mps,wind_down_mps,wind_speed_mps,wind_from_deg,gradient_per_s,shear_per_s";

/// The profile as CSV.
pub fn profile_csv(rows: &[ProfileRow]) -> String {
    let mut csv = format!("{PROFILE_HEADER}\n");
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{}",
            CsvNumber(r.altitude_m),
            CsvNumber(r.temperature_k),
            CsvNumber(r.pressure_pa),
            CsvNumber(r.density_kg_m3),
            CsvNumber(r.wind_ned_mps[0]),
            CsvNumber(r.wind_ned_mps[1]),
            CsvNumber(r.wind_ned_mps[2]),
            CsvNumber(r.wind_speed_mps),
            CsvNumber(r.wind_from_deg),
            CsvNumber(r.gradient_per_s),
            CsvNumber(r.shear_per_s)
        );
    }
    csv
}
