//! Section 4: Joseph (2021), *Design and Flight-Path Simulation of a Dynamic-Soaring UAV*, §4.1
//! and §3.3, against the scenarios `scenarios/thesis-*.ron` (docs/thesis-comparison.md explains
//! the scenarios and the controller).

use std::path::Path;

use soar_atmosphere::FOOT_M;
use soar_research::min_wind::{MinWindOptions, min_wind};
use soar_scenario::RunResult;
use soar_scenario::analysis::travel;

use crate::report::{Digits, Figure, Row, Section, Series};
use crate::{ValidationError, load, run};

/// Foot-pound-force, J (0.3048 m × 4.4482216152605 N).
const FOOT_POUND_J: f64 = 1.355_817_948_331_4;

const LOG_SHEAR: &str = "scenarios/thesis-albatross-uav-log-shear.ron";
const LOG_SHEAR_27: &str = "scenarios/thesis-albatross-uav-log-shear-27fps.ron";
const UNIFORM: &str = "scenarios/thesis-albatross-uav-uniform-wind.ron";
const INITIAL_UAV: &str = "scenarios/thesis-initial-uav-log-shear.ron";

/// Relative drift allowed on closed-loop scenario results (assumed: the runs are bitwise
/// reproducible on one platform; 1e-6 admits a different libm's last-bit rounding, which the
/// controller's switching can amplify — docs/thesis-comparison.md saw 1e-4 m/s between
/// mathematically equal runs).
const SCENARIO_DRIFT: f64 = 1e-6;

fn scenario_drift(value: f64) -> f64 {
    SCENARIO_DRIFT * value.abs().max(1.0)
}

fn outcome(result: &RunResult) -> String {
    let s = &result.summary;
    format!(
        "{}: {}, {} cycles",
        if s.sustained {
            "sustained"
        } else {
            "not sustained"
        },
        s.end_reason.describe(),
        s.cycles.len()
    )
}

