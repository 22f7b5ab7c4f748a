#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![warn(clippy::print_stdout, clippy::print_stderr)]

use nalgebra::Vector3;

mod airframe;
pub mod axes;
mod error;
mod hybrid;
mod linear;
mod polar;
mod table;
pub mod text_file;

pub use airframe::{
    AeroModelSpec, AirframeFile, AnyAeroModel, DragPolarModelSpec, InertiaData, MassData,
    PolarModel, PropulsionData, load_airframe,
};
pub use error::AeroError;
pub use hybrid::{
    ControlSetSpec, ControlTablesSpec, DynamicTablesSpec, HybridGeometrySpec, HybridTableModel,
    HybridTableSpec, HybridTablesSpec, MAX_DISTINCT_AXES, RateTablesSpec, StaticSetSpec,
    StaticTablesSpec, VlmValiditySpec, ZERO_CONSISTENCY_TOLERANCE,
};
pub use linear::{
    DerivativeSet, ReferenceGeometrySpec, StabilityDerivativeModel, StabilityDerivativesSpec,
    StallSpec,
};
pub use polar::{DragPolar, DragPolarSpec, InducedDrag};
pub use table::{Axis, AxisSpec, AxisUnit, NestedValues, OutOfRange, Table, TableSpec, ValueUnit};
pub use text_file::{MAX_TEXT_FILE_BYTES, read_regular_text_file, read_text_file};

/// One foot, m (exact; defined once, in soar-atmosphere).
pub use soar_atmosphere::FOOT_M;
/// One inch, m (exact).
pub const INCH_M: f64 = 0.0254;
/// One pound-force, N (exact: 0.45359237 kg × 9.80665 m/s²).
pub const POUND_FORCE_N: f64 = 4.448_221_615_260_5;
/// One slug, kg (1 lbf·s²/ft).
pub const SLUG_KG: f64 = 14.593_902_94;
/// One slug·ft², kg·m².
pub const SLUG_FT2_KGM2: f64 = 1.355_817_95;

/// Below this airspeed the non-dimensional rates p·b/2V, q·c̄/2V, r·b/2V are faded linearly to
/// zero at V = 0 instead of dividing by V (assumed, because 0.5 m/s is far below any flying
/// speed of the airframes here — stall is near 10 m/s — so flight results are unaffected while
/// V → 0 stays finite).
pub const RATE_FADE_AIRSPEED_MPS: f64 = 0.5;

/// Non-dimensional rate `rate·length/(2V)`, faded linearly to zero below
/// [`RATE_FADE_AIRSPEED_MPS`]: for V < V₀ it is `rate·length·V/(2V₀²)`, continuous at V₀ and zero
/// at V = 0. Negative airspeed is treated as its magnitude.
#[inline]
pub fn nondimensional_rate(rate_radps: f64, length_m: f64, airspeed_mps: f64) -> f64 {
    let v = airspeed_mps.abs();
    if v >= RATE_FADE_AIRSPEED_MPS {
        // `0.5/v` rather than a division by `2v`: a model's three rates share that one quotient
        // (the compiler computes it once when they are inlined together).
        rate_radps * length_m * (0.5 / v)
    } else {
        rate_radps * length_m * v / (2.0 * RATE_FADE_AIRSPEED_MPS * RATE_FADE_AIRSPEED_MPS)
    }
}

/// Control-surface deflections, rad. Signs follow the usual body-axis convention: positive
/// elevator is trailing edge down (nose-down moment), positive aileron gives a negative
/// (left-wing-down) rolling moment, positive rudder trailing edge left (negative yawing moment).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ControlDeflections {
    /// Elevator, rad.
    pub elevator_rad: f64,
    /// Aileron, rad.
    pub aileron_rad: f64,
    /// Rudder, rad.
    pub rudder_rad: f64,
}

/// The flight condition an aerodynamic model is evaluated at. SI units, radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroInput {
    /// True airspeed (speed relative to the air mass), m/s. May be zero.
    pub airspeed_mps: f64,
    /// Angle of attack, rad.
    pub alpha_rad: f64,
    /// Sideslip angle, rad.
    pub beta_rad: f64,
    /// Body rates relative to the air mass, body axes (p, q, r), rad/s.
    pub rates_air_body_radps: Vector3<f64>,
    /// Control deflections.
    pub controls: ControlDeflections,
    /// Current wingspan for a morphing wing, m; `None` means the model's reference span.
    pub wingspan_m: Option<f64>,
    /// Bank (roll Euler) angle, rad — the thesis' static tables are swept against it. Only
    /// computed for a model whose [`AeroModel::uses_bank`] is true; NaN otherwise (the caller
    /// skips the `atan2`, and a model that reads it anyway gives NaN coefficients, not a silently
    /// wrong zero).
    pub bank_rad: f64,
}

