//! `cargo xtask optimize-matrix`: `soar optimize` on every shipped scenario × objective × turn
//! (issue 28's "Done when"), each case a process of its own under a wall-clock watchdog.
//!
//! The release `soar` binary runs `soar optimize scenarios/X.ron --objective O --turn T --quiet
//! --out target/optimize-matrix/<case>` for every `scenarios/*.ron` × [`OBJECTIVES`] ×
//! [`TURNS`]; a case still running after [`WATCHDOG_S`] is killed and recorded as such. Each case
//! keeps its exit code, wall time, last line of output (the result line, or the error) and, from
//! its optimal.json when there is one, the optimum's main numbers. Everything goes to
//! `target/optimize-matrix/results.json`, from which the validation report's section 7 takes its
//! optimize-matrix rows. It is a measurement: the task succeeds when it ran every case, whatever
//! the cases' exit codes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};

use crate::bench::{build_soar, head_commit, unix_now_s, utc_date};

/// The objectives of the matrix, as `--objective` takes them.
pub(crate) const OBJECTIVES: [&str; 3] = ["min-wind", "progress:upwind", "energy"];
/// The turns of the matrix, as `--turn` takes them.
pub(crate) const TURNS: [&str; 2] = ["weave", "loop"];
/// A case still running after this many seconds of wall time is killed.
pub(crate) const WATCHDOG_S: f64 = 90.0;
/// The wall time every case must end within (issue 28); counted in the summary.
pub(crate) const TARGET_S: f64 = 60.0;

/// Options of `cargo xtask optimize-matrix`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MatrixArgs {
    /// `soar optimize --time-limit`, s (default: soar's own).
    time_limit_s: Option<f64>,
    /// Cases run at once (default 1: the wall times are the measurement).
    jobs: usize,
    /// Only scenarios whose file stem contains one of these (default: every scenario).
    filters: Vec<String>,
}

impl MatrixArgs {
    pub(crate) fn parse(args: &[String]) -> Result<Self> {
        let mut parsed = Self {
            time_limit_s: None,
            jobs: 1,
            filters: Vec::new(),
        };
        let mut it = args.iter();
        while let Some(arg) = it.next() {
            let mut value = |what: &str| {
                it.next()
                    .cloned()
                    .with_context(|| format!("optimize-matrix: {arg} expects {what}"))
            };
            match arg.as_str() {
                "--time-limit" => {
                    let text = value("a number of seconds")?;
                    parsed.time_limit_s = Some(match text.parse::<f64>() {
                        Ok(s) if s.is_finite() && s > 0.0 => s,
                        _ => bail!(
                            "optimize-matrix: --time-limit expects a number of seconds > 0, got \
                             `{text}`"
                        ),
                    });
                }
                "--jobs" | "-j" => {
                    let text = value("a number of jobs")?;
                    parsed.jobs = match text.parse::<usize>() {
                        Ok(n) if n >= 1 => n,
                        _ => bail!(
                            "optimize-matrix: --jobs expects a whole number ≥ 1, got `{text}`"
                        ),
                    };
                }
                "--filter" => parsed.filters.push(value("a part of a scenario name")?),
                other => bail!(
                    "optimize-matrix: unknown argument `{other}`; expected --time-limit S, \
                     --jobs N or --filter SUBSTRING"
                ),
            }
        }
        Ok(parsed)
    }

    /// Whether the scenario of this file stem is selected.
    fn selects(&self, stem: &str) -> bool {
        self.filters.is_empty() || self.filters.iter().any(|f| stem.contains(f.as_str()))
    }
}

/// One case of the matrix.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Case {
    /// The scenario's file stem (`zhao-glider-linear-gradient`).
    scenario: String,
    objective: &'static str,
    turn: &'static str,
}

