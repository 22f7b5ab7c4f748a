//! Section 7: how fast soar runs on the machine that made the report. Machine-dependent: the
//! drift check never compares these rows.
//!
//! - the criterion medians found under `target/criterion/**/new/estimates.json` (from the last
//!   `cargo xtask bench` or `cargo bench`), with their age;
//! - each scenario's real-time factor (simulated seconds per wall-clock second of the runner's
//!   loop, from its summary);
//! - soar beside JSBSim, same machine, same run: the real-time factors `cargo xtask bench
//!   --jsbsim` wrote to `target/jsbsim-bench/results.json`, with that run's machine line;
//! - criterion benches beside the same benches of an earlier revision, alternating: the time
//!   ratios `cargo xtask bench --against REV` wrote to `target/bench-against/results.json` (a
//!   speed-up that the machine's drift between two separate runs cannot fake);
//! - `soar optimize` on every shipped scenario × objective × turn (`cargo xtask optimize-matrix`)
//!   and beside yapss on Zhao's loop (`cargo xtask bench --yapss`), from their results.json
//!   under `target/` ([`optimize_rows`]);
//! - how the cost grows with the simulated duration (the thesis' log-shear run at three
//!   durations) and with parallel sweep cases (`soar_research::sweep` with 1 and 2 jobs, beside two
//!   independent one-job sweeps of half the cases each: the machine's own ceiling).

use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime};

use soar_research::sweep::{ParamRange, SweepOptions, SweepPlan, sweep};

use crate::report::{Digits, Figure, Row, Section, Series};

mod optimize_rows;
use crate::{ValidationError, load, run};

const LOG_SHEAR: &str = "scenarios/thesis-albatross-uav-log-shear.ron";

/// The CPU model (from `/proc/cpuinfo`; "unknown CPU" elsewhere) and the logical cores
/// available to the process: the machine line of every timing (the report's section 7 and
/// `cargo xtask bench --jsbsim`).
pub fn cpu_and_cores() -> (String, usize) {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = cpuinfo
        .lines()
        .find_map(|l| {
            l.strip_prefix("model name")
                .and_then(|rest| rest.split_once(':'))
                .map(|(_, m)| m.trim().to_owned())
        })
        .unwrap_or_else(|| "unknown CPU".to_owned());
    (
        model,
        std::thread::available_parallelism().map_or(0, usize::from),
    )
}

/// The one-minute load average (`/proc/loadavg`): the machine may be shared with other builds.
pub fn load_average() -> Option<String> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_owned))
}

/// The machine: CPU model and logical cores.
fn machine() -> String {
    let (model, cores) = cpu_and_cores();
    let profile = if cfg!(debug_assertions) {
        "dev profile (opt-level 1)"
    } else {
        "release profile"
    };
    let load =
        load_average().map_or_else(String::new, |l| format!(", load average {l} at the start"));
    format!(
        "{model}, {cores} logical cores available to the process, {} {}; {profile}{load}",
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

/// One criterion benchmark's median.
struct Bench {
    name: String,
    median_ns: f64,
    measured: SystemTime,
}

fn find_estimates(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n == "new") {
                let estimates = path.join("estimates.json");
                if estimates.is_file() {
                    out.push(estimates);
                }
            } else if path.file_name().is_none_or(|n| n != "report") {
                find_estimates(&path, out);
            }
        }
    }
}

fn criterion_medians(root: &Path) -> Vec<Bench> {
    let mut files = Vec::new();
    find_estimates(&root.join("target/criterion"), &mut files);
    let mut benches: Vec<Bench> = files
        .iter()
        .filter_map(|estimates| {
            let text = std::fs::read_to_string(estimates).ok()?;
            let json: serde_json::Value = serde_json::from_str(&text).ok()?;
            let median_ns = json["median"]["point_estimate"].as_f64()?;
            let dir = estimates.parent()?;
            let name = std::fs::read_to_string(dir.join("benchmark.json"))
                .ok()
                .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
                .and_then(|b| b["full_id"].as_str().map(str::to_owned))
                .unwrap_or_else(|| {
                    dir.parent()
                        .and_then(|p| p.strip_prefix(root.join("target/criterion")).ok())
                        .map_or_else(String::new, |p| p.display().to_string())
                });
            let measured = std::fs::metadata(estimates)
                .and_then(|m| m.modified())
                .ok()?;
            Some(Bench {
                name,
                median_ns,
                measured,
            })
        })
        .collect();
    benches.sort_by(|a, b| a.name.cmp(&b.name));
    benches
}

