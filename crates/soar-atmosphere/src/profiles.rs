//! Steady wind fields: uniform wind and horizontal wind profiles that vary with height only.
//!
//! **Direction convention.** Every horizontal model has a `from_deg` field: the meteorological
//! direction the wind blows *from*, in degrees clockwise from north. The air moves towards
//! `from_deg + 180°`, so with speed `U ≥ 0`
//!
//! ```text
//! W_ned = −U · (cos from, sin from, 0)
//! ```
//!
//! (`from_deg = 270` is a westerly: the air moves east, `W = (0, U, 0)`). The thesis seed
//! (§4.1: "the wind is blowing from the positive side of the East axis") is `from_deg = 90`.
//!
//! **Height.** `h = −x_2` (ground at `x_2 = 0`). A profile `W(h) = s(h)·d` with the downwind unit
//! vector `d` has the Jacobian `∂W_i/∂x_2 = −d_i·ds/dh`, all other entries zero, and no time rate.

use std::f64::consts::PI;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{finite, non_negative, positive};
use crate::serde_util::plain_option;
use crate::{
    AtmosphereError, FOOT_M, WindDiscontinuity, WindField, WindLayer, WindSample, height_m,
};

/// The downwind unit vector (where the air goes) for a meteorological `from_deg`, NED.
#[must_use]
pub fn downwind_unit_ned(from_deg: f64) -> Vector3<f64> {
    let from_rad = from_deg.to_radians();
    Vector3::new(-from_rad.cos(), -from_rad.sin(), 0.0)
}

/// A sample of a horizontal profile with speed `s` and `ds/dh` along downwind unit `d`.
// Inlined (as are the profiles' `sample` and `speed_and_gradient`) so that a caller in another
// crate sees the eight zeros of the Jacobian and the zero time rate, and drops their arithmetic.
#[inline]
fn horizontal_sample(downwind: &Vector3<f64>, speed_mps: f64, dspeed_dh_per_s: f64) -> WindSample {
    let mut jacobian = Matrix3::zeros();
    jacobian.set_column(2, &(-dspeed_dh_per_s * downwind));
    WindSample {
        velocity_ned_mps: speed_mps * downwind,
        jacobian_ned_per_s: jacobian,
        time_rate_ned_mps2: Vector3::zeros(),
    }
}

/// Implements [`WindField`] for a type with `fn speed_and_gradient(&self, h) -> (s, ds/dh)` and
/// a `downwind: Vector3<f64>` field.
macro_rules! horizontal_wind_field {
    ($model:ty) => {
        horizontal_wind_field!($model, |_m: &$model| None);
    };
    ($model:ty, $layer:expr) => {
        impl WindField for $model {
            fn thinnest_layer(&self) -> Option<WindLayer> {
                ($layer)(self)
            }

            #[inline]
            fn velocity_ned_mps(
                &self,
                position_ned_m: &Vector3<f64>,
                _time_s: f64,
            ) -> Vector3<f64> {
                self.speed_and_gradient(height_m(position_ned_m)).0 * self.downwind
            }

            #[inline]
            fn sample(&self, position_ned_m: &Vector3<f64>, _time_s: f64) -> WindSample {
                let (speed_mps, gradient_per_s) = self.speed_and_gradient(height_m(position_ned_m));
                horizontal_sample(&self.downwind, speed_mps, gradient_per_s)
            }
        }
    };
}

/// Implements serde conversions for a model stored as `{ spec, derived… }`.
macro_rules! spec_conversions {
    ($model:ty, $spec:ty) => {
        impl TryFrom<$spec> for $model {
            type Error = AtmosphereError;
            fn try_from(spec: $spec) -> Result<Self, Self::Error> {
                Self::new(spec)
            }
        }

        impl From<$model> for $spec {
            fn from(model: $model) -> Self {
                model.spec
            }
        }

        impl $model {
            /// The parameters this model was built from.
            #[must_use]
            pub fn spec(&self) -> &$spec {
                &self.spec
            }
        }
    };
}

fn direction(field: &str, from_deg: f64) -> Result<Vector3<f64>, AtmosphereError> {
    Ok(downwind_unit_ned(finite(field, from_deg)?))
}

// ---------------------------------------------------------------------------------------------

/// No wind anywhere, ever.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Still;

