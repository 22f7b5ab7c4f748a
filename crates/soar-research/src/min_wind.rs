//! Minimum-wind search: bisection on one scenario parameter (usually the reference wind speed) for
//! the weakest value that sustains `N` dynamic-soaring cycles.
//!
//! **Criterion** (issue 7). A value *sustains* `N` cycles when the run completed at least `N`
//! cycles, no end event (ground contact, stall, load factor, divergence, numerical failure) came
//! before the end of cycle `N`, and the air-relative energy at the end of cycle `N` is not below its
//! value at the end of the first cycle by more than `margin_fraction` of the latter. Air-relative
//! energy is the right measure: inertial energy is not Galilean-invariant, and in a uniform wind
//! the air-relative energy can only decay.
//!
//! **Search.** The criterion need not be monotone in the parameter: a controller may fail in a band
//! above its threshold (a phase of its cycle that meets the ground at one wind and not at the
//! next). So the search first scans `scan_points` evenly spaced values from `lo` to `hi` (in
//! parallel), then bisects between the highest scanned value that does not sustain and the one
//! above it — the bracket below which nothing higher fails on the scan — until it is no wider than
//! `tol`. The threshold reported is that bracket's upper end: the weakest value above which every
//! evaluated value sustains. Bands of failing values above a sustaining one are reported
//! (`non_monotone`), with the weakest value seen to sustain at all. `hi` must sustain and `lo`
//! must not; when either is refused the result still carries every evaluation (`refused` says
//! why), so `min-wind.json` shows what was flown.
//!
//! A scenario whose tracking controller finds no optimal cycle at a value (the wind below the
//! cycle's minimum) counts as not sustaining there (`end_reason` `no_optimal_cycle`).

use std::path::Path;

use serde::Serialize;

use rayon::prelude::*;
use soar_scenario::overrides::Override;
use soar_scenario::overrides::ron_float;
use soar_scenario::summary::RunSummary;
use soar_scenario::{RunOptions, ScenarioError, load_scenario_str, run};

/// Fraction of the first cycle's end energy that cycle `N` may lose and still sustain (assumed:
/// 2 %, the same margin as `summary.json`'s `sustained`, which absorbs the cycle-to-cycle scatter of
/// a closed-loop controller).
pub const DEFAULT_MARGIN_FRACTION: f64 = 0.02;

/// Options of [`min_wind`].
#[derive(Debug, Clone, PartialEq)]
pub struct MinWindOptions {
    /// Dotted path of the parameter (`wind.reference.speed_mps`).
    pub param: String,
    /// Lower end of the search bracket (expected not to sustain).
    pub lo: f64,
    /// Upper end (expected to sustain).
    pub hi: f64,
    /// Cycles to sustain, ≥ 2.
    pub cycles: usize,
    /// Bracket width at which the search stops, > 0, in the parameter's unit.
    pub tol: f64,
    /// See [`DEFAULT_MARGIN_FRACTION`].
    pub margin_fraction: f64,
    /// Overrides the scenario's duration, s (it must leave room for `cycles` cycles).
    pub duration_s: Option<f64>,
    /// `--set` overrides applied before the searched parameter.
    pub overrides: Vec<Override>,
    /// Values of the coarse scan before the bisection, ≥ 2 (the ends included).
    pub scan_points: usize,
}

/// Most values of the coarse scan (assumed: each is a whole run; a thousand resolve a band a
/// thousandth of the range wide, far finer than any wind a controller is tuned to).
pub const MAX_SCAN_POINTS: usize = 1000;

/// The energy margin must be below this fraction: at 1, cycle N may end with no air-relative
/// energy at all and still sustain.
pub const MAX_MARGIN_FRACTION: f64 = 1.0;

/// The gap between `magnitude` (≥ 0, finite) and the next larger double.
fn double_spacing(magnitude: f64) -> f64 {
    magnitude.next_up() - magnitude
}

/// Default number of scan points (assumed: five values resolve a failing band a quarter of the
/// range wide, for five runs on two cores).
pub const DEFAULT_SCAN_POINTS: usize = 5;

/// One run of the search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// The parameter value.
    pub value: f64,
    /// Whether it sustained the cycles.
    pub sustained: bool,
    /// Complete cycles flown.
    pub cycles: usize,
    /// How the run ended (`completed`, `ground_contact`, …).
    pub end_reason: String,
    /// Air-relative energy at the end of the first cycle, J.
    pub energy_first_cycle_end_j: Option<f64>,
    /// Air-relative energy at the end of cycle `N`, J.
    pub energy_cycle_n_end_j: Option<f64>,
    /// Lowest height of the CG over the complete cycles flown, m (`None`: no cycle). With the
    /// next, the lowest altitude the controller actually flies, to set against the optimum for
    /// it (`soar optimize … --set stop.ground_height_m=…`).
    pub cycle_altitude_min_m: Option<f64>,
    /// Lowest height of the lower wingtip over the complete cycles flown, m (`None`: no cycle).
    pub cycle_wingtip_min_m: Option<f64>,
    /// Why it did not sustain, in words (empty when it did).
    pub reason: String,
}

