//! `soar import geometry --spans A,B,…`: the geometry's wing telescoped to each span, solved by
//! the lattice, and written as a `HybridTables` airframe with wingspan as its first table axis —
//! the form of the thesis' morphing study (Joseph 2021, §3.1.3 and §3.2.1.1; module docs of
//! [`crate::geometry`]).

use std::fmt::Write as _;

use soar_aero::{AeroInput, AeroModel, AirframeFile, DragPolar};
use soar_vlm::{BodyCoefficients, FlightCondition, Solution, Surface};

use super::convert::{
    SYMMETRY_ZERO, check_scalars, convert_with_lattice, field_error, oriented, soar_control,
};
use super::write::{body, write_mass_propulsion};
use super::{GeometryError, GeometryFile};
use crate::avl::write::{one_line, ron_f64, ron_string};

/// The option the spans come from (errors name it).
const SPANS_FIELD: &str = "--spans";

/// Smallest fraction of its length the outer interval keeps when the wing retracts (assumed: a
/// twentieth, so that its panels do not become slivers far narrower than they are long).
const MIN_RETRACTION_FRACTION: f64 = 0.05;

/// The thesis' VLM validity range, ±10° (§3.1.4), narrowed to the stall angles below.
const VLM_LIMIT_DEG: f64 = 10.0;

/// Blend width from the lattice onto the post-stall curve, deg (assumed 2°, as
/// aircraft-data/thesis-uav.ron: wide enough to keep the lift slope continuous, narrow
/// enough to keep most of the range on the lattice).
const BLEND_WIDTH_DEG: f64 = 2.0;

/// Range of the post-stall ("CFD") α tables, deg (assumed ±40°: past the flat-plate knee, and
/// beyond what a soaring cycle flies; held constant outside).
const POST_STALL_LIMIT_DEG: f64 = 40.0;

/// β sweep, deg: Appendix A's yaw sweep (0° to 20° by 5°), mirrored.
const BETA_DEG: [f64; 9] = [-20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0];

/// soar's six coefficient rows (hybrid tables' field names) and their axes.
const COEFFICIENTS: [(&str, &str); 6] = [
    ("lift", "CL, stability axes"),
    ("drag", "CD, stability axes"),
    ("side_force", "CY, body y"),
    ("roll", "Cl, body x"),
    ("pitch", "Cm, body y"),
    ("yaw", "Cn, body z"),
];

/// What the lattice gives at one span.
#[derive(Debug, Clone)]
pub struct SpanSolution {
    /// Wingspan, m.
    pub span_m: f64,
    /// Reference area at this span, m² (the geometry's, plus the wing's change of projected
    /// planform area).
    pub area_m2: f64,
    /// Horseshoe vortices in the lattice.
    pub panels: usize,
    /// The lattice solution at α_ref.
    pub at_reference: Solution,
}

/// A converted geometry over several spans.
#[derive(Debug, Clone)]
pub struct SpanAirframe {
    /// The airframe, parsed back from `text`.
    pub airframe: AirframeFile,
    /// The airframe file's text.
    pub text: String,
    /// One entry per span, in increasing span.
    pub spans: Vec<SpanSolution>,
    /// The wingspan the model uses when none is commanded, m.
    pub reference_wingspan_m: f64,
    /// Things the user should know.
    pub notes: Vec<String>,
}

/// Everything sampled at one span.
struct SpanData {
    summary: SpanSolution,
    polar: DragPolar,
    /// The `StabilityDerivatives` import at this span (the post-stall source).
    linear: AirframeFile,
    /// Lattice solutions over [`vlm_alpha_deg`], β = 0.
    alpha: Vec<Solution>,
    /// Lattice solutions over [`BETA_DEG`], α = 0.
    beta: Vec<Solution>,
    /// Stall angles (negative, positive) of the linear lift, rad.
    stall_rad: (f64, f64),
}

fn vlm_alpha_deg() -> Vec<f64> {
    // 1° steps: the lattice's lift is linear to 0.1 % over the range, so linear interpolation
    // between breakpoints is exact to the written digits.
    (-10..=10).map(f64::from).collect()
}

