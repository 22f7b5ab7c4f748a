//! `cargo xtask bench --jsbsim`: soar beside JSBSim on the same machine, in the same invocation.
//!
//! - JSBSim: the `jsbsim` package from PyPI, installed into a virtual environment under
//!   `target/jsbsim-venv` (created with `python3 -m venv` on first use), flies its shipped
//!   Cessna 172 (`c172x`, initial condition `reset01`: 100 kt at 4000 ft) in closed loop under
//!   its own autopilot (heading and altitude hold, `c172ap.xml`) at 120 Hz (JSBSim's default
//!   rate, the 1/120 s of its c172 scripts), output off, through the small driver below.
//! - soar: `soar run scenarios/thesis-albatross-uav-log-shear.ron` (6-DoF, PID dynamic-soaring
//!   cycles, RK4 at 100 Hz, the scenario's own 330 s), outputs written.
//!
//! Each is timed [`RUNS`] times, alternating, whole process (wall clock around the process,
//! interpreter start, loading and writing included) and loop only (soar: the runner's
//! `wall_time_s` in summary.json; JSBSim: the driver's clock around its `run()` loop); the
//! medians give real-time factors (simulated s per wall-clock s) and their ratio, beside the
//! smallest and largest ratio of one pair of runs (how much the machine's speed moved). The
//! result goes to `target/jsbsim-bench/results.json`, from which the validation report's
//! section 7 takes its "soar / JSBSim" rows.

use std::path::Path;
use std::process::Command;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, bail};

use crate::bench::{build_soar, median, venv_python};

/// Runs of each program; the medians are reported. More than the five the speed target names: on
/// this project's 2-core VM, whose speed moves by a third within seconds, the whole-process ratio
/// of five-run medians ranged from 11.4 to 21.4× over six invocations of the same binaries.
pub(crate) const RUNS: usize = 11;

/// The soar scenario.
const SCENARIO: &str = "scenarios/thesis-albatross-uav-log-shear.ron";

/// JSBSim's simulated duration, s: the thesis scenario's 330 s, so that both pay their start-up
/// over the same simulated time.
const JSBSIM_DURATION_S: f64 = 330.0;

/// The JSBSim driver: c172x under its autopilot at 120 Hz, output off. Prints one JSON line.
const DRIVER: &str = r#"import json, sys, time
import jsbsim

duration_s = float(sys.argv[1])
dt_s = 1.0 / 120.0
fdm = jsbsim.FGFDMExec(None)  # the aircraft shipped with the package
fdm.set_debug_level(0)
fdm.load_model("c172x")
fdm.load_ic("reset01", True)
# After the model: c172x.xml declares its own outputs (a CSV file, two sockets).
fdm.disable_output()
fdm.set_dt(dt_s)
fdm["propulsion/set-running"] = -1
fdm["fcs/mixture-cmd-norm"] = 1.0
fdm["fcs/throttle-cmd-norm"] = 0.8
fdm.run_ic()
fdm["ap/heading_setpoint"] = 200.0
fdm["ap/heading_hold"] = 1
fdm["ap/altitude_setpoint"] = 4000.0
fdm["ap/altitude_hold"] = 1
steps = round(duration_s / dt_s)
start = time.perf_counter()
for _ in range(steps):
    if not fdm.run():
        sys.exit("JSBSim stopped at t = %.2f s" % fdm.get_sim_time())
loop_s = time.perf_counter() - start
print(json.dumps({
    "simulated_s": fdm.get_sim_time(),
    "loop_s": loop_s,
    "altitude_ft": fdm["position/h-sl-ft"],
    "version": jsbsim.__version__,
}))
"#;

/// One timed run.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Timing {
    simulated_s: f64,
    process_s: f64,
    loop_s: f64,
}

/// Medians of [`RUNS`] timings, as real-time factors.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Factors {
    process: f64,
    loop_only: f64,
}

fn factors(timings: &[Timing]) -> Factors {
    Factors {
        process: median(
            timings
                .iter()
                .map(|t| t.simulated_s / t.process_s)
                .collect(),
        ),
        loop_only: median(timings.iter().map(|t| t.simulated_s / t.loop_s).collect()),
    }
}

