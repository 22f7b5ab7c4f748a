//! Writing the converted airframe as commented RON: every number with the AVL quantity or the
//! input it came from.

use std::fmt::Write as _;

use soar_aero::PropulsionData;
use soar_scenario::overrides::ron_float;

use super::convert::{AvlAirframeInputs, NotedSet, ROW_SOAR, SourcedPolar, short};
use super::parse::{AvlAxisOrientation, AvlStabilityDerivatives};

/// Everything the written file says.
pub(super) struct AirframeDocument<'a> {
    pub(super) avl: &'a AvlStabilityDerivatives,
    pub(super) inputs: &'a AvlAirframeInputs,
    /// The `.st` file's name, on one line.
    pub(super) origin: &'a str,
    /// `AVL <origin>`, the prefix of every AVL-sourced note.
    pub(super) src: &'a str,
    pub(super) warnings: &'a [String],
    pub(super) sets: &'a [NotedSet; 5],
    pub(super) polar: &'a SourcedPolar,
}

/// The airframe file's text: a header of comments, then the `Airframe(...)` document.
pub(super) fn airframe_text(doc: &AirframeDocument<'_>) -> String {
    let mut text = String::new();
    write_header(&mut text, doc);
    let run = &doc.avl.run_case;
    let run_name = run.name.as_deref().unwrap_or("-unnamed-");
    let configuration = doc.avl.configuration.as_deref().unwrap_or("(not named)");
    let description = format!(
        "{configuration}: linear stability derivatives imported from AVL ({}, run case \
         '{run_name}' at alpha {} deg). Body datum: AVL's geometry origin, body axes x forward, y \
         right, z down. Control signs: soar's (positive elevator nose down, positive aileron left \
         wing down, positive rudder trailing edge left).",
        doc.origin,
        short(run.alpha_deg)
    );
    let _ = writeln!(text, "Airframe(");
    let _ = writeln!(text, "    name: {},", ron_string(&doc.inputs.name));
    let _ = writeln!(text, "    description: {},", ron_string(&description));
    write_mass(&mut text, doc);
    write_propulsion(&mut text, doc.inputs);
    let _ = writeln!(text, "    aero: StabilityDerivatives(");
    write_reference(&mut text, doc);
    write_polar_and_stall(&mut text, doc);
    write_derivative_rows(&mut text, doc.sets);
    let _ = writeln!(text, "    ),");
    let _ = writeln!(text, ")");
    text
}

fn write_header(text: &mut String, doc: &AirframeDocument<'_>) {
    let (avl, origin) = (doc.avl, doc.origin);
    let run = &avl.run_case;
    let run_name = run.name.as_deref().unwrap_or("-unnamed-");
    let configuration = avl.configuration.as_deref().unwrap_or("(not named)");
    let length = doc.inputs.length_unit_m.value;
    let point = avl.reference.point;
    let _ = writeln!(
        text,
        "// Imported by `soar import avl` from the AVL stability-derivative file {origin}:"
    );
    let _ = writeln!(
        text,
        "// configuration \"{configuration}\", run case \"{run_name}\" (alpha {} deg, beta {} deg, \
         Mach {}), {} axes.",
        short(run.alpha_deg),
        short(run.beta_deg),
        short(run.mach),
        match avl.orientation {
            AvlAxisOrientation::Standard => "standard (x fwd, z down)",
            AvlAxisOrientation::Geometric => "geometric (x aft, z up; converted)",
        }
    );
    let _ = writeln!(
        text,
        "// Conversions (docs/avl-import.md, soar-interchange `avl` module docs): stability-axis Cl', Cn'"
    );
    let _ = writeln!(
        text,
        "// and rates p', r' rotated to body axes at alpha; per-degree control derivatives x 180/pi;"
    );
    let _ = writeln!(
        text,
        "// lengths x {} m per AVL length unit ({}); body datum = AVL's origin (x = -X, z = -Z).",
        short(length),
        one_line(&doc.inputs.length_unit_m.source)
    );
    if let Some(x) = avl.neutral_point_x {
        let _ = writeln!(
            text,
            "// AVL neutral point Xnp = {} (body x = {} m); static margin (Xnp - Xref)/Cref = {}.",
            short(x),
            short(-x * length),
            short((x - point[0]) / avl.reference.chord)
        );
    }
    if let Some(ratio) = avl.spiral_stability_ratio {
        let _ = writeln!(
            text,
            "// AVL Clb*Cnr/(Clr*Cnb) = {} ({} spirally stable).",
            short(ratio),
            if ratio > 1.0 { "" } else { "not" }
        );
    }
    for w in doc.warnings {
        let _ = writeln!(text, "// Note: {w}.");
    }
}