impl Case {
    /// The case's output folder name: `<scenario>--<objective>--<turn>`, `:` as `-`.
    fn name(&self) -> String {
        format!(
            "{}--{}--{}",
            self.scenario,
            self.objective.replace(':', "-"),
            self.turn
        )
    }

    /// `soar`'s arguments for this case.
    fn soar_args(&self, out: &Path, time_limit_s: Option<f64>) -> Vec<String> {
        let mut args = vec![
            "optimize".to_owned(),
            format!("scenarios/{}.ron", self.scenario),
            "--objective".to_owned(),
            self.objective.to_owned(),
            "--turn".to_owned(),
            self.turn.to_owned(),
            "--quiet".to_owned(),
            "--out".to_owned(),
            out.display().to_string(),
        ];
        if let Some(s) = time_limit_s {
            args.extend(["--time-limit".to_owned(), s.to_string()]);
        }
        args
    }
}

/// Every case for these scenario stems, scenario by scenario.
fn cases(stems: &[String]) -> Vec<Case> {
    stems
        .iter()
        .flat_map(|stem| {
            OBJECTIVES.iter().flat_map(move |objective| {
                TURNS.iter().map(move |turn| Case {
                    scenario: stem.clone(),
                    objective,
                    turn,
                })
            })
        })
        .collect()
}

/// The stems of `scenarios/*.ron`, sorted.
fn scenario_stems(root: &Path) -> Result<Vec<String>> {
    let dir = root.join("scenarios");
    let mut stems: Vec<String> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "ron"))
        .filter_map(|p| p.file_stem().and_then(|s| s.to_str()).map(str::to_owned))
        .collect();
    stems.sort();
    Ok(stems)
}

/// How one case ended.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Outcome {
    /// The process's exit code (`None`: killed by the watchdog or ended by a signal).
    exit_code: Option<i32>,
    /// Killed by the watchdog after [`WATCHDOG_S`].
    killed: bool,
    wall_s: f64,
    /// The result line or the error: the last line of output.
    result: String,
}

/// The last non-empty line of `text`, trimmed.
fn last_line(text: &str) -> Option<String> {
    text.lines()
        .map(str::trim)
        .rfind(|l| !l.is_empty())
        .map(str::to_owned)
}

/// The line that tells how the case ended: on success the result line (standard output), else
/// the error (standard error); the other stream when the first has nothing.
fn result_line(success: bool, stdout: &str, stderr: &str) -> String {
    let (first, second) = if success {
        (stdout, stderr)
    } else {
        (stderr, stdout)
    };
    last_line(first)
        .or_else(|| last_line(second))
        .unwrap_or_default()
}

/// A thread reading all of a pipe, so that a talkative child never blocks on a full pipe.
fn drain(pipe: Option<impl std::io::Read + Send + 'static>) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut bytes = Vec::new();
        if let Some(mut pipe) = pipe {
            let _ = pipe.read_to_end(&mut bytes);
        }
        String::from_utf8_lossy(&bytes).into_owned()
    })
}

