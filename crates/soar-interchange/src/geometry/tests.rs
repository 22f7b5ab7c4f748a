//! Unit tests of the geometry import.

use super::*;

const ALBATROSS: &str = include_str!("../../../../aircraft-data/geometry/albatross-uav.ron");

#[test]
fn albatross_geometry_converts_to_an_airframe() {
    let g = GeometryFile::parse(ALBATROSS, "albatross-uav.ron").expect("parses");
    let out = convert_geometry(&g, "albatross-uav.ron").expect("converts");
    // Table 3.6's reference area and span are the airframe's.
    let r = out.airframe.reference_geometry();
    assert!((r.area_m2 - 1.07953332).abs() < 1e-9);
    assert!((r.span_m - 3.5052).abs() < 1e-12);
}

#[test]
fn errors_name_the_file_and_field() {
    let bad = ALBATROSS.replace("chord_m: 0.36590", "chord_m: -0.36590");
    let g = GeometryFile::parse(&bad, "a.ron").expect("parses");
    let e = convert_geometry(&g, "a.ron")
        .expect_err("negative chord")
        .to_string();
    assert!(
        e.contains("a.ron") && e.contains("surfaces[0].sections[0].chord_m"),
        "{e}"
    );
    let bad = ALBATROSS.replace("mass_kg: 11.79340162", "mass_kg: \"heavy\"");
    let e = GeometryFile::parse(&bad, "b.ron")
        .expect_err("string mass")
        .to_string();
    assert!(e.contains("b.ron") && e.contains("mass.mass_kg"), "{e}");
}

mod spans {
    use super::*;
    use soar_aero::{AeroInput, AeroModel, ControlDeflections};

    const SPAN_M: f64 = 3.5052;

    fn albatross() -> GeometryFile {
        GeometryFile::parse(ALBATROSS, "albatross-uav.ron").expect("parses")
    }

    fn input(alpha_rad: f64, beta_rad: f64, span_m: f64) -> AeroInput {
        AeroInput {
            airspeed_mps: 15.0,
            alpha_rad,
            beta_rad,
            rates_air_body_radps: nalgebra::Vector3::new(0.4, -0.3, 0.2),
            controls: ControlDeflections {
                elevator_rad: -0.03,
                aileron_rad: 0.05,
                rudder_rad: 0.02,
            },
            wingspan_m: Some(span_m),
            bank_rad: 0.0,
        }
    }

    /// At the geometry's own span and α_ref (a breakpoint of every table) the hybrid tables are
    /// the lattice itself, as is the single-span import: the two airframes agree to the written
    /// digits (12 significant), rates and controls included.
    #[test]
    fn the_geometry_span_reproduces_the_single_span_import() {
        let g = albatross();
        let hybrid = convert_geometry_spans(&g, "a.ron", &[3.2, SPAN_M, 4.2]).expect("converts");
        let linear = convert_geometry(&g, "a.ron").expect("converts");
        let x = input(g.alpha_ref_rad, 0.0, SPAN_M);
        let h = hybrid.airframe.aero_model_ref().coefficients(&x);
        let l = linear.airframe.aero_model_ref().coefficients(&x);
        for (name, a, b) in [
            ("CL", h.lift, l.lift),
            ("CY", h.side_force, l.side_force),
            ("Cl", h.roll, l.roll),
            ("Cm", h.pitch, l.pitch),
            ("Cn", h.yaw, l.yaw),
        ] {
            assert!((a - b).abs() < 1e-9, "{name}: hybrid {a}, linear {b}");
        }
        // Drag: the linear model's induced drag follows the total lift exactly (a parabola),
        // the hybrid's through the polar's local slope; they differ by k·ΔCL², ΔCL ≈ 0.03.
        let k = linear.airframe.drag_polar().unwrap().k();
        assert!(
            (h.drag - l.drag).abs() < 2.0 * k * 0.03f64.powi(2),
            "{h:?} {l:?}"
        );
        let r = hybrid.airframe.reference_geometry();
        assert!((r.span_m - SPAN_M).abs() < 1e-12 && (r.area_m2 - 1.07953332).abs() < 1e-9);
    }

