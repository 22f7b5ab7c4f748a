//! Wind profiles against hand-computed values, the direction convention, and construction
//! errors.

use approx::assert_relative_eq;
use nalgebra::Vector3;
use soar_atmosphere::{
    AtmosphereError, FOOT_M, LinearGradient, LinearGradientSpec, LogarithmicShear,
    LogarithmicShearSpec, PowerLaw, PowerLawSpec, RayleighStep, RayleighStepSpec, ReferenceWind,
    Roughness, ShearLayer, ShearLayerSpec, TabulatedProfile, TabulatedProfileSpec, Uniform,
    UniformSpec, WindField, WindModel,
};

fn at_height(h_m: f64) -> Vector3<f64> {
    Vector3::new(12.0, -7.0, -h_m)
}

fn log_shear(w20_mps: f64, roughness: Roughness) -> LogarithmicShear {
    LogarithmicShear::new(LogarithmicShearSpec {
        w20_mps: Some(w20_mps),
        reference: None,
        roughness,
        from_deg: 270.0,
    })
    .unwrap()
}

#[test]
fn direction_convention_is_meteorological_from() {
    // From the west (270°): the air moves east. From the north (0°): the air moves south.
    // From the east (90°, the thesis' §4.1 wind): the air moves west.
    for (from_deg, expected) in [
        (270.0, Vector3::new(0.0, 10.0, 0.0)),
        (0.0, Vector3::new(-10.0, 0.0, 0.0)),
        (90.0, Vector3::new(0.0, -10.0, 0.0)),
        (45.0, Vector3::new(-10.0, -10.0, 0.0) / 2f64.sqrt()),
    ] {
        let wind = Uniform::new(UniformSpec {
            speed_mps: 10.0,
            from_deg,
        })
        .unwrap();
        let w = wind.velocity_ned_mps(&at_height(30.0), 0.0);
        assert!((w - expected).norm() < 1e-12, "{from_deg}: {w}");
    }
}

#[test]
fn thesis_log_profile_gives_30_fps_at_250_ft() {
    // Thesis seed §4.1: 30 ft/s at 250 ft, z0 = 0.15 ft. By hand,
    // W20 = 30·ln(20/0.15)/ln(250/0.15) = 30·4.892852/7.418581 = 19.786 ft/s; the issue quotes
    // 19.79 ft/s (4 figures).
    let thesis = LogarithmicShear::thesis(90.0).unwrap();
    assert_relative_eq!(thesis.w20_mps() / FOOT_M, 19.786, epsilon = 5e-4);
    // And back: W20 = 19.79 ft/s at 20 ft gives 30.0 ft/s at 250 ft (to the 4 figures of 19.79).
    let from_w20 = log_shear(19.79 * FOOT_M, Roughness::CategoryC);
    let (speed, _) = from_w20.speed_and_gradient(250.0 * FOOT_M);
    assert_relative_eq!(speed / FOOT_M, 30.0, epsilon = 0.01);
    let (speed, _) = thesis.speed_and_gradient(250.0 * FOOT_M);
    assert_relative_eq!(speed / FOOT_M, 30.0, epsilon = 1e-9);
    // From the east: the air moves west (−E).
    let w = thesis.velocity_ned_mps(&at_height(250.0 * FOOT_M), 0.0);
    assert_relative_eq!(w.y, -30.0 * FOOT_M, epsilon = 1e-9);
}

#[test]
fn log_profile_values_and_near_ground_behaviour() {
    let wind = log_shear(6.0, Roughness::Other);
    let z0 = 2.0 * FOOT_M;
    // At 20 ft: W20 exactly. At 100 ft: 6·ln(50)/ln(10) = 6·1.698970 = 10.19382 m/s.
    assert_relative_eq!(
        wind.speed_and_gradient(20.0 * FOOT_M).0,
        6.0,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        wind.speed_and_gradient(100.0 * FOOT_M).0,
        10.193_820,
        epsilon = 1e-6
    );
    // Gradient dW/dh = W20/(h·ln(20 ft/z0)).
    let h = 50.0;
    assert_relative_eq!(
        wind.speed_and_gradient(h).1,
        6.0 / (h * (20.0 * FOOT_M / z0).ln()),
        max_relative = 1e-12
    );
    // Below 3 ft: linear from the 3-ft value to zero. 3-ft value = 6·ln(1.5)/ln(10).
    let floor_speed = 6.0 * 1.5f64.ln() / 10f64.ln();
    let (s, g) = wind.speed_and_gradient(1.5 * FOOT_M);
    assert_relative_eq!(s, floor_speed / 2.0, epsilon = 1e-12);
    assert_relative_eq!(g, floor_speed / (3.0 * FOOT_M), epsilon = 1e-12);
    // Continuous at the floor, zero at and below the ground, never negative or NaN.
    let below = wind.speed_and_gradient(3.0 * FOOT_M - 1e-9).0;
    let above = wind.speed_and_gradient(3.0 * FOOT_M).0;
    assert!((below - above).abs() < 1e-8);
    assert_eq!(wind.speed_and_gradient(0.0), (0.0, 0.0));
    assert_eq!(wind.speed_and_gradient(-10.0), (0.0, 0.0));
    for i in 0..=2000 {
        let h = -1.0 + 0.01 * f64::from(i);
        let (s, g) = wind.speed_and_gradient(h);
        assert!(
            s.is_finite() && s >= 0.0 && g.is_finite() && g >= 0.0,
            "{h}: {s} {g}"
        );
    }
}

