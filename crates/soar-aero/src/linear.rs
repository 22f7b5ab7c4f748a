//! Linear stability derivatives about a reference condition, with a drag polar and a stall
//! model.
//!
//! The form is that of Joseph (2021), Appendix B (a SURFACES VLM derivative list about α_ref).
//! With p̂ = p·b/2V, q̂ = q·c̄/2V, r̂ = r·b/2V ([`crate::nondimensional_rate`]) and the deflections
//! δe, δa, δr, every coefficient except drag is
//!
//! C = C_ref + C_α·(α − α_ref) + C_β·β + C_p·p̂ + C_q·q̂ + C_r·r̂ + C_δe·δe + C_δa·δa + C_δr·δr.
//!
//! **Stall.** A linear lift curve never stalls, yet the dynamic-soaring turn is flown "just as it
//! begins to stall" (Joseph 2021, §2). The static lift CL_s(α) = CL_ref + CL_α·(α − α_ref) holds
//! up to the stall angle α_s⁺ where it reaches CL_max (and down to α_s⁻ where it reaches CL_min).
//! Beyond, lift and drag move onto the flat-plate normal-force model CL_fp = C_N90·sin α·cos α,
//! CD_fp = CD_min + C_N90·sin²α (Hoerner, *Fluid-Dynamic Drag*, ch. 3; the form used for
//! post-stall wind-turbine blades by Tangler & Kocurek 2005) with the weight
//! g = exp(−((α − α_s)/w)²):
//!
//! ```text
//! CL_s(α) = g·CL_max + (1 − g)·CL_fp(α),   CD_s(α) = g·polar(CL_max) + (1 − g)·CD_fp(α),   α > α_s⁺
//! ```
//!
//! and mirrored below α_s⁻ with CL_min. Lift is continuous at α_s with a kink (a sharp stall: the
//! slope drops from CL_α to zero). Being a convex combination, post-stall lift never exceeds
//! CL_max, because |CL_fp| ≤ C_N90/2 ≤ CL_max (checked at construction), and drag never falls below
//! CD_min.
//!
//! **Drag.** CD = CD_stall(α) + [polar(CL_s + ΔCL) − polar(CL_s)], where the polar is
//! CD_min + k·(CL − CL_minD)² and ΔCL is the lift of rates, sideslip and controls: induced drag
//! follows the total lift. Appendix B's own drag derivatives are this polar's local slopes
//! (CD_α = 2k(CL − CL_minD)·CL_α = 0.0801 against the listed 0.08009), so they are not added
//! again.
//!
//! The model has one fixed wingspan: `AeroInput::wingspan_m` and `bank_rad` are ignored.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::{AeroError, finite, positive};
use crate::polar::{DragPolar, DragPolarSpec};
use crate::{AeroCoefficients, AeroInput, AeroModel, ReferenceGeometry, nondimensional_rate};

/// Reference geometry as written in a file (the moment reference point as a tuple).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceGeometrySpec {
    /// Reference area S, m².
    pub area_m2: f64,
    /// Reference span b, m.
    pub span_m: f64,
    /// Reference (mean aerodynamic) chord c̄, m.
    pub chord_m: f64,
    /// Moment reference point, body axes from the file's datum, m.
    pub moment_reference_body_m: [f64; 3],
}

impl ReferenceGeometrySpec {
    /// Validates and converts; `path` prefixes field names.
    ///
    /// # Errors
    /// A non-positive area, span or chord, or a non-finite reference point.
    pub fn build(&self, path: &str) -> Result<ReferenceGeometry, AeroError> {
        let m = self.moment_reference_body_m;
        for (i, v) in m.iter().enumerate() {
            finite(&format!("{path}.moment_reference_body_m.{i}"), *v)?;
        }
        Ok(ReferenceGeometry {
            area_m2: positive(&format!("{path}.area_m2"), self.area_m2)?,
            span_m: positive(&format!("{path}.span_m"), self.span_m)?,
            chord_m: positive(&format!("{path}.chord_m"), self.chord_m)?,
            moment_reference_body_m: Vector3::new(m[0], m[1], m[2]),
        })
    }
}

/// The derivatives of one coefficient (per radian for angles and deflections, per unit
/// non-dimensional rate for p̂, q̂, r̂). Omitted fields are zero.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DerivativeSet {
    /// The coefficient at the reference condition (α = α_ref, everything else zero).
    pub at_reference: f64,
    /// ∂C/∂α, 1/rad.
    pub alpha: f64,
    /// ∂C/∂β, 1/rad.
    pub beta: f64,
    /// ∂C/∂(p·b/2V).
    pub p: f64,
    /// ∂C/∂(q·c̄/2V).
    pub q: f64,
    /// ∂C/∂(r·b/2V).
    pub r: f64,
    /// ∂C/∂δe, 1/rad.
    pub elevator: f64,
    /// ∂C/∂δa, 1/rad.
    pub aileron: f64,
    /// ∂C/∂δr, 1/rad.
    pub rudder: f64,
}

