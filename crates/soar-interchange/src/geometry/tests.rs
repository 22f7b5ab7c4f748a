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