#[test]
fn reference_and_w20_forms_agree() {
    let by_reference = LogarithmicShear::new(LogarithmicShearSpec {
        w20_mps: None,
        reference: Some(ReferenceWind {
            speed_mps: 12.0,
            height_m: 40.0,
        }),
        roughness: Roughness::Explicit { z0_m: 0.03 },
        from_deg: 0.0,
    })
    .unwrap();
    // W20 = 12·ln(6.096/0.03)/ln(40/0.03), by hand 12·5.314191/7.195437 = 8.862601 m/s.
    assert_relative_eq!(by_reference.w20_mps(), 8.862_601, epsilon = 1e-6);
    assert_relative_eq!(
        by_reference.speed_and_gradient(40.0).0,
        12.0,
        epsilon = 1e-12
    );
}

#[test]
fn power_law_values() {
    let wind = PowerLaw::new(PowerLawSpec {
        reference_speed_mps: 10.0,
        reference_height_m: 10.0,
        exponent: 1.0 / 7.0,
        floor_height_m: 3.0 * FOOT_M,
        from_deg: 180.0,
    })
    .unwrap();
    // 10·(80/10)^(1/7) = 10·2^(3/7) = 13.4590 m/s; gradient p·W/h.
    let (s, g) = wind.speed_and_gradient(80.0);
    assert_relative_eq!(s, 10.0 * 2f64.powf(3.0 / 7.0), epsilon = 1e-12);
    assert_relative_eq!(s, 13.459, epsilon = 1e-3);
    assert_relative_eq!(g, s / (7.0 * 80.0), epsilon = 1e-12);
    // Linear below the floor, zero at the ground; from the south the air moves north.
    let floor = 3.0 * FOOT_M;
    let floor_speed = 10.0 * (floor / 10.0).powf(1.0 / 7.0);
    assert_relative_eq!(
        wind.speed_and_gradient(floor / 4.0).0,
        floor_speed / 4.0,
        epsilon = 1e-12
    );
    assert_eq!(wind.speed_and_gradient(0.0).0, 0.0);
    assert!(wind.velocity_ned_mps(&at_height(80.0), 0.0).x > 13.0);
}

#[test]
fn linear_gradient_rayleigh_and_shear_layer_values() {
    let linear = LinearGradient::new(LinearGradientSpec {
        ground_speed_mps: 2.0,
        gradient_per_s: 0.1,
        top_height_m: 50.0,
        from_deg: 270.0,
    })
    .unwrap();
    assert_eq!(linear.speed_and_gradient(20.0), (4.0, 0.1));
    assert_eq!(linear.speed_and_gradient(80.0), (7.0, 0.0));
    assert_eq!(linear.speed_and_gradient(-5.0), (2.0, 0.0));

    let step = RayleighStep::new(RayleighStepSpec {
        lower_speed_mps: 0.0,
        upper_speed_mps: 8.0,
        step_height_m: 10.0,
        from_deg: 270.0,
    })
    .unwrap();
    assert_eq!(step.speed_and_gradient(9.99), (0.0, 0.0));
    assert_eq!(step.speed_and_gradient(10.0), (8.0, 0.0));

    let layer = ShearLayer::new(ShearLayerSpec {
        base_speed_mps: 1.0,
        speed_difference_mps: 10.0,
        center_height_m: 10.0,
        thickness_m: 2.0,
        from_deg: 270.0,
    })
    .unwrap();
    // At the centre: W0 + ΔW/2, slope ΔW/(4δ). One δ above: 1 + 10/(1 + e^−1) = 8.310586.
    assert_eq!(layer.speed_and_gradient(10.0), (6.0, 1.25));
    assert_relative_eq!(layer.speed_and_gradient(12.0).0, 8.310_586, epsilon = 1e-6);
    // Far away: no NaN, the asymptotes.
    assert_eq!(layer.speed_and_gradient(-1e6), (1.0, 0.0));
    assert_eq!(layer.speed_and_gradient(1e6), (11.0, 0.0));
}