fn format_duration_ns(ns: f64) -> (f64, &'static str) {
    if ns < 1e3 {
        (ns, "ns")
    } else if ns < 1e6 {
        (ns / 1e3, "µs")
    } else if ns < 1e9 {
        (ns / 1e6, "ms")
    } else {
        (ns / 1e9, "s")
    }
}

fn scenario_files(root: &Path) -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(root.join("scenarios"))
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "ron"))
        .map(|e| format!("scenarios/{}", e.file_name().to_string_lossy()))
        .collect();
    files.sort();
    files
}

/// The section.
///
/// # Errors
/// A scenario that does not load or run, or a sweep output that cannot be written.
pub fn section(root: &Path, scratch_dir: &Path) -> Result<Section, ValidationError> {
    let mut rows = criterion_rows(root);
    rows.extend(against_rows(root));
    rows.extend(jsbsim_rows(root));
    rows.extend(optimize_rows::yapss_rows(root));
    rows.extend(optimize_rows::matrix_rows(root));
    rows.extend(python_env_rows(root));
    rows.extend(scenario_rows(root)?);
    let (duration_rows, duration_figure) = duration_rows(root)?;
    rows.extend(duration_rows);
    let (sweep_rows, sweep_figure) = sweep_rows(root, scratch_dir)?;
    rows.extend(sweep_rows);
    let figures = vec![duration_figure, sweep_figure];
    Ok(Section {
        number: 7,
        title: "Performance".into(),
        intro: format!(
            "Machine: **{}**. Timings depend on the machine and its load, so the drift check \
             leaves this section out. Real-time factors are the runner's (simulated time over \
             the wall time of its loop, from each run's summary, excluding loading and writing); \
             criterion medians come from `target/criterion` (refresh with `cargo xtask bench`).",
            machine()
        ),
        rows,
        notes: Vec::new(),
        figures,
    })
}

/// The criterion medians under `target/criterion`, or a row saying they were not run.
fn criterion_rows(root: &Path) -> Vec<Row> {
    let mut rows = Vec::new();
    let now = SystemTime::now();
    let benches = criterion_medians(root);
    if benches.is_empty() {
        rows.push(Row::not_run(
            "performance.criterion",
            "criterion benchmarks",
            "—",
            "no target/criterion/**/new/estimates.json: run `cargo xtask bench` first",
        ));
    }
    for b in &benches {
        let (value, unit) = format_duration_ns(b.median_ns);
        let age_h = now
            .duration_since(b.measured)
            .map_or(0.0, |d| d.as_secs_f64() / 3600.0);
        rows.push(
            Row::measured(
                format!("performance.criterion.{}", b.name),
                format!("criterion median: {}", b.name),
                unit,
                value,
                Digits::Fixed(3),
                format!("measured {age_h:.1} h before this report"),
            )
            .machine_dependent(),
        );
    }
    rows
}

/// Hours since a results file's `measured_unix_s`.
fn age_h(results: &serde_json::Value) -> f64 {
    results["measured_unix_s"].as_f64().map_or(0.0, |measured| {
        let now = SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        (now - measured) / 3600.0
    })
}

