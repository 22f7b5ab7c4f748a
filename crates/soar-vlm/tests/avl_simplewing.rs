//! AVL's `simplewing1` case, as VortexLattice.jl's test suite sets it up (byuflowlab/
//! VortexLattice.jl, test/runtests.jl, "AVL - Run 1" and "AVL - Run 11"): semispan 7.5, root
//! chord 2.2, tip chord 1.8 with its leading edge at x = 0.4, 2° incidence, Sref 30, cref 2,
//! bref 15, Xref 0.5, 12 × 1 uniform panels on each half, α = 1°. The numbers are AVL's, as
//! quoted there.

use soar_vlm::{
    Camber, Configuration, FlightCondition, Lattice, Reference, Section, Solution, Spacing, Surface,
};

fn simplewing() -> Solution {
    let section = |x: f64, y: f64, chord: f64| Section {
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
    let lattice = Lattice::new(&config).expect("valid geometry");
    assert_eq!(lattice.panel_count(), 24);
    lattice.solve(&FlightCondition {
        alpha_rad: 1f64.to_radians(),
        ..Default::default()
    })
}

/// |got − want| <= 1 % of |want| (the tolerance; VortexLattice.jl's rtol = 0.01).
fn within_1_percent(name: &str, got: f64, want: f64) {
    let rel = (got - want).abs() / want.abs();
    assert!(
        rel <= 0.01,
        "{name}: {got} vs AVL {want} ({:.3} %)",
        100.0 * rel
    );
}

/// |got − want| <= tol (VortexLattice.jl's absolute tolerance for the term).
fn within(name: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{name}: {got} vs AVL {want} (tolerance {tol})"
    );
}

#[test]
fn totals_match_avl() {
    let s = simplewing();
    within_1_percent("CL", s.stability.lift, 0.24324);
    within_1_percent("CDi (near field)", s.stability.drag, 0.00243);
    within_1_percent("Cm", s.stability.pitch, -0.02252);
    // Trefftz plane: AVL's CDff 0.00245 (VortexLattice.jl's far-field value, atol 1e-5).
    within("CDff", s.trefftz.induced_drag, 0.00245, 1e-5);
    within("CY", s.stability.side, 0.0, 1e-12);
    within("Cl", s.stability.roll, 0.0, 1e-12);
    within("Cn", s.stability.yaw, 0.0, 1e-12);
}

#[test]
fn stability_derivatives_match_avl() {
    let s = simplewing();
    let d = &s.stability_derivatives;
    within_1_percent("CLa", d.alpha.lift, 4.638088);
    within_1_percent("Cma", d.alpha.pitch, -0.429247);
    within_1_percent("Clp", d.roll_rate.roll, -0.518725);
    within_1_percent("Cmq", d.pitch_rate.pitch, -0.517094);
    within_1_percent("Clr", d.yaw_rate.roll, 0.064243);
    within_1_percent("Cnp", d.roll_rate.yaw, -0.019846);
    within_1_percent("Cnr", d.yaw_rate.yaw, -0.000898);
    // The smallest lateral terms with VortexLattice.jl's absolute tolerances.
    within("Clb", d.beta.roll, -0.025749, 0.001);
    within("Cnb", d.beta.yaw, 0.000466, 1e-3);
    within("CYb", d.beta.side, -0.000007, 1e-4);
    // Symmetry: no cross coupling between the longitudinal and lateral sets.
    for (name, v) in [
        ("CLb", d.beta.lift),
        ("CYa", d.alpha.side),
        ("Cla", d.alpha.roll),
        ("Cmb", d.beta.pitch),
        ("Clq", d.pitch_rate.roll),
        ("Cmp", d.roll_rate.pitch),
        ("Cnq", d.pitch_rate.yaw),
    ] {
        within(name, v, 0.0, 1e-10);
    }
}
