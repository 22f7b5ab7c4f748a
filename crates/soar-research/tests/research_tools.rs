//! The research tools through the library: sweeps against the single runs they stand for, shards
//! merged against the unsharded sweep, resume, and the minimum-wind bisection against a fine sweep.

use std::path::{Path, PathBuf};

use soar_research::min_wind::{MinWindOptions, min_wind, sustains};
use soar_research::sweep::{ParamRange, Shard, SweepOptions, SweepPlan, case_row, merge, sweep};
use soar_scenario::overrides::Override;
use soar_scenario::{RunOptions, load_scenario};

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("soar-research-tools-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const LOG_SHEAR: &str = "thesis-albatross-uav-log-shear.ron";
/// Short runs keep the tests to a few seconds in the dev profile: the 14-s powered start and two
/// or three cycles of ~14 s.
const SHORT_S: f64 = 45.0;

fn plan() -> SweepPlan {
    SweepPlan::new(vec![
        "wind.reference.speed_mps=8..12:4"
            .parse::<ParamRange>()
            .unwrap(),
        "initial.airspeed_mps=18..22:2".parse().unwrap(),
    ])
    .unwrap()
}

fn options(shard: Shard) -> SweepOptions {
    SweepOptions {
        jobs: Some(2),
        shard,
        duration_s: Some(SHORT_S),
    }
}

fn no_progress(_: usize, _: usize) {}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn a_sweeps_rows_equal_the_single_runs_they_stand_for() {
    let dir = scratch("rows");
    let plan = plan();
    let report = sweep(
        &scenario_path(LOG_SHEAR),
        &plan,
        &options(Shard::default()),
        &dir,
        &no_progress,
    )
    .unwrap();
    assert_eq!((report.case_count, report.ran, report.failed), (6, 6, 0));
    let csv = read(&report.results);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], plan.header());
    assert_eq!(lines.len(), 7);
    for (k, line) in lines[1..].iter().enumerate() {
        let values = plan.case_values(k);
        let overrides: Vec<Override> = [
            format!("wind.reference.speed_mps={}", values[0]),
            format!("initial.airspeed_mps={}", values[1]),
        ]
        .iter()
        .map(|o| o.parse().unwrap())
        .collect();
        let loaded = load_scenario(&scenario_path(LOG_SHEAR), &overrides).unwrap();
        let single = soar_scenario::run(
            &loaded,
            &RunOptions {
                duration_s: Some(SHORT_S),
            },
        )
        .unwrap();
        assert_eq!(*line, case_row(&plan, k, &Ok(single.summary)), "case {k}");
    }
    // Rows differ between cases: the parameters reached the runs.
    assert_ne!(
        lines[1].split_once(',').unwrap().1,
        lines[4].split_once(',').unwrap().1
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn shards_merged_equal_the_unsharded_sweep_and_an_interrupted_sweep_resumes() {
    let whole = scratch("whole");
    let plan = plan();
    let path = scenario_path(LOG_SHEAR);
    let unsharded = sweep(
        &path,
        &plan,
        &options(Shard::default()),
        &whole,
        &no_progress,
    )
    .unwrap();

    let shard_dirs: Vec<PathBuf> = (0..3).map(|i| scratch(&format!("shard{i}"))).collect();
    for (i, dir) in shard_dirs.iter().enumerate() {
        let report = sweep(
            &path,
            &plan,
            &options(Shard::new(i, 3).unwrap()),
            dir,
            &no_progress,
        )
        .unwrap();
        assert_eq!(report.owned, 2);
    }
    let merged_dir = scratch("merged");
    // Two shards only: the merge says what is missing.
    let partial = merge(&shard_dirs[..2], &merged_dir).unwrap();
    assert_eq!(partial.missing, vec![2, 5]);
    let merged = merge(&shard_dirs, &merged_dir).unwrap();
    assert!(merged.missing.is_empty());
    assert_eq!(read(&merged.results), read(&unsharded.results));

    // Interrupt: case 3's file never written, case 1's marked so a rerun would show.
    let cases = whole.join("cases");
    std::fs::remove_file(cases.join("00000003.csv")).unwrap();
    let case1 = cases.join("00000001.csv");
    let marked = format!("{}MARK\n", read(&case1).trim_end());
    std::fs::write(&case1, &marked).unwrap();
    let resumed = sweep(
        &path,
        &plan,
        &options(Shard::default()),
        &whole,
        &no_progress,
    )
    .unwrap();
    assert_eq!((resumed.ran, resumed.resumed), (1, 5));
    assert_eq!(read(&case1), marked, "a finished case was run again");
    let rerun = read(&resumed.results);
    let original = read(&unsharded.results);
    let line = |text: &str, k: usize| text.lines().nth(k + 1).unwrap().to_owned();
    assert_eq!(line(&rerun, 3), line(&original, 3));

    // A different sweep in the same folder is refused.
    let other = SweepPlan::new(vec!["wind.reference.speed_mps=8..9:1".parse().unwrap()]).unwrap();
    assert!(
        sweep(
            &path,
            &other,
            &options(Shard::default()),
            &whole,
            &no_progress
        )
        .is_err()
    );
    assert!(merge(&[whole.clone(), scratch("empty")], &merged_dir).is_err());

    for dir in shard_dirs.iter().chain([&whole, &merged_dir]) {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn a_case_that_does_not_build_records_its_error_in_its_row() {
    let dir = scratch("errors");
    // A negative airspeed fails validation; the sweep goes on and says so in the row.
    let plan = SweepPlan::new(vec!["initial.airspeed_mps=-1..-1:1".parse().unwrap()]).unwrap();
    let report = sweep(
        &scenario_path(LOG_SHEAR),
        &plan,
        &options(Shard::default()),
        &dir,
        &no_progress,
    )
    .unwrap();
    assert_eq!(report.failed, 1);
    let csv = read(&report.results);
    let row = csv.lines().nth(1).unwrap();
    assert!(row.starts_with("0,-1,error,"), "{row}");
    assert!(row.contains("initial.airspeed_mps"), "{row}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The bisection's bracket against a fine sweep of the same criterion: every value of the sweep
/// below the bracket fails and every value above it sustains (the threshold is where the fine sweep
/// changes), to the sweep's resolution.
#[test]
fn min_wind_brackets_the_threshold_a_fine_sweep_finds() {
    let path = scenario_path(LOG_SHEAR);
    let cycles = 2;
    let duration_s = 90.0;
    let options = MinWindOptions {
        param: "wind.reference.speed_mps".to_owned(),
        lo: 2.0,
        hi: 26.0,
        cycles,
        tol: 0.5,
        margin_fraction: soar_research::min_wind::DEFAULT_MARGIN_FRACTION,
        duration_s: Some(duration_s),
        overrides: Vec::new(),
        scan_points: 2,
    };
    let result = min_wind(&path, &options, &mut |_| {}).unwrap();
    let [lo, hi] = result.bracket.unwrap();
    assert!(hi - lo <= 0.5 && lo < hi, "{lo}..{hi}");
    assert_eq!(result.threshold, Some(hi));
    // log2(24 / 0.5) rounds up to 6 halvings, plus the two ends.
    assert_eq!(result.evaluations.len(), 8);
    // The lowest point flown, per evaluation: the run's own cycles' lowest CG, and a wingtip
    // below it by at most half the span (11.5 ft, the thesis' Table 3.6) whenever there is a
    // cycle.
    let half_span_m = 0.5 * 3.5052;
    for e in &result.evaluations {
        match (e.cycles, e.cycle_altitude_min_m, e.cycle_wingtip_min_m) {
            (0, None, None) => {}
            (n, Some(cg), Some(tip)) if n > 0 => {
                assert!(tip <= cg && cg - tip <= half_span_m + 1e-9, "{e:?}")
            }
            _ => panic!("lowest point and cycles disagree: {e:?}"),
        }
    }

    let sustains_at = |wind: f64| {
        let set: Override = format!("wind.reference.speed_mps={wind:.6}")
            .parse()
            .unwrap();
        let loaded = load_scenario(&path, &[set]).unwrap();
        let summary = soar_scenario::run(
            &loaded,
            &RunOptions {
                duration_s: Some(duration_s),
            },
        )
        .unwrap()
        .summary;
        sustains(&summary, cycles, options.margin_fraction).is_ok()
    };
    assert!(sustains_at(hi) && !sustains_at(lo));
    for step in 1..=3 {
        let d = 0.5 * f64::from(step);
        assert!(!sustains_at(lo - d), "fails below the bracket: {}", lo - d);
        assert!(
            sustains_at(hi + d),
            "sustains above the bracket: {}",
            hi + d
        );
    }
}

/// A bracket whose HI does not sustain is refused, but the result keeps every evaluation of the
/// scan (min-wind.json is written from it), and `--set` overrides reach every run.
#[test]
fn a_refused_bracket_keeps_every_evaluation_and_the_overrides_apply() {
    let path = scenario_path(LOG_SHEAR);
    let options = MinWindOptions {
        param: "wind.reference.speed_mps".to_owned(),
        lo: 1.0,
        hi: 3.0,
        cycles: 2,
        tol: 0.5,
        margin_fraction: soar_research::min_wind::DEFAULT_MARGIN_FRACTION,
        duration_s: None,
        // 20 s cannot hold two cycles after the 14-s powered start: nothing sustains.
        overrides: vec!["duration_s=20.0".parse().unwrap()],
        scan_points: 3,
    };
    let result = min_wind(&path, &options, &mut |_| {}).unwrap();
    assert_eq!(result.evaluations.len(), 3);
    assert!(result.evaluations.iter().all(|e| !e.sustained));
    assert!(result.threshold.is_none() && result.bracket.is_none());
    let refused = result.refused.unwrap();
    assert!(refused.contains("HI = 3"), "{refused}");
    assert_eq!(result.overrides, vec!["duration_s=20.0".to_owned()]);
    let values: Vec<f64> = result.evaluations.iter().map(|e| e.value).collect();
    assert_eq!(values, vec![1.0, 2.0, 3.0]);
}

/// The profile against the MIL-F-8785C formula the scenario names: W(h) = W_ref·ln(h/z0)/ln(h_ref/z0)
/// with z0 = 0.15 ft (Category C), dW/dh = W_ref/(h·ln(h_ref/z0)), from the east; and the ISA
/// sea-level density 1.225 kg/m³.
#[test]
fn the_profile_matches_the_wind_model_and_the_feasibility_test_its_formula() {
    let loaded = load_scenario(&scenario_path(LOG_SHEAR), &[]).unwrap();
    let heights = soar_research::profile::parse_altitudes("2..80:2").unwrap();
    assert_eq!(heights.len(), 40);
    let rows = soar_research::profile::profile(&loaded, &heights);
    let z0 = 0.15 * 0.3048;
    let (w_ref, h_ref) = (9.144, 76.2);
    for r in &rows {
        let expected = w_ref * (r.altitude_m / z0).ln() / (h_ref / z0).ln();
        let gradient = w_ref / (r.altitude_m * (h_ref / z0).ln());
        assert!(
            (r.wind_speed_mps - expected).abs() < 1e-9 * expected,
            "{r:?}"
        );
        assert!(
            (r.gradient_per_s - gradient).abs() < 1e-9 * gradient,
            "{r:?}"
        );
        assert!((r.shear_per_s - gradient).abs() < 1e-9 * gradient);
        assert!((r.wind_from_deg - 90.0).abs() < 1e-9);
        // Blowing toward the west.
        assert!(r.wind_ned_mps[1] < 0.0 && r.wind_ned_mps[0].abs() < 1e-9);
    }
    let at_ref = soar_research::profile::sample(&loaded, h_ref);
    assert!((at_ref.wind_speed_mps - w_ref).abs() < 1e-9);
    let sea_level = soar_research::profile::sample(&loaded, 1e-3);
    assert!((sea_level.density_kg_m3 - 1.225).abs() < 1e-3);

    let options = soar_research::feasibility::FeasibilityOptions {
        airspeed_mps: Some(20.0),
        climb_deg: 30.0,
    };
    let tests = soar_research::feasibility::feasibility(&loaded, &heights, &options).unwrap();
    let e_max = loaded.airframe.drag_polar().unwrap().max_lift_to_drag();
    for (t, r) in tests.iter().zip(&rows) {
        let f = r.gradient_per_s * (20.0 / 9.80665) * e_max * 0.5;
        assert!((t.feasibility - f).abs() < 1e-9 * f);
        assert_eq!(t.feasible, f > 1.0);
        // F = 1 exactly at the required gradient.
        let at_required = t.gradient_required_per_s * (20.0 / 9.80665) * e_max * 0.5;
        assert!((at_required - 1.0).abs() < 1e-12);
    }
    // The gradient falls as 1/h: feasible low, not high, with one crossing.
    assert!(tests[0].feasible && !tests[39].feasible);
    let crossings = tests
        .windows(2)
        .filter(|w| w[0].feasible != w[1].feasible)
        .count();
    assert_eq!(crossings, 1);
}

/// The talk's tilted circle in still air with drag off: total energy m·g·h + ½·m·V² is an
/// invariant of the point-mass equations; RK4 at 0.01 s keeps it to 1e-9 of itself, while the
/// bird trades ~10 m of height for ~5 m/s of airspeed each circle.
#[test]
fn the_tilted_circle_keeps_its_total_energy() {
    let loaded = load_scenario(&scenario_path("barnes-tilted-circle.ron"), &[]).unwrap();
    let result = soar_scenario::run(&loaded, &RunOptions::default()).unwrap();
    assert!(result.summary.end_reason.is_completed());
    assert_eq!(result.summary.cycles.len(), 4);
    let e0 = result.trajectory[0].energy_air_j;
    let (mut h_lo, mut h_hi, mut v_lo, mut v_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for s in &result.trajectory {
        assert!(
            (s.energy_air_j - e0).abs() < 1e-9 * e0,
            "{} vs {e0} at {} s",
            s.energy_air_j,
            s.t_s
        );
        // Still air: inertial and air-relative energy agree.
        assert!((s.energy_inertial_j - s.energy_air_j).abs() < 1e-9 * e0);
        h_lo = h_lo.min(s.altitude_m);
        h_hi = h_hi.max(s.altitude_m);
        v_lo = v_lo.min(s.airspeed_mps);
        v_hi = v_hi.max(s.airspeed_mps);
    }
    assert!(
        h_hi - h_lo > 8.0 && v_hi - v_lo > 4.0,
        "{h_lo}..{h_hi} m, {v_lo}..{v_hi} m/s"
    );
    // Energy exchange: ½·(V_hi² − V_lo²) = g·(h_hi − h_lo).
    let exchange = 0.5 * (v_hi * v_hi - v_lo * v_lo) / (9.80665 * (h_hi - h_lo));
    assert!((exchange - 1.0).abs() < 0.01, "{exchange}");
}

/// Issue 32: case files are checked, not trusted. A resumed sweep runs again a case whose file
/// is renumbered, carries another value of a parameter or a cell too many; a merge refuses such a
/// file naming it, and two inputs that disagree on one case are refused naming both files.
#[test]
fn tampered_case_files_are_rerun_on_resume_and_refused_by_merge() {
    let path = scenario_path(LOG_SHEAR);
    let plan = SweepPlan::new(vec!["wind.reference.speed_mps=8..12:1".parse().unwrap()]).unwrap();
    let options = SweepOptions {
        jobs: Some(1),
        shard: Shard::default(),
        duration_s: Some(1.0),
    };
    let dir = scratch("tampered");
    let first = sweep(&path, &plan, &options, &dir, &no_progress).unwrap();
    assert_eq!(first.ran, 5);
    let original = read(&first.results);
    let case = |k: usize| dir.join("cases").join(format!("{k:08}.csv"));
    let tamper = |k: usize, from: &str, to: &str| {
        let text = read(&case(k));
        let (header, row) = text.split_once('\n').unwrap();
        let changed = row.replacen(from, to, 1);
        assert_ne!(changed, row);
        std::fs::write(case(k), format!("{header}\n{changed}")).unwrap();
    };
    tamper(1, "1,9,", "2,9,"); // renumbered
    tamper(2, "2,10,", "2,10.5,"); // another parameter value
    tamper(3, "\n", ",extra\n"); // a cell too many
    let merged_dir = scratch("tampered-merged");
    let error = merge(std::slice::from_ref(&dir), &merged_dir)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("00000001.csv") && error.contains("numbered `2`, not case 1"),
        "{error}"
    );
    let resumed = sweep(&path, &plan, &options, &dir, &no_progress).unwrap();
    assert_eq!((resumed.ran, resumed.resumed), (3, 2));
    assert_eq!(read(&resumed.results), original);

    // The same case, two different rows, in two inputs.
    let other = scratch("tampered-other");
    let copy = sweep(&path, &plan, &options, &other, &no_progress).unwrap();
    assert_eq!(copy.ran, 5);
    let other_case = other.join("cases").join("00000004.csv");
    let text = read(&other_case);
    let (head, tail) = text.rsplit_once(",none\n").unwrap();
    std::fs::write(&other_case, format!("{head},changed\n{tail}")).unwrap();
    let error = merge(&[dir.clone(), other.clone()], &merged_dir)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains(&other_case.display().to_string())
            && error.contains(&case(4).display().to_string())
            && error.contains("case 4 differs"),
        "{error}"
    );
    for d in [&dir, &merged_dir, &other] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Issue 32: `--jobs` is capped by the cores, and the options of min-wind that would make it run
/// without end or accept anything are refused naming the option, before any run.
#[test]
fn counts_and_meaningless_options_are_refused_by_name() {
    let path = scenario_path(LOG_SHEAR);
    let options = SweepOptions {
        jobs: Some(10_000),
        shard: Shard::default(),
        duration_s: Some(1.0),
    };
    let dir = scratch("jobs");
    let error = sweep(&path, &plan(), &options, &dir, &no_progress)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("--jobs") && error.contains("found 10000"),
        "{error}"
    );
    assert!(
        !dir.join("sweep.json").exists(),
        "checked before any output"
    );
    for duration in [-1.0, 0.0, f64::NAN, f64::INFINITY] {
        let options = SweepOptions {
            jobs: Some(1),
            shard: Shard::default(),
            duration_s: Some(duration),
        };
        let error = sweep(&path, &plan(), &options, &dir, &no_progress)
            .unwrap_err()
            .to_string();
        assert!(error.starts_with("--duration: "), "{error}");
    }
    assert!(!dir.join("sweep.json").exists());
    let _ = std::fs::remove_dir_all(&dir);

    let base = MinWindOptions {
        param: "wind.reference.speed_mps".to_owned(),
        lo: 4.0,
        hi: 12.0,
        cycles: 2,
        tol: 0.5,
        margin_fraction: soar_research::min_wind::DEFAULT_MARGIN_FRACTION,
        duration_s: Some(1.0),
        overrides: Vec::new(),
        scan_points: 3,
    };
    for (options, option, expected) in [
        (
            MinWindOptions {
                tol: 1e-17,
                ..base.clone()
            },
            "--tol",
            "spacing of floating-point numbers",
        ),
        (
            MinWindOptions {
                scan_points: 100_000,
                ..base.clone()
            },
            "--scan",
            "to 1000 points, found 100000",
        ),
        (
            MinWindOptions {
                margin_fraction: 1e9,
                ..base.clone()
            },
            "--margin",
            "found 1000000000",
        ),
        (
            MinWindOptions {
                duration_s: Some(-5.0),
                ..base.clone()
            },
            "--duration",
            "found -5",
        ),
        (
            MinWindOptions {
                lo: -1e308,
                hi: 1e308,
                ..base.clone()
            },
            "--range",
            "finite width",
        ),
    ] {
        let error = min_wind(&path, &options, &mut |_| panic!("nothing flies"))
            .unwrap_err()
            .to_string();
        assert!(
            error.contains(&format!("field `{option}`")) && error.contains(expected),
            "{error}"
        );
    }
}

/// Issue 32: runs that complete their whole duration with fewer cycles than asked are refused for
/// the duration, named as the user gave it, not with "raise HI".
#[test]
fn a_duration_too_short_for_the_cycles_is_named_as_such() {
    let path = scenario_path(LOG_SHEAR);
    let options = MinWindOptions {
        param: "wind.reference.speed_mps".to_owned(),
        lo: 10.0,
        hi: 12.0,
        cycles: 3,
        tol: 0.5,
        margin_fraction: soar_research::min_wind::DEFAULT_MARGIN_FRACTION,
        duration_s: Some(16.0),
        overrides: Vec::new(),
        scan_points: 2,
    };
    let result = min_wind(&path, &options, &mut |_| {}).unwrap();
    let top = result.evaluations.last().unwrap();
    assert_eq!(top.end_reason, "completed", "{top:?}");
    let refused = result.refused.unwrap();
    assert!(
        refused.starts_with("--duration 16 s: too short for 3 cycles")
            && refused.contains("raise --duration")
            && !refused.contains("raise HI"),
        "{refused}"
    );
}
