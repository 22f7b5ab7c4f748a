//! Bad input: invalid problems name the field, obviously infeasible ones the constraint, and
//! nothing panics.

mod common;

use soar_atmosphere::{LinearGradient, LinearGradientSpec, WindModel};
use soar_trajopt::{Objective, Optimizer, SolveOptions, TrajoptError};

#[test]
fn invalid_fields_are_named() {
    let mut p = common::sachs();
    p.aircraft.mass_kg = -1.0;
    match Optimizer::new(p, SolveOptions::default()) {
        Err(TrajoptError::InvalidProblem { field, .. }) => assert_eq!(field, "aircraft.mass_kg"),
        other => panic!("{other:?}"),
    }
    let mut p = common::sachs();
    p.limits.period_min_s = 50.0;
    p.limits.period_max_s = 10.0;
    match Optimizer::new(p, SolveOptions::default()) {
        Err(TrajoptError::InvalidProblem { field, .. }) => {
            assert_eq!(field, "limits.period_min_s");
        }
        other => panic!("{other:?}"),
    }
    let mut p = common::sachs();
    p.wind = WindModel::Sum(vec![]);
    match Optimizer::new(p, SolveOptions::default()) {
        Err(TrajoptError::InvalidProblem { field, .. }) => assert_eq!(field, "wind"),
        other => panic!("{other:?}"),
    }
}

/// A wind without a gradient at any height is refused naming the wind, the user's field.
#[test]
fn a_uniform_wind_is_infeasible_naming_the_wind() {
    use soar_atmosphere::{Uniform, UniformSpec};
    let mut p = common::sachs();
    p.wind = WindModel::Uniform(
        Uniform::new(UniformSpec {
            speed_mps: 10.0,
            from_deg: 270.0,
        })
        .unwrap(),
    );
    match Optimizer::new(p, SolveOptions::default()) {
        Err(TrajoptError::Infeasible { constraint, reason }) => {
            assert_eq!(constraint, "wind");
            assert!(reason.contains("still air"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn floor_above_the_sheared_layer_is_infeasible() {
    let mut p = common::zhao();
    p.wind = WindModel::LinearGradient(
        LinearGradient::new(LinearGradientSpec {
            ground_speed_mps: 0.0,
            gradient_per_s: 0.1,
            top_height_m: 50.0,
            from_deg: 270.0,
        })
        .unwrap(),
    );
    p.limits.floor_height_m = 60.0;
    match Optimizer::new(p, SolveOptions::default()) {
        Err(e @ TrajoptError::Infeasible { .. }) => {
            let TrajoptError::Infeasible { constraint, .. } = &e else {
                unreachable!()
            };
            assert_eq!(constraint, "limits.floor_height_m");
            assert!(e.to_string().contains("sheared layer"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn lift_that_cannot_hold_the_weight_is_infeasible() {
    let mut p = common::sachs();
    p.aircraft.polar.cl_max = 0.01;
    p.limits.airspeed_max_mps = 40.0;
    match Optimizer::new(p, SolveOptions::default()) {
        Err(TrajoptError::Infeasible { constraint, reason }) => {
            assert_eq!(constraint, "aircraft.polar.cl_max");
            assert!(reason.contains("less than the weight"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    let mut p = common::sachs();
    p.limits.load_factor_max = 0.8;
    match Optimizer::new(p, SolveOptions::default()) {
        Err(TrajoptError::Infeasible { constraint, .. }) => {
            assert_eq!(constraint, "limits.load_factor_max");
        }
        other => panic!("{other:?}"),
    }
}

/// A wind far below the albatross' minimum at k = 1: the solver finds no periodic cycle and
/// names the constraint it could not satisfy, without panicking.
#[test]
#[cfg_attr(debug_assertions, ignore = "a full solve: run with --release")]
fn too_weak_a_wind_for_progress_is_infeasible() {
    let mut p = common::sachs();
    p.wind = common::sachs_wind(3.0);
    p.objective = Objective::Progress { bearing_deg: 0.0 };
    match Optimizer::new(p, SolveOptions::default()).unwrap().solve() {
        Err(TrajoptError::Infeasible { constraint, reason }) => {
            eprintln!("infeasible: {constraint}: {reason}");
            assert!(!constraint.is_empty());
            assert!(reason.contains("min-wind"), "{reason}");
        }
        Err(TrajoptError::NotConverged { reason, last }) => {
            assert!(!last.converged, "{reason}");
        }
        other => panic!("{other:?}"),
    }
}
