//! Section 9: flying the optimum (issue 16). The `OptimalCycle` trackers of the shipped scenarios
//! `scenarios/sachs-albatross-optimal.ron` (point mass) and
//! `scenarios/thesis-albatross-uav-optimal.ron` (6-DoF) at 1 % above the minimum wind of the
//! cycle they fly, against the minimum-wind criterion of `soar min-wind --cycles 20` and against
//! the point-mass optimum for the lowest altitude each actually flies.

use std::path::Path;

use soar_research::min_wind::{DEFAULT_MARGIN_FRACTION, sustains};
use soar_research::optimize::{OptimizeRequest, optimize};
use soar_scenario::overrides::{Override, ron_float};
use soar_scenario::{RunOptions, RunResult};

use crate::report::{Digits, Row, Section};
use crate::{ValidationError, load};

const SACHS_TRACKER: &str = "scenarios/sachs-albatross-optimal.ron";
const SACHS_OPTIMUM: &str = "scenarios/sachs-albatross-log-shear.ron";
const THESIS_TRACKER: &str = "scenarios/thesis-albatross-uav-optimal.ron";
const THESIS_OPTIMUM: &str = "scenarios/thesis-albatross-uav-optimal-cycle.ron";

/// Cycles of the criterion (issue 16: `soar min-wind --cycles 20`).
const CYCLES: usize = 20;
/// The wind of the check, as a factor on the minimum of the cycle flown.
const ABOVE_MINIMUM: f64 = 1.01;
/// Half span of the thesis' Albatross UAV, m (Table 3.6: 11.5 ft).
const THESIS_HALF_SPAN_M: f64 = 0.5 * 3.5052;
/// The thesis' wind is quoted at 250 ft, in ft/s.
const FT_PER_M: f64 = 1.0 / 0.3048;

fn set(path: &str, value: f64) -> Override {
    Override {
        path: path.split('.').map(str::to_owned).collect(),
        value: ron_float(value),
    }
}

/// The minimum reference wind (m/s) of a scenario's optimum, with overrides.
fn minimum_wind_mps(
    root: &Path,
    file: &str,
    overrides: &[Override],
    reference_mps: f64,
) -> Result<f64, ValidationError> {
    let loaded = load(root, file, overrides)?;
    let s = optimize(&loaded, &OptimizeRequest::default(), None)
        .map_err(|e| ValidationError::Model(format!("{file}: soar optimize: {e}")))?;
    Ok(s.wind_scale * reference_mps)
}

fn fly(root: &Path, file: &str, wind_mps: f64) -> Result<RunResult, ValidationError> {
    let loaded = load(root, file, &[set("wind.reference.speed_mps", wind_mps)])?;
    soar_scenario::run(&loaded, &RunOptions::default()).map_err(|source| {
        ValidationError::Scenario {
            path: root.join(file),
            source: Box::new(source),
        }
    })
}

fn sustain_row(key: &str, quantity: &str, result: &RunResult, note: &str) -> Row {
    let verdict = sustains(&result.summary, CYCLES, DEFAULT_MARGIN_FRACTION);
    let soar = match &verdict {
        Ok(()) => format!("sustains {CYCLES} cycles"),
        Err(why) => format!("no: {why}"),
    };
    Row::claim(
        key,
        quantity,
        "sustains (issue 16)",
        soar,
        Some(if verdict.is_ok() { 1.0 } else { 0.0 }),
        verdict.is_ok(),
        note,
    )
}

/// The tracked part of a run (after capture: phase `track`).
fn tracked(result: &RunResult) -> impl Iterator<Item = &soar_scenario::output::TrajectorySample> {
    result.trajectory.iter().filter(|s| s.phase == "track")
}

fn sachs_rows(root: &Path, rows: &mut Vec<Row>) -> Result<(), ValidationError> {
    let minimum = minimum_wind_mps(root, SACHS_OPTIMUM, &[], 10.0)?;
    let wind = ABOVE_MINIMUM * minimum;
    let result = fly(root, SACHS_TRACKER, wind)?;
    rows.push(sustain_row(
        "tracking.sachs.sustains",
        &format!(
            "wandering albatross, point mass, tracking the optimum at {wind:.3} m/s (1.01 × its \
             minimum {minimum:.3} m/s): {CYCLES} cycles"
        ),
        &result,
        "the criterion of soar min-wind; issue 16 asks for at most 1.05 × the optimum",
    ));
    let lowest = tracked(&result)
        .map(|s| s.altitude_m)
        .fold(f64::INFINITY, f64::min);
    rows.push(
        Row::compared(
            "tracking.sachs.lowest_m",
            "wandering albatross tracker: lowest centre of gravity flown",
            "m",
            1.5,
            "the optimum's floor",
            lowest,
            0.1,
            Digits::Fixed(3),
            "tolerance 0.1 m (assumed): the comparison with the optimum holds for the altitude \
             flown",
        )
        .drift(1e-6),
    );
    Ok(())
}