#[test]
fn tabulated_profile_interpolates_speed_and_shorter_arc_direction() {
    let table = TabulatedProfile::new(TabulatedProfileSpec {
        heights_m: vec![0.0, 10.0, 30.0],
        speeds_mps: vec![0.0, 5.0, 9.0],
        from_deg: vec![350.0, 350.0, 10.0],
    })
    .unwrap();
    // At 20 m: speed 7, direction midway between 350° and 10° = 0° (from the north: −N).
    let w = table.velocity_ned_mps(&at_height(20.0), 0.0);
    assert!((w - Vector3::new(-7.0, 0.0, 0.0)).norm() < 1e-12, "{w}");
    // At 5 m: speed 2.5 from 350°.
    let w = table.velocity_ned_mps(&at_height(5.0), 0.0);
    let expected = -2.5 * Vector3::new(350f64.to_radians().cos(), 350f64.to_radians().sin(), 0.0);
    assert!((w - expected).norm() < 1e-12);
    // Held above the table and below it.
    let top = table.velocity_ned_mps(&at_height(100.0), 0.0);
    assert_relative_eq!(top.norm(), 9.0, epsilon = 1e-12);
    assert_eq!(table.velocity_ned_mps(&at_height(-3.0), 0.0).norm(), 0.0);
}

#[test]
fn sums_add() {
    let a = Uniform::new(UniformSpec {
        speed_mps: 3.0,
        from_deg: 270.0,
    })
    .unwrap();
    let b = log_shear(6.0, Roughness::CategoryC);
    let sum = WindModel::Sum(vec![a.into(), b.into(), WindModel::Still]);
    let p = at_height(40.0);
    let expected = a.velocity_ned_mps(&p, 0.0) + b.velocity_ned_mps(&p, 0.0);
    assert!((sum.velocity_ned_mps(&p, 0.0) - expected).norm() < 1e-12);
    let js = sum.sample(&p, 0.0).jacobian_ned_per_s;
    assert!((js - b.sample(&p, 0.0).jacobian_ned_per_s).norm() < 1e-15);
}

fn field_of(err: AtmosphereError) -> String {
    err.to_string()
}

#[test]
fn bad_parameters_are_rejected_with_the_field_name() {
    let negative_roughness = LogarithmicShear::new(LogarithmicShearSpec {
        w20_mps: Some(5.0),
        reference: None,
        roughness: Roughness::Explicit { z0_m: -0.1 },
        from_deg: 0.0,
    });
    assert!(
        field_of(negative_roughness.unwrap_err()).starts_with("logarithmic_shear.roughness.z0_m:")
    );

    let both = LogarithmicShear::new(LogarithmicShearSpec {
        w20_mps: Some(5.0),
        reference: Some(ReferenceWind {
            speed_mps: 1.0,
            height_m: 10.0,
        }),
        roughness: Roughness::CategoryC,
        from_deg: 0.0,
    });
    assert!(field_of(both.unwrap_err()).contains("exactly one of"));

    let nan_speed = Uniform::new(UniformSpec {
        speed_mps: f64::NAN,
        from_deg: 0.0,
    });
    assert!(field_of(nan_speed.unwrap_err()).starts_with("uniform.speed_mps: expected"));

    let non_increasing = TabulatedProfile::new(TabulatedProfileSpec {
        heights_m: vec![0.0, 10.0, 10.0],
        speeds_mps: vec![0.0, 1.0, 2.0],
        from_deg: vec![0.0; 3],
    });
    let message = field_of(non_increasing.unwrap_err());
    assert!(
        message.starts_with("tabulated_profile.heights_m[2]: expected strictly increasing"),
        "{message}"
    );

    let ragged = TabulatedProfile::new(TabulatedProfileSpec {
        heights_m: vec![0.0, 10.0],
        speeds_mps: vec![0.0],
        from_deg: vec![0.0; 2],
    });
    assert!(field_of(ragged.unwrap_err()).contains("equal length"));

    let thin = ShearLayer::new(ShearLayerSpec {
        base_speed_mps: 0.0,
        speed_difference_mps: 1.0,
        center_height_m: 10.0,
        thickness_m: 0.0,
        from_deg: 0.0,
    });
    assert!(field_of(thin.unwrap_err()).starts_with("shear_layer.thickness_m:"));

    let bad_exponent = PowerLaw::new(PowerLawSpec {
        reference_speed_mps: 1.0,
        reference_height_m: 10.0,
        exponent: -0.2,
        floor_height_m: 1.0,
        from_deg: 0.0,
    });
    assert!(field_of(bad_exponent.unwrap_err()).starts_with("power_law.exponent:"));
}

