//! Lifting surfaces described by sections, and the reference quantities of the coefficients.
//!
//! Coordinates are AVL's *geometry axes*: x aft, y right (starboard), z up, in metres, from an
//! arbitrary datum (AVL, `avl_doc.txt` "Geometry Input File"). A surface's chord lines lie along
//! x: twist (incidence), camber and control deflection rotate the panels' normal vectors only, the
//! lattice itself stays where the planform puts it (AVL's small-angle convention).

use serde::{Deserialize, Serialize};

use crate::error::VlmError;

/// How panel edges are spread over an interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Spacing {
    /// Equal intervals.
    Uniform,
    /// Cosine: edges at (1 − cos θ)/2 for θ equally spaced on [0, π], bunched at both ends.
    #[default]
    Cosine,
    /// Sine: edges at sin(θ) for θ equally spaced on [0, π/2], bunched at the outer end (a
    /// full-span cosine spacing seen on one half of a mirrored wing).
    Sine,
}

impl Spacing {
    /// The `n + 1` edge fractions of `n` panels on [0, 1].
    pub fn fractions(self, n: usize) -> Vec<f64> {
        (0..=n)
            .map(|i| {
                let t = i as f64 / n as f64;
                match self {
                    Spacing::Uniform => t,
                    Spacing::Cosine => 0.5 * (1.0 - (std::f64::consts::PI * t).cos()),
                    Spacing::Sine => (0.5 * std::f64::consts::PI * t).sin(),
                }
            })
            .collect()
    }
}

/// The camber line of a section's airfoil.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub enum Camber {
    /// A flat (symmetric) airfoil.
    #[default]
    Flat,
    /// A NACA 4-digit code such as `"2412"` (only the first two digits matter for the camber
    /// line: maximum camber m = first digit/100 at p = second digit/10 of the chord; Abbott and
    /// von Doenhoff, *Theory of Wing Sections*, 1959, section 6.4).
    Naca4(String),
    /// A camber line as (x/c, z/c) points, x/c increasing from 0 to 1 (straight lines between
    /// them).
    Line(Vec<(f64, f64)>),
}

impl Camber {
    /// The camber slope dz/dx at chord fraction `x` (x aft, z up).
    pub(crate) fn slope(&self, x: f64) -> f64 {
        match self {
            Camber::Flat => 0.0,
            Camber::Naca4(code) => {
                let (m, p) = naca4_parameters(code).unwrap_or((0.0, 0.0));
                if m == 0.0 || p == 0.0 {
                    0.0
                } else if x < p {
                    2.0 * m / (p * p) * (p - x)
                } else {
                    2.0 * m / ((1.0 - p) * (1.0 - p)) * (p - x)
                }
            }
            Camber::Line(points) => {
                let i = points
                    .windows(2)
                    .position(|w| x <= w[1].0)
                    .unwrap_or(points.len().saturating_sub(2));
                let (a, b) = (points[i], points[i + 1]);
                (b.1 - a.1) / (b.0 - a.0)
            }
        }
    }

    fn validate(&self, field: &str) -> Result<(), VlmError> {
        match self {
            Camber::Flat => Ok(()),
            Camber::Naca4(code) => naca4_parameters(code)
                .map(|_| ())
                .ok_or_else(|| VlmError::field(field, "a NACA 4-digit code such as \"2412\" (a cambered code needs a camber position digit > 0)", format!("{code:?}"))),
            Camber::Line(points) => {
                let ok = points.len() >= 2
                    && points.iter().all(|p| p.0.is_finite() && p.1.is_finite())
                    && points.windows(2).all(|w| w[1].0 > w[0].0)
                    && points[0].0 <= 0.0
                    && points[points.len() - 1].0 >= 1.0;
                if ok {
                    Ok(())
                } else {
                    Err(VlmError::field(
                        field,
                        "at least two finite (x/c, z/c) points with x/c strictly increasing from <= 0 to >= 1",
                        format!("{} points", points.len()),
                    ))
                }
            }
        }
    }
}

/// (m, p) of a NACA 4-digit code, `None` if it is not one.
fn naca4_parameters(code: &str) -> Option<(f64, f64)> {
    let digits: Vec<u32> = code
        .trim()
        .chars()
        .map(|c| c.to_digit(10))
        .collect::<Option<_>>()?;
    if digits.len() != 4 {
        return None;
    }
    let m = f64::from(digits[0]) / 100.0;
    let p = f64::from(digits[1]) / 10.0;
    if m > 0.0 && p == 0.0 {
        return None;
    }
    Some((m, p))
}