/// The result, as written to `min-wind.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MinWindResult {
    /// The scenario's name.
    pub scenario: String,
    /// The parameter searched.
    pub param: String,
    /// Cycles required.
    pub cycles: usize,
    /// Energy margin, fraction of the first cycle's end energy.
    pub margin_fraction: f64,
    /// Bisection tolerance.
    pub tol: f64,
    /// The `--set` overrides, as given.
    pub overrides: Vec<String>,
    /// The weakest value above which every evaluated value sustains (the bracket's upper end);
    /// `None` when the bracket was refused.
    pub threshold: Option<f64>,
    /// The final bracket `[does not sustain, sustains]`.
    pub bracket: Option<[f64; 2]>,
    /// The weakest value seen to sustain at all (below `threshold` when the response is not
    /// monotone).
    pub lowest_sustaining: Option<f64>,
    /// Bands `[from, to]` of scanned values that fail above a value that sustains.
    pub non_monotone: Vec<[f64; 2]>,
    /// Why the search stopped without a threshold (`HI` fails or `LO` sustains).
    pub refused: Option<String>,
    /// Every run, in the order made (the scan in ascending order, then the bisection).
    pub evaluations: Vec<Evaluation>,
}

/// Whether `summary` sustains `cycles` cycles under the criterion; `Err` says why not.
pub fn sustains(summary: &RunSummary, cycles: usize, margin_fraction: f64) -> Result<(), String> {
    if summary.cycles.len() < cycles {
        return Err(format!(
            "{} complete cycles, {cycles} required ({})",
            summary.cycles.len(),
            summary.end_reason.describe()
        ));
    }
    let first = &summary.cycles[0];
    let nth = &summary.cycles[cycles - 1];
    let nth_end_s = nth.start_s + nth.period_s;
    let event_time = (!summary.end_reason.is_completed()).then(|| summary.end_reason.time_s());
    if let Some(t) = event_time.filter(|&t| t < nth_end_s) {
        return Err(format!(
            "{} before the end of cycle {cycles} at {nth_end_s:.1} s (t = {t:.1} s)",
            summary.end_reason.name()
        ));
    }
    let floor = first.energy_air_end_j - margin_fraction * first.energy_air_end_j.abs();
    if nth.energy_air_end_j < floor {
        return Err(format!(
            "air-relative energy at the end of cycle {cycles} is {:.0} J, below {:.0} J (cycle 1's {:.0} J less {:.1} %)",
            nth.energy_air_end_j,
            floor,
            first.energy_air_end_j,
            100.0 * margin_fraction
        ));
    }
    Ok(())
}

/// Checks the options that need no run: each error names its option. Returns the searched
/// parameter's path segments.
fn check_options(options: &MinWindOptions) -> Result<Vec<String>, ScenarioError> {
    let bad = |field: &str, message: &str| ScenarioError::invalid("min-wind", field, message);
    if !(options.lo.is_finite()
        && options.hi.is_finite()
        && options.lo < options.hi
        && (options.hi - options.lo).is_finite())
    {
        return Err(bad(
            "--range",
            "expected LO..HI with finite LO < HI (and a finite width HI − LO)",
        ));
    }
    if !(options.tol.is_finite() && options.tol > 0.0) {
        return Err(bad("--tol", "expected a finite number > 0"));
    }
    // The bisection halves the bracket until it is no wider than `tol`: a `tol` below the
    // spacing of doubles at the bracket is never reached.
    let spacing = double_spacing(options.lo.abs().max(options.hi.abs()));
    if options.tol < spacing {
        return Err(bad(
            "--tol",
            &format!(
                "{:?} is below the spacing of floating-point numbers at the bracket {:?}..{:?} \
                 ({spacing:e}), so the bisection could never narrow the bracket to it; expected a \
                 --tol of at least {spacing:e}",
                options.tol, options.lo, options.hi
            ),
        ));
    }
    if let Some(d) = options.duration_s
        && !(d.is_finite() && d > 0.0)
    {
        return Err(bad(
            "--duration",
            &format!("expected a finite number of seconds > 0, found {d}"),
        ));
    }
    if options.cycles < 2 {
        return Err(bad(
            "--cycles",
            "expected ≥ 2 (cycle 1 is the reference the criterion compares with)",
        ));
    }
    if !(options.margin_fraction.is_finite()
        && (0.0..MAX_MARGIN_FRACTION).contains(&options.margin_fraction))
    {
        return Err(bad(
            "--margin",
            &format!(
                "expected a fraction ≥ 0 and below {MAX_MARGIN_FRACTION} of cycle 1's end energy \
                 (a margin of {MAX_MARGIN_FRACTION} or more lets cycle N lose all of it, so any \
                 run would sustain), found {}",
                options.margin_fraction
            ),
        ));
    }
    let path_segments: Vec<String> = options
        .param
        .split('.')
        .map(|s| s.trim().to_owned())
        .collect();
    if path_segments.iter().any(String::is_empty) {
        return Err(bad(
            "--param",
            "expected a dotted path such as wind.reference.speed_mps",
        ));
    }
    if !(2..=MAX_SCAN_POINTS).contains(&options.scan_points) {
        return Err(bad(
            "--scan",
            &format!(
                "expected 2 (LO and HI) to {MAX_SCAN_POINTS} points, found {}",
                options.scan_points
            ),
        ));
    }
    Ok(path_segments)
}

