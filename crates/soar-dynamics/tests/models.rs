//! Trim, initial states, the point-mass forward and inverse modes against analytic turns, and
//! the real albatross UAV airframe file (Joseph 2021) through both models.

mod common;

use common::{AffineWind, ConstantAir, LinearGlider, glider_mass};
use nalgebra::Vector3;
use soar_aero::load_airframe;
use soar_dynamics::{
    Airframe, Dynamics, DynamicsError, Environment, FlightCondition, GravityModel, Integrator,
    IntegratorSpec, InverseModeAngles, PointMassControls, PointMassModel, PointMassState,
    PowerOverAirspeed, ScheduledPointMass, ScheduledRates, SixDofModel, TrimRequest, propagate,
    trim_straight,
};

const G: f64 = 9.80665;

fn albatross() -> soar_aero::AirframeFile {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../aircraft-data/albatross-uav.ron");
    load_airframe(&path).unwrap()
}

fn request(airspeed_mps: f64, flight_path_rad: Option<f64>) -> TrimRequest {
    TrimRequest {
        position_ned_m: Vector3::new(0.0, 0.0, -100.0),
        airspeed_mps,
        heading_rad: 1.0,
        flight_path_rad,
        time_s: 0.0,
    }
}

#[test]
fn powered_trim_is_an_equilibrium_and_reports_impossible_climbs() {
    // 60 W of propulsive power, 10 N static thrust (assumed, a small electric glider).
    let airframe = Airframe::new(
        glider_mass(),
        LinearGlider::standard(),
        PowerOverAirspeed::new(60.0, 10.0).unwrap(),
    )
    .unwrap();
    let wind = AffineWind::uniform(Vector3::new(4.0, 3.0, 0.0));
    let env = Environment::new(&ConstantAir, &wind, GravityModel::default());
    let trim = trim_straight(&airframe, &env, &request(15.0, Some(0.0))).unwrap();
    assert!(trim.throttle > 0.0 && trim.throttle < 1.0, "{trim:?}");
    // Level flight: pitch = α, thrust = drag·cosα-ish; check the equilibrium itself.
    assert!((trim.pitch_rad - trim.alpha_rad).abs() < 1e-12);
    let d = airframe.derivative(0.0, &trim.state, &trim.controls, &env);
    // Residual tolerance 1e-9 g on forces, 1e-9 on Cm: accelerations below 1e-7 m/s², rad/s².
    for k in 3..6 {
        assert!(d[k].abs() < 1e-7, "v̇[{}] = {}", k - 3, d[k]);
    }
    for k in 10..13 {
        assert!(d[k].abs() < 1e-7, "ω̇[{}] = {}", k - 10, d[k]);
    }
    // The air-relative velocity is the requested one, the Earth-relative adds the wind.
    let snap = airframe.snapshot(0.0, &trim.state, &trim.controls, &env);
    assert!((snap.air.airspeed_mps - 15.0).abs() < 1e-12);
    assert!(snap.air.beta_rad.abs() < 1e-12 && snap.flight_path_air_rad.abs() < 1e-12);
    assert!((snap.heading_air_rad - 1.0).abs() < 1e-12);
    assert!(
        (snap.load_factor - 1.0).abs() < 1e-6,
        "n = {}",
        snap.load_factor
    );
    // A 45° climb needs more than the 4 N available at 15 m/s.
    let err = trim_straight(&airframe, &env, &request(15.0, Some(0.785))).unwrap_err();
    assert!(matches!(err, DynamicsError::TrimNotFound { .. }), "{err}");
    assert!(err.to_string().contains("more than"), "{err}");
    // Bad input is an error naming the field, not a panic.
    let err = trim_straight(&airframe, &env, &request(-1.0, None)).unwrap_err();
    assert!(err.to_string().starts_with("trim.airspeed_mps"), "{err}");
}

