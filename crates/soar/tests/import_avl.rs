//! `soar import avl`: the shipped hand-written AVL file (crates/soar-interchange/tests/data/README.md)
//! into an airframe file that `soar check` accepts, alone and inside a scenario; and the
//! command's errors and exit codes.

use std::path::PathBuf;
use std::process::Output;

mod common;

use common::{soar, workspace_root};

fn st_file() -> String {
    workspace_root()
        .join("crates/soar-interchange/tests/data/albatross-uav.st")
        .to_str()
        .unwrap()
        .to_owned()
}

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("import-avl", name)
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn assert_exit(output: &Output, code: i32, fragments: &[&str]) {
    let message = stderr(output);
    assert_eq!(output.status.code(), Some(code), "stderr: {message}");
    assert!(!message.contains("panicked"), "{message}");
    for fragment in fragments {
        assert!(
            message.contains(fragment),
            "`{fragment}` missing in: {message}"
        );
    }
}

/// Table 3.7 of Joseph (2021) in SI (aircraft-data/albatross-uav.ron) and that file's assumed
/// lift limits; the .st file is in feet.
const OPTIONS: [&str; 10] = [
    "--mass",
    "11.7934",
    "--inertia",
    "8.059,0.7715,8.809,0.0597",
    "--cl-max",
    "1.3",
    "--cl-min",
    "-0.8",
    "--length-unit",
    "0.3048",
];

#[test]
fn import_writes_an_airframe_that_check_accepts() {
    let dir = scratch("options");
    let out = dir.join("avl-albatross.ron");
    let st = st_file();
    let mut args = vec!["import", "avl", st.as_str(), "--out", out.to_str().unwrap()];
    args.extend(OPTIONS);
    let output = soar(&args);
    assert_exit(&output, 0, &["note: rudder = -d3"]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("airframe `avl-albatross`"), "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    for cited in [
        "mass_kg: 11.7934, // option --mass",
        "option --inertia",
        "cl_max: 1.3, // option --cl-max",
        "AVL albatross-uav.st: CLa = 5.33451 /rad",
        "AVL albatross-uav.st: Sref = 11.62 Lunit^2",
        "assumed a glider",
    ] {
        assert!(text.contains(cited), "`{cited}` missing in:\n{text}");
    }
    let check = soar(&["check", out.to_str().unwrap()]);
    assert_exit(&check, 0, &[]);
    assert!(String::from_utf8_lossy(&check.stdout).contains("(airframe `avl-albatross`)"));
    // Re-importing over it needs --force.
    let again = soar(&args);
    assert_exit(&again, 3, &["exists; pass --force to overwrite it"]);
}

/// With the shipped airframe as template (mass, inertia, 600 W motor, polar limits, stall), the
/// imported airframe trims and passes `soar check` inside the thesis scenario.
#[test]
fn imported_airframe_passes_check_in_a_scenario() {
    let dir = scratch("scenario");
    let out = dir.join("from-avl.ron");
    let st = st_file();
    let template = workspace_root().join("aircraft-data/albatross-uav.ron");
    let output = soar(&[
        "import",
        "avl",
        st.as_str(),
        "--out",
        out.to_str().unwrap(),
        "--template",
        template.to_str().unwrap(),
        "--length-unit",
        "0.3048",
        "--controls",
        "elevator=d1,aileron=aileron,rudder=-d3",
    ]);
    assert_exit(&output, 0, &[]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("propulsion: ShaftPower(max_power_w: 600.0"),
        "{text}"
    );
    assert!(text.contains("(mass.inertia_kgm2)"), "{text}");
    let scenario = std::fs::read_to_string(
        workspace_root().join("scenarios/thesis-albatross-uav-log-shear.ron"),
    )
    .unwrap()
    .replace(
        "\"../aircraft-data/albatross-uav.ron\"",
        &format!("{:?}", out.to_str().unwrap()),
    );
    let scenario_path = dir.join("scenario.ron");
    std::fs::write(&scenario_path, scenario).unwrap();
    let check = soar(&["check", scenario_path.to_str().unwrap()]);
    assert_exit(&check, 0, &[]);
    assert!(String::from_utf8_lossy(&check.stdout).contains("ok  "));
}

#[test]
fn missing_and_bad_options_are_refused_naming_them() {
    let dir = scratch("errors");
    let out = dir.join("x.ron");
    let out = out.to_str().unwrap();
    let st = st_file();
    // No mass, inertia or lift limits and no template.
    let output = soar(&["import", "avl", st.as_str(), "--out", out]);
    assert_exit(&output, 2, &["--mass <KG>", "--inertia", "--cl-max"]);
    // A control the file does not have.
    let mut args = vec!["import", "avl", st.as_str(), "--out", out];
    args.extend(OPTIONS);
    args.extend(["--controls", "elevator=flap"]);
    assert_exit(
        &soar(&args),
        3,
        &["has no control `flap` (it has d1 `elevator`, d2 `aileron`, d3 `rudder`)"],
    );
    // Malformed inertia.
    let mut args = vec!["import", "avl", st.as_str(), "--out", out];
    args.extend(OPTIONS);
    args[8] = "8.0,0.7";
    assert_exit(&soar(&args), 3, &["--inertia: expected IXX,IYY,IZZ[,IXZ]"]);
    // A negative mass.
    let mut args = vec!["import", "avl", st.as_str(), "--out", out];
    args.extend(OPTIONS);
    args[6] = "-2";
    assert_exit(
        &soar(&args),
        3,
        &["--mass: expected a mass in kg (> 0), found -2"],
    );
    // A damaged .st file: the message names the file and line.
    let damaged = dir.join("damaged.st");
    let text = std::fs::read_to_string(st_file()).unwrap();
    std::fs::write(&damaged, text.replace("Cmq =  -9.856550", "Cmq = oops")).unwrap();
    let mut args = vec!["import", "avl", damaged.to_str().unwrap(), "--out", out];
    args.extend(OPTIONS);
    assert_exit(
        &soar(&args),
        3,
        &["damaged.st:51: expected a number after `Cmq =`, found `oops`"],
    );
    assert!(!std::path::Path::new(out).exists());
}

#[test]
fn unwritable_output_exits_1() {
    let dir = scratch("unwritable");
    let blocker = dir.join("a-file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let out = blocker.join("x.ron");
    let st = st_file();
    let mut args = vec!["import", "avl", st.as_str(), "--out", out.to_str().unwrap()];
    args.extend(OPTIONS);
    assert_exit(&soar(&args), 1, &["a-file"]);
}