impl WindField for Still {
    fn velocity_ned_mps(&self, _position_ned_m: &Vector3<f64>, _time_s: f64) -> Vector3<f64> {
        Vector3::zeros()
    }

    fn sample(&self, _position_ned_m: &Vector3<f64>, _time_s: f64) -> WindSample {
        WindSample {
            velocity_ned_mps: Vector3::zeros(),
            jacobian_ned_per_s: Matrix3::zeros(),
            time_rate_ned_mps2: Vector3::zeros(),
        }
    }
}

// ---------------------------------------------------------------------------------------------

/// Parameters of [`Uniform`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UniformSpec {
    /// Wind speed, m/s (≥ 0).
    pub speed_mps: f64,
    /// Direction the wind blows from, degrees clockwise from north.
    pub from_deg: f64,
}

/// The same wind everywhere: `W = U·d`. By Galilean invariance it cannot sustain soaring.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "UniformSpec", into = "UniformSpec")]
pub struct Uniform {
    spec: UniformSpec,
    downwind: Vector3<f64>,
}

impl Uniform {
    /// Validates `spec`: finite speed ≥ 0, finite direction.
    pub fn new(spec: UniformSpec) -> Result<Self, AtmosphereError> {
        non_negative("uniform.speed_mps", spec.speed_mps)?;
        let downwind = direction("uniform.from_deg", spec.from_deg)?;
        Ok(Self { spec, downwind })
    }

    /// Wind speed (m/s) and dW/dh (1/s, zero) at any height.
    #[must_use]
    #[inline]
    pub fn speed_and_gradient(&self, _height_m: f64) -> (f64, f64) {
        (self.spec.speed_mps, 0.0)
    }
}
spec_conversions!(Uniform, UniformSpec);
horizontal_wind_field!(Uniform);

// ---------------------------------------------------------------------------------------------

/// Lowest height of the MIL-F-8785C logarithmic profile, 3 ft (MIL-F-8785C §3.7.3.1 / Fig. 10,
/// quoted by the thesis seed §3.2.2.1: "3 ft < h < 1000 ft").
pub const LOG_SHEAR_FLOOR_M: f64 = 3.0 * FOOT_M;
/// Reference height of the MIL-F-8785C profile, 20 ft.
pub const LOG_SHEAR_REFERENCE_HEIGHT_M: f64 = 20.0 * FOOT_M;

/// Surface roughness length z0 of [`LogarithmicShear`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum Roughness {
    /// z0 = 0.15 ft, Category C (terminal) flight phases (MIL-F-8785C §3.7.3.1; thesis seed
    /// §3.2.2.1). The default, because the thesis uses it.
    #[default]
    CategoryC,
    /// z0 = 2.0 ft, all other flight phases (MIL-F-8785C §3.7.3.1).
    Other,
    /// An explicit roughness length (0 < z0 < 20 ft).
    Explicit {
        /// Roughness length, m.
        z0_m: f64,
    },
}

impl Roughness {
    /// The roughness length z0, m.
    #[must_use]
    pub fn z0_m(&self) -> f64 {
        match self {
            Self::CategoryC => 0.15 * FOOT_M,
            Self::Other => 2.0 * FOOT_M,
            Self::Explicit { z0_m } => *z0_m,
        }
    }
}

/// "Speed S at height H": the log profile through one measured point.
///
/// Deserialises from `(speed_mps: 9.144, height_m: 76.2)` or the bare pair `(9.144, 76.2)`
/// (speed first); serialises to the named form. A misspelt field is named in the error
/// (`unknown field `sped_mps`, expected `speed_mps` or `height_m``), not hidden behind "did not
/// match any variant".
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ReferenceWind {
    /// Wind speed at `height_m`, m/s (≥ 0).
    pub speed_mps: f64,
    /// Height of the measurement above ground, m (≥ 3 ft and > z0).
    pub height_m: f64,
}

/// The named file form of [`ReferenceWind`], with serde's own unknown-field message.
#[derive(Deserialize)]
#[serde(rename = "ReferenceWind", deny_unknown_fields)]
struct NamedReferenceWind {
    speed_mps: f64,
    height_m: f64,
}

impl<'de> Deserialize<'de> for ReferenceWind {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct FormVisitor;