/// The smallest and largest soar/JSBSim ratio of one alternating pair of runs, whole process and
/// loop only: how far the machine's speed moved during the measurement (a short soar run sees
/// more of its fluctuations than a second-long JSBSim run).
fn pair_ratio_ranges(soar: &[Timing], jsbsim: &[Timing]) -> ([f64; 2], [f64; 2]) {
    let range = |ratio: &dyn Fn(&Timing, &Timing) -> f64| {
        soar.iter()
            .zip(jsbsim)
            .map(|(s, j)| ratio(s, j))
            .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], r| {
                [lo.min(r), hi.max(r)]
            })
    };
    let factor = |t: &Timing, wall_s: f64| t.simulated_s / wall_s;
    (
        range(&|s, j| factor(s, s.process_s) / factor(j, j.process_s)),
        range(&|s, j| factor(s, s.loop_s) / factor(j, j.loop_s)),
    )
}

fn time_jsbsim(python: &Path, driver: &Path) -> Result<(Timing, serde_json::Value)> {
    let started = Instant::now();
    let output = Command::new(python)
        .arg(driver)
        .arg(JSBSIM_DURATION_S.to_string())
        .current_dir(driver.parent().unwrap_or(Path::new(".")))
        .output()
        .context("could not start the JSBSim driver")?;
    let process_s = started.elapsed().as_secs_f64();
    if !output.status.success() {
        bail!(
            "the JSBSim driver failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    let line = stdout.lines().last().unwrap_or_default();
    let report: serde_json::Value = serde_json::from_str(line)
        .with_context(|| format!("the JSBSim driver printed `{line}`, expected one JSON line"))?;
    let number = |key: &str| {
        report[key]
            .as_f64()
            .with_context(|| format!("the JSBSim driver's `{key}` is missing"))
    };
    Ok((
        Timing {
            simulated_s: number("simulated_s")?,
            process_s,
            loop_s: number("loop_s")?,
        },
        report,
    ))
}

fn time_soar(soar: &Path, root: &Path, out: &Path) -> Result<Timing> {
    let started = Instant::now();
    let status = Command::new(soar)
        .args(["run", SCENARIO, "--quiet", "--out"])
        .arg(out)
        .current_dir(root)
        .status()
        .context("could not start soar")?;
    let process_s = started.elapsed().as_secs_f64();
    if !status.success() {
        bail!("`soar run {SCENARIO}` failed ({status})");
    }
    let summary_path = out.join("summary.json");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&summary_path)
            .with_context(|| format!("reading {}", summary_path.display()))?,
    )
    .with_context(|| format!("parsing {}", summary_path.display()))?;
    let number = |key: &str| {
        summary[key]
            .as_f64()
            .with_context(|| format!("{}: no number `{key}`", summary_path.display()))
    };
    Ok(Timing {
        simulated_s: number("sim_time_s")?,
        process_s,
        loop_s: number("wall_time_s")?,
    })
}