#[test]
fn glide_trim_of_the_albatross_uav_matches_its_polar() {
    let file = albatross();
    let model = SixDofModel::from_airframe(&file).unwrap();
    let wind = AffineWind::still();
    let env = Environment::new(&ConstantAir, &wind, GravityModel::default());
    let trim = trim_straight(&model, &env, &request(20.0, None)).unwrap();
    // Steady glide: tanγ = −D/L exactly (forces balance along and normal to the path).
    let glide_ratio = trim.lift_coefficient / trim.drag_coefficient;
    assert!(
        (trim.flight_path_rad.tan() + 1.0 / glide_ratio).abs() < 1e-8,
        "{trim:?}"
    );
    // The thesis' polar has L/D_max = 46.2 (Table 3.6 as used in the file): any glide is below.
    assert!(
        glide_ratio > 10.0 && glide_ratio < 46.3,
        "L/D = {glide_ratio}"
    );
    // The glide holds for 20 s from trim (no divergence, speed within 1 %).
    let mut integrator = Integrator::new(IntegratorSpec::Rk4 { dt_s: 0.01 }).unwrap();
    let (s, _) = propagate(
        &model,
        &mut integrator,
        0.0,
        &trim.state,
        &trim.controls,
        &env,
        20.0,
    )
    .unwrap();
    let snap = model.snapshot(20.0, &s, &trim.controls, &env);
    assert!(
        (snap.air.airspeed_mps - 20.0).abs() < 0.2,
        "V = {}",
        snap.air.airspeed_mps
    );
    // Level flight at the same speed: thrust along body x balances drag and part of the weight,
    // T·cos α = D and L + T·sin α = W, so T = W·(D/L)/(cos α + (D/L)·sin α); the thesis' engine
    // model T = throttle·P/V (albatross-uav.ron: P = 600 W) gives it at the trimmed throttle.
    let level = trim_straight(&model, &env, &request(20.0, Some(0.0))).unwrap();
    let thrust_n = level.thrust_n;
    let weight_n = model.mass().mass_kg * 9.806_65;
    let d_over_l = level.drag_coefficient / level.lift_coefficient;
    let (sin_a, cos_a) = level.alpha_rad.sin_cos();
    let expected_n = weight_n * d_over_l / (cos_a + d_over_l * sin_a);
    assert!(
        (thrust_n - expected_n).abs() < 1e-6 * weight_n,
        "T = {thrust_n} N, expected {expected_n} N"
    );
    assert!(
        (level.throttle * 600.0 / 20.0 - thrust_n).abs() < 1e-9,
        "throttle {}",
        level.throttle
    );
    // A climb steeper than the engine allows has no trim.
    let err = trim_straight(&model, &env, &request(20.0, Some(0.5))).unwrap_err();
    assert!(matches!(err, DynamicsError::TrimNotFound { .. }), "{err}");
}

#[test]
fn initial_state_converts_air_relative_to_earth_relative() {
    let wind = AffineWind::uniform(Vector3::new(-5.0, 2.0, 0.5));
    let c = FlightCondition {
        position_ned_m: Vector3::new(1.0, 2.0, -50.0),
        airspeed_mps: 12.0,
        heading_rad: 0.7,
        flight_path_rad: -0.2,
        bank_rad: 0.4,
    };
    let s = c.rigid_body_state(0.1, &wind, 0.0).unwrap();
    let v_air = s.velocity_ned_mps - Vector3::new(-5.0, 2.0, 0.5);
    assert!((v_air - c.velocity_air_ned_mps()).norm() < 1e-12);
    // In body axes: V·(cosα, 0, sinα).
    let v_body = s.attitude_body_to_ned.inverse() * v_air;
    assert!((v_body - 12.0 * Vector3::new(0.1f64.cos(), 0.0, 0.1f64.sin())).norm() < 1e-12);
    let bad = FlightCondition {
        airspeed_mps: f64::NAN,
        ..c
    };
    assert_eq!(
        bad.rigid_body_state(0.0, &wind, 0.0)
            .unwrap_err()
            .to_string(),
        "initial.airspeed_mps: expected a finite value >= 0, got NaN"
    );
}

