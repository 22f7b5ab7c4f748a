//! Writing the airframe converted from a geometry file as commented RON (the form of the AVL
//! import's output, with its number and string writers).

use std::fmt::Write as _;

use soar_aero::PropulsionData;
use soar_vlm::Solution;

use super::GeometryFile;
use crate::avl::write::{one_line, ron_f64, ron_string, ron_triple};

/// A value and the note written beside it.
#[derive(Debug, Clone, Default)]
pub(super) struct Noted {
    pub(super) value: f64,
    pub(super) note: String,
}

impl Noted {
    pub(super) fn new(value: f64, note: String) -> Self {
        Noted { value, note }
    }
}

/// One of soar's derivative rows.
#[derive(Debug, Clone, Default)]
pub(super) struct Row {
    pub(super) at_reference: Noted,
    pub(super) alpha: Noted,
    pub(super) beta: Noted,
    pub(super) p: Noted,
    pub(super) q: Noted,
    pub(super) r: Noted,
    pub(super) elevator: Noted,
    pub(super) aileron: Noted,
    pub(super) rudder: Noted,
}

/// Everything the written file says.
pub(super) struct Document<'a> {
    pub(super) geometry: &'a GeometryFile,
    pub(super) origin: &'a str,
    pub(super) solution: &'a Solution,
    pub(super) panels: usize,
    pub(super) rows: &'a [Row; 5],
    /// cd_min, k, cl_at_min_drag.
    pub(super) polar: [&'a Noted; 3],
    pub(super) notes: &'a [String],
}

/// Geometry axes (x aft, z up) to body axes (x forward, z down).
pub(super) fn body(v: [f64; 3]) -> [f64; 3] {
    [-v[0], v[1], -v[2]]
}

/// The airframe file's text.
pub(super) fn airframe_text(doc: &Document<'_>) -> String {
    let g = doc.geometry;
    let src = format!("geometry {}", one_line(doc.origin));
    let mut t = String::new();
    let s = doc.solution;
    let _ = writeln!(
        t,
        "// Imported by `soar import geometry` from {}: soar's vortex-lattice method (soar-vlm,",
        one_line(doc.origin)
    );
    let _ = writeln!(
        t,
        "// docs/vlm.md; {} horseshoe vortices) at alpha_ref = {} deg, beta, rates and controls zero.",
        doc.panels,
        ron_f64(g.alpha_ref_rad.to_degrees())
    );
    let _ = writeln!(
        t,
        "// Lattice: CL {}, CDi (Trefftz) {}, span efficiency {}, neutral point x = {} m (geometry axes).",
        ron_f64(s.stability.lift),
        ron_f64(s.trefftz.induced_drag),
        ron_f64(s.trefftz.span_efficiency),
        ron_f64(s.neutral_point_x_m(g.reference.chord_m, g.reference.point_m[0]))
    );
    let _ = writeln!(
        t,
        "// Body datum: the geometry origin, body axes x forward, y right, z down (x = -x_geometry, z = -z_geometry)."
    );
    for n in doc.notes {
        let _ = writeln!(t, "// Note: {}.", one_line(n));
    }
    let description = if g.description.is_empty() {
        format!("Vortex-lattice derivatives of the geometry {}", doc.origin)
    } else {
        format!(
            "{} Vortex-lattice derivatives from {}.",
            g.description, doc.origin
        )
    };
    let _ = writeln!(t, "Airframe(");
    let _ = writeln!(t, "    name: {},", ron_string(&g.name));
    let _ = writeln!(t, "    description: {},", ron_string(&description));
    write_mass_propulsion(&mut t, g, &src);
    let r = &g.reference;
    let _ = writeln!(t, "    aero: StabilityDerivatives(");
    let _ = writeln!(t, "        reference: (");
    let _ = writeln!(
        t,
        "            area_m2: {}, // {src}: reference.area_m2",
        ron_f64(r.area_m2)
    );
    let _ = writeln!(
        t,
        "            span_m: {}, // {src}: reference.span_m",
        ron_f64(r.span_m)
    );
    let _ = writeln!(
        t,
        "            chord_m: {}, // {src}: reference.chord_m",
        ron_f64(r.chord_m)
    );
    let _ = writeln!(
        t,
        "            moment_reference_body_m: {}, // {src}: reference.point_m = {:?} (geometry axes)",
        ron_triple(body(r.point_m)),
        r.point_m
    );
    let _ = writeln!(t, "        ),");
    let _ = writeln!(
        t,
        "        alpha_ref_rad: {}, // {src}: alpha_ref_rad",
        ron_f64(g.alpha_ref_rad)
    );
    write_polar(&mut t, doc, &src);
    write_rows(&mut t, doc.rows);
    let _ = writeln!(t, "    ),");
    let _ = writeln!(t, ")");
    t
}

