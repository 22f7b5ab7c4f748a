//! The point-mass `DynamicSoaring()` cycle with every default on the wandering albatross in
//! Sachs' log shear (`scenarios/sachs-albatross-dynamic-soaring.ron`), run as the CLI runs it.
//!
//! Measured with the shipped file (soar min-wind, 20 cycles): the weakest reference wind it
//! sustains is 15.7 m/s at 10 m; at 18 m/s the CG bottoms at 2.7 m, the lower wingtip at 1.2 m,
//! and the cycle gains about 16 J per cycle. The margins below leave room for small tuning
//! changes but not for a cycle that sinks into the surface.

use std::path::{Path, PathBuf};

use soar_scenario::overrides::Override;
use soar_scenario::{EndReason, RunOptions, RunResult, load_scenario};

const SCENARIO: &str = "sachs-albatross-dynamic-soaring.ron";
/// Half the albatross' span, m (Sachs 2005: 3.306 m), for the lower wingtip.
const HALF_SPAN_M: f64 = 0.5 * 3.306;

fn scenario_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(SCENARIO)
}

fn run_at(wind_mps: f64) -> RunResult {
    let set: Override = format!("wind.reference.speed_mps={wind_mps}")
        .parse()
        .unwrap();
    let loaded = load_scenario(&scenario_path(), &[set]).unwrap();
    soar_scenario::run(&loaded, &RunOptions::default()).unwrap()
}

/// The lowest CG height and the lowest wingtip height after the first 20 s (the start from
/// 20 m is not part of the cycle), m.
fn lowest_m(result: &RunResult) -> (f64, f64) {
    let cycling = result.trajectory.iter().filter(|s| s.t_s > 20.0);
    cycling.fold((f64::INFINITY, f64::INFINITY), |(cg, tip), s| {
        let (roll, pitch) = (s.roll_deg.to_radians(), s.pitch_deg.to_radians());
        let wingtip = s.altitude_m - HALF_SPAN_M * (roll.sin() * pitch.cos()).abs();
        (cg.min(s.altitude_m), tip.min(wingtip))
    })
}

#[test]
fn the_defaults_sustain_twenty_cycles_clear_of_the_surface() {
    let result = run_at(18.0);
    let summary = &result.summary;
    assert!(
        matches!(summary.end_reason, EndReason::Completed { .. }),
        "{:?}",
        summary.end_reason
    );
    assert!(
        summary.cycles.len() >= 20,
        "{} cycles",
        summary.cycles.len()
    );
    assert!(summary.sustained, "{}", summary.sustained_reason);
    let (cg, tip) = lowest_m(&result);
    // Measured 2.69 m and 1.19 m: the 10-ft bottom (3.05 m) undershot by 0.4 m at most.
    assert!(cg > 2.0, "the CG bottoms at {cg:.2} m");
    assert!(tip > 0.8, "the lower wingtip bottoms at {tip:.2} m");
}

#[test]
fn energy_per_cycle_is_not_negative_above_the_threshold() {
    // 18 m/s is 15 % above the measured 15.7 m/s threshold. Cycles 5 on: after the start.
    let result = run_at(18.0);
    let cycles = &result.summary.cycles[4..];
    let gain_j = (cycles[cycles.len() - 1].energy_air_end_j - cycles[0].energy_air_start_j)
        / cycles.len() as f64;
    assert!(gain_j >= 0.0, "{gain_j:.1} J per cycle");
}

#[test]
fn the_defaults_fly_a_range_of_winds_and_fail_below_the_threshold() {
    for wind in [16.0, 22.0, 30.0] {
        let result = run_at(wind);
        assert!(
            matches!(result.summary.end_reason, EndReason::Completed { .. }),
            "{wind} m/s: {:?}",
            result.summary.end_reason
        );
        let (cg, _) = lowest_m(&result);
        assert!(cg > 2.0, "{wind} m/s: the CG bottoms at {cg:.2} m");
    }
    // Well below the threshold the cycle cannot pay for itself: it ends on the surface.
    let weak = run_at(10.0);
    assert!(
        !weak.summary.sustained,
        "10 m/s sustained: {}",
        weak.summary.sustained_reason
    );
}