#[test]
fn point_mass_level_turn_forward_and_inverse_agree_with_analytic_turn() {
    let model = PointMassModel::from_airframe(&albatross()).unwrap();
    let wind = AffineWind::still();
    let env = Environment::new(&ConstantAir, &wind, GravityModel::default());
    let v: f64 = 18.0;
    let bank: f64 = 50f64.to_radians();
    // Level coordinated turn: n = 1/cosμ, ψ̇ = g·tanμ/V (any flight-mechanics text, e.g.
    // Anderson, Aircraft Performance and Design, §6.13).
    let psi_dot = G * bank.tan() / v;
    let schedule = InverseModeAngles {
        flight_path_rad: 0.0,
        heading_rad: 0.3,
        flight_path_rate_radps: 0.0,
        heading_rate_radps: psi_dot,
        thrust_n: 0.0,
    };
    let sol = model.solve_scheduled(0.0, &Vector3::new(0.0, 0.0, -20.0), v, &schedule, &env);
    assert!((sol.bank_rad - bank).abs() < 1e-12, "{sol:?}");
    assert!((sol.load_factor - 1.0 / bank.cos()).abs() < 1e-12);
    let q = 0.5 * 1.225 * v * v * model.area_m2();
    assert!((sol.lift_coefficient - sol.load_factor * model.mass_kg() * G / q).abs() < 1e-12);
    assert!(sol.within_lift_limits);
    // V̇ = −D/m in a level turn.
    assert!((sol.airspeed_rate_mps2 + sol.drag_n / model.mass_kg()).abs() < 1e-12);
    assert!((sol.drag_to_lift - sol.drag_coefficient / sol.lift_coefficient).abs() < 1e-15);
    // Forward mode with the solved controls reproduces γ̇ = 0 and the turn rate.
    let state = PointMassState {
        position_ned_m: Vector3::new(0.0, 0.0, -20.0),
        airspeed_mps: v,
        flight_path_rad: 0.0,
        heading_rad: 0.3,
    };
    let d = model.derivative(0.0, &state, &sol.controls, &env);
    assert!(
        d[4].abs() < 1e-12
            && (d[5] - psi_dot).abs() < 1e-12
            && (d[3] - sol.airspeed_rate_mps2).abs() < 1e-12
    );
    // Inverse mode as dynamics: γ, ψ follow the rates exactly over a controller period.
    let inverse = ScheduledPointMass { model: &model };
    let rates = ScheduledRates {
        flight_path_rate_radps: 0.1,
        heading_rate_radps: psi_dot,
        thrust_n: 0.0,
    };
    let mut integrator = Integrator::new(IntegratorSpec::Rk4 { dt_s: 0.01 }).unwrap();
    let (s1, stats) =
        propagate(&inverse, &mut integrator, 0.0, &state, &rates, &env, 0.25).unwrap();
    assert_eq!(stats.accepted_steps, 25);
    assert!(
        (s1.flight_path_rad - 0.025).abs() < 1e-12
            && (s1.heading_rad - 0.3 - 0.25 * psi_dot).abs() < 1e-12
    );
    // A schedule beyond CL_max is flagged, not hidden.
    let hard = InverseModeAngles {
        heading_rate_radps: 3.0,
        ..schedule
    };
    let sol = model.solve_scheduled(0.0, &Vector3::new(0.0, 0.0, -20.0), v, &hard, &env);
    assert!(!sol.within_lift_limits && sol.controls.lift_coefficient == model.polar().cl_max);
}