    #[test]
    fn telescoping_slides_the_outer_interval() {
        let g = albatross();
        let wing = &g.surfaces[0];
        let tip = wing.sections.last().unwrap();
        let out = telescoped(&g, 4.0, "a.ron").expect("extends");
        let w = &out.surfaces[0];
        assert_eq!(w.sections.len(), wing.sections.len() + 1);
        let new_tip = w.sections.last().unwrap();
        assert!((new_tip.leading_edge_m[1] - (tip.leading_edge_m[1] + 0.2474)).abs() < 1e-12);
        assert!(new_tip.chord_m == tip.chord_m && new_tip.control.is_none());
        // Both sides of a constant-chord extension: 2 · c_tip · Δy.
        let added = 2.0 * tip.chord_m * 0.2474;
        assert!((out.reference.area_m2 - (g.reference.area_m2 + added)).abs() < 1e-12);
        assert_eq!(out.reference.chord_m, g.reference.chord_m);
        assert!(w.spanwise_panels > wing.spanwise_panels);
        // Retracting by 0.1 m per side along the outer interval (y 1.55 to 1.7526).
        let out = telescoped(&g, SPAN_M - 0.2, "a.ron").expect("retracts");
        let w = &out.surfaces[0];
        let inner = &wing.sections[wing.sections.len() - 2];
        let t = (0.2026 - 0.1) / 0.2026;
        let c = inner.chord_m + t * (tip.chord_m - inner.chord_m);
        assert!((w.sections.last().unwrap().chord_m - c).abs() < 1e-12);
        let removed = 2.0 * 0.5 * (c + tip.chord_m) * 0.1;
        assert!((out.reference.area_m2 - (g.reference.area_m2 - removed)).abs() < 1e-12);
    }

    /// A longer wing has the larger lift slope and the smaller induced-drag factor (aspect
    /// ratio), and the written tables keep CL within the file's CL_max.
    #[test]
    fn spans_follow_the_aspect_ratio() {
        let g = albatross();
        let spans = [3.2, SPAN_M, 4.0, 4.5];
        let out = convert_geometry_spans(&g, "a.ron", &spans).expect("converts");
        let slopes: Vec<f64> = out
            .spans
            .iter()
            .map(|s| s.at_reference.stability_derivatives.alpha.lift)
            .collect();
        assert!(slopes.windows(2).all(|w| w[1] > w[0]), "{slopes:?}");
        let model = out.airframe.aero_model_ref();
        for b in spans {
            let cl_max = (0..=400)
                .map(|i| {
                    let a = (-20.0 + 0.1 * f64::from(i)).to_radians();
                    let mut x = input(a, 0.0, b);
                    x.rates_air_body_radps = nalgebra::Vector3::zeros();
                    x.controls = ControlDeflections::default();
                    model.coefficients(&x).lift
                })
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                cl_max <= g.cl_max + 1e-3 && cl_max > g.cl_max - 0.05,
                "{b}: {cl_max}"
            );
        }
    }

    #[test]
    fn bad_spans_name_the_option() {
        let g = albatross();
        let e = convert_geometry_spans(&g, "a.ron", &[4.0, 3.0])
            .expect_err("decreasing")
            .to_string();
        assert!(
            e.contains("--spans") && e.contains("strictly increasing"),
            "{e}"
        );
        let e = convert_geometry_spans(&g, "a.ron", &[2.0, 3.5])
            .expect_err("too short")
            .to_string();
        assert!(e.contains("--spans") && e.contains("at least 3.1"), "{e}");
        let e = convert_geometry_spans(&g, "a.ron", &[])
            .expect_err("empty")
            .to_string();
        assert!(e.contains("--spans"), "{e}");
    }
}