/// The criterion benches beside another revision's, from the last `cargo xtask bench --against
/// REV` (`target/bench-against/results.json`): one row per benchmark, its time here over its
/// time there (the median of the alternating rounds' ratios), or a row saying it was not run.
fn against_rows(root: &Path) -> Vec<Row> {
    let key = "performance.against";
    let path = root.join("target/bench-against/results.json");
    let results: Option<serde_json::Value> = std::fs::read_to_string(&path)
        .ok()
        .and_then(|text| serde_json::from_str(&text).ok());
    let benchmarks = results
        .as_ref()
        .and_then(|r| r["benchmarks"].as_array())
        .filter(|b| !b.is_empty());
    let (Some(r), Some(benchmarks)) = (&results, benchmarks) else {
        return vec![Row::not_run(
            key,
            "criterion time against an earlier revision",
            "—",
            "no target/bench-against/results.json: run `cargo xtask bench --against REV`",
        )];
    };
    let commit = r
        .pointer("/against/commit")
        .and_then(serde_json::Value::as_str)
        .unwrap_or("?");
    // By characters, not bytes: the file is read as it is found, and a hand-edited commit field
    // must not split a character.
    let short: String = commit.chars().take(7).collect();
    let rounds = r["rounds"].as_f64().unwrap_or(0.0);
    let machine = r["machine"].as_str().unwrap_or("unknown machine");
    let age = age_h(r);
    benchmarks
        .iter()
        .filter_map(|b| {
            let name = b["name"].as_str()?;
            let ratio = b["ratio_median"].as_f64()?;
            let ns = |field: &str| {
                b[field]
                    .as_f64()
                    .map_or("?".to_owned(), |v| format!("{v:.1} ns"))
            };
            let range = match (b.pointer("/ratio_range/0"), b.pointer("/ratio_range/1")) {
                (Some(lo), Some(hi)) => format!(
                    "{:.3}–{:.3}",
                    lo.as_f64().unwrap_or(f64::NAN),
                    hi.as_f64().unwrap_or(f64::NAN)
                ),
                _ => "?".to_owned(),
            };
            Some(
                Row::measured(
                    format!("{key}.{name}"),
                    format!("criterion time here / at {short}: {name}"),
                    "×",
                    ratio,
                    Digits::Fixed(3),
                    format!(
                        "median of {rounds:.0} alternating rounds' ratios (range {range}); \
                         medians {} here, {} at {commit}; {machine}; measured {age:.1} h before \
                         this report",
                        ns("current_median_ns"),
                        ns("other_median_ns"),
                    ),
                )
                .machine_dependent(),
            )
        })
        .collect()
}

/// The Gymnasium environments' speed from Python (issue 18), as `bench_env.py --json` wrote it.
fn python_env_rows(root: &Path) -> Vec<Row> {
    let command = "python examples/python/bench_env.py --json target/python-bench/results.json";
    let path = root.join("target/python-bench/results.json");
    let results: Option<serde_json::Value> = std::fs::read_to_string(&path)
        .ok()
        .and_then(|text| serde_json::from_str(&text).ok());
    let number = |pointer: &str| {
        results
            .as_ref()
            .and_then(|r| r.pointer(pointer))
            .and_then(serde_json::Value::as_f64)
    };
    let (Some(single), Some(vector), Some(envs)) = (
        number("/single_steps_per_s"),
        number("/vector_steps_per_s"),
        number("/envs"),
    ) else {
        return vec![Row::not_run(
            "performance.python_env",
            "point-mass Gymnasium environment from Python, env-steps/s",
            "—",
            format!("no target/python-bench/results.json: run `{command}`"),
        )];
    };
    let load = number("/load_average").unwrap_or(f64::NAN);
    let note =
        format!("`{command}`; 0.1-s control step, numpy transfer included; load average {load:.2}");
    let row = |key: &str, quantity: String, value: f64, target: f64| {
        Row::claim(
            key,
            quantity,
            format!("at least {target:.0} steps/s (issue 18)"),
            format!("{value:.0} steps/s"),
            Some(value),
            value >= target,
            note.clone(),
        )
        .machine_dependent()
    };
    vec![
        row(
            "performance.python_env.single",
            "single point-mass env from Python (gymnasium.make, wrappers included)".to_owned(),
            single,
            20_000.0,
        ),
        row(
            "performance.python_env.vector",
            format!("vector env stepped in Rust, {envs:.0} aircraft per call"),
            vector,
            200_000.0,
        ),
    ]
}

