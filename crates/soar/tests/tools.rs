//! The research subcommands as a user meets them: `sweep`, `merge`, `min-wind`, `profile`,
//! `feasibility`, `plot`, `periodic`.

use std::path::PathBuf;
use std::process::Output;

mod common;

use common::soar;

fn scratch_dir(name: &str) -> PathBuf {
    common::scratch_dir("tools", name)
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

const BASE: &str = "scenarios/thesis-albatross-uav-log-shear.ron";

#[test]
fn sweep_shards_merge_into_the_unsharded_sweep() {
    let dir = scratch_dir("sweep");
    let d = |name: &str| dir.join(name).display().to_string();
    let common = [
        "sweep",
        BASE,
        "--param",
        "wind.reference.speed_mps=8..12:2",
        "--duration",
        "30",
    ];
    let whole = soar(&[&common[..], &["--jobs", "2", "--out", &d("whole")]].concat());
    assert!(whole.status.success(), "{}", text(&whole));
    assert!(text(&whole).contains("ran 3"), "{}", text(&whole));
    for i in ["0", "1"] {
        let shard = soar(
            &[
                &common[..],
                &[
                    "--jobs",
                    "1",
                    "--shard",
                    i,
                    "--of",
                    "2",
                    "--out",
                    &d(&format!("s{i}")),
                ],
            ]
            .concat(),
        );
        assert!(shard.status.success(), "{}", text(&shard));
    }
    let merged = soar(&["merge", &d("s0"), &d("s1"), "--out", &d("merged")]);
    assert!(merged.status.success(), "{}", text(&merged));
    let read = |name: &str| std::fs::read_to_string(dir.join(name).join("results.csv")).unwrap();
    assert_eq!(read("merged"), read("whole"));
    assert_eq!(read("whole").lines().count(), 4);
    // Run again: nothing left to do.
    let again = soar(&[&common[..], &["--out", &d("whole")]].concat());
    assert!(
        text(&again).contains("ran 0, resumed 3"),
        "{}",
        text(&again)
    );
    // A missing shard: merge says so and fails.
    let partial = soar(&["merge", &d("s0"), "--out", &d("partial")]);
    assert_eq!(partial.status.code(), Some(1), "{}", text(&partial));
    assert!(text(&partial).contains("missing"), "{}", text(&partial));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_rejects_malformed_ranges_and_shards() {
    for args in [
        &["sweep", BASE, "--param", "wind.reference.speed_mps=8..4:1"][..],
        &["sweep", BASE, "--param", "wind.reference.speed_mps=8..12"][..],
        &[
            "sweep", BASE, "--param", "a=1..2:1", "--shard", "2", "--of", "2",
        ][..],
    ] {
        let output = soar(args);
        assert_eq!(output.status.code(), Some(3), "{args:?}: {}", text(&output));
    }
}

#[test]
fn min_wind_prints_its_bracket_and_writes_json() {
    let dir = scratch_dir("min-wind");
    let out = dir.display().to_string();
    let output = soar(&[
        "min-wind",
        BASE,
        "--param",
        "wind.reference.speed_mps",
        "--range",
        "2..26",
        "--cycles",
        "2",
        "--tol",
        "1",
        "--duration",
        "90",
        "--out",
        &out,
        "--quiet",
    ]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(text(&output).contains("bracket ["), "{}", text(&output));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("min-wind.json")).unwrap()).unwrap();
    let lo = json["bracket"][0].as_f64().unwrap();
    let hi = json["bracket"][1].as_f64().unwrap();
    assert!(hi - lo <= 1.0 && lo < hi && (2.0..=26.0).contains(&lo));
    assert_eq!(json["threshold"].as_f64().unwrap(), hi);
    // A bracket whose top does not sustain is refused with exit code 2.
    let bad = soar(&[
        "min-wind",
        BASE,
        "--param",
        "wind.reference.speed_mps",
        "--range",
        "0..1",
        "--cycles",
        "2",
        "--duration",
        "90",
        "--out",
        &out,
    ]);
    assert_eq!(bad.status.code(), Some(3), "{}", text(&bad));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn profile_and_feasibility_write_csv() {
    let output = soar(&["profile", BASE, "--altitudes", "10..30:10"]);
    assert!(output.status.success(), "{}", text(&output));
    let csv = String::from_utf8_lossy(&output.stdout).into_owned();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 4);
    assert!(lines[0].starts_with("altitude_m,") && lines[0].contains("gradient_per_s"));
    assert!(lines[1].starts_with("10,"));
    let dir = scratch_dir("feasibility");
    let out = dir.join("f.csv");
    let output = soar(&[
        "feasibility",
        BASE,
        "--altitudes",
        "1..80:1",
        "--out",
        &out.display().to_string(),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(text(&output).contains("F > 1 at"), "{}", text(&output));
    assert_eq!(std::fs::read_to_string(&out).unwrap().lines().count(), 81);
    let bad = soar(&["profile", BASE, "--altitudes=-5..10:1"]);
    assert_eq!(bad.status.code(), Some(3));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn profile_of_a_linear_gradient_starts_at_the_ground() {
    // Before: `--altitudes 0..` was refused for every wind with "a logarithmic profile is not
    // defined at the ground", a linear gradient's scenario included.
    let wind = "wind=LinearGradient(ground_speed_mps: 1.0, gradient_per_s: 0.2, top_height_m: 40.0, from_deg: 270.0)";
    let output = soar(&["profile", BASE, "--set", wind, "--altitudes", "0..20:10"]);
    assert!(output.status.success(), "{}", text(&output));
    let csv = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(csv.lines().nth(1).unwrap().starts_with("0,"), "{csv}");
    let bad = soar(&["profile", BASE, "--set", wind, "--altitudes=-5..20:10"]);
    assert_eq!(bad.status.code(), Some(3), "{}", text(&bad));
    assert!(text(&bad).contains("≥ 0 m"), "{}", text(&bad));
    assert!(!text(&bad).contains("logarithmic"), "{}", text(&bad));
}

#[test]
fn a_misspelt_sweep_parameter_fails_before_any_case_runs() {
    // Before: exit 0, and every row of results.csv said `error`.
    let dir = scratch_dir("sweep-typo");
    let out = dir.join("typo").display().to_string();
    let output = soar(&[
        "sweep",
        BASE,
        "--param",
        "wind.reference.sped_mps=8..12:2",
        "--out",
        &out,
        "--quiet",
    ]);
    assert_eq!(output.status.code(), Some(3), "{}", text(&output));
    assert!(
        text(&output).contains("--param: field `wind.reference.sped_mps`"),
        "{}",
        text(&output)
    );
    assert!(!dir.join("typo").join("results.csv").exists());
    // Every value refused by the validation: no case builds, so the sweep fails, with the first
    // error.
    let output = soar(&[
        "sweep",
        BASE,
        "--param",
        "initial.airspeed_mps=-2..-1:1",
        "--out",
        &dir.join("negative").display().to_string(),
        "--quiet",
    ]);
    assert_eq!(output.status.code(), Some(3), "{}", text(&output));
    let message = text(&output);
    assert!(
        message.contains("no case of the sweep could be built (2 of 2)"),
        "{message}"
    );
    assert!(
        message.contains("case 0") && message.contains("initial.airspeed_mps"),
        "{message}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn merging_different_sweeps_names_what_differs() {
    let dir = scratch_dir("merge-different");
    let d = |name: &str| dir.join(name).display().to_string();
    for (name, range) in [("a", "8..8:1"), ("b", "9..9:1")] {
        let output = soar(&[
            "sweep",
            BASE,
            "--param",
            &format!("wind.reference.speed_mps={range}"),
            "--duration",
            "1",
            "--out",
            &d(name),
            "--quiet",
        ]);
        assert!(output.status.success(), "{}", text(&output));
    }
    let merged = soar(&["merge", &d("a"), &d("b"), "--out", &d("m")]);
    assert_eq!(merged.status.code(), Some(3), "{}", text(&merged));
    let message = text(&merged);
    // Before: "…/b/sweep.json: field ``: a different sweep from …".
    assert!(!message.contains("field ``"), "{message}");
    assert!(
        message.contains("`plan`") && message.contains("speed_mps=8..8:1"),
        "{message}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plot_writes_non_empty_png_and_svg_files() {
    let dir = scratch_dir("plot");
    let run_dir = dir.join("run").display().to_string();
    let run = soar(&[
        "run",
        "scenarios/barnes-tilted-circle.ron",
        "--out",
        &run_dir,
        "--quiet",
    ]);
    assert!(run.status.success(), "{}", text(&run));
    let plots = dir.join("plots");
    let output = soar(&["plot", &run_dir, "--out", &plots.display().to_string()]);
    assert!(output.status.success(), "{}", text(&output));
    for name in [
        "speeds",
        "energy",
        "flight",
        "three-view",
        "cycle-3d",
        "cycle-energy",
    ] {
        let png = std::fs::read(plots.join(format!("{name}.png"))).unwrap();
        assert!(
            png.len() > 1000 && png.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{name}.png"
        );
        let svg = std::fs::read_to_string(plots.join(format!("{name}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("<polyline"),
            "{name}.svg"
        );
    }
    // A folder without a run is an input error (exit 3), not a panic.
    let missing = soar(&["plot", &dir.join("nothing").display().to_string()]);
    assert_eq!(missing.status.code(), Some(3), "{}", text(&missing));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// What a paper needs of `soar plot`: the title names the scenario and its wind, `--vars` picks
/// the panels (a column the file lacks is left out with a note), `--time` the window, and tick
/// labels carry no spurious decimals (`3500`, not `3500.0`).
#[test]
fn plot_chooses_panels_and_window_and_titles_the_scenario() {
    let dir = scratch_dir("plot-paper");
    let run_dir = dir.join("run").display().to_string();
    let scenario = "scenarios/barnes-tilted-circle.ron";
    let run = soar(&["run", scenario, "--out", &run_dir, "--quiet"]);
    assert!(run.status.success(), "{}", text(&run));
    let plots = dir.join("plots");
    let output = soar(&[
        "plot",
        &run_dir,
        "--scenario",
        scenario,
        "--vars",
        "airspeed_mps,load_factor,no_such_column",
        "--time",
        "2..8",
        "--out",
        &plots.display().to_string(),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(
        text(&output).contains("no column `no_such_column`; its panel of flight.png is left out"),
        "{}",
        text(&output)
    );
    let svg = std::fs::read_to_string(plots.join("flight.svg")).unwrap();
    assert!(svg.contains("barnes-tilted-circle, wind "), "title: {svg}");
    assert!(svg.contains("load factor, g") && svg.contains("airspeed, m/s"));
    // Every tick label is a number without a trailing `.0`.
    let texts: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .filter_map(|t| {
            t.split_once('>')
                .and_then(|(_, rest)| rest.split_once("</text>"))
        })
        .map(|(inner, _)| inner.trim())
        .collect();
    let numbers: Vec<&&str> = texts.iter().filter(|t| t.parse::<f64>().is_ok()).collect();
    assert!(numbers.len() > 10, "{texts:?}");
    assert!(
        numbers
            .iter()
            .all(|t| !t.contains('.') || !t.ends_with('0')),
        "{numbers:?}"
    );
    let three_d = std::fs::read_to_string(plots.join("cycle-3d.svg")).unwrap();
    assert!(three_d.contains("x: east"), "3-D view");
    for bad in [
        &["plot", &run_dir, "--time", "8..2"][..],
        &["plot", &run_dir, "--time", "1000..2000"][..],
        &["plot", &run_dir, "--vars", "nothing_here"][..],
    ] {
        let output = soar(bad);
        assert!(!output.status.success(), "{bad:?}");
        assert!(!text(&output).contains("panicked"), "{}", text(&output));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

// `soar periodic` on a shipped closed cycle started 0.3 m too high finds the shipped start height
// again (to 1e-4 m: Newton's residual tolerance is 1e-6), writes periodic.json and prints the
// `--set`s that apply it; on a scenario that is not a scheduled point mass it is an input error.
#[test]
fn periodic_closes_a_scheduled_cycle_and_prints_its_overrides() {
    let dir = scratch_dir("periodic");
    let scenario = "scenarios/barnes-albatross-snaking-crosswind.ron";
    let shipped_h = 1.797_321_25;
    let output = soar(&[
        "periodic",
        scenario,
        "--set",
        &format!("initial.altitude_m={}", shipped_h + 0.3),
        "--cycles",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(
        text(&output).contains("--set initial.altitude_m="),
        "{}",
        text(&output)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("periodic.json")).unwrap()).unwrap();
    let h = json["initial_altitude_m"].as_f64().unwrap();
    assert!((h - shipped_h).abs() < 1e-4, "{h}");
    assert!(json["residual_airspeed_mps"].as_f64().unwrap().abs() < 1e-6);
    assert_eq!(json["closed"], true);
    assert!(json["lift_coefficient_max"].as_f64().unwrap() <= 1.5);
    // The period as given (5.55 s), not as floating-point noise (issue 14 item 11).
    assert!(
        text(&output).contains("per 5.55 s cycle"),
        "{}",
        text(&output)
    );

    let refused = soar(&["periodic", BASE, "--out", dir.to_str().unwrap()]);
    assert_eq!(refused.status.code(), Some(3), "{}", text(&refused));
    assert!(text(&refused).contains("Scheduled"), "{}", text(&refused));
}

/// Issue 32: an input file given where a folder (`--out`) is expected is a configuration error
/// naming the option, found before any work: min-wind prints no evaluation, run writes nothing.
#[test]
fn an_out_that_is_a_file_is_refused_before_the_work() {
    let dir = scratch_dir("out-is-a-file");
    let file = dir.join("a-file");
    std::fs::write(&file, "keep").unwrap();
    let f = file.display().to_string();
    let below = file.join("below").display().to_string();
    let table = dir.join("table-folder");
    std::fs::create_dir_all(&table).unwrap();
    let t = table.display().to_string();
    for args in [
        &["run", BASE, "--out", &f][..],
        &["run", BASE, "--out", &below][..],
        &[
            "sweep",
            BASE,
            "--param",
            "wind.reference.speed_mps=8..9:1",
            "--out",
            &f,
        ][..],
        &["merge", &dir.display().to_string(), "--out", &f][..],
        &[
            "min-wind",
            BASE,
            "--param",
            "wind.reference.speed_mps",
            "--range",
            "2..26",
            "--out",
            &f,
        ][..],
        &[
            "periodic",
            "scenarios/thesis-albatross-uav-log-shear.ron",
            "--out",
            &f,
        ][..],
        &["plot", &dir.display().to_string(), "--out", &f][..],
        &["profile", BASE, "--out", &t][..],
        &["feasibility", BASE, "--out", &t][..],
    ] {
        let output = soar(args);
        let message = text(&output);
        assert_eq!(output.status.code(), Some(3), "{args:?}: {message}");
        assert!(message.contains("--out"), "{args:?}: {message}");
        assert!(
            !message.contains("sustains") && !message.contains("fails"),
            "{message}"
        );
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 32: sizes and counts the input alone would make unbounded end with exit 3 and a message
/// naming what the user typed, at once.
#[test]
fn hostile_sizes_and_counts_are_refused_by_name() {
    let started = std::time::Instant::now();
    let dir = scratch_dir("hostile-sizes");
    let out = dir.join("out").display().to_string();
    for (args, expected) in [
        (
            &["run", BASE, "--set", "duration_s=1e30", "--out", &out][..],
            "field `duration_s`",
        ),
        (
            &["run", BASE, "--set", "duration_s=1e7"][..],
            "field `duration_s`",
        ),
        (
            &["run", BASE, "--set", "integrator=Rk4(dt_s: 1e-12)"][..],
            "field `integrator.dt_s`: a step of 1e-12 s",
        ),
        (&["check", BASE, "--set", "duration_s=1e30"][..], ""),
        (&["run", "/dev/zero"][..], "larger than 64 MiB"),
        (
            &[
                "sweep",
                BASE,
                "--param",
                "wind.reference.speed_mps=8..9:1",
                "--jobs",
                "10000",
            ][..],
            "--jobs",
        ),
        (
            &[
                "sweep",
                BASE,
                "--param",
                "wind.reference.speed_mps=8..9:1",
                "--duration",
                "1e9",
                "--out",
                &out,
            ][..],
            "--duration",
        ),
        (
            &[
                "min-wind",
                BASE,
                "--param",
                "wind.reference.speed_mps",
                "--range",
                "2..26",
                "--scan",
                "100000",
            ][..],
            "field `--scan`",
        ),
        (
            &[
                "min-wind",
                BASE,
                "--param",
                "wind.reference.speed_mps",
                "--range",
                "2..26",
                "--margin",
                "1e9",
            ][..],
            "field `--margin`",
        ),
        (
            &[
                "min-wind",
                BASE,
                "--param",
                "wind.reference.speed_mps",
                "--range",
                "8..9",
                "--tol",
                "1e-300",
            ][..],
            "field `--tol`: 1e-300 is below the spacing",
        ),
        (
            &["profile", BASE, "--altitudes", "0..1e9:1"][..],
            "--altitudes",
        ),
    ] {
        // `check` takes no --set: it is refused by clap (2); every other case is exit 3.
        let output = soar(args);
        let message = text(&output);
        if args[0] == "check" {
            assert_eq!(output.status.code(), Some(2), "{args:?}: {message}");
            continue;
        }
        assert_eq!(output.status.code(), Some(3), "{args:?}: {message}");
        assert!(message.contains(expected), "{args:?}: {message}");
    }
    assert!(started.elapsed().as_secs() < 60, "{:?}", started.elapsed());
    // A sweep whose every case failed stays a failure when it is resumed.
    let again = soar(&[
        "sweep",
        BASE,
        "--param",
        "wind.reference.speed_mps=8..9:1",
        "--duration",
        "1e9",
        "--out",
        &out,
    ]);
    assert_eq!(again.status.code(), Some(3), "{}", text(&again));
    assert!(
        text(&again).contains("resumed 2, 2 could not be built"),
        "{}",
        text(&again)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 32: `soar plot` reads strictly: a text cell in a number column names the file, line
/// and column; a time axis that stands still is refused; a text column cannot be plotted; each is
/// exit 3.
#[test]
fn plot_reads_its_input_strictly() {
    let dir = scratch_dir("plot-strict");
    let run_dir = dir.join("run");
    let run = soar(&[
        "run",
        "scenarios/barnes-tilted-circle.ron",
        "--set",
        "duration_s=2.0",
        "--out",
        &run_dir.display().to_string(),
        "--quiet",
    ]);
    assert!(run.status.success(), "{}", text(&run));
    let csv_path = run_dir.join("trajectory.csv");
    let original = std::fs::read_to_string(&csv_path).unwrap();
    let r = run_dir.display().to_string();
    let plot = |extra: &[&str]| soar(&[&["plot", r.as_str()][..], extra].concat());
    let vars = plot(&["--vars", "phase"]);
    assert_eq!(vars.status.code(), Some(3), "{}", text(&vars));
    assert!(
        text(&vars).contains("`phase` of trajectory.csv holds text"),
        "{}",
        text(&vars)
    );
    // Line 3 (the second sample), column 4 (altitude_m): a word.
    let mut lines: Vec<String> = original.lines().map(str::to_owned).collect();
    let mut cells: Vec<&str> = lines[2].split(',').collect();
    cells[3] = "high";
    lines[2] = cells.join(",");
    std::fs::write(&csv_path, lines.join("\n") + "\n").unwrap();
    let bad = plot(&[]);
    assert_eq!(bad.status.code(), Some(3), "{}", text(&bad));
    assert!(
        text(&bad).contains("trajectory.csv:3: column 4 (`altitude_m`): `high` is not a number"),
        "{}",
        text(&bad)
    );
    // Every sample at the same time.
    let constant: Vec<String> = original
        .lines()
        .enumerate()
        .map(|(i, line)| match i {
            0 => line.to_owned(),
            _ => format!("7{}", &line[line.find(',').unwrap()..]),
        })
        .collect();
    std::fs::write(&csv_path, constant.join("\n") + "\n").unwrap();
    let flat = plot(&[]);
    assert_eq!(flat.status.code(), Some(3), "{}", text(&flat));
    assert!(
        text(&flat).contains("time must increase"),
        "{}",
        text(&flat)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
