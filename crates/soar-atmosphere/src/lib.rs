#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![warn(clippy::print_stdout, clippy::print_stderr)]

use nalgebra::{Matrix3, Vector3};

pub mod dryden;
pub mod error;
pub mod isa;
pub mod model;
pub mod profiles;
mod serde_util;

pub use dryden::{Dryden, DrydenSpec, TurbulenceIntensity};
pub use error::AtmosphereError;
pub use isa::{Isa1976, Isa1976Spec};
pub use model::{AtmosphereModel, WindModel};
pub use profiles::{
    LinearGradient, LinearGradientSpec, LogarithmicShear, LogarithmicShearSpec, PowerLaw,
    PowerLawSpec, RayleighStep, RayleighStepSpec, ReferenceWind, Roughness,
    SHEAR_LAYER_10_90_PER_THICKNESS, ShearLayer, ShearLayerSpec, Still, TabulatedProfile,
    TabulatedProfileSpec, Uniform, UniformSpec, downwind_unit_ned,
};

/// One foot in metres (exact, international foot).
pub const FOOT_M: f64 = 0.3048;

/// Thermodynamic state of the air at one altitude, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtmosphereState {
    /// Static temperature, K.
    pub temperature_k: f64,
    /// Static pressure, Pa.
    pub pressure_pa: f64,
    /// Density, kg/m³.
    pub density_kg_m3: f64,
    /// Speed of sound, m/s.
    pub speed_of_sound_mps: f64,
    /// Dynamic viscosity (Sutherland's law), Pa·s.
    pub dynamic_viscosity_pa_s: f64,
}

/// A model of the air's thermodynamic state as a function of geometric altitude.
///
/// Evaluation never fails: parameters are validated when a model is built, and altitudes outside
/// a model's valid range get the documented behaviour of that model.
pub trait Atmosphere: Send + Sync + std::fmt::Debug {
    /// The state at `altitude_m` (geometric, above mean sea level, m).
    fn state(&self, altitude_m: f64) -> AtmosphereState;
}

/// The wind at one point: the air's velocity and how it varies in space and time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindSample {
    /// Velocity of the air mass relative to the Earth, NED, m/s.
    pub velocity_ned_mps: Vector3<f64>,
    /// Spatial Jacobian `J[(i, j)] = ∂W_i/∂x_j` with both indices in NED, 1/s.
    /// Note `x_2` is *down*: a wind that grows with height has `∂W/∂x_2 < 0`.
    pub jacobian_ned_per_s: Matrix3<f64>,
    /// Local time derivative `∂W/∂t` at a fixed point, NED, m/s².
    pub time_rate_ned_mps2: Vector3<f64>,
}

/// A surface across which a wind field jumps, crossed on a straight segment between two positions
/// ([`WindField::first_discontinuity`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindDiscontinuity {
    /// Where the surface cuts the segment: 0 at its start, 1 at its end, from linear
    /// interpolation of the coordinate that defines the surface (height for a horizontal one).
    pub fraction: f64,
    /// The field just past the surface minus the field just before it, in the direction of
    /// travel from the segment's start to its end, NED, m/s.
    pub jump_ned_mps: Vector3<f64>,
}

/// The thinnest layer of a wind field: the smallest height interval over which its velocity
/// changes by a finite amount ([`WindField::thinnest_layer`]).
#[derive(Debug, Clone, PartialEq)]
pub struct WindLayer {
    /// Thickness of the layer, m.
    pub thickness_m: f64,
    /// The parameter that sets it, as a path below the wind field (`ShearLayer.thickness_m`,
    /// `Sum[1].ShearLayer.thickness_m`, `TabulatedProfile.heights_m[3]`).
    pub field: String,
}

/// A velocity field of the air mass over a flat Earth.
///
/// Positions are NED metres from the scenario origin, with the ground at `x_2 = 0` (so height
/// above ground is `-position_ned_m.z`). Evaluation never fails and never allocates.
///
/// **Discontinuities.** A field may jump across a surface (Rayleigh's two-layer wind,
/// [`RayleighStep`]). Its [`sample`](WindField::sample) Jacobian cannot hold the jump's delta
/// function, so a field with such surfaces reports them through
/// [`first_discontinuity`](WindField::first_discontinuity), and a model whose state is
/// air-relative applies the jump when it crosses one (soar-dynamics' `propagate_across_wind_jumps`;
/// docs/equations.md §4.4).
pub trait WindField: Send + Sync + std::fmt::Debug {
    /// The air's velocity, NED, m/s.
    fn velocity_ned_mps(&self, position_ned_m: &Vector3<f64>, time_s: f64) -> Vector3<f64>;

