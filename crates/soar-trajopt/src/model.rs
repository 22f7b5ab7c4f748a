//! The point-mass equations in the form the collocation differentiates: generic over the scalar
//! (`f64` or a `num-dual` dual number), for a horizontal wind `k·w(h)·d` that depends on height
//! only. Test `equations_match_soar_dynamics` proves them equal to `soar-dynamics`'
//! `PointMassModel` derivative.
//!
//! State `x = (n, e, h, V, γ, ψ)` (north, east, height **up**, airspeed, air-relative
//! flight-path angle and heading), controls `u = (CL, μ)`. With `d = (d_n, d_e)` the downwind
//! unit vector, `a = d_n·cosψ + d_e·sinψ` and `c = −d_n·sinψ + d_e·cosψ`, and the wind rate along
//! the path `Ẇ = k·w′(h)·V·sinγ` (along `d`), soar-dynamics' §4.1 equations become
//!
//! ```text
//! ṅ = V·cosγ·cosψ + k·w·d_n      ė = V·cosγ·sinψ + k·w·d_e      ḣ = V·sinγ
//! V̇ = −D/m − g·sinγ − Ẇ·cosγ·a
//! γ̇ = (L·cosμ/m − g·cosγ + Ẇ·sinγ·a)/V
//! ψ̇ = (L·sinμ/m − Ẇ·c)/(V·cosγ)
//! ```

use num_dual::DualNum;

/// The scalars the equations are evaluated in: `f64` and num-dual's dual numbers over `f64`.
pub(crate) trait Num: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Num for T {}
use soar_atmosphere::{Atmosphere, AtmosphereModel, WindModel, profiles::LOG_SHEAR_FLOOR_M};

use crate::error::TrajoptError;
use crate::problem::{Air, Problem};

/// A wind speed profile `w(h)` (m/s) along a fixed downwind direction, as the collocation sees
/// it. Values and slopes equal those of the soar-atmosphere model they come from, except exactly
/// in the band about a log or power law's floor ([`blend_half_width_m`]) and below the ground
/// (BELOW_GROUND), where the collocation's profile is smooth and the simulator's is not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Profile {
    /// No wind.
    Still,
    /// `w = U` everywhere.
    Uniform { speed_mps: f64 },
    /// `w = W0 + β·clamp(h, 0, top)`.
    Linear {
        ground_mps: f64,
        gradient_per_s: f64,
        top_m: f64,
    },
    /// `w = s·ln(h/z0)` above `floor`, linear to 0 at the ground below, blended over
    /// `floor ± blend` ([`blend_half_width_m`]).
    Log {
        scale_mps: f64,
        z0_m: f64,
        floor_m: f64,
        blend_m: f64,
    },
    /// `w = Wref·(h/href)^p` above `floor`, linear to 0 below, blended over `floor ± blend`.
    Power {
        reference_mps: f64,
        reference_m: f64,
        exponent: f64,
        floor_m: f64,
        blend_m: f64,
    },
}

/// BELOW_GROUND: the profiles' lowest segment is continued below the ground (h < 0), where
/// soar-atmosphere holds the wind at its ground value. A flight never gets there — the
/// simulator stops at ground contact and the collocation's floor is at or above the ground —
/// but a cycle that rides a floor at the ground would otherwise sit exactly on a jump of w′,
/// and the trial points of the solver may step below it.
///
/// Half-width of the band about a log or power law's floor (3 ft) where the collocation blends
/// the linear segment below into the profile above, m.
///
/// Why: the simulator's profile (soar-atmosphere) is linear below its floor and logarithmic
/// (or a power law) above, so its gradient w′ — and with it the dynamic-soaring term `Ẇ` of
/// the equations of motion — *jumps* at the floor (3.4× for the MIL-F-8785C profile over the
/// sea's roughness). A Newton method cannot converge on a cycle whose lowest arc crosses a
/// discontinuity of its own equations: every scenario with its floor at the ground failed so.
/// Over `floor ± ε` the collocation uses `(1 − S)·w_lin + S·w_profile` with the quintic
/// smoothstep `S(t) = 6t⁵ − 15t⁴ + 10t³` (C² at both ends, so the Hessian is defined
/// everywhere); it equals the simulator's profile outside the band, and inside it differs by
/// less than `|Δw′|·ε/4` (0.1 m/s for a 9 m/s MIL-F-8785C wind at 20 ft). The forward
/// verification flies the simulator's own profile, so a cycle that the blend would favour
/// falsely fails its closure check. ε = 5 cm (assumed: 5 % of the floor), at most a quarter of
/// the distance from the roughness length to the floor.
pub(crate) fn blend_half_width_m(floor_m: f64, z0_m: f64) -> f64 {
    (0.05f64).min(0.25 * (floor_m - z0_m)).max(0.0)
}

