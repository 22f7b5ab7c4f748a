//! `cargo xtask bench --yapss`: `soar optimize` beside yapss on Zhao's loop, same machine, same
//! invocation (issue 28, item 6).
//!
//! - yapss: the `yapss` package from PyPI (it brings CasADi, whose bundled IPOPT it drives),
//!   installed into a virtual environment under `target/yapss-venv` on first use, solves its own
//!   example `yapss/examples/dynamic_soaring.py` — Zhao (2004) / Darby et al. (2011), LGL
//!   collocation on 50 segments × 6 nodes, IPOPT with exact second derivatives — through the
//!   driver `xtask/yapss_dynamic_soaring.py`, which imports the example's `setup()` and calls
//!   `solve()` on it unchanged.
//! - soar: `soar optimize scenarios/zhao-glider-linear-gradient.ron --quiet --out …` (the same
//!   problem; its optimum verified and replayed in soar's runner, outputs written).
//!
//! Both whole processes are timed (wall clock around the process: interpreter or binary start,
//! imports, setup, solve, writing), alternating for N rounds (the order swapped every round);
//! the medians, their ratio yapss/soar and the range of the rounds' ratios go to
//! `target/bench-yapss/results.json`, with each side's optimum β and its in-process solve times
//! (soar's `solve_time_s`; yapss's clock around `solve()` and IPOPT's own "Total seconds"), from
//! which the validation report's section 7 takes its "soar optimize / yapss" row.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};

use crate::bench::{build_soar, head_commit, median, unix_now_s, utc_date, venv_python};

/// The soar scenario: Zhao's problem as yapss and GPOPS-II state it.
const SCENARIO: &str = "scenarios/zhao-glider-linear-gradient.ron";

/// The yapss driver (in the repository, beside this task).
const DRIVER: &str = "xtask/yapss_dynamic_soaring.py";

/// The prefix of the driver's result line.
const RESULT_PREFIX: &str = "yapss-result ";

/// One yapss run: the driver's report and IPOPT's own times.
#[derive(Debug, Clone, PartialEq)]
struct YapssRun {
    process_s: f64,
    report: serde_json::Value,
    /// IPOPT's "Total seconds in IPOPT (w/o function evaluations)".
    ipopt_s: Option<f64>,
    /// IPOPT's "Total seconds in NLP function evaluations".
    nlp_evaluations_s: Option<f64>,
}

/// One soar run: its optimal.json.
#[derive(Debug, Clone, PartialEq)]
struct SoarRun {
    process_s: f64,
    optimal: serde_json::Value,
}

/// The number after `=` on the line of IPOPT's output that starts with `label`.
fn ipopt_seconds(output: &str, label: &str) -> Option<f64> {
    output
        .lines()
        .find(|l| l.trim_start().starts_with(label))
        .and_then(|l| l.rsplit('=').next())
        .and_then(|v| v.trim().parse().ok())
}

/// The driver's output read: its JSON result line and IPOPT's times.
fn read_yapss_output(stdout: &str, process_s: f64) -> Result<YapssRun> {
    let line = stdout
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix(RESULT_PREFIX))
        .with_context(|| format!("the yapss driver printed no `{RESULT_PREFIX}{{…}}` line"))?;
    let report: serde_json::Value = serde_json::from_str(line)
        .with_context(|| format!("the yapss driver's result `{line}` is not JSON"))?;
    if report["beta"].as_f64().is_none() {
        bail!("the yapss driver's result has no number `beta`: {line}");
    }
    Ok(YapssRun {
        process_s,
        report,
        ipopt_s: ipopt_seconds(stdout, "Total seconds in IPOPT"),
        nlp_evaluations_s: ipopt_seconds(stdout, "Total seconds in NLP function evaluations"),
    })
}