/// A control surface on the interval from its section to the next one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlSurface {
    /// Its name; surfaces sharing a name move together (one control variable).
    pub name: String,
    /// Hinge line position as a fraction of the chord from the leading edge (0 < x < 1).
    pub hinge_chord_fraction: f64,
    /// Surface deflection per unit control variable (rad/rad). Positive deflection is a
    /// right-handed rotation about the hinge line taken from this section towards the next
    /// (trailing edge down on a right wing defined root to tip; AVL's `CONTROL` convention).
    pub gain: f64,
    /// On a mirrored surface: `true` deflects the mirror image the same way (flap, elevator),
    /// `false` the opposite way (aileron). AVL's `SgnDup` +1 and −1.
    pub symmetric: bool,
}

/// A section: the airfoil at one spanwise station.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Section {
    /// Leading-edge position, geometry axes (x aft, y right, z up), m.
    pub leading_edge_m: [f64; 3],
    /// Chord along x, m.
    pub chord_m: f64,
    /// Incidence of the chord line, positive leading edge up (rad).
    #[serde(default)]
    pub twist_rad: f64,
    /// The camber line.
    #[serde(default)]
    pub camber: Camber,
    /// A control surface from this section to the next one.
    #[serde(default)]
    pub control: Option<ControlSurface>,
}

/// A lifting surface: sections joined by straight leading and trailing edges.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Surface {
    /// Its name.
    pub name: String,
    /// At least two sections, in order (root to tip for a wing).
    pub sections: Vec<Section>,
    /// Spanwise panels (strips) on the whole surface, one side; shared between the intervals in
    /// proportion to their length in the y–z plane, at least one each.
    pub spanwise_panels: usize,
    /// Spanwise spacing within each interval between sections.
    #[serde(default)]
    pub spanwise_spacing: Spacing,
    /// Chordwise panels per strip.
    pub chordwise_panels: usize,
    /// Chordwise spacing.
    #[serde(default)]
    pub chordwise_spacing: Spacing,
    /// Adds the mirror image about the plane y = 0 (AVL's `YDUPLICATE 0`).
    #[serde(default)]
    pub mirror: bool,
}

/// Reference quantities of the coefficients.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Reference area S, m².
    pub area_m2: f64,
    /// Reference chord c (pitching moment, q̂ = qc/2V), m.
    pub chord_m: f64,
    /// Reference span b (rolling and yawing moments, p̂ = pb/2V, r̂ = rb/2V), m.
    pub span_m: f64,
    /// Moment reference point (and centre of the rotation rates), geometry axes, m.
    pub point_m: [f64; 3],
}

/// Everything the lattice is built from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Configuration {
    /// The lifting surfaces.
    pub surfaces: Vec<Surface>,
    /// Reference quantities.
    pub reference: Reference,
}

fn positive(field: String, v: f64) -> Result<(), VlmError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(VlmError::field(field, "a finite number > 0", v))
    }
}

fn finite(field: String, v: f64) -> Result<(), VlmError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(VlmError::field(field, "a finite number", v))
    }
}

/// Largest coordinate or length accepted, m (assumed: a thousand kilometres, beyond any
/// aircraft, so that every difference and product of the geometry's numbers stays finite).
pub const MAX_LENGTH_M: f64 = 1e6;

/// A finite coordinate within ±[`MAX_LENGTH_M`].
fn coordinate(field: String, v: f64) -> Result<(), VlmError> {
    if v.is_finite() && v.abs() <= MAX_LENGTH_M {
        Ok(())
    } else {
        Err(VlmError::field(
            field,
            format!("a finite coordinate within +-{MAX_LENGTH_M:e} m (is it in metres?)"),
            v,
        ))
    }
}

/// A length > 0 and at most [`MAX_LENGTH_M`].
fn length(field: String, v: f64) -> Result<(), VlmError> {
    if v.is_finite() && v > 0.0 && v <= MAX_LENGTH_M {
        Ok(())
    } else {
        Err(VlmError::field(
            field,
            format!("a finite number > 0 and at most {MAX_LENGTH_M:e} m (is it in metres?)"),
            v,
        ))
    }
}

