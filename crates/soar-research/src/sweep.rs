//! Parameter sweeps: the cross product of `--param PATH=START..END:STEP` ranges, each case a run of
//! the scenario with those values set as overrides, one CSV row per case.
//!
//! **Order.** Cases are numbered 0.. in row-major order of the parameters as given (the last
//! parameter varies fastest). The number depends only on the ranges, so every machine agrees on
//! what case `k` is. The runner has no random inputs (the Dryden turbulence series is generated from
//! its own seed in the scenario file), so a case's row depends only on the scenario and its values.
//!
//! **Shards.** Shard `i` of `n` owns the cases with `k mod n == i`: interleaved, so each shard gets
//! a like mix of cheap and expensive cases. Shards run independently (a SLURM array task or a
//! Kubernetes Indexed Job sets `i` from its index) and [`merge`] joins their folders.
//!
//! **Resume.** Every finished case is written at once, atomically, as `cases/<k>.csv` (header and one
//! row). A sweep started again in the same folder with the same manifest (`sweep.json`: scenario
//! text hash, parameters, case count) skips the cases that have a file and runs only the rest.
//! `results.csv` is assembled, in case order, from the rows of the cases run now (kept in memory)
//! and the case files already in the folder, whenever a sweep or merge ends.
//!
//! **Writes are atomic, not synced.** Each file is written to a temporary name and renamed over
//! the final one, so a process that is killed (a preempted array task) never leaves a partial
//! file; but it is not `fsync`ed. Every file of a sweep folder can be computed again, and one that
//! a machine crash truncates is refused on resume (a case file must be the header, one row and a
//! final newline), so the case simply runs again. An `fsync` per case cost 1 to 13 ms on this
//! project's machine, a tenth of a short case, and it did not overlap between the worker threads:
//! it was the serial part that held two jobs to 1.8 times one.
//!
//! Rows hold the parameter values and the summary's figures, but not the wall time, so a sweep's
//! rows are reproducible byte for byte and a merged sweep equals the unsharded one.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use soar_scenario::output::csv_number;
use soar_scenario::overrides::{Override, ron_float};
use soar_scenario::summary::RunSummary;
use soar_scenario::{RunOptions, ScenarioError, load_scenario_str, run};

mod case_file;
use case_file::{CaseFile, read_case, row_error};
#[cfg(test)]
use case_file::{check_case_text, csv_cells};

/// Most cases one sweep may have (assumed: 10 million rows is beyond any sweep a researcher
/// runs; the cap turns a typo such as a step of 1e-9 into an error instead of an endless sweep).
pub const MAX_CASES: usize = 10_000_000;

/// One swept parameter: a dotted scenario path and the values it takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamRange {
    /// The dotted path, as for `--set` (`wind.reference.speed_mps`).
    pub path: String,
    /// First value.
    pub start: f64,
    /// Last value (included when the range reaches it within 1e-9 of a step).
    pub end: f64,
    /// Increment, > 0.
    pub step: f64,
}

impl ParamRange {
    /// The values, `start, start + step, …` up to `end`. Each is rounded to 12 significant digits
    /// so that `0.1..0.3:0.1` gives `0.3`, not `0.30000000000000004`.
    pub fn values(&self) -> Vec<f64> {
        let count = ((self.end - self.start) / self.step + 1e-9).floor() as usize + 1;
        (0..count)
            .map(|i| round_significant(self.start + i as f64 * self.step))
            .collect()
    }
}

/// Significant digits a swept value is rounded to (assumed, because 12 digits remove the binary
/// noise of `start + i·step` while staying far finer than any step a user writes).
const SWEPT_SIGNIFICANT_DIGITS: usize = 12;

fn round_significant(value: f64) -> f64 {
    soar_scenario::overrides::round_significant(value, SWEPT_SIGNIFICANT_DIGITS)
}

impl std::str::FromStr for ParamRange {
    type Err = ScenarioError;

    /// Parses `PATH=START..END:STEP` (a single value is `PATH=V..V:1`, or `PATH=V`).
    fn from_str(argument: &str) -> Result<Self, Self::Err> {
        let bad = |message: &str| {
            ScenarioError::invalid(
                "--param",
                argument,
                format!(
                    "{message}; expected PATH=START..END:STEP, e.g. wind.reference.speed_mps=6..10:0.5"
                ),
            )
        };
        let (path, range) = argument.split_once('=').ok_or_else(|| bad("no `=`"))?;
        let path = path.trim();
        if path.is_empty() || path.split('.').any(|s| s.trim().is_empty()) {
            return Err(bad("empty path segment"));
        }
        let number = |text: &str, what: &str| -> Result<f64, ScenarioError> {
            text.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("{what} `{}` is not a finite number", text.trim())))
        };
        let (start, end, step) = match range.split_once("..") {
            None => {
                let v = number(range, "value")?;
                (v, v, 1.0)
            }
            Some((start, rest)) => {
                let (end, step) = rest.split_once(':').ok_or_else(|| bad("no `:STEP`"))?;
                (
                    number(start, "START")?,
                    number(end, "END")?,
                    number(step, "STEP")?,
                )
            }
        };
        let range = Self {
            path: path.to_owned(),
            start,
            end,
            step,
        };
        range
            .problem()
            .map_or(Ok(range), |problem| Err(bad(&problem)))
    }
}

