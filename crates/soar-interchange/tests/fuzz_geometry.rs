//! Fuzz target of the geometry loader (issue 32; the scenario and airframe loaders' is
//! crates/soar-scenario/tests/fuzz_loaders.rs): the shipped geometry files mutated by deletions,
//! insertions of RON tokens and hostile numbers, and random field values, are parsed and, when
//! they parse, converted (with `--spans` for some) — `Ok` or `Err`, never a panic. Few cases so
//! that it runs briefly in `cargo test`; `PROPTEST_CASES=2000` runs it long.

use std::path::Path;

use proptest::prelude::*;
use soar_interchange::geometry::{GeometryFile, convert_geometry, convert_geometry_spans};

/// Cases per property in `cargo test` (assumed: each conversion of a small lattice takes a few
/// milliseconds in the dev profile).
const CASES: u32 = 32;

/// Lattices larger than this are parsed but not converted (assumed: a fuzz case must stay in
/// milliseconds; the panel limit itself is soar-vlm's tests').
const MAX_FUZZ_PANELS: usize = 600;

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CASES)
}

fn geometry(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../../aircraft-data/geometry/{name}.ron"));
    std::fs::read_to_string(path).expect("a shipped geometry")
}

const TOKENS: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "//",
    "\n",
    "Some(",
    "None",
    "true",
    "false",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "0",
    "-0.0",
    "1e-300",
    "-1",
    "18446744073709551615",
    "ü",
    "Flat",
    "Naca4(\"9999\")",
    "Naca4(\"2012\")",
    "Line([(0.0, 0.0)])",
    "mirror: true",
    "mirror: false",
    "Uniform",
    "Sine",
];

/// Numbers substituted for one of the file's numbers.
const NUMBERS: &[&str] = &[
    "NaN", "inf", "-inf", "0.0", "-0.0", "1e308", "-1e308", "1e-300", "-1.0", "1e9", "1e-9", "0.5",
    "-0.5", "3000", "0", "1",
];

#[derive(Debug, Clone)]
enum Edit {
    Delete {
        at: f64,
        len: usize,
    },
    Insert {
        at: f64,
        token: usize,
    },
    /// Replace the k-th number of the text (counted modulo the numbers it has).
    Number {
        k: usize,
        value: usize,
    },
    /// Negate the k-th number.
    Negate {
        k: usize,
    },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (0.0..1.0f64, 0usize..30).prop_map(|(at, len)| Edit::Delete { at, len }),
        (0.0..1.0f64, 0..TOKENS.len()).prop_map(|(at, token)| Edit::Insert { at, token }),
        (any::<usize>(), 0..NUMBERS.len()).prop_map(|(k, value)| Edit::Number { k, value }),
        (any::<usize>()).prop_map(|k| Edit::Negate { k }),
    ]
}

fn boundary(text: &str, at: f64) -> usize {
    let mut i = ((text.len() as f64 * at) as usize).min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Byte ranges of the numbers outside comments.
fn numbers(text: &str) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let b = text.as_bytes();
    let mut i = 0;
    let mut in_comment = false;
    while i < b.len() {
        if in_comment {
            if b[i] == b'\n' {
                in_comment = false;
            }
            i += 1;
            continue;
        }
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            in_comment = true;
            i += 2;
            continue;
        }
        let starts = b[i].is_ascii_digit()
            && (i == 0
                || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'"'));
        if starts {
            let s = i;
            while i < b.len()
                && (b[i].is_ascii_digit() || b[i] == b'.' || b[i] == b'e' || b[i] == b'-')
            {
                i += 1;
            }
            out.push(s..i);
        } else {
            i += 1;
        }
    }
    out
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
            Edit::Number { k, value } => {
                let n = numbers(&t);
                if !n.is_empty() {
                    let r = n[k % n.len()].clone();
                    t.replace_range(r, NUMBERS[value]);
                }
            }
            Edit::Negate { k } => {
                let n = numbers(&t);
                if !n.is_empty() {
                    let r = n[k % n.len()].clone();
                    t.insert(r.start, '-');
                }
            }
        }
    }
    t
}

fn panels(g: &GeometryFile) -> usize {
    soar_vlm::Configuration {
        surfaces: g.surfaces.clone(),
        reference: g.reference,
    }
    .panel_count()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn a_mutated_geometry_converts_as_ok_or_err(
        file in 0usize..2,
        edits in prop::collection::vec(edit(), 1..5),
        spans in prop::option::of(prop::collection::vec(-1.0..8.0f64, 1..3)),
    ) {
        let name = ["albatross-uav", "thesis-uav"][file];
        let text = apply(&geometry(name), &edits);
        let Ok(g) = GeometryFile::parse(&text, "fuzz.ron") else { return Ok(()) };
        if panels(&g) > MAX_FUZZ_PANELS {
            return Ok(());
        }
        if let Ok(out) = convert_geometry(&g, "fuzz.ron") {
            // What converts is an airframe with finite coefficients at α_ref.
            prop_assert!(out.solution.stability.lift.is_finite());
        }
        if let Some(spans) = spans {
            // Only spans that keep the telescoped wing small (its panels scale with length).
            if spans.iter().all(|b| *b < 2.0 * g.reference.span_m) {
                let _ = convert_geometry_spans(&g, "fuzz.ron", &spans);
            }
        }
    }

    #[test]
    fn random_text_parses_as_ok_or_err(text in ".{0,300}") {
        let _ = GeometryFile::parse(&text, "fuzz.ron");
    }
}

#[test]
fn the_unmutated_geometries_convert() {
    for name in ["albatross-uav", "thesis-uav"] {
        let g = GeometryFile::parse(&geometry(name), "x.ron").expect("parses");
        assert!(panels(&g) <= MAX_FUZZ_PANELS, "{name}: {}", panels(&g));
        convert_geometry(&g, "x.ron").expect("converts");
    }
    // The number edit finds the file's numbers (not those in comments or names).
    let n = numbers("(a: 1.5, b2: 3, // 7\n c: \"x9\", d: -2e-3)");
    assert_eq!(n.len(), 3);
}