/// Most panels accepted: the dense influence matrix is factorised by an LU decomposition whose
/// time grows as the cube of the panel count. Measured on the shared 2-core development machine
/// (`cargo run --release -p soar-vlm --example lu_timing`, a mirrored wing, load average 3, the
/// whole of `Lattice::new`): 512 panels 0.06 s, 1024 0.32 s, 2048 3.1 s, 3008 9.5 s, 4000 24 s
/// (so 8000, the former limit, about 200 s and 3.5 GB). 3000 keeps one factorisation near
/// 10 s (the whole `soar import geometry` of a 2992-panel geometry took 12.3 s at load 2.6),
/// well under a minute; `--spans` factorises one lattice per span.
pub const MAX_PANELS: usize = 3000;

/// From this many panels on, [`Configuration::panel_warning`] warns that the factorisation
/// takes seconds (about 3 s at 2000 panels on the machine of [`MAX_PANELS`]).
pub const WARN_PANELS: usize = 2000;

/// Below this a distance in the y–z plane counts as zero, m (assumed: far below any
/// geometry's size, far above rounding of metre-sized coordinates).
const ZERO_M: f64 = 1e-9;

/// The (y, z) of a section's leading edge.
fn yz(s: &Section) -> [f64; 2] {
    [s.leading_edge_m[1], s.leading_edge_m[2]]
}

impl Surface {
    /// The surface as the lattice builds it (the orientation rule of docs/vlm.md), and what
    /// was changed to get there (empty when nothing).
    ///
    /// 1. A mirrored surface drawn on the left (every section at y <= 0) is replaced by its
    ///    mirror image, the right half (y → −y), with the gains of its symmetric controls
    ///    negated, so that each control moves the same panels the same way.
    /// 2. Sections run left to right (y increasing from the first section to the last) on a
    ///    surface more horizontal than vertical (|Δy| >= |Δz|), bottom to top (z increasing)
    ///    on one more vertical. A surface listed the other way is taken in reverse order; each
    ///    control stays on its interval (it moves to the section that now begins it) and its
    ///    gain is negated, as its hinge line now runs the other way.
    ///
    /// The upper side of every panel (where positive twist and camber turn the leading edge,
    /// and where the lift of a positive angle of attack points) is then the spanwise direction
    /// turned by +90° from y towards z: up on a horizontal surface, −y (left) on a fin.
    /// Call it on a surface that passed [`Configuration::validate`].
    pub fn oriented(&self) -> (Surface, Vec<&'static str>) {
        let mut out = self.clone();
        let mut changes = Vec::new();
        if self.mirror && self.lies_left() {
            for sec in &mut out.sections {
                sec.leading_edge_m[1] = -sec.leading_edge_m[1];
                if let Some(c) = sec.control.as_mut().filter(|c| c.symmetric) {
                    c.gain = -c.gain;
                }
            }
            changes.push(
                "drawn on the left of its mirror plane: taken as its mirror image, the right half (symmetric controls' gains negated: each control moves as written)",
            );
        }
        let (first, last) = (
            yz(&out.sections[0]),
            yz(&out.sections[out.sections.len() - 1]),
        );
        let (dy, dz) = (last[0] - first[0], last[1] - first[1]);
        let reversed = if dy.abs() >= dz.abs() {
            dy < 0.0
        } else {
            dz < 0.0
        };
        if reversed {
            let n = out.sections.len();
            let controls: Vec<Option<ControlSurface>> =
                out.sections.iter().map(|s| s.control.clone()).collect();
            out.sections.reverse();
            for (k, sec) in out.sections.iter_mut().enumerate() {
                sec.control = (k + 1 < n)
                    .then(|| controls[n - 2 - k].clone())
                    .flatten()
                    .map(|mut c| {
                        c.gain = -c.gain;
                        c
                    });
            }
            changes.push(if dy.abs() >= dz.abs() {
                "sections listed right to left (y decreasing, a wing tip first): taken in reverse order (controls kept on their intervals, gains negated with their hinge lines)"
            } else {
                "sections listed top to bottom (z decreasing): taken in reverse order (controls kept on their intervals, gains negated with their hinge lines)"
            });
        }
        (out, changes)
    }

    /// Every section at y <= 0 and one at y < 0.
    fn lies_left(&self) -> bool {
        self.sections.iter().all(|s| s.leading_edge_m[1] <= ZERO_M)
            && self.sections.iter().any(|s| s.leading_edge_m[1] < -ZERO_M)
    }

    /// Panels of the surface (both sides when mirrored), saturating.
    fn panel_count(&self) -> usize {
        let sides = if self.mirror { 2 } else { 1 };
        self.spanwise_panels
            .saturating_mul(self.chordwise_panels)
            .saturating_mul(sides)
    }

