//! Panels, horseshoe vortices, the influence matrices and their factorisation.

use std::f64::consts::PI;

use nalgebra::{DMatrix, Vector3};

use crate::error::VlmError;
use crate::geometry::{Configuration, Reference, Section, Surface};

type V3 = Vector3<f64>;

/// One horseshoe vortex and its control point.
#[derive(Debug, Clone)]
pub(crate) struct Panel {
    /// Bound-leg ends (quarter chord of the panel), left to right seen from behind.
    pub(crate) a: V3,
    pub(crate) b: V3,
    /// The segments that carry a Kutta–Joukowski force: (midpoint, vector along the vortex)
    /// of the bound leg and of the two trailing legs over the surface, from the trailing edge
    /// to a and from b to the trailing edge (AVL's trailing-leg forces).
    pub(crate) segments: [(V3, V3); 3],
    /// Control point (three-quarter chord of the panel, strip centre).
    pub(crate) cp: V3,
    /// Unit normal including incidence and camber slope.
    pub(crate) normal: V3,
    /// The control that moves this panel and ∂n/∂δ (per unit control variable).
    pub(crate) control: Option<(usize, V3)>,
}

/// A spanwise strip: its chordwise panels and its edges (y, z) for the Trefftz plane.
#[derive(Debug, Clone)]
pub(crate) struct Strip {
    pub(crate) panels: std::ops::Range<usize>,
    pub(crate) a: V3,
    pub(crate) b: V3,
}

/// Velocity at `p` induced by a straight vortex segment from `a` to `b` of unit strength
/// (Biot–Savart in the form of Drela's AVL `VORVEL`: (r₁×r₂)(|r₁|+|r₂|) /
/// (4π |r₁||r₂| (|r₁||r₂| + r₁·r₂))); zero on the segment's line.
fn segment(p: &V3, a: &V3, b: &V3) -> V3 {
    let r1 = p - a;
    let r2 = p - b;
    let n1 = r1.norm();
    let n2 = r2.norm();
    let c = r1.cross(&r2);
    let nn = n1 * n2;
    // On the line through a and b (within 1e-10 of the lengths): no induced velocity.
    if c.norm_squared() <= 1e-20 * nn * nn || nn == 0.0 {
        return V3::zeros();
    }
    c * ((n1 + n2) / (4.0 * PI * nn * (nn + r1.dot(&r2))))
}

/// Velocity at `p` induced by a semi-infinite vortex of unit strength from `a` to +∞ along x:
/// (x̂×r)/(4π|r|(|r| − r·x̂)), r = p − a; zero on its line.
fn trailing(p: &V3, a: &V3) -> V3 {
    let r = p - a;
    let n = r.norm();
    let rho2 = r.y * r.y + r.z * r.z;
    if rho2 <= 1e-20 * n * n || n == 0.0 {
        return V3::zeros();
    }
    V3::new(0.0, -r.z, r.y) / (4.0 * PI * n * (n - r.x))
}

/// Distinct points (within 1e-9 m), each with an index.
#[derive(Default)]
struct Dedup {
    points: Vec<V3>,
    map: std::collections::HashMap<[i64; 3], usize>,
}

impl Dedup {
    fn index(&mut self, p: &V3) -> usize {
        let key = [p.x, p.y, p.z].map(|c| (c * 1e9).round() as i64);
        *self.map.entry(key).or_insert_with(|| {
            self.points.push(*p);
            self.points.len() - 1
        })
    }
}

/// The velocity field of all horseshoes of unit circulation.
struct Field<'a> {
    panels: &'a [Panel],
    nodes: &'a [V3],
    node_index: &'a [[usize; 2]],
}

impl Field<'_> {
    /// Calls `out(j, v_j(p))` for every horseshoe j: trailing leg from +∞ to a, bound leg
    /// a → b, trailing leg b → +∞ (AVL's legs along the x axis). Each trailing node's
    /// semi-infinite leg is evaluated once into `trail`.
    fn at(&self, p: &V3, trail: &mut [V3], mut out: impl FnMut(usize, V3)) {
        for (t, node) in trail.iter_mut().zip(self.nodes) {
            *t = trailing(p, node);
        }
        for (j, (panel, [ia, ib])) in self.panels.iter().zip(self.node_index).enumerate() {
            out(j, segment(p, &panel.a, &panel.b) + trail[*ib] - trail[*ia]);
        }
    }
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

