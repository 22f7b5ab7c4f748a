//! `soar optimize` as a user meets it: the outputs of one optimum, its replay, a family, and bad
//! input refused with exit code 2.

use std::process::Output;

mod common;

use common::soar;

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

const SACHS: &str = "scenarios/sachs-albatross-log-shear.ron";

#[test]
fn one_optimum_writes_json_csv_a_replayable_scenario_and_its_replay() {
    let dir = common::scratch_dir("optimize", "sachs");
    let out = dir.display().to_string();
    let output = soar(&["optimize", SACHS, "--out", &out, "--quiet"]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(
        text(&output).contains("wind.reference.speed_mps"),
        "{}",
        text(&output)
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("optimal.json")).unwrap()).unwrap();
    for key in [
        "objective",
        "converged",
        "wind_scale",
        "wind_reference_field",
        "wind_reference_value",
        "period_s",
        "altitude_min_m",
        "altitude_max_m",
        "airspeed_min_mps",
        "airspeed_max_mps",
        "lift_coefficient_max",
        "load_factor_max",
        "bank_max_deg",
        "net_velocity_ned_mps",
        "net_upwind_mps",
        "net_crosswind_mps",
        "energy_gain_per_cycle_j",
        "nodes",
        "iterations",
        "solve_time_s",
        "closure_error",
    ] {
        assert!(json.get(key).is_some(), "optimal.json lacks `{key}`");
    }
    assert_eq!(json["converged"], true);
    assert_eq!(json["objective"], "min-wind");
    let csv = std::fs::read_to_string(dir.join("optimal.csv")).unwrap();
    assert!(csv.starts_with("t_s,north_m,east_m,altitude_m,airspeed_mps"));
    assert!(csv.lines().count() > 30);
    // `soar run optimal.ron` tracks the optimum for eight periods (the default `--periods`) and
    // is sustained; the optimize run said so too.
    assert_eq!(json["replay"]["end_reason"], "completed", "{json}");
    assert_eq!(json["replay"]["sustained"], true, "{json}");
    assert!(json["stages"].as_array().is_some_and(|s| !s.is_empty()));
    let replay_dir = dir.join("run");
    let run = soar(&[
        "run",
        &dir.join("optimal.ron").display().to_string(),
        "--out",
        &replay_dir.display().to_string(),
        "--quiet",
    ]);
    assert!(run.status.success(), "{}", text(&run));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(replay_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["end_reason"]["kind"], "completed", "{summary}");
    let period = json["period_s"].as_f64().unwrap();
    assert!((summary["sim_time_s"].as_f64().unwrap() - 8.0 * period).abs() < 0.05);
    assert_eq!(summary["sustained"], true, "{summary}");
    assert!(dir.join("replay/trajectory.csv").is_file());
}

/// Options the mesh refinement or the clock cannot use are the user's error (exit 3) naming
/// the option, before any solve; an --out that is a file likewise.
#[test]
fn unusable_options_are_refused_by_name() {
    for (args, option) in [
        (vec!["--nodes", "200"], "--nodes"),
        (vec!["--nodes", "3"], "--nodes"),
        (vec!["--time-limit", "0"], "--time-limit"),
        (vec!["--time-limit", "NaN"], "--time-limit"),
    ] {
        let mut all = vec!["optimize", SACHS];
        all.extend(args);
        let output = soar(&all);
        assert_eq!(output.status.code(), Some(3), "{}", text(&output));
        assert!(text(&output).contains(option), "{}", text(&output));
    }
    let dir = common::scratch_dir("optimize", "out-file");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let output = soar(&["optimize", SACHS, "--out", &file.display().to_string()]);
    assert_eq!(output.status.code(), Some(3), "{}", text(&output));
    assert!(text(&output).contains("--out"), "{}", text(&output));
}

/// A solve cut by the time limit is a runtime failure (exit 1), not a configuration error, and
/// its last iterate is written.
#[test]
fn a_time_limit_ends_with_exit_one_and_the_last_iterate() {
    let dir = common::scratch_dir("optimize", "time-limit");
    let out = dir.display().to_string();
    let output = soar(&[
        "optimize",
        SACHS,
        "--out",
        &out,
        "--quiet",
        "--time-limit",
        "1e-6",
    ]);
    assert_eq!(output.status.code(), Some(1), "{}", text(&output));
    assert!(text(&output).contains("time limit"), "{}", text(&output));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("optimal.json")).unwrap()).unwrap();
    assert_eq!(json["converged"], false);
}

#[test]
fn bad_objective_and_turn_are_input_errors() {
    // Both are parsed by clap: its usage code 2.
    let output = soar(&["optimize", SACHS, "--objective", "fastest"]);
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
    assert!(
        text(&output).contains("progress:DIRECTION"),
        "{}",
        text(&output)
    );
    let output = soar(&["optimize", SACHS, "--turn", "sideways"]);
    assert_eq!(output.status.code(), Some(2), "{}", text(&output));
}

#[test]
fn a_misspelt_override_is_an_input_error() {
    let output = soar(&["optimize", SACHS, "--set", "optimize.objective=Fastest"]);
    assert_eq!(output.status.code(), Some(3), "{}", text(&output));
    assert!(!text(&output).contains("panicked"));
}
