//! `soar_research::periodic` and the talk's scheduled cycles it closes
//! (`scenarios/barnes-albatross-snaking-*.ron`).

use std::path::{Path, PathBuf};

use soar_research::periodic::{PeriodicOptions, close_scheduled_cycle};
use soar_scenario::overrides::Override;
use soar_scenario::{EndReason, LoadedScenario, RunOptions, load_scenario};

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn load(name: &str, overrides: &[&str]) -> LoadedScenario {
    let overrides: Vec<Override> = overrides.iter().map(|o| o.parse().unwrap()).collect();
    load_scenario(&scenario_path(name), &overrides).unwrap()
}

const SNAKING: [&str; 3] = [
    "barnes-albatross-snaking-upwind.ron",
    "barnes-albatross-snaking-downwind.ron",
    "barnes-albatross-snaking-crosswind.ron",
];

// Started 0.4 m too high and 0.01 rad too steep, Newton finds the shipped cycle again: the start
// height to 1e-4 m and the flight-path mean to 1e-6 rad (the residual tolerance is 1e-6 m and
// m/s; the fixed point moves by that over the Jacobian's ~0.1-10 scale), and the cycle it returns
// really closes: one cycle flown from it changes height and airspeed by less than 1e-5.
#[test]
fn newton_recovers_the_shipped_crosswind_cycle_from_a_perturbed_start() {
    let name = "barnes-albatross-snaking-crosswind.ron";
    let shipped = load(name, &[]);
    let h_shipped = shipped.scenario.initial.altitude_m;
    let soar_scenario::schema::ModelSpec::PointMass {
        controller: soar_guidance::PointMassControllerSpec::Scheduled(config),
    } = &shipped.scenario.model
    else {
        panic!("a scheduled point-mass scenario")
    };
    let mean_shipped = config.flight_path.mean_rad;
    let perturbed = load(
        name,
        &[
            &format!("initial.altitude_m={}", h_shipped + 0.4),
            &format!(
                "model.controller.flight_path.mean_rad={}",
                mean_shipped + 0.01
            ),
        ],
    );
    let cycle = close_scheduled_cycle(&perturbed, &PeriodicOptions::default()).unwrap();
    assert!(cycle.iterations >= 1);
    assert!(
        (cycle.initial_altitude_m - h_shipped).abs() < 1e-4,
        "{} vs {h_shipped}",
        cycle.initial_altitude_m
    );
    assert!(
        (cycle.flight_path_mean_rad - mean_shipped).abs() < 1e-6,
        "{} vs {mean_shipped}",
        cycle.flight_path_mean_rad
    );

    let sets: Vec<String> = cycle.overrides();
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let closed = load(name, &sets);
    let one = soar_scenario::run(
        &closed,
        &RunOptions {
            duration_s: Some(cycle.period_s),
        },
    )
    .unwrap();
    let (first, last) = (&one.trajectory[0], one.trajectory.last().unwrap());
    assert!((last.altitude_m - first.altitude_m).abs() < 1e-5);
    assert!((last.airspeed_mps - first.airspeed_mps).abs() < 1e-5);
}

