//! Section 8: soar's vortex-lattice method (soar-vlm) against AVL's `simplewing1` case and
//! against the thesis' SURFACES derivatives of the Albatross UAV (Joseph 2021, Appendix B).

use soar_interchange::geometry::{GeometryFile, convert_geometry, convert_geometry_spans};
use soar_vlm::{
    Camber, Configuration, FlightCondition, Lattice, Reference, Section as VlmSection, Spacing,
    Surface,
};

use crate::ValidationError;
use crate::report::{Digits, Row, Section};

/// AVL's simplewing1 (VortexLattice.jl test/runtests.jl, "AVL - Run 1" and "Run 11").
fn simplewing_rows(rows: &mut Vec<Row>) -> Result<(), ValidationError> {
    let section = |x: f64, y: f64, chord: f64| VlmSection {
        leading_edge_m: [x, y, 0.0],
        chord_m: chord,
        twist_rad: 2f64.to_radians(),
        camber: Camber::Flat,
        control: None,
    };
    let config = Configuration {
        surfaces: vec![Surface {
            name: "wing".into(),
            sections: vec![section(0.0, 0.0, 2.2), section(0.4, 7.5, 1.8)],
            spanwise_panels: 12,
            spanwise_spacing: Spacing::Uniform,
            chordwise_panels: 1,
            chordwise_spacing: Spacing::Uniform,
            mirror: true,
        }],
        reference: Reference {
            area_m2: 30.0,
            chord_m: 2.0,
            span_m: 15.0,
            point_m: [0.5, 0.0, 0.0],
        },
    };
    let s = Lattice::new(&config)
        .map_err(|e| ValidationError::Model(e.to_string()))?
        .solve(&FlightCondition {
            alpha_rad: 1f64.to_radians(),
            ..Default::default()
        });
    let d = &s.stability_derivatives;
    let src = "AVL, in VortexLattice.jl's tests";
    for (key, name, avl, ours) in [
        ("cl", "CL", 0.24324, s.stability.lift),
        ("cdi", "CDi (near field)", 0.00243, s.stability.drag),
        (
            "cdff",
            "CDi (Trefftz plane)",
            0.00245,
            s.trefftz.induced_drag,
        ),
        ("cm", "Cm", -0.02252, s.stability.pitch),
        ("cla", "CL_α", 4.638088, d.alpha.lift),
        ("cma", "Cm_α", -0.429247, d.alpha.pitch),
        ("clb", "Cl'_β", -0.025749, d.beta.roll),
        ("clp", "Cl'_p", -0.518725, d.roll_rate.roll),
        ("cmq", "Cm_q", -0.517094, d.pitch_rate.pitch),
        ("clr", "Cl'_r", 0.064243, d.yaw_rate.roll),
        ("cnp", "Cn'_p", -0.019846, d.roll_rate.yaw),
        ("cnr", "Cn'_r", -0.000898, d.yaw_rate.yaw),
    ] {
        rows.push(Row::compared(
            format!("vlm.simplewing.{key}"),
            format!("simplewing1 {name}"),
            "",
            avl,
            src,
            ours,
            0.01 * avl.abs(),
            Digits::Fixed(6),
            "tolerance 1 % (the issue's; VortexLattice.jl's rtol)",
        ));
    }
    Ok(())
}