        impl<'de> serde::de::Visitor<'de> for FormVisitor {
            type Value = ReferenceWind;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("(speed_mps: …, height_m: …) or the pair (speed_mps, height_m)")
            }

            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<Self::Value, A::Error> {
                let named = NamedReferenceWind::deserialize(
                    serde::de::value::MapAccessDeserializer::new(map),
                )?;
                Ok(ReferenceWind {
                    speed_mps: named.speed_mps,
                    height_m: named.height_m,
                })
            }

            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Self::Value, A::Error> {
                let missing = |i| serde::de::Error::invalid_length(i, &self);
                let speed_mps = seq.next_element()?.ok_or_else(|| missing(0))?;
                let height_m = seq.next_element()?.ok_or_else(|| missing(1))?;
                if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                    return Err(serde::de::Error::invalid_length(3, &self));
                }
                Ok(ReferenceWind {
                    speed_mps,
                    height_m,
                })
            }
        }

        deserializer.deserialize_any(FormVisitor)
    }
}

/// Parameters of [`LogarithmicShear`]: exactly one of `w20_mps` and `reference`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogarithmicShearSpec {
    /// Wind speed at 20 ft (6.096 m), m/s.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "plain_option"
    )]
    pub w20_mps: Option<f64>,
    /// Alternatively, one measured point of the profile (the thesis: 30 ft/s at 250 ft).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "plain_option"
    )]
    pub reference: Option<ReferenceWind>,
    /// Roughness length (default [`Roughness::CategoryC`]).
    #[serde(default)]
    pub roughness: Roughness,
    /// Direction the wind blows from, degrees clockwise from north.
    pub from_deg: f64,
}

/// The MIL-F-8785C logarithmic mean-wind profile (§3.7.3.1; thesis seed eq. 8):
///
/// ```text
/// W(h) = W20 · ln(h/z0) / ln(20 ft / z0)            for h ≥ h_f = max(3 ft, z0)
/// W(h) = W(h_f) · h / h_f                           for 0 < h < h_f
/// W(h) = 0                                          for h ≤ 0
/// ```
///
/// The specification's range is 3–1000 ft. Below 3 ft the 3-ft value is scaled linearly to zero
/// at the ground (assumed, lead's decision: continuous, non-negative, no NaN, and the gradient is
/// the derivative of the value). Above 1000 ft the log law is continued.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LogarithmicShearSpec", into = "LogarithmicShearSpec")]
pub struct LogarithmicShear {
    spec: LogarithmicShearSpec,
    downwind: Vector3<f64>,
    w20_mps: f64,
    z0_m: f64,
    /// W20 / ln(20 ft / z0), m/s.
    scale_mps: f64,
    floor_m: f64,
    floor_speed_mps: f64,
}

impl LogarithmicShear {
    /// Validates `spec`: exactly one of `w20_mps` (finite, ≥ 0) and `reference` (speed finite
    /// ≥ 0, height ≥ 3 ft and > z0); 0 < z0 < 20 ft; finite direction.
    pub fn new(spec: LogarithmicShearSpec) -> Result<Self, AtmosphereError> {
        let z0_m = spec.roughness.z0_m();
        if !(z0_m.is_finite() && z0_m > 0.0 && z0_m < LOG_SHEAR_REFERENCE_HEIGHT_M) {
            return Err(AtmosphereError::parameter(
                "logarithmic_shear.roughness.z0_m",
                "a roughness length > 0 and < 20 ft (6.096 m)",
                z0_m,
            ));
        }
        let ln_20 = (LOG_SHEAR_REFERENCE_HEIGHT_M / z0_m).ln();
        let w20_mps = match (spec.w20_mps, spec.reference) {
            (Some(w20), None) => non_negative("logarithmic_shear.w20_mps", w20)?,
            (None, Some(reference)) => {
                let speed =
                    non_negative("logarithmic_shear.reference.speed_mps", reference.speed_mps)?;
                let height = reference.height_m;
                if !(height.is_finite() && height >= LOG_SHEAR_FLOOR_M && height > z0_m) {
                    return Err(AtmosphereError::parameter(
                        "logarithmic_shear.reference.height_m",
                        "a height >= 3 ft (0.9144 m) and above the roughness length",
                        height,
                    ));
                }
                speed * ln_20 / (height / z0_m).ln()
            }
            _ => {
                return Err(AtmosphereError::InvalidSpecification {
                    field: "logarithmic_shear.w20_mps".into(),
                    expected: "exactly one of `w20_mps` and `reference`",
                });
            }
        };
        let downwind = direction("logarithmic_shear.from_deg", spec.from_deg)?;
        let scale_mps = w20_mps / ln_20;
        let floor_m = LOG_SHEAR_FLOOR_M.max(z0_m);
        Ok(Self {
            spec,
            downwind,
            w20_mps,
            z0_m,
            scale_mps,
            floor_m,
            floor_speed_mps: scale_mps * (floor_m / z0_m).ln(),
        })
    }