fn rayleigh(lower: f64, upper: f64, h0: f64) -> RayleighStep {
    RayleighStep::new(RayleighStepSpec {
        lower_speed_mps: lower,
        upper_speed_mps: upper,
        step_height_m: h0,
        from_deg: 180.0, // air moves north
    })
    .unwrap()
}

#[test]
fn rayleigh_step_reports_its_crossing_with_fraction_and_signed_jump() {
    let step = rayleigh(1.0, 6.0, 10.0);
    // Climbing from 9 m to 13 m: the step is a quarter of the way, and the wind grows by 5 m/s.
    let up = step
        .first_discontinuity(&at_height(9.0), &at_height(13.0), 0.0)
        .unwrap();
    assert_relative_eq!(up.fraction, 0.25, epsilon = 1e-15);
    assert_relative_eq!(
        up.jump_ned_mps,
        Vector3::new(5.0, 0.0, 0.0),
        epsilon = 1e-15
    );
    // The jump is the velocity's own: W(past) − W(before).
    let direct =
        step.velocity_ned_mps(&at_height(13.0), 0.0) - step.velocity_ned_mps(&at_height(9.0), 0.0);
    assert_relative_eq!(up.jump_ned_mps, direct, epsilon = 1e-15);
    // Descending: the opposite jump. The step height itself belongs to the upper layer.
    let down = step
        .first_discontinuity(&at_height(10.0), &at_height(9.0), 0.0)
        .unwrap();
    assert_relative_eq!(
        down.jump_ned_mps,
        Vector3::new(-5.0, 0.0, 0.0),
        epsilon = 1e-15
    );
    assert!(
        step.first_discontinuity(&at_height(10.0), &at_height(12.0), 0.0)
            .is_none()
    );
    assert!(
        step.first_discontinuity(&at_height(f64::NAN), &at_height(12.0), 0.0)
            .is_none()
    );
    assert!(
        rayleigh(3.0, 3.0, 10.0)
            .first_discontinuity(&at_height(9.0), &at_height(11.0), 0.0)
            .is_none()
    );
    // Continuous fields report none.
    let smooth = WindModel::from(log_shear(6.0, Roughness::CategoryC));
    assert!(
        smooth
            .first_discontinuity(&at_height(1.0), &at_height(50.0), 0.0)
            .is_none()
    );
}

#[test]
fn a_sum_reports_the_nearest_surface() {
    let sum = WindModel::Sum(vec![
        WindModel::from(rayleigh(0.0, 2.0, 20.0)),
        WindModel::from(log_shear(6.0, Roughness::CategoryC)),
        WindModel::from(rayleigh(0.0, 3.0, 12.0)),
    ]);
    let d = sum
        .first_discontinuity(&at_height(10.0), &at_height(30.0), 0.0)
        .unwrap();
    assert_relative_eq!(d.fraction, 0.1, epsilon = 1e-15);
    assert_relative_eq!(d.jump_ned_mps, Vector3::new(3.0, 0.0, 0.0), epsilon = 1e-15);
}

#[test]
fn thinnest_layers_name_their_field() {
    let layer = |delta: f64| {
        WindModel::from(
            ShearLayer::new(ShearLayerSpec {
                base_speed_mps: 0.0,
                speed_difference_mps: 3.0,
                center_height_m: 30.0,
                thickness_m: delta,
                from_deg: 90.0,
            })
            .unwrap(),
        )
    };
    let one = layer(0.01).thinnest_layer().unwrap();
    // The logistic's 10–90 % thickness: 2·ln 9·δ.
    assert_relative_eq!(one.thickness_m, 2.0 * 9f64.ln() * 0.01, epsilon = 1e-15);
    assert_eq!(one.field, "ShearLayer.thickness_m");
    let sum = WindModel::Sum(vec![layer(1.0), WindModel::Still, layer(0.1)]);
    assert_eq!(
        sum.thinnest_layer().unwrap().field,
        "Sum[2].ShearLayer.thickness_m"
    );
    let table = WindModel::from(
        TabulatedProfile::new(TabulatedProfileSpec {
            heights_m: vec![0.0, 5.0, 5.5, 20.0],
            speeds_mps: vec![0.0, 4.0, 4.0, 8.0],
            from_deg: vec![90.0; 4],
        })
        .unwrap(),
    );
    // Rows 1 and 2 are 0.5 m apart but equal; the thinnest layer with a change is rows 0–1.
    let t = table.thinnest_layer().unwrap();
    assert_relative_eq!(t.thickness_m, 5.0);
    assert_eq!(t.field, "TabulatedProfile.heights_m[1]");
    assert!(
        WindModel::from(log_shear(6.0, Roughness::CategoryC))
            .thinnest_layer()
            .is_none()
    );
    assert!(
        WindModel::from(rayleigh(0.0, 3.0, 12.0))
            .thinnest_layer()
            .is_none()
    );
}