/// The `mass` and `propulsion` fields, as the geometry file gives them (body axes).
pub(super) fn write_mass_propulsion(t: &mut String, g: &GeometryFile, src: &str) {
    let m = &g.mass;
    let _ = writeln!(t, "    mass: (");
    let _ = writeln!(
        t,
        "        mass_kg: {}, // {src}: mass.mass_kg",
        ron_f64(m.mass_kg)
    );
    let _ = writeln!(
        t,
        "        cg_body_m: {}, // {src}: mass.cg_m = {:?} (geometry axes)",
        ron_triple(body(m.cg_m)),
        m.cg_m
    );
    let _ = writeln!(t, "        inertia_kgm2: ( // {src}: mass.inertia_kgm2");
    let i = &m.inertia_kgm2;
    for (name, v) in [
        ("ixx", i.ixx),
        ("iyy", i.iyy),
        ("izz", i.izz),
        ("ixz", i.ixz),
        ("ixy", i.ixy),
        ("iyz", i.iyz),
    ] {
        let _ = writeln!(t, "            {name}: {},", ron_f64(v));
    }
    let _ = writeln!(t, "        ),");
    let _ = writeln!(t, "    ),");
    let _ = writeln!(t, "    // {src}: propulsion");
    let _ = match g.propulsion {
        PropulsionData::None => writeln!(t, "    propulsion: None,"),
        PropulsionData::ShaftPower {
            max_power_w,
            static_thrust_n,
        } => writeln!(
            t,
            "    propulsion: ShaftPower(max_power_w: {}, static_thrust_n: {}),",
            ron_f64(max_power_w),
            ron_f64(static_thrust_n)
        ),
    };
}

/// The polar (lattice induced drag plus profile drag) and the stall model.
fn write_polar(t: &mut String, doc: &Document<'_>, src: &str) {
    let g = doc.geometry;
    let _ = writeln!(t, "        polar: (");
    for (name, n) in ["cd_min", "induced", "cl_at_min_drag"]
        .iter()
        .zip(doc.polar)
    {
        if *name == "induced" {
            let _ = writeln!(
                t,
                "            induced: Factor({}), // {}",
                ron_f64(n.value),
                one_line(&n.note)
            );
        } else {
            let _ = writeln!(
                t,
                "            {name}: {}, // {}",
                ron_f64(n.value),
                one_line(&n.note)
            );
        }
    }
    let _ = writeln!(
        t,
        "            cl_min: {}, // {src}: cl_min",
        ron_f64(g.cl_min)
    );
    let _ = writeln!(
        t,
        "            cl_max: {}, // {src}: cl_max",
        ron_f64(g.cl_max)
    );
    let _ = writeln!(t, "        ),");
    let _ = writeln!(t, "        stall: ( // {src}: stall");
    let _ = writeln!(
        t,
        "            flat_plate_normal_cd: {},",
        ron_f64(g.stall.flat_plate_normal_cd)
    );
    let _ = writeln!(
        t,
        "            decay_width_rad: {},",
        ron_f64(g.stall.decay_width_rad)
    );
    let _ = writeln!(t, "        ),");
}

/// soar's five derivative rows.
fn write_rows(t: &mut String, rows: &[Row; 5]) {
    for (row, (name, axes)) in rows.iter().zip([
        ("lift", "CL, stability axes"),
        ("side_force", "CY, body y"),
        ("roll", "Cl, body x"),
        ("pitch", "Cm, body y"),
        ("yaw", "Cn, body z"),
    ]) {
        let _ = writeln!(t, "        // {axes}; rates are body rates.");
        let _ = writeln!(t, "        {name}: (");
        for (field, n) in [
            ("at_reference", &row.at_reference),
            ("alpha", &row.alpha),
            ("beta", &row.beta),
            ("p", &row.p),
            ("q", &row.q),
            ("r", &row.r),
            ("elevator", &row.elevator),
            ("aileron", &row.aileron),
            ("rudder", &row.rudder),
        ] {
            let note = if n.note.is_empty() {
                "no such control in the geometry"
            } else {
                &n.note
            };
            let _ = writeln!(
                t,
                "            {field}: {}, // {}",
                ron_f64(n.value),
                one_line(note)
            );
        }
        let _ = writeln!(t, "        ),");
    }
}