    /// The thesis seed's profile (§4.1): 30 ft/s at 250 ft, Category C, from `from_deg`
    /// (the thesis' own wind is from the east, `from_deg = 90`).
    ///
    /// The seed is not self-consistent about W20: §3.2.2.1 calls W20 "the assumed wind speed at
    /// 20 ft (10 ft/s)", Figure 3.31 is drawn for W20 = 20 ft/s, and §4.1 states 30 ft/s at
    /// 250 ft. The results of §4 use the last, which is what this constructor builds
    /// (W20 = 19.786 ft/s = 6.031 m/s).
    pub fn thesis(from_deg: f64) -> Result<Self, AtmosphereError> {
        Self::new(LogarithmicShearSpec {
            w20_mps: None,
            reference: Some(ReferenceWind {
                speed_mps: 30.0 * FOOT_M,
                height_m: 250.0 * FOOT_M,
            }),
            roughness: Roughness::CategoryC,
            from_deg,
        })
    }

    /// The wind speed at 20 ft, m/s (given, or derived from the reference point).
    #[must_use]
    pub fn w20_mps(&self) -> f64 {
        self.w20_mps
    }

    /// The roughness length, m.
    #[must_use]
    pub fn z0_m(&self) -> f64 {
        self.z0_m
    }

    /// Wind speed (m/s) and its height derivative dW/dh (1/s) at height `height_m`.
    #[must_use]
    #[inline]
    pub fn speed_and_gradient(&self, height_m: f64) -> (f64, f64) {
        if height_m >= self.floor_m {
            (
                self.scale_mps * (height_m / self.z0_m).ln(),
                self.scale_mps / height_m,
            )
        } else if height_m > 0.0 {
            let slope = self.floor_speed_mps / self.floor_m;
            (slope * height_m, slope)
        } else {
            (0.0, 0.0)
        }
    }
}
spec_conversions!(LogarithmicShear, LogarithmicShearSpec);
horizontal_wind_field!(LogarithmicShear);

// ---------------------------------------------------------------------------------------------

/// Parameters of [`PowerLaw`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowerLawSpec {
    /// Wind speed at `reference_height_m`, m/s (≥ 0).
    pub reference_speed_mps: f64,
    /// Reference height, m (> 0).
    pub reference_height_m: f64,
    /// Exponent p (> 0; 1/7 is the classic open-terrain value).
    pub exponent: f64,
    /// Height below which the profile is linear to zero at the ground, m (> 0; default 3 ft).
    #[serde(default = "default_power_floor_m")]
    pub floor_height_m: f64,
    /// Direction the wind blows from, degrees clockwise from north.
    pub from_deg: f64,
}

fn default_power_floor_m() -> f64 {
    LOG_SHEAR_FLOOR_M
}

/// The power-law profile `W(h) = Wref·(h/href)^p` for `h ≥ h_f`, `W(h_f)·h/h_f` for
/// `0 < h < h_f`, and 0 at and below the ground.
///
/// The floor `h_f` (default 3 ft, assumed, the same as the MIL-F-8785C log profile) removes the
/// infinite gradient of `h^p` (p < 1) at the ground; the value is continuous there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PowerLawSpec", into = "PowerLawSpec")]
pub struct PowerLaw {
    spec: PowerLawSpec,
    downwind: Vector3<f64>,
    floor_speed_mps: f64,
}

impl PowerLaw {
    /// Validates `spec`: finite speed ≥ 0, reference height > 0, exponent > 0, floor > 0.
    pub fn new(spec: PowerLawSpec) -> Result<Self, AtmosphereError> {
        non_negative("power_law.reference_speed_mps", spec.reference_speed_mps)?;
        positive("power_law.reference_height_m", spec.reference_height_m)?;
        positive("power_law.exponent", spec.exponent)?;
        positive("power_law.floor_height_m", spec.floor_height_m)?;
        let downwind = direction("power_law.from_deg", spec.from_deg)?;
        let floor_speed_mps = spec.reference_speed_mps
            * (spec.floor_height_m / spec.reference_height_m).powf(spec.exponent);
        Ok(Self {
            spec,
            downwind,
            floor_speed_mps,
        })
    }