/// `(1 − S)·a + S·b` over `[floor − ε, floor + ε]`, with `(a, a′)` and `(b, b′)` the two pieces
/// and their slopes: the blended value and slope.
fn blend<D: Num>(h: D, floor_m: f64, eps: f64, a: (D, D), b: (D, D)) -> (D, D) {
    let t = (h - (floor_m - eps)) * (0.5 / eps);
    let t2 = t * t;
    let t3 = t2 * t;
    let s = t3 * (t * (t * 6.0 - 15.0) + 10.0);
    let ds = t2 * (t * (t * 30.0 - 60.0) + 30.0) * (0.5 / eps);
    let one = D::from(1.0);
    (
        a.0 * (one - s) + b.0 * s,
        a.1 * (one - s) + b.1 * s + (b.0 - a.0) * ds,
    )
}

impl Profile {
    /// The profile and downwind unit vector `(d_n, d_e)` of a supported wind model.
    pub(crate) fn from_wind(wind: &WindModel) -> Result<(Self, [f64; 2]), TrajoptError> {
        let dir = |from_deg: f64| {
            let d = soar_atmosphere::downwind_unit_ned(from_deg);
            [d.x, d.y]
        };
        Ok(match wind {
            WindModel::Still => (Self::Still, [1.0, 0.0]),
            WindModel::Uniform(m) => (
                Self::Uniform {
                    speed_mps: m.spec().speed_mps,
                },
                dir(m.spec().from_deg),
            ),
            WindModel::LinearGradient(m) => {
                let s = m.spec();
                (
                    Self::Linear {
                        ground_mps: s.ground_speed_mps,
                        gradient_per_s: s.gradient_per_s,
                        top_m: s.top_height_m,
                    },
                    dir(s.from_deg),
                )
            }
            WindModel::LogarithmicShear(m) => {
                let z0 = m.z0_m();
                let ln20 = (soar_atmosphere::profiles::LOG_SHEAR_REFERENCE_HEIGHT_M / z0).ln();
                let floor_m = LOG_SHEAR_FLOOR_M.max(z0);
                (
                    Self::Log {
                        scale_mps: m.w20_mps() / ln20,
                        z0_m: z0,
                        floor_m,
                        blend_m: blend_half_width_m(floor_m, z0),
                    },
                    dir(m.spec().from_deg),
                )
            }
            WindModel::PowerLaw(m) => {
                let s = m.spec();
                (
                    Self::Power {
                        reference_mps: s.reference_speed_mps,
                        reference_m: s.reference_height_m,
                        exponent: s.exponent,
                        floor_m: s.floor_height_m,
                        blend_m: blend_half_width_m(s.floor_height_m, 0.0),
                    },
                    dir(s.from_deg),
                )
            }
            _ => {
                return Err(TrajoptError::invalid(
                    "wind",
                    "Still, Uniform, LinearGradient, LogarithmicShear or PowerLaw (a horizontal wind of height only)",
                    "another wind model",
                ));
            }
        })
    }