/// AVL's Xref, Yref, Zref in body axes, m (x = −X, z = −Z, scaled by the length unit).
fn reference_point_m(doc: &AirframeDocument<'_>) -> [f64; 3] {
    let length = doc.inputs.length_unit_m.value;
    let point = doc.avl.reference.point;
    [-point[0] * length, point[1] * length, -point[2] * length]
}

fn write_mass(text: &mut String, doc: &AirframeDocument<'_>) {
    let inputs = doc.inputs;
    let point = doc.avl.reference.point;
    let inertia = inputs.inertia_kgm2.value;
    let _ = writeln!(text, "    mass: (");
    let _ = writeln!(
        text,
        "        mass_kg: {}, // {}",
        ron_f64(inputs.mass_kg.value),
        one_line(&inputs.mass_kg.source)
    );
    let _ = writeln!(
        text,
        "        // AVL Xref, Yref, Zref = {}, {}, {} (AVL trims about XYZref, which must be the CG)",
        short(point[0]),
        short(point[1]),
        short(point[2])
    );
    let _ = writeln!(
        text,
        "        cg_body_m: {},",
        ron_triple(reference_point_m(doc))
    );
    let _ = writeln!(
        text,
        "        inertia_kgm2: ( // {}",
        one_line(&inputs.inertia_kgm2.source)
    );
    for (name, v) in [
        ("ixx", inertia.ixx),
        ("iyy", inertia.iyy),
        ("izz", inertia.izz),
        ("ixz", inertia.ixz),
        ("ixy", inertia.ixy),
        ("iyz", inertia.iyz),
    ] {
        let _ = writeln!(text, "            {name}: {},", ron_f64(v));
    }
    let _ = writeln!(text, "        ),");
    let _ = writeln!(text, "    ),");
}

fn write_propulsion(text: &mut String, inputs: &AvlAirframeInputs) {
    let _ = writeln!(text, "    // {}", one_line(&inputs.propulsion.source));
    let _ = match inputs.propulsion.value {
        PropulsionData::None => writeln!(text, "    propulsion: None,"),
        PropulsionData::ShaftPower {
            max_power_w,
            static_thrust_n,
        } => writeln!(
            text,
            "    propulsion: ShaftPower(max_power_w: {}, static_thrust_n: {}),",
            ron_f64(max_power_w),
            ron_f64(static_thrust_n)
        ),
    };
}

fn write_reference(text: &mut String, doc: &AirframeDocument<'_>) {
    let (avl, src) = (doc.avl, doc.src);
    let length = doc.inputs.length_unit_m.value;
    let run = &avl.run_case;
    let _ = writeln!(text, "        reference: (");
    let _ = writeln!(
        text,
        "            area_m2: {}, // {src}: Sref = {} Lunit^2",
        ron_f64(avl.reference.area * length * length),
        short(avl.reference.area)
    );
    let _ = writeln!(
        text,
        "            span_m: {}, // {src}: Bref = {} Lunit",
        ron_f64(avl.reference.span * length),
        short(avl.reference.span)
    );
    let _ = writeln!(
        text,
        "            chord_m: {}, // {src}: Cref = {} Lunit",
        ron_f64(avl.reference.chord * length),
        short(avl.reference.chord)
    );
    let _ = writeln!(
        text,
        "            moment_reference_body_m: {}, // {src}: Xref, Yref, Zref (x = -X, z = -Z)",
        ron_triple(reference_point_m(doc))
    );
    let _ = writeln!(text, "        ),");
    let _ = writeln!(
        text,
        "        alpha_ref_rad: {}, // {src}: run case Alpha = {} deg",
        ron_f64(run.alpha_deg.to_radians()),
        short(run.alpha_deg)
    );
}