/// Waits for `child` up to `limit`; kills it then. Returns the exit status (`None`: killed) and
/// the wall time since `started`.
fn watch(
    child: &mut Child,
    started: Instant,
    limit: Duration,
) -> Result<(Option<std::process::ExitStatus>, f64)> {
    loop {
        if let Some(status) = child.try_wait().context("waiting for soar")? {
            return Ok((Some(status), started.elapsed().as_secs_f64()));
        }
        if started.elapsed() >= limit {
            let wall_s = started.elapsed().as_secs_f64();
            child
                .kill()
                .context("killing soar at the watchdog's limit")?;
            child.wait().context("waiting for the killed soar")?;
            return Ok((None, wall_s));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Runs one case under the watchdog.
fn run_case(soar: &Path, root: &Path, args: &[String]) -> Result<Outcome> {
    let started = Instant::now();
    let mut child = Command::new(soar)
        .args(args)
        .current_dir(root)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .with_context(|| format!("could not start {}", soar.display()))?;
    let stdout = drain(child.stdout.take());
    let stderr = drain(child.stderr.take());
    let (status, wall_s) = watch(&mut child, started, Duration::from_secs_f64(WATCHDOG_S))?;
    let stdout = stdout.join().unwrap_or_default();
    let stderr = stderr.join().unwrap_or_default();
    let killed = status.is_none();
    let exit_code = status.and_then(|s| s.code());
    let result = if killed {
        let last = result_line(false, &stdout, &stderr);
        format!(
            "killed after {WATCHDOG_S:.0} s{}",
            if last.is_empty() {
                String::new()
            } else {
                format!(" ({last})")
            }
        )
    } else {
        result_line(exit_code == Some(0), &stdout, &stderr)
    };
    Ok(Outcome {
        exit_code,
        killed,
        wall_s,
        result,
    })
}

/// The numbers of a case's optimal.json that the results keep (`null` where absent).
fn optimal_fields(optimal: Option<&serde_json::Value>) -> serde_json::Value {
    let get = |pointer: &str| {
        optimal
            .and_then(|o| o.pointer(pointer))
            .cloned()
            .unwrap_or(serde_json::Value::Null)
    };
    serde_json::json!({
        "converged": get("/converged"),
        "objective_value": get("/objective_value"),
        "wind_reference_field": get("/wind_reference_field"),
        "wind_reference_value": get("/wind_reference_value"),
        "period_s": get("/period_s"),
        "solve_time_s": get("/solve_time_s"),
        "replay_end_reason": get("/replay/end_reason"),
        "replay_sustained": get("/replay/sustained"),
    })
}

/// One case's record in results.json.
fn record(
    case: &Case,
    outcome: &Outcome,
    optimal: Option<&serde_json::Value>,
) -> serde_json::Value {
    serde_json::json!({
        "scenario": case.scenario,
        "objective": case.objective,
        "turn": case.turn,
        "exit_code": outcome.exit_code,
        "killed": outcome.killed,
        "wall_s": outcome.wall_s,
        "result": outcome.result,
        "optimal_json": optimal.is_some(),
        "optimal": optimal_fields(optimal),
    })
}

/// Counts of the cases' endings.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Counts {
    exit_0: usize,
    exit_1: usize,
    exit_3: usize,
    killed: usize,
    /// Any other exit code (2: clap refused the command line), or a signal.
    other: usize,
    within_target: usize,
    max_wall_s: f64,
}

fn counts(records: &[serde_json::Value]) -> Counts {
    let mut c = Counts::default();
    for r in records {
        let wall_s = r["wall_s"].as_f64().unwrap_or(f64::NAN);
        c.max_wall_s = c.max_wall_s.max(wall_s);
        if wall_s <= TARGET_S {
            c.within_target += 1;
        }
        if r["killed"].as_bool() == Some(true) {
            c.killed += 1;
            continue;
        }
        match r["exit_code"].as_i64() {
            Some(0) => c.exit_0 += 1,
            Some(1) => c.exit_1 += 1,
            Some(3) => c.exit_3 += 1,
            _ => c.other += 1,
        }
    }
    c
}

fn counts_line(c: &Counts, n: usize) -> String {
    format!(
        "{n} cases: {} exit 0, {} exit 1, {} exit 3, {} killed after {WATCHDOG_S:.0} s, {} other; \
         {} ended within {TARGET_S:.0} s; longest {:.1} s",
        c.exit_0, c.exit_1, c.exit_3, c.killed, c.other, c.within_target, c.max_wall_s
    )
}

/// `text` cut to `n` characters (not bytes), with `…` where it was cut.
pub(crate) fn shorten(text: &str, n: usize) -> String {
    if text.chars().count() <= n {
        text.to_owned()
    } else {
        text.chars().take(n.saturating_sub(1)).collect::<String>() + "…"
    }
}

/// A number of a record's optimal fields, formatted, or `—`.
fn cell(record: &serde_json::Value, key: &str, decimals: usize) -> String {
    record["optimal"][key]
        .as_f64()
        .map_or("—".to_owned(), |v| format!("{v:.decimals$}"))
}

fn table(records: &[serde_json::Value]) -> String {
    let width = records
        .iter()
        .filter_map(|r| r["scenario"].as_str())
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(8)
        .max(8);
    let mut out = format!(
        "\n{:<width$}  {:<15}  {:<5}  {:>4}  {:>6}  {:>5}  {:>10}  {:>7}  {:>7}  {:<16}  result\n",
        "scenario",
        "objective",
        "turn",
        "exit",
        "wall s",
        "conv",
        "value",
        "period",
        "solve s",
        "replay"
    );
    for r in records {
        let exit = if r["killed"].as_bool() == Some(true) {
            "kill".to_owned()
        } else {
            r["exit_code"]
                .as_i64()
                .map_or("sig".to_owned(), |c| c.to_string())
        };
        let converged = r["optimal"]["converged"]
            .as_bool()
            .map_or("—", |c| if c { "yes" } else { "no" });
        let replay = match (
            r["optimal"]["replay_end_reason"].as_str(),
            r["optimal"]["replay_sustained"].as_bool(),
        ) {
            (Some(end), Some(true)) => format!("{end}, sust."),
            (Some(end), _) => end.to_owned(),
            (None, _) => "—".to_owned(),
        };
        let _ = writeln!(
            out,
            "{:<width$}  {:<15}  {:<5}  {:>4}  {:>6.2}  {:>5}  {:>10}  {:>7}  {:>7}  {:<16}  {}",
            r["scenario"].as_str().unwrap_or("?"),
            r["objective"].as_str().unwrap_or("?"),
            r["turn"].as_str().unwrap_or("?"),
            exit,
            r["wall_s"].as_f64().unwrap_or(f64::NAN),
            converged,
            cell(r, "objective_value", 4),
            cell(r, "period_s", 2),
            cell(r, "solve_time_s", 2),
            replay,
            shorten(r["result"].as_str().unwrap_or(""), 90)
        );
    }
    out
}

pub(crate) fn run(root: &Path, args: &MatrixArgs) -> Result<()> {
    let machine = crate::jsbsim::machine();
    let stems: Vec<String> = scenario_stems(root)?
        .into_iter()
        .filter(|s| args.selects(s))
        .collect();
    if stems.is_empty() {
        bail!(
            "optimize-matrix: no scenario under scenarios/ matches --filter {}",
            args.filters.join(", --filter ")
        );
    }
    let soar = build_soar(root)?;
    let (commit, dirty) = head_commit(root);
    let started_unix_s = unix_now_s();
    let out_root = root.join("target/optimize-matrix");
    std::fs::create_dir_all(&out_root)
        .with_context(|| format!("creating {}", out_root.display()))?;
    let cases = cases(&stems);
    let n = cases.len();
    println!(
        "{n} cases ({} scenarios × {} objectives × {} turns), {} at a time, watchdog {WATCHDOG_S:.0} s",
        stems.len(),
        OBJECTIVES.len(),
        TURNS.len(),
        args.jobs
    );
    let records = run_cases(root, &soar, &out_root, &cases, args)?;
    let c = counts(&records);
    print!("{}", table(&records));
    println!("\n{}", counts_line(&c, n));

    let results = serde_json::json!({
        "machine": machine,
        "date": utc_date(started_unix_s),
        "measured_unix_s": started_unix_s,
        "commit": commit,
        "working_tree_modified": dirty,
        "watchdog_s": WATCHDOG_S,
        "time_limit_s": args.time_limit_s,
        "jobs": args.jobs,
        "filters": args.filters,
        "cases": records,
    });
    let path = out_root.join("results.json");
    std::fs::write(&path, serde_json::to_string_pretty(&results)? + "\n")
        .with_context(|| format!("writing {}", path.display()))?;
    println!(
        "written to {} (section 7 of `cargo xtask validate`)",
        path.display()
    );
    Ok(())
}

/// Every case, `args.jobs` at a time; the records in the cases' order.
fn run_cases(
    root: &Path,
    soar: &Path,
    out_root: &Path,
    cases: &[Case],
    args: &MatrixArgs,
) -> Result<Vec<serde_json::Value>> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<Result<serde_json::Value>>>> =
        Mutex::new(cases.iter().map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..args.jobs.min(cases.len()) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(case) = cases.get(i) else { break };
                    let result = one_case(root, soar, out_root, case, args.time_limit_s);
                    let finished = done.fetch_add(1, Ordering::SeqCst) + 1;
                    match &result {
                        Ok(r) => println!(
                            "[{finished}/{}] {} --objective {} --turn {}: {} in {:.1} s: {}",
                            cases.len(),
                            case.scenario,
                            case.objective,
                            case.turn,
                            if r["killed"].as_bool() == Some(true) {
                                "killed".to_owned()
                            } else {
                                r["exit_code"]
                                    .as_i64()
                                    .map_or("signal".to_owned(), |c| format!("exit {c}"))
                            },
                            r["wall_s"].as_f64().unwrap_or(f64::NAN),
                            shorten(r["result"].as_str().unwrap_or(""), 120)
                        ),
                        Err(e) => println!("[{finished}/{}] {}: {e:#}", cases.len(), case.name()),
                    }
                    if let Ok(mut slots) = slots.lock() {
                        slots[i] = Some(result);
                    }
                }
            });
        }
    });
    let slots = slots
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a case's thread panicked"))?;
    slots
        .into_iter()
        .zip(cases)
        .map(|(slot, case)| slot.with_context(|| format!("{} did not run", case.name()))?)
        .collect()
}