fn time_yapss(python: &Path, root: &Path) -> Result<YapssRun> {
    let started = Instant::now();
    let output = Command::new(python)
        .arg(DRIVER)
        .current_dir(root)
        .output()
        .context("could not start the yapss driver")?;
    let process_s = started.elapsed().as_secs_f64();
    if !output.status.success() {
        bail!(
            "the yapss driver failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    read_yapss_output(&String::from_utf8_lossy(&output.stdout), process_s)
}

fn time_soar(soar: &Path, root: &Path, out: &Path) -> Result<SoarRun> {
    let started = Instant::now();
    let output = Command::new(soar)
        .args(["optimize", SCENARIO, "--quiet", "--out"])
        .arg(out)
        .current_dir(root)
        .output()
        .context("could not start soar")?;
    let process_s = started.elapsed().as_secs_f64();
    if !output.status.success() {
        bail!(
            "`soar optimize {SCENARIO}` failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    let path = out.join("optimal.json");
    let optimal: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?,
    )
    .with_context(|| format!("parsing {}", path.display()))?;
    Ok(SoarRun { process_s, optimal })
}

/// The smallest and the largest of `values`.
fn range(values: &[f64]) -> [f64; 2] {
    values
        .iter()
        .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], &v| {
            [lo.min(v), hi.max(v)]
        })
}

/// The median of one number of every run (`None` where a run lacks it: left out).
fn median_of<T>(runs: &[T], value: impl Fn(&T) -> Option<f64>) -> Option<f64> {
    let values: Vec<f64> = runs.iter().filter_map(value).collect();
    (!values.is_empty()).then(|| median(values))
}

/// The results file's contents.
fn results(soar: &[SoarRun], yapss: &[YapssRun], header: serde_json::Value) -> serde_json::Value {
    let soar_s: Vec<f64> = soar.iter().map(|r| r.process_s).collect();
    let yapss_s: Vec<f64> = yapss.iter().map(|r| r.process_s).collect();
    let ratios: Vec<f64> = yapss_s.iter().zip(&soar_s).map(|(y, s)| y / s).collect();
    let soar_median = median(soar_s.clone());
    let yapss_median = median(yapss_s.clone());
    let last_soar = soar.last().map(|r| &r.optimal);
    let last_yapss = yapss.last().map(|r| &r.report);
    let mut results = header;
    results["rounds"] = serde_json::json!(soar.len());
    results["soar"] = serde_json::json!({
        "command": format!("soar optimize {SCENARIO} --quiet --out <tmp>"),
        "process_s": soar_s,
        "process_median_s": soar_median,
        "process_range_s": range(&soar_s),
        "solve_time_median_s": median_of(soar, |r| r.optimal["solve_time_s"].as_f64()),
        "beta_per_s": last_soar.and_then(|o| o["wind_reference_value"].as_f64()),
        "converged": last_soar.and_then(|o| o["converged"].as_bool()),
        "nodes": last_soar.and_then(|o| o["nodes"].as_f64()),
    });
    results["yapss"] = serde_json::json!({
        "command": format!("python {DRIVER}"),
        "version": last_yapss.and_then(|r| r["yapss_version"].as_str()),
        "problem": "yapss/examples/dynamic_soaring.py setup(): LGL, 50 segments × 6 nodes, \
                    IPOPT, exact second derivatives",
        "process_s": yapss_s,
        "process_median_s": yapss_median,
        "process_range_s": range(&yapss_s),
        "import_median_s": median_of(yapss, |r| r.report["import_s"].as_f64()),
        "solve_median_s": median_of(yapss, |r| r.report["solve_s"].as_f64()),
        "ipopt_median_s": median_of(yapss, |r| r.ipopt_s),
        "nlp_evaluations_median_s": median_of(yapss, |r| r.nlp_evaluations_s),
        "beta_per_s": last_yapss.and_then(|r| r["beta"].as_f64()),
        "ipopt_status": last_yapss.and_then(|r| r["ipopt_status_message"].as_str()),
    });
    results["ratio_yapss_over_soar"] = serde_json::json!(yapss_median / soar_median);
    results["ratio_range"] = serde_json::json!(range(&ratios));
    results
}

/// A number of the results, formatted, or `?`.
fn number(results: &serde_json::Value, pointer: &str, decimals: usize) -> String {
    results
        .pointer(pointer)
        .and_then(serde_json::Value::as_f64)
        .map_or("?".to_owned(), |v| format!("{v:.decimals$}"))
}

fn summary(r: &serde_json::Value) -> String {
    let n = |pointer: &str, decimals| number(r, pointer, decimals);
    format!(
        "\nmachine: {}\nwhole process, median of {} alternating rounds (range):\n  \
         soar optimize {SCENARIO}  {} s ({}–{} s)\n  \
         yapss {} dynamic_soaring example     {} s ({}–{} s)\n  \
         yapss / soar  {}× (rounds {}–{}×)\n\
         in process, median:\n  \
         soar solve_time_s {} s\n  \
         yapss solve() {} s (IPOPT {} s + NLP function evaluations {} s); import {} s\n\
         optimum β: soar {} 1/s, yapss {} 1/s\n",
        r["machine"].as_str().unwrap_or("?"),
        n("/rounds", 0),
        n("/soar/process_median_s", 3),
        n("/soar/process_range_s/0", 3),
        n("/soar/process_range_s/1", 3),
        r.pointer("/yapss/version")
            .and_then(serde_json::Value::as_str)
            .unwrap_or("?"),
        n("/yapss/process_median_s", 3),
        n("/yapss/process_range_s/0", 3),
        n("/yapss/process_range_s/1", 3),
        n("/ratio_yapss_over_soar", 2),
        n("/ratio_range/0", 2),
        n("/ratio_range/1", 2),
        n("/soar/solve_time_median_s", 3),
        n("/yapss/solve_median_s", 3),
        n("/yapss/ipopt_median_s", 3),
        n("/yapss/nlp_evaluations_median_s", 3),
        n("/yapss/import_median_s", 3),
        n("/soar/beta_per_s", 7),
        n("/yapss/beta_per_s", 7),
    )
}

pub(crate) fn run(root: &Path, rounds: usize) -> Result<()> {
    let machine = crate::jsbsim::machine();
    let python = venv_python(
        root,
        "yapss-venv",
        "yapss",
        "yapss.examples.dynamic_soaring",
    )?;
    let soar = build_soar(root)?;
    let (commit, dirty) = head_commit(root);
    let scratch = root.join("target/bench-yapss");
    std::fs::create_dir_all(&scratch).with_context(|| format!("creating {}", scratch.display()))?;
    let soar_out = scratch.join("soar-out");

    let (mut soar_runs, mut yapss_runs) = (Vec::new(), Vec::new());
    for i in 0..rounds {
        // Alternate, the order swapped every round, so that a change of the machine's load
        // falls on both.
        if i % 2 == 0 {
            soar_runs.push(time_soar(&soar, root, &soar_out)?);
            yapss_runs.push(time_yapss(&python, root)?);
        } else {
            yapss_runs.push(time_yapss(&python, root)?);
            soar_runs.push(time_soar(&soar, root, &soar_out)?);
        }
        println!(
            "round {}/{rounds}: soar {:.3} s (solve {:.3} s), yapss {:.3} s (solve {:.3} s)",
            i + 1,
            soar_runs[i].process_s,
            soar_runs[i].optimal["solve_time_s"]
                .as_f64()
                .unwrap_or(f64::NAN),
            yapss_runs[i].process_s,
            yapss_runs[i].report["solve_s"].as_f64().unwrap_or(f64::NAN),
        );
    }
    let measured_unix_s = unix_now_s();
    let header = serde_json::json!({
        "machine": machine,
        "date": utc_date(measured_unix_s),
        "measured_unix_s": measured_unix_s,
        "commit": commit,
        "working_tree_modified": dirty,
    });
    let results = results(&soar_runs, &yapss_runs, header);
    print!("{}", summary(&results));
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

    /// What the driver prints after IPOPT's own summary.
    const OUTPUT: &str = "Number of Iterations....: 29
Total seconds in IPOPT (w/o function evaluations)    =      0.531
Total seconds in NLP function evaluations            =      0.256

EXIT: Optimal Solution Found.
yapss-result {\"yapss_version\": \"0.2.3\", \"beta\": 0.0635865582, \"solve_s\": 1.14, \
\"import_s\": 1.85, \"ipopt_status_message\": \"Optimal Solution Found.\"}
";

    #[test]
    fn the_driver_output_is_read() {
        let run = read_yapss_output(OUTPUT, 3.2).unwrap();
        assert_eq!(run.ipopt_s, Some(0.531));
        assert_eq!(run.nlp_evaluations_s, Some(0.256));
        assert_eq!(run.report["beta"], 0.0635865582);
        assert!(read_yapss_output("EXIT: Optimal Solution Found.\n", 1.0).is_err());
        assert!(read_yapss_output("yapss-result {\"solve_s\": 1}\n", 1.0).is_err());
        assert!(read_yapss_output("yapss-result not json\n", 1.0).is_err());
    }

    #[test]
    fn the_results_hold_medians_ratio_and_beta() {
        let yapss = read_yapss_output(OUTPUT, 0.0).unwrap();
        let yapss: Vec<YapssRun> = [3.0, 4.0, 3.5]
            .iter()
            .map(|&process_s| YapssRun {
                process_s,
                ..yapss.clone()
            })
            .collect();
        let soar: Vec<SoarRun> = [1.0, 2.0, 1.0]
            .iter()
            .map(|&process_s| SoarRun {
                process_s,
                optimal: serde_json::json!({"solve_time_s": 0.6, "wind_reference_value": 0.0635867,
                    "converged": true}),
            })
            .collect();
        let r = results(&soar, &yapss, serde_json::json!({"machine": "test CPU"}));
        assert_eq!(r["rounds"], 3);
        assert_eq!(r["soar"]["process_median_s"], 1.0);
        assert_eq!(r["yapss"]["process_median_s"], 3.5);
        assert_eq!(r["ratio_yapss_over_soar"], 3.5);
        assert_eq!(r["ratio_range"], serde_json::json!([2.0, 3.5]));
        assert_eq!(r["yapss"]["ipopt_median_s"], 0.531);
        assert_eq!(r["soar"]["beta_per_s"], 0.0635867);
        let text = summary(&r);
        assert!(text.contains("yapss / soar  3.50×"), "{text}");
        assert!(
            text.contains("soar 0.0635867 1/s, yapss 0.0635866 1/s"),
            "{text}"
        );
    }

    /// The driver is where the task runs it from, and imports yapss's own example.
    #[test]
    fn the_driver_imports_the_example() {
        let text = std::fs::read_to_string(crate::workspace_root().join(DRIVER)).unwrap();
        assert!(text.contains("from yapss.examples.dynamic_soaring import setup"));
        assert!(text.contains(RESULT_PREFIX.trim()));
    }
}
