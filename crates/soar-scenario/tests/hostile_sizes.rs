//! Issue 32: a run whose size the input alone makes unbounded — a huge finite `duration_s`, an
//! integrator step of 1e-12 s, a sample interval far below the run — is refused at `prepare`
//! with an error naming the field, never an abort on an allocation or a run without end; and a
//! long `duration_s` that a physical event ends early runs, reserving no more than it records.
//! The library path is the one Python's `soar.run` takes (`load_scenario_str`, `prepare`, `fly`).

use std::path::{Path, PathBuf};

use soar_scenario::observer::NoObserver;
use soar_scenario::{EndReason, RunOptions, ScenarioError, load_scenario_str, prepare};

fn path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/test-hostile-sizes.ron")
}

/// A fixed-controls point-mass glide in still air (controller period 0.02 s), with `extra`
/// fields.
fn glide(duration_s: &str, extra: &str) -> String {
    format!(
        r#"Scenario(
    name: "glide",
    airframe: "../aircraft-data/wandering-albatross.ron",
    model: PointMass(controller: Fixed(lift_coefficient: 0.3, bank_rad: 0.0, thrust_n: 0.0)),
    initial: (altitude_m: 20.0, airspeed_mps: 15.0, flight_path_deg: -30.0),
    duration_s: {duration_s},
    {extra}
)"#
    )
}

fn prepared_error(text: &str, options: &RunOptions) -> String {
    let loaded = load_scenario_str(text, &path(), &[]).unwrap();
    match prepare(&loaded, options) {
        Ok(_) => panic!("prepared: {text}"),
        Err(error @ ScenarioError::Invalid { .. }) => error.to_string(),
        Err(other) => panic!("not an invalid-field error: {other}"),
    }
}

#[test]
fn a_huge_duration_is_refused_naming_duration_s() {
    for duration in ["1e7", "1e30", "1.7e308"] {
        let message = prepared_error(&glide(duration, ""), &RunOptions::default());
        assert!(message.contains("field `duration_s`"), "{message}");
        assert!(message.contains("integrator.dt_s = 0.01 s"), "{message}");
        assert!(message.contains("at most 1e8"), "{message}");
        // In the form the user writes numbers, not 10000000 or 0.000000000001.
        assert!(
            message.contains(&format!("duration_s = {duration} s")),
            "{message}"
        );
    }
    // The same through a command's duration override, which is named as such.
    let message = prepared_error(
        &glide("10.0", ""),
        &RunOptions {
            duration_s: Some(1e9),
        },
    );
    assert!(message.contains("--duration"), "{message}");
    // The adaptive integrator: counted in controller instants.
    let adaptive = "integrator: DormandPrince(rtol: 1e-6, atol: 1e-6, dt_initial_s: 0.01, \
                    dt_max_s: 0.1),";
    let message = prepared_error(&glide("1e12", adaptive), &RunOptions::default());
    assert!(
        message.contains("field `duration_s`") && message.contains("controller instants"),
        "{message}"
    );
}

#[test]
fn a_step_of_a_picosecond_is_refused_naming_integrator_dt_s() {
    for integrator in ["Rk4(dt_s: 1e-12)", "Euler(dt_s: 1e-9)"] {
        let message = prepared_error(
            &glide("10.0", &format!("integrator: {integrator},")),
            &RunOptions::default(),
        );
        assert!(message.contains("field `integrator.dt_s`"), "{message}");
        assert!(
            message.contains("per controller period of 0.02 s"),
            "{message}"
        );
    }
    // A small but sane step still runs: 2000 steps per period, 20 000 in the run.
    let loaded =
        load_scenario_str(&glide("0.2", "integrator: Rk4(dt_s: 1e-5),"), &path(), &[]).unwrap();
    let result = prepare(&loaded, &RunOptions::default())
        .unwrap()
        .fly(&mut NoObserver);
    assert_eq!(result.summary.steps, 20_000);
}

#[test]
fn too_many_samples_are_refused_naming_both_fields() {
    // 5e5 s at 0.01-s samples, rounded to the 0.02-s controller period: 2.5e7 samples (5e7 steps).
    let message = prepared_error(
        &glide("5e5", "output: (sample_interval_s: 0.01),"),
        &RunOptions::default(),
    );
    assert!(
        message.contains("field `duration_s`") && message.contains("output.sample_interval_s"),
        "{message}"
    );
    assert!(message.contains("trajectory samples"), "{message}");
}

/// 10⁵ s would have reserved a million samples (about 300 MB) before the first step; the glide
/// meets the ground within seconds and its trajectory holds what it flew.
#[test]
fn a_long_duration_ended_by_the_ground_runs_and_records_what_it_flew() {
    let loaded = load_scenario_str(&glide("1e5", ""), &path(), &[]).unwrap();
    let result = prepare(&loaded, &RunOptions::default())
        .unwrap()
        .fly(&mut NoObserver);
    assert!(
        matches!(result.summary.end_reason, EndReason::GroundContact { time_s } if time_s < 30.0),
        "{:?}",
        result.summary.end_reason
    );
    assert!(result.trajectory.len() < 400, "{}", result.trajectory.len());
    assert!(result.trajectory.capacity() <= 1 << 16);
}