/// The index of the wing: the mirrored surface reaching farthest outboard.
fn wing_index(g: &GeometryFile, origin: &str) -> Result<usize, GeometryError> {
    let tip = |s: &Surface| {
        s.sections
            .iter()
            .map(|sec| sec.leading_edge_m[1])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    g.surfaces
        .iter()
        .enumerate()
        .filter(|(_, s)| s.mirror)
        .max_by(|a, b| tip(a.1).total_cmp(&tip(b.1)))
        .map(|(i, _)| i)
        .ok_or_else(|| {
            field_error(
                origin,
                "surfaces",
                "a mirrored surface (the wing) to telescope for --spans, found none".into(),
            )
        })
}

/// Length of a surface's sections along the span (one side), m.
fn spanwise_length_m(s: &Surface) -> f64 {
    s.sections
        .windows(2)
        .map(|w| {
            (w[1].leading_edge_m[1] - w[0].leading_edge_m[1])
                .hypot(w[1].leading_edge_m[2] - w[0].leading_edge_m[2])
        })
        .sum()
}

/// Projected planform area (both sides when mirrored), m²: Σ ½(c₀ + c₁)·Δy.
fn projected_area_m2(s: &Surface) -> f64 {
    let one: f64 = s
        .sections
        .windows(2)
        .map(|w| {
            0.5 * (w[0].chord_m + w[1].chord_m)
                * (w[1].leading_edge_m[1] - w[0].leading_edge_m[1]).abs()
        })
        .sum();
    if s.mirror { 2.0 * one } else { one }
}

/// The geometry with its wing telescoped to `span_m`.
///
/// The model of a telescopic wing (the thesis' morphing UAV, §3.2.1: "the position of the
/// aileron is fixed at the tip of the 8-foot wing even when the wings are expanded"): the outer
/// interval of the wing slides. A longer span adds an interval beyond the tip with the tip's
/// chord, twist and airfoil, continuing the outer interval's leading-edge line (its sweep and
/// dihedral), with no control surface; a shorter span moves the tip inward along the outer
/// interval, interpolating chord and twist. Everything inboard — controls, the tail, mass
/// properties — stays. The reference span becomes `span_m`, the reference area changes by the
/// wing's projected area, the reference chord stays (a telescopic wing keeps its chord), and
/// the wing's spanwise panel count scales with its length so the panel density is kept.
///
/// # Errors
/// [`GeometryError::Field`] naming `--spans` when the span would retract the outer interval
/// past [`MIN_RETRACTION_FRACTION`] of its length, or `surfaces` when there is no mirrored
/// surface whose outer interval runs outboard.
pub fn telescoped(
    g: &GeometryFile,
    span_m: f64,
    origin: &str,
) -> Result<GeometryFile, GeometryError> {
    let wing = wing_index(g, origin)?;
    let mut out = g.clone();
    let half_change = 0.5 * (span_m - g.reference.span_m);
    let s = &mut out.surfaces[wing];
    let (old_length, old_area) = (spanwise_length_m(s), projected_area_m2(s));
    let n = s.sections.len();
    if n < 2 {
        return Err(field_error(
            origin,
            &format!("surfaces[{wing}].sections"),
            format!("at least two sections, found {n}"),
        ));
    }
    let (inner, tip) = (s.sections[n - 2].clone(), s.sections[n - 1].clone());
    let dy = tip.leading_edge_m[1] - inner.leading_edge_m[1];
    if dy.is_nan() || dy <= 0.0 {
        return Err(field_error(
            origin,
            &format!("surfaces[{wing}].sections"),
            format!(
                "a wing ('{}') whose last section is its outermost (y increasing) to telescope for --spans",
                s.name
            ),
        ));
    }
    if half_change > 0.0 {
        let mut new_tip = tip.clone();
        for k in 0..3 {
            let slope = (tip.leading_edge_m[k] - inner.leading_edge_m[k]) / dy;
            new_tip.leading_edge_m[k] = tip.leading_edge_m[k] + slope * half_change;
        }
        new_tip.control = None;
        s.sections.push(new_tip);
    } else if half_change < 0.0 {
        let t = (dy + half_change) / dy;
        if t < MIN_RETRACTION_FRACTION {
            let shortest = g.reference.span_m - 2.0 * dy * (1.0 - MIN_RETRACTION_FRACTION);
            return Err(field_error(
                origin,
                SPANS_FIELD,
                format!(
                    "spans of at least {shortest:.4} m: the telescopic model slides the outer interval of '{}' (y {} to {} m) only, and {span_m} m would retract it past its inner section",
                    s.name, inner.leading_edge_m[1], tip.leading_edge_m[1]
                ),
            ));
        }
        let last = &mut s.sections[n - 1];
        for k in 0..3 {
            last.leading_edge_m[k] =
                inner.leading_edge_m[k] + t * (tip.leading_edge_m[k] - inner.leading_edge_m[k]);
        }
        last.chord_m = inner.chord_m + t * (tip.chord_m - inner.chord_m);
        last.twist_rad = inner.twist_rad + t * (tip.twist_rad - inner.twist_rad);
    }
    let scaled = (s.spanwise_panels as f64 * spanwise_length_m(s) / old_length).round() as usize;
    s.spanwise_panels = scaled.max(s.sections.len() - 1);
    let area_change = projected_area_m2(s) - old_area;
    out.reference.span_m = span_m;
    out.reference.area_m2 += area_change;
    Ok(out)
}

/// Checks the span list: finite, positive, strictly increasing.
fn check_spans(spans_m: &[f64], origin: &str) -> Result<(), GeometryError> {
    if spans_m.is_empty() {
        return Err(field_error(
            origin,
            SPANS_FIELD,
            "at least one wingspan".into(),
        ));
    }
    for (i, s) in spans_m.iter().enumerate() {
        if !(s.is_finite() && *s > 0.0) {
            return Err(field_error(
                origin,
                SPANS_FIELD,
                format!("wingspans > 0 m, found {s} (entry {})", i + 1),
            ));
        }
    }
    if let Some(w) = spans_m.windows(2).find(|w| w[1] <= w[0]) {
        return Err(field_error(
            origin,
            SPANS_FIELD,
            format!(
                "strictly increasing wingspans, found {} after {}",
                w[1], w[0]
            ),
        ));
    }
    Ok(())
}

/// Solves the lattice of `g` telescoped to `span_m` at every condition the tables need.
fn sample_span(g: &GeometryFile, span_m: f64, origin: &str) -> Result<SpanData, GeometryError> {
    let gb = telescoped(g, span_m, origin)?;
    let panels = soar_vlm::Configuration {
        surfaces: gb.surfaces.clone(),
        reference: gb.reference,
    }
    .panel_count();
    if panels > soar_vlm::MAX_PANELS {
        let wing = wing_index(g, origin)?;
        return Err(field_error(
            origin,
            SPANS_FIELD,
            format!(
                "wingspans whose lattice has at most {} panels: at {} m the wing '{}' keeps its panel density with {} spanwise panels a side, {} panels in all (fewer spanwise_panels, or a shorter span)",
                soar_vlm::MAX_PANELS,
                if span_m.abs() >= 1e6 {
                    format!("{span_m:e}")
                } else {
                    format!("{span_m}")
                },
                gb.surfaces[wing].name,
                gb.surfaces[wing].spanwise_panels,
                if panels == usize::MAX {
                    "more than 10^19".to_owned()
                } else {
                    panels.to_string()
                }
            ),
        ));
    }
    // One factorisation per span: the single-span import's lattice is solved for the tables.
    let (linear, lattice) = convert_with_lattice(&gb, origin)?;
    let solve = |alpha_deg: f64, beta_deg: f64| {
        lattice.solve(&FlightCondition {
            alpha_rad: alpha_deg.to_radians(),
            beta_rad: beta_deg.to_radians(),
            ..Default::default()
        })
    };
    let alpha = vlm_alpha_deg().iter().map(|a| solve(*a, 0.0)).collect();
    let beta = BETA_DEG.iter().map(|b| solve(0.0, *b)).collect();
    let polar = linear.airframe.drag_polar().ok_or_else(|| {
        field_error(
            origin,
            "aero",
            "a drag polar in the imported airframe".into(),
        )
    })?;
    let at = &linear.solution;
    let (cl_ref, cla) = (at.stability.lift, at.stability_derivatives.alpha.lift);
    let stall_rad = (
        g.alpha_ref_rad + (g.cl_min - cl_ref) / cla,
        g.alpha_ref_rad + (g.cl_max - cl_ref) / cla,
    );
    Ok(SpanData {
        summary: SpanSolution {
            span_m,
            area_m2: gb.reference.area_m2,
            panels: lattice.panel_count(),
            at_reference: linear.solution.clone(),
        },
        polar,
        linear: linear.airframe,
        alpha,
        beta,
        stall_rad,
    })
}

/// soar's six coefficients of a lattice solution: CL in stability axes, CD from the span's
/// polar at that CL (profile plus Trefftz-plane induced drag, as the linear import), the rest
/// in body axes; terms zero by symmetry written as zero.
fn coefficients(s: &Solution, polar: &DragPolar) -> [f64; 6] {
    let (sa, ca) = s.condition.alpha_rad.sin_cos();
    let b = &s.body;
    let cl = sa * b.cx - ca * b.cz;
    [cl, polar.drag_coefficient(cl), b.cy, b.cl, b.cm, b.cn].map(zero_by_symmetry)
}

/// soar's six rows of a derivative column at `s`'s α: lift in stability axes, drag as the
/// polar's slope times the lift derivative (induced drag follows the lift), the rest body axes.
fn derivative_column(d: &BodyCoefficients, s: &Solution, polar: &DragPolar) -> [f64; 6] {
    let (sa, ca) = s.condition.alpha_rad.sin_cos();
    let cl = sa * s.body.cx - ca * s.body.cz;
    let dcl = sa * d.cx - ca * d.cz;
    let slope = 2.0 * polar.k() * (cl - polar.cl_at_min_drag());
    [dcl, slope * dcl, d.cy, d.cl, d.cm, d.cn].map(zero_by_symmetry)
}

fn zero_by_symmetry(v: f64) -> f64 {
    if v.abs() < SYMMETRY_ZERO { 0.0 } else { v }
}

/// The VLM validity range (rad): the thesis' ±10°, narrowed to the stall angles of every span.
fn validity_rad(data: &[SpanData], origin: &str) -> Result<(f64, f64), GeometryError> {
    let lo = data
        .iter()
        .map(|d| d.stall_rad.0)
        .fold((-VLM_LIMIT_DEG).to_radians(), f64::max);
    let hi = data
        .iter()
        .map(|d| d.stall_rad.1)
        .fold(VLM_LIMIT_DEG.to_radians(), f64::min);
    let blend = BLEND_WIDTH_DEG.to_radians();
    if lo + blend > 0.0 || hi - blend < 0.0 {
        return Err(field_error(
            origin,
            "cl_min, cl_max",
            format!(
                "stall angles more than {BLEND_WIDTH_DEG} deg from alpha = 0 at every span (the lattice's tables are blended onto the post-stall curve over that width), found {:.2} to {:.2} deg",
                lo.to_degrees(),
                hi.to_degrees()
            ),
        ));
    }
    Ok((lo, hi))
}

/// The post-stall table's α breakpoints, deg: every degree to ±[`POST_STALL_LIMIT_DEG`], plus
/// every span's stall angles (so the table keeps the lift curve's kink and CL_max exactly).
fn post_stall_alpha_deg(data: &[SpanData]) -> Vec<f64> {
    let limit = POST_STALL_LIMIT_DEG as i32;
    let mut a: Vec<f64> = (-limit..=limit).map(f64::from).collect();
    for d in data {
        a.extend([d.stall_rad.0.to_degrees(), d.stall_rad.1.to_degrees()]);
    }
    a.retain(|x| x.abs() <= POST_STALL_LIMIT_DEG);
    a.sort_by(f64::total_cmp);
    a.dedup_by(|x, y| (*x - *y).abs() < 1e-6);
    a
}

/// The linear import's static coefficients at `alpha_rad` (β, rates, controls zero).
fn linear_static(linear: &AirframeFile, alpha_rad: f64) -> [f64; 6] {
    let c = linear.aero_model_ref().coefficients(&AeroInput {
        airspeed_mps: 20.0, // any: the coefficients do not depend on it
        alpha_rad,
        beta_rad: 0.0,
        rates_air_body_radps: nalgebra::Vector3::zeros(),
        controls: soar_aero::ControlDeflections::default(),
        wingspan_m: None,
        bank_rad: 0.0,
    });
    [c.lift, c.drag, c.side_force, c.roll, c.pitch, c.yaw].map(zero_by_symmetry)
}

/// Geometry → hybrid-table airframe over `spans_m` (strictly increasing, m).
///
/// # Errors
/// [`GeometryError`] naming the file and field (`--spans` for the span list).
pub fn convert_geometry_spans(
    g: &GeometryFile,
    origin: &str,
    spans_m: &[f64],
) -> Result<SpanAirframe, GeometryError> {
    check_scalars(g, origin)?;
    check_spans(spans_m, origin)?;
    let (oriented, mut notes) = oriented(g, origin)?;
    let g = &oriented;
    let data: Vec<SpanData> = spans_m
        .iter()
        .map(|b| sample_span(g, *b, origin))
        .collect::<Result<_, _>>()?;
    let validity = validity_rad(&data, origin)?;
    let (first, last) = (spans_m[0], spans_m[spans_m.len() - 1]);
    let reference_wingspan_m = g.reference.span_m.clamp(first, last);
    if reference_wingspan_m != g.reference.span_m {
        notes.push(format!(
            "the geometry's span {} m is outside --spans; the reference wingspan is {reference_wingspan_m} m",
            g.reference.span_m
        ));
    }
    let controls = control_names(&data, &mut notes);
    let doc = HybridDocument {
        geometry: g,
        origin,
        data: &data,
        validity,
        reference_wingspan_m,
        controls: &controls,
        notes: &notes,
    };
    let text = doc.text();
    let airframe =
        AirframeFile::from_ron_str(&text, origin).map_err(|source| GeometryError::Airframe {
            file: origin.to_owned(),
            source,
        })?;
    Ok(SpanAirframe {
        airframe,
        text,
        spans: data.into_iter().map(|d| d.summary).collect(),
        reference_wingspan_m,
        notes,
    })
}

/// soar's controls found in the lattice: (lattice name, soar index 0..3 for elevator, aileron,
/// rudder), with a note for each one left out.
fn control_names(data: &[SpanData], notes: &mut Vec<String>) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    for (name, _) in &data[0].summary.at_reference.body_derivatives.controls {
        match soar_control(name) {
            Some((k, _)) => out.push((name.clone(), k)),
            None => notes.push(format!(
                "control '{name}' is not soar's elevator, aileron or rudder: left undeflected"
            )),
        }
    }
    out
}