impl DerivativeSet {
    fn validate(&self, path: &str) -> Result<(), AeroError> {
        let fields = [
            ("at_reference", self.at_reference),
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("p", self.p),
            ("q", self.q),
            ("r", self.r),
            ("elevator", self.elevator),
            ("aileron", self.aileron),
            ("rudder", self.rudder),
        ];
        for (name, v) in fields {
            finite(&format!("{path}.{name}"), v)?;
        }
        Ok(())
    }

    /// Everything except the reference value and the α term.
    #[inline]
    fn increments(&self, beta: f64, rates: &[f64; 3], c: &crate::ControlDeflections) -> f64 {
        self.beta * beta
            + self.p * rates[0]
            + self.q * rates[1]
            + self.r * rates[2]
            + self.elevator * c.elevator_rad
            + self.aileron * c.aileron_rad
            + self.rudder * c.rudder_rad
    }

    #[inline]
    fn evaluate(
        &self,
        d_alpha: f64,
        beta: f64,
        rates: &[f64; 3],
        c: &crate::ControlDeflections,
    ) -> f64 {
        self.at_reference + self.alpha * d_alpha + self.increments(beta, rates, c)
    }
}

/// Post-stall parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StallSpec {
    /// Flat-plate normal-force coefficient at 90°, C_N90 (≈ 1.2 for aspect ratios near 10,
    /// Hoerner ch. 3). Must not exceed 2·CL_max.
    pub flat_plate_normal_cd: f64,
    /// Width w of the Gaussian decay from CL_max onto the flat-plate curve, rad.
    pub decay_width_rad: f64,
}

/// The RON form of [`StabilityDerivativeModel`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityDerivativesSpec {
    /// Reference geometry.
    pub reference: ReferenceGeometrySpec,
    /// Angle of attack of the reference condition, rad.
    pub alpha_ref_rad: f64,
    /// Drag polar, CL_min and CL_max.
    pub polar: DragPolarSpec,
    /// Post-stall model.
    pub stall: StallSpec,
    /// CL derivatives (`alpha` must be positive).
    pub lift: DerivativeSet,
    /// CY derivatives (body y).
    pub side_force: DerivativeSet,
    /// Cl derivatives (body x).
    pub roll: DerivativeSet,
    /// Cm derivatives (body y).
    pub pitch: DerivativeSet,
    /// Cn derivatives (body z).
    pub yaw: DerivativeSet,
}

impl StabilityDerivativesSpec {
    /// Validates and builds; `path` is the spec's field path (e.g. `aero`).
    ///
    /// # Errors
    /// [`AeroError::InvalidParameter`] naming the field.
    pub fn build(&self, path: &str) -> Result<StabilityDerivativeModel, AeroError> {
        StabilityDerivativeModel::new(self, path)
    }
}

/// Linear stability derivatives with a drag polar and stall (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityDerivativeModel {
    reference: ReferenceGeometry,
    alpha_ref_rad: f64,
    polar: DragPolar,
    cn90: f64,
    decay_width_rad: f64,
    alpha_stall_pos_rad: f64,
    alpha_stall_neg_rad: f64,
    lift: DerivativeSet,
    side_force: DerivativeSet,
    roll: DerivativeSet,
    pitch: DerivativeSet,
    yaw: DerivativeSet,
}