/// The thesis comparison: (key, name, Appendix B per radian, soar, note when over 10 %).
type ThesisRow = (&'static str, &'static str, f64, f64, &'static str);

/// Why the assumed tail and fin change a derivative (Table 3.6 gives neither).
const TAIL: &str = "the tail's size and arm are assumed (the thesis publishes neither); this \
                    derivative is mostly the tail's";
const FIN: &str = "the fin's size, arm and height are assumed (not published); this derivative \
                   is mostly the fin's";

/// Albatross UAV: aircraft-data/geometry/albatross-uav.ron against Appendix B.
fn albatross_rows(root: &std::path::Path, rows: &mut Vec<Row>) -> Result<(), ValidationError> {
    let path = root.join("aircraft-data/geometry/albatross-uav.ron");
    let g = GeometryFile::read(&path).map_err(|e| ValidationError::Model(e.to_string()))?;
    let out = convert_geometry(&g, "aircraft-data/geometry/albatross-uav.ron")
        .map_err(|e| ValidationError::Model(e.to_string()))?;
    let s = &out.solution;
    let d = &s.stability_derivatives;
    let control = |name: &str| {
        d.controls
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, c)| *c)
            .unwrap_or_default()
    };
    let (aileron, elevator) = (control("aileron"), control("elevator"));
    let lattice = Lattice::new(&Configuration {
        surfaces: g.surfaces.clone(),
        reference: g.reference,
    })
    .map_err(|e| ValidationError::Model(e.to_string()))?;
    let cl0 = lattice.solve(&FlightCondition::default()).stability.lift;
    let np = s.neutral_point_x_m(g.reference.chord_m, g.reference.point_m[0]) / g.reference.chord_m;
    let polar = out
        .airframe
        .drag_polar()
        .ok_or_else(|| ValidationError::Model("the imported airframe has no polar".into()))?;
    let table: [ThesisRow; 22] = [
        (
            "cl0",
            "CL at α = 0 (CLo)",
            0.33233,
            cl0,
            "calibrated: the wing incidence is set for it",
        ),
        ("cl", "CL at α = 2°", 0.51854, s.stability.lift, ""),
        ("cla", "CL_α", 5.33451, d.alpha.lift, ""),
        ("cma", "Cm_α", -0.61665, d.alpha.pitch, ""),
        (
            "hn",
            "neutral point hn = x_np/c",
            0.98474,
            np,
            "calibrated: the airframe's x position is set for Table 3.7's Xneu",
        ),
        (
            "cdi",
            "CDi at α = 2°",
            0.00149,
            s.trefftz.induced_drag,
            "SURFACES' CDi implies e = CL²/(πA·CDi) = 5.4, impossible for a planar wing (e <= ~1); soar's Trefftz-plane value has e = 1.007",
        ),
        ("cyb", "CY_β", -0.15263, d.beta.side, FIN),
        (
            "clb",
            "Cl'_β",
            -0.02189,
            d.beta.roll,
            "dihedral and anhedral angles and their span stations are assumed (the text names only 'inner dihedral, outboard anhedral'), and the fin adds its share",
        ),
        ("cnb", "Cn'_β", 0.04906, d.beta.yaw, FIN),
        ("cyp", "CY_p", 0.02934, d.roll_rate.side, FIN),
        ("clp", "Cl'_p", -0.52680, d.roll_rate.roll, ""),
        (
            "cnp",
            "Cn'_p",
            -0.03515,
            d.roll_rate.yaw,
            "the wing's part (−CL/8 for an elliptic load: −0.066) is offset by the fin's, whose size is assumed",
        ),
        ("clq", "CL_q", 7.01912, d.pitch_rate.lift, TAIL),
        ("cmq", "Cm_q", -9.85655, d.pitch_rate.pitch, TAIL),
        ("cyr", "CY_r", 0.09801, d.yaw_rate.side, FIN),
        ("clr", "Cl'_r", 0.12400, d.yaw_rate.roll, ""),
        ("cnr", "Cn'_r", -0.03367, d.yaw_rate.yaw, FIN),
        (
            "clda",
            "Cl'_δa (SURFACES' sign: right wing down)",
            0.29458,
            -aileron.roll,
            "aileron span (outer 0.5 m of each wing) and hinge (75 % chord) are assumed",
        ),
        ("clde", "CL_δe", 0.46625, elevator.lift, ""),
        ("cmde", "Cm_δe", -1.26382, elevator.pitch, TAIL),
        (
            "cdmin",
            "CD_min of the polar",
            0.01,
            polar.cd_min(),
            "Table 3.6's value is the thesis' CFD; soar's is the fully turbulent flat-plate estimate (no laminar run, which a sailplane wing at Re 3e5 has), a deliberate upper bound",
        ),
        (
            "k",
            "induced-drag factor k",
            0.04028,
            polar.k(),
            "Table 3.6's k (e = 0.7386) holds the viscous drag due to lift of the CFD polar; the lattice's is inviscid (e ≈ 1)",
        ),
    ];
    for (key, name, thesis, ours, why) in table {
        rows.push(thesis_row(
            format!("vlm.albatross.{key}"),
            format!("Albatross UAV {name}"),
            (thesis, "Joseph (2021) App. B / Tables 3.6, 3.7"),
            ours,
            Digits::Fixed(5),
            why,
        ));
    }
    Ok(())
}

