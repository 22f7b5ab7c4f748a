//! `soar import geometry`: the thesis' Albatross UAV geometry (aircraft-data/geometry/) through
//! soar's vortex-lattice method into an airframe that `soar check` accepts and that flies the
//! thesis scenario for 20 s; and the command's errors.

use std::process::Output;

mod common;

use common::{soar, workspace_root};

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn geometry_file() -> String {
    workspace_root()
        .join("aircraft-data/geometry/albatross-uav.ron")
        .to_str()
        .unwrap()
        .to_owned()
}

/// `soar check` accepts the imported `airframe`, and `scenario` (a workspace path) with its
/// airframe reference `shipped` replaced by it flies 20 s: not cut short by ground contact,
/// stall or a failed trim.
fn checks_and_flies_20_s(
    dir: &std::path::Path,
    airframe: &std::path::Path,
    scenario: &str,
    shipped: &str,
) {
    let check = soar(&["check", airframe.to_str().unwrap()]);
    assert_eq!(check.status.code(), Some(0), "{}", stderr(&check));
    let text = std::fs::read_to_string(workspace_root().join(scenario))
        .unwrap()
        .replace(
            &format!("{shipped:?}"),
            &format!("{:?}", airframe.to_str().unwrap()),
        );
    // The scenario must fly the imported airframe, not the shipped one.
    assert!(
        text.contains(&format!("{:?}", airframe.to_str().unwrap())),
        "{scenario} does not reference {shipped}"
    );
    let scenario_path = dir.join("scenario.ron");
    std::fs::write(&scenario_path, text).unwrap();
    let run_dir = dir.join("run");
    let run = soar(&[
        "run",
        scenario_path.to_str().unwrap(),
        "--quiet",
        "--out",
        run_dir.to_str().unwrap(),
        "--set",
        "duration_s=20.0",
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json")).unwrap())
            .unwrap();
    let t = summary["sim_time_s"].as_f64().unwrap();
    assert!((t - 20.0).abs() < 1e-6, "{summary}");
}

#[test]
fn imported_albatross_checks_and_flies() {
    let dir = common::scratch_dir("import-geometry", "fly");
    let out = dir.join("albatross-vlm.ron");
    let output = soar(&[
        "import",
        "geometry",
        &geometry_file(),
        "--out",
        out.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = std::fs::read_to_string(&out).unwrap();
    for cited in [
        "Schlichting turbulent Cf",
        "lattice dCL/dalpha, stability axes",
        "geometry ",
        "negated (soar's sign)",
    ] {
        assert!(text.contains(cited), "`{cited}` missing in:\n{text}");
    }
    checks_and_flies_20_s(
        &dir,
        &out,
        "scenarios/thesis-albatross-uav-log-shear.ron",
        "../aircraft-data/albatross-uav.ron",
    );
}

#[test]
fn bad_geometry_exits_3_naming_file_and_field() {
    let dir = common::scratch_dir("import-geometry", "errors");
    let bad = std::fs::read_to_string(geometry_file())
        .unwrap()
        .replace("spanwise_panels: 24", "spanwise_panels: 2");
    let path = dir.join("bad.ron");
    std::fs::write(&path, bad).unwrap();
    let output = soar(&[
        "import",
        "geometry",
        path.to_str().unwrap(),
        "--out",
        dir.join("x.ron").to_str().unwrap(),
    ]);
    let message = stderr(&output);
    assert_eq!(output.status.code(), Some(3), "{message}");
    assert!(
        message.contains("bad.ron") && message.contains("surfaces[0].spanwise_panels"),
        "{message}"
    );
}

/// `--spans`: the thesis' initial UAV telescoped to its two spans gives a hybrid-table airframe
/// that `soar check` accepts and that flies the thesis' initial-UAV scenario for 20 s in place
/// of the reconstructed tables.
#[test]
fn spans_give_a_hybrid_airframe_that_flies() {
    let dir = common::scratch_dir("import-geometry", "spans");
    let out = dir.join("thesis-uav-spans.ron");
    let geometry = workspace_root().join("aircraft-data/geometry/thesis-uav.ron");
    let output = soar(&[
        "import",
        "geometry",
        geometry.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--spans",
        "8ft,12ft",
        "--force",
    ]);
    assert_eq!(output.status.code(), Some(0), "{}", stderr(&output));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("HybridTables(") && text.contains("name: \"wingspan\""));
    checks_and_flies_20_s(
        &dir,
        &out,
        "scenarios/thesis-initial-uav-log-shear.ron",
        "../aircraft-data/thesis-uav.ron",
    );
}

#[test]
fn bad_spans_exit_3_naming_the_option() {
    let dir = common::scratch_dir("import-geometry", "bad-spans");
    for (spans, expected) in [
        ("12ft,8ft", "strictly increasing"),
        ("8ft,twelve", "--spans: expected wingspans in metres"),
        ("0.5,2.4384", "--spans: expected spans of at least"),
    ] {
        let output = soar(&[
            "import",
            "geometry",
            workspace_root()
                .join("aircraft-data/geometry/thesis-uav.ron")
                .to_str()
                .unwrap(),
            "--out",
            dir.join("x.ron").to_str().unwrap(),
            "--spans",
            spans,
            "--force",
        ]);
        let message = stderr(&output);
        assert_eq!(output.status.code(), Some(3), "{spans}: {message}");
        assert!(message.contains(expected), "{spans}: {message}");
    }
}

/// A geometry means one thing (docs/vlm.md, "Orientation"): the thesis UAV's wing listed tip
/// first gives the CL of the wing listed root to tip (such a wing gave CL 0.067 against 0.469),
/// exit 0 with a note; a mirrored wing across the symmetry plane is exit 3 naming the surface;
/// a span that would pass the panel limit names `--spans` and ends (1e300 hung).
#[test]
fn reversed_and_crossing_wings_and_huge_spans() {
    let dir = common::scratch_dir("import-geometry", "hostile");
    let original = workspace_root().join("aircraft-data/geometry/thesis-uav.ron");
    let text = std::fs::read_to_string(&original).unwrap();
    // The wing's sections: the first `sections: [` of the file, to its closing bracket.
    let start = text.find("sections: [").unwrap();
    let end = start + text[start..].find("\n            ],").unwrap();
    let wing =
        |sections: &str| format!("{}sections: [\n{sections}{}", &text[..start], &text[end..]);
    let section = |y: &str, control: &str| {
        format!(
            "                (leading_edge_m: (0.481584, {y}, 0.0), chord_m: 0.3048, camber: Naca4(\"2412\"){control}),\n"
        )
    };
    let aileron = |gain: &str| {
        format!(
            ", control: Some((name: \"aileron\", hinge_chord_fraction: 0.75, gain: {gain}, symmetric: false))"
        )
    };
    let root_first = wing(&format!(
        "{}{}{}",
        section("0.0", ""),
        section("0.73152", &aileron("1.0")),
        section("1.2192", "")
    ));
    // Tip first: the aileron on the outer interval, now from the tip's section, its hinge line
    // (and so its gain) reversed.
    let tip_first = wing(&format!(
        "{}{}{}",
        section("1.2192", &aileron("-1.0")),
        section("0.73152", ""),
        section("0.0", "")
    ));
    let crossing = wing(&format!(
        "{}{}{}",
        section("-0.5", ""),
        section("0.73152", &aileron("1.0")),
        section("1.2192", "")
    ));
    let import = |name: &str, geometry: &str, spans: Option<&str>| {
        let path = dir.join(format!("{name}.ron"));
        std::fs::write(&path, geometry).unwrap();
        let out = dir.join(format!("{name}-out.ron"));
        let mut args = vec![
            "import".to_owned(),
            "geometry".to_owned(),
            path.to_str().unwrap().to_owned(),
            "--out".to_owned(),
            out.to_str().unwrap().to_owned(),
            "--force".to_owned(),
        ];
        if let Some(s) = spans {
            args.extend(["--spans".to_owned(), s.to_owned()]);
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        soar(&refs)
    };
    let summary = |output: &Output| {
        let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
        let at = stdout
            .find("CL ")
            .unwrap_or_else(|| panic!("no CL in {stdout}"));
        stdout[at..].to_owned()
    };
    let reference = import("root-first", &root_first, None);
    assert_eq!(reference.status.code(), Some(0), "{}", stderr(&reference));
    assert!(
        summary(&reference).starts_with("CL 0.1"),
        "{}",
        summary(&reference)
    );
    let out = import("tip-first", &tip_first, None);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // CL, CL_alpha, Cm_alpha and the span efficiency, as printed.
    assert_eq!(summary(&out), summary(&reference));
    assert!(
        stderr(&out).contains("surfaces[0] ('wing')") && stderr(&out).contains("reverse order"),
        "{}",
        stderr(&out)
    );
    let out = import("crossing", &crossing, None);
    let message = stderr(&out);
    assert_eq!(out.status.code(), Some(3), "{message}");
    assert!(
        message.contains("surfaces[0].mirror") && message.contains("'wing'"),
        "{message}"
    );
    for spans in ["2.4384,1e300", "2.4384,300"] {
        let out = import("spans", &text, Some(spans));
        let message = stderr(&out);
        assert_eq!(out.status.code(), Some(3), "{spans}: {message}");
        assert!(
            message.contains("--spans") && message.contains("panels"),
            "{spans}: {message}"
        );
    }
}
