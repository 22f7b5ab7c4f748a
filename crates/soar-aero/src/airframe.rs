//! The airframe file format (RON): mass properties, propulsion data and the aerodynamic model.
//!
//! ```text
//! Airframe(
//!     name: "…", description: "…",
//!     mass: (mass_kg: …, cg_body_m: (x, y, z),
//!            inertia_kgm2: (ixx: …, iyy: …, izz: …, ixz: …, ixy: 0.0, iyz: 0.0)),
//!     propulsion: None | ShaftPower(max_power_w: …, static_thrust_n: …),
//!     aero: StabilityDerivatives(…) | HybridTables(…) | DragPolar(…),
//! )
//! ```
//!
//! Every struct denies unknown fields. Positions are body-axis coordinates (x forward, y right,
//! z down, m) from a datum each file states in its description.
//!
//! **Inertia convention.** The tensor is about the CG in body axes. The file stores the moments
//! Ixx = ∫(y²+z²) dm, … and the *products* Ixz = ∫x·z dm, Ixy = ∫x·y dm, Iyz = ∫y·z dm, so that
//! the tensor is (Etkin, *Dynamics of Atmospheric Flight*, eq. 4.8,4)
//!
//! ```text
//! I = [[ Ixx, −Ixy, −Ixz],
//!      [−Ixy,  Iyy, −Iyz],
//!      [−Ixz, −Iyz,  Izz]]
//! ```
//!
//! Loading checks that the moments are positive and satisfy the triangle inequalities
//! (Ixx + Iyy ≥ Izz and cyclic), and that the products are finite; full positive-definiteness
//! is checked by the dynamics crate, which builds the rigid body.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{AeroError, finite, positive};
use crate::hybrid::{HybridTableModel, HybridTablesSpec};
use crate::linear::{ReferenceGeometrySpec, StabilityDerivativeModel, StabilityDerivativesSpec};
use crate::polar::{DragPolar, DragPolarSpec};
use crate::{AeroCoefficients, AeroInput, AeroModel, ReferenceGeometry};

/// Relative tolerance of the triangle-inequality check on the principal moments (assumed,
/// because published inertias are rounded to 3–4 digits and a thin flat body sits on the
/// bound Ixx + Iyy = Izz: the Albatross UAV's Table 3.7 gives 6.513 against 6.497).
const TRIANGLE_TOLERANCE: f64 = 1e-3;

/// Moments and products of inertia about the CG, body axes, kg·m² (products as ∫x·z dm; see the
/// module docs for the tensor).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaData {
    /// Ixx = ∫(y² + z²) dm.
    pub ixx: f64,
    /// Iyy = ∫(x² + z²) dm.
    pub iyy: f64,
    /// Izz = ∫(x² + y²) dm.
    pub izz: f64,
    /// Ixz = ∫x·z dm (the tensor entry is −Ixz).
    pub ixz: f64,
    /// Ixy = ∫x·y dm (the tensor entry is −Ixy).
    pub ixy: f64,
    /// Iyz = ∫y·z dm (the tensor entry is −Iyz).
    pub iyz: f64,
}

impl InertiaData {
    /// The inertia tensor [[Ixx, −Ixy, −Ixz], [−Ixy, Iyy, −Iyz], [−Ixz, −Iyz, Izz]], kg·m².
    pub fn tensor_kgm2(&self) -> nalgebra::Matrix3<f64> {
        nalgebra::Matrix3::new(
            self.ixx, -self.ixy, -self.ixz, //
            -self.ixy, self.iyy, -self.iyz, //
            -self.ixz, -self.iyz, self.izz,
        )
    }
}

/// Mass properties.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassData {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of gravity, body axes from the file's datum, m.
    pub cg_body_m: [f64; 3],
    /// Inertia about the CG, body axes.
    pub inertia_kgm2: InertiaData,
}