impl ParamRange {
    /// What makes the range unusable (a bound or step that is not finite, a step ≤ 0, an end
    /// before the start, more than [`MAX_CASES`] values), or `None`.
    fn problem(&self) -> Option<String> {
        let (start, end, step) = (self.start, self.end, self.step);
        if !(start.is_finite() && end.is_finite() && step.is_finite()) {
            Some("START, END and STEP must be finite numbers".to_owned())
        } else if step <= 0.0 {
            Some("STEP must be > 0".to_owned())
        } else if end < start {
            Some("END must be ≥ START".to_owned())
        } else if (end - start) / step > MAX_CASES as f64 {
            Some(format!("more than {MAX_CASES} values"))
        } else {
            None
        }
    }
}

/// The cases of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPlan {
    /// The swept parameters, in the order given.
    pub params: Vec<ParamRange>,
    /// Each parameter's values.
    pub values: Vec<Vec<f64>>,
    /// Number of cases (the product of the value counts).
    pub case_count: usize,
}

impl SweepPlan {
    /// The cross product of `params`.
    ///
    /// # Errors
    /// No parameters, a parameter given twice, or more than [`MAX_CASES`] cases.
    pub fn new(params: Vec<ParamRange>) -> Result<Self, ScenarioError> {
        if params.is_empty() {
            return Err(ScenarioError::invalid(
                "--param",
                "",
                "expected at least one --param PATH=START..END:STEP",
            ));
        }
        for (i, p) in params.iter().enumerate() {
            if params[..i].iter().any(|q| q.path == p.path) {
                return Err(ScenarioError::invalid(
                    "--param",
                    &p.path,
                    "parameter given twice",
                ));
            }
        }
        let values: Vec<Vec<f64>> = params.iter().map(ParamRange::values).collect();
        let case_count = values
            .iter()
            .try_fold(1usize, |n, v| n.checked_mul(v.len()))
            .filter(|&n| n <= MAX_CASES)
            .ok_or_else(|| {
                ScenarioError::invalid("--param", "", format!("more than {MAX_CASES} cases"))
            })?;
        Ok(Self {
            params,
            values,
            case_count,
        })
    }

    /// The parameter values of case `k` (row-major, last parameter fastest).
    pub fn case_values(&self, mut k: usize) -> Vec<f64> {
        let mut out = vec![0.0; self.values.len()];
        for (slot, values) in out.iter_mut().zip(&self.values).rev() {
            *slot = values[k % values.len()];
            k /= values.len();
        }
        out
    }

    /// The `--set` overrides of case `k`.
    pub fn case_overrides(&self, k: usize) -> Vec<Override> {
        self.params
            .iter()
            .zip(self.case_values(k))
            .map(|(p, v)| Override {
                path: p.path.split('.').map(|s| s.trim().to_owned()).collect(),
                value: ron_float(v),
            })
            .collect()
    }

    /// The CSV header: `case`, the parameter paths, then [`SUMMARY_COLUMNS`].
    pub fn header(&self) -> String {
        let mut header = String::from("case");
        for p in &self.params {
            header.push(',');
            header.push_str(&p.path);
        }
        for column in SUMMARY_COLUMNS {
            header.push(',');
            header.push_str(column);
        }
        header
    }
}

/// Which cases a process runs: shard `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: usize,
    /// Number of shards, ≥ 1.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

impl Shard {
    /// A validated shard.
    ///
    /// # Errors
    /// `count` of 0 or `index ≥ count`.
    pub fn new(index: usize, count: usize) -> Result<Self, ScenarioError> {
        if count == 0 || index >= count {
            return Err(ScenarioError::invalid(
                "--shard",
                "",
                format!("expected --shard I --of N with 0 ≤ I < N (got {index} of {count})"),
            ));
        }
        Ok(Self { index, count })
    }

    /// Whether case `k` belongs to this shard.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index
    }
}

/// The summary's figures in each row, after the parameters.
pub const SUMMARY_COLUMNS: [&str; 17] = [
    "end_reason",
    "end_time_s",
    "sustained",
    "cycles",
    "energy_gain_per_cycle_j",
    "mean_period_s",
    "sim_time_s",
    "steps",
    "distance_travelled_m",
    "net_upwind_mps",
    "net_crosswind_mps",
    "max_load_factor",
    "energy_air_initial_j",
    "energy_air_final_j",
    "energy_inertial_initial_j",
    "energy_inertial_final_j",
    "error",
];

fn end_time_s(summary: &RunSummary) -> f64 {
    summary.end_reason.time_s()
}

fn optional(value: Option<f64>) -> String {
    value.map(csv_number).unwrap_or_default()
}

/// The `error` cell of a case that ran. Never empty, so that the column is a text column for
/// every reader: an all-empty column reads as floating-point `NaN` in pandas, and so does `""`
/// (pandas' default missing values include the empty string and `None`, not `none`).
pub const NO_ERROR: &str = "none";

/// The summary columns of one row (as in [`SUMMARY_COLUMNS`]), comma-joined, for a run or for a
/// case that could not be run (`error` holds the message, quoted, quotes doubled; [`NO_ERROR`]
/// for a case that ran). Numbers are written as soar's CSVs write them
/// (soar-scenario's [`csv_number`]: six decimals, shortest form, no round-off noise).
pub fn summary_cells(result: &Result<RunSummary, String>) -> String {
    match result {
        Ok(s) => {
            let number = csv_number;
            let mut row = String::new();
            let _ = write!(
                row,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{NO_ERROR}",
                s.end_reason.name(),
                number(end_time_s(s)),
                s.sustained,
                s.cycles.len(),
                optional(s.energy_gain_per_cycle_j),
                optional(s.mean_period_s),
                number(s.sim_time_s),
                s.steps,
                number(s.distance_travelled_m),
                optional(s.net_upwind_mps),
                optional(s.net_crosswind_mps),
                number(s.max_load_factor),
                number(s.energy_air_initial_j),
                number(s.energy_air_final_j),
                number(s.energy_inertial_initial_j),
                number(s.energy_inertial_final_j),
            );
            row
        }
        Err(message) => {
            let mut row = "error".to_owned();
            row.push_str(&",".repeat(SUMMARY_COLUMNS.len() - 1));
            let _ = write!(
                row,
                "\"{}\"",
                message.replace('"', "\"\"").replace('\n', " ")
            );
            row
        }
    }
}