fn lerp3(a: &[f64; 3], b: &[f64; 3], t: f64) -> V3 {
    V3::new(
        lerp(a[0], b[0], t),
        lerp(a[1], b[1], t),
        lerp(a[2], b[2], t),
    )
}

/// AVL's panel normal: perpendicular to the bound leg `l` and to the camber-line direction
/// ĉ = cos θ x̂ − sin θ ŝ, where ŝ = (0, −l_z, l_y)/|…| is the strip's normal in the y–z plane
/// and θ the local incidence (twist minus camber slope angle). n = ĉ × l / |ĉ × l|.
fn normal(l: &V3, theta: f64) -> V3 {
    let s = V3::new(0.0, -l.z, l.y).normalize();
    let (st, ct) = theta.sin_cos();
    let c = V3::new(ct, -st * s.y, -st * s.z);
    c.cross(l).normalize()
}

/// Panels of each interval in proportion to its length in the y–z plane, at least one each,
/// `total` in all (largest remainder).
fn share_panels(sections: &[Section], total: usize) -> Vec<usize> {
    let lengths: Vec<f64> = sections
        .windows(2)
        .map(|w| {
            (w[1].leading_edge_m[1] - w[0].leading_edge_m[1])
                .hypot(w[1].leading_edge_m[2] - w[0].leading_edge_m[2])
        })
        .collect();
    let sum: f64 = lengths.iter().sum();
    // The fraction first (`total · l` overflows for a huge l), kept within [0, total]: every
    // loop below then ends within `total` passes.
    let target: Vec<f64> = lengths
        .iter()
        .map(|l| {
            let t = total as f64 * (l / sum);
            if t.is_nan() {
                0.0
            } else {
                t.clamp(0.0, total as f64)
            }
        })
        .collect();
    let mut n: Vec<usize> = target.iter().map(|t| (t.floor() as usize).max(1)).collect();
    while n.iter().sum::<usize>() < total {
        let i = (0..n.len())
            .max_by(|&i, &j| (target[i] - n[i] as f64).total_cmp(&(target[j] - n[j] as f64)))
            .unwrap_or(0);
        n[i] += 1;
    }
    while n.iter().sum::<usize>() > total {
        let Some(i) = (0..n.len())
            .filter(|&i| n[i] > 1)
            .min_by(|&i, &j| (target[i] - n[i] as f64).total_cmp(&(target[j] - n[j] as f64)))
        else {
            break;
        };
        n[i] -= 1;
    }
    n
}

/// y → −y.
fn reflect(v: &V3) -> V3 {
    V3::new(v.x, -v.y, v.z)
}

/// A panel before its normal is built: the local incidence θ (twist minus camber slope
/// angle) and the control's gain·ĥ (ĥ the unit hinge axis).
struct RawPanel {
    a: V3,
    b: V3,
    cp: V3,
    /// Trailing-edge points behind a and b.
    ta: V3,
    tb: V3,
    theta: f64,
    control: Option<(usize, V3)>,
}

impl RawPanel {
    fn build(self) -> Panel {
        let n = normal(&(self.b - self.a), self.theta);
        Panel {
            a: self.a,
            b: self.b,
            segments: [
                (0.5 * (self.a + self.b), self.b - self.a),
                (0.5 * (self.ta + self.a), self.a - self.ta),
                (0.5 * (self.b + self.tb), self.tb - self.b),
            ],
            cp: self.cp,
            normal: n,
            // ∂n/∂δ = gain·(ĥ × n): the normal turned right-handed about the hinge axis.
            control: self.control.map(|(k, axis)| (k, axis.cross(&n))),
        }
    }

    /// The mirror image about y = 0: ends swapped so that a stays left of b, the same
    /// incidence, and the hinge axis −(reflected ĥ) for a symmetric control (both trailing
    /// edges move the same way), +(reflected ĥ) for an antisymmetric one.
    fn image(&self, control_sign: &dyn Fn(usize) -> f64) -> RawPanel {
        RawPanel {
            a: reflect(&self.b),
            b: reflect(&self.a),
            cp: reflect(&self.cp),
            ta: reflect(&self.tb),
            tb: reflect(&self.ta),
            theta: self.theta,
            control: self
                .control
                .map(|(k, axis)| (k, -control_sign(k) * reflect(&axis))),
        }
    }
}

