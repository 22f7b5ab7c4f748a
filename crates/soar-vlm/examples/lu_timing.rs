//! Wall time of `Lattice::new` (build, LU factorisation, unit solutions) against the panel
//! count, for choosing `MAX_PANELS`:
//! `cargo run --release -p soar-vlm --example lu_timing -- 500 1000 2000`.
#![allow(clippy::print_stdout)]

use std::time::Instant;

use soar_vlm::{Camber, Configuration, Lattice, Reference, Section, Spacing, Surface};

fn main() {
    let counts: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("panel counts"))
        .collect();
    for n in counts {
        // A mirrored wing of 8 chordwise panels: n/16 strips a side.
        let spanwise = (n / 16).max(1);
        let section = |y: f64| Section {
            leading_edge_m: [0.0, y, 0.0],
            chord_m: 0.3,
            twist_rad: 0.0,
            camber: Camber::Naca4("2412".into()),
            control: None,
        };
        let config = Configuration {
            surfaces: vec![Surface {
                name: "wing".into(),
                sections: vec![section(0.0), section(2.0)],
                spanwise_panels: spanwise,
                spanwise_spacing: Spacing::Cosine,
                chordwise_panels: 8,
                chordwise_spacing: Spacing::Cosine,
                mirror: true,
            }],
            reference: Reference {
                area_m2: 1.2,
                chord_m: 0.3,
                span_m: 4.0,
                point_m: [0.1, 0.0, 0.0],
            },
        };
        let t = Instant::now();
        let lattice = Lattice::new(&config).expect("lattice");
        println!(
            "{} panels: {:.2} s",
            lattice.panel_count(),
            t.elapsed().as_secs_f64()
        );
    }
}