    /// Wind speed (m/s) and dW/dh (1/s) at height `height_m`.
    #[must_use]
    #[inline]
    pub fn speed_and_gradient(&self, height_m: f64) -> (f64, f64) {
        let s = &self.spec;
        if height_m >= s.floor_height_m {
            let speed = s.reference_speed_mps * (height_m / s.reference_height_m).powf(s.exponent);
            (speed, s.exponent * speed / height_m)
        } else if height_m > 0.0 {
            let slope = self.floor_speed_mps / s.floor_height_m;
            (slope * height_m, slope)
        } else {
            (0.0, 0.0)
        }
    }
}
spec_conversions!(PowerLaw, PowerLawSpec);
horizontal_wind_field!(PowerLaw);

// ---------------------------------------------------------------------------------------------

/// Parameters of [`LinearGradient`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearGradientSpec {
    /// Wind speed at the ground, W0, m/s.
    pub ground_speed_mps: f64,
    /// Gradient k = dW/dh, 1/s.
    pub gradient_per_s: f64,
    /// Top of the sheared layer, m (> 0); the wind is constant above it.
    pub top_height_m: f64,
    /// Direction the wind blows from, degrees clockwise from north.
    pub from_deg: f64,
}

/// `W(h) = W0 + k·clamp(h, 0, h_top)`: a linear gradient from the ground to the top of the layer,
/// constant above it and (held at W0) below the ground. A negative speed blows towards `from_deg`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LinearGradientSpec", into = "LinearGradientSpec")]
pub struct LinearGradient {
    spec: LinearGradientSpec,
    downwind: Vector3<f64>,
}

impl LinearGradient {
    /// Validates `spec`: finite speed and gradient, top height > 0, finite direction.
    pub fn new(spec: LinearGradientSpec) -> Result<Self, AtmosphereError> {
        finite("linear_gradient.ground_speed_mps", spec.ground_speed_mps)?;
        finite("linear_gradient.gradient_per_s", spec.gradient_per_s)?;
        positive("linear_gradient.top_height_m", spec.top_height_m)?;
        let downwind = direction("linear_gradient.from_deg", spec.from_deg)?;
        Ok(Self { spec, downwind })
    }

    /// Wind speed (m/s) and dW/dh (1/s) at height `height_m`.
    #[must_use]
    #[inline]
    pub fn speed_and_gradient(&self, height_m: f64) -> (f64, f64) {
        let s = &self.spec;
        let gradient = if height_m > 0.0 && height_m < s.top_height_m {
            s.gradient_per_s
        } else {
            0.0
        };
        (
            s.ground_speed_mps + s.gradient_per_s * height_m.clamp(0.0, s.top_height_m),
            gradient,
        )
    }
}
spec_conversions!(LinearGradient, LinearGradientSpec);
horizontal_wind_field!(LinearGradient, |m: &LinearGradient| (m.spec.gradient_per_s
    != 0.0)
    .then(|| WindLayer {
        thickness_m: m.spec.top_height_m,
        field: "top_height_m".into(),
    }));

// ---------------------------------------------------------------------------------------------

/// Parameters of [`RayleighStep`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RayleighStepSpec {
    /// Wind speed below the step, m/s.
    pub lower_speed_mps: f64,
    /// Wind speed at and above the step, m/s.
    pub upper_speed_mps: f64,
    /// Height of the step, m.
    pub step_height_m: f64,
    /// Direction the wind blows from, degrees clockwise from north.
    pub from_deg: f64,
}

/// Lord Rayleigh's two-layer wind (Rayleigh, *The soaring of birds*, Nature 27, 1883): uniform
/// `W_lower` below `h0`, uniform `W_upper` at and above it.
///
/// The Jacobian is zero everywhere it exists; the step's delta function is not represented.
/// Instead the step is reported by [`WindField::first_discontinuity`], and the dynamics apply
/// the jump when a flight crosses it: the Earth-relative velocity is continuous, the air-relative
/// one changes by `−ΔW` (docs/equations.md §4.4). Use [`ShearLayer`] with a small thickness for
/// a smooth version.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RayleighStepSpec", into = "RayleighStepSpec")]
pub struct RayleighStep {
    spec: RayleighStepSpec,
    downwind: Vector3<f64>,
}