impl StabilityDerivativeModel {
    /// Builds the model from its spec; `path` prefixes field names in errors.
    ///
    /// # Errors
    /// Non-finite values, CL_α ≤ 0, CL_ref outside (CL_min, CL_max), C_N90 outside (0, 2·CL_max]
    /// or a non-positive decay width.
    pub fn new(spec: &StabilityDerivativesSpec, path: &str) -> Result<Self, AeroError> {
        let reference = spec.reference.build(&format!("{path}.reference"))?;
        let alpha_ref_rad = finite(&format!("{path}.alpha_ref_rad"), spec.alpha_ref_rad)?;
        let polar = spec.polar.build(&format!("{path}.polar"))?;
        for (name, set) in [
            ("lift", &spec.lift),
            ("side_force", &spec.side_force),
            ("roll", &spec.roll),
            ("pitch", &spec.pitch),
            ("yaw", &spec.yaw),
        ] {
            set.validate(&format!("{path}.{name}"))?;
        }
        let cla = spec.lift.alpha;
        if cla <= 0.0 {
            return Err(AeroError::param(
                format!("{path}.lift.alpha"),
                "a positive lift-curve slope, 1/rad",
                cla,
            ));
        }
        let cl_ref = spec.lift.at_reference;
        if !(polar.cl_min() < cl_ref && cl_ref < polar.cl_max()) {
            return Err(AeroError::param(
                format!("{path}.lift.at_reference"),
                format!(
                    "a value between polar.cl_min ({}) and polar.cl_max ({})",
                    polar.cl_min(),
                    polar.cl_max()
                ),
                cl_ref,
            ));
        }
        let cn90 = positive(
            &format!("{path}.stall.flat_plate_normal_cd"),
            spec.stall.flat_plate_normal_cd,
        )?;
        if cn90 > 2.0 * polar.cl_max() {
            return Err(AeroError::param(
                format!("{path}.stall.flat_plate_normal_cd"),
                format!(
                    "at most 2·cl_max ({}) so post-stall lift stays below CL_max",
                    2.0 * polar.cl_max()
                ),
                cn90,
            ));
        }
        let decay_width_rad = positive(
            &format!("{path}.stall.decay_width_rad"),
            spec.stall.decay_width_rad,
        )?;
        Ok(StabilityDerivativeModel {
            reference,
            alpha_ref_rad,
            polar,
            cn90,
            decay_width_rad,
            alpha_stall_pos_rad: alpha_ref_rad + (polar.cl_max() - cl_ref) / cla,
            alpha_stall_neg_rad: alpha_ref_rad + (polar.cl_min() - cl_ref) / cla,
            lift: spec.lift,
            side_force: spec.side_force,
            roll: spec.roll,
            pitch: spec.pitch,
            yaw: spec.yaw,
        })
    }

    /// The drag polar with CL_min and CL_max (for the point-mass model).
    pub fn drag_polar(&self) -> DragPolar {
        self.polar
    }

    /// Stall angles (negative, positive), rad: where the linear lift reaches CL_min and CL_max.
    pub fn stall_angles_rad(&self) -> (f64, f64) {
        (self.alpha_stall_neg_rad, self.alpha_stall_pos_rad)
    }

    /// Static lift and drag at `alpha_rad` (zero rates, sideslip and controls), with stall.
    #[inline]
    pub fn static_lift_drag(&self, alpha_rad: f64) -> (f64, f64) {
        let cl_lin = self.lift.at_reference + self.lift.alpha * (alpha_rad - self.alpha_ref_rad);
        let (edge_alpha, edge_cl) = if alpha_rad > self.alpha_stall_pos_rad {
            (self.alpha_stall_pos_rad, self.polar.cl_max())
        } else if alpha_rad < self.alpha_stall_neg_rad {
            (self.alpha_stall_neg_rad, self.polar.cl_min())
        } else {
            return (cl_lin, self.polar.drag_coefficient(cl_lin));
        };
        let fp = |a: f64| {
            let (s, c) = a.sin_cos();
            (self.cn90 * s * c, self.polar.cd_min() + self.cn90 * s * s)
        };
        let (cl_fp, cd_fp) = fp(alpha_rad);
        let x = (alpha_rad - edge_alpha) / self.decay_width_rad;
        let g = (-x * x).exp();
        let cd_edge = self.polar.drag_coefficient(edge_cl);
        (
            g * edge_cl + (1.0 - g) * cl_fp,
            g * cd_edge + (1.0 - g) * cd_fp,
        )
    }
}

impl AeroModel for StabilityDerivativeModel {
    fn coefficients(&self, input: &AeroInput) -> AeroCoefficients {
        let v = input.airspeed_mps;
        let w = &input.rates_air_body_radps;
        let g = &self.reference;
        let rates = [
            nondimensional_rate(w.x, g.span_m, v),
            nondimensional_rate(w.y, g.chord_m, v),
            nondimensional_rate(w.z, g.span_m, v),
        ];
        let c = &input.controls;
        let d_alpha = input.alpha_rad - self.alpha_ref_rad;
        let beta = input.beta_rad;
        let (cl_static, cd_static) = self.static_lift_drag(input.alpha_rad);
        let delta_cl = self.lift.increments(beta, &rates, c);
        let cl = cl_static + delta_cl;
        let cd =
            cd_static + self.polar.drag_coefficient(cl) - self.polar.drag_coefficient(cl_static);
        AeroCoefficients {
            lift: cl,
            drag: cd,
            side_force: self.side_force.evaluate(d_alpha, beta, &rates, c),
            roll: self.roll.evaluate(d_alpha, beta, &rates, c),
            pitch: self.pitch.evaluate(d_alpha, beta, &rates, c),
            yaw: self.yaw.evaluate(d_alpha, beta, &rates, c),
        }
    }