    /// The velocity together with its spatial Jacobian and time rate.
    fn sample(&self, position_ned_m: &Vector3<f64>, time_s: f64) -> WindSample;

    /// The first surface (nearest `from_ned_m`) across which the field jumps and which separates
    /// `from_ned_m` from `to_ned_m` at `time_s`: the two positions lie on different sides of it,
    /// judged by the same comparison the field's velocity uses. `None` when no such surface
    /// separates them.
    ///
    /// The default is `None`: a continuous field. [`RayleighStep`] reports its step, `Sum` and
    /// `Dryden` (in `WindModel`) the surfaces of their parts; every other model of this crate is
    /// continuous (`TabulatedProfile` and `LinearGradient` have kinks, not jumps).
    /// A segment that crosses a surface and comes back is not separated by it, so callers check
    /// segments short enough for the path to be nearly straight (one integrator interval).
    /// Never fails, never allocates.
    fn first_discontinuity(
        &self,
        from_ned_m: &Vector3<f64>,
        to_ned_m: &Vector3<f64>,
        time_s: f64,
    ) -> Option<WindDiscontinuity> {
        let _ = (from_ned_m, to_ned_m, time_s);
        None
    }

    /// The thinnest layer of the field, for checking it against an integrator's step: a layer
    /// thinner than one step's climb is stepped over by a fixed-step method as if absent
    /// (soar-scenario warns at load). `None` (the default) when the field has no such scale:
    /// uniform, still, and the log and power laws (whose smallest scale is their 3-ft floor
    /// height, continuous with the ground). Jumps are not layers: they are reported by
    /// [`first_discontinuity`](WindField::first_discontinuity) and crossed exactly.
    ///
    /// `ShearLayer`: its 10–90 % thickness `2·ln 9·δ`; `LinearGradient`: `top_height_m`, the
    /// sheared layer from the ground up; `TabulatedProfile`: the smallest spacing of two rows
    /// whose speed or direction differ; `Sum` and `Dryden`: the thinnest of their parts (the
    /// Dryden turbulence itself is continuous, its scale lengths ≥ 10 ft). Called once at load,
    /// so it may allocate.
    fn thinnest_layer(&self) -> Option<WindLayer> {
        None
    }

    /// The Jacobian `∂W_i/∂x_j` by central finite differences of
    /// [`velocity_ned_mps`](WindField::velocity_ned_mps) with step `step_m` along each NED axis.
    ///
    /// For **user-defined fields only**: every model in this crate gives its Jacobian
    /// analytically in [`sample`](WindField::sample). A user field without an analytic Jacobian
    /// may implement `sample` with [`sample_by_central_differences`](WindField::sample_by_central_differences).
    /// The truncation error is `O(step_m²)·|∂³W|`; across a kink of the field the result is the
    /// average of the one-sided slopes. Six field evaluations, no allocation.
    fn jacobian_by_central_differences(
        &self,
        position_ned_m: &Vector3<f64>,
        time_s: f64,
        step_m: f64,
    ) -> Matrix3<f64> {
        let mut jacobian = Matrix3::zeros();
        for j in 0..3 {
            let mut offset = Vector3::zeros();
            offset[j] = step_m;
            let plus = self.velocity_ned_mps(&(position_ned_m + offset), time_s);
            let minus = self.velocity_ned_mps(&(position_ned_m - offset), time_s);
            jacobian.set_column(j, &((plus - minus) / (2.0 * step_m)));
        }
        jacobian
    }

    /// A full [`WindSample`] from [`velocity_ned_mps`](WindField::velocity_ned_mps) alone:
    /// the Jacobian by [`jacobian_by_central_differences`](WindField::jacobian_by_central_differences)
    /// with `step_m`, and the time rate by a central difference with `step_s`.
    ///
    /// For **user-defined fields only** (see above); the models of this crate are analytic.
    fn sample_by_central_differences(
        &self,
        position_ned_m: &Vector3<f64>,
        time_s: f64,
        step_m: f64,
        step_s: f64,
    ) -> WindSample {
        let plus = self.velocity_ned_mps(position_ned_m, time_s + step_s);
        let minus = self.velocity_ned_mps(position_ned_m, time_s - step_s);
        WindSample {
            velocity_ned_mps: self.velocity_ned_mps(position_ned_m, time_s),
            jacobian_ned_per_s: self.jacobian_by_central_differences(
                position_ned_m,
                time_s,
                step_m,
            ),
            time_rate_ned_mps2: (plus - minus) / (2.0 * step_s),
        }
    }
}

/// Height above ground of an NED position, m (`h = −x_2`, ground at `x_2 = 0`).
#[must_use]
#[inline]
pub fn height_m(position_ned_m: &Vector3<f64>) -> f64 {
    -position_ned_m.z
}
