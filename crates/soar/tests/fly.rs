//! `soar fly` where no pilot can fly: no device and no terminal (CI), or input it refuses.

mod common;

use std::process::{Command, Stdio};

// Without a joystick and without a terminal (stdin and stdout are pipes here, as in CI) `soar
// fly` must not wait for keys: it exits 2 at once and says why.
#[test]
fn fly_without_device_or_terminal_exits_3_with_a_message() {
    let output = Command::new(env!("CARGO_BIN_EXE_soar"))
        .args(["fly", "scenarios/thesis-albatross-uav-log-shear.ron"])
        .current_dir(common::workspace_root())
        .stdin(Stdio::null())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("no input device") && stderr.contains("not a terminal"),
        "{stderr}"
    );
    assert!(output.stdout.is_empty(), "nothing flown, nothing reported");
}

#[test]
fn fly_refuses_a_point_mass_scenario() {
    let output = common::soar(&["fly", "scenarios/barnes-tilted-circle.ron"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("barnes-tilted-circle.ron")
            && stderr.contains("field `model`")
            && stderr.contains("6-DoF"),
        "{stderr}"
    );
}

#[test]
fn fly_refuses_a_speed_that_is_not_positive() {
    let output = common::soar(&[
        "fly",
        "scenarios/thesis-albatross-uav-log-shear.ron",
        "--speed",
        "0",
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("--speed 0: expected"), "{stderr}");
}

#[test]
fn fly_checks_the_pilot_mapping_before_looking_for_a_device() {
    let output = common::soar(&[
        "fly",
        "scenarios/thesis-albatross-uav-log-shear.ron",
        "--set",
        "model.controller=Pilot(roll: (null_zone: 1.5, max_deflection_rad: 0.35))",
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("field `model.controller`")
            && stderr.contains("pilot.roll.null_zone: expected in [0, 0.95], got 1.5"),
        "{stderr}"
    );
}

// A FlightGear address that is not HOST:PORT is refused before any input device is looked for.
#[test]
fn fly_refuses_a_bad_flightgear_address() {
    let output = common::soar(&[
        "fly",
        "scenarios/thesis-albatross-uav-log-shear.ron",
        "--flightgear",
        "no-port-here",
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("no-port-here"), "{stderr}");
    assert!(!stderr.contains("no input device"), "{stderr}");
}