/// Everything the written hybrid file says.
struct HybridDocument<'a> {
    geometry: &'a GeometryFile,
    origin: &'a str,
    data: &'a [SpanData],
    validity: (f64, f64),
    reference_wingspan_m: f64,
    controls: &'a [(String, usize)],
    notes: &'a [String],
}

/// A table's second axis.
struct AngleAxis<'a> {
    name: &'a str,
    deg: &'a [f64],
}

impl HybridDocument<'_> {
    fn spans(&self) -> Vec<f64> {
        self.data.iter().map(|d| d.summary.span_m).collect()
    }

    fn text(&self) -> String {
        let g = self.geometry;
        let src = format!("geometry {}", one_line(self.origin));
        let mut t = String::new();
        let spans = self.spans();
        let span_list: Vec<String> = spans.iter().map(|b| ron_f64(*b)).collect();
        let _ = writeln!(
            t,
            "// Imported by `soar import geometry --spans {}` from {}: soar's vortex-lattice method",
            span_list.join(","),
            one_line(self.origin)
        );
        let _ = writeln!(
            t,
            "// (soar-vlm, docs/vlm.md) on the geometry's wing telescoped to each span (its outer interval slides;"
        );
        let _ = writeln!(
            t,
            "// controls, tail and mass stay: soar_interchange::geometry::telescoped), written as the thesis'"
        );
        let _ = writeln!(
            t,
            "// hybrid tables (Joseph 2021, sec. 3.2.1.1) with wingspan as the first axis. Per span, in metres:"
        );
        for d in self.data {
            let s = &d.summary;
            let _ = writeln!(
                t,
                "//   b = {}: S = {} m^2, {} horseshoe vortices, CL {} at alpha_ref, CL_alpha {} /rad, Cm_alpha {} /rad, span efficiency {}.",
                ron_f64(s.span_m),
                ron_f64(s.area_m2),
                s.panels,
                ron_f64(s.at_reference.stability.lift),
                ron_f64(s.at_reference.stability_derivatives.alpha.lift),
                ron_f64(s.at_reference.stability_derivatives.alpha.pitch),
                ron_f64(s.at_reference.trefftz.span_efficiency)
            );
        }
        let _ = writeln!(
            t,
            "// Sources: \"vlm\" tables are the lattice at each breakpoint; \"cfd\" tables over alpha are the linear import at"
        );
        let _ = writeln!(
            t,
            "// that span (`soar import geometry` without --spans) with its stall model: soar has no CFD, so past the"
        );
        let _ = writeln!(
            t,
            "// stall angles the post-stall blend onto a flat plate stands in for it. Drag is the span's polar at the"
        );
        let _ = writeln!(
            t,
            "// lattice's CL (profile plus Trefftz-plane induced drag). Tables hold their end values outside their axes."
        );
        let _ = writeln!(
            t,
            "// One mass and inertia for every span (the geometry file's): the hybrid form has one set."
        );
        for n in self.notes {
            let _ = writeln!(t, "// Note: {}.", one_line(n));
        }
        let description = format!(
            "{} Vortex-lattice hybrid tables over wingspans {} m from {}.",
            if g.description.is_empty() {
                "Telescopic-wing airframe.".to_owned()
            } else {
                g.description.clone()
            },
            span_list.join(", "),
            self.origin
        );
        let _ = writeln!(t, "Airframe(");
        let _ = writeln!(t, "    name: {},", ron_string(&g.name));
        let _ = writeln!(t, "    description: {},", ron_string(&description));
        write_mass_propulsion(&mut t, g, &src);
        let _ = writeln!(t, "    aero: HybridTables(");
        self.write_geometry(&mut t, &src);
        self.write_static(&mut t);
        self.write_dynamic(&mut t);
        self.write_controls(&mut t);
        let _ = writeln!(t, "    ),");
        let _ = writeln!(t, ")");
        t
    }

    fn write_geometry(&self, t: &mut String, src: &str) {
        let g = self.geometry;
        let areas: Vec<f64> = self.data.iter().map(|d| d.summary.area_m2).collect();
        let _ = writeln!(t, "        geometry: (");
        let _ = writeln!(
            t,
            "            reference_wingspan_m: {}, // {src}: reference.span_m, within --spans",
            ron_f64(self.reference_wingspan_m)
        );
        let _ = writeln!(
            t,
            "            chord_m: {}, // {src}: reference.chord_m (a telescopic wing keeps its chord)",
            ron_f64(g.reference.chord_m)
        );
        let _ = writeln!(
            t,
            "            moment_reference_body_m: ({}, {}, {}), // {src}: reference.point_m = {:?} (geometry axes)",
            ron_f64(body(g.reference.point_m)[0]),
            ron_f64(body(g.reference.point_m)[1]),
            ron_f64(body(g.reference.point_m)[2]),
            g.reference.point_m
        );
        let _ = writeln!(
            t,
            "            // reference.area_m2 plus the wing's change of projected planform area"
        );
        let _ = write!(t, "            area: ");
        write_span_table(t, 12, &self.spans(), &areas, "m^2");
        let _ = writeln!(t, ",");
        let _ = writeln!(t, "        ),");
        let (lo, hi) = self.validity;
        let _ = writeln!(
            t,
            "        // The thesis' VLM range, -10 to 10 deg (sec. 3.1.4), narrowed to the stall angles of every span;"
        );
        let _ = writeln!(t, "        // blend width assumed {BLEND_WIDTH_DEG} deg.");
        let _ = writeln!(t, "        vlm_validity: (");
        let _ = writeln!(t, "            alpha_min_rad: {},", ron_f64(lo));
        let _ = writeln!(t, "            alpha_max_rad: {},", ron_f64(hi));
        let _ = writeln!(
            t,
            "            blend_width_rad: {},",
            ron_f64(BLEND_WIDTH_DEG.to_radians())
        );
        let _ = writeln!(t, "        ),");
    }

    /// The three static sweeps of equation (2).
    fn write_static(&self, t: &mut String) {
        let vlm_alpha = vlm_alpha_deg();
        let post_alpha = post_stall_alpha_deg(self.data);
        let zero = vlm_alpha
            .iter()
            .position(|a| *a == 0.0)
            .expect("the α grid holds 0");
        let _ = writeln!(t, "        static_tables: (");
        let _ = writeln!(t, "            alpha: (");
        for (i, (name, axes)) in COEFFICIENTS.iter().enumerate() {
            let lattice: Vec<Vec<f64>> = self
                .data
                .iter()
                .map(|d| {
                    d.alpha
                        .iter()
                        .map(|s| coefficients(s, &d.polar)[i])
                        .collect()
                })
                .collect();
            let _ = writeln!(t, "                // {axes} against alpha at beta = 0.");
            let _ = writeln!(t, "                {name}: (");
            if matches!(*name, "lift" | "drag" | "pitch") {
                let post: Vec<Vec<f64>> = self
                    .data
                    .iter()
                    .map(|d| {
                        post_alpha
                            .iter()
                            .map(|a| linear_static(&d.linear, a.to_radians())[i])
                            .collect()
                    })
                    .collect();
                let _ = write!(t, "                    cfd: ");
                let axis = AngleAxis {
                    name: "alpha",
                    deg: &post_alpha,
                };
                write_angle_table(t, 20, &self.spans(), &axis, &post);
                let _ = writeln!(t, ",");
                let _ = write!(t, "                    vlm: ");
                let axis = AngleAxis {
                    name: "alpha",
                    deg: &vlm_alpha,
                };
                write_angle_table(t, 20, &self.spans(), &axis, &lattice);
                let _ = writeln!(t, ",");
            } else {
                // Zero at β = 0 by the left-right symmetry: the lattice's value at α = 0.
                let at_zero: Vec<Vec<f64>> = lattice.iter().map(|row| vec![row[zero]]).collect();
                let _ = write!(t, "                    cfd: ");
                let axis = AngleAxis {
                    name: "alpha",
                    deg: &[0.0],
                };
                write_angle_table(t, 20, &self.spans(), &axis, &at_zero);
                let _ = writeln!(t, ",");
            }
            let _ = writeln!(t, "                ),");
        }
        let _ = writeln!(t, "            ),");
        // Bank changes no flow angle: the sweep is flat at its zero value (the lattice at
        // α = β = 0), which makes equation (2) exact.
        let _ = writeln!(
            t,
            "            // Bank changes no flow angle: flat at the lattice's alpha = beta = 0 value."
        );
        let _ = writeln!(t, "            bank: (");
        for (i, (name, _)) in COEFFICIENTS.iter().enumerate() {
            let v: Vec<Vec<f64>> = self
                .data
                .iter()
                .map(|d| vec![coefficients(&d.alpha[zero], &d.polar)[i]])
                .collect();
            let _ = write!(t, "                {name}: (cfd: ");
            let axis = AngleAxis {
                name: "bank",
                deg: &[0.0],
            };
            write_angle_table(t, 16, &self.spans(), &axis, &v);
            let _ = writeln!(t, "),");
        }
        let _ = writeln!(t, "            ),");
        let _ = writeln!(
            t,
            "            // The lattice against beta at alpha = 0 (Appendix A's yaw sweep, mirrored)."
        );
        let _ = writeln!(t, "            beta: (");
        for (i, (name, _)) in COEFFICIENTS.iter().enumerate() {
            let v: Vec<Vec<f64>> = self
                .data
                .iter()
                .map(|d| {
                    d.beta
                        .iter()
                        .map(|s| coefficients(s, &d.polar)[i])
                        .collect()
                })
                .collect();
            let _ = write!(t, "                {name}: (cfd: ");
            let axis = AngleAxis {
                name: "beta",
                deg: &BETA_DEG,
            };
            write_angle_table(t, 16, &self.spans(), &axis, &v);
            let _ = writeln!(t, "),");
        }
        let _ = writeln!(t, "            ),");
        let _ = writeln!(t, "        ),");
    }

    /// Rate derivatives over (wingspan, α): the lattice at every α breakpoint, body rates.
    fn write_dynamic(&self, t: &mut String) {
        let alpha = vlm_alpha_deg();
        let axis = AngleAxis {
            name: "alpha",
            deg: &alpha,
        };
        let _ = writeln!(
            t,
            "        // The lattice's d/d(pb/2V), d/d(qc/2V), d/d(rb/2V) (body rates) at each alpha, beta = 0; drag as the"
        );
        let _ = writeln!(
            t,
            "        // polar's slope times the lift derivative. Omitted tables are zero by symmetry."
        );
        let _ = writeln!(t, "        dynamic_tables: (");
        for (i, (name, _)) in COEFFICIENTS.iter().enumerate() {
            let mut rates = Vec::new();
            for (rate, pick) in [
                ("p", rate_p as fn(&Solution) -> &BodyCoefficients),
                ("q", rate_q),
                ("r", rate_r),
            ] {
                let v: Vec<Vec<f64>> = self
                    .data
                    .iter()
                    .map(|d| {
                        d.alpha
                            .iter()
                            .map(|s| derivative_column(pick(s), s, &d.polar)[i])
                            .collect()
                    })
                    .collect();
                if v.iter().flatten().any(|x| *x != 0.0) {
                    rates.push((rate, v));
                }
            }
            if rates.is_empty() {
                continue;
            }
            let _ = writeln!(t, "            {name}: (");
            for (rate, v) in rates {
                let _ = write!(t, "                {rate}: (cfd: ");
                write_angle_table(t, 16, &self.spans(), &axis, &v);
                let _ = writeln!(t, "),");
            }
            let _ = writeln!(t, "            ),");
        }
        let _ = writeln!(t, "        ),");
    }

    /// Control derivatives over wingspan: the lattice at α_ref, per radian, soar's signs.
    fn write_controls(&self, t: &mut String) {
        let _ = writeln!(
            t,
            "        // The lattice's d/d(control) per rad at alpha_ref, soar's signs (a control whose primary moment"
        );
        let _ = writeln!(
            t,
            "        // is positive is negated); drag as the polar's slope times the lift derivative."
        );
        let _ = writeln!(t, "        control_tables: (");
        let soar_names = ["elevator", "aileron", "rudder"];
        for (i, (name, _)) in COEFFICIENTS.iter().enumerate() {
            let mut entries = Vec::new();
            for (lattice_name, k) in self.controls {
                let v: Vec<f64> = self
                    .data
                    .iter()
                    .map(|d| control_value(d, lattice_name, i))
                    .collect();
                if v.iter().any(|x| *x != 0.0) {
                    entries.push((soar_names[*k], lattice_name, v));
                }
            }
            if entries.is_empty() {
                continue;
            }
            let _ = writeln!(t, "            {name}: (");
            for (soar_name, lattice_name, v) in entries {
                let _ = write!(t, "                {soar_name}: ");
                write_span_table(t, 16, &self.spans(), &v, "1/rad");
                let _ = writeln!(t, ", // lattice control '{}'", one_line(lattice_name));
            }
            let _ = writeln!(t, "            ),");
        }
        let _ = writeln!(t, "        ),");
    }
}