/// The thesis' initial telescopic-wing UAV (aircraft-data/geometry/thesis-uav.ron) at 8 ft and,
/// telescoped by `--spans`, 12 ft, against Appendix A's SURFACES derivatives at α = β = 0 (where
/// stability and body axes coincide).
fn morphing_rows(root: &std::path::Path, rows: &mut Vec<Row>) -> Result<(), ValidationError> {
    let path = root.join("aircraft-data/geometry/thesis-uav.ron");
    let g = GeometryFile::read(&path).map_err(|e| ValidationError::Model(e.to_string()))?;
    let out = convert_geometry_spans(
        &g,
        "aircraft-data/geometry/thesis-uav.ron",
        &[8.0 * 0.3048, 12.0 * 0.3048],
    )
    .map_err(|e| ValidationError::Model(e.to_string()))?;
    const HTAIL: &str = "the tail's station is assumed at the fuselage's end (Table 3.1 gives its \
                         size only) and the lattice has no fuselage; measured: with the tail \
                         0.54 ft further forward Cm_α is −1.58 at 8 ft and −1.16 at 12 ft (Cm_q \
                         and CL_q shrink more, as the arm squared), so SURFACES' tail sat ahead \
                         of the assumed station";
    const VTAIL: &str = "the fin's height is read from Table 3.1's 'span' (assumed reading) and \
                         its station is assumed at the fuselage's end; the lattice has no \
                         fuselage, whose side force SURFACES' model may have had";
    const CLR: &str = "the wing's share is about CL/4 (CL at α = 0 is the lattice's 0.165, the \
                       NACA 2412 camber without incidence) and the rest is the fin's, whose \
                       height and station are assumed";
    // Appendix A at α = 0 (alpha sweep) and β = 0 (yaw sweep): 8 ft, 12 ft.
    let appendix: [(&str, &str, [f64; 2], &str); 10] = [
        ("cla", "CL_α (−CZ_α)", [5.25, 5.49], ""),
        ("cma", "Cm_α", [-1.69, -1.18], HTAIL),
        ("clq", "CL_q (−CZ_q)", [9.92, 8.59], HTAIL),
        ("cmq", "Cm_q", [-15.93, -10.91], HTAIL),
        ("cyb", "CY_β", [-0.37, -0.24], VTAIL),
        (
            "clb",
            "Cl_β",
            [-0.0397, -0.0173],
            "a flat wing's Cl_β comes from the fin alone (no dihedral, no sweep), so the fin's assumed height and the missing fuselage-wing junction decide it",
        ),
        ("cnb", "Cn_β", [0.13, 0.06], VTAIL),
        ("clp", "Cl_p", [-0.54, -0.63], ""),
        ("clr", "Cl_r", [0.0761, 0.0577], CLR),
        ("cnr", "Cn_r", [-0.11, -0.035], VTAIL),
    ];
    for (i, (span, feet)) in out.spans.iter().zip(["8 ft", "12 ft"]).enumerate() {
        let d = &span.at_reference.stability_derivatives;
        let ours = [
            d.alpha.lift,
            d.alpha.pitch,
            d.pitch_rate.lift,
            d.pitch_rate.pitch,
            d.beta.side,
            d.beta.roll,
            d.beta.yaw,
            d.roll_rate.roll,
            d.yaw_rate.roll,
            d.yaw_rate.yaw,
        ];
        for ((key, name, thesis, why), ours) in appendix.iter().zip(ours) {
            rows.push(thesis_row(
                format!("vlm.morphing.{}.{key}", feet.replace(' ', "")),
                format!("thesis UAV at {feet} {name}"),
                (thesis[i], "Joseph (2021) App. A"),
                ours,
                Digits::Fixed(4),
                why,
            ));
        }
    }
    Ok(())
}

/// A row against a thesis value with the 10 % tolerance of issue 19, its note giving `why`
/// (required when the difference is larger).
fn thesis_row(
    key: String,
    name: String,
    (thesis, source): (f64, &str),
    ours: f64,
    digits: Digits,
    why: &str,
) -> Row {
    let tolerance = 0.10 * thesis.abs();
    let note = if (ours - thesis).abs() <= tolerance {
        if why.is_empty() {
            "tolerance 10 %".to_owned()
        } else {
            format!("tolerance 10 %; {why}")
        }
    } else {
        format!("over 10 %: {why}")
    };
    Row::compared(key, name, "", thesis, source, ours, tolerance, digits, note)
}

/// Section 8 (deterministic).
///
/// # Errors
/// [`ValidationError::Model`] when the geometry file does not convert.
pub(crate) fn section(root: &std::path::Path) -> Result<Section, ValidationError> {
    let mut rows = Vec::new();
    simplewing_rows(&mut rows)?;
    albatross_rows(root, &mut rows)?;
    morphing_rows(root, &mut rows)?;
    Ok(Section {
        number: 8,
        title: "Vortex-lattice method".into(),
        intro: "`soar_vlm` (docs/vlm.md) against two references. First AVL's `simplewing1` \
                case as VortexLattice.jl's tests set it up (semispan 7.5, chords 2.2 and 1.8, \
                2° incidence, 12 × 1 uniform panels per half, α = 1°; stability axes, AVL's \
                signs). Then the thesis' Albatross UAV geometry \
                (`aircraft-data/geometry/albatross-uav.ron`, imported by `soar import \
                geometry`) at α = 2° against Appendix B's SURFACES derivatives (stability axes, \
                per radian) and Table 3.6's polar. The thesis publishes the span, area, mass \
                and inertia but not the planform details or the tail, so those are assumed \
                (marked in the file), and two numbers are calibrated to published ones (CLo, \
                the neutral point); rows that differ by more than 10 % say why. Last, the \
                thesis' initial telescopic-wing UAV (`aircraft-data/geometry/thesis-uav.ron`, \
                Table 3.1's rectangular wing and tails, nothing calibrated) at its two \
                wingspans, 12 ft by `soar import geometry --spans 8ft,12ft` (the wing's outer \
                interval slides, the aileron stays), against Appendix A's SURFACES \
                derivatives at α = β = 0."
            .into(),
        rows,
        notes: Vec::new(),
        figures: Vec::new(),
    })
}
