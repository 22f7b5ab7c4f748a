//! `soar optimize` from the shipped scenario files against the published optima (issue 15):
//! Zhao (2004) / Darby et al. (2011) and Sachs (2005) / Bousquet et al. (2017), each verified by
//! soar-dynamics' forward integration and replayed in soar's own runner.

use std::path::{Path, PathBuf};

use soar_research::optimize::{
    DEFAULT_REPLAY_PERIODS, OptimalReport, OptimizeRequest, family, family_csv, optimize, problem,
    replay, replay_scenario, replay_scenario_text,
};
use soar_research::sweep::ParamRange;
use soar_scenario::load_scenario;
use soar_scenario::overrides::Override;
use soar_scenario::schema::OptimizeObjective;

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn relative_difference(value: f64, published: f64) -> f64 {
    (value - published).abs() / published
}

#[test]
fn zhao_minimum_gradient_from_its_scenario_file() {
    let loaded = load_scenario(&scenario("zhao-glider-linear-gradient.ron"), &[]).unwrap();
    let solution = optimize(&loaded, &OptimizeRequest::default(), None).unwrap();
    let report = OptimalReport::new(&loaded, &solution);
    assert!(report.converged, "{}", report.message);
    assert_eq!(
        report.wind_reference_field.as_deref(),
        Some("wind.gradient_per_s")
    );
    let beta = report.wind_reference_value.unwrap();
    // Published 0.06359 1/s (GPOPS-II and yapss agree); within 0.5 % (issue 15).
    assert!(
        relative_difference(beta, 0.06359) < 0.005,
        "beta = {beta} 1/s against 0.06359"
    );
    // Cycle time about 25 s, load-factor limit active (the references).
    assert!(
        (report.period_s - 25.0).abs() < 1.5,
        "period {} s",
        report.period_s
    );
    assert!((report.load_factor_max - 5.0).abs() < 1e-3);
    assert!(report.altitude_min_m > -1e-6, "CG at or above the ground");
}

#[test]
fn sachs_minimum_reference_wind_and_cycle_shape() {
    let loaded = load_scenario(&scenario("sachs-albatross-log-shear.ron"), &[]).unwrap();
    let solution = optimize(&loaded, &OptimizeRequest::default(), None).unwrap();
    let report = OptimalReport::new(&loaded, &solution);
    assert!(report.converged, "{}", report.message);
    assert_eq!(
        report.wind_reference_field.as_deref(),
        Some("wind.reference.speed_mps")
    );
    let wref = report.wind_reference_value.unwrap();
    // Published about 8.6 m/s at 10 m (Sachs 2005); within 2 % (issue 15).
    assert!(relative_difference(wref, 8.6) < 0.02, "Wref = {wref} m/s");
    // The published optimal cycle (Bousquet et al. 2017, Table S1): within 5 %.
    let swing = report.altitude_max_m - report.altitude_min_m;
    for (name, value, published) in [
        ("period", report.period_s, 7.2),
        ("height swing", swing, 19.2),
        ("peak airspeed", report.airspeed_max_mps, 21.5),
    ] {
        assert!(
            relative_difference(value, published) < 0.05,
            "{name}: {value} against {published}"
        );
    }
    assert!(
        (report.altitude_min_m - 1.5).abs() < 1e-3,
        "lowest point 1.5 m"
    );
}

