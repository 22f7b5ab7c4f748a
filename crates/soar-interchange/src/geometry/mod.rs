//! Geometry files (`aircraft-data/geometry/*.ron`) and their conversion, by soar's own
//! vortex-lattice method (soar-vlm), to a `StabilityDerivatives` airframe — `soar import
//! geometry` (docs/vlm.md).
//!
//! A [`GeometryFile`] holds the lifting surfaces and reference quantities soar-vlm takes (AVL's
//! geometry axes: x aft, y right, z up, metres, radians), the flight condition the derivatives
//! are taken at (`alpha_ref_rad`), mass properties, propulsion, the lift limits and post-stall
//! model, and the profile drag: given (`Given`), or estimated from flat-plate skin friction
//! (`SkinFriction`).
//!
//! # Conversion ([`convert_geometry`])
//!
//! The lattice is solved at α_ref (β, rates and controls zero). soar's rows are: CL (stability
//! axes) with its derivatives per *body* rate (∂CL/∂p̂ = s·∂CX/∂p̂ − c·∂CZ/∂p̂), and CY, Cl, Cm,
//! Cn in body axes with body rates (soar-aero's `StabilityDerivatives` model), so no rotation
//! is needed afterwards. The moment reference point is the geometry's reference point; the body
//! datum is the geometry origin (body x = −x, z = −z).
//!
//! **Controls.** Controls named `elevator`, `aileron` and `rudder` (any case) map onto soar's;
//! others stay undeflected (noted in the file). soar's signs: positive elevator gives Cm_δe < 0,
//! positive aileron Cl_δa < 0, positive rudder Cn_δr < 0; a control whose primary moment has the
//! other sign is negated (noted).
//!
//! **Drag polar.** CD = CD_min + k (CL − CL_minD)². The induced part is the lattice's
//! Trefftz-plane drag, which is an exact quadratic a + b·CL + c·CL² of CL for a fixed geometry
//! (Γ is linear in α); it is recovered from the Trefftz drag at α_ref and α_ref ± 0.05 rad. The
//! profile part is either given as its own CD_p,min + k_p (CL − CL_p)² or estimated per surface
//! by a flat-plate method (Raymer, *Aircraft Design: A Conceptual Approach*, 5th ed., §12.5):
//!
//! ```text
//! Cf  = 0.455 / (log10 Re)^2.58                        Schlichting's turbulent flat plate (Raymer eq. 12.27)
//! FF  = 1 + 0.6/(x/c)_m · t/c + 100 (t/c)^4,  (x/c)_m = 0.3   form factor (Raymer eq. 12.30, low Mach)
//! Swet = (1.977 + 0.52 t/c) · S_planform                wetted area (Raymer eq. 7.12)
//! CD_p = Σ Cf · FF · Swet / Sref
//! ```
//!
//! with Re = V c̄/ν at the given airspeed (ν of the ISA at sea level, soar-atmosphere), c̄ the
//! surface's mean chord and t/c the mean of its sections' NACA thickness digits (0.12 for a
//! section without a NACA code, assumed). No fuselage, no interference, fully turbulent.
//! Both quadratics add: K = k_p + c, CL_minD = (2 k_p CL_p − b)/(2K), CD_min = the sum's minimum.
//!
//! # Several spans ([`convert_geometry_spans`], `--spans`)
//!
//! The thesis' morphing study (Joseph 2021, §3.1.3, §3.2.1) flies one airframe at several
//! wingspans of a telescopic wing, from tables with wingspan as an axis. [`telescoped`] makes the
//! geometry at a span: the wing (the mirrored surface reaching farthest outboard) keeps
//! everything inboard — the thesis keeps "the position of the aileron … fixed at the tip of the
//! 8-foot wing even when the wings are expanded" — and its outer interval slides: out, by a
//! constant-chord extension continuing the leading-edge line, or in, along the interval. The
//! reference span follows, the reference area changes by the wing's projected area, the chord
//! stays. At each span the lattice is solved over α ∈ [−10°, 10°] by 1° (β = 0) and β ∈
//! [−20°, 20°] by 5° (α = 0), and the single-span import is made; the written `HybridTables`
//! airframe (soar-aero's `hybrid` module, the thesis' equation (2)) holds:
//!
//! - **α tables** of CL, CD, Cm with two sources: `vlm`, the lattice at each breakpoint, and
//!   `cfd`, the single-span import's static curve with its stall model over ±40° (soar has no
//!   CFD: past stall the flat-plate blend stands in for it). The VLM validity range is the
//!   thesis' ±10° narrowed to every span's stall angles, blended over 2°.
//! - **β tables** of all six coefficients from the lattice; **bank tables** flat at the
//!   lattice's α = β = 0 value (bank changes no flow angle, and equation (2) is then exact).
//! - **Rate derivatives** over (wingspan, α) from the lattice at each α breakpoint (body rates),
//!   **control derivatives** over wingspan at α_ref, mapped and signed as above.
//! - Drag everywhere as the span's polar at the lattice's CL; its rate and control derivatives
//!   as the polar's slope times the lift derivative (induced drag follows the lift).
//!
//! One mass and inertia serve every span (the hybrid form has one set), and outside the spans'
//! range the tables hold their end values: import the spans a scenario flies.