    /// Wind speed (m/s) and its height derivative (1/s) at height `h`.
    #[inline]
    pub(crate) fn speed_and_gradient<D: Num>(&self, h: D) -> (D, D) {
        let hr = h.re();
        match *self {
            Self::Still => (D::from(0.0), D::from(0.0)),
            Self::Uniform { speed_mps } => (D::from(speed_mps), D::from(0.0)),
            Self::Linear {
                ground_mps,
                gradient_per_s,
                top_m,
            } => {
                if hr >= top_m {
                    (D::from(ground_mps + gradient_per_s * top_m), D::from(0.0))
                } else {
                    // Below the ground too (BELOW_GROUND).
                    (h * gradient_per_s + ground_mps, D::from(gradient_per_s))
                }
            }
            Self::Log {
                scale_mps,
                z0_m,
                floor_m,
                blend_m,
            } => {
                let slope = scale_mps * (floor_m / z0_m).ln() / floor_m;
                let linear = || (h * slope, D::from(slope));
                let log = || ((h / z0_m).ln() * scale_mps, h.recip() * scale_mps);
                if hr >= floor_m + blend_m {
                    log()
                } else if hr > floor_m - blend_m {
                    blend(h, floor_m, blend_m, linear(), log())
                } else {
                    // Below the ground too (BELOW_GROUND), so that w′ is continuous at h = 0.
                    linear()
                }
            }
            Self::Power {
                reference_mps,
                reference_m,
                exponent,
                floor_m,
                blend_m,
            } => {
                let slope = reference_mps * (floor_m / reference_m).powf(exponent) / floor_m;
                let linear = || (h * slope, D::from(slope));
                let power = || {
                    let w = (h / reference_m).powf(exponent) * reference_mps;
                    (w, w / h * exponent)
                };
                if hr >= floor_m + blend_m {
                    power()
                } else if hr > floor_m - blend_m {
                    blend(h, floor_m, blend_m, linear(), power())
                } else {
                    // Below the ground too (BELOW_GROUND).
                    linear()
                }
            }
        }
    }

    /// Largest dw/dh above `floor_m` (1/s), sampled; 0 when the wind has no gradient there.
    pub(crate) fn max_gradient_above(&self, floor_m: f64) -> f64 {
        (0..200)
            .map(|i| {
                let h = floor_m.max(0.0) + 0.001 + f64::from(i) * (1.0 + 0.05 * f64::from(i));
                self.speed_and_gradient(h).1.abs()
            })
            .fold(0.0, f64::max)
    }
}

/// Density as the collocation sees it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum DensityModel {
    Constant(f64),
    /// An atmosphere: value from the model, first and second derivatives by central differences
    /// of step [`DENSITY_STEP_M`] (truncation ~ρ·(δ/H)²/6 ≈ 2e-9 relative for the ISA's
    /// scale height H ≈ 9 km; the equations only need ρ′ to that accuracy).
    Atmosphere(AtmosphereModel),
}

/// Step of the density differences, m.
const DENSITY_STEP_M: f64 = 1.0;

impl DensityModel {
    #[inline]
    pub(crate) fn density<D: Num>(&self, h: D) -> D {
        match self {
            Self::Constant(rho) => D::from(*rho),
            Self::Atmosphere(atm) => {
                let h0 = h.re();
                let r = |z: f64| atm.state(z).density_kg_m3;
                let (rm, r0, rp) = (r(h0 - DENSITY_STEP_M), r(h0), r(h0 + DENSITY_STEP_M));
                let r1 = (rp - rm) / (2.0 * DENSITY_STEP_M);
                let r2 = (rp - 2.0 * r0 + rm) / (DENSITY_STEP_M * DENSITY_STEP_M);
                let dh = h - h0;
                dh * dh * (0.5 * r2) + dh * r1 + r0
            }
        }
    }
}

/// Everything the equations need, in SI.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Equations {
    pub(crate) mass_kg: f64,
    pub(crate) area_m2: f64,
    pub(crate) half_span_m: f64,
    pub(crate) g_mps2: f64,
    pub(crate) cd_min: f64,
    pub(crate) cl_at_min_drag: f64,
    pub(crate) induced_k: f64,
    pub(crate) profile: Profile,
    pub(crate) downwind: [f64; 2],
    pub(crate) density: DensityModel,
}