/// Panels and strips of one surface (its mirror image after it when mirrored).
fn panel_surface(
    surface: &Surface,
    control_index: &dyn Fn(&str) -> usize,
    panels: &mut Vec<Panel>,
    strips: &mut Vec<Strip>,
) {
    let counts = share_panels(&surface.sections, surface.spanwise_panels);
    let xi = surface
        .chordwise_spacing
        .fractions(surface.chordwise_panels);
    let mut raw: Vec<(Vec<RawPanel>, V3, V3)> = Vec::new();
    let mut signs: Vec<(usize, f64)> = Vec::new();
    for (w, &n) in surface.sections.windows(2).zip(&counts) {
        let (s0, s1) = (&w[0], &w[1]);
        let eta = surface.spanwise_spacing.fractions(n);
        let hinge = s0.control.as_ref().map(|c| {
            let h = c.hinge_chord_fraction;
            let p0 = V3::from(s0.leading_edge_m) + V3::x() * (h * s0.chord_m);
            let p1 = V3::from(s1.leading_edge_m) + V3::x() * (h * s1.chord_m);
            let k = control_index(&c.name);
            signs.push((k, if c.symmetric { 1.0 } else { -1.0 }));
            (k, h, c.gain * (p1 - p0).normalize())
        });
        for e in eta.windows(2) {
            let (ea, eb) = (e[0], e[1]);
            let em = 0.5 * (ea + eb);
            let le_a = lerp3(&s0.leading_edge_m, &s1.leading_edge_m, ea);
            let le_b = lerp3(&s0.leading_edge_m, &s1.leading_edge_m, eb);
            let le_m = 0.5 * (le_a + le_b);
            let c_a = lerp(s0.chord_m, s1.chord_m, ea);
            let c_b = lerp(s0.chord_m, s1.chord_m, eb);
            let c_m = 0.5 * (c_a + c_b);
            let twist = lerp(s0.twist_rad, s1.twist_rad, em);
            let strip: Vec<RawPanel> = xi
                .windows(2)
                .map(|x| {
                    let dx = x[1] - x[0];
                    let xq = x[0] + 0.25 * dx;
                    let xc = x[0] + 0.75 * dx;
                    let slope = lerp(s0.camber.slope(xc), s1.camber.slope(xc), em);
                    RawPanel {
                        a: le_a + V3::x() * (xq * c_a),
                        b: le_b + V3::x() * (xq * c_b),
                        cp: le_m + V3::x() * (xc * c_m),
                        ta: le_a + V3::x() * c_a,
                        tb: le_b + V3::x() * c_b,
                        theta: twist - slope.atan(),
                        control: hinge.and_then(|(k, h, axis)| (xc > h).then_some((k, axis))),
                    }
                })
                .collect();
            raw.push((strip, le_a, le_b));
        }
    }
    let sign = |k: usize| signs.iter().find(|(j, _)| *j == k).map_or(1.0, |(_, s)| *s);
    let images: Vec<(Vec<RawPanel>, V3, V3)> = if surface.mirror {
        raw.iter()
            .map(|(strip, a, b)| {
                (
                    strip.iter().map(|p| p.image(&sign)).collect(),
                    reflect(b),
                    reflect(a),
                )
            })
            .collect()
    } else {
        Vec::new()
    };
    for (strip, a, b) in raw.into_iter().chain(images) {
        let start = panels.len();
        panels.extend(strip.into_iter().map(RawPanel::build));
        strips.push(Strip {
            panels: start..panels.len(),
            a,
            b,
        });
    }
}