// Every shipped snaking cycle is closed as shipped (re-deriving it changes nothing beyond the
// tolerance) and flies its twenty cycles sustained, its air-relative energy per cycle within 1 J
// of zero (0.05 % of its ~2 kJ), the wingtip clear of the water and under the 4-g stop.
#[test]
fn the_shipped_snaking_cycles_are_closed_and_sustained() {
    for name in SNAKING {
        let loaded = load(name, &[]);
        let cycle = close_scheduled_cycle(
            &loaded,
            &PeriodicOptions {
                check_cycles: 1,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(cycle.closed, "{name}: {:?}", cycle.not_closed_reason);
        assert!(
            (cycle.initial_altitude_m - loaded.scenario.initial.altitude_m).abs() < 1e-4,
            "{name}: shipped start is not the closed one ({} m)",
            cycle.initial_altitude_m
        );
        let result = soar_scenario::run(&loaded, &RunOptions::default()).unwrap();
        let s = &result.summary;
        assert!(s.end_reason.is_completed(), "{name}");
        assert!(s.sustained, "{name}");
        assert!(s.cycles.len() >= 19, "{name}: {} cycles", s.cycles.len());
        let gain = s.energy_gain_per_cycle_j.unwrap();
        assert!(gain.abs() < 1.0, "{name}: {gain} J per cycle");
        assert!(s.max_load_factor < 4.0, "{name}");
    }
}

// The downwind cycle travels downwind faster than the wind it flies in (the talk: "the albatross
// travels overall downwind faster than the wind"; the profile blows 10.8-15.4 m/s between 1 and
// 12 m), the crosswind one mostly across it.
#[test]
fn the_downwind_cycle_outruns_the_wind_and_the_crosswind_one_crosses_it() {
    let down = soar_scenario::run(
        &load("barnes-albatross-snaking-downwind.ron", &[]),
        &RunOptions::default(),
    )
    .unwrap();
    let downwind_mps = -down.summary.net_upwind_mps.unwrap();
    assert!(downwind_mps > 15.4, "{downwind_mps}");
    let cross = soar_scenario::run(
        &load("barnes-albatross-snaking-crosswind.ron", &[]),
        &RunOptions::default(),
    )
    .unwrap();
    let across = cross.summary.net_crosswind_mps.unwrap().abs();
    let along = cross.summary.net_upwind_mps.unwrap().abs();
    assert!(across > along, "{across} across, {along} along");
}

#[test]
fn refuses_a_scenario_without_a_scheduled_point_mass() {
    let loaded = load("thesis-albatross-uav-log-shear.ron", &[]);
    let error = close_scheduled_cycle(&loaded, &PeriodicOptions::default()).unwrap_err();
    let text = error.to_string();
    assert!(text.contains("`model`") || text.contains("model"), "{text}");
    assert!(text.contains("Scheduled"), "{text}");
}

// A bank schedule (γ(τ), φ(τ)): the heading is a third residual, closed by the bank's mean. The
// shipped crosswind cycle's heading schedule replaced by a bank schedule fitted to the bank it
// flies (least squares over one cycle, 0.11 rad rms: close to, but not, a closed cycle); Newton
// closes height, airspeed and heading to the 1e-6 tolerance, and the return map really closes:
// one cycle flown from its overrides changes height, airspeed and heading by less than 1e-5 (m,
// m/s, rad), and the closed ψ(0) is the scenario's own (it sets the travel direction). But the
// airframe cannot fly it: the schedule needs CL 2.24 on a polar that ends at 1.5 (issue 14 item
// 3: `soar periodic` used to call it closed), so it is not called closed, and the scenario's own
// run ends with the lift limit at t = 2.80 s; the closure is checked with the limit flagged.
#[test]
fn newton_closes_the_heading_of_a_bank_schedule_with_the_bank_mean() {
    let name = "barnes-albatross-snaking-crosswind.ron";
    let bank = [
        "model.controller.lateral=Bank(mean_rad: 0.0496, amplitude_rad: 1.0971, sin2_adder_rad: 0.2803, phase_cycles: -0.337)",
    ];
    let start = load(name, &bank);
    let heading_deg = start.scenario.initial.heading_deg;
    let cycle = close_scheduled_cycle(&start, &PeriodicOptions::default()).unwrap();
    assert!(cycle.iterations >= 1);
    let residual_heading_rad = cycle.residual_heading_rad.unwrap();
    assert!(residual_heading_rad.abs() < 1e-6, "{residual_heading_rad}");
    let bank_mean_rad = cycle.bank_mean_rad.unwrap();
    assert!(
        (bank_mean_rad - 0.0496).abs() > 1e-3,
        "the fitted mean does not close the heading by itself: {bank_mean_rad}"
    );
    assert_eq!(cycle.initial_heading_deg, heading_deg);
    assert!(!cycle.closed);
    assert!(
        (cycle.lift_coefficient_max - 2.24).abs() < 0.01,
        "{}",
        cycle.lift_coefficient_max
    );
    let reason = cycle.not_closed_reason.clone().unwrap();
    assert!(
        reason.contains("beyond the polar's range -0.5..=1.5"),
        "{reason}"
    );

    let mut sets: Vec<String> = bank.iter().map(|s| (*s).to_owned()).collect();
    sets.extend(cycle.overrides());
    let as_set = load(name, &sets.iter().map(String::as_str).collect::<Vec<_>>());
    let ended = soar_scenario::run(&as_set, &RunOptions::default()).unwrap();
    assert!(
        matches!(ended.summary.end_reason, EndReason::LiftLimit { limit, .. } if limit == 1.5),
        "{:?}",
        ended.summary.end_reason
    );
    sets.push("stop.lift_limit=Flag".to_owned());
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let closed = load(name, &sets);
    let one = soar_scenario::run(
        &closed,
        &RunOptions {
            duration_s: Some(cycle.period_s),
        },
    )
    .unwrap();
    let (first, last) = (&one.trajectory[0], one.trajectory.last().unwrap());
    assert!((last.altitude_m - first.altitude_m).abs() < 1e-5);
    assert!((last.airspeed_mps - first.airspeed_mps).abs() < 1e-5);
    let turned_rad = soar_guidance::wrap_pi((last.heading_deg - first.heading_deg).to_radians());
    assert!(turned_rad.abs() < 1e-5, "{turned_rad}");
}

// The snaking-upwind cycle (a bank schedule in the talk's SAE profile) makes net progress
// upwind, flying its twenty cycles with the wingtip stop on (completed: no contact), under the
// 4-g stop, its lift coefficient (the trajectory's, the one the inverse mode solves for) at most
// 1.46, under the polar's CL_max of 1.5, and its air-relative energy closed per cycle (the
// closure itself: the sustained test above).
#[test]
fn the_upwind_cycle_makes_net_upwind_progress_clear_of_the_water_under_cl_max() {
    let loaded = load("barnes-albatross-snaking-upwind.ron", &[]);
    assert!(loaded.scenario.stop.wingtip_contact);
    let result = soar_scenario::run(&loaded, &RunOptions::default()).unwrap();
    let s = &result.summary;
    assert!(s.end_reason.is_completed());
    let upwind_mps = s.net_upwind_mps.unwrap();
    assert!(upwind_mps > 0.5, "{upwind_mps} m/s upwind");
    assert!(s.max_load_factor < 4.0, "{}", s.max_load_factor);
    assert!(s.lift_coefficient_max <= 1.46, "{}", s.lift_coefficient_max);
    for sample in &result.trajectory {
        assert!(
            sample.lift_coefficient <= s.lift_coefficient_max,
            "CL {} at t = {} s",
            sample.lift_coefficient,
            sample.t_s
        );
    }
}

/// A Zhao-style loop in a linear shear: the wandering albatross turning one full circle per
/// 12-s cycle (ψ(τ) = 2πτ from upwind), climbing while it heads upwind and diving downwind
/// (γ = m + 0.25·sin 2π(τ + ¼)), in a wind that grows 0.4 m/s per metre of height from calm at
/// the surface. Written here, beside the shipped scenarios so that the airframe resolves.
const LINEAR_LOOP: &str = r#"Scenario(
    name: "zhao-linear-loop",
    airframe: "../aircraft-data/wandering-albatross.ron",
    wind: LinearGradient(ground_speed_mps: 0.0, gradient_per_s: 0.4, top_height_m: 1000.0, from_deg: 0.0),
    model: PointMass(controller: Scheduled(
        cycle_period_s: 12.0,
        flight_path: (mean_rad: 0.0, amplitude_rad: 0.25, phase_cycles: 0.25),
        lateral: Heading(turns_per_cycle: 1.0),
    )),
    initial: (altitude_m: 30.0, airspeed_mps: 20.0),
    duration_s: 12.0,
    stop: (stall_duration_s: None, max_load_factor: 4.0),
)"#;

fn linear_loop() -> LoadedScenario {
    let path = scenario_path("test-zhao-linear-loop.ron");
    soar_scenario::load_scenario_str(LINEAR_LOOP, &path, &[]).unwrap()
}

// Item 6 of issue 14: in a linear gradient every height sees the same gradient, so the start
// height cannot close the cycle (only the density's 1e-4-per-metre change reaches the return
// map): Newton on (h, m_γ) fails. On (V, m_γ) it closes height and airspeed to the 1e-6
// tolerance, within the polar and the 4-g stop, and the cycle really closes: one cycle flown from
// the printed overrides changes height and airspeed by less than 1e-5 (m, m/s).
#[test]
fn a_linear_gradient_loop_closes_on_the_airspeed_not_the_height() {
    use soar_research::periodic::CloseOn;
    let loaded = linear_loop();
    let by_height = close_scheduled_cycle(&loaded, &PeriodicOptions::default());
    assert!(
        by_height.as_ref().is_ok_and(|c| !c.closed) || by_height.is_err(),
        "{by_height:?}"
    );
    let cycle = close_scheduled_cycle(
        &loaded,
        &PeriodicOptions {
            close_on: CloseOn::Airspeed,
            check_cycles: 2,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(cycle.closed, "{:?}", cycle.not_closed_reason);
    assert_eq!(cycle.closed_on, CloseOn::Airspeed);
    assert_eq!(cycle.initial_altitude_m, 30.0);
    assert!(cycle.residual_height_m.abs() < 1e-6);
    assert!(cycle.residual_airspeed_mps.abs() < 1e-6);
    assert!(cycle.lift_coefficient_max <= 1.5);
    let sets = cycle.overrides();
    assert!(sets.iter().any(|s| s.starts_with("initial.airspeed_mps=")));
    let overrides: Vec<Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    let closed = soar_scenario::load_scenario_str(LINEAR_LOOP, &loaded.path, &overrides).unwrap();
    let one = soar_scenario::run(&closed, &RunOptions::default()).unwrap();
    let (first, last) = (&one.trajectory[0], one.trajectory.last().unwrap());
    assert!((last.altitude_m - first.altitude_m).abs() < 1e-5);
    assert!((last.airspeed_mps - first.airspeed_mps).abs() < 1e-5);
}

// Item 3 of issue 14: a cycle whose return map closes but that passes a limit is not called
// closed. The shipped crosswind cycle with its load-factor stop lowered to 1.2 g is such a
// cycle: Newton closes it exactly as before (trial and closed cycles fly without the stop), and
// the result names the limit.
#[test]
fn a_cycle_beyond_the_polar_is_not_called_closed() {
    let loaded = load(
        "barnes-albatross-snaking-crosswind.ron",
        &["stop.max_load_factor=1.2"],
    );
    let cycle = close_scheduled_cycle(
        &loaded,
        &PeriodicOptions {
            check_cycles: 1,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(!cycle.closed);
    let reason = cycle.not_closed_reason.unwrap();
    assert!(reason.contains("stop.max_load_factor 1.2"), "{reason}");
    assert!(cycle.max_load_factor > 1.2);
}

/// Issue 32: a closure tolerance below one cycle's round-off is refused by name, not blamed on
/// the scenario after thirty Newton iterations.
#[test]
fn a_tolerance_below_round_off_is_refused_by_name() {
    let loaded = load(SNAKING[0], &[]);
    for tolerance in [1e-300, 0.0, f64::NAN] {
        let error = close_scheduled_cycle(
            &loaded,
            &PeriodicOptions {
                tolerance,
                ..Default::default()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(error.contains("field `--tolerance`"), "{error}");
    }
}

/// Issue 32: the drift check's cycle count is capped, named as the command's `--cycles`, before
/// anything flies (before: `--cycles 4000000000` asked for a run of four billion periods).
#[test]
fn the_drift_checks_cycle_count_is_capped_by_name() {
    let loaded = load(SNAKING[0], &[]);
    for cycles in [0, soar_research::periodic::MAX_CHECK_CYCLES + 1, u32::MAX] {
        let error = close_scheduled_cycle(
            &loaded,
            &PeriodicOptions {
                check_cycles: cycles,
                ..Default::default()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            error.contains("field `--cycles`") && error.contains(&format!("found {cycles}")),
            "{error}"
        );
    }
}
