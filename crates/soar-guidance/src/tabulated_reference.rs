//! A reference cycle written out in a scenario file: the `reference` of an `OptimalCycle`
//! tracker, which `soar optimize` fills with its optimum in optimal.ron so that the replay
//! tracks exactly that cycle instead of solving one again.

use serde::{Deserialize, Serialize};

use crate::error::{GuidanceError, Result};
use crate::tracking::{ReferenceCycle, ReferenceSample};

/// A reference cycle written out in a scenario (`soar optimize` writes one into optimal.ron):
/// one value per sample in each list, SI units and radians, times from 0 within the period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TabulatedReference {
    /// Period, s.
    pub period_s: f64,
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// Heights of the centre of gravity, m.
    pub height_m: Vec<f64>,
    /// Airspeeds, m/s.
    pub airspeed_mps: Vec<f64>,
    /// Air-relative flight-path angles, rad.
    pub flight_path_rad: Vec<f64>,
    /// Air-relative headings, rad (unwrapped).
    pub heading_rad: Vec<f64>,
    /// Lift coefficients.
    pub lift_coefficient: Vec<f64>,
    /// Bank angles, rad.
    pub bank_rad: Vec<f64>,
    /// Normal load factors.
    pub load_factor: Vec<f64>,
    /// Air densities, kg/m³.
    pub density_kg_m3: Vec<f64>,
}

impl TabulatedReference {
    /// The reference cycle, validated.
    ///
    /// # Errors
    /// [`GuidanceError`] naming `optimal_cycle.reference` when the lists differ in length or
    /// the samples are not a cycle ([`ReferenceCycle::new`]).
    pub fn cycle(&self) -> Result<ReferenceCycle> {
        let n = self.time_s.len();
        let lists = [
            &self.height_m,
            &self.airspeed_mps,
            &self.flight_path_rad,
            &self.heading_rad,
            &self.lift_coefficient,
            &self.bank_rad,
            &self.load_factor,
            &self.density_kg_m3,
        ];
        if lists.iter().any(|l| l.len() != n) {
            return Err(GuidanceError::Inconsistent {
                field: "optimal_cycle.reference".to_owned(),
                expected: format!("every list as long as time_s ({n} samples)"),
            });
        }
        let samples = (0..n)
            .map(|i| ReferenceSample {
                t_s: self.time_s[i],
                height_m: self.height_m[i],
                airspeed_mps: self.airspeed_mps[i],
                flight_path_rad: self.flight_path_rad[i],
                heading_rad: self.heading_rad[i],
                lift_coefficient: self.lift_coefficient[i],
                bank_rad: self.bank_rad[i],
                load_factor: self.load_factor[i],
                density_kg_m3: self.density_kg_m3[i],
            })
            .collect();
        ReferenceCycle::new(samples, self.period_s, "the tabulated reference cycle")
    }
}