/// One case: a fresh output folder, the run under the watchdog, its optimal.json.
fn one_case(
    root: &Path,
    soar: &Path,
    out_root: &Path,
    case: &Case,
    time_limit_s: Option<f64>,
) -> Result<serde_json::Value> {
    let out: PathBuf = out_root.join(case.name());
    if out.exists() {
        std::fs::remove_dir_all(&out).with_context(|| format!("removing {}", out.display()))?;
    }
    let outcome = run_case(soar, root, &case.soar_args(&out, time_limit_s))?;
    let optimal: Option<serde_json::Value> = std::fs::read_to_string(out.join("optimal.json"))
        .ok()
        .and_then(|text| serde_json::from_str(&text).ok());
    Ok(record(case, &outcome, optimal.as_ref()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<MatrixArgs> {
        MatrixArgs::parse(&args.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>())
    }

    #[test]
    fn options_parse_and_bad_values_are_refused() {
        let defaults = parse(&[]).unwrap();
        assert_eq!(
            defaults,
            MatrixArgs {
                time_limit_s: None,
                jobs: 1,
                filters: Vec::new()
            }
        );
        let a = parse(&[
            "--time-limit",
            "30",
            "--jobs",
            "2",
            "--filter",
            "zhao",
            "--filter",
            "sachs",
        ])
        .unwrap();
        assert_eq!(a.time_limit_s, Some(30.0));
        assert_eq!(a.jobs, 2);
        assert!(a.selects("zhao-glider-linear-gradient"));
        assert!(a.selects("sachs-albatross-optimal"));
        assert!(!a.selects("barnes-tilted-circle"));
        assert!(defaults.selects("barnes-tilted-circle"));
        for bad in [
            &["--time-limit", "0"][..],
            &["--time-limit", "inf"],
            &["--time-limit"],
            &["--jobs", "0"],
            &["--jobs", "two"],
            &["--filter"],
            &["--bogus"],
            &["zhao"],
        ] {
            assert!(parse(bad).is_err(), "{bad:?} was accepted");
        }
    }

    #[test]
    fn every_scenario_meets_every_objective_and_turn() {
        let cases = cases(&["a".to_owned(), "b".to_owned()]);
        assert_eq!(cases.len(), 2 * OBJECTIVES.len() * TURNS.len());
        assert_eq!(cases[1].name(), "a--min-wind--loop");
        assert_eq!(cases[2].name(), "a--progress-upwind--weave");
        let args = cases[2].soar_args(Path::new("target/optimize-matrix/x"), Some(20.0));
        assert_eq!(
            args.join(" "),
            "optimize scenarios/a.ron --objective progress:upwind --turn weave --quiet --out \
             target/optimize-matrix/x --time-limit 20"
        );
        assert!(
            !cases[2]
                .soar_args(Path::new("x"), None)
                .contains(&"--time-limit".to_owned())
        );
    }

    #[test]
    fn the_shipped_scenarios_are_found() {
        let stems = scenario_stems(&crate::workspace_root()).unwrap();
        assert!(
            stems.contains(&"zhao-glider-linear-gradient".to_owned()),
            "{stems:?}"
        );
        assert!(stems.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn the_result_line_is_the_result_or_the_error() {
        assert_eq!(result_line(true, "a\nresult\n\n", "warning"), "result");
        assert_eq!(
            result_line(false, "result", "x\nerror: bad\n"),
            "error: bad"
        );
        assert_eq!(result_line(false, "only stdout", ""), "only stdout");
        assert_eq!(result_line(true, "", ""), "");
        assert_eq!(shorten("ééé", 5), "ééé");
        assert_eq!(shorten("éééééé", 4), "ééé…");
    }

    /// The watchdog kills a child that outlives it, and leaves one that ends alone.
    #[test]
    fn the_watchdog_kills_a_hanging_child() {
        let started = Instant::now();
        let mut child = Command::new("sleep").arg("30").spawn().unwrap();
        let (status, wall_s) = watch(&mut child, started, Duration::from_millis(200)).unwrap();
        assert!(status.is_none());
        assert!((0.2..5.0).contains(&wall_s), "{wall_s}");
        let mut child = Command::new("true").spawn().unwrap();
        let (status, _) = watch(&mut child, Instant::now(), Duration::from_secs(30)).unwrap();
        assert!(status.unwrap().success());
    }

    #[test]
    fn records_count_their_endings() {
        let case = Case {
            scenario: "zhao".to_owned(),
            objective: "min-wind",
            turn: "loop",
        };
        let outcome = |exit_code, killed, wall_s| Outcome {
            exit_code,
            killed,
            wall_s,
            result: "r".to_owned(),
        };
        let optimal = serde_json::json!({"converged": true, "objective_value": 0.79,
            "period_s": 25.4, "solve_time_s": 0.6, "replay": {"end_reason": "completed",
            "sustained": true}});
        let records = [
            record(&case, &outcome(Some(0), false, 1.0), Some(&optimal)),
            record(&case, &outcome(Some(3), false, 0.1), None),
            record(&case, &outcome(Some(1), false, 61.0), None),
            record(&case, &outcome(None, true, 90.0), None),
            record(&case, &outcome(Some(2), false, 0.1), None),
        ];
        assert_eq!(records[0]["optimal"]["replay_sustained"], true);
        assert_eq!(records[1]["optimal"]["converged"], serde_json::Value::Null);
        let c = counts(&records);
        assert_eq!(
            (
                c.exit_0,
                c.exit_1,
                c.exit_3,
                c.killed,
                c.other,
                c.within_target
            ),
            (1, 1, 1, 1, 1, 3)
        );
        assert_eq!(c.max_wall_s, 90.0);
        let t = table(&records);
        assert!(t.contains("completed, sust.") && t.contains("kill"), "{t}");
        assert!(counts_line(&c, 5).contains("3 ended within 60 s"));
    }
}