/// Runs the bisection on the scenario file `path`. `log` is told of each evaluation.
///
/// # Errors
/// Bad options, a scenario that does not load with the parameter set, or a bracket whose `hi` does
/// not sustain or whose `lo` does (the message gives both evaluations).
pub fn min_wind(
    path: &Path,
    options: &MinWindOptions,
    log: &mut dyn FnMut(&Evaluation),
) -> Result<MinWindResult, ScenarioError> {
    let path_segments = check_options(options)?;
    let text = soar_aero::read_text_file(path).map_err(|source| ScenarioError::Read {
        path: path.to_owned(),
        source,
    })?;
    // The scenario must load with the overrides and the bracket's ends before anything flies.
    let mut scenario_duration_s = 0.0;
    for value in [options.lo, options.hi] {
        let loaded = load_scenario_str(&text, path, &with_value(options, &path_segments, value))?;
        scenario_duration_s = loaded.scenario.duration_s;
    }
    let search = Search {
        text: &text,
        path,
        options,
        segments: &path_segments,
    };
    let scan: Vec<f64> = (0..options.scan_points)
        .map(|i| {
            options.lo + (options.hi - options.lo) * i as f64 / (options.scan_points - 1) as f64
        })
        .collect();
    let scanned: Vec<(Evaluation, String)> = scan
        .par_iter()
        .map(|&v| search.evaluate(v))
        .collect::<Result<_, _>>()?;
    let scenario_name = scanned[0].1.clone();
    let mut evaluations: Vec<Evaluation> = Vec::new();
    for (e, _) in scanned {
        log(&e);
        evaluations.push(e);
    }
    let sustained: Vec<bool> = evaluations.iter().map(|e| e.sustained).collect();
    let n = sustained.len();
    let non_monotone = failing_bands(&scan, &sustained);
    let top = &evaluations[n - 1];
    let refused = if !sustained[n - 1]
        && top.end_reason == "completed"
        && top.cycles < options.cycles
    {
        // The run at HI flew to its end: the duration, not the wind, is what falls short.
        let (duration, raise) = match options.duration_s {
            Some(d) => (format!("--duration {d} s"), "raise --duration"),
            None => (
                format!("the scenario's duration_s = {scenario_duration_s} s"),
                "raise duration_s (or give --duration)",
            ),
        };
        Some(format!(
            "{}: too short for {} cycles: the run at HI = {} completes its whole duration with {} \
             complete cycles; {raise}",
            duration, options.cycles, options.hi, top.cycles
        ))
    } else if !sustained[n - 1] {
        Some(format!(
            "--range: HI = {} does not sustain {} cycles ({}); raise HI",
            options.hi, options.cycles, top.reason
        ))
    } else if sustained[0] {
        Some(format!(
            "--range: LO = {} already sustains {} cycles; lower LO",
            options.lo, options.cycles
        ))
    } else {
        None
    };
    let mut bracket = None;
    if refused.is_none() {
        // The highest scanned value that fails, and the one above it.
        let j = (0..n).rev().find(|&i| !sustained[i]).unwrap_or(0);
        let (mut lo, mut hi) = (scan[j], scan[j + 1]);
        while hi - lo > options.tol {
            let mid = 0.5 * (lo + hi);
            // No double lies between them: the bracket cannot shrink further.
            if mid <= lo || mid >= hi {
                break;
            }
            let (e, _) = search.evaluate(mid)?;
            log(&e);
            let ok = e.sustained;
            evaluations.push(e);
            if ok {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        bracket = Some([lo, hi]);
    }
    let lowest_sustaining = evaluations
        .iter()
        .filter(|e| e.sustained)
        .map(|e| e.value)
        .reduce(f64::min);
    Ok(MinWindResult {
        scenario: scenario_name,
        param: options.param.clone(),
        cycles: options.cycles,
        margin_fraction: options.margin_fraction,
        tol: options.tol,
        overrides: options
            .overrides
            .iter()
            .map(|o| format!("{}={}", o.path.join("."), o.value))
            .collect(),
        threshold: bracket.map(|b| b[1]),
        bracket,
        lowest_sustaining,
        non_monotone,
        refused,
        evaluations,
    })
}

/// The overrides of a run at `value`: the user's, then the searched parameter.
fn with_value(options: &MinWindOptions, segments: &[String], value: f64) -> Vec<Override> {
    let mut overrides = options.overrides.clone();
    overrides.push(Override {
        path: segments.to_vec(),
        value: ron_float(value),
    });
    overrides
}

/// Maximal runs of failing scan values that lie above a sustaining one, as `[from, to]`.
fn failing_bands(values: &[f64], sustained: &[bool]) -> Vec<[f64; 2]> {
    let mut bands = Vec::new();
    let mut seen_sustain = false;
    let mut start: Option<usize> = None;
    for (i, &ok) in sustained.iter().enumerate() {
        if ok {
            if let Some(s) = start.take() {
                bands.push([values[s], values[i - 1]]);
            }
            seen_sustain = true;
        } else if seen_sustain && start.is_none() {
            start = Some(i);
        }
    }
    if let Some(s) = start {
        bands.push([values[s], values[values.len() - 1]]);
    }
    bands
}

/// One scenario text searched over one parameter.
struct Search<'a> {
    text: &'a str,
    path: &'a Path,
    options: &'a MinWindOptions,
    segments: &'a [String],
}

impl Search<'_> {
    /// Flies the scenario at `value`; the evaluation and the scenario's name.
    fn evaluate(&self, value: f64) -> Result<(Evaluation, String), ScenarioError> {
        let options = self.options;
        let overrides = with_value(options, self.segments, value);
        let loaded = load_scenario_str(self.text, self.path, &overrides)?;
        let run_options = RunOptions {
            duration_s: options.duration_s,
        };
        let summary = match run(&loaded, &run_options) {
            Ok(result) => result.summary,
            Err(ScenarioError::NoOptimalCycle { reason, .. }) => {
                let evaluation = Evaluation {
                    value,
                    sustained: false,
                    cycles: 0,
                    end_reason: "no_optimal_cycle".to_owned(),
                    energy_first_cycle_end_j: None,
                    energy_cycle_n_end_j: None,
                    cycle_altitude_min_m: None,
                    cycle_wingtip_min_m: None,
                    reason,
                };
                return Ok((evaluation, loaded.scenario.name));
            }
            Err(other) => return Err(other),
        };
        let verdict = sustains(&summary, options.cycles, options.margin_fraction);
        let energy_at = |n: usize| summary.cycles.get(n).map(|c| c.energy_air_end_j);
        let lowest = |f: fn(&soar_scenario::analysis::CycleSummary) -> f64| {
            summary.cycles.iter().map(f).reduce(f64::min)
        };
        let evaluation = Evaluation {
            value,
            sustained: verdict.is_ok(),
            cycles: summary.cycles.len(),
            end_reason: summary.end_reason.name().to_owned(),
            energy_first_cycle_end_j: energy_at(0),
            energy_cycle_n_end_j: energy_at(options.cycles - 1),
            cycle_altitude_min_m: lowest(|c| c.altitude_min_m),
            cycle_wingtip_min_m: lowest(|c| c.wingtip_min_m),
            reason: verdict.err().unwrap_or_default(),
        };
        Ok((evaluation, loaded.scenario.name))
    }
}

#[cfg(test)]
mod tests {
    use super::failing_bands;

    #[test]
    fn a_failing_band_above_a_sustaining_value_is_reported() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        // Fails, sustains, fails, fails, sustains, sustains: one band, 3..4.
        let s = [false, true, false, false, true, true];
        assert_eq!(failing_bands(&v, &s), vec![[3.0, 4.0]]);
        // Monotone: none.
        assert!(failing_bands(&v, &[false, false, true, true, true, true]).is_empty());
        // A failing top end after a sustaining value.
        assert_eq!(
            failing_bands(&v, &[false, true, true, true, true, false]),
            vec![[6.0, 6.0]]
        );
    }
}