impl MassData {
    /// Checks mass, CG and inertia (field paths under `mass.`).
    ///
    /// # Errors
    /// A non-positive mass or moment, a non-finite value, or a violated triangle inequality.
    pub fn validate(&self) -> Result<(), AeroError> {
        positive("mass.mass_kg", self.mass_kg)?;
        for (i, v) in self.cg_body_m.iter().enumerate() {
            finite(&format!("mass.cg_body_m.{i}"), *v)?;
        }
        let i = &self.inertia_kgm2;
        positive("mass.inertia_kgm2.ixx", i.ixx)?;
        positive("mass.inertia_kgm2.iyy", i.iyy)?;
        positive("mass.inertia_kgm2.izz", i.izz)?;
        finite("mass.inertia_kgm2.ixz", i.ixz)?;
        finite("mass.inertia_kgm2.ixy", i.ixy)?;
        finite("mass.inertia_kgm2.iyz", i.iyz)?;
        for (name, m, a, b) in [
            ("ixx", i.ixx, i.iyy, i.izz),
            ("iyy", i.iyy, i.ixx, i.izz),
            ("izz", i.izz, i.ixx, i.iyy),
        ] {
            if m > (a + b) * (1.0 + TRIANGLE_TOLERANCE) {
                return Err(AeroError::param(
                    format!("mass.inertia_kgm2.{name}"),
                    format!(
                        "at most the sum of the other two moments ({}), the triangle inequality",
                        a + b
                    ),
                    m,
                ));
            }
        }
        Ok(())
    }
}

/// Propulsion data for the thesis' thrust model T = throttle·P/V (Joseph 2021, §3.2.1.3),
/// capped at the static thrust so that V → 0 stays finite.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum PropulsionData {
    /// A glider: no thrust.
    None,
    /// Shaft power P into thrust T = min(throttle·P/V, throttle·T_static), along body x at the CG.
    ShaftPower {
        /// Maximum power P, W.
        max_power_w: f64,
        /// Static-thrust cap, N.
        static_thrust_n: f64,
    },
}

impl PropulsionData {
    fn validate(&self) -> Result<(), AeroError> {
        if let PropulsionData::ShaftPower {
            max_power_w,
            static_thrust_n,
        } = *self
        {
            positive("propulsion.max_power_w", max_power_w)?;
            positive("propulsion.static_thrust_n", static_thrust_n)?;
        }
        Ok(())
    }
}

/// The RON form of [`PolarModel`]: a point mass with a drag polar, with a linear lift curve so
/// that it can also be evaluated from α.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DragPolarModelSpec {
    /// Reference geometry.
    pub reference: ReferenceGeometrySpec,
    /// The polar.
    pub polar: DragPolarSpec,
    /// Lift-curve slope CL_α, 1/rad (used only when evaluated from α).
    pub lift_curve_slope_per_rad: f64,
    /// Zero-lift angle of attack, rad.
    pub zero_lift_alpha_rad: f64,
}

impl DragPolarModelSpec {
    /// Validates and builds; `path` prefixes field names.
    ///
    /// # Errors
    /// The first invalid field.
    pub fn build(&self, path: &str) -> Result<PolarModel, AeroError> {
        Ok(PolarModel {
            reference: self.reference.build(&format!("{path}.reference"))?,
            polar: self.polar.build(&format!("{path}.polar"))?,
            cl_alpha: positive(
                &format!("{path}.lift_curve_slope_per_rad"),
                self.lift_curve_slope_per_rad,
            )?,
            alpha0: finite(
                &format!("{path}.zero_lift_alpha_rad"),
                self.zero_lift_alpha_rad,
            )?,
        })
    }
}

/// A point-mass drag polar evaluated from α: CL = clamp(CL_α·(α − α₀), CL_min, CL_max),
/// CD = polar(CL), no side force and no moments (a point mass has no attitude dynamics of its
/// own).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolarModel {
    reference: ReferenceGeometry,
    polar: DragPolar,
    cl_alpha: f64,
    alpha0: f64,
}