/// The manifest `sweep.json`: what a sweep folder holds, so that a resumed sweep or a merge can
/// refuse folders of a different sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepManifest {
    /// The scenario file as given.
    pub scenario: PathBuf,
    /// FNV-1a hash of the scenario text, hex.
    pub scenario_hash: String,
    /// The plan.
    pub plan: SweepPlan,
    /// The duration override, s, if any.
    pub duration_s: Option<f64>,
    /// The shard this folder was written by (merged folders: 0 of 1).
    pub shard: Shard,
}

impl SweepManifest {
    /// What makes `other` a different sweep, in words naming each manifest key that differs and
    /// both its values (numbers in full precision, so that the two never read alike), or `None`.
    pub fn difference(&self, other: &Self) -> Option<String> {
        let mut differences = Vec::new();
        if self.scenario_hash != other.scenario_hash {
            differences.push(format!(
                "`scenario_hash`: the scenario text differs ({} is {}, {} is {})",
                self.scenario.display(),
                self.scenario_hash,
                other.scenario.display(),
                other.scenario_hash
            ));
        }
        let range = |p: &ParamRange| {
            format!(
                "{}={}..{}:{}",
                p.path,
                exact(p.start),
                exact(p.end),
                exact(p.step)
            )
        };
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        let (mine, theirs) = (&self.plan, &other.plan);
        let params: Vec<String> = (0..mine.params.len().max(theirs.params.len()))
            .filter_map(|i| match (mine.params.get(i), theirs.params.get(i)) {
                (Some(a), Some(b))
                    if a.path == b.path
                        && same(a.start, b.start)
                        && same(a.end, b.end)
                        && same(a.step, b.step) =>
                {
                    None
                }
                (a, b) => {
                    let show = |p: Option<&ParamRange>| p.map_or("none".to_owned(), range);
                    Some(format!(
                        "`plan.params[{i}]`: {} against {}",
                        show(a),
                        show(b)
                    ))
                }
            })
            .collect();
        if !params.is_empty() {
            differences.push(format!(
                "`plan`: the parameters differ ({})",
                params.join(", ")
            ));
        } else {
            // The same parameters: a manifest whose values or count do not follow from them.
            let values =
                mine.values
                    .iter()
                    .zip(&theirs.values)
                    .enumerate()
                    .find_map(|(i, (a, b))| {
                        (0..a.len().max(b.len()))
                            .find(|&j| {
                                a.get(j).map(|v| v.to_bits()) != b.get(j).map(|v| v.to_bits())
                            })
                            .map(|j| {
                                let show =
                                    |v: Option<&f64>| v.map_or("none".to_owned(), |v| exact(*v));
                                format!(
                                    "`plan.values[{i}][{j}]`: {} against {}",
                                    show(a.get(j)),
                                    show(b.get(j))
                                )
                            })
                    });
            if let Some(values) = values {
                differences.push(format!("`plan`: the parameter values differ ({values})"));
            }
            if mine.case_count != theirs.case_count {
                differences.push(format!(
                    "`plan`: the case count differs (`plan.case_count`: {} against {})",
                    mine.case_count, theirs.case_count
                ));
            }
        }
        if self.duration_s.map(f64::to_bits) != other.duration_s.map(f64::to_bits) {
            let show = |d: Option<f64>| {
                d.map_or("the scenario's".to_owned(), |d| format!("{} s", exact(d)))
            };
            differences.push(format!(
                "`duration_s`: the duration differs ({} against {})",
                show(self.duration_s),
                show(other.duration_s)
            ));
        }
        (!differences.is_empty()).then(|| differences.join("; "))
    }

    /// Why a manifest read from a file is not one a sweep writes (a plan whose values or case
    /// count do not follow from its parameters, a shard out of range), or `None`.
    fn inconsistency(&self) -> Option<String> {
        for (i, range) in self.plan.params.iter().enumerate() {
            if let Some(problem) = range.problem() {
                return Some(format!("`plan.params[{i}]` ({}): {problem}", range.path));
            }
        }
        let plan = match SweepPlan::new(self.plan.params.clone()) {
            Ok(plan) => plan,
            Err(error) => return Some(format!("`plan.params`: {error}")),
        };
        let mut problems = Vec::new();
        if plan.values != self.plan.values {
            problems.push("`plan.values` are not the values of `plan.params`".to_owned());
        }
        if plan.case_count != self.plan.case_count {
            problems.push(format!(
                "`plan.case_count` is {}, but `plan.params` make {} cases",
                self.plan.case_count, plan.case_count
            ));
        }
        if Shard::new(self.shard.index, self.shard.count).is_err() {
            problems.push(format!(
                "`shard` is {} of {}, expected 0 ≤ index < count",
                self.shard.index, self.shard.count
            ));
        }
        (!problems.is_empty()).then(|| problems.join("; "))
    }
}

/// A number in full precision, as short as that allows (Rust's shortest round-trip form; in
/// exponent form when that is shorter than a long run of zeros): two different numbers never
/// print alike.
fn exact(value: f64) -> String {
    let plain = format!("{value}");
    if plain.len() > 21 {
        format!("{value:e}")
    } else {
        plain
    }
}

