//! Fuzz target of the RON loaders and the `--set` splice (issue 32): hostile text — random
//! bytes, and the shipped scenario and airframe files mutated by deletions, insertions of RON
//! tokens and duplications, spliced with random overrides — gives `Ok` or `Err`, never a panic.
//! A proptest with few cases so that it runs briefly inside `cargo test` (CI);
//! `PROPTEST_CASES=5000 cargo test -p soar-scenario --test fuzz_loaders --release` runs it long.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use soar_scenario::overrides::{Override, apply_overrides};

/// Cases per property in `cargo test` (assumed: about a second per property in the dev
/// profile; each case parses and validates a whole scenario several times).
const CASES: u32 = 48;

/// [`CASES`], or `PROPTEST_CASES` when set (a long run).
fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CASES)
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scenario_path() -> PathBuf {
    root().join("scenarios/sachs-albatross-log-shear.ron")
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).expect("a shipped file")
}

/// RON's significant tokens and hostile values, inserted by the mutations.
const TOKENS: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    ":",
    "\"",
    "'",
    "//",
    "/*",
    "*/",
    "\n",
    "r#",
    "#",
    "Some(",
    "None",
    "true",
    "false",
    "NaN",
    "inf",
    "-inf",
    "nan",
    "1e308",
    "1e309",
    "-1e308",
    "0x1F",
    "-0.0",
    "0",
    "18446744073709551616",
    "-9223372036854775809",
    "1.0",
    "1e-320",
    "ü",
    "\u{0}",
    "\u{feff}",
    "duration_s",
    "airframe",
    "wind",
    "Still",
    "LogarithmicShear(",
    "..",
    "=",
    "\\",
    "\"\\u{d800}\"",
    "b\"x\"",
    "()",
    "[]",
    "\t",
    " ",
];

/// One edit of a text, at a fraction of its length.
#[derive(Debug, Clone)]
enum Edit {
    Delete { at: f64, len: usize },
    Insert { at: f64, token: usize },
    Duplicate { at: f64, len: usize },
    Truncate { at: f64 },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (0.0..1.0f64, 0usize..40).prop_map(|(at, len)| Edit::Delete { at, len }),
        (0.0..1.0f64, 0..TOKENS.len()).prop_map(|(at, token)| Edit::Insert { at, token }),
        (0.0..1.0f64, 0usize..80).prop_map(|(at, len)| Edit::Duplicate { at, len }),
        (0.0..1.0f64).prop_map(|at| Edit::Truncate { at }),
    ]
}

/// The char boundary nearest below `at` × the length.
fn boundary(text: &str, at: f64) -> usize {
    let mut i = ((text.len() as f64 * at) as usize).min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut t = text.to_owned();
    for e in edits {
        match *e {
            Edit::Delete { at, len } => {
                let a = boundary(&t, at);
                let mut b = (a + len).min(t.len());
                while !t.is_char_boundary(b) {
                    b -= 1;
                }
                t.replace_range(a..b, "");
            }
            Edit::Insert { at, token } => {
                let a = boundary(&t, at);
                t.insert_str(a, TOKENS[token]);
            }
            Edit::Duplicate { at, len } => {
                let a = boundary(&t, at);
                let mut b = (a + len).min(t.len());
                while !t.is_char_boundary(b) {
                    b -= 1;
                }
                let copy = t[a..b].to_owned();
                t.insert_str(b, &copy);
            }
            Edit::Truncate { at } => {
                let a = boundary(&t, at);
                t.truncate(a);
            }
        }
    }
    t
}

/// Override paths: the scenario's own, and hostile ones.
const PATHS: &[&str] = &[
    "duration_s",
    "wind.reference.speed_mps",
    "wind",
    "initial.airspeed_mps",
    "initial.altitude_m",
    "integrator.dt_s",
    "integrator",
    "output.sample_interval_s",
    "stop.ground_height_m",
    "model.controller.lift_coefficient",
    "model",
    "airframe",
    "name",
    "wind.reference",
    "initial.0",
    "optimize.objective",
    "no_such_field",
    "wind.reference.speed_mps.deeper",
    "r#type",
    "a..b",
    "0",
    "18446744073709551616",
];

