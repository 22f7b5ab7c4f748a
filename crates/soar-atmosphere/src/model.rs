//! The umbrella enums a scenario file names: [`AtmosphereModel`] and [`WindModel`].
//!
//! Both are externally tagged, so in RON a model is written as its variant name with the
//! model's fields, e.g. `Isa1976((temperature_offset_k: 10.0))` or, with RON's
//! `unwrap_variant_newtypes` extension, `Uniform(speed_mps: 10.0, from_deg: 270.0)`.
//! Evaluation dispatches statically by `match`; nothing allocates.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::{
    Atmosphere, AtmosphereState, Dryden, Isa1976, LinearGradient, LogarithmicShear, PowerLaw,
    RayleighStep, ShearLayer, TabulatedProfile, Uniform, WindDiscontinuity, WindField, WindLayer,
    WindSample,
};

/// Any atmosphere model of this crate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum AtmosphereModel {
    /// The U.S. Standard Atmosphere 1976 (ISA+ΔT).
    Isa1976(Isa1976),
    /// One density at every height: the air of the textbook optimal-control formulations of
    /// dynamic soaring (Zhao 2004: ρ = 0.002378 slug/ft³; Sachs 2005: 1.225 kg/m³), whose
    /// cycles span a few hundred metres at most. Temperature, pressure, speed of sound and
    /// viscosity are the ISA's at sea level (they enter only Mach number and Reynolds number).
    ConstantDensity {
        /// Density, kg/m³ (finite and > 0).
        density_kg_m3: f64,
    },
}

impl Default for AtmosphereModel {
    fn default() -> Self {
        Self::Isa1976(Isa1976::standard())
    }
}

impl Atmosphere for AtmosphereModel {
    #[inline]
    fn state(&self, altitude_m: f64) -> AtmosphereState {
        match self {
            Self::Isa1976(model) => model.state(altitude_m),
            Self::ConstantDensity { density_kg_m3 } => AtmosphereState {
                density_kg_m3: *density_kg_m3,
                ..Isa1976::standard().state(0.0)
            },
        }
    }
}

impl AtmosphereModel {
    /// Checks the parameters (the ISA validates itself when read).
    ///
    /// # Errors
    /// [`crate::AtmosphereError`] naming `atmosphere.density_kg_m3` when a constant density is
    /// not finite and > 0.
    pub fn validate(&self) -> Result<(), crate::AtmosphereError> {
        match self {
            Self::Isa1976(_) => Ok(()),
            Self::ConstantDensity { density_kg_m3 } => {
                crate::error::positive("atmosphere.density_kg_m3", *density_kg_m3).map(drop)
            }
        }
    }
}

/// Any wind field of this crate, including sums and turbulence on top of a mean field.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[non_exhaustive]
pub enum WindModel {
    /// No wind.
    #[default]
    Still,
    /// The same wind everywhere.
    Uniform(Uniform),
    /// The MIL-F-8785C logarithmic profile.
    LogarithmicShear(LogarithmicShear),
    /// A power-law profile.
    PowerLaw(PowerLaw),
    /// A linear gradient up to a layer top.
    LinearGradient(LinearGradient),
    /// Rayleigh's two-layer wind.
    RayleighStep(RayleighStep),
    /// A smooth logistic shear layer.
    ShearLayer(ShearLayer),
    /// Speed and direction versus height from data.
    TabulatedProfile(TabulatedProfile),
    /// Seeded MIL-F-8785C Dryden turbulence on top of a mean field.
    Dryden(Box<Dryden>),
    /// The sum of several fields (empty: no wind).
    Sum(Vec<WindModel>),
}

/// The sum of the parts' samples, out of line (it calls [`WindModel::sample`] again).
fn sum_sample(fields: &[WindModel], position_ned_m: &Vector3<f64>, time_s: f64) -> WindSample {
    let mut total = WindSample {
        velocity_ned_mps: Vector3::zeros(),
        jacobian_ned_per_s: Matrix3::zeros(),
        time_rate_ned_mps2: Vector3::zeros(),
    };
    for field in fields {
        let s = field.sample(position_ned_m, time_s);
        total.velocity_ned_mps += s.velocity_ned_mps;
        total.jacobian_ned_per_s += s.jacobian_ned_per_s;
        total.time_rate_ned_mps2 += s.time_rate_ned_mps2;
    }
    total
}

impl WindField for WindModel {
    // A scenario's wind is this enum, sampled once per derivative: `inline` lets the compiler
    // weigh it for the derivative (as `AtmosphereModel::state`), and the `Sum` arm is out of
    // line so that the match stays small (the thesis run: 1.2 M fewer instructions of 296 M).
    #[inline]
    fn velocity_ned_mps(&self, position_ned_m: &Vector3<f64>, time_s: f64) -> Vector3<f64> {
        match self {
            Self::Still => Vector3::zeros(),
            Self::Uniform(m) => m.velocity_ned_mps(position_ned_m, time_s),
            Self::LogarithmicShear(m) => m.velocity_ned_mps(position_ned_m, time_s),
            Self::PowerLaw(m) => m.velocity_ned_mps(position_ned_m, time_s),
            Self::LinearGradient(m) => m.velocity_ned_mps(position_ned_m, time_s),
            Self::RayleighStep(m) => m.velocity_ned_mps(position_ned_m, time_s),
            Self::ShearLayer(m) => m.velocity_ned_mps(position_ned_m, time_s),
            Self::TabulatedProfile(m) => m.velocity_ned_mps(position_ned_m, time_s),
            Self::Dryden(m) => m.velocity_ned_mps(position_ned_m, time_s),
            Self::Sum(fields) => fields.iter().fold(Vector3::zeros(), |acc, f| {
                acc + f.velocity_ned_mps(position_ned_m, time_s)
            }),
        }
    }