impl PolarModel {
    /// The polar.
    pub fn drag_polar(&self) -> DragPolar {
        self.polar
    }

    /// Angle of attack where the linear lift reaches CL_max, rad.
    pub fn stall_alpha_rad(&self) -> f64 {
        self.alpha0 + self.polar.cl_max() / self.cl_alpha
    }
}

impl AeroModel for PolarModel {
    #[inline]
    fn coefficients(&self, input: &AeroInput) -> AeroCoefficients {
        let cl = (self.cl_alpha * (input.alpha_rad - self.alpha0))
            .clamp(self.polar.cl_min(), self.polar.cl_max());
        AeroCoefficients {
            lift: cl,
            drag: self.polar.drag_coefficient(cl),
            ..AeroCoefficients::default()
        }
    }

    fn reference_geometry(&self, _wingspan_m: Option<f64>) -> ReferenceGeometry {
        self.reference
    }

    /// The polar depends on α only.
    fn uses_bank(&self) -> bool {
        false
    }
}

/// The `aero` field of an airframe file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
#[allow(
    clippy::large_enum_variant,
    reason = "read once per file; boxing would only complicate the serde form"
)]
pub enum AeroModelSpec {
    /// [`StabilityDerivativeModel`].
    StabilityDerivatives(StabilityDerivativesSpec),
    /// [`HybridTableModel`].
    HybridTables(HybridTablesSpec),
    /// [`PolarModel`].
    DragPolar(DragPolarModelSpec),
}

impl AeroModelSpec {
    /// Validates the spec and builds the model (errors name fields under `aero.`).
    ///
    /// # Errors
    /// The model's validation error.
    pub fn build(&self) -> Result<AnyAeroModel, AeroError> {
        Ok(match self {
            AeroModelSpec::StabilityDerivatives(s) => {
                AnyAeroModel::StabilityDerivatives(StabilityDerivativeModel::new(s, "aero")?)
            }
            AeroModelSpec::HybridTables(s) => {
                AnyAeroModel::HybridTables(Box::new(HybridTableModel::new(s, "aero")?))
            }
            AeroModelSpec::DragPolar(s) => AnyAeroModel::DragPolar(s.build("aero")?),
        })
    }
}

/// Any of the crate's models, dispatched by `match` (no allocation, no virtual call).
#[derive(Debug, Clone)]
#[non_exhaustive]
#[allow(
    clippy::large_enum_variant,
    reason = "built once; the linear model stays inline so evaluation needs no pointer chase"
)]
pub enum AnyAeroModel {
    /// Linear derivatives with polar and stall.
    StabilityDerivatives(StabilityDerivativeModel),
    /// Hybrid tables (boxed: the model is large; built once).
    HybridTables(Box<HybridTableModel>),
    /// Point-mass drag polar.
    DragPolar(PolarModel),
}

impl AnyAeroModel {
    /// The drag polar (CD(CL), CL_min, CL_max) for the point-mass model: the
    /// stability-derivative model's polar, the polar model's own, and for the hybrid tables the
    /// fit documented at [`HybridTableModel::drag_polar`] (`None` if that fit fails).
    pub fn drag_polar(&self) -> Option<DragPolar> {
        match self {
            AnyAeroModel::StabilityDerivatives(m) => Some(m.drag_polar()),
            AnyAeroModel::HybridTables(m) => m.drag_polar(),
            AnyAeroModel::DragPolar(m) => Some(m.drag_polar()),
        }
    }

    /// Maximum lift coefficient at the reference configuration (for the stall speed
    /// V_s = √(2·m·g/(ρ·S·CL_max))).
    pub fn cl_max(&self) -> f64 {
        match self {
            AnyAeroModel::StabilityDerivatives(m) => m.drag_polar().cl_max(),
            AnyAeroModel::HybridTables(m) => m.cl_max(),
            AnyAeroModel::DragPolar(m) => m.drag_polar().cl_max(),
        }
    }