/// FNV-1a 64-bit hash, hex (a fingerprint for the manifest, not a security measure).
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

/// Most worker threads per core a sweep starts (assumed: a case is compute-bound, so threads
/// beyond the cores only hold memory; four per core leave room for a machine whose cores are
/// shared).
pub const MAX_JOBS_PER_CORE: usize = 4;

/// The cap on worker threads is never below this (assumed: a cluster script that passes the same
/// `--jobs` to nodes of different sizes must not fail on the smaller ones for a modest count; 64
/// idle threads cost a few megabytes).
pub const MIN_JOBS_CAP: usize = 64;

/// Most worker threads a sweep starts on this machine: [`MAX_JOBS_PER_CORE`] per core, at least
/// [`MIN_JOBS_CAP`].
pub fn max_jobs() -> usize {
    (std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
        * MAX_JOBS_PER_CORE)
        .max(MIN_JOBS_CAP)
}

/// Checks `--jobs`: at least 1 and at most [`max_jobs`].
///
/// # Errors
/// An error naming `--jobs` and the range expected.
pub fn check_jobs(jobs: Option<usize>) -> Result<(), ScenarioError> {
    let max = max_jobs();
    match jobs {
        Some(jobs) if jobs == 0 || jobs > max => Err(ScenarioError::invalid(
            "--jobs",
            "",
            format!(
                "expected 1 to {max} worker threads ({MAX_JOBS_PER_CORE} per core of this \
                 machine's {}, at least {MIN_JOBS_CAP}), found {jobs}",
                std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
            ),
        )),
        _ => Ok(()),
    }
}

/// Checks a `--duration` override: a finite number of seconds > 0.
///
/// # Errors
/// An error naming `--duration`.
pub fn check_duration(duration_s: Option<f64>) -> Result<(), ScenarioError> {
    match duration_s {
        Some(d) if !(d.is_finite() && d > 0.0) => Err(ScenarioError::invalid(
            "--duration",
            "",
            format!("expected a finite number of seconds > 0, found {d}"),
        )),
        _ => Ok(()),
    }
}