impl Equations {
    pub(crate) fn new(problem: &Problem) -> Result<Self, TrajoptError> {
        let (profile, downwind) = Profile::from_wind(&problem.wind)?;
        let a = &problem.aircraft;
        Ok(Self {
            mass_kg: a.mass_kg,
            area_m2: a.wing_area_m2,
            half_span_m: 0.5 * a.span_m,
            g_mps2: problem.gravity_mps2,
            cd_min: a.polar.cd_min,
            cl_at_min_drag: a.polar.cl_at_min_drag,
            induced_k: a.polar.k,
            profile,
            downwind,
            density: match &problem.air {
                Air::ConstantDensity { density_kg_m3 } => DensityModel::Constant(*density_kg_m3),
                Air::Atmosphere(m) => DensityModel::Atmosphere(m.clone()),
            },
        })
    }

    /// State derivative `dx/dt` at state `x = (n, e, h, V, γ, ψ)`, controls `(CL, μ)` and wind
    /// scale `k`.
    #[inline]
    pub(crate) fn rates<D: Num>(&self, x: &[D; 6], u: &[D; 2], k: D) -> [D; 6] {
        let [_, _, h, v, gamma, psi] = *x;
        let [cl, mu] = *u;
        let (w, dw) = self.profile.speed_and_gradient(h);
        let (w, dw) = (w * k, dw * k);
        let qs = self.density.density(h) * v * v * (0.5 * self.area_m2);
        let dcl = cl - self.cl_at_min_drag;
        let lift = qs * cl;
        let drag = qs * (dcl * dcl * self.induced_k + self.cd_min);
        let (sg, cg) = (gamma.sin(), gamma.cos());
        let (sp, cp) = (psi.sin(), psi.cos());
        let (smu, cmu) = (mu.sin(), mu.cos());
        let [dn, de] = self.downwind;
        let along = cp * dn + sp * de;
        let cross = cp * de - sp * dn;
        let wdot = dw * v * sg;
        let m = self.mass_kg;
        let g = self.g_mps2;
        [
            v * cg * cp + w * dn,
            v * cg * sp + w * de,
            v * sg,
            -drag / m - sg * g - wdot * cg * along,
            (lift * cmu / m - cg * g + wdot * sg * along) / v,
            (lift * smu / m - wdot * cross) / (v * cg),
        ]
    }

    /// Normal load factor `L/(m·g)`.
    #[inline]
    pub(crate) fn load_factor<D: Num>(&self, h: D, v: D, cl: D) -> D {
        self.density.density(h) * v * v * cl * (0.5 * self.area_m2 / (self.mass_kg * self.g_mps2))
    }

    /// Air-relative energy `m·g·h + ½·m·V²`, J.
    pub(crate) fn energy_j(&self, h: f64, v: f64) -> f64 {
        self.mass_kg * (self.g_mps2 * h + 0.5 * v * v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_gradients_are_derivatives_of_the_values() {
        let profiles = [
            Profile::Log {
                scale_mps: 1.3,
                z0_m: 0.03,
                floor_m: 0.9144,
                blend_m: 0.05,
            },
            Profile::Power {
                reference_mps: 8.0,
                reference_m: 10.0,
                exponent: 0.14,
                floor_m: 0.9144,
                blend_m: 0.05,
            },
            Profile::Linear {
                ground_mps: 1.0,
                gradient_per_s: 0.07,
                top_m: 300.0,
            },
        ];
        for p in profiles {
            for h in [0.5f64, 0.88, 0.9144, 0.95, 2.0, 17.0, 120.0] {
                let (_, dw): (f64, f64) = p.speed_and_gradient(h);
                let step = 1e-5;
                let num = (p.speed_and_gradient(h + step).0 - p.speed_and_gradient(h - step).0)
                    / (2.0 * step);
                // Central difference: O(step²·w‴) ≈ 1e-10 here, rounding ≈ 1e-11/step.
                assert!((num - dw).abs() < 1e-7 * (1.0 + dw.abs()), "{p:?} {h}");
            }
        }
    }
}