    /// Angle of attack of maximum lift at the reference configuration, rad.
    pub fn stall_alpha_rad(&self) -> f64 {
        match self {
            AnyAeroModel::StabilityDerivatives(m) => m.stall_angles_rad().1,
            AnyAeroModel::HybridTables(m) => m.stall_alpha_rad(),
            AnyAeroModel::DragPolar(m) => m.stall_alpha_rad(),
        }
    }
}

impl AeroModel for AnyAeroModel {
    #[inline]
    fn coefficients(&self, input: &AeroInput) -> AeroCoefficients {
        match self {
            AnyAeroModel::StabilityDerivatives(m) => m.coefficients(input),
            AnyAeroModel::HybridTables(m) => m.coefficients(input),
            AnyAeroModel::DragPolar(m) => m.coefficients(input),
        }
    }

    #[inline]
    fn reference_geometry(&self, wingspan_m: Option<f64>) -> ReferenceGeometry {
        match self {
            AnyAeroModel::StabilityDerivatives(m) => m.reference_geometry(wingspan_m),
            AnyAeroModel::HybridTables(m) => m.reference_geometry(wingspan_m),
            AnyAeroModel::DragPolar(m) => m.reference_geometry(wingspan_m),
        }
    }

    #[inline]
    fn uses_bank(&self) -> bool {
        match self {
            AnyAeroModel::StabilityDerivatives(m) => m.uses_bank(),
            AnyAeroModel::HybridTables(m) => m.uses_bank(),
            AnyAeroModel::DragPolar(m) => m.uses_bank(),
        }
    }
}

/// The file's raw form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Airframe", deny_unknown_fields)]
struct AirframeRaw {
    name: String,
    description: String,
    mass: MassData,
    propulsion: PropulsionData,
    aero: AeroModelSpec,
}

/// The RON dialect of airframe files: newtype variants unwrapped, optional fields bare.
fn airframe_ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(
        ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES
            | ron::extensions::Extensions::IMPLICIT_SOME,
    )
}

/// A loaded and validated airframe file: mass properties, propulsion and the built aerodynamic
/// model.
#[derive(Debug, Clone)]
pub struct AirframeFile {
    raw: AirframeRaw,
    model: AnyAeroModel,
}

impl AirframeFile {
    /// Parses and validates airframe RON text; `origin_name` (a file name) prefixes errors.
    ///
    /// Newtype variants are unwrapped (`aero: StabilityDerivatives(reference: …)` needs no
    /// second pair of parentheses).
    ///
    /// # Errors
    /// [`AeroError::Parse`] with ron's line, column and message (which names the field or
    /// struct), or [`AeroError::InFile`] wrapping the validation error with its field path.
    pub fn from_ron_str(text: &str, origin_name: &str) -> Result<Self, AeroError> {
        let raw: AirframeRaw =
            airframe_ron_options()
                .from_str(text)
                .map_err(|e| AeroError::Parse {
                    file: origin_name.into(),
                    line: e.span.start.line,
                    column: e.span.start.col,
                    message: e.code.to_string(),
                })?;
        let in_file = |e: AeroError| AeroError::InFile {
            file: origin_name.into(),
            source: Box::new(e),
        };
        raw.mass.validate().map_err(in_file)?;
        raw.propulsion.validate().map_err(in_file)?;
        let model = raw.aero.build().map_err(in_file)?;
        Ok(AirframeFile { raw, model })
    }

    /// The file as RON in the same dialect [`AirframeFile::from_ron_str`] reads (comments are
    /// not kept): reading it back gives the same airframe.
    ///
    /// # Errors
    /// ron's error, for a value RON cannot represent (a non-finite number never passes the
    /// validation, so this does not happen for a loaded file).
    pub fn to_ron_string(&self) -> Result<String, ron::Error> {
        airframe_ron_options().to_string_pretty(&self.raw, ron::ser::PrettyConfig::default())
    }