impl RayleighStep {
    /// Validates `spec`: all fields finite.
    pub fn new(spec: RayleighStepSpec) -> Result<Self, AtmosphereError> {
        finite("rayleigh_step.lower_speed_mps", spec.lower_speed_mps)?;
        finite("rayleigh_step.upper_speed_mps", spec.upper_speed_mps)?;
        finite("rayleigh_step.step_height_m", spec.step_height_m)?;
        let downwind = direction("rayleigh_step.from_deg", spec.from_deg)?;
        Ok(Self { spec, downwind })
    }

    /// Wind speed (m/s) and dW/dh (1/s, zero) at height `height_m`.
    #[must_use]
    #[inline]
    pub fn speed_and_gradient(&self, height_m: f64) -> (f64, f64) {
        let s = &self.spec;
        if height_m >= s.step_height_m {
            (s.upper_speed_mps, 0.0)
        } else {
            (s.lower_speed_mps, 0.0)
        }
    }
}
spec_conversions!(RayleighStep, RayleighStepSpec);

impl WindField for RayleighStep {
    fn velocity_ned_mps(&self, position_ned_m: &Vector3<f64>, _time_s: f64) -> Vector3<f64> {
        self.speed_and_gradient(height_m(position_ned_m)).0 * self.downwind
    }

    fn sample(&self, position_ned_m: &Vector3<f64>, _time_s: f64) -> WindSample {
        let (speed_mps, gradient_per_s) = self.speed_and_gradient(height_m(position_ned_m));
        horizontal_sample(&self.downwind, speed_mps, gradient_per_s)
    }

    /// The step at `step_height_m` when the two heights lie on different sides of it (the upper
    /// side includes the step height itself, as in the velocity); the fraction is the linear
    /// interpolation `(h0 − h_from)/(h_to − h_from)`. `None` when the two speeds are equal or a
    /// height is not finite.
    fn first_discontinuity(
        &self,
        from_ned_m: &Vector3<f64>,
        to_ned_m: &Vector3<f64>,
        _time_s: f64,
    ) -> Option<WindDiscontinuity> {
        let s = &self.spec;
        let (h_from, h_to) = (height_m(from_ned_m), height_m(to_ned_m));
        if !(h_from.is_finite() && h_to.is_finite()) || s.upper_speed_mps == s.lower_speed_mps {
            return None;
        }
        let (above_from, above_to) = (h_from >= s.step_height_m, h_to >= s.step_height_m);
        if above_from == above_to {
            return None;
        }
        // The sides differ, so h_to ≠ h_from.
        let fraction = ((s.step_height_m - h_from) / (h_to - h_from)).clamp(0.0, 1.0);
        let step_mps = s.upper_speed_mps - s.lower_speed_mps;
        let signed_mps = if above_to { step_mps } else { -step_mps };
        Some(WindDiscontinuity {
            fraction,
            jump_ned_mps: signed_mps * self.downwind,
        })
    }
}

// ---------------------------------------------------------------------------------------------

/// Parameters of [`ShearLayer`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearLayerSpec {
    /// Wind speed far below the layer, W0, m/s.
    pub base_speed_mps: f64,
    /// Speed difference across the layer, ΔW, m/s.
    pub speed_difference_mps: f64,
    /// Height of the layer's centre, h0, m.
    pub center_height_m: f64,
    /// Thickness scale δ, m (> 0); the 10–90 % thickness is `2·ln 9·δ ≈ 4.39·δ`.
    pub thickness_m: f64,
    /// Direction the wind blows from, degrees clockwise from north.
    pub from_deg: f64,
}

/// A smooth (logistic) shear layer, `W(h) = W0 + ΔW/(1 + exp(−(h − h0)/δ))`, the standard
/// profile of shear-layer soaring studies (e.g. Sachs, *Minimum shear wind strength required for
/// dynamic soaring of albatrosses*, Ibis 147, 2005; Bousquet et al., 2017). Evaluated for all
/// heights, also below the ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ShearLayerSpec", into = "ShearLayerSpec")]
pub struct ShearLayer {
    spec: ShearLayerSpec,
    downwind: Vector3<f64>,
}