    /// The span-order checks of [`Configuration::validate`]: stations monotone along the span,
    /// a mirrored surface on one side of its mirror plane.
    fn check_span_order(&self, at: &str) -> Result<(), VlmError> {
        let name = &self.name;
        let first = yz(&self.sections[0]);
        let last = yz(&self.sections[self.sections.len() - 1]);
        let d = [last[0] - first[0], last[1] - first[1]];
        let length = d[0].hypot(d[1]);
        // Stations along the span: each section's distance from the first along the line
        // from the first to the last, in the y–z plane.
        let station = |s: &Section| {
            let p = yz(s);
            ((p[0] - first[0]) * d[0] + (p[1] - first[1]) * d[1]) / length
        };
        if length < ZERO_M {
            return Err(VlmError::field(
                format!("{at}.sections"),
                format!(
                    "sections of surface '{name}' in span order, its last section away from its first in y or z"
                ),
                format!(
                    "the first and last at (y, z) = ({}, {})",
                    first[0], first[1]
                ),
            ));
        }
        for (j, w) in self.sections.windows(2).enumerate() {
            let (a, b) = (station(&w[0]), station(&w[1]));
            if b <= a + ZERO_M {
                return Err(VlmError::field(
                    format!("{at}.sections[{}].leading_edge_m", j + 1),
                    format!(
                        "sections of surface '{name}' in span order (stations along the span from its first section to its last increasing; is a section out of order?)"
                    ),
                    format!(
                        "station {b:.6} m after {a:.6} m, (y, z) = ({}, {})",
                        w[1].leading_edge_m[1], w[1].leading_edge_m[2]
                    ),
                ));
            }
        }
        if self.mirror {
            let ys = || self.sections.iter().map(|s| s.leading_edge_m[1]);
            let (lo, hi) = (
                ys().fold(f64::INFINITY, f64::min),
                ys().fold(f64::NEG_INFINITY, f64::max),
            );
            if lo < -ZERO_M && hi > ZERO_M {
                return Err(VlmError::field(
                    format!("{at}.mirror"),
                    format!(
                        "a mirrored surface ('{name}') on one side of the mirror plane y = 0 (its image would overlap it: draw one half, or set mirror: false)"
                    ),
                    format!("sections from y = {lo} to {hi} m"),
                ));
            }
            if let Some(j) = self.sections.windows(2).position(|w| {
                w[0].leading_edge_m[1].abs() <= ZERO_M && w[1].leading_edge_m[1].abs() <= ZERO_M
            }) {
                return Err(VlmError::field(
                    format!("{at}.mirror"),
                    format!(
                        "a mirrored surface ('{name}') off the mirror plane y = 0 (sections {j} and {} both lie in it, so the image would coincide with them: a fin on the centre line takes mirror: false)",
                        j + 1
                    ),
                    "true",
                ));
            }
        }
        Ok(())
    }
}