/// soar beside JSBSim from the last `cargo xtask bench --jsbsim` (`target/jsbsim-bench/
/// results.json`), or a row saying it was not run.
fn jsbsim_rows(root: &Path) -> Vec<Row> {
    let key = "performance.jsbsim";
    let quantity = "soar / JSBSim real-time factor, same machine, same run";
    let path = root.join("target/jsbsim-bench/results.json");
    let results: Option<serde_json::Value> = std::fs::read_to_string(&path)
        .ok()
        .and_then(|text| serde_json::from_str(&text).ok());
    let Some(r) = results else {
        return vec![Row::not_run(
            key,
            quantity,
            "—",
            "no target/jsbsim-bench/results.json: run `cargo xtask bench --jsbsim` first",
        )];
    };
    let number = |pointer: &str| r.pointer(pointer).and_then(serde_json::Value::as_f64);
    let (Some(ratio_process), Some(ratio_loop)) = (number("/ratio_process"), number("/ratio_loop"))
    else {
        return vec![Row::not_run(
            key,
            quantity,
            "—",
            "target/jsbsim-bench/results.json has no ratio: rerun `cargo xtask bench --jsbsim`",
        )];
    };
    let age_h = age_h(&r);
    let factor = |pointer: &str| number(pointer).map_or("?".to_owned(), |f| format!("{f:.0}×"));
    let machine = r["machine"].as_str().unwrap_or("unknown machine");
    let version = r
        .pointer("/jsbsim/version")
        .and_then(serde_json::Value::as_str)
        .unwrap_or("?");
    let runs = number("/runs").unwrap_or(0.0);
    // The spread of the ratio over the alternating pairs, when the bench recorded it.
    let pairs = |range: &str| match (number(&format!("{range}/0")), number(&format!("{range}/1"))) {
        (Some(lo), Some(hi)) => format!("; pair by pair {lo:.1}–{hi:.1}×"),
        _ => String::new(),
    };
    let note = |what: &str, soar: &str, jsbsim: &str, range: &str| {
        format!(
            "{what}, median of {runs:.0} alternating runs each: soar {} (thesis log-shear \
             scenario, outputs written) against JSBSim {version} {} (c172x under its autopilot \
             at 120 Hz, output off){}; {machine}; measured {age_h:.1} h before this report",
            factor(soar),
            factor(jsbsim),
            pairs(range)
        )
    };
    vec![
        Row::measured(
            format!("{key}.ratio_process"),
            format!("{quantity} (whole process)"),
            "×",
            ratio_process,
            Digits::Fixed(1),
            note(
                "whole process",
                "/soar/realtime_factor_process",
                "/jsbsim/realtime_factor_process",
                "/pair_ratio_range_process",
            ),
        )
        .machine_dependent(),
        Row::measured(
            format!("{key}.ratio_loop"),
            format!("{quantity} (loop only)"),
            "×",
            ratio_loop,
            Digits::Fixed(1),
            note(
                "loop only",
                "/soar/realtime_factor_loop",
                "/jsbsim/realtime_factor_loop",
                "/pair_ratio_range_loop",
            ),
        )
        .machine_dependent(),
    ]
}

/// Every shipped scenario once, at its own duration: its real-time factor.
fn scenario_rows(root: &Path) -> Result<Vec<Row>, ValidationError> {
    let mut rows = Vec::new();
    // Every scenario once, at its own duration.
    for file in scenario_files(root) {
        let loaded = load(root, &file, &[])?;
        let s = run(&loaded, None)?.summary;
        rows.push(
            Row::measured(
                format!("performance.realtime_factor.{}", s.scenario),
                format!(
                    "real-time factor: {} ({:.0} s simulated, {} steps, {})",
                    s.scenario,
                    s.sim_time_s,
                    s.steps,
                    s.end_reason.name()
                ),
                "×",
                s.realtime_factor,
                Digits::Fixed(0),
                format!(
                    "{:.1} ms wall, {:.2} µs per step",
                    1e3 * s.wall_time_s,
                    1e6 * s.wall_time_s / s.steps.max(1) as f64
                ),
            )
            .machine_dependent(),
        );
    }
    Ok(rows)
}

