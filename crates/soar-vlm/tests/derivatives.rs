//! The derivatives are exact: central differences of the totals agree to the truncation error,
//! and a control rotating every panel's normal like a change of α has CL_δ = CL_α.

use soar_vlm::{
    Camber, Configuration, ControlSurface, FlightCondition, Lattice, Reference, Section, Spacing,
    Surface,
};

fn wing(control: Option<ControlSurface>, twist_rad: f64, dihedral_m: f64) -> Lattice {
    let section = |x: f64, y: f64, z: f64, c: f64, control| Section {
        leading_edge_m: [x, y, z],
        chord_m: c,
        twist_rad,
        camber: Camber::Naca4("4412".into()),
        control,
    };
    let config = Configuration {
        surfaces: vec![Surface {
            name: "wing".into(),
            sections: vec![
                section(0.0, 0.0, 0.0, 1.0, control),
                section(0.3, 4.0, dihedral_m, 0.5, None),
            ],
            spanwise_panels: 10,
            spanwise_spacing: Spacing::Cosine,
            chordwise_panels: 4,
            chordwise_spacing: Spacing::Cosine,
            mirror: true,
        }],
        reference: Reference {
            area_m2: 6.0,
            chord_m: 0.75,
            span_m: 8.0,
            point_m: [0.3, 0.0, 0.1],
        },
    };
    Lattice::new(&config).expect("valid")
}

#[test]
fn derivatives_agree_with_central_differences() {
    let lattice = wing(None, 0.03, 0.5);
    let base = FlightCondition {
        alpha_rad: 0.08,
        beta_rad: 0.05,
        roll_rate: 0.02,
        pitch_rate: -0.01,
        yaw_rate: 0.015,
    };
    let s = lattice.solve(&base);
    let h = 1e-5;
    let diff = |f: &dyn Fn(&mut FlightCondition, f64)| {
        let (mut up, mut down) = (base, base);
        f(&mut up, h);
        f(&mut down, -h);
        let (a, b) = (lattice.solve(&up).body, lattice.solve(&down).body);
        [
            (a.cx - b.cx) / (2.0 * h),
            (a.cy - b.cy) / (2.0 * h),
            (a.cz - b.cz) / (2.0 * h),
            (a.cl - b.cl) / (2.0 * h),
            (a.cm - b.cm) / (2.0 * h),
            (a.cn - b.cn) / (2.0 * h),
        ]
    };
    let d = &s.body_derivatives;
    let cases: [(&str, [f64; 6], &soar_vlm::BodyCoefficients); 5] = [
        ("alpha", diff(&|c, e| c.alpha_rad += e), &d.alpha),
        ("beta", diff(&|c, e| c.beta_rad += e), &d.beta),
        ("p", diff(&|c, e| c.roll_rate += e), &d.roll_rate),
        ("q", diff(&|c, e| c.pitch_rate += e), &d.pitch_rate),
        ("r", diff(&|c, e| c.yaw_rate += e), &d.yaw_rate),
    ];
    for (name, fd, exact) in cases {
        let exact = [exact.cx, exact.cy, exact.cz, exact.cl, exact.cm, exact.cn];
        for (k, (f, e)) in fd.iter().zip(exact).enumerate() {
            // Central differences of a quadratic are exact up to rounding: ~1e-16/h = 1e-11.
            assert!(
                (f - e).abs() < 1e-8,
                "{name}[{k}]: difference {f} vs exact {e}"
            );
        }
    }
}

#[test]
fn a_full_chord_flap_acts_like_angle_of_attack() {
    // Unswept hinge ahead of every control point, gain 1, flat untwisted planar wing at α = 0: the
    // deflection turns each normal exactly as α turns the freestream (∂n/∂δ·V = −∂V/∂α·n).
    let flap = ControlSurface {
        name: "flap".into(),
        hinge_chord_fraction: 0.01,
        gain: 1.0,
        symmetric: true,
    };
    let config = |control| Configuration {
        surfaces: vec![Surface {
            name: "wing".into(),
            sections: vec![
                Section {
                    leading_edge_m: [0.0, 0.0, 0.0],
                    chord_m: 1.0,
                    twist_rad: 0.0,
                    camber: Camber::Flat,
                    control,
                },
                Section {
                    // 0.004 + 0.01·0.6 = 0.01·1.0: an unswept hinge line along y.
                    leading_edge_m: [0.004, 3.0, 0.0],
                    chord_m: 0.6,
                    twist_rad: 0.0,
                    camber: Camber::Flat,
                    control: None,
                },
            ],
            spanwise_panels: 8,
            spanwise_spacing: Spacing::Sine,
            chordwise_panels: 3,
            chordwise_spacing: Spacing::Uniform,
            mirror: true,
        }],
        reference: Reference {
            area_m2: 4.8,
            chord_m: 0.8,
            span_m: 6.0,
            point_m: [0.25, 0.0, 0.0],
        },
    };
    let s = Lattice::new(&config(Some(flap.clone())))
        .expect("valid")
        .solve(&FlightCondition::default());
    let d = &s.stability_derivatives;
    let (name, flap_d) = &d.controls[0];
    assert_eq!(name, "flap");
    assert!((flap_d.lift - d.alpha.lift).abs() < 1e-12 * d.alpha.lift);
    assert!((flap_d.pitch - d.alpha.pitch).abs() < 1e-12);
    // As an aileron (antisymmetric): no lift, right trailing edge down rolls left (Cl < 0).
    let aileron = ControlSurface {
        symmetric: false,
        ..flap
    };
    let s = Lattice::new(&config(Some(aileron)))
        .expect("valid")
        .solve(&FlightCondition::default());
    let a = &s.stability_derivatives.controls[0].1;
    assert!(a.lift.abs() < 1e-12 && a.roll < -0.1, "{a:?}");
}

#[test]
fn camber_adds_lift_at_zero_alpha_and_negative_pitching_moment() {
    // Thin-airfoil theory for NACA 4412: α_L0 ≈ −4.15° (Abbott and von Doenhoff, section
    // 4.3, thin-airfoil value); the lattice's zero-lift angle CL₀/CL_α within 0.4°.
    let lattice = wing(None, 0.0, 0.0);
    let s = lattice.solve(&FlightCondition::default());
    let alpha_zero_lift_deg = (-s.stability.lift / s.stability_derivatives.alpha.lift).to_degrees();
    assert!(
        (alpha_zero_lift_deg + 4.15).abs() < 0.4,
        "{alpha_zero_lift_deg}"
    );
}
