//! Analytic limits of the lattice: an elliptic planform's span efficiency tends to 1 as the
//! paneling is refined (CDi = CL²/(πA), Prandtl), and a high-aspect-ratio rectangular wing's
//! lift slope approaches Prandtl's lifting-line theory (solved here by Glauert's Fourier
//! method, an independent computation).

use std::f64::consts::PI;

use soar_vlm::{
    Camber, Configuration, FlightCondition, Lattice, Reference, Section, Solution, Spacing, Surface,
};

fn section(x: f64, y: f64, chord: f64) -> Section {
    Section {
        leading_edge_m: [x, y, 0.0],
        chord_m: chord,
        twist_rad: 0.0,
        camber: Camber::Flat,
        control: None,
    }
}

fn solve(
    sections: Vec<Section>,
    spanwise: usize,
    spacing: Spacing,
    chordwise: usize,
    reference: Reference,
) -> Solution {
    let config = Configuration {
        surfaces: vec![Surface {
            name: "wing".into(),
            sections,
            spanwise_panels: spanwise,
            spanwise_spacing: spacing,
            chordwise_panels: chordwise,
            chordwise_spacing: Spacing::Uniform,
            mirror: true,
        }],
        reference,
    };
    Lattice::new(&config)
        .expect("valid")
        .solve(&FlightCondition {
            alpha_rad: 4f64.to_radians(),
            ..Default::default()
        })
}

/// An elliptic wing of semispan 5 and root chord 1 with an unswept quarter-chord line, from
/// `n` sections per half at y = s·sin(πi/2n) (one strip between consecutive sections); the tip
/// chord is 10⁻⁶ of the root (the lattice needs a chord > 0).
fn elliptic(n: usize) -> Solution {
    let (s, c0) = (5.0, 1.0);
    let sections = (0..=n)
        .map(|i| {
            let y = s * (0.5 * PI * i as f64 / n as f64).sin();
            let c = (c0 * (1.0 - (y / s).powi(2)).max(0.0).sqrt()).max(1e-6 * c0);
            section(-0.25 * c, y, c)
        })
        .collect();
    let area = PI * s * c0 / 2.0;
    solve(
        sections,
        n,
        Spacing::Uniform,
        4,
        Reference {
            area_m2: area,
            chord_m: c0,
            span_m: 2.0 * s,
            point_m: [0.0; 3],
        },
    )
}

#[test]
fn elliptic_span_efficiency_tends_to_one() {
    let e: Vec<f64> = [8, 16, 32, 64]
        .iter()
        .map(|&n| {
            let sol = elliptic(n);
            sol.trefftz.span_efficiency
        })
        .collect();
    // Monotone approach: each refinement halves the strip width and brings e closer to 1.
    for w in e.windows(2) {
        assert!((1.0 - w[1]).abs() < (1.0 - w[0]).abs(), "e {e:?}");
    }
    // The error is first order in the strip width (it halves with each refinement): the
    // finest lattice is within 1 % of 1, and the Richardson extrapolation 2·e₆₄ − e₃₂ of the
    // last two within 0.2 % (tolerances assumed from that order of convergence).
    assert!((1.0 - e[3]).abs() < 0.01, "e {e:?}");
    assert!((1.0 - (2.0 * e[3] - e[2])).abs() < 0.002, "e {e:?}");
    // The near-field (bound-leg) lift agrees with the far-field lift within 0.1 %.
    let sol = elliptic(64);
    assert!((sol.stability.lift / sol.trefftz.lift - 1.0).abs() < 1e-3);
}

/// Prandtl's lifting line for a rectangular wing of aspect ratio `aspect` with section lift
/// slope 2π: Glauert's monoplane equation Σ A_n sin nθ (nμ + sin θ) = μ α sin θ, μ = 2πc/4b,
/// collocated at m stations, odd n only; CL_α = π A A₁/α.
fn lifting_line_slope(aspect: f64) -> f64 {
    let m = 40;
    let mu = 2.0 * PI / (4.0 * aspect);
    let theta: Vec<f64> = (1..=m).map(|i| 0.5 * PI * i as f64 / m as f64).collect();
    let a = nalgebra::DMatrix::from_fn(m, m, |i, k| {
        let n = (2 * k + 1) as f64;
        (n * theta[i]).sin() * (n * mu + theta[i].sin())
    });
    let b = nalgebra::DVector::from_fn(m, |i, _| mu * theta[i].sin());
    let x = a.lu().solve(&b).expect("solvable");
    PI * aspect * x[0]
}

#[test]
fn rectangular_wing_lift_slope_approaches_lifting_line() {
    let mut errors = Vec::new();
    for aspect in [10.0, 20.0, 40.0, 80.0] {
        let s = aspect / 2.0;
        let sol = solve(
            vec![section(0.0, 0.0, 1.0), section(0.0, s, 1.0)],
            (2.0 * aspect) as usize,
            Spacing::Sine,
            4,
            Reference {
                area_m2: aspect,
                chord_m: 1.0,
                span_m: aspect,
                point_m: [0.25, 0.0, 0.0],
            },
        );
        let vlm = sol.stability_derivatives.alpha.lift;
        let llt = lifting_line_slope(aspect);
        errors.push((vlm / llt - 1.0).abs());
    }
    // The gap (lifting-line theory neglects the chordwise extent of the loading, largest at
    // the square tips) shrinks with A ...
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    // ... and is within 1 % at A = 80 (3.5 % at A = 10).
    assert!(errors[3] < 0.01, "{errors:?}");
}
