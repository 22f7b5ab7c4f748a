//! The `OptimalCycle` tracking controllers (issue 16) through the pipeline: the optimizer's cycle
//! flown on Sachs' albatross (point mass) and the thesis' Albatross UAV (6-DoF); a displaced start
//! rejoins the cycle (both models); a wind below the cycle's minimum is a build error naming the
//! reason; the per-cycle energy bookkeeping closes.

use std::path::{Path, PathBuf};

use soar_guidance::{CycleObjective, CycleRequest};
use soar_scenario::overrides::Override;
use soar_scenario::{EndReason, RunOptions, RunResult, ScenarioError, load_scenario};

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn overrides(list: &[&str]) -> Vec<Override> {
    list.iter().map(|o| o.parse().unwrap()).collect()
}

fn run(name: &str, set: &[&str]) -> Result<RunResult, ScenarioError> {
    let loaded = load_scenario(&scenario_path(name), &overrides(set)).unwrap();
    soar_scenario::run(&loaded, &RunOptions::default())
}

const SACHS: &str = "sachs-albatross-optimal.ron";
const THESIS: &str = "thesis-albatross-uav-optimal.ron";

/// The period of the reference cycle `request` asks of scenario `name`, from the optimizer
/// directly.
fn reference_period_s(name: &str, request: &CycleRequest) -> f64 {
    let loaded = load_scenario(&scenario_path(name), &[]).unwrap();
    soar_scenario::optimal::reference_cycle(&loaded, request)
        .unwrap()
        .period_s()
}

/// The Sachs reference cycle's period.
fn sachs_period_s() -> f64 {
    reference_period_s(
        SACHS,
        &CycleRequest {
            objective: CycleObjective::MinWind,
            lowest_altitude_m: 1.5,
            wingtip_clearance: false,
            lift_coefficient_max: Some(1.5),
            bank_max_rad: 70f64.to_radians(),
        },
    )
}

/// Flies `name` from the displaced start `set` and checks that it completes at least
/// `min_cycles` captured cycles, each within 10 % of `period_s`; the result, for further checks.
fn rejoins(name: &str, set: &[&str], period_s: f64, min_cycles: usize) -> RunResult {
    let result = run(name, set).unwrap();
    let s = &result.summary;
    assert!(
        matches!(s.end_reason, EndReason::Completed { .. }),
        "{:?}",
        s.end_reason
    );
    assert!(s.cycles.len() >= min_cycles, "{} cycles", s.cycles.len());
    for c in &s.cycles {
        assert!(
            (c.period_s - period_s).abs() < 0.1 * period_s,
            "cycle {} lasted {} s, the optimum {period_s} s",
            c.index,
            c.period_s
        );
    }
    result
}

#[test]
fn a_start_displaced_from_the_cycle_rejoins_it() {
    // 8 m lower, 3 m/s slower and heading 90° off the scenario's start (which is itself not on
    // the cycle): the tracker's phase follows the aircraft, and once captured the cycles have the
    // optimum's period and never go below its 1.5-m floor by more than 0.3 m.
    let result = rejoins(
        SACHS,
        &[
            "initial.altitude_m=12.0",
            "initial.airspeed_mps=13.0",
            "initial.heading_deg=90.0",
        ],
        sachs_period_s(),
        15,
    );
    for c in &result.summary.cycles {
        assert!(
            c.altitude_min_m > 1.2,
            "cycle {}: {} m",
            c.index,
            c.altitude_min_m
        );
    }
}

#[test]
fn a_six_dof_start_displaced_from_the_cycle_rejoins_it() {
    // The thesis' UAV in the thesis' wind, started 7 m lower, 4 m/s slower and heading downwind
    // (the scenario starts upwind): the rigid body, too, is brought onto the cycle by the
    // phase, and once captured every cycle has the optimum's period within 10 %.
    let period = reference_period_s(
        THESIS,
        &CycleRequest {
            objective: CycleObjective::MinWind,
            lowest_altitude_m: 3.048,
            wingtip_clearance: true,
            // The scenario's defaults: 0.1 below the airframe's CL_max of 1.3, 10° below 80°.
            lift_coefficient_max: Some(1.2),
            bank_max_rad: 70f64.to_radians(),
        },
    );
    rejoins(
        THESIS,
        &[
            "initial.altitude_m=8.0",
            "initial.airspeed_mps=16.0",
            "initial.heading_deg=270.0",
        ],
        period,
        20,
    );
}