#[test]
fn point_mass_glide_at_best_lift_to_drag_matches_the_polar() {
    let model = PointMassModel::from_airframe(&albatross()).unwrap();
    let wind = AffineWind::still();
    let env = Environment::new(&ConstantAir, &wind, GravityModel::default());
    let p = model.polar();
    let cl = (p.cl_at_min_drag.powi(2) + p.cd_min / p.k).sqrt();
    let ld = cl / p.drag_coefficient(cl);
    let gamma = -(1.0 / ld).atan();
    // Steady glide: L = W·cosγ ⇒ V² = 2·m·g·cosγ/(ρ·S·CL).
    let v = (2.0 * model.mass_kg() * G * gamma.cos() / (1.225 * model.area_m2() * cl)).sqrt();
    let state = PointMassState {
        position_ned_m: Vector3::new(0.0, 0.0, -50.0),
        airspeed_mps: v,
        flight_path_rad: gamma,
        heading_rad: 0.0,
    };
    let d = model.derivative(
        0.0,
        &state,
        &PointMassControls {
            lift_coefficient: cl,
            bank_rad: 0.0,
            thrust_n: 0.0,
        },
        &env,
    );
    assert!(d[3].abs() < 1e-12 && d[4].abs() < 1e-12, "{d:?}");
    assert!((ld - 46.2).abs() < 0.1, "L/D max {ld}");
}

#[test]
fn zero_airspeed_gives_finite_derivatives_in_both_models() {
    let model = SixDofModel::from_airframe(&albatross()).unwrap();
    let wind = AffineWind::northward_shear(0.2);
    let env = Environment::new(&ConstantAir, &wind, GravityModel::default());
    let state = FlightCondition {
        position_ned_m: Vector3::new(0.0, 0.0, -10.0),
        ..FlightCondition::default()
    }
    .rigid_body_state(0.0, &wind, 0.0)
    .unwrap();
    let snap = model.snapshot(0.0, &state, &Default::default(), &env);
    assert_eq!(snap.air.airspeed_mps, 0.0);
    assert!(
        model
            .derivative(0.0, &state, &Default::default(), &env)
            .iter()
            .all(|v| v.is_finite())
    );
    assert!((snap.load_factor).abs() < 1e-15);
    let pm = PointMassModel::from_airframe(&albatross()).unwrap();
    let s = PointMassState {
        position_ned_m: Vector3::new(0.0, 0.0, -10.0),
        airspeed_mps: 0.0,
        flight_path_rad: std::f64::consts::FRAC_PI_2,
        heading_rad: 0.0,
    };
    assert!(
        pm.derivative(0.0, &s, &PointMassControls::default(), &env)
            .iter()
            .all(|v| v.is_finite())
    );
}

#[test]
fn integrator_specs_parse_from_scenario_ron() {
    let rk4: IntegratorSpec = ron::from_str("Rk4(dt_s: 0.01)").unwrap();
    assert_eq!(rk4, IntegratorSpec::Rk4 { dt_s: 0.01 });
    // dt_min_s is optional.
    let dp: IntegratorSpec =
        ron::from_str("DormandPrince(rtol: 1e-8, atol: 1e-9, dt_initial_s: 0.01, dt_max_s: 0.5)")
            .unwrap();
    assert_eq!(
        dp,
        IntegratorSpec::DormandPrince {
            rtol: 1e-8,
            atol: 1e-9,
            dt_initial_s: 0.01,
            dt_max_s: 0.5,
            dt_min_s: soar_dynamics::DEFAULT_DT_MIN_S
        }
    );
    assert!(ron::from_str::<IntegratorSpec>("Euler(dt_s: 0.01, dt: 2)").is_err());
    assert!(Integrator::new(ron::from_str::<IntegratorSpec>("Euler(dt_s: 0.0)").unwrap()).is_err());
}

#[test]
fn every_airframe_file_builds_both_models_and_trims_a_glide() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../aircraft-data");
    let wind = AffineWind::still();
    let env = Environment::new(&ConstantAir, &wind, GravityModel::default());
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("ron") {
            continue;
        }
        let file = load_airframe(&path).unwrap();
        let six_dof =
            SixDofModel::from_airframe(&file).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let pm = PointMassModel::from_airframe(&file)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        // A glide at 1.3× the stall speed (V_s = √(2mg/(ρ S CL_max))) must trim for every airframe
        // with a moment model.
        let vs = (2.0 * pm.mass_kg() * G / (1.225 * pm.area_m2() * pm.polar().cl_max)).sqrt();
        let result = trim_straight(&six_dof, &env, &request(1.3 * vs, None));
        if matches!(file.aero_spec(), soar_aero::AeroModelSpec::DragPolar(_)) {
            // A point-mass polar has no pitching moment: no 6-DoF trim, reported as such.
            let err = result.unwrap_err();
            assert!(
                matches!(err, DynamicsError::TrimNotFound { .. }),
                "{}: {err}",
                path.display()
            );
        } else {
            let trim = result.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(trim.flight_path_rad < 0.0, "{}: {trim:?}", path.display());
        }
        count += 1;
    }
    assert!(count >= 1);
}