    #[inline]
    fn sample(&self, position_ned_m: &Vector3<f64>, time_s: f64) -> WindSample {
        match self {
            Self::Still => WindSample {
                velocity_ned_mps: Vector3::zeros(),
                jacobian_ned_per_s: Matrix3::zeros(),
                time_rate_ned_mps2: Vector3::zeros(),
            },
            Self::Uniform(m) => m.sample(position_ned_m, time_s),
            Self::LogarithmicShear(m) => m.sample(position_ned_m, time_s),
            Self::PowerLaw(m) => m.sample(position_ned_m, time_s),
            Self::LinearGradient(m) => m.sample(position_ned_m, time_s),
            Self::RayleighStep(m) => m.sample(position_ned_m, time_s),
            Self::ShearLayer(m) => m.sample(position_ned_m, time_s),
            Self::TabulatedProfile(m) => m.sample(position_ned_m, time_s),
            Self::Dryden(m) => m.sample(position_ned_m, time_s),
            Self::Sum(fields) => sum_sample(fields, position_ned_m, time_s),
        }
    }

    /// The part's layer, its field prefixed with the variant (`ShearLayer.thickness_m`,
    /// `Sum[1].ShearLayer.thickness_m`, `Dryden.mean.…`); the thinnest part of a `Sum`.
    fn thinnest_layer(&self) -> Option<WindLayer> {
        let named = |name: &str, layer: Option<WindLayer>| {
            layer.map(|l| WindLayer {
                thickness_m: l.thickness_m,
                field: format!("{name}.{}", l.field),
            })
        };
        match self {
            Self::LinearGradient(m) => named("LinearGradient", m.thinnest_layer()),
            Self::ShearLayer(m) => named("ShearLayer", m.thinnest_layer()),
            Self::TabulatedProfile(m) => named("TabulatedProfile", m.thinnest_layer()),
            Self::Dryden(m) => named("Dryden.mean", m.spec().mean.thinnest_layer()),
            Self::Sum(fields) => fields
                .iter()
                .enumerate()
                .filter_map(|(i, f)| named(&format!("Sum[{i}]"), f.thinnest_layer()))
                .min_by(|a, b| a.thickness_m.total_cmp(&b.thickness_m)),
            Self::Still
            | Self::Uniform(_)
            | Self::LogarithmicShear(_)
            | Self::PowerLaw(_)
            | Self::RayleighStep(_) => None,
        }
    }

    /// The step of a `RayleighStep`; the mean field's surfaces for `Dryden` (its turbulence is
    /// continuous); the nearest of the parts' surfaces for `Sum`, with the jumps of parts whose
    /// surfaces cut the segment at the same point added. Every other model is continuous.
    fn first_discontinuity(
        &self,
        from_ned_m: &Vector3<f64>,
        to_ned_m: &Vector3<f64>,
        time_s: f64,
    ) -> Option<WindDiscontinuity> {
        match self {
            Self::RayleighStep(m) => m.first_discontinuity(from_ned_m, to_ned_m, time_s),
            Self::Dryden(m) => m.first_discontinuity(from_ned_m, to_ned_m, time_s),
            Self::Sum(fields) => {
                let mut first: Option<WindDiscontinuity> = None;
                for field in fields {
                    let Some(d) = field.first_discontinuity(from_ned_m, to_ned_m, time_s) else {
                        continue;
                    };
                    first = match first {
                        Some(f) if f.fraction < d.fraction => Some(f),
                        Some(f) if f.fraction == d.fraction => Some(WindDiscontinuity {
                            fraction: f.fraction,
                            jump_ned_mps: f.jump_ned_mps + d.jump_ned_mps,
                        }),
                        _ => Some(d),
                    };
                }
                first
            }
            Self::Still
            | Self::Uniform(_)
            | Self::LogarithmicShear(_)
            | Self::PowerLaw(_)
            | Self::LinearGradient(_)
            | Self::ShearLayer(_)
            | Self::TabulatedProfile(_) => None,
        }
    }
}

macro_rules! from_model {
    ($($variant:ident),*) => {
        $(impl From<$variant> for WindModel {
            fn from(model: $variant) -> Self {
                Self::$variant(model)
            }
        })*
    };
}
from_model!(
    Uniform,
    LogarithmicShear,
    PowerLaw,
    LinearGradient,
    RayleighStep,
    ShearLayer,
    TabulatedProfile
);

impl From<Dryden> for WindModel {
    fn from(model: Dryden) -> Self {
        Self::Dryden(Box::new(model))
    }
}

impl From<Isa1976> for AtmosphereModel {
    fn from(model: Isa1976) -> Self {
        Self::Isa1976(model)
    }
}