#[test]
fn a_wind_below_the_cycles_minimum_is_a_build_error_that_says_why() {
    // Sachs' minimum is 8.55 m/s at 10 m; at 7 the optimizer's cycle needs k > 1.
    let error = run(SACHS, &["wind.reference.speed_mps=7.0"]).unwrap_err();
    assert!(
        matches!(error, ScenarioError::NoOptimalCycle { .. }),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(message.contains("model.controller"), "{message}");
    assert!(message.contains("wind.reference.speed_mps"), "{message}");
    assert!(message.contains("8.55"), "{message}");
}

#[test]
fn an_infeasible_floor_is_a_build_error_naming_the_constraint() {
    // A lowest point above the reach of any cycle in this wind: the optimizer refuses it (or
    // does not converge); either way a build error, not a panic.
    let error = run(SACHS, &["model.controller.lowest_altitude_m=300.0"]).unwrap_err();
    let message = error.to_string();
    assert!(message.contains("model.controller"), "{message}");
}

#[test]
fn per_cycle_energy_closes_and_the_cycle_sustains_above_its_minimum() {
    // At 10 m/s (17 % above the minimum) each counted cycle starts where the previous ended,
    // the per-cycle changes add up to the whole change, and no cycle loses more than 2 %.
    let result = run(SACHS, &[]).unwrap();
    let cycles = &result.summary.cycles;
    assert!(cycles.len() >= 20, "{} cycles", cycles.len());
    for pair in cycles.windows(2) {
        assert!(
            (pair[1].energy_air_start_j - pair[0].energy_air_end_j).abs() < 1e-6,
            "cycle {} starts at {} J, cycle {} ended at {} J",
            pair[1].index,
            pair[1].energy_air_start_j,
            pair[0].index,
            pair[0].energy_air_end_j
        );
        assert!((pair[1].start_s - (pair[0].start_s + pair[0].period_s)).abs() < 1e-9);
    }
    let sum: f64 = cycles
        .iter()
        .map(|c| c.energy_air_end_j - c.energy_air_start_j)
        .sum();
    let whole = cycles[cycles.len() - 1].energy_air_end_j - cycles[0].energy_air_start_j;
    assert!((sum - whole).abs() < 1e-6, "{sum} J against {whole} J");
    for c in cycles {
        let change = (c.energy_air_end_j - c.energy_air_start_j) / c.energy_air_start_j;
        assert!(change > -0.02, "cycle {} changed by {change}", c.index);
    }
}

#[test]
fn the_six_dof_tracker_sustains_the_thesis_uav_in_the_thesis_wind() {
    // The thesis' 30 ft/s at 250 ft, 14 s powered start: the tracker captures the cycle and
    // flies at least 20 cycles with the energy of the last within 2 % of the first's, the
    // angle of attack never stalled for the stop's 2 s and the wingtip never on the surface.
    let result = run(THESIS, &[]).unwrap();
    let s = &result.summary;
    assert!(
        matches!(s.end_reason, EndReason::Completed { .. }),
        "{:?}",
        s.end_reason
    );
    assert!(s.cycles.len() >= 20, "{} cycles", s.cycles.len());
    let first = s.cycles[0].energy_air_end_j;
    let last = s.cycles[s.cycles.len() - 1].energy_air_end_j;
    assert!(last > 0.98 * first, "{first} J -> {last} J");
    // Not even a brief stall: the α command's default margin (3° below the stall) covers the
    // overshoot at the slow top of each cycle (about 2°, measured).
    let airframe = soar_aero::load_airframe(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../aircraft-data/albatross-uav.ron"),
    )
    .unwrap();
    let stall_deg = airframe.aero_model().stall_alpha_rad().to_degrees();
    let alpha_max_deg = result
        .trajectory
        .iter()
        .map(|sample| sample.alpha_deg)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        alpha_max_deg < stall_deg,
        "α {alpha_max_deg}° against the stall's {stall_deg}°"
    );
}

#[test]
fn the_six_dof_tracker_flies_the_bottom_of_the_cycle_within_a_metre_of_its_floor() {
    // At 8.1 m/s, 1 % above the 10-ft optimum's minimum wind (8.002 m/s), where the tracker has
    // no energy to spare: its lower wingtip, after capture, stays within 1 m of the optimum's
    // 3.048-m floor and above the surface. Without the rudder's turn coordination the sideslip
    // at the top of each cycle (20°) costs the energy that the tracker makes up by diving
    // lower: its wingtip then passes 1.2 m (docs/thesis-comparison.md).
    let result = run(THESIS, &["wind.reference.speed_mps=8.1"]).unwrap();
    assert!(
        matches!(result.summary.end_reason, EndReason::Completed { .. }),
        "{:?}",
        result.summary.end_reason
    );
    let half_span_m = 0.5 * 3.5052; // aircraft-data/albatross-uav.ron, Table 3.6
    let lowest_wingtip_m = result
        .trajectory
        .iter()
        .filter(|s| s.phase == "track")
        .map(|s| soar_scenario::analysis::wingtip_height_m(s, half_span_m))
        .fold(f64::INFINITY, f64::min);
    assert!(
        lowest_wingtip_m > 3.048 - 1.0,
        "lowest wingtip {lowest_wingtip_m} m against the 3.048-m floor"
    );
}