/// The lattice of a configuration: panels, the factorised influence matrix and the unit
/// solutions. Built once, solved for any flight condition.
#[derive(Debug, Clone)]
pub struct Lattice {
    pub(crate) reference: Reference,
    pub(crate) panels: Vec<Panel>,
    /// The distinct force-segment midpoints, and for each panel the index of its bound,
    /// left-leg and right-leg midpoint there.
    pub(crate) points: Vec<V3>,
    pub(crate) segment_point: Vec<[usize; 3]>,
    pub(crate) strips: Vec<Strip>,
    /// Control names, in order of first appearance.
    pub(crate) controls: Vec<String>,
    /// LU factors of the normalwash influence matrix A (A_ij = v_j(cp_i)·n_i).
    pub(crate) lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    /// Velocity components at the force segments' midpoints ([`Self::points`]) per unit
    /// circulation (x, y, z), P × N.
    pub(crate) bound_influence: [DMatrix<f64>; 3],
    /// Unit solutions Γ for the six unit inputs (freestream x, y, z; rotation x, y, z), N × 6.
    pub(crate) unit_gamma: DMatrix<f64>,
    /// Induced velocity of the unit solutions at the segment midpoints (x, y, z), P × 6.
    pub(crate) unit_induced: [DMatrix<f64>; 3],
    /// Trefftz-plane velocity (y, z) at strip centres per unit strip circulation.
    pub(crate) trefftz: [DMatrix<f64>; 2],
}

impl Lattice {
    /// Validates `config`, orients each surface ([`Surface::oriented`]: a surface listed tip
    /// first or drawn on the left of its mirror plane means what the same surface listed root
    /// to tip on the right means), builds the panels, factorises the influence matrix and
    /// solves for the six unit freestream and rotation inputs.
    pub fn new(config: &Configuration) -> Result<Self, VlmError> {
        config.validate()?;
        let surfaces: Vec<Surface> = config.surfaces.iter().map(|s| s.oriented().0).collect();
        // Control names in order of first appearance in the file (before orienting).
        let mut controls: Vec<String> = Vec::new();
        for s in &config.surfaces {
            for c in s.sections.iter().filter_map(|sec| sec.control.as_ref()) {
                if !controls.contains(&c.name) {
                    controls.push(c.name.clone());
                }
            }
        }
        let index = |name: &str| controls.iter().position(|c| c == name).unwrap_or(0);
        let mut panels = Vec::new();
        let mut strips = Vec::new();
        for s in &surfaces {
            panel_surface(s, &index, &mut panels, &mut strips);
        }
        let n = panels.len();
        let reference = config.reference;
        // Shared points: coincident trailing-leg nodes (a strip's b is its neighbour's a) and
        // coincident force-segment midpoints (a strip's right legs are its neighbour's left
        // legs) are evaluated once.
        let mut nodes = Dedup::default();
        let node_index: Vec<[usize; 2]> = panels
            .iter()
            .map(|p| [nodes.index(&p.a), nodes.index(&p.b)])
            .collect();
        let mut points = Dedup::default();
        let segment_point: Vec<[usize; 3]> = panels
            .iter()
            .map(|p| p.segments.map(|(mid, _)| points.index(&mid)))
            .collect();
        let field = Field {
            panels: &panels,
            nodes: &nodes.points,
            node_index: &node_index,
        };
        let mut trail = vec![V3::zeros(); nodes.points.len()];
        let mut aic = DMatrix::zeros(n, n);
        for (i, pi) in panels.iter().enumerate() {
            field.at(&pi.cp, &mut trail, |j, v| aic[(i, j)] = v.dot(&pi.normal));
        }
        let np = points.points.len();
        let mut bx = DMatrix::zeros(np, n);
        let mut by = DMatrix::zeros(np, n);
        let mut bz = DMatrix::zeros(np, n);
        for (k, p) in points.points.iter().enumerate() {
            field.at(p, &mut trail, |j, v| {
                bx[(k, j)] = v.x;
                by[(k, j)] = v.y;
                bz[(k, j)] = v.z;
            });
        }
        let lu = aic.lu();
        let r = V3::from(reference.point_m);
        let rhs = DMatrix::from_fn(n, 6, |i, a| {
            let p = &panels[i];
            if a < 3 {
                -p.normal[a]
            } else {
                // Flow velocity of a unit rotation e_m: −e_m × (cp − r).
                let mut e = V3::zeros();
                e[a - 3] = 1.0;
                e.cross(&(p.cp - r)).dot(&p.normal)
            }
        });
        let unit_gamma = lu.solve(&rhs).ok_or_else(|| singular(config, n))?;
        if unit_gamma.iter().any(|g| !g.is_finite()) {
            return Err(singular(config, n));
        }
        let unit_induced = [&bx * &unit_gamma, &by * &unit_gamma, &bz * &unit_gamma];
        let m = strips.len();
        let mut ty = DMatrix::zeros(m, m);
        let mut tz = DMatrix::zeros(m, m);
        for (i, si) in strips.iter().enumerate() {
            let p = 0.5 * (si.a + si.b);
            for (j, sj) in strips.iter().enumerate() {
                // Two infinite 2D vortices: +Γ along +x at b, −Γ at a.
                let v = line_vortex_2d(&p, &sj.b) - line_vortex_2d(&p, &sj.a);
                ty[(i, j)] = v.y;
                tz[(i, j)] = v.z;
            }
        }
        Ok(Lattice {
            reference,
            points: points.points,
            segment_point,
            panels,
            strips,
            controls,
            lu,
            bound_influence: [bx, by, bz],
            unit_gamma,
            unit_induced,
            trefftz: [ty, tz],
        })
    }