impl Configuration {
    /// Checks every field; the lattice is built from a configuration that passed.
    pub fn validate(&self) -> Result<(), VlmError> {
        let r = &self.reference;
        positive("reference.area_m2".into(), r.area_m2)?;
        length("reference.chord_m".into(), r.chord_m)?;
        length("reference.span_m".into(), r.span_m)?;
        for (k, v) in r.point_m.iter().enumerate() {
            coordinate(format!("reference.point_m[{k}]"), *v)?;
        }
        if self.surfaces.is_empty() {
            return Err(VlmError::field("surfaces", "at least one surface", "none"));
        }
        let mut panels = 0usize;
        for (i, s) in self.surfaces.iter().enumerate() {
            let at = format!("surfaces[{i}]");
            if s.sections.len() < 2 {
                return Err(VlmError::field(
                    format!("{at}.sections"),
                    "at least two sections",
                    s.sections.len(),
                ));
            }
            if s.spanwise_panels < s.sections.len() - 1 {
                return Err(VlmError::field(
                    format!("{at}.spanwise_panels"),
                    format!("at least one per interval ({})", s.sections.len() - 1),
                    s.spanwise_panels,
                ));
            }
            if s.chordwise_panels == 0 {
                return Err(VlmError::field(
                    format!("{at}.chordwise_panels"),
                    "at least 1",
                    0,
                ));
            }
            for (j, sec) in s.sections.iter().enumerate() {
                let at = format!("{at}.sections[{j}]");
                for (k, v) in sec.leading_edge_m.iter().enumerate() {
                    coordinate(format!("{at}.leading_edge_m[{k}]"), *v)?;
                }
                length(format!("{at}.chord_m"), sec.chord_m)?;
                finite(format!("{at}.twist_rad"), sec.twist_rad)?;
                if sec.twist_rad.abs() > 0.5 {
                    return Err(VlmError::field(
                        format!("{at}.twist_rad"),
                        "|twist| <= 0.5 rad (the method assumes small angles; is it in degrees?)",
                        sec.twist_rad,
                    ));
                }
                sec.camber.validate(&format!("{at}.camber"))?;
                if let Some(c) = &sec.control {
                    let cat = format!("{at}.control");
                    if !(c.hinge_chord_fraction > 0.0 && c.hinge_chord_fraction < 1.0) {
                        return Err(VlmError::field(
                            format!("{cat}.hinge_chord_fraction"),
                            "a fraction of the chord between 0 and 1",
                            c.hinge_chord_fraction,
                        ));
                    }
                    finite(format!("{cat}.gain"), c.gain)?;
                    if c.name.trim().is_empty() {
                        return Err(VlmError::field(format!("{cat}.name"), "a name", "\"\""));
                    }
                    if j + 1 == s.sections.len() {
                        return Err(VlmError::field(
                            cat,
                            "no control on the last section (a control spans from its section to the next)",
                            c.name.clone(),
                        ));
                    }
                }
            }
            for (j, w) in s.sections.windows(2).enumerate() {
                let d = [
                    w[1].leading_edge_m[1] - w[0].leading_edge_m[1],
                    w[1].leading_edge_m[2] - w[0].leading_edge_m[2],
                ];
                if d[0].hypot(d[1]) < 1e-9 {
                    return Err(VlmError::field(
                        format!("{at}.sections[{}].leading_edge_m", j + 1),
                        "a y or z different from the previous section's (an interval needs a span)",
                        format!("{:?}", w[1].leading_edge_m),
                    ));
                }
            }
            s.check_span_order(&at)?;
            panels = panels.saturating_add(s.panel_count());
        }
        if panels > MAX_PANELS {
            return Err(VlmError::field(
                "surfaces",
                format!(
                    "at most {MAX_PANELS} panels in all (sides x spanwise_panels x chordwise_panels; the factorisation's time grows as the cube of the count, about 10 s at {MAX_PANELS})"
                ),
                panels,
            ));
        }
        Ok(())
    }

    /// Panels in all (both sides of mirrored surfaces; saturating).
    pub fn panel_count(&self) -> usize {
        self.surfaces
            .iter()
            .fold(0usize, |n, s| n.saturating_add(s.panel_count()))
    }

    /// A warning when the panel count is near [`MAX_PANELS`] (at least [`WARN_PANELS`]): the
    /// factorisation will take seconds. The library does not print; the caller shows it.
    pub fn panel_warning(&self) -> Option<String> {
        let n = self.panel_count();
        (WARN_PANELS..=MAX_PANELS).contains(&n).then(|| {
            format!(
                "{n} panels, near the limit of {MAX_PANELS}: the lattice's factorisation grows as the cube of the panel count and takes seconds (about 3 s at 2000 panels, 10 s at 3000 on a 2-core machine); fewer spanwise_panels or chordwise_panels are faster"
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn naca_2412_camber_slope_vanishes_at_maximum_camber() {
        let c = Camber::Naca4("2412".into());
        assert!(c.slope(0.4).abs() < 1e-15);
        // dz/dx at the leading edge = 2m/p = 0.1 (Abbott and von Doenhoff eq. 6.6).
        assert!((c.slope(0.0) - 0.1).abs() < 1e-15);
        assert!(c.slope(0.9) < 0.0);
    }

    #[test]
    fn bad_naca_code_is_rejected() {
        assert!(Camber::Naca4("2012".into()).validate("x").is_err());
        assert!(Camber::Naca4("24a2".into()).validate("x").is_err());
        assert!(Camber::Naca4("0012".into()).validate("x").is_ok());
    }

    #[test]
    fn camber_line_slope_is_piecewise() {
        let c = Camber::Line(vec![(0.0, 0.0), (0.5, 0.05), (1.0, 0.0)]);
        assert!((c.slope(0.25) - 0.1).abs() < 1e-15);
        assert!((c.slope(0.75) + 0.1).abs() < 1e-15);
    }

    #[test]
    fn spacings_end_at_zero_and_one() {
        for s in [Spacing::Uniform, Spacing::Cosine, Spacing::Sine] {
            let f = s.fractions(7);
            assert_eq!(f.len(), 8);
            assert!(f[0].abs() < 1e-15 && (f[7] - 1.0).abs() < 1e-15);
            assert!(f.windows(2).all(|w| w[1] > w[0]));
        }
    }
}