/// Cost against duration, with its figure.
fn duration_rows(root: &Path) -> Result<(Vec<Row>, Figure), ValidationError> {
    let mut rows = Vec::new();
    // Cost against duration: the sustained log-shear run at a third, two thirds and all of it.
    let loaded = load(root, LOG_SHEAR, &[])?;
    let (mut durations, mut walls) = (Vec::new(), Vec::new());
    for duration_s in [110.0, 220.0, 330.0] {
        // Best of three: the shortest wall time is the least disturbed by other processes.
        let mut best = f64::INFINITY;
        let mut rtf = 0.0;
        for _ in 0..3 {
            let s = run(&loaded, Some(duration_s))?.summary;
            if s.wall_time_s < best {
                best = s.wall_time_s;
                rtf = s.realtime_factor;
            }
        }
        durations.push(duration_s);
        walls.push(1e3 * best);
        rows.push(
            Row::measured(
                format!("performance.duration.{duration_s:.0}s"),
                format!("thesis log shear, {duration_s:.0} s simulated: wall time (best of 3)"),
                "ms",
                1e3 * best,
                Digits::Fixed(2),
                format!("real-time factor {rtf:.0}×"),
            )
            .machine_dependent(),
        );
    }
    let per_second: Vec<f64> = walls.iter().zip(&durations).map(|(w, d)| w / d).collect();
    rows.push(
        Row::measured(
            "performance.duration.linearity",
            "cost per simulated second, 330 s run / 110 s run",
            "",
            per_second[2] / per_second[0],
            Digits::Fixed(3),
            "1 = cost linear in duration",
        )
        .machine_dependent(),
    );
    let figure = Figure {
        file_stem: "performance-duration".into(),
        title: "Cost against simulated duration (thesis log shear)".into(),
        x_label: "simulated duration, s".into(),
        y_label: "wall time, ms".into(),
        series: vec![
            Series::points("runner loop, best of 3", durations.clone(), walls.clone()),
            Series::line(
                "linear through the origin",
                vec![0.0, 330.0],
                vec![0.0, walls[2]],
            ),
        ],
        caption: format!(
            "Wall time of the runner's loop against simulated time. The 330-s run costs {:.2} × \
             the 110-s run per simulated second (1: linear); on a machine shared with other \
             builds (see the load average) such ratios scatter by tens of per cent.",
            per_second[2] / per_second[0]
        ),
    };
    Ok((rows, figure))
}

/// Alternating rounds of the sweep timing, after one that is not counted (the first run of a
/// process pays for page faults and the thread pool): the median of this many is quoted
/// (assumed: 9; with 5, three regenerations on this machine spread 1.51–1.69×).
const SWEEP_ROUNDS: usize = 9;

/// One timed sweep of `plan` on `jobs` worker threads into a fresh `out`, s.
fn timed_sweep(
    root: &Path,
    plan: &SweepPlan,
    jobs: usize,
    out: &Path,
) -> Result<f64, ValidationError> {
    if out.exists() {
        std::fs::remove_dir_all(out).map_err(|source| ValidationError::Io {
            path: out.to_path_buf(),
            source,
        })?;
    }
    let options = SweepOptions {
        jobs: Some(jobs),
        ..SweepOptions::default()
    };
    let started = Instant::now();
    sweep(&root.join(LOG_SHEAR), plan, &options, out, &|_, _| {}).map_err(|source| {
        ValidationError::Scenario {
            path: root.join(LOG_SHEAR),
            source: Box::new(source),
        }
    })?;
    Ok(started.elapsed().as_secs_f64())
}

/// The same cases as two independent one-job sweeps of half of them each, on two threads at
/// once: what the machine gives two single-threaded workers that share nothing (its ceiling
/// for a 2-job sweep), s.
fn timed_independent_halves(
    root: &Path,
    halves: &[SweepPlan; 2],
    scratch_dir: &Path,
) -> Result<f64, ValidationError> {
    let started = Instant::now();
    let results: Vec<Result<f64, ValidationError>> = std::thread::scope(|scope| {
        let workers: Vec<_> = halves
            .iter()
            .enumerate()
            .map(|(k, half)| {
                let out = scratch_dir.join(format!("sweep-half-{k}"));
                scope.spawn(move || timed_sweep(root, half, 1, &out))
            })
            .collect();
        workers
            .into_iter()
            .map(|w| {
                w.join().unwrap_or_else(|_| {
                    Err(ValidationError::Model(
                        "a sweep worker of the machine-ceiling timing panicked".into(),
                    ))
                })
            })
            .collect()
    });
    for r in results {
        r?;
    }
    Ok(started.elapsed().as_secs_f64())
}