mod convert;
mod spans;
mod write;

pub use convert::{GeometryAirframe, convert_geometry, panel_warning};
pub use spans::{SpanAirframe, SpanSolution, convert_geometry_spans, telescoped};

use serde::Deserialize;
use soar_aero::{InertiaData, PropulsionData, StallSpec};
use soar_vlm::{Reference, Surface};

/// Why a geometry file could not be read or converted; each message names the file and, where
/// there is one, the field.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Read {
        /// The file.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not a geometry file.
    #[error("{file}: {field}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// The field path where parsing stopped.
        field: String,
        /// RON's message with its line and column.
        message: String,
    },
    /// A field is out of range.
    #[error("{file}: {field}: expected {expected}")]
    Field {
        /// The file.
        file: String,
        /// The field path.
        field: String,
        /// What was expected, and what was found.
        expected: String,
    },
    /// The lattice could not be built (the message names the field).
    #[error("{file}: {source}")]
    Lattice {
        /// The file.
        file: String,
        /// soar-vlm's error.
        #[source]
        source: soar_vlm::VlmError,
    },
    /// The converted airframe did not validate.
    #[error("{file}: the imported airframe is invalid: {source}")]
    Airframe {
        /// The file.
        file: String,
        /// soar-aero's error.
        #[source]
        source: soar_aero::AeroError,
    },
}

/// Mass properties of a geometry file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryMass {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of gravity in geometry axes (x aft, y right, z up), m.
    pub cg_m: [f64; 3],
    /// Inertia about the CG in **body** axes (x forward, y right, z down), kg·m²; Ixz is the
    /// product integral ∫xz dm (soar-aero's convention).
    pub inertia_kgm2: InertiaData,
}

/// The profile (viscous) drag.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ProfileDrag {
    /// A profile polar CD_p = cd_min + k (CL − cl_at_min_drag)² (e.g. from CFD or a wind
    /// tunnel); the lattice adds its induced drag.
    Given {
        /// Minimum profile drag coefficient.
        cd_min: f64,
        /// Its growth with lift (0 for a constant profile drag).
        #[serde(default)]
        k: f64,
        /// Lift coefficient of the minimum.
        #[serde(default)]
        cl_at_min_drag: f64,
    },
    /// Flat-plate skin friction with form factors at this airspeed (module docs).
    SkinFriction {
        /// Airspeed of the Reynolds numbers, m/s.
        airspeed_mps: f64,
    },
}

/// A geometry file: everything `soar import geometry` needs (written `Geometry(...)`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename = "Geometry")]
pub struct GeometryFile {
    /// Airframe name.
    pub name: String,
    /// One line about the design.
    #[serde(default)]
    pub description: String,
    /// Reference quantities; the point is the moment reference (usually the CG), geometry axes.
    pub reference: Reference,
    /// The lifting surfaces.
    pub surfaces: Vec<Surface>,
    /// Angle of attack of the derivatives (rad).
    pub alpha_ref_rad: f64,
    /// Mass properties.
    pub mass: GeometryMass,
    /// Propulsion (`None` for a glider).
    pub propulsion: PropulsionData,
    /// Profile drag.
    pub profile_drag: ProfileDrag,
    /// Lowest lift coefficient before (negative) stall.
    pub cl_min: f64,
    /// Highest lift coefficient before stall.
    pub cl_max: f64,
    /// Post-stall model.
    pub stall: StallSpec,
}

impl GeometryFile {
    /// Parses `text` (the contents of `file`).
    ///
    /// # Errors
    /// [`GeometryError::Parse`] naming the field path and RON's line and column.
    pub fn parse(text: &str, file: &str) -> Result<Self, GeometryError> {
        let mut de = ron::de::Deserializer::from_str(text).map_err(|e| GeometryError::Parse {
            file: file.to_owned(),
            field: "(top)".into(),
            message: e.to_string(),
        })?;
        serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let field = e.path().to_string();
            GeometryError::Parse {
                file: file.to_owned(),
                field,
                message: e.into_inner().to_string(),
            }
        })
    }

    /// Reads and parses a geometry file (as text of at most soar-aero's
    /// `MAX_TEXT_FILE_BYTES`, so that an endless source such as `/dev/urandom` ends with an
    /// error).
    ///
    /// # Errors
    /// [`GeometryError::Read`] or [`GeometryError::Parse`].
    pub fn read(path: &std::path::Path) -> Result<Self, GeometryError> {
        let file = path.display().to_string();
        let text = soar_aero::read_text_file(path).map_err(|source| GeometryError::Read {
            file: file.clone(),
            source,
        })?;
        Self::parse(&text, &file)
    }
}

#[cfg(test)]
mod tests;