impl ShearLayer {
    /// Validates `spec`: finite speeds and centre, thickness > 0, finite direction.
    pub fn new(spec: ShearLayerSpec) -> Result<Self, AtmosphereError> {
        finite("shear_layer.base_speed_mps", spec.base_speed_mps)?;
        finite(
            "shear_layer.speed_difference_mps",
            spec.speed_difference_mps,
        )?;
        finite("shear_layer.center_height_m", spec.center_height_m)?;
        positive("shear_layer.thickness_m", spec.thickness_m)?;
        let downwind = direction("shear_layer.from_deg", spec.from_deg)?;
        Ok(Self { spec, downwind })
    }

    /// Wind speed (m/s) and dW/dh (1/s) at height `height_m`.
    #[must_use]
    #[inline]
    pub fn speed_and_gradient(&self, height_m: f64) -> (f64, f64) {
        let s = &self.spec;
        // exp overflows to +inf far below the layer, giving σ = 0 and σ(1 − σ) = 0: no NaN.
        let logistic = 1.0 / (1.0 + (-(height_m - s.center_height_m) / s.thickness_m).exp());
        (
            s.base_speed_mps + s.speed_difference_mps * logistic,
            s.speed_difference_mps * logistic * (1.0 - logistic) / s.thickness_m,
        )
    }
}
spec_conversions!(ShearLayer, ShearLayerSpec);
horizontal_wind_field!(ShearLayer, |m: &ShearLayer| (m.spec.speed_difference_mps
    != 0.0)
    .then(|| WindLayer {
        thickness_m: SHEAR_LAYER_10_90_PER_THICKNESS * m.spec.thickness_m,
        field: "thickness_m".into(),
    }));

/// The 10–90 % thickness of a logistic layer per unit δ: σ(x) = 0.1 and 0.9 at x = ∓ln 9, so
/// `2·ln 9 = 4.394`.
pub const SHEAR_LAYER_10_90_PER_THICKNESS: f64 = 2.0 * 2.197_224_577_336_219_6;

// ---------------------------------------------------------------------------------------------

/// Parameters of [`TabulatedProfile`]: three columns of equal length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TabulatedProfileSpec {
    /// Heights above ground, m, finite and strictly increasing (at least one).
    pub heights_m: Vec<f64>,
    /// Wind speeds at those heights, m/s, finite and ≥ 0.
    pub speeds_mps: Vec<f64>,
    /// Directions the wind blows from at those heights, degrees clockwise from north.
    pub from_deg: Vec<f64>,
}

/// Wind speed and direction versus height from data (a mast, a sounding), interpolated linearly
/// in height. Directions are interpolated along the shorter arc (350° → 10° passes north).
/// Below the first and above the last height the end values are held (zero gradient).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TabulatedProfileSpec", into = "TabulatedProfileSpec")]
pub struct TabulatedProfile {
    spec: TabulatedProfileSpec,
    /// Unwrapped `from` directions, rad (successive differences within ±π).
    from_rad: Vec<f64>,
}

impl TabulatedProfile {
    /// Validates `spec`: equal, non-zero lengths; finite, strictly increasing heights; finite
    /// speeds ≥ 0; finite directions.
    pub fn new(spec: TabulatedProfileSpec) -> Result<Self, AtmosphereError> {
        let n = spec.heights_m.len();
        if n == 0 {
            return Err(AtmosphereError::InvalidTable {
                field: "tabulated_profile.heights_m".into(),
                expected: "at least one row".into(),
            });
        }
        if spec.speeds_mps.len() != n || spec.from_deg.len() != n {
            return Err(AtmosphereError::InvalidTable {
                field: "tabulated_profile".into(),
                expected: format!(
                    "heights_m, speeds_mps and from_deg of equal length (got {}, {}, {})",
                    n,
                    spec.speeds_mps.len(),
                    spec.from_deg.len()
                ),
            });
        }
        for (i, &h) in spec.heights_m.iter().enumerate() {
            finite(&format!("tabulated_profile.heights_m[{i}]"), h)?;
            if i > 0 && h <= spec.heights_m[i - 1] {
                return Err(AtmosphereError::InvalidTable {
                    field: format!("tabulated_profile.heights_m[{i}]"),
                    expected: format!(
                        "strictly increasing heights (got {h} after {})",
                        spec.heights_m[i - 1]
                    ),
                });
            }
        }
        for (i, &s) in spec.speeds_mps.iter().enumerate() {
            non_negative(&format!("tabulated_profile.speeds_mps[{i}]"), s)?;
        }
        let mut from_rad: Vec<f64> = Vec::with_capacity(n);
        for (i, &d) in spec.from_deg.iter().enumerate() {
            let raw = finite(&format!("tabulated_profile.from_deg[{i}]"), d)?.to_radians();
            let unwrapped = match from_rad.last() {
                Some(&previous) => {
                    let delta = (raw - previous + PI).rem_euclid(2.0 * PI) - PI;
                    previous + delta
                }
                None => raw,
            };
            from_rad.push(unwrapped);
        }
        Ok(Self { spec, from_rad })
    }