fn wind_plan(root: &Path, start: f64, end: f64) -> Result<SweepPlan, ValidationError> {
    SweepPlan::new(vec![ParamRange {
        path: "wind.reference.speed_mps".into(),
        start,
        end,
        step: 0.5,
    }])
    .map_err(|source| ValidationError::Scenario {
        path: root.join(LOG_SHEAR),
        source: Box::new(source),
    })
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// The parallel sweep on 1 and 2 worker threads beside the machine's own ceiling for two
/// workers, with its figure.
fn sweep_rows(root: &Path, scratch_dir: &Path) -> Result<(Vec<Row>, Figure), ValidationError> {
    // 8 wind speeds, 8 to 11.5 m/s; the ceiling runs 8–9.5 and 10–11.5 side by side.
    let plan = wind_plan(root, 8.0, 11.5)?;
    let halves = [wind_plan(root, 8.0, 9.5)?, wind_plan(root, 10.0, 11.5)?];
    let (mut one, mut two, mut independent) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..=SWEEP_ROUNDS {
        if round == 0 {
            timed_sweep(root, &plan, 2, &scratch_dir.join("sweep-2-jobs"))?;
            timed_independent_halves(root, &halves, scratch_dir)?;
            continue;
        }
        one.push(timed_sweep(
            root,
            &plan,
            1,
            &scratch_dir.join("sweep-1-jobs"),
        )?);
        two.push(timed_sweep(
            root,
            &plan,
            2,
            &scratch_dir.join("sweep-2-jobs"),
        )?);
        independent.push(timed_independent_halves(root, &halves, scratch_dir)?);
    }
    let speedup = median(one.iter().zip(&two).map(|(a, b)| a / b).collect());
    let ceiling = median(one.iter().zip(&independent).map(|(a, b)| a / b).collect());
    let (one, two, independent) = (median(one), median(two), median(independent));
    let n = plan.case_count;
    let mut rows = Vec::new();
    for (jobs, wall) in [(1, one), (2, two)] {
        rows.push(
            Row::measured(
                format!("performance.sweep.{jobs}_jobs"),
                format!(
                    "sweep of {n} log-shear cases (330 s each), {jobs} job(s): wall time, \
                     median of {SWEEP_ROUNDS}"
                ),
                "s",
                wall,
                Digits::Fixed(3),
                "including loading and writing each case",
            )
            .machine_dependent(),
        );
    }
    rows.push(
        Row::measured(
            "performance.sweep.speedup",
            "sweep speed-up, 2 jobs over 1",
            "×",
            speedup,
            Digits::Fixed(2),
            "median of the round-by-round ratios; 2 is ideal on 2 free cores",
        )
        .machine_dependent(),
    );
    rows.push(
        Row::measured(
            "performance.sweep.machine_ceiling",
            "the machine's ceiling: two independent 1-job sweeps of half the cases each, side \
             by side, over the 1-job sweep of all",
            "×",
            ceiling,
            Digits::Fixed(2),
            "two workers that share nothing; below 2 when this machine's two cores do not run \
             two busy threads at full speed at once (each of the pair then takes more CPU time \
             than alone)",
        )
        .machine_dependent(),
    );
    rows.push(
        Row::measured(
            "performance.sweep.of_ceiling",
            "sweep speed-up as a fraction of the machine's ceiling",
            "",
            speedup / ceiling,
            Digits::Fixed(2),
            "1 = the sweep's shared work (loading, the pool, results.csv) costs nothing",
        )
        .machine_dependent(),
    );
    let figure = Figure {
        file_stem: "performance-sweep".into(),
        title: "Sweep wall time against worker threads".into(),
        x_label: "jobs".into(),
        y_label: "wall time, s".into(),
        series: vec![
            Series::points(format!("{n} cases"), vec![1.0, 2.0], vec![one, two]),
            Series::line("ideal (1/jobs)", vec![1.0, 2.0], vec![one, one / 2.0]),
            Series::points(
                "two independent halves (the machine's ceiling)",
                vec![2.0],
                vec![independent],
            ),
        ],
        caption: format!(
            "`soar_research::sweep` over {n} reference wind speeds, median of {SWEEP_ROUNDS} \
             alternating rounds."
        ),
    };
    Ok((rows, figure))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One row per benchmark of what `cargo xtask bench --against` writes, and "not run"
    /// without it.
    #[test]
    fn against_rows_read_the_comparison() {
        let root = std::env::temp_dir().join(format!("soar-against-rows-{}", std::process::id()));
        let missing = against_rows(&root);
        assert_eq!((missing.len(), missing[0].soar_value), (1, None));
        let dir = root.join("target/bench-against");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("results.json"),
            r#"{"machine": "test CPU", "measured_unix_s": 0, "rounds": 7,
                "against": {"revision": "e04f1f3", "commit": "e04f1f373269462e"},
                "benchmarks": [{"name": "six_dof/rk4_step", "current_ns": [600.0],
                                "other_ns": [800.0], "current_median_ns": 600.0,
                                "other_median_ns": 800.0, "ratio_median": 0.75,
                                "ratio_range": [0.7, 0.8]}]}"#,
        )
        .unwrap();
        let rows = against_rows(&root);
        std::fs::remove_dir_all(&root).unwrap();
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0].key, "performance.against.six_dof/rk4_step");
        assert_eq!(rows[0].soar_value, Some(0.75));
        assert!(
            rows[0].quantity.contains("at e04f1f3"),
            "{}",
            rows[0].quantity
        );
        for part in [
            "7 alternating rounds",
            "range 0.700–0.800",
            "600.0 ns here",
            "test CPU",
        ] {
            assert!(rows[0].note.contains(part), "{part}: {}", rows[0].note);
        }
    }

    /// A hand-edited commit field with multi-byte characters is cut by characters, not bytes
    /// (a byte slice would panic inside a character).
    #[test]
    fn against_rows_cut_the_commit_by_characters() {
        let root = std::env::temp_dir().join(format!("soar-against-utf8-{}", std::process::id()));
        let dir = root.join("target/bench-against");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("results.json"),
            r#"{"rounds": 1, "against": {"commit": "ééééééééé"},
                "benchmarks": [{"name": "b", "ratio_median": 1.0}]}"#,
        )
        .unwrap();
        let rows = against_rows(&root);
        std::fs::remove_dir_all(&root).unwrap();
        assert_eq!(rows.len(), 1);
        assert!(
            rows[0].quantity.contains("at ééééééé: b"),
            "{}",
            rows[0].quantity
        );
    }

    /// The rows read what `cargo xtask bench --jsbsim` writes, and say "not run" without it.
    #[test]
    fn jsbsim_rows_read_the_bench_results() {
        let root = std::env::temp_dir().join(format!("soar-jsbsim-rows-{}", std::process::id()));
        assert_eq!(jsbsim_rows(&root)[0].soar_value, None);
        let dir = root.join("target/jsbsim-bench");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("results.json"),
            r#"{"machine": "test CPU", "measured_unix_s": 0, "runs": 5,
                "soar": {"realtime_factor_process": 6000.0, "realtime_factor_loop": 8000.0},
                "jsbsim": {"version": "1.3.3", "realtime_factor_process": 500.0,
                           "realtime_factor_loop": 640.0},
                "ratio_process": 12.0, "ratio_loop": 12.5,
                "pair_ratio_range_process": [10.5, 13.0]}"#,
        )
        .unwrap();
        let rows = jsbsim_rows(&root);
        std::fs::remove_dir_all(&root).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].key, "performance.jsbsim.ratio_process");
        assert_eq!(rows[0].soar_value, Some(12.0));
        assert_eq!(rows[1].soar_value, Some(12.5));
        assert!(rows[0].note.contains("soar 6000×") && rows[0].note.contains("JSBSim 1.3.3 500×"));
        assert!(rows[1].note.contains("test CPU"), "{}", rows[1].note);
        // The pair-by-pair range where the bench recorded it, and nothing where it did not.
        assert!(
            rows[0].note.contains("pair by pair 10.5–13.0×"),
            "{}",
            rows[0].note
        );
        assert!(!rows[1].note.contains("pair by pair"), "{}", rows[1].note);
    }
}