fn yes_no(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// Time of the end of cycle `n` (1-based), s.
fn cycle_end_s(result: &RunResult, n: usize) -> Option<f64> {
    result
        .summary
        .cycles
        .get(n - 1)
        .map(|c| c.start_s + c.period_s)
}

struct Runs {
    log_shear: RunResult,
    log_shear_27: RunResult,
    uniform: RunResult,
    initial_uav: RunResult,
    mass_kg: f64,
}

fn log_shear_rows(runs: &Runs, rows: &mut Vec<Row>, notes: &mut Vec<String>) {
    let r = &runs.log_shear;
    let s = &r.summary;
    rows.push(
        Row::claim(
            "thesis.log_shear.sustained",
            "§4.1.1 log shear 30 ft/s: sustained?",
            "sustained over 20 cycles",
            outcome(r),
            Some(yes_no(s.sustained)),
            s.sustained && s.cycles.len() >= 20,
            "full 330 s, no ground contact, no stall",
        )
        .drift(0.0),
    );
    rows.push(
        Row::measured(
            "thesis.log_shear.cycles",
            "§4.1.1 complete cycles in 330 s",
            "",
            s.cycles.len() as f64,
            Digits::Fixed(0),
            "",
        )
        .drift(0.0),
    );
    let period = s.mean_period_s.unwrap_or(f64::NAN);
    rows.push(
        Row::compared(
            "thesis.log_shear.period",
            "§4.1.1 mean cycle period",
            "s",
            15.0,
            "\"about 15 s\"",
            period,
            1.5,
            Digits::Fixed(2),
            "note 1: soar's turns are faster (up to 70°/s at 73° bank) and its upper turn \
             starts lower (1.6 × stall speed, ~40 m, not 250 ft)",
        )
        .drift(scenario_drift(period)),
    );
    let ke_air = s.kinetic_energy_air_max_j / FOOT_POUND_J;
    let ke_inertial = s.kinetic_energy_inertial_max_j / FOOT_POUND_J;
    rows.push(
        Row::compared(
            "thesis.log_shear.ke_peak_air",
            "§4.1.1 kinetic-energy peak, air-relative ½·m·V_air²",
            "ft·lbf",
            5500.0,
            "\"about 5500 ft·lbf\", Fig. 4.2",
            ke_air,
            550.0,
            Digits::Fixed(0),
            "note 2: the thesis' peak matches soar's inertial (ground-speed) kinetic energy",
        )
        .drift(scenario_drift(ke_air)),
    );
    rows.push(
        Row::compared(
            "thesis.log_shear.ke_peak_inertial",
            "§4.1.1 kinetic-energy peak, inertial ½·m·V_ground²",
            "ft·lbf",
            5500.0,
            "\"about 5500 ft·lbf\"",
            ke_inertial,
            550.0,
            Digits::Fixed(0),
            "±10 % for \"about\"; see note 2",
        )
        .drift(scenario_drift(ke_inertial)),
    );
    // Gain over the first two cycles: air-relative energy at the end of cycle 2 against the
    // start of cycle 1, in per cent.
    if s.cycles.len() >= 2 {
        let e0 = s.cycles[0].energy_air_start_j;
        let e2 = s.cycles[1].energy_air_end_j;
        let gain = 100.0 * (e2 - e0) / e0;
        rows.push(
            Row::compared(
                "thesis.log_shear.gain_first_two_cycles",
                "§4.1.1 energy gain over the first two cycles (air-relative, E₂,end/E₁,start − 1)",
                "%",
                20.0,
                "\"about 20 %\" of kinetic energy",
                gain,
                5.0,
                Digits::Fixed(1),
                "note 3: soar's controller settles from the powered start onto its cycle, losing \
                 energy; the settled cycle is where gain balances drag",
            )
            .drift(scenario_drift(gain)),
        );
        let half = s.cycles.len() / 2;
        let settled: Vec<f64> = s.cycles[half..]
            .iter()
            .map(|c| c.energy_air_end_j - c.energy_air_start_j)
            .collect();
        let mean = settled.iter().sum::<f64>() / settled.len() as f64;
        rows.push(
            Row::compared(
                "thesis.log_shear.settled_energy_per_cycle",
                "§4.1.1 energy per cycle, second half of the run (air-relative, mean)",
                "J",
                0.0,
                "\"neutral after the third cycle\"",
                mean,
                0.01 * s.cycles[half].energy_air_start_j,
                Digits::Fixed(1),
                "±1 % of the cycle's energy",
            )
            .drift(scenario_drift(mean)),
        );
    }
    notes.push(
        "**Note 1 (period).** soar's PID cycle (soar-guidance, retuned where the thesis' gains \
         did not fly, each change documented there) turns faster and lower than the thesis' \
         autopilot (docs/thesis-comparison.md): a 3-g turn begun at the stall, as the thesis \
         describes, would stall."
            .into(),
    );
    notes.push(format!(
        "**Note 2 (kinetic-energy peak).** The thesis' 5500 ft·lbf lies {:.0} % from soar's \
         *inertial* kinetic-energy peak ({ke_inertial:.0} ft·lbf) and {:.0} % above the \
         air-relative one ({ke_air:.0} ft·lbf). The thesis appears to compute kinetic energy \
         from ground speed, which in a headwind/tailwind cycle swings by ±m·W·V without any \
         energy being gained (docs/thesis-comparison.md).",
        100.0 * (ke_inertial / 5500.0 - 1.0).abs(),
        100.0 * (5500.0 / ke_air - 1.0)
    ));
    notes.push(
        "**Note 3 (first cycles).** The thesis gains about 20 % over its first two cycles; soar \
         loses a few per cent while the controller settles from the powered start (14 s at 50 % \
         throttle) onto its cycle. The settled cycle is an attractor whose energy is set where \
         the shear's gain balances the drag, so the start transient depends on the controller, \
         not on the physics."
            .into(),
    );
}

fn uniform_rows(runs: &Runs, rows: &mut Vec<Row>, notes: &mut Vec<String>) {
    let r = &runs.uniform;
    let s = &r.summary;
    let end = s.end_reason.time_s();
    rows.push(
        Row::claim(
            "thesis.uniform.sustained",
            "§4.1.2 uniform wind 30 ft/s: sustained?",
            "sustained; KE peak 9 % lower, 11 % more distance",
            outcome(r),
            Some(yes_no(s.sustained)),
            s.sustained,
            "",
        )
        .differs_because(
            "note 4: a uniform wind is still air seen from a moving frame; no energy can be \
             extracted (section 3)",
        )
        .drift(0.0),
    );
    rows.push(
        Row::measured(
            "thesis.uniform.end_time",
            "§4.1.2 uniform wind: time of the end event",
            "s",
            end,
            Digits::Fixed(2),
            "",
        )
        .drift(scenario_drift(end)),
    );
    // Air-relative energy at the same instant in both winds.
    let at = |result: &RunResult, t: f64| {
        result
            .trajectory
            .iter()
            .min_by(|a, b| (a.t_s - t).abs().total_cmp(&(b.t_s - t).abs()))
            .map_or(f64::NAN, |sample| sample.energy_air_j)
    };
    let t_cmp = (end - 0.1).max(0.0);
    let e_uniform = at(r, t_cmp);
    let e_shear = at(&runs.log_shear, t_cmp);
    rows.push(
        Row::measured(
            "thesis.uniform.energy_vs_shear",
            format!("air-relative energy at t = {t_cmp:.1} s: uniform / log shear"),
            "",
            e_uniform / e_shear,
            Digits::Fixed(3),
            "the same aircraft, controller and start: the shear pays, the uniform wind does not",
        )
        .drift(scenario_drift(e_uniform / e_shear)),
    );
    notes.push(
        "**Note 4 (uniform wind).** Every aerodynamic force depends on the air-relative velocity \
         only, so the flight relative to the air in a uniform wind is exactly the calm-air flight \
         and the ground track is shifted by W·t (section 3 shows it to rounding). The power identity \
         has no wind term when the wind has no gradient and no time rate, so the air-relative \
         energy can only fall by the drag work: sustained soaring in a uniform wind is \
         impossible. The thesis' result follows from computing energy with ground speed; its \
         \"11 % more distance\" is the downwind drift at W."
            .into(),
    );
}

fn distance_rows(runs: &Runs, rows: &mut Vec<Row>, notes: &mut Vec<String>) {
    let r = &runs.log_shear;
    let Some(end_20) = cycle_end_s(r, 20) else {
        rows.push(Row::not_run(
            "thesis.distance_20_cycles",
            "§4.1.3 distance over 20 cycles",
            "≈ 6000 ft",
            "fewer than 20 cycles flown",
        ));
        return;
    };
    let samples: Vec<_> = r
        .trajectory
        .iter()
        .filter(|s| s.t_s <= end_20 + 1e-9)
        .cloned()
        .collect();
    let t = travel(&samples);
    let net_ft = t.net_displacement_m / FOOT_M;
    let track_ft = t.distance_travelled_m / FOOT_M;
    rows.push(
        Row::compared(
            "thesis.distance_20_cycles.net",
            "§4.1.3 net displacement, start to the end of cycle 20",
            "ft",
            6000.0,
            "≈ 6000 ft, Fig. 4.5",
            net_ft,
            600.0,
            Digits::Fixed(0),
            "note 5: soar's legs are offset from the wind line and drift crosswind",
        )
        .drift(scenario_drift(net_ft)),
    );
    rows.push(
        Row::measured(
            "thesis.distance_20_cycles.track",
            "§4.1.3 ground-track length over the same time",
            "ft",
            track_ft,
            Digits::Fixed(0),
            "",
        )
        .drift(scenario_drift(track_ft)),
    );
    if let (Some(up), Some(cross)) = (t.net_upwind_mps, t.net_crosswind_mps) {
        rows.push(
            Row::measured(
                "thesis.distance_20_cycles.crosswind_speed",
                "§4.1.3 mean velocity across the wind (upwind component in the note)",
                "m/s",
                cross,
                Digits::Fixed(2),
                format!("upwind component {up:+.2} m/s"),
            )
            .drift(scenario_drift(cross)),
        );
    }
    notes.push(
        "**Note 5 (distance).** The thesis flies its legs along the wind line and covers about \
         6000 ft in 20 cycles. soar's cycle heads about 39° off the wind line on its legs (docs/thesis-comparison.md), so each \
         cycle drifts crosswind; the displacement is mostly across the wind. The human pilot's \
         5000 ft (§4.2) is not reproduced: see the last row."
            .into(),
    );
}

fn min_wind_rows(
    root: &Path,
    runs: &Runs,
    rows: &mut Vec<Row>,
    figures: &mut Vec<Figure>,
    notes: &mut Vec<String>,
) -> Result<(), ValidationError> {
    // The bisection of docs/research-tools.md (cycles 5, margin 2 %, bracket 4..30 m/s) at a
    // coarser tolerance, 0.1 m/s = 0.33 ft/s: below the difference it shows, fast enough for CI.
    // 150 s leaves room for 5 cycles after the 14-s powered start (the criterion only looks at
    // cycles 1 and 5).
    let options = MinWindOptions {
        param: "wind.reference.speed_mps".into(),
        lo: 4.0,
        hi: 30.0,
        cycles: 5,
        tol: 0.1,
        margin_fraction: soar_research::min_wind::DEFAULT_MARGIN_FRACTION,
        duration_s: Some(150.0),
        overrides: Vec::new(),
        // LO and HI only: the plain bisection of the bracket (the scan's job is to find a
        // non-monotone band, which this report's figure shows from the evaluations anyway).
        scan_points: 2,
    };
    let path = root.join(LOG_SHEAR);
    let result =
        min_wind(&path, &options, &mut |_| {}).map_err(|source| ValidationError::Scenario {
            path: path.clone(),
            source: Box::new(source),
        })?;
    let threshold = result.threshold.ok_or_else(|| {
        ValidationError::Model(format!(
            "{LOG_SHEAR}: min-wind: {}",
            result.refused.clone().unwrap_or_default()
        ))
    })?;
    let threshold_ftps = threshold / FOOT_M;
    let r27 = &runs.log_shear_27;
    let at_27 = if r27.summary.sustained {
        "the settled cycle balances even at 27 ft/s (next row)"
    } else {
        "at 27 ft/s the settled cycle is marginal (next row)"
    };
    rows.push(
        Row::compared(
            "thesis.min_wind.threshold",
            "§4.1.4 minimum wind at 250 ft (soar_research::min_wind, 5 cycles, 2 % margin)",
            "ft/s",
            28.8,
            "28.8 ft/s",
            threshold_ftps,
            0.5,
            Digits::Fixed(2),
            format!("note 6: the criterion charges soar's settling transient; {at_27}"),
        )
        .drift(options.tol / FOOT_M),
    );
    rows.push(
        Row::claim(
            "thesis.log_shear_27.sustained",
            "§4.1.4 log shear 27 ft/s: sustained?",
            "no: net loss each cycle, eventual stall",
            outcome(r27),
            Some(yes_no(r27.summary.sustained)),
            !r27.summary.sustained,
            "note 6",
        )
        .drift(0.0),
    );
    let (mut v_yes, mut e_yes, mut v_no, mut e_no) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for e in &result.evaluations {
        let change = match (e.energy_first_cycle_end_j, e.energy_cycle_n_end_j) {
            (Some(a), Some(b)) => 100.0 * (b - a) / a,
            // Fewer than 5 cycles: drawn at −100 % (the energy criterion never got a value).
            _ => -100.0,
        };
        let v = e.value / FOOT_M;
        if e.sustained {
            v_yes.push(v);
            e_yes.push(change);
        } else {
            v_no.push(v);
            e_no.push(change);
        }
    }
    figures.push(Figure {
        file_stem: "thesis-min-wind".into(),
        title: "§4.1.4 minimum wind: soar's bisection".into(),
        x_label: "reference wind at 250 ft, ft/s".into(),
        y_label: "E(cycle 5 end)/E(cycle 1 end) − 1, %".into(),
        series: vec![
            Series::scatter("sustains 5 cycles", v_yes, e_yes),
            Series::scatter("does not (−100 %: < 5 cycles)", v_no, e_no),
            Series::line("thesis: 28.8 ft/s", vec![28.8, 28.8], vec![-100.0, 10.0]),
        ],
        caption: format!(
            "Every evaluation of the bisection ({} runs); threshold {:.2} ft/s.",
            result.evaluations.len(),
            threshold_ftps
        ),
    });
    let settled_at_27 = if r27.summary.sustained {
        format!(
            "judged on the settled cycles (the run summary's `sustained`), soar's cycle still \
             balances at 27 ft/s, where the thesis' stalled, with its lowest point at {:.1} m",
            r27.summary.altitude_min_m
        )
    } else {
        format!(
            "at 27 ft/s soar flies {} cycles without stalling, where the thesis' stalled, but \
             judged on the settled cycles (the run summary's `sustained`) it is not sustained: \
             {}. That verdict is marginal: it rests on the 2 % margin after 330 s of closed-loop \
             flight whose lowest point is {:.1} m, and changes of the arithmetic at the level of \
             rounding move it (before the cheaper 6-DoF derivative of issue 17, the same run's \
             last cycle ended 0.1 % above the middle one)",
            r27.summary.cycles.len(),
            r27.summary.sustained_reason,
            r27.summary.altitude_min_m
        )
    };
    notes.push(format!(
        "**Note 6 (minimum wind).** `soar_research::min_wind` on `{LOG_SHEAR}`, param \
         `wind.reference.speed_mps`, bracket 4–30 m/s, tolerance {} m/s, 5 cycles, 2 % margin: \
         {:.3} m/s = {threshold_ftps:.2} ft/s against the thesis' 28.8 ft/s. The criterion compares \
         cycle 5 with cycle 1 and so also charges soar's settling transient; {settled_at_27}. The \
         two controllers differ (soar's lower turn is flown at the bottom of the shear, where the \
         gradient pays most), so the thresholds belong to the controllers as much as to the \
         aircraft.",
        options.tol, threshold
    ));
    Ok(())
}

fn initial_uav_rows(runs: &Runs, rows: &mut Vec<Row>) {
    let r = &runs.initial_uav;
    let s = &r.summary;
    rows.push(
        Row::claim(
            "thesis.initial_uav.sustained",
            "§3.3 the initial 12-ft UAV (max L/D ≈ 10) in the log shear: sustained?",
            "no: cannot sustain",
            outcome(r),
            Some(yes_no(s.sustained)),
            !s.sustained,
            "",
        )
        .drift(0.0),
    );
    if let Some(t) = (!s.end_reason.is_completed()).then(|| s.end_reason.time_s()) {
        rows.push(
            Row::measured(
                "thesis.initial_uav.end_time",
                "§3.3 initial UAV: time of the end event",
                "s",
                t,
                Digits::Fixed(2),
                s.end_reason.name(),
            )
            .drift(scenario_drift(t)),
        );
    }
}

fn pilot_row(root: &Path, rows: &mut Vec<Row>) {
    let replayed = std::fs::read_dir(root.join("scenarios"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .find(|name| name.contains("pilot") || name.contains("replay"));
    match replayed {
        Some(name) => rows.push(Row::not_run(
            "thesis.human_pilot",
            "§4.2 human pilot: distance over ~20 cycles",
            "5000 ft (16 % less than the autopilot)",
            format!("scenario `{name}` exists; its comparison is not part of this report yet"),
        )),
        None => rows.push(Row::not_run(
            "thesis.human_pilot",
            "§4.2 human pilot: distance over ~20 cycles",
            "5000 ft (16 % less than the autopilot)",
            "no replayed-inputs scenario exists (the thesis' joystick logs are not published)",
        )),
    }
}

fn energy_figure(runs: &Runs) -> Figure {
    let series = |name: &str, r: &RunResult| {
        Series::line(
            name,
            r.trajectory.iter().map(|s| s.t_s).collect(),
            r.trajectory.iter().map(|s| s.energy_air_j).collect(),
        )
    };
    Figure {
        file_stem: "thesis-energy".into(),
        title: "Thesis scenarios: air-relative energy m·g·h + ½·m·V_air²".into(),
        x_label: "time, s".into(),
        y_label: "energy, J".into(),
        series: vec![
            series("log shear 30 ft/s", &runs.log_shear),
            series("log shear 27 ft/s", &runs.log_shear_27),
            series("uniform 30 ft/s", &runs.uniform),
            series("initial UAV, log shear", &runs.initial_uav),
        ],
        caption: "The log shear sustains the Albatross UAV after the powered start; the uniform \
                  wind and the initial UAV end in contact with the surface."
            .into(),
    }
}

fn kinetic_energy_figure(runs: &Runs) -> Figure {
    let r = &runs.log_shear;
    let window: Vec<_> = r.trajectory.iter().filter(|s| s.t_s <= 80.0).collect();
    let t: Vec<f64> = window.iter().map(|s| s.t_s).collect();
    let ke = |v: f64| 0.5 * runs.mass_kg * v * v / FOOT_POUND_J;
    Figure {
        file_stem: "thesis-kinetic-energy".into(),
        title: "§4.1.1 kinetic energy: air-relative against inertial".into(),
        x_label: "time, s".into(),
        y_label: "kinetic energy, ft·lbf".into(),
        series: vec![
            Series::line(
                "½·m·V_air²",
                t.clone(),
                window.iter().map(|s| ke(s.airspeed_mps)).collect(),
            ),
            Series::line(
                "½·m·V_ground²",
                t.clone(),
                window.iter().map(|s| ke(s.groundspeed_mps)).collect(),
            ),
            Series::line(
                "thesis peak ≈ 5500 ft·lbf",
                vec![0.0, 80.0],
                vec![5500.0, 5500.0],
            ),
        ],
        caption: "The thesis' peak lies on the inertial curve: see note 2.".into(),
    }
}

/// The section.
///
/// # Errors
/// A scenario that does not load or run, or a min-wind bracket that does not bracket.
pub fn section(root: &Path) -> Result<Section, ValidationError> {
    let log_shear_loaded = load(root, LOG_SHEAR, &[])?;
    let runs = Runs {
        log_shear: run(&log_shear_loaded, None)?,
        log_shear_27: run(&load(root, LOG_SHEAR_27, &[])?, None)?,
        uniform: run(&load(root, UNIFORM, &[])?, None)?,
        initial_uav: run(&load(root, INITIAL_UAV, &[])?, None)?,
        mass_kg: log_shear_loaded.airframe.mass().mass_kg,
    };
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    let mut figures = Vec::new();
    log_shear_rows(&runs, &mut rows, &mut notes);
    uniform_rows(&runs, &mut rows, &mut notes);
    distance_rows(&runs, &mut rows, &mut notes);
    min_wind_rows(root, &runs, &mut rows, &mut figures, &mut notes)?;
    initial_uav_rows(&runs, &mut rows);
    pilot_row(root, &mut rows);
    figures.insert(0, energy_figure(&runs));
    figures.insert(1, kinetic_energy_figure(&runs));
    Ok(Section {
        number: 4,
        title: "The thesis: Joseph (2021)".into(),
        intro: "Joseph (2021), *Design and Flight-Path Simulation of a Dynamic-Soaring UAV*, \
                §4.1 and §3.3, against `scenarios/thesis-*.ron` (the Albatross UAV, 6-DoF, the \
                thesis' four-phase PID cycle as retuned in soar-guidance, MIL-F-8785C log shear \
                30 ft/s at 250 ft, RK4 dt = 0.01 s, controller at 50 Hz). The thesis' numbers are \
                read from its text and figures (\"about\"), so the tolerances are ±10 % unless a \
                row says otherwise. docs/thesis-comparison.md discusses each difference at length."
            .into(),
        rows,
        notes,
        figures,
    })
}
