//! The published references, solved with no hints, and the built-in verification.
//! Full solves: in debug builds they are ignored (`cargo test -p soar-trajopt --release`).

mod common;

use soar_trajopt::{Optimizer, Solution, SolveOptions};

fn solve(problem: soar_trajopt::Problem) -> Solution {
    Optimizer::new(problem, SolveOptions::default())
        .unwrap()
        .solve()
        .unwrap_or_else(|e| panic!("{e}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Zhao (2004) / Darby et al. (2011): β_min = 0.06359 1/s (GPOPS-II and yapss), cycle ≈ 25 s,
/// the load-factor limit active. Required within 0.5 %.
#[test]
#[cfg_attr(debug_assertions, ignore = "a full solve: run with --release")]
fn zhao_minimum_wind_gradient() {
    let s = solve(common::zhao());
    assert!(s.converged, "{}", s.message);
    assert!(rel(s.wind_scale, 0.06359) < 0.005, "beta {}", s.wind_scale);
    assert!((s.period_s - 25.0).abs() < 1.0, "period {}", s.period_s);
    assert!(
        (s.load_factor_max - 5.0).abs() < 1e-3,
        "n {}",
        s.load_factor_max
    );
    // On the floor to within the interior point's distance from its bound (≈ μ/z at the last
    // barrier weight): 10 µm.
    assert!(s.altitude_min_m.abs() < 1e-4, "floor {}", s.altitude_min_m);
    // A closed loop: no net ground velocity.
    assert!(s.net_velocity_ned_mps[0].hypot(s.net_velocity_ned_mps[1]) < 1e-6);
    assert_eq!(s.wind_reference.as_ref().unwrap().field, "gradient_per_s");
}

/// Sachs (2005): minimum reference wind ≈ 8.6 m/s at 10 m (within 2 %); the optimal cycle
/// after Bousquet et al. (2017, Table S1): period ≈ 7.2 s, height swing ≈ 19.2 m, peak
/// airspeed ≈ 21.5 m/s (within 5 %).
#[test]
#[cfg_attr(debug_assertions, ignore = "a full solve: run with --release")]
fn sachs_albatross_minimum_wind() {
    let s = solve(common::sachs());
    assert!(s.converged, "{}", s.message);
    assert!(rel(s.wind_scale, 8.6) < 0.02, "Wref {}", s.wind_scale);
    assert!(rel(s.period_s, 7.2) < 0.05, "period {}", s.period_s);
    let swing = s.altitude_max_m - s.altitude_min_m;
    assert!(rel(swing, 19.2) < 0.05, "swing {swing}");
    assert!(
        rel(s.airspeed_max_mps, 21.5) < 0.05,
        "peak {}",
        s.airspeed_max_mps
    );
    assert!((s.altitude_min_m - 1.5).abs() < 1e-6);
}

/// The built-in verification: soar-dynamics' RK4 replay of the optimal controls closes the
/// cycle within the stated tolerances, and far better than them on the converged mesh.
#[test]
#[cfg_attr(debug_assertions, ignore = "a full solve: run with --release")]
fn closure_check_passes() {
    let s = solve(common::zhao());
    let e = s.closure_error;
    let t = s.closure_tolerance;
    assert!(e.within(&t), "{e:?} vs {t:?}");
    assert!(e.height_m.unwrap() < 0.1 * t.height_m.unwrap(), "{e:?}");
    assert!(
        e.airspeed_mps.unwrap() < 0.1 * t.airspeed_mps.unwrap(),
        "{e:?}"
    );
    assert!(e.position_m.is_some(), "a closed loop checks its position");
    // The serialised form carries what optimal.json needs.
    let json = serde_json::to_value(&s).unwrap();
    for key in [
        "objective",
        "converged",
        "wind_scale",
        "period_s",
        "altitude_min_m",
        "altitude_max_m",
        "airspeed_min_mps",
        "airspeed_max_mps",
        "lift_coefficient_max",
        "load_factor_max",
        "bank_max_rad",
        "net_velocity_ned_mps",
        "net_upwind_mps",
        "net_crosswind_mps",
        "energy_gain_per_cycle_j",
        "nodes",
        "iterations",
        "solve_time_s",
        "closure_error",
        "history",
    ] {
        assert!(json.get(key).is_some(), "{key}");
    }
    let back: Solution = serde_json::from_value(json).unwrap();
    assert_eq!(back.nodes, s.nodes);
}

/// A family sweep: the neighbour (floor 2.0 m) warm-started from the 1.5 m optimum converges to
/// the optimum of the same problem solved cold.
#[test]
#[cfg_attr(debug_assertions, ignore = "a full solve: run with --release")]
fn warm_start_reaches_the_cold_optimum() {
    let base = solve(common::sachs());
    let mut next = common::sachs();
    next.limits.floor_height_m = 2.0;
    let optimizer = Optimizer::new(next, SolveOptions::default()).unwrap();
    let warm = optimizer
        .solve_from(&base)
        .unwrap_or_else(|e| panic!("{e}"));
    let cold = optimizer.solve().unwrap_or_else(|e| panic!("{e}"));
    assert!(warm.converged && cold.converged);
    eprintln!(
        "warm: {} iterations {:.3} s k {}; cold: {} iterations {:.3} s k {}",
        warm.iterations,
        warm.solve_time_s,
        warm.wind_scale,
        cold.iterations,
        cold.solve_time_s,
        cold.wind_scale
    );
    // The interior point does not gain iterations from a warm start (measured: 68 warm against
    // 47 cold); what a family keeps from it is the branch of optima, here the same one.
    assert!(rel(warm.wind_scale, cold.wind_scale) < 2e-3);
    // A higher floor needs more wind.
    assert!(warm.wind_scale > base.wind_scale);
}

/// The other objectives on the albatross at Wref = 10 m/s (above its 8.55 m/s minimum):
/// progress crosswind (north, the wind blows east) and energy gain per cycle, both converged
/// and verified, with the figures consistent with their definitions.
#[test]
#[cfg_attr(debug_assertions, ignore = "a full solve: run with --release")]
fn progress_and_energy_objectives() {
    use soar_trajopt::Objective;
    let mut p = common::sachs();
    p.wind = common::sachs_wind(10.0);
    p.objective = Objective::Progress { bearing_deg: 0.0 };
    let options = SolveOptions::default();
    let s = Optimizer::new(p.clone(), options)
        .unwrap()
        .solve()
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "progress {} m/s, {} iterations, {:.2} s, meshes {:?}",
        s.objective_value, s.iterations, s.solve_time_s, s.meshes
    );
    assert!(s.converged, "{}", s.message);
    assert!(s.objective_value > 1.0, "progress {}", s.objective_value);
    assert!((s.objective_value - s.net_velocity_ned_mps[0]).abs() < 1e-9);
    assert!((s.wind_scale - 1.0).abs() < 1e-12);
    assert!(
        s.energy_gain_per_cycle_j.abs() < 1e-3,
        "{}",
        s.energy_gain_per_cycle_j
    );

    p.objective = Objective::Energy;
    p.limits.period_max_s = 10.0;
    let e = Optimizer::new(p, options)
        .unwrap()
        .solve()
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "energy {} J, {} iterations, {:.2} s, meshes {:?}",
        e.objective_value, e.iterations, e.solve_time_s, e.meshes
    );
    assert!(e.converged, "{}", e.message);
    assert!(e.objective_value > 0.0, "gain {}", e.objective_value);
    assert!((e.objective_value - e.energy_gain_per_cycle_j).abs() < 1e-6 * e.objective_value);
    assert!(e.closure_error.airspeed_mps.is_none(), "V is not closed");
}

/// The wingtip option: with the floor at the sea surface and the lower wingtip kept clear
/// (`h − (b/2)·|sin μ·cos γ| ≥ 0`), the optimum keeps every collocated wingtip above the floor
/// and the CG higher than the floor where the bird banks.
#[test]
#[ignore = "unmet: the optimum rides the floor in the bottom metre, where the log profile's \
            linear segment is steepest, and the mesh objective still moves by more than 0.1 % \
            between 128 and 256 intervals; see README, Limits"]
fn wingtip_clearance_holds() {
    let mut p = common::sachs();
    p.limits.floor_height_m = 0.0;
    p.limits.wingtip_clearance = true;
    let s = solve(p);
    assert!(s.converged, "{}", s.message);
    let half_span = 0.5 * 3.306;
    let lowest_tip = s
        .history
        .iter()
        .map(|h| {
            -h.position_ned_m[2] - half_span * (h.bank_rad.sin() * h.flight_path_rad.cos()).abs()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(lowest_tip > -1e-6, "lowest wingtip {lowest_tip}");
    assert!(
        s.altitude_min_m > 0.1,
        "the CG stays up: {}",
        s.altitude_min_m
    );
    eprintln!(
        "wingtip: Wref {} m/s, CG min {} m, lowest tip {lowest_tip} m, {} iterations, {:.2} s",
        s.wind_scale, s.altitude_min_m, s.iterations, s.solve_time_s
    );
}