/// Reference geometry of an aerodynamic model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReferenceGeometry {
    /// Reference (wing) area, m².
    pub area_m2: f64,
    /// Reference span, m.
    pub span_m: f64,
    /// Mean aerodynamic chord, m.
    pub chord_m: f64,
    /// Moment reference point in body axes relative to the airframe's body origin, m.
    pub moment_reference_body_m: Vector3<f64>,
}

/// Aerodynamic coefficients: lift and drag in **stability axes**, side force and the three
/// moments in **body axes**.
///
/// * `lift` CL is along −z_s and `drag` CD along −x_s of the stability axes (body axes rotated
///   by α about body y, so x_s lies along the projection of the air-relative velocity on the
///   body x–z plane). Sideslip does not rotate them (no wind axes).
/// * `side_force` CY is along body y (right).
/// * `roll` Cl, `pitch` Cm and `yaw` Cn are moments about body x, y and z through the moment
///   reference point ([`ReferenceGeometry::moment_reference_body_m`]); Cl and Cn are normalised by
///   the span, Cm by the chord: L = q̄·S·b·Cl, M = q̄·S·c̄·Cm, N = q̄·S·b·Cn.
///
/// [`AeroCoefficients::to_body`] turns CL and CD into body-axis CX and CZ; CY, Cl, Cm, Cn pass
/// through unchanged, which is consistent because they are body-axis quantities already.
/// Derivative data given in stability axes (AVL, SURFACES' Joseph 2021 Appendix B at
/// α_ref = 2°) must be rotated to body axes first ([`axes`]): the sin α_ref cross-terms are not
/// negligible (at 2° they change the Albatross UAV's Cn_p by 49 %, Cl_r by 14 %, Cl_β by 8 %,
/// Cn_r by 7 %), and the data files hold the rotated values.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroCoefficients {
    /// CL.
    pub lift: f64,
    /// CD.
    pub drag: f64,
    /// CY.
    pub side_force: f64,
    /// Cl (body x).
    pub roll: f64,
    /// Cm (body y).
    pub pitch: f64,
    /// Cn (body z).
    pub yaw: f64,
}

/// Body-axis force and moment coefficients (CX, CY, CZ along body x, y, z; Cl, Cm, Cn about
/// them) about the moment reference point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyCoefficients {
    /// CX, along body x (forward).
    pub cx: f64,
    /// CY, along body y (right).
    pub cy: f64,
    /// CZ, along body z (down).
    pub cz: f64,
    /// Cl, about body x.
    pub cl: f64,
    /// Cm, about body y.
    pub cm: f64,
    /// Cn, about body z.
    pub cn: f64,
}

impl AeroCoefficients {
    /// Rotates the stability-axis lift and drag into body axes at angle of attack `alpha_rad`:
    /// CX = −CD·cosα + CL·sinα, CZ = −CD·sinα − CL·cosα (Stevens & Lewis, *Aircraft Control
    /// and Simulation*, 3rd ed., eq. 2.3-9 with CY already in body axes).
    pub fn to_body(&self, alpha_rad: f64) -> BodyCoefficients {
        let (sin_a, cos_a) = alpha_rad.sin_cos();
        BodyCoefficients {
            cx: -self.drag * cos_a + self.lift * sin_a,
            cy: self.side_force,
            cz: -self.drag * sin_a - self.lift * cos_a,
            cl: self.roll,
            cm: self.pitch,
            cn: self.yaw,
        }
    }
}

/// An aerodynamic model: coefficients at a flight condition, and the reference geometry that
/// turns them into forces (F = q̄·S·C) and moments (M = q̄·S·b·Cl, q̄·S·c̄·Cm, q̄·S·b·Cn).
///
/// Evaluation never fails and never allocates: tables and parameters are validated when the model
/// is built.
pub trait AeroModel: Send + Sync + std::fmt::Debug {
    /// Coefficients at `input`.
    fn coefficients(&self, input: &AeroInput) -> AeroCoefficients;

    /// Reference geometry for the configuration of `input` (a morphing wing changes span and
    /// area).
    fn reference_geometry(&self, wingspan_m: Option<f64>) -> ReferenceGeometry;

    /// Whether [`AeroModel::coefficients`] reads [`AeroInput::bank_rad`]. The default, `true`,
    /// is always correct; a model that ignores the bank says `false`, and the 6-DoF derivative
    /// then skips computing it (an `atan2` per evaluation).
    fn uses_bank(&self) -> bool {
        true
    }
}
