//! AVL stability-derivative files (`.st`) and their conversion to a
//! [`soar_aero::StabilityDerivativeModel`] airframe.
//!
//! Three jobs, one file each: [`parse`](AvlStabilityDerivatives::parse) reads the file
//! (`parse.rs`), [`convert_to_airframe`] turns its numbers into soar's axes, units and signs
//! (`convert.rs`), and the airframe is written as commented RON (`write.rs`).
//!
//! AVL (M. Drela and H. Youngren, MIT; `avl_doc.txt`, "OPER Routine") writes the file with the
//! OPER commands `X` (execute the run case) and `ST file`. It holds the total forces of the run
//! case (the `FT` header: `Sref Cref Bref`, `Xref Yref Zref`, the axis orientation, `Alpha Beta
//! Mach pb/2V qc/2V rb/2V`, `CXtot … CLtot CDtot CDvis CDind CLff CDff CYff e`, the control
//! deflections) followed by the *stability-axis derivatives*: the rows CL, CY, Cl', Cm, Cn'
//! against α, β (per radian), against the stability-axis rates p'b/2V, qc/2V, r'b/2V, and against
//! each control variable `dK` (per unit control variable — degrees with AVL's default gain of 1),
//! then ` Neutral point  Xnp = …` and ` Clb Cnr / Clr Cnb  = …`.
//!
//! [`AvlStabilityDerivatives::parse`] reads it with a small tokenizer over `NAME = value` pairs
//! (names may contain `'` and `/`), so column widths do not matter; every number is kept as
//! printed. Errors name the file, the line and what was expected.
//!
//! # Conversion ([`convert_to_airframe`])
//!
//! **Axes.** With AVL's default *standard* orientation (`Standard axis orientation, X fwd, Z
//! down`) the stability axes are soar's body axes (x forward, y right, z down) rotated by the run
//! case's α about y, and Cl', Cn', p', r' are right-handed about the forward and downward
//! stability axes (avl_doc.txt, "Output": stability axes −x, y, −z of the geometry axes). CL and
//! CD are stability-axis forces in both programs and CY is along y in both, so the CL, CY and Cm
//! rows need no rotation. A file written in *geometric* orientation (X aft, Z up) is first turned
//! into the standard one: every Cl/Cn total and every p/r rate changes sign, so a derivative is
//! multiplied by (−1) for each of its numerator (Cl', Cn') and denominator (p', r') in that set.
//!
//! **Stability to body axes** at the run-case α (c = cos α, s = sin α). The body moments are
//!
//! ```text
//! Cl = c·Cl' − s·Cn',          Cn = s·Cl' + c·Cn'
//! ```
//!
//! and the stability-axis rates are p̂' = c·p̂ + s·r̂, r̂' = −s·p̂ + c·r̂ (p̂ = p·b/2V, r̂ = r·b/2V), so
//! a row's body-rate derivatives are
//!
//! ```text
//! ∂C/∂p̂ = c·C_p' − s·C_r',     ∂C/∂r̂ = s·C_p' + c·C_r'
//! ```
//!
//! so the lateral block transforms like a second-order tensor under the rotation,
//! D_body = R·D'·Rᵀ with R = [[c, −s], [s, c]]. β, q̂ and control columns rotate with the rows only. α is special: AVL's α
//! derivatives hold the *stability-axis* rates fixed and include the turning of the stability
//! axes with α (AVL `DERMATS`: `CRSAX_A`), whereas soar's hold the body rates fixed in fixed body
//! axes, so
//!
//! ```text
//! C_α* = C_α' + C_p'·r̂'₀ − C_r'·p̂'₀                 (every row; zero when the run case has no p, r)
//! Cl_α = c·Cl_α'* − s·Cn_α'* − Cn₀,   Cn_α = s·Cl_α'* + c·Cn_α'* + Cl₀
//! ```
//!
//! with Cl₀, Cn₀ the run case's body-axis totals. At α = 0 every conversion is the identity.
//!
//! **Reference values.** soar's `at_reference` is the coefficient at α = α_ref (the run case's
//! α) with β, the rates and the mapped controls zero. The run case may have had them non-zero (a
//! trimmed case deflects the elevator), so each stability-axis total is extrapolated back along
//! its derivatives before the rotation:
//!
//! ```text
//! C_ref' = C_tot' − C_β·β₀ − C_p'·p̂'₀ − C_q·q̂₀ − C_r'·r̂'₀ − Σ_mapped C_dK·δK₀
//! ```
//!
//! Controls that are not mapped to soar's elevator, aileron or rudder stay frozen at their
//! run-case deflection (their effect is part of the reference values).
//!
//! **Controls.** soar's deflections are radians with its own signs (crate docs: positive
//! elevator gives Cm_δe < 0, positive aileron Cl_δa < 0, positive rudder Cn_δr < 0). An AVL
//! control is per unit control variable, degrees for the default gain 1, with positive deflection
//! a right-handed rotation about the hinge vector (avl_doc.txt, `CONTROL`), so which way is
//! positive depends on how the `.avl` file declares it. With sign σ = ±1 (δ_AVL = σ·δ_soar in
//! degrees)
//!
//! ```text
//! C_δsoar = σ·(180/π)·C_dK          (per radian; 180/π = 57.2958)
//! ```
//!
//! σ is given or, by default ([`AvlControlSign::Auto`]), chosen so that the control's primary
//! moment has soar's sign (Cm for the elevator, body Cl for the aileron, body Cn for the rudder).
//!
//! **What AVL does not know** comes from [`AvlAirframeInputs`]: mass, inertia, propulsion, the
//! lift limits CL_min/CL_max and the post-stall model. The drag polar CD = CD_min +
//! k·(CL − CL_minD)² takes k = 1/(π·A·e) with AVL's Trefftz-plane span efficiency e and
//! A = Bref²/Sref (AVL's own definition of e) unless given, CD_min = AVL's CDvis (the profile drag
//! of the `.avl` file's CDp/CDCL data) unless given, and CL_minD = 0 unless given. AVL's drag
//! derivatives (CDffdK) are not used: induced drag follows the total lift through the polar
//! ([`soar_aero::StabilityDerivativeModel`] docs). Lengths are AVL's Lunit times
//! [`AvlAirframeInputs::length_unit_m`]; the moment reference point and the CG are AVL's
//! `Xref, Yref, Zref` (AVL's trim requires XYZref at the CG, avl_doc.txt "Geometry Input
//! File"), turned from AVL's geometry axes (X aft, Y right, Z up) into body axes (x = −X, y = Y,
//! z = −Z) about AVL's origin, which becomes the airframe's datum.

mod convert;
mod error;
mod parse;
pub(crate) mod write;

pub use convert::{
    AvlAirframe, AvlAirframeInputs, AvlControlAssignment, AvlControlMapping, AvlControlSign,
    Sourced, convert_to_airframe, default_stall,
};
pub use error::AvlError;
pub use parse::{
    AvlAxisOrientation, AvlControl, AvlDerivativeColumn, AvlReference, AvlRunCase,
    AvlStabilityDerivatives, DEGREES_PER_RADIAN, MAX_USABLE_SPAN_EFFICIENCY,
    usable_span_efficiency,
};

#[cfg(test)]
mod tests;