fn write_polar_and_stall(text: &mut String, doc: &AirframeDocument<'_>) {
    let (inputs, polar) = (doc.inputs, doc.polar);
    let _ = writeln!(text, "        polar: (");
    for (name, value, source) in [
        ("cd_min", polar.cd_min.value, &polar.cd_min.source),
        (
            "cl_at_min_drag",
            polar.cl_at_min_drag.value,
            &polar.cl_at_min_drag.source,
        ),
    ] {
        let _ = writeln!(
            text,
            "            {name}: {}, // {}",
            ron_f64(value),
            one_line(source)
        );
    }
    let _ = writeln!(
        text,
        "            induced: Factor({}), // {}",
        ron_f64(polar.induced.value),
        one_line(&polar.induced.source)
    );
    for (name, limit) in [("cl_min", &inputs.cl_min), ("cl_max", &inputs.cl_max)] {
        let _ = writeln!(
            text,
            "            {name}: {}, // {}",
            ron_f64(limit.value),
            one_line(&limit.source)
        );
    }
    let _ = writeln!(text, "        ),");
    let _ = writeln!(
        text,
        "        stall: ( // {}",
        one_line(&inputs.stall.source)
    );
    let _ = writeln!(
        text,
        "            flat_plate_normal_cd: {},",
        ron_f64(inputs.stall.value.flat_plate_normal_cd)
    );
    let _ = writeln!(
        text,
        "            decay_width_rad: {},",
        ron_f64(inputs.stall.value.decay_width_rad)
    );
    let _ = writeln!(text, "        ),");
}

fn write_derivative_rows(text: &mut String, sets: &[NotedSet; 5]) {
    for (row, set) in sets.iter().enumerate() {
        let axes = match row {
            0 => "CL, stability axes (as AVL)",
            1 => "CY, body y (as AVL)",
            2 => "Cl, body x",
            3 => "Cm, body y (as AVL)",
            _ => "Cn, body z",
        };
        let _ = writeln!(text, "        // {axes}.");
        let _ = writeln!(text, "        {}: (", ROW_SOAR[row]);
        for (field, noted) in set.fields() {
            let _ = writeln!(
                text,
                "            {field}: {}, // {}",
                ron_f64(noted.value),
                one_line(&noted.note)
            );
        }
        let _ = writeln!(text, "        ),");
    }
}

/// A RON float literal of `v` rounded to [`WRITTEN_SIGNIFICANT_DIGITS`] (Rust's shortest
/// round-trip form of the rounded value, with a `.0` so that it is a float literal; −0 as 0).
pub(crate) fn ron_f64(v: f64) -> String {
    ron_float(round_significant(v))
}

/// Text for a `//` comment: line breaks and other control characters become spaces.
pub(crate) fn one_line(s: &str) -> String {
    s.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// Significant digits of the numbers written (assumed, because 12 digits keep products such as
/// 11.5 × 0.3048 = 3.5052 free of binary noise while staying 10⁴ times finer than AVL's
/// printed 6 decimals).
const WRITTEN_SIGNIFICANT_DIGITS: usize = 12;

pub(crate) fn round_significant(v: f64) -> f64 {
    soar_scenario::overrides::round_significant(v, WRITTEN_SIGNIFICANT_DIGITS)
}

pub(crate) fn ron_triple(v: [f64; 3]) -> String {
    format!("({}, {}, {})", ron_f64(v[0]), ron_f64(v[1]), ron_f64(v[2]))
}

/// A RON string literal: quotes and backslashes escaped, control characters replaced by spaces.
pub(crate) fn ron_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