/// optimal.ron for `loaded`'s optimum, written at `name` in the temporary folder, and its
/// replay.
fn replayed(
    loaded: &soar_scenario::LoadedScenario,
    request: &OptimizeRequest,
    name: &str,
) -> (
    soar_trajopt::Solution,
    String,
    soar_scenario::RunResult,
    soar_research::optimize::ReplayClosure,
) {
    let solution = optimize(loaded, request, None).unwrap();
    let dir = std::env::temp_dir().join(format!("soar-replay-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("optimal.ron");
    let problem = problem(loaded, request).unwrap();
    let scenario = replay_scenario(loaded, &problem, &solution, DEFAULT_REPLAY_PERIODS, &path);
    let text = replay_scenario_text(loaded, &scenario).unwrap();
    let (_, result, closure) = replay(&text, &path, solution.period_s).unwrap();
    (solution, text, result, closure)
}

#[test]
fn the_optimum_replays_in_soars_runner_and_is_sustained() {
    let loaded = load_scenario(&scenario("sachs-albatross-log-shear.ron"), &[]).unwrap();
    let (solution, text, result, closure) = replayed(&loaded, &OptimizeRequest::default(), "sachs");
    assert_eq!(closure.end_reason, "completed");
    // Six periods tracked in closed loop: long enough for the summary's sustained test (four
    // complete cycles), and the optimum is flown to within the optimizer's closure tolerances
    // (1 % of the swing + 0.1 m in height, 1 % of the mean airspeed) after one.
    let periods = f64::from(DEFAULT_REPLAY_PERIODS);
    assert!((result.summary.sim_time_s - periods * solution.period_s).abs() < 0.05);
    assert!(closure.sustained, "{}", result.summary.sustained_reason);
    assert!(closure.height_m < 0.3, "{closure:?}");
    assert!(closure.airspeed_mps < 0.15, "{closure:?}");
    // Portable: the airframe relative to optimal.ron, no absolute path of this machine.
    assert!(text.contains("airframe: \"../"), "{text}");
}

/// The user's `--set` is the problem solved and the problem written: with the wind turned to
/// blow from the east, optimal.ron holds that wind, its replay closes, and the crosswind of the
/// optimum and of its replay have the same sign (issue 28).
#[test]
fn overrides_reach_optimal_ron_and_crosswind_has_one_sign() {
    let set = |s: &str| s.parse::<Override>().unwrap();
    let loaded = load_scenario(
        &scenario("sachs-albatross-log-shear.ron"),
        &[set("wind.from_deg=90.0")],
    )
    .unwrap();
    let request = OptimizeRequest {
        objective: Some(OptimizeObjective::Crosswind),
        ..OptimizeRequest::default()
    };
    let (solution, text, result, closure) = replayed(&loaded, &request, "crosswind");
    assert!(text.contains("from_deg: 90.0"), "{text}");
    assert_eq!(closure.end_reason, "completed");
    assert!(
        solution.net_crosswind_mps > 1.0,
        "{}",
        solution.net_crosswind_mps
    );
    let replay_crosswind = result.summary.net_crosswind_mps.unwrap();
    assert!(
        replay_crosswind > 0.5 * solution.net_crosswind_mps,
        "optimum {} m/s, replay {replay_crosswind} m/s",
        solution.net_crosswind_mps
    );
}

/// The file's own problem: an `OptimalCycle` tracker's floor (10 ft), wingtip clearance, bank
/// and lift limits, not the stop conditions — the thesis' 10-ft cycle, 8.00 m/s at 250 ft
/// (docs/thesis-comparison.md), where the floor at the ground gives 5.11 m/s.
#[test]
fn a_tracker_scenario_is_optimized_for_the_trackers_cycle() {
    let loaded = load_scenario(&scenario("thesis-albatross-uav-optimal.ron"), &[]).unwrap();
    let solution = optimize(&loaded, &OptimizeRequest::default(), None).unwrap();
    let report = OptimalReport::new(&loaded, &solution);
    let wind = report.wind_reference_value.unwrap();
    assert!((wind - 8.00).abs() < 0.05, "{wind} m/s");
    // The lower wingtip on the 10-ft floor: the centre of gravity at or above it.
    assert!(
        report.altitude_min_m > 3.048 - 1e-3,
        "{}",
        report.altitude_min_m
    );
}

/// The problems that hung or failed in issue 28: a floor at the ground (Barnes' upwind
/// scenario, cold, wingtip constraint on) and the thesis UAV with a 3-ft floor on its centre
/// of gravity.
#[test]
fn floors_at_the_ground_converge() {
    let set = |s: &str| s.parse::<Override>().unwrap();
    let loaded = load_scenario(&scenario("barnes-albatross-snaking-upwind.ron"), &[]).unwrap();
    assert!(loaded.scenario.stop.wingtip_contact);
    assert_eq!(loaded.scenario.stop.ground_height_m, 0.0);
    let solution = optimize(&loaded, &OptimizeRequest::default(), None).unwrap();
    assert!(solution.converged, "{}", solution.message);
    let loaded = load_scenario(
        &scenario("thesis-albatross-uav-log-shear.ron"),
        &[
            set("stop.ground_height_m=0.9144"),
            set("stop.wingtip_contact=false"),
            set("stop.max_load_factor=5.0"),
        ],
    )
    .unwrap();
    let solution = optimize(&loaded, &OptimizeRequest::default(), None).unwrap();
    assert!(solution.converged, "{}", solution.message);
    assert!((solution.altitude_min_m - 0.9144).abs() < 1e-3);
}

/// A period below the airframe's own time scale is refused, naming the field; so are a
/// non-finite bound and a mesh the refinement cannot use.
#[test]
fn ill_posed_problems_are_refused_naming_the_field() {
    let set = |s: &str| s.parse::<Override>().unwrap();
    for (override_, field) in [
        ("optimize.period_min_s=1e-9", "period_min_s"),
        ("optimize.load_factor_min=NaN", "optimize.load_factor_min"),
    ] {
        let loaded = load_scenario(
            &scenario("sachs-albatross-log-shear.ron"),
            &[set(override_)],
        )
        .unwrap();
        let error = optimize(&loaded, &OptimizeRequest::default(), None).unwrap_err();
        assert!(error.is_input_error(), "{error}");
        assert!(error.to_string().contains(field), "{error}");
    }
    let loaded = load_scenario(&scenario("sachs-albatross-log-shear.ron"), &[]).unwrap();
    let request = OptimizeRequest {
        initial_intervals: Some(200),
        ..OptimizeRequest::default()
    };
    let error = optimize(&loaded, &request, None).unwrap_err();
    assert!(error.is_input_error(), "{error}");
    assert!(error.to_string().contains("initial_intervals"), "{error}");
}

/// A misspelt `--param` path is the user's error before any solve: the family is refused as a
/// whole (an `Err`), not solved member by member into per-member failures.
#[test]
fn a_family_with_a_misspelt_path_is_refused_before_solving() {
    let range: ParamRange = "stop.ground_heigth_m=1.5..2.5:1.0".parse().unwrap();
    let error = family(
        &scenario("sachs-albatross-log-shear.ron"),
        &[],
        &range,
        &OptimizeRequest::default(),
        &mut |_| {},
    )
    .unwrap_err();
    assert!(error.to_string().contains("ground_heigth_m"), "{error}");
}

#[test]
fn an_infeasible_problem_names_the_binding_constraint_and_its_scenario_field() {
    // Zhao's glider with its floor above the top of the linear gradient: no shear to soar on.
    let set = |s: &str| s.parse::<Override>().unwrap();
    let loaded = load_scenario(
        &scenario("zhao-glider-linear-gradient.ron"),
        &[
            set("wind.top_height_m=50.0"),
            set("stop.ground_height_m=60.0"),
        ],
    )
    .unwrap();
    let error = optimize(&loaded, &OptimizeRequest::default(), None).unwrap_err();
    assert!(error.is_input_error(), "{error}");
    let message = error.to_string();
    assert!(message.contains("infeasible"), "{message}");
    assert!(message.contains("stop.ground_height_m"), "{message}");
    // Lift that cannot carry the weight names the airframe's polar.
    let loaded = load_scenario(
        &scenario("sachs-albatross-log-shear.ron"),
        &[set("optimize.airspeed_max_mps=1.0")],
    )
    .unwrap();
    let message = optimize(&loaded, &OptimizeRequest::default(), None)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("cl_max") && message.contains("polar"),
        "{message}"
    );
}

#[test]
fn upwind_progress_is_refused_in_a_wind_without_direction() {
    let set = |s: &str| s.parse::<Override>().unwrap();
    let loaded = load_scenario(
        &scenario("sachs-albatross-log-shear.ron"),
        &[set("wind=Still")],
    )
    .unwrap();
    let request = OptimizeRequest {
        objective: Some(OptimizeObjective::Upwind),
        ..OptimizeRequest::default()
    };
    let error = optimize(&loaded, &request, None).unwrap_err().to_string();
    assert!(error.contains("wind"), "{error}");
}

#[test]
fn a_family_warm_starts_and_the_minimum_wind_grows_with_the_floor() {
    let range: ParamRange = "stop.ground_height_m=1.5..2.5:1.0".parse().unwrap();
    let members = family(
        &scenario("sachs-albatross-log-shear.ron"),
        &[],
        &range,
        &OptimizeRequest::default(),
        &mut |_| {},
    )
    .unwrap();
    let winds: Vec<f64> = members
        .iter()
        .map(|m| m.outcome.as_ref().unwrap().wind_reference_value.unwrap())
        .collect();
    assert_eq!(winds.len(), 2);
    assert!(
        winds[1] > winds[0],
        "a higher floor needs more wind: {winds:?}"
    );
    let csv = family_csv(&range.path, &members);
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("stop.ground_height_m,objective,converged,wind_scale"));
    assert_eq!(csv.lines().count(), 3);
}

/// A progress objective in a wind weaker than any cycle's minimum is proven infeasible — the
/// min-wind problem of the same limits needs more wind — and named as the wind (exit 3); a
/// closed track with a progress objective is refused as meaningless.
#[test]
fn too_weak_a_wind_is_proven_infeasible_and_a_closed_progress_refused() {
    let set = |s: &str| s.parse::<Override>().unwrap();
    let loaded = load_scenario(
        &scenario("sachs-albatross-log-shear.ron"),
        &[set("wind.reference.speed_mps=5.0")],
    )
    .unwrap();
    let request = OptimizeRequest {
        objective: Some(OptimizeObjective::Upwind),
        ..OptimizeRequest::default()
    };
    let error = optimize(&loaded, &request, None).unwrap_err();
    assert!(error.is_input_error(), "{error}");
    let message = error.to_string();
    assert!(
        message.contains("infeasible") && message.contains("wind.reference.speed_mps"),
        "{message}"
    );
    let loaded = load_scenario(&scenario("zhao-glider-linear-gradient.ron"), &[]).unwrap();
    let error = optimize(&loaded, &request, None).unwrap_err();
    assert!(error.is_input_error(), "{error}");
    assert!(error.to_string().contains("optimize.closed"), "{error}");
}