    /// Number of horseshoe vortices.
    pub fn panel_count(&self) -> usize {
        self.panels.len()
    }

    /// Control names, in the order of [`crate::Derivatives::controls`].
    pub fn control_names(&self) -> &[String] {
        &self.controls
    }

    /// The reference quantities.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }
}

/// Above this ratio of a chord to its surface's length along the span, a singular influence
/// matrix is blamed on that chord (assumed: a plate a hundred times longer than wide is no
/// lifting surface, and such a chord is usually a unit mistake).
const CHORD_SPAN_RATIO: f64 = 100.0;

/// The error of a singular influence matrix: naming the chord when one is out of all
/// proportion to its surface's span, else [`VlmError::Singular`].
fn singular(config: &Configuration, panels: usize) -> VlmError {
    for (i, s) in config.surfaces.iter().enumerate() {
        let span: f64 = s
            .sections
            .windows(2)
            .map(|w| {
                (w[1].leading_edge_m[1] - w[0].leading_edge_m[1])
                    .hypot(w[1].leading_edge_m[2] - w[0].leading_edge_m[2])
            })
            .sum();
        for (j, sec) in s.sections.iter().enumerate() {
            if sec.chord_m > CHORD_SPAN_RATIO * span {
                return VlmError::field(
                    format!("surfaces[{i}].sections[{j}].chord_m"),
                    format!(
                        "a chord the lattice can resolve: the influence matrix is singular, and this chord is {:.3e} times the length of surface '{}' along the span ({span} m; is it in metres?)",
                        sec.chord_m / span,
                        s.name
                    ),
                    sec.chord_m,
                );
            }
        }
    }
    VlmError::Singular { panels }
}

/// Velocity in the y–z plane at `p` of an infinite vortex of unit strength along +x through `a`:
/// x̂ × d / (2π|d|²), d = (p − a) projected on the plane.
fn line_vortex_2d(p: &V3, a: &V3) -> V3 {
    let d = V3::new(0.0, p.y - a.y, p.z - a.z);
    let d2 = d.norm_squared();
    if d2 < 1e-24 {
        return V3::zeros();
    }
    V3::new(0.0, -d.z, d.y) / (2.0 * PI * d2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_segment_approaches_the_infinite_line() {
        // |v| = Γ/(2π h) for an infinite line at distance h.
        let v = segment(
            &V3::new(0.0, 0.0, 2.0),
            &V3::new(-1e6, 0.0, 0.0),
            &V3::new(1e6, 0.0, 0.0),
        );
        assert!((v.norm() - 1.0 / (4.0 * PI)).abs() < 1e-9);
        // Right-handed about +x: at +z the velocity points −y.
        assert!(v.y < 0.0);
    }

    #[test]
    fn trailing_leg_is_half_an_infinite_line_beside_its_start() {
        let v = trailing(&V3::new(0.0, 1.0, 0.0), &V3::zeros());
        assert!((v.z - 1.0 / (4.0 * PI)).abs() < 1e-15);
        let far = segment(
            &V3::new(0.0, 1.0, 0.0),
            &V3::zeros(),
            &V3::new(1e7, 0.0, 0.0),
        );
        assert!((far - v).norm() < 1e-8);
    }

    #[test]
    fn velocity_is_zero_on_the_vortex_line() {
        let a = V3::new(0.0, -1.0, 0.0);
        let b = V3::new(0.0, 1.0, 0.0);
        assert_eq!(segment(&V3::zeros(), &a, &b), V3::zeros());
        assert_eq!(trailing(&V3::new(3.0, 1.0, 0.0), &b), V3::zeros());
    }
}