    /// Speed (m/s), its height derivative (1/s), `from` direction (rad) and its height
    /// derivative (rad/m) at `height_m`.
    fn interpolate(&self, height_m: f64) -> (f64, f64, f64, f64) {
        let h = &self.spec.heights_m;
        let s = &self.spec.speeds_mps;
        let d = &self.from_rad;
        let last = h.len() - 1;
        // NaN heights fall through to the first row (partition_point of NaN is 0).
        if h.len() == 1 || height_m.is_nan() || height_m <= h[0] {
            return (s[0], 0.0, d[0], 0.0);
        }
        if height_m >= h[last] {
            return (s[last], 0.0, d[last], 0.0);
        }
        // h[0] < height < h[last]: the segment [i-1, i] with h[i-1] <= height < h[i].
        let i = h.partition_point(|&x| x <= height_m);
        let span = h[i] - h[i - 1];
        let f = (height_m - h[i - 1]) / span;
        let ds = (s[i] - s[i - 1]) / span;
        let dd = (d[i] - d[i - 1]) / span;
        (
            s[i - 1] + f * (s[i] - s[i - 1]),
            ds,
            d[i - 1] + f * (d[i] - d[i - 1]),
            dd,
        )
    }
}

impl TryFrom<TabulatedProfileSpec> for TabulatedProfile {
    type Error = AtmosphereError;
    fn try_from(spec: TabulatedProfileSpec) -> Result<Self, Self::Error> {
        Self::new(spec)
    }
}

impl From<TabulatedProfile> for TabulatedProfileSpec {
    fn from(model: TabulatedProfile) -> Self {
        model.spec
    }
}

impl TabulatedProfile {
    /// The parameters this model was built from.
    #[must_use]
    pub fn spec(&self) -> &TabulatedProfileSpec {
        &self.spec
    }
}

impl WindField for TabulatedProfile {
    fn thinnest_layer(&self) -> Option<WindLayer> {
        let h = &self.spec.heights_m;
        (1..h.len())
            .filter(|&i| {
                self.spec.speeds_mps[i] != self.spec.speeds_mps[i - 1]
                    || self.from_rad[i] != self.from_rad[i - 1]
            })
            .map(|i| (h[i] - h[i - 1], i))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(thickness_m, i)| WindLayer {
                thickness_m,
                field: format!("heights_m[{i}]"),
            })
    }

    fn velocity_ned_mps(&self, position_ned_m: &Vector3<f64>, _time_s: f64) -> Vector3<f64> {
        let (speed, _, from_rad, _) = self.interpolate(height_m(position_ned_m));
        -speed * Vector3::new(from_rad.cos(), from_rad.sin(), 0.0)
    }

    fn sample(&self, position_ned_m: &Vector3<f64>, _time_s: f64) -> WindSample {
        let (speed, dspeed, from_rad, dfrom) = self.interpolate(height_m(position_ned_m));
        let (sin, cos) = from_rad.sin_cos();
        let velocity = -speed * Vector3::new(cos, sin, 0.0);
        // dW/dh = −s'·(cos, sin) − s·θ'·(−sin, cos); ∂/∂x_2 = −d/dh.
        let dw_dh =
            -dspeed * Vector3::new(cos, sin, 0.0) - speed * dfrom * Vector3::new(-sin, cos, 0.0);
        let mut jacobian = Matrix3::zeros();
        jacobian.set_column(2, &(-dw_dh));
        WindSample {
            velocity_ned_mps: velocity,
            jacobian_ned_per_s: jacobian,
            time_rate_ned_mps2: Vector3::zeros(),
        }
    }
}