#[test]
fn models_run_with_dynamically_dispatched_environments() {
    // The scenario runner may hold `Box<dyn Atmosphere>` / `Box<dyn WindField>`.
    let atmosphere: Box<dyn soar_atmosphere::Atmosphere> =
        Box::new(soar_atmosphere::Isa1976::standard());
    let wind: Box<dyn soar_atmosphere::WindField> = Box::new(AffineWind::northward_shear(0.1));
    let env: Environment<'_, dyn soar_atmosphere::Atmosphere, dyn soar_atmosphere::WindField> =
        Environment::new(atmosphere.as_ref(), wind.as_ref(), GravityModel::default());
    let model = SixDofModel::from_airframe(&albatross()).unwrap();
    let trim = trim_straight(&model, &env, &request(20.0, None)).unwrap();
    let mut integrator = Integrator::new(IntegratorSpec::Rk4 { dt_s: 0.01 }).unwrap();
    let (s, stats) = propagate(
        &model,
        &mut integrator,
        0.0,
        &trim.state,
        &trim.controls,
        &env,
        0.1,
    )
    .unwrap();
    assert_eq!(stats.accepted_steps, 10);
    assert!(
        model
            .snapshot(0.1, &s, &trim.controls, &env)
            .air
            .airspeed_mps
            > 19.0
    );
}

#[test]
fn a_snapshot_under_new_controls_equals_a_fresh_one_bit_for_bit() {
    // The closed loop records the instant under the controls its controller just set by reusing
    // the state's half of the observation (`snapshot_with_controls`); that must be exactly the
    // fresh snapshot, for a linear model and for a table model that reads the bank angle.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../aircraft-data");
    let isa = soar_atmosphere::Isa1976::standard();
    let wind = AffineWind {
        base_ned_mps: Vector3::new(-3.0, 1.0, 0.2),
        jacobian_ned_per_s: nalgebra::Matrix3::new(0.0, 0.0, 0.08, 0.0, 0.0, -0.03, 0.0, 0.0, 0.0),
        time_rate_ned_mps2: Vector3::new(0.01, 0.0, 0.0),
    };
    let env = Environment::new(&isa, &wind, GravityModel::default());
    for name in ["albatross-uav.ron", "thesis-uav.ron"] {
        let model = SixDofModel::from_airframe(&load_airframe(&dir.join(name)).unwrap()).unwrap();
        let state = soar_dynamics::RigidBodyState {
            position_ned_m: Vector3::new(12.0, -4.0, -35.0),
            velocity_ned_mps: Vector3::new(17.0, 6.0, 2.5),
            attitude_body_to_ned: nalgebra::UnitQuaternion::from_euler_angles(0.6, -0.2, 0.4),
            rates_body_radps: Vector3::new(0.3, -0.1, 0.2),
        };
        let old = soar_dynamics::SurfaceControls::default();
        let mut new = old;
        new.surfaces.elevator_rad = -0.05;
        new.surfaces.aileron_rad = 0.08;
        new.surfaces.rudder_rad = -0.02;
        new.throttle = 0.7;
        let observed = model.snapshot(2.5, &state, &old, &env);
        let reused = model.snapshot_with_controls(&observed, 2.5, &state, &new, &env);
        assert_eq!(reused, model.snapshot(2.5, &state, &new, &env), "{name}");
        assert_ne!(reused.lift_coefficient, observed.lift_coefficient, "{name}");
    }
}