    fn reference_geometry(&self, _wingspan_m: Option<f64>) -> ReferenceGeometry {
        self.reference
    }

    /// Linear in α, β, rates and controls: the bank does not enter.
    fn uses_bank(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ControlDeflections;
    use crate::polar::InducedDrag;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// Appendix B's longitudinal numbers with a made-up but sign-correct lateral set.
    fn spec() -> StabilityDerivativesSpec {
        StabilityDerivativesSpec {
            reference: ReferenceGeometrySpec {
                area_m2: 1.0795,
                span_m: 3.5052,
                chord_m: 0.316,
                moment_reference_body_m: [0.0; 3],
            },
            alpha_ref_rad: 2f64.to_radians(),
            polar: DragPolarSpec {
                cd_min: 0.0100893,
                cl_at_min_drag: 0.33206,
                induced: InducedDrag::Factor(0.04028),
                cl_min: -0.8,
                cl_max: 1.3,
            },
            stall: StallSpec {
                flat_plate_normal_cd: 1.2,
                decay_width_rad: 0.1,
            },
            lift: DerivativeSet {
                at_reference: 0.51854,
                alpha: 5.33451,
                q: 7.01912,
                elevator: 0.46625,
                ..DerivativeSet::default()
            },
            side_force: DerivativeSet {
                beta: -0.15263,
                rudder: 0.076,
                ..DerivativeSet::default()
            },
            roll: DerivativeSet {
                beta: -0.02189,
                p: -0.5268,
                aileron: -0.29458,
                ..DerivativeSet::default()
            },
            pitch: DerivativeSet {
                alpha: -0.61665,
                q: -9.85655,
                elevator: -1.26382,
                ..DerivativeSet::default()
            },
            yaw: DerivativeSet {
                beta: 0.04906,
                r: -0.03367,
                rudder: -0.0245,
                ..DerivativeSet::default()
            },
        }
    }

    fn input(alpha_deg: f64) -> AeroInput {
        AeroInput {
            airspeed_mps: 20.0,
            alpha_rad: alpha_deg.to_radians(),
            beta_rad: 0.0,
            rates_air_body_radps: Vector3::zeros(),
            controls: ControlDeflections::default(),
            wingspan_m: None,
            bank_rad: 0.0,
        }
    }

    /// `uses_bank` is false, so the 6-DoF derivative passes NaN: the coefficients must not
    /// depend on it (bit for bit, pre- and post-stall, with rates and controls).
    #[test]
    fn coefficients_ignore_the_bank_as_uses_bank_says() {
        let m = spec().build("aero").unwrap();
        assert!(!m.uses_bank());
        for alpha_deg in [-30.0, -5.0, 2.0, 12.0, 40.0] {
            let mut with_bank = input(alpha_deg);
            with_bank.beta_rad = 0.05;
            with_bank.rates_air_body_radps = Vector3::new(0.3, -0.1, 0.2);
            with_bank.controls.aileron_rad = 0.1;
            with_bank.bank_rad = 0.7;
            let without = AeroInput {
                bank_rad: f64::NAN,
                ..with_bank
            };
            assert_eq!(m.coefficients(&with_bank), m.coefficients(&without));
        }
    }

    #[test]
    fn stall_angles_follow_from_cl_max() {
        let m = spec().build("aero").unwrap();
        let (neg, pos) = m.stall_angles_rad();
        // α_s = α_ref + (CL_max − CL_ref)/CL_α, exact algebra.
        assert_relative_eq!(
            pos,
            2f64.to_radians() + (1.3 - 0.51854) / 5.33451,
            epsilon = 1e-15
        );
        assert_relative_eq!(
            neg,
            2f64.to_radians() + (-0.8 - 0.51854) / 5.33451,
            epsilon = 1e-15
        );
        // Lift is continuous at the stall angles and reaches CL_max / CL_min there.
        for (edge, cl) in [(pos, 1.3), (neg, -0.8)] {
            for d in [-1e-9, 1e-9] {
                assert_relative_eq!(m.static_lift_drag(edge + d).0, cl, epsilon = 1e-8);
            }
        }
    }

    proptest! {
        // Post-stall lift never exceeds CL_max (nor goes below min(CL_min, −C_N90/2)) and drag
        // stays above CD_min, over the whole circle of α.
        #[test]
        fn static_lift_stays_within_limits(alpha in -std::f64::consts::PI..std::f64::consts::PI) {
            let m = spec().build("aero").unwrap();
            let (cl, cd) = m.static_lift_drag(alpha);
            prop_assert!((-0.8 - 1e-12..=1.3 + 1e-12).contains(&cl), "CL {cl}");
            prop_assert!(cd >= 0.0100893 - 1e-12, "CD {cd}");
        }

        // Body-axis conversion is a rotation: |(CX, CZ)| = |(CD, CL)|.
        #[test]
        fn to_body_preserves_magnitude(alpha in -3.0f64..3.0) {
            let m = spec().build("aero").unwrap();
            let c = m.coefficients(&input(alpha.to_degrees()));
            let b = c.to_body(alpha);
            let lhs = b.cx.hypot(b.cz);
            let rhs = c.drag.hypot(c.lift);
            prop_assert!((lhs - rhs).abs() <= 1e-12 * rhs.max(1.0));
        }
    }

    #[test]
    fn to_body_at_zero_and_ninety_degrees() {
        let c = AeroCoefficients {
            lift: 1.0,
            drag: 0.1,
            ..AeroCoefficients::default()
        };
        let b = c.to_body(0.0);
        assert_relative_eq!(b.cx, -0.1, epsilon = 1e-15);
        assert_relative_eq!(b.cz, -1.0, epsilon = 1e-15);
        // At α = 90° the relative wind comes from below: drag points up (−z), lift forward (+x).
        let b = c.to_body(std::f64::consts::FRAC_PI_2);
        assert_relative_eq!(b.cx, 1.0, epsilon = 1e-15);
        assert_relative_eq!(b.cz, -0.1, epsilon = 1e-15);
    }

    #[test]
    fn control_and_rate_signs() {
        let m = spec().build("aero").unwrap();
        let base = m.coefficients(&input(2.0));
        let with = |f: &dyn Fn(&mut AeroInput)| {
            let mut i = input(2.0);
            f(&mut i);
            m.coefficients(&i)
        };
        // Positive elevator (trailing edge down): more lift, nose-down moment.
        let c = with(&|i| i.controls.elevator_rad = 0.05);
        assert!(c.lift > base.lift && c.pitch < base.pitch);
        // Positive aileron: negative rolling moment (crate convention).
        assert!(with(&|i| i.controls.aileron_rad = 0.05).roll < 0.0);
        // Positive rudder (trailing edge left): negative yawing moment, positive side force.
        let c = with(&|i| i.controls.rudder_rad = 0.05);
        assert!(c.yaw < 0.0 && c.side_force > 0.0);
        // Roll damping: Clp·p·b/2V with p = 1 rad/s.
        let c = with(&|i| i.rates_air_body_radps.x = 1.0);
        assert_relative_eq!(c.roll, -0.5268 * 3.5052 / 40.0, epsilon = 1e-12);
        // Induced drag follows the total lift: the elevator's lift costs polar drag.
        let c = with(&|i| i.controls.elevator_rad = 0.05);
        let polar = m.drag_polar();
        assert_relative_eq!(c.drag, polar.drag_coefficient(c.lift), epsilon = 1e-12);
    }

    #[test]
    fn zero_airspeed_stays_finite() {
        let m = spec().build("aero").unwrap();
        let mut i = input(5.0);
        i.airspeed_mps = 0.0;
        i.rates_air_body_radps = Vector3::new(1.0, 1.0, 1.0);
        let c = m.coefficients(&i);
        for v in [c.lift, c.drag, c.side_force, c.roll, c.pitch, c.yaw] {
            assert!(v.is_finite());
        }
        // The rate terms vanish at V = 0 (the fade of `nondimensional_rate`).
        assert_relative_eq!(c.roll, 0.0, epsilon = 0.0);
    }

    #[test]
    fn invalid_spec_names_the_field() {
        let mut s = spec();
        s.lift.alpha = -1.0;
        assert_eq!(
            s.build("aero").unwrap_err().to_string(),
            "`aero.lift.alpha`: expected a positive lift-curve slope, 1/rad, found -1"
        );
        let mut s = spec();
        s.stall.flat_plate_normal_cd = 3.0;
        assert!(
            s.build("aero")
                .unwrap_err()
                .to_string()
                .starts_with("`aero.stall.flat_plate_normal_cd`")
        );
        let mut s = spec();
        s.yaw.r = f64::NAN;
        assert!(
            s.build("aero")
                .unwrap_err()
                .to_string()
                .starts_with("`aero.yaw.r`: expected a finite number")
        );
    }
}