fn thesis_rows(root: &Path, rows: &mut Vec<Row>) -> Result<(), ValidationError> {
    let reference_mps = 9.144; // the scenarios' 30 ft/s at 250 ft
    let minimum = minimum_wind_mps(root, THESIS_OPTIMUM, &[], reference_mps)?;
    let wind = ABOVE_MINIMUM * minimum;
    let result = fly(root, THESIS_TRACKER, wind)?;
    rows.push(sustain_row(
        "tracking.thesis.sustains",
        &format!(
            "Albatross UAV, 6-DoF, tracking the 10-ft optimum at {:.2} ft/s at 250 ft (1.01 × \
             its minimum {:.2} ft/s): {CYCLES} cycles",
            wind * FT_PER_M,
            minimum * FT_PER_M
        ),
        &result,
        "the criterion of soar min-wind; from the thesis' powered start",
    ));
    let wingtip = |s: &soar_scenario::output::TrajectorySample| {
        soar_scenario::analysis::wingtip_height_m(s, THESIS_HALF_SPAN_M)
    };
    let lowest_tip = tracked(&result).map(wingtip).fold(f64::INFINITY, f64::min);
    rows.push(
        Row::compared(
            "tracking.thesis.lowest_wingtip_m",
            "Albatross UAV tracker: lowest wingtip flown (the optimum's floor: 10 ft)",
            "m",
            3.048,
            "the optimum's floor",
            lowest_tip,
            0.3,
            Digits::Fixed(3),
            "tolerance 0.3 m (assumed); the tracker passes the bottom of every cycle about \
             0.6 m below the optimum at the CG (1.8 m before the rudder's turn coordination, \
             docs/thesis-comparison.md)",
        )
        .drift(1e-6),
    );
    let alpha_max = tracked(&result)
        .map(|s| s.alpha_deg)
        .fold(f64::NEG_INFINITY, f64::max);
    let stall_deg = load(root, THESIS_TRACKER, &[])?
        .airframe
        .stall_alpha_rad()
        .to_degrees();
    rows.push(
        Row::claim(
            "tracking.thesis.alpha_max_deg",
            format!(
                "Albatross UAV tracker: largest angle of attack flown, stall at {stall_deg:.1}°"
            ),
            format!("below the stall, {stall_deg:.1}° (issue 16)"),
            format!("{alpha_max:.2}°"),
            Some(alpha_max),
            alpha_max <= stall_deg,
            "at the slow top of each cycle the airframe overshoots the commanded α by about 2°: \
             the default command stays 3° below the stall (SIX_DOF_ALPHA_MARGIN_DEG)",
        )
        .drift(1e-6),
    );
    let at_flown = minimum_wind_mps(
        root,
        THESIS_OPTIMUM,
        &[set("stop.ground_height_m", lowest_tip.max(0.1))],
        reference_mps,
    )?;
    rows.push(
        Row::measured(
            "tracking.thesis.optimum_at_flown_ft_s",
            "point-mass optimum for the lowest wingtip the tracker flies: minimum wind at 250 ft",
            "ft/s",
            at_flown * FT_PER_M,
            Digits::Fixed(2),
            "soar optimize of thesis-albatross-uav-optimal-cycle.ron with its floor at the \
             tracker's lowest wingtip",
        )
        .drift(1e-4),
    );
    let ratio = wind / at_flown;
    rows.push(
        Row::claim(
            "tracking.thesis.ratio",
            "Albatross UAV tracker's sustained wind over the optimum for the altitude it flies",
            "at most 1.10 (issue 16)",
            format!("{ratio:.3}"),
            Some(ratio),
            ratio <= 1.10,
            "the tracker sustains at 1.01 × the optimum it was designed for and flies its \
             bottom about 0.7 m lower at the wingtip; the sideslip at the slow top of each \
             cycle, where the rudder is at its stop, is the largest loss left \
             (docs/thesis-comparison.md)",
        )
        .drift(1e-4),
    );
    Ok(())
}

/// The section.
///
/// # Errors
/// A scenario that does not load, a tracker that finds no cycle, an optimum that does not
/// converge.
pub(crate) fn section(root: &Path) -> Result<Section, ValidationError> {
    let mut rows = Vec::new();
    sachs_rows(root, &mut rows)?;
    thesis_rows(root, &mut rows)?;
    Ok(Section {
        number: 9,
        title: "Flying the optimum".into(),
        intro: "The `OptimalCycle` tracking controllers (soar-guidance's `tracking`: the \
                minimum-wind cycle of soar-trajopt computed when the controller is built, flown \
                phase-locked with feedforward of its load and bank and feedback on height, \
                flight path and heading) at 1 % above the minimum wind of the cycle they fly, \
                judged by the criterion of `soar min-wind --cycles 20`, and the altitude they \
                actually fly against the point-mass optimum for it (docs/thesis-comparison.md)."
            .into(),
        rows,
        notes: Vec::new(),
        figures: Vec::new(),
    })
}
