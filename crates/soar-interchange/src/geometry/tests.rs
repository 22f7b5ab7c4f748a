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

#[test]
fn an_endless_or_binary_geometry_file_ends_with_a_read_error() {
    let path = std::path::Path::new("/dev/urandom");
    if path.exists() {
        let e = GeometryFile::read(path).expect_err("endless").to_string();
        assert!(e.contains("/dev/urandom"), "{e}");
    }
    let e = GeometryFile::read(std::path::Path::new(env!("CARGO_MANIFEST_DIR")))
        .expect_err("a folder")
        .to_string();
    assert!(e.contains("cannot read"), "{e}");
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

/// Hostile geometries: one meaning per geometry, refusals naming the field (issue 32).
mod orientation {
    use super::*;

    fn albatross() -> GeometryFile {
        GeometryFile::parse(ALBATROSS, "albatross-uav.ron").expect("parses")
    }

    /// The wing's sections listed tip first, each control on the section that begins its
    /// interval in that order with its gain negated (its hinge line runs the other way).
    fn wing_tip_first(g: &mut GeometryFile) {
        let s = &mut g.surfaces[0].sections;
        let n = s.len();
        let controls: Vec<_> = s.iter().map(|x| x.control.clone()).collect();
        s.reverse();
        for (k, sec) in s.iter_mut().enumerate() {
            sec.control = (k + 1 < n)
                .then(|| controls[n - 2 - k].clone())
                .flatten()
                .map(|mut c| {
                    c.gain = -c.gain;
                    c
                });
        }
    }

    fn coefficients(out: &GeometryAirframe) -> Vec<f64> {
        let s = &out.solution;
        let d = &s.stability_derivatives;
        let mut v = vec![
            s.stability.lift,
            d.alpha.lift,
            d.alpha.pitch,
            d.beta.roll,
            d.roll_rate.roll,
            s.trefftz.span_efficiency,
        ];
        v.extend(d.controls.iter().map(|(_, c)| c.roll + c.pitch + c.yaw));
        v
    }

    fn assert_same(a: &GeometryAirframe, b: &GeometryAirframe) {
        for (x, y) in coefficients(a).iter().zip(coefficients(b)) {
            assert!((x - y).abs() < 1e-9 * (1.0 + x.abs()), "{x} against {y}");
        }
        same_model(&a.airframe, &b.airframe);
    }

    /// The two airframes' coefficients agree at a condition with every input non-zero.
    fn same_model(a: &soar_aero::AirframeFile, b: &soar_aero::AirframeFile) {
        use soar_aero::{AeroInput, AeroModel, ControlDeflections};
        let x = AeroInput {
            airspeed_mps: 15.0,
            alpha_rad: 0.05,
            beta_rad: 0.04,
            rates_air_body_radps: nalgebra::Vector3::new(0.4, -0.3, 0.2),
            controls: ControlDeflections {
                elevator_rad: -0.03,
                aileron_rad: 0.05,
                rudder_rad: 0.02,
            },
            wingspan_m: Some(3.8),
            bank_rad: 0.0,
        };
        let (p, q) = (
            a.aero_model_ref().coefficients(&x),
            b.aero_model_ref().coefficients(&x),
        );
        for (u, v) in [
            (p.lift, q.lift),
            (p.drag, q.drag),
            (p.side_force, q.side_force),
            (p.roll, q.roll),
            (p.pitch, q.pitch),
            (p.yaw, q.yaw),
        ] {
            assert!((u - v).abs() < 1e-9, "{p:?} against {q:?}");
        }
    }

    #[test]
    fn a_wing_listed_tip_first_is_the_same_airframe() {
        let g = albatross();
        let reference = convert_geometry(&g, "a.ron").expect("converts");
        // 2 deg root incidence and NACA 2412 camber: CL well above zero at alpha_ref.
        assert!(reference.solution.stability.lift > 0.4);
        let mut tip = g.clone();
        wing_tip_first(&mut tip);
        let out = convert_geometry(&tip, "a.ron").expect("converts");
        assert_same(&reference, &out);
        assert!(
            out.notes
                .iter()
                .any(|n| n.contains("surfaces[0] ('wing')") && n.contains("reverse order")),
            "{:?}",
            out.notes
        );
        // And --spans telescopes the tip-first wing as the root-first one.
        let a = convert_geometry_spans(&g, "a.ron", &[3.5052, 4.0]).expect("converts");
        let b = convert_geometry_spans(&tip, "a.ron", &[3.5052, 4.0]).expect("converts");
        same_model(&a.airframe, &b.airframe);
    }

    #[test]
    fn a_wing_drawn_on_the_left_and_mirrored_is_the_same_airframe() {
        let g = albatross();
        let reference = convert_geometry(&g, "a.ron").expect("converts");
        let mut left = g.clone();
        for s in &mut left.surfaces[0].sections {
            s.leading_edge_m[1] = -s.leading_edge_m[1];
        }
        let out = convert_geometry(&left, "a.ron").expect("converts");
        assert_same(&reference, &out);
        assert!(
            out.notes.iter().any(|n| n.contains("mirror image")),
            "{:?}",
            out.notes
        );
    }

    #[test]
    fn a_mirrored_wing_across_the_symmetry_plane_is_refused() {
        let mut g = albatross();
        g.surfaces[0].sections[0].leading_edge_m[1] = -0.3;
        let e = convert_geometry(&g, "a.ron")
            .expect_err("crosses")
            .to_string();
        assert!(
            e.contains("a.ron") && e.contains("surfaces[0].mirror") && e.contains("'wing'"),
            "{e}"
        );
        let e = convert_geometry_spans(&g, "a.ron", &[3.5, 4.0])
            .expect_err("crosses")
            .to_string();
        assert!(e.contains("surfaces[0].mirror"), "{e}");
    }

    #[test]
    fn a_mirrored_fin_in_the_symmetry_plane_is_refused() {
        let mut g = albatross();
        g.surfaces[2].mirror = true;
        let e = convert_geometry(&g, "a.ron")
            .expect_err("in the plane")
            .to_string();
        assert!(
            e.contains("surfaces[2].mirror") && e.contains("'fin'"),
            "{e}"
        );
    }

    #[test]
    fn sections_out_of_order_are_refused_as_listed() {
        let mut g = albatross();
        g.surfaces[0].sections.swap(1, 2);
        let e = convert_geometry(&g, "a.ron")
            .expect_err("out of order")
            .to_string();
        assert!(
            e.contains("surfaces[0].sections[2].leading_edge_m") && e.contains("span order"),
            "{e}"
        );
        // On a tip-first wing, errors name the sections as the file lists them.
        let mut g = albatross();
        wing_tip_first(&mut g);
        g.surfaces[0].sections[1].chord_m = -0.2;
        let e = convert_geometry(&g, "a.ron")
            .expect_err("chord")
            .to_string();
        assert!(e.contains("surfaces[0].sections[1].chord_m"), "{e}");
    }

    #[test]
    fn a_span_past_the_panel_limit_names_the_option() {
        let g = albatross();
        for spans in [vec![3.5, 200.0], vec![3.5, 1e300]] {
            let e = convert_geometry_spans(&g, "a.ron", &spans)
                .expect_err("too many panels")
                .to_string();
            assert!(
                e.contains("--spans") && e.contains(&soar_vlm::MAX_PANELS.to_string()),
                "{e}"
            );
        }
    }

    #[test]
    fn panel_counts_near_the_limit_warn() {
        let mut g = albatross();
        assert_eq!(panel_warning(&g, &[]), None);
        g.surfaces[0].spanwise_panels = 170;
        let w = panel_warning(&g, &[]).expect("a warning");
        assert!(w.contains("near the limit"), "{w}");
        // With --spans the largest span counts: 150 spanwise panels are 1888 in all at the
        // geometry's span, more than 2000 at 4 m.
        g.surfaces[0].spanwise_panels = 150;
        assert_eq!(panel_warning(&g, &[]), None);
        assert!(panel_warning(&g, &[3.0, 4.0]).is_some());
    }
}