/// The machine line of the results: CPU model, cores and the load average before the runs.
pub(crate) fn machine() -> String {
    let (model, cores) = soar_validation::performance::cpu_and_cores();
    let load = soar_validation::performance::load_average().unwrap_or_else(|| "unknown".to_owned());
    format!(
        "{model}, {cores} logical cores, {} {}, load average {load} at the start",
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

pub(crate) fn run(root: &Path) -> Result<()> {
    let machine = machine();
    let python = venv_python(root, "jsbsim-venv", "jsbsim", "jsbsim")?;
    let soar = build_soar(root)?;
    let scratch = root.join("target/jsbsim-bench");
    std::fs::create_dir_all(&scratch).with_context(|| format!("creating {}", scratch.display()))?;
    let driver = scratch.join("c172x_autopilot.py");
    std::fs::write(&driver, DRIVER).with_context(|| format!("writing {}", driver.display()))?;
    let soar_out = scratch.join("soar-out");

    let (mut soar_runs, mut jsbsim_runs) = (Vec::new(), Vec::new());
    let mut jsbsim_report = serde_json::Value::Null;
    for i in 0..RUNS {
        // Alternate, so that a change of the machine's load falls on both.
        soar_runs.push(time_soar(&soar, root, &soar_out)?);
        let (timing, report) = time_jsbsim(&python, &driver)?;
        jsbsim_runs.push(timing);
        jsbsim_report = report;
        println!(
            "run {}/{RUNS}: soar {:.3} s ({:.3} s loop), JSBSim {:.3} s ({:.3} s loop)",
            i + 1,
            soar_runs[i].process_s,
            soar_runs[i].loop_s,
            timing.process_s,
            timing.loop_s
        );
    }
    let soar_f = factors(&soar_runs);
    let jsbsim_f = factors(&jsbsim_runs);
    let version = jsbsim_report["version"].as_str().unwrap_or("?").to_owned();
    let ratio_process = soar_f.process / jsbsim_f.process;
    let ratio_loop = soar_f.loop_only / jsbsim_f.loop_only;
    println!("\nmachine: {machine}");
    println!("real-time factor, median of {RUNS}:   whole process    loop only");
    println!(
        "  soar {SCENARIO:<44} {:>10.0}× {:>11.0}×",
        soar_f.process, soar_f.loop_only
    );
    println!(
        "  JSBSim {version} c172x autopilot, 120 Hz {:>17.0}× {:>11.0}×",
        jsbsim_f.process, jsbsim_f.loop_only
    );
    println!(
        "  soar / JSBSim {:>41.1}× {:>11.1}×",
        ratio_process, ratio_loop
    );
    let (pairs_process, pairs_loop) = pair_ratio_ranges(&soar_runs, &jsbsim_runs);
    println!(
        "  pair by pair {:>27.1}–{:.1}× {:>7.1}–{:.1}×",
        pairs_process[0], pairs_process[1], pairs_loop[0], pairs_loop[1]
    );

    let measured_unix_s = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let results = serde_json::json!({
        "machine": machine,
        "measured_unix_s": measured_unix_s,
        "runs": RUNS,
        "soar": {
            "scenario": SCENARIO,
            "simulated_s": soar_runs[0].simulated_s,
            "realtime_factor_process": soar_f.process,
            "realtime_factor_loop": soar_f.loop_only,
        },
        "jsbsim": {
            "version": version,
            "aircraft": "c172x, reset01, heading and altitude hold, dt 1/120 s, output off",
            "simulated_s": jsbsim_runs[0].simulated_s,
            "realtime_factor_process": jsbsim_f.process,
            "realtime_factor_loop": jsbsim_f.loop_only,
        },
        "ratio_process": ratio_process,
        "ratio_loop": ratio_loop,
        "pair_ratio_range_process": pairs_process,
        "pair_ratio_range_loop": pairs_loop,
    });
    let path = scratch.join("results.json");
    std::fs::write(&path, serde_json::to_string_pretty(&results)? + "\n")
        .with_context(|| format!("writing {}", path.display()))?;
    println!(
        "\nwritten to {} (section 7 of `cargo xtask validate`)",
        path.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_factors() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
        let t = |process_s, loop_s| Timing {
            simulated_s: 10.0,
            process_s,
            loop_s,
        };
        let f = factors(&[t(1.0, 0.5), t(2.0, 1.0), t(4.0, 0.25)]);
        assert_eq!(f.process, 5.0);
        assert_eq!(f.loop_only, 20.0);
        // soar 10/1 and 10/2 against JSBSim 10/10 and 10/40: pair ratios 10 and 20 (process),
        // 20 and 40 (loop, 0.5 and 1 s against 10 and 40 s).
        let (process, loop_only) =
            pair_ratio_ranges(&[t(1.0, 0.5), t(2.0, 1.0)], &[t(10.0, 10.0), t(40.0, 40.0)]);
        assert_eq!(process, [10.0, 20.0]);
        assert_eq!(loop_only, [20.0, 40.0]);
    }
}