fn rate_p(s: &Solution) -> &BodyCoefficients {
    &s.body_derivatives.roll_rate
}

fn rate_q(s: &Solution) -> &BodyCoefficients {
    &s.body_derivatives.pitch_rate
}

fn rate_r(s: &Solution) -> &BodyCoefficients {
    &s.body_derivatives.yaw_rate
}

/// Row `i` of the derivative of control `name` at α_ref, in soar's sign.
fn control_value(d: &SpanData, name: &str, i: usize) -> f64 {
    let s = &d.summary.at_reference;
    let Some((_, derivative)) = s.body_derivatives.controls.iter().find(|(n, _)| n == name) else {
        return 0.0;
    };
    let primary = soar_control(name).map_or(4, |(_, p)| p);
    let raw = [
        derivative.cx,
        derivative.cy,
        derivative.cz,
        derivative.cl,
        derivative.cm,
        derivative.cn,
    ][primary];
    let sign = if raw > 0.0 { -1.0 } else { 1.0 };
    sign * derivative_column(derivative, s, &d.polar)[i]
}

/// A table over wingspan alone.
fn write_span_table(t: &mut String, indent: usize, spans: &[f64], values: &[f64], unit: &str) {
    let pad = " ".repeat(indent);
    let _ = writeln!(t, "(");
    let _ = writeln!(
        t,
        "{pad}    axes: [(name: \"wingspan\", unit: \"m\", breakpoints: [{}])],",
        list(spans)
    );
    let _ = writeln!(t, "{pad}    unit: \"{unit}\",");
    let _ = writeln!(t, "{pad}    values: [{}],", list(values));
    let _ = write!(t, "{pad})");
}

/// A table over (wingspan, angle in degrees), one row per span.
fn write_angle_table(
    t: &mut String,
    indent: usize,
    spans: &[f64],
    axis: &AngleAxis<'_>,
    values: &[Vec<f64>],
) {
    let pad = " ".repeat(indent);
    let _ = writeln!(t, "(");
    let _ = writeln!(t, "{pad}    axes: [");
    let _ = writeln!(
        t,
        "{pad}        (name: \"wingspan\", unit: \"m\", breakpoints: [{}]),",
        list(spans)
    );
    let _ = writeln!(
        t,
        "{pad}        (name: \"{}\", unit: \"deg\", breakpoints: [{}]),",
        axis.name,
        list(axis.deg)
    );
    let _ = writeln!(t, "{pad}    ],");
    let _ = writeln!(t, "{pad}    values: [");
    for (row, b) in values.iter().zip(spans) {
        let _ = writeln!(t, "{pad}        [{}], // {} m", list(row), ron_f64(*b));
    }
    let _ = writeln!(t, "{pad}    ],");
    let _ = write!(t, "{pad})");
}

fn list(v: &[f64]) -> String {
    v.iter().map(|x| ron_f64(*x)).collect::<Vec<_>>().join(", ")
}
