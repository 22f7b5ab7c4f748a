//! Criterion bench: derivatives of a 400-panel wing, tail and fin (the criterion:
//! under 50 ms from geometry to every stability and control derivative).
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use soar_vlm::{
    Camber, Configuration, ControlSurface, FlightCondition, Lattice, Reference, Section, Spacing,
    Surface,
};

fn section(le: [f64; 3], chord: f64, control: Option<(&str, bool)>) -> Section {
    Section {
        leading_edge_m: le,
        chord_m: chord,
        twist_rad: 0.0,
        camber: Camber::Naca4("2412".into()),
        control: control.map(|(name, symmetric)| ControlSurface {
            name: name.into(),
            hinge_chord_fraction: 0.75,
            gain: 1.0,
            symmetric,
        }),
    }
}

/// Wing 2 × 30 × 5, tail 2 × 10 × 4, fin 5 × 4: 400 panels.
fn configuration() -> Configuration {
    let surface = |name: &str, sections, ns, nc, mirror| Surface {
        name: name.into(),
        sections,
        spanwise_panels: ns,
        spanwise_spacing: Spacing::Cosine,
        chordwise_panels: nc,
        chordwise_spacing: Spacing::Cosine,
        mirror,
    };
    Configuration {
        surfaces: vec![
            surface(
                "wing",
                vec![
                    section([0.0, 0.0, 0.0], 0.3, None),
                    section([0.02, 1.2, 0.05], 0.25, Some(("aileron", false))),
                    section([0.06, 2.0, 0.1], 0.15, None),
                ],
                30,
                5,
                true,
            ),
            surface(
                "tail",
                vec![
                    section([1.2, 0.0, 0.0], 0.18, Some(("elevator", true))),
                    section([1.25, 0.4, 0.0], 0.12, None),
                ],
                10,
                4,
                true,
            ),
            surface(
                "fin",
                vec![
                    section([1.15, 0.0, 0.0], 0.2, Some(("rudder", true))),
                    section([1.25, 0.0, 0.35], 0.12, None),
                ],
                5,
                4,
                false,
            ),
        ],
        reference: Reference {
            area_m2: 1.0,
            chord_m: 0.25,
            span_m: 4.0,
            point_m: [0.1, 0.0, 0.0],
        },
    }
}

fn bench(c: &mut Criterion) {
    let config = configuration();
    let condition = FlightCondition {
        alpha_rad: 0.05,
        ..Default::default()
    };
    assert_eq!(
        Lattice::new(&config).map(|l| l.panel_count()).ok(),
        Some(400)
    );
    c.bench_function("vlm/derivatives_400_panels", |b| {
        b.iter(|| {
            let lattice = Lattice::new(black_box(&config)).expect("valid");
            black_box(lattice.solve(black_box(&condition)))
        })
    });
    let lattice = Lattice::new(&config).expect("valid");
    c.bench_function("vlm/solve_factorised_400_panels", |b| {
        b.iter(|| black_box(lattice.solve(black_box(&condition))))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