/// Override values: numbers, RON fragments, unbalanced text.
const VALUES: &[&str] = &[
    "NaN",
    "inf",
    "-inf",
    "nan",
    "1e308",
    "-1",
    "0",
    "1e-300",
    "1e30",
    "Still",
    "\"x\"",
    "(",
    ")",
    "((((((((",
    "]",
    "Some(",
    "None",
    "\"../../../../etc/passwd\"",
    "\"/dev/urandom\"",
    "[1,2,",
    "Rk4(dt_s: 0.0)",
    "Rk4(dt_s: 1e-12)",
    "LogarithmicShear()",
    "// comment",
    "/* open",
    "true",
    "\"\\\"\"",
    "r#\"raw\"#",
    "1.0, extra: 2.0",
    "x: 1",
    "ü",
];

fn an_override() -> impl Strategy<Value = String> {
    prop_oneof![
        (0..PATHS.len(), 0..VALUES.len()).prop_map(|(p, v)| format!("{}={}", PATHS[p], VALUES[v])),
        (0..PATHS.len(), any::<f64>()).prop_map(|(p, v)| format!("{}={v:?}", PATHS[p])),
        ".{0,40}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    /// Random text as a scenario.
    #[test]
    fn random_text_loads_as_ok_or_err(text in ".{0,300}") {
        let _ = soar_scenario::load_scenario_str(&text, &scenario_path(), &[]);
    }

    /// The shipped scenario mutated.
    #[test]
    fn a_mutated_scenario_loads_as_ok_or_err(edits in prop::collection::vec(edit(), 1..6)) {
        let text = apply(&read(&scenario_path()), &edits);
        let _ = soar_scenario::load_scenario_str(&text, &scenario_path(), &[]);
    }

    /// `--set` arguments parsed, spliced into the shipped (or a mutated) scenario and loaded.
    #[test]
    fn overrides_splice_and_load_as_ok_or_err(
        arguments in prop::collection::vec(an_override(), 1..4),
        edits in prop::collection::vec(edit(), 0..3),
    ) {
        let text = apply(&read(&scenario_path()), &edits);
        let overrides: Vec<Override> =
            arguments.iter().filter_map(|a| a.parse::<Override>().ok()).collect();
        if let Ok(spliced) = apply_overrides(&text, &overrides) {
            // The splice keeps everything but the values it replaced or appended.
            prop_assert!(!overrides.is_empty() || spliced == text);
        }
        let _ = soar_scenario::load_scenario_str(&text, &scenario_path(), &overrides);
    }

    /// Every shipped airframe file mutated.
    #[test]
    fn a_mutated_airframe_loads_as_ok_or_err(
        file in 0usize..4,
        edits in prop::collection::vec(edit(), 1..6),
    ) {
        let names = ["wandering-albatross", "albatross-uav", "thesis-uav", "zhao-glider"];
        let path = root().join(format!("aircraft-data/{}.ron", names[file]));
        let text = apply(&read(&path), &edits);
        let _ = soar_aero::AirframeFile::from_ron_str(&text, "fuzz.ron");
    }
}

/// The fuzz target's own check: the unmutated files load, so the mutations start from valid
/// text (a fuzz target fed only broken text would test the first parse error alone).
#[test]
fn the_unmutated_files_load() {
    let text = read(&scenario_path());
    assert!(soar_scenario::load_scenario_str(&text, &scenario_path(), &[]).is_ok());
    let ok: Override = "wind.reference.speed_mps=NaN".parse().expect("an override");
    let e = soar_scenario::load_scenario_str(&text, &scenario_path(), &[ok])
        .expect_err("NaN wind")
        .to_string();
    assert!(e.contains("speed_mps") && e.contains("finite"), "{e}");
    for name in [
        "wandering-albatross",
        "albatross-uav",
        "thesis-uav",
        "zhao-glider",
    ] {
        let path = root().join(format!("aircraft-data/{name}.ron"));
        assert!(
            soar_aero::AirframeFile::from_ron_str(&read(&path), "x.ron").is_ok(),
            "{name}"
        );
    }
}