/// Options of [`sweep`].
#[derive(Debug, Clone, Default)]
pub struct SweepOptions {
    /// Worker threads; `None` uses rayon's default (one per core).
    pub jobs: Option<usize>,
    /// Which cases to run.
    pub shard: Shard,
    /// Overrides the scenario's duration, s.
    pub duration_s: Option<f64>,
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepReport {
    /// Cases in the whole sweep.
    pub case_count: usize,
    /// Cases this shard owns.
    pub owned: usize,
    /// Cases run now.
    pub ran: usize,
    /// Cases skipped because an earlier run had finished them.
    pub resumed: usize,
    /// Cases of this shard whose scenario could not be built (their row holds the error), run
    /// now or resumed.
    pub failed: usize,
    /// The lowest-numbered case of this shard that could not be built, with its error.
    pub first_error: Option<(usize, String)>,
    /// The assembled `results.csv`.
    pub results: PathBuf,
}

fn io_error(path: &Path, source: std::io::Error) -> ScenarioError {
    ScenarioError::Output(soar_scenario::output::OutputError {
        path: path.to_owned(),
        source,
    })
}

fn case_file(dir: &Path, k: usize) -> PathBuf {
    dir.join("cases").join(format!("{k:08}.csv"))
}

fn read_manifest(dir: &Path) -> Result<Option<SweepManifest>, ScenarioError> {
    let path = dir.join("sweep.json");
    let manifest: SweepManifest = match soar_aero::read_regular_text_file(&path) {
        Ok(text) => serde_json::from_str(&text)
            .map_err(|e| ScenarioError::invalid(&path, "", format!("not a sweep manifest: {e}")))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => {
            return Err(ScenarioError::Read {
                path: path.clone(),
                source: e,
            });
        }
    };
    match manifest.inconsistency() {
        Some(problem) => Err(ScenarioError::invalid(
            &path,
            "",
            format!("not a manifest a sweep writes: {problem}"),
        )),
        None => Ok(Some(manifest)),
    }
}

/// Writes `contents` to `path` atomically (a temporary file in the same folder, renamed over
/// `path`), without `fsync`: see the module docs. The folder must exist.
fn write_replacing(path: &Path, contents: &[u8]) -> Result<(), ScenarioError> {
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".to_owned());
    let temporary = path.with_file_name(format!(".{file_name}.{}.tmp", std::process::id()));
    let result =
        std::fs::write(&temporary, contents).and_then(|()| std::fs::rename(&temporary, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result.map_err(|source| io_error(path, source))
}

/// Creates `dir/cases/` (and `dir`).
fn create_cases_dir(dir: &Path) -> Result<(), ScenarioError> {
    let cases = dir.join("cases");
    std::fs::create_dir_all(&cases).map_err(|source| io_error(&cases, source))
}

/// Writes case `k`'s file.
fn write_case(dir: &Path, k: usize, header: &str, row: &str) -> Result<(), ScenarioError> {
    let mut text = String::with_capacity(header.len() + row.len() + 2);
    text.push_str(header);
    text.push('\n');
    text.push_str(row);
    text.push('\n');
    write_replacing(&case_file(dir, k), text.as_bytes())
}

/// Runs the cases of `plan` that `options.shard` owns and that `out` does not already hold, in
/// parallel; writes each case's row as it finishes and then `results.csv` (this folder's rows, in
/// case order). `progress(done, total)` is called after each case (from worker threads).
///
/// # Errors
/// `options.jobs` out of range ([`check_jobs`]), the scenario cannot be read, `out` holds a
/// different sweep, or an output cannot be written. A case whose overrides make the scenario
/// invalid is not an error: its row records the message.
pub fn sweep(
    scenario_path: &Path,
    plan: &SweepPlan,
    options: &SweepOptions,
    out: &Path,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<SweepReport, ScenarioError> {
    check_jobs(options.jobs)?;
    check_duration(options.duration_s)?;
    let text = soar_aero::read_text_file(scenario_path).map_err(|source| ScenarioError::Read {
        path: scenario_path.to_owned(),
        source,
    })?;
    // Validate the base scenario once, so a broken file fails the sweep instead of every row, and
    // each swept path, so a misspelt --param fails before any case runs.
    load_scenario_str(&text, scenario_path, &[])?;
    check_params(&text, scenario_path, plan)?;
    let manifest = SweepManifest {
        scenario: scenario_path.to_owned(),
        scenario_hash: fnv1a_hex(text.as_bytes()),
        plan: plan.clone(),
        duration_s: options.duration_s,
        shard: options.shard,
    };
    if let Some(existing) = read_manifest(out)?
        && let Some(difference) = existing.difference(&manifest)
    {
        return Err(ScenarioError::invalid(
            out.join("sweep.json"),
            "",
            format!("this folder holds a different sweep ({difference}); choose another --out"),
        ));
    }
    let json = serde_json::to_string_pretty(&manifest).expect("manifest is plain data");
    create_cases_dir(out)?;
    write_replacing(&out.join("sweep.json"), json.as_bytes())?;

    let header = plan.header();
    let owned: Vec<usize> = (0..plan.case_count)
        .filter(|&k| options.shard.owns(k))
        .collect();
    // The rows of finished cases, read once: they are not run again, and results.csv takes them.
    let mut rows: BTreeMap<usize, String> = BTreeMap::new();
    let mut todo: Vec<usize> = Vec::new();
    for &k in &owned {
        match read_case(out, k, plan, &header) {
            CaseFile::Row(row) => {
                rows.insert(k, row);
            }
            CaseFile::Missing | CaseFile::Bad(_) => todo.push(k),
        }
    }
    let resumed = rows.len();
    let run_options = RunOptions {
        duration_s: options.duration_s,
    };
    let done = AtomicUsize::new(resumed);
    // A resumed case that could not be built counts as one now: a rerun of a sweep whose every
    // case fails must not pass for a success.
    let resumed_errors: Vec<(usize, String)> = rows
        .iter()
        .filter_map(|(&k, row)| row_error(plan, row).map(|message| (k, message)))
        .collect();
    let failed = AtomicUsize::new(resumed_errors.len());
    let first_error: Mutex<Option<(usize, String)>> = Mutex::new(resumed_errors.into_iter().next());
    let total = owned.len();
    let run_case = |k: usize| -> Result<(usize, String), ScenarioError> {
        let result = load_scenario_str(&text, scenario_path, &plan.case_overrides(k))
            .and_then(|loaded| run(&loaded, &run_options))
            .map(|r| r.summary)
            .map_err(|e| e.to_string());
        if let Err(message) = &result {
            failed.fetch_add(1, Ordering::Relaxed);
            let mut first = first_error.lock().unwrap_or_else(PoisonError::into_inner);
            if first.as_ref().is_none_or(|(j, _)| k < *j) {
                *first = Some((k, message.clone()));
            }
        }
        let row = case_row(plan, k, &result);
        write_case(out, k, &header, &row)?;
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
        Ok((k, row))
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.unwrap_or(0))
        .build()
        .map_err(|e| ScenarioError::invalid("--jobs", "", e.to_string()))?;
    let ran: Vec<(usize, String)> = pool.install(|| {
        todo.par_iter()
            .map(|&k| run_case(k))
            .collect::<Result<Vec<_>, _>>()
    })?;
    rows.extend(ran);
    let (results, _) = assemble(out, plan, rows)?;
    Ok(SweepReport {
        case_count: plan.case_count,
        owned: total,
        ran: todo.len(),
        resumed,
        failed: failed.into_inner(),
        first_error: first_error
            .into_inner()
            .unwrap_or_else(PoisonError::into_inner),
        results,
    })
}

/// Sets each swept path, alone, to its first value: a path the scenario does not have, or one
/// that does not take a number, is an error naming the `--param` before any case runs. (A value
/// that the validation refuses is left to its case's row: another value may be fine.)
fn check_params(text: &str, scenario_path: &Path, plan: &SweepPlan) -> Result<(), ScenarioError> {
    let first = plan.case_overrides(0);
    for (param, item) in plan.params.iter().zip(first) {
        if let Err(
            error @ (ScenarioError::Override { .. }
            | ScenarioError::Set { .. }
            | ScenarioError::Parse { .. }),
        ) = load_scenario_str(text, scenario_path, std::slice::from_ref(&item))
        {
            return Err(ScenarioError::invalid(
                "--param",
                &param.path,
                format!("this path cannot be swept: {error}"),
            ));
        }
    }
    Ok(())
}

/// One row: case number, parameter values, summary cells.
pub fn case_row(plan: &SweepPlan, k: usize, result: &Result<RunSummary, String>) -> String {
    let mut row = format!("{k}");
    for v in plan.case_values(k) {
        let _ = write!(row, ",{v}");
    }
    row.push(',');
    row.push_str(&summary_cells(result));
    row
}

/// The case numbers of the files in `dir/cases/` (any order; unreadable folder: none).
fn case_files(dir: &Path) -> Vec<usize> {
    let Ok(entries) = std::fs::read_dir(dir.join("cases")) else {
        return Vec::new();
    };
    entries
        .filter_map(Result::ok)
        .filter_map(|entry| {
            let name = entry.file_name();
            let stem = name.to_str()?.strip_suffix(".csv")?;
            (stem.len() >= 8 && stem.bytes().all(|b| b.is_ascii_digit()))
                .then(|| stem.parse().ok())
                .flatten()
        })
        .collect()
}

/// Writes `results.csv` in `dir`, in case order: `rows` (cases known in memory) and the rows of
/// any other whole case files of the sweep in `dir/cases/` (a folder that also holds other
/// shards' cases). Returns its path and every row it holds.
fn assemble(
    dir: &Path,
    plan: &SweepPlan,
    mut rows: BTreeMap<usize, String>,
) -> Result<(PathBuf, BTreeMap<usize, String>), ScenarioError> {
    let header = plan.header();
    for k in case_files(dir) {
        if k < plan.case_count
            && !rows.contains_key(&k)
            && let CaseFile::Row(row) = read_case(dir, k, plan, &header)
        {
            rows.insert(k, row);
        }
    }
    let mut csv = String::with_capacity((header.len() + 1) * (rows.len() + 1));
    csv.push_str(&header);
    csv.push('\n');
    for row in rows.values() {
        csv.push_str(row);
        csv.push('\n');
    }
    let path = dir.join("results.csv");
    write_replacing(&path, csv.as_bytes())?;
    Ok((path, rows))
}

/// What [`merge`] produced.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeReport {
    /// Cases in the sweep.
    pub case_count: usize,
    /// Cases found in the inputs.
    pub found: usize,
    /// Case numbers no input holds (empty when the merge is complete).
    pub missing: Vec<usize>,
    /// The merged `results.csv`.
    pub results: PathBuf,
}

/// Joins sweep folders (the shards of one sweep, or partial runs of it) into `out`: copies every
/// case file, writes the manifest (as shard 0 of 1) and `results.csv`.
///
/// # Errors
/// A folder without a manifest, folders of different sweeps, or an output that cannot be written.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<MergeReport, ScenarioError> {
    let mut manifest: Option<SweepManifest> = None;
    // Each case's row and the file it came from.
    let mut rows: BTreeMap<usize, (String, PathBuf)> = BTreeMap::new();
    if inputs.is_empty() {
        return Err(ScenarioError::invalid(
            "merge",
            "",
            "expected one or more sweep folders",
        ));
    }
    for dir in inputs {
        let this = read_manifest(dir)?.ok_or_else(|| {
            ScenarioError::invalid(
                dir.join("sweep.json"),
                "",
                "not a sweep folder (no sweep.json)",
            )
        })?;
        if let Some(first) = &manifest
            && let Some(difference) = first.difference(&this)
        {
            return Err(ScenarioError::invalid(
                dir.join("sweep.json"),
                "",
                format!(
                    "a different sweep from {}: {difference}; merge only the shards of one sweep",
                    inputs[0].join("sweep.json").display()
                ),
            ));
        }
        let header = this.plan.header();
        let mut found = case_files(dir);
        found.sort_unstable();
        found.dedup();
        for k in found.into_iter().filter(|&k| k < this.plan.case_count) {
            let file = case_file(dir, k);
            let row = match read_case(dir, k, &this.plan, &header) {
                CaseFile::Row(row) => row,
                // Listed a moment ago, gone now: not part of this input.
                CaseFile::Missing => continue,
                CaseFile::Bad(why) => {
                    return Err(ScenarioError::invalid(
                        &file,
                        "",
                        format!(
                            "not case {k}'s row of this sweep: {why}; run its sweep again into \
                             that folder (a resumed sweep runs a bad case again) or delete the file"
                        ),
                    ));
                }
            };
            match rows.entry(k) {
                std::collections::btree_map::Entry::Vacant(slot) => {
                    slot.insert((row, file));
                }
                std::collections::btree_map::Entry::Occupied(seen) if seen.get().0 != row => {
                    return Err(ScenarioError::invalid(
                        &file,
                        "",
                        format!(
                            "case {k} differs from the same case in {}: the inputs disagree on \
                             what case {k} gave; keep one of them",
                            seen.get().1.display()
                        ),
                    ));
                }
                std::collections::btree_map::Entry::Occupied(_) => {}
            }
        }
        manifest.get_or_insert(this);
    }
    let manifest = manifest.expect("at least one input");
    let merged = SweepManifest {
        shard: Shard::default(),
        ..manifest
    };
    let header = merged.plan.header();
    if let Some(existing) = read_manifest(out)?
        && let Some(difference) = existing.difference(&merged)
    {
        return Err(ScenarioError::invalid(
            out.join("sweep.json"),
            "",
            format!("the output folder holds a different sweep ({difference})"),
        ));
    }
    create_cases_dir(out)?;
    let rows: BTreeMap<usize, String> = rows.into_iter().map(|(k, (row, _))| (k, row)).collect();
    for (k, row) in &rows {
        write_case(out, *k, &header, row)?;
    }
    let json = serde_json::to_string_pretty(&merged).expect("manifest is plain data");
    write_replacing(&out.join("sweep.json"), json.as_bytes())?;
    let (results, all) = assemble(out, &merged.plan, rows)?;
    let missing = (0..merged.plan.case_count)
        .filter(|k| !all.contains_key(k))
        .collect::<Vec<_>>();
    Ok(MergeReport {
        case_count: merged.plan.case_count,
        found: merged.plan.case_count - missing.len(),
        missing,
        results,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn range(text: &str) -> ParamRange {
        text.parse().unwrap()
    }

    #[test]
    fn ranges_include_their_end_and_round_cleanly() {
        assert_eq!(range("a=0.1..0.3:0.1").values(), vec![0.1, 0.2, 0.3]);
        assert_eq!(range("a=6..10:2").values(), vec![6.0, 8.0, 10.0]);
        assert_eq!(range("a=6..9:2").values(), vec![6.0, 8.0]);
        assert_eq!(range("a=7.5").values(), vec![7.5]);
    }

    #[test]
    fn bad_ranges_are_errors() {
        for text in [
            "a", "=1..2:1", "a=1..2", "a=2..1:1", "a=1..2:0", "a=x..2:1", "a..b=1",
        ] {
            assert!(text.parse::<ParamRange>().is_err(), "{text}");
        }
    }

    #[test]
    fn cases_are_row_major_and_shards_partition_them() {
        let plan = SweepPlan::new(vec![range("a=1..2:1"), range("b=10..30:10")]).unwrap();
        assert_eq!(plan.case_count, 6);
        assert_eq!(plan.case_values(0), vec![1.0, 10.0]);
        assert_eq!(plan.case_values(1), vec![1.0, 20.0]);
        assert_eq!(plan.case_values(5), vec![2.0, 30.0]);
        let overrides = plan.case_overrides(3);
        assert_eq!(overrides[0].value, "2.0");
        assert_eq!(overrides[1].value, "10.0");
        let shards: Vec<Shard> = (0..4).map(|i| Shard::new(i, 4).unwrap()).collect();
        for k in 0..plan.case_count {
            assert_eq!(shards.iter().filter(|s| s.owns(k)).count(), 1);
        }
        assert!(Shard::new(4, 4).is_err());
        assert!(Shard::new(0, 0).is_err());
        assert!(SweepPlan::new(vec![range("a=1..2:1"), range("a=1..2:1")]).is_err());
        assert!(SweepPlan::new(vec![]).is_err());
    }

    /// A case file cut short (by a crash before its data reached the disk: the files are renamed
    /// into place but not synced) is not a finished case, and a folder's other case files are
    /// found by listing it.
    #[test]
    fn only_whole_case_files_count_as_finished() {
        let dir = std::env::temp_dir().join(format!("soar-sweep-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        create_cases_dir(&dir).unwrap();
        let plan = SweepPlan::new(vec![range("a=1..5:1")]).unwrap();
        let header = plan.header();
        let row = case_row(&plan, 3, &Err("no, \"really\"".to_owned()));
        write_case(&dir, 3, &header, &row).unwrap();
        assert_eq!(
            read_case(&dir, 3, &plan, &header),
            CaseFile::Row(row.clone())
        );
        assert_eq!(read_case(&dir, 2, &plan, &header), CaseFile::Missing);
        let other = SweepPlan::new(vec![range("b=1..5:1")]).unwrap();
        assert!(
            matches!(read_case(&dir, 3, &other, &other.header()), CaseFile::Bad(why) if why.contains("header")),
            "another sweep's header"
        );
        for torn in [
            String::new(),
            header.clone(),
            format!("{header}\n"),
            format!("{header}\n{row}"),
        ] {
            std::fs::write(case_file(&dir, 4), &torn).unwrap();
            assert!(
                matches!(read_case(&dir, 4, &plan, &header), CaseFile::Bad(why) if why.contains("cut short") || why.contains("one row")),
                "{torn:?}"
            );
        }
        std::fs::write(dir.join("cases").join("notes.txt"), "").unwrap();
        let mut found = case_files(&dir);
        found.sort_unstable();
        assert_eq!(found, vec![3, 4]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Issue 32: a named pipe where a case file should be is a bad case file at once, not a read
    /// that waits for a writer without end.
    #[cfg(unix)]
    #[test]
    fn a_pipe_for_a_case_file_is_refused_without_waiting() {
        let dir = std::env::temp_dir().join(format!("soar-sweep-fifo-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        create_cases_dir(&dir).unwrap();
        let made = std::process::Command::new("mkfifo")
            .arg(case_file(&dir, 0))
            .status();
        if made.is_ok_and(|s| s.success()) {
            let plan = SweepPlan::new(vec![range("a=1..2:1")]).unwrap();
            let read = read_case(&dir, 0, &plan, &plan.header());
            assert!(
                matches!(&read, CaseFile::Bad(why) if why.contains("not a regular file")),
                "{read:?}"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Issue 32: a row renumbered, a parameter value changed, a cell added or removed, an open
    /// quote: each is named, never taken for the case.
    #[test]
    fn a_row_must_carry_its_case_its_values_and_every_cell() {
        let plan = SweepPlan::new(vec![range("a=1..5:1"), range("b=0.1..0.2:0.1")]).unwrap();
        let header = plan.header();
        let row = case_row(&plan, 3, &Err("bad, \"x\"".to_owned()));
        let text = |row: &str| format!("{header}\n{row}\n");
        assert_eq!(
            check_case_text(&text(&row), 3, &plan, &header),
            Ok(row.as_str())
        );
        let bad = |row: String, expected: &str| {
            let why = check_case_text(&text(&row), 3, &plan, &header).unwrap_err();
            assert!(why.contains(expected), "{row}: {why}");
        };
        // Case 3 is a = 2, b = 0.2.
        assert!(row.starts_with("3,2,0.2,error,"), "{row}");
        bad(row.replacen("3,", "4,", 1), "numbered `4`, not case 3");
        bad(
            row.replacen("3,2,", "3,2.5,", 1),
            "`a` is `2.5`, but case 3 has 2.0",
        );
        bad(row.replacen("3,2,0.2", "3,2,0.20000000000000004", 1), "`b`");
        bad(format!("{row},extra"), "cells, the header");
        bad(row.replacen("error,", "", 1), "cells, the header");
        bad(format!("{row}\""), "not closed");
        assert_eq!(
            csv_cells("1,\"a,\"\"b\"\"\",c"),
            Some(vec!["1".to_owned(), "a,\"b\"".to_owned(), "c".to_owned()])
        );
    }

    fn manifest(params: &[&str], duration_s: Option<f64>) -> SweepManifest {
        SweepManifest {
            scenario: PathBuf::from("s.ron"),
            scenario_hash: "0".to_owned(),
            plan: SweepPlan::new(params.iter().map(|p| range(p)).collect()).unwrap(),
            duration_s,
            shard: Shard::default(),
        }
    }

    /// Issue 32: a manifest difference names the key and both values, and the two never print
    /// alike (before: "the parameters differ (a=0.1..0.3:0.1 against a=0.1..0.3:0.1)" for a
    /// plan whose values had been edited).
    #[test]
    fn a_manifest_difference_names_the_key_and_both_values() {
        let a = manifest(&["a=0.1..0.3:0.1"], Some(5.0));
        let mut b = a.clone();
        b.plan.values[0][2] = 0.30000000000000004;
        let text = a.difference(&b).unwrap();
        assert_eq!(
            text,
            "`plan`: the parameter values differ (`plan.values[0][2]`: 0.3 against \
             0.30000000000000004)"
        );
        let c = manifest(&["a=0.1..0.30000000000000004:0.1"], Some(5.000000000000001));
        let text = a.difference(&c).unwrap();
        assert_eq!(
            text,
            "`plan`: the parameters differ (`plan.params[0]`: a=0.1..0.3:0.1 against \
             a=0.1..0.30000000000000004:0.1); `duration_s`: the duration differs (5 s against \
             5.000000000000001 s)"
        );
        let d = manifest(&["a=0.1..0.3:0.1", "b=1e-300"], None);
        let text = a.difference(&d).unwrap();
        assert!(
            text.contains("(`plan.params[1]`: none against b=1e-300..1e-300:1)")
                && !text.contains("case_count"),
            "{text}"
        );
        let mut e = a.clone();
        e.plan.case_count = 4;
        assert!(
            a.difference(&e)
                .unwrap()
                .contains("(`plan.case_count`: 3 against 4)")
        );
        assert_eq!(a.difference(&a.clone()), None);
        // Through JSON and back, a manifest is the same sweep (floats parse exactly).
        let json = serde_json::to_string_pretty(&c).unwrap();
        let back: SweepManifest = serde_json::from_str(&json).unwrap();
        assert_eq!(c.difference(&back), None, "{json}");
        assert_eq!(back.inconsistency(), None);
    }

    #[test]
    fn a_manifest_whose_plan_does_not_follow_from_its_parameters_is_refused() {
        let good = manifest(&["a=1..5:1"], None);
        assert_eq!(good.inconsistency(), None);
        let mut values = good.clone();
        values.plan.values[0][1] = 2.5;
        assert!(values.inconsistency().unwrap().contains("`plan.values`"));
        let mut count = good.clone();
        count.plan.case_count = 1 << 60;
        assert!(
            count
                .inconsistency()
                .unwrap()
                .contains("`plan.case_count` is 1152921504606846976")
        );
        let mut shard = good.clone();
        shard.shard = Shard { index: 3, count: 2 };
        assert!(shard.inconsistency().unwrap().contains("`shard`"));
        // A range no command line gives: refused before its values are built (1e300 values would
        // be an allocation without end).
        let mut huge = good;
        huge.plan.params[0].step = 1e-300;
        huge.plan.params[0].end = 1e300;
        assert!(
            huge.inconsistency()
                .unwrap()
                .contains("more than 10000000 values")
        );
        huge.plan.params[0].step = f64::NAN;
        assert!(huge.inconsistency().unwrap().contains("finite"));
    }

    #[test]
    fn an_error_row_has_every_column() {
        let cells = summary_cells(&Err("bad \"x\"\nline".to_owned()));
        assert_eq!(cells.split(',').count(), SUMMARY_COLUMNS.len());
        assert!(cells.ends_with("\"bad \"\"x\"\" line\""));
    }

    /// Item 11 of issue 14: a case that ran has a non-empty `error` cell (pandas reads an
    /// all-empty column as float64 NaN) and no round-off noise in its numbers.
    #[test]
    fn a_run_row_has_a_text_error_cell_and_clean_numbers() {
        let loaded = soar_scenario::load_scenario(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/barnes-tilted-circle.ron"),
            &[],
        )
        .unwrap();
        let mut summary = run(
            &loaded,
            &RunOptions {
                duration_s: Some(1.0),
            },
        )
        .unwrap()
        .summary;
        summary.net_crosswind_mps = Some(-2.328532454684197e-16);
        let cells = summary_cells(&Ok(summary));
        let cells: Vec<&str> = cells.split(',').collect();
        assert_eq!(cells.len(), SUMMARY_COLUMNS.len());
        assert_eq!(cells.last(), Some(&NO_ERROR));
        assert_eq!(cells[1], "1", "end_time_s of a completed 1-s run");
        assert_eq!(cells[10], "0", "net_crosswind_mps");
        for cell in &cells {
            assert!(!cell.contains("00000000"), "{cell}");
        }
    }
}