    /// Short name.
    pub fn name(&self) -> &str {
        &self.raw.name
    }

    /// Description: what it is, its sources and the datum of its positions.
    pub fn description(&self) -> &str {
        &self.raw.description
    }

    /// Mass properties (validated).
    pub fn mass(&self) -> &MassData {
        &self.raw.mass
    }

    /// Propulsion (validated).
    pub fn propulsion(&self) -> &PropulsionData {
        &self.raw.propulsion
    }

    /// The aerodynamic model as written.
    pub fn aero_spec(&self) -> &AeroModelSpec {
        &self.raw.aero
    }

    /// The built aerodynamic model (a clone; the model is immutable).
    pub fn aero_model(&self) -> AnyAeroModel {
        self.model.clone()
    }

    /// The built aerodynamic model, borrowed.
    pub fn aero_model_ref(&self) -> &AnyAeroModel {
        &self.model
    }

    /// The drag polar for the point-mass model ([`AnyAeroModel::drag_polar`]); with
    /// [`AirframeFile::mass`] and the reference area of [`AirframeFile::reference_geometry`] it is
    /// all the point-mass model needs. `None` only for hybrid tables that are not polar-like.
    pub fn drag_polar(&self) -> Option<DragPolar> {
        self.model.drag_polar()
    }

    /// Reference geometry at the reference configuration.
    pub fn reference_geometry(&self) -> ReferenceGeometry {
        self.model.reference_geometry(None)
    }

    /// Maximum lift coefficient ([`AnyAeroModel::cl_max`]).
    pub fn cl_max(&self) -> f64 {
        self.model.cl_max()
    }

    /// Angle of attack of maximum lift, rad ([`AnyAeroModel::stall_alpha_rad`]).
    pub fn stall_alpha_rad(&self) -> f64 {
        self.model.stall_alpha_rad()
    }
}

/// Reads and validates an airframe file.
///
/// # Errors
/// [`AeroError::Io`] naming the file if it cannot be read; otherwise as
/// [`AirframeFile::from_ron_str`].
pub fn load_airframe(path: &Path) -> Result<AirframeFile, AeroError> {
    let name = path.display().to_string();
    let text = crate::text_file::read_text_file(path).map_err(|source| AeroError::Io {
        file: name.clone(),
        source,
    })?;
    AirframeFile::from_ron_str(&text, &name)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mass() -> MassData {
        MassData {
            mass_kg: 10.0,
            cg_body_m: [0.0; 3],
            inertia_kgm2: InertiaData {
                ixx: 2.0,
                iyy: 1.0,
                izz: 2.9,
                ixz: 0.1,
                ixy: 0.0,
                iyz: 0.0,
            },
        }
    }

    #[test]
    fn mass_validation_names_the_field() {
        assert!(mass().validate().is_ok());
        let mut m = mass();
        m.mass_kg = 0.0;
        assert_eq!(
            m.validate().unwrap_err().to_string(),
            "`mass.mass_kg`: expected a finite number > 0, found 0"
        );
        let mut m = mass();
        m.inertia_kgm2.izz = 3.5;
        let e = m.validate().unwrap_err().to_string();
        assert!(
            e.starts_with(
                "`mass.inertia_kgm2.izz`: expected at most the sum of the other two moments (3)"
            ),
            "{e}"
        );
        let mut m = mass();
        m.cg_body_m[1] = f64::NAN;
        assert!(
            m.validate()
                .unwrap_err()
                .to_string()
                .starts_with("`mass.cg_body_m.1`")
        );
    }

    #[test]
    fn tensor_uses_negative_products() {
        let t = mass().inertia_kgm2.tensor_kgm2();
        assert_eq!(t[(0, 2)], -0.1);
        assert_eq!(t[(2, 0)], -0.1);
        assert_eq!(t[(1, 1)], 1.0);
    }
}
