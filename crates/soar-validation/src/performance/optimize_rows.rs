//! Section 7's `soar optimize` rows, read from what the xtask wrote under `target/`:
//!
//! - the optimize matrix (`cargo xtask optimize-matrix`, `target/optimize-matrix/results.json`):
//!   every shipped scenario × objective × turn, one summary row against issue 28's "every case
//!   within 60 s, exit 0 or 3", and one row per case (exit code, wall time, result line);
//! - `soar optimize` beside yapss on Zhao's loop (`cargo xtask bench --yapss`,
//!   `target/bench-yapss/results.json`): the ratio of the whole processes' medians against
//!   issue 28's "at least 2× faster".
//!
//! Each says "not run" when its file is missing.

use std::path::Path;

use super::age_h;
use crate::report::{Digits, Row};

/// The wall time every case must end within, s (issue 28).
const TARGET_S: f64 = 60.0;

/// How much faster than yapss the `soar optimize` process must be (issue 28).
const YAPSS_TARGET_RATIO: f64 = 2.0;

/// The characters of a case's result line the report keeps.
const RESULT_CHARS: usize = 100;

fn read_json(path: &Path) -> Option<serde_json::Value> {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|text| serde_json::from_str(&text).ok())
}

/// `text` cut to `n` characters (not bytes), with `…` where it was cut.
fn shorten(text: &str, n: usize) -> String {
    if text.chars().count() <= n {
        text.to_owned()
    } else {
        text.chars().take(n.saturating_sub(1)).collect::<String>() + "…"
    }
}

/// How a case ended, in words: `exit 0`, `killed`, `signal`.
fn ending(case: &serde_json::Value) -> String {
    if case["killed"].as_bool() == Some(true) {
        "killed".to_owned()
    } else {
        case["exit_code"]
            .as_i64()
            .map_or("signal".to_owned(), |c| format!("exit {c}"))
    }
}

/// The commit line of a results file: the short commit, and whether the tree was modified.
fn built_from(results: &serde_json::Value) -> String {
    let commit: String = results["commit"]
        .as_str()
        .unwrap_or("?")
        .chars()
        .take(7)
        .collect();
    let modified = if results["working_tree_modified"].as_bool() == Some(true) {
        " with uncommitted changes"
    } else {
        ""
    };
    format!("built at {commit}{modified}")
}

/// The optimize matrix: a summary row and one row per case, or a row saying it was not run.
pub(super) fn matrix_rows(root: &Path) -> Vec<Row> {
    let key = "performance.optimize_matrix";
    let quantity = "soar optimize: every shipped scenario × min-wind, progress:upwind, energy × \
                    weave, loop";
    let results = read_json(&root.join("target/optimize-matrix/results.json"));
    let cases = results
        .as_ref()
        .and_then(|r| r["cases"].as_array())
        .filter(|c| !c.is_empty());
    let (Some(r), Some(cases)) = (&results, cases) else {
        return vec![Row::not_run(
            key,
            quantity,
            "every case within 60 s, exit 0 or 3 (issue 28)",
            "no target/optimize-matrix/results.json: run `cargo xtask optimize-matrix`",
        )];
    };
    let count = |f: &dyn Fn(&serde_json::Value) -> bool| cases.iter().filter(|c| f(c)).count();
    let killed = |c: &serde_json::Value| c["killed"].as_bool() == Some(true);
    let exit =
        |c: &serde_json::Value, code: i64| !killed(c) && c["exit_code"].as_i64() == Some(code);
    let exit_0 = count(&|c| exit(c, 0));
    let exit_3 = count(&|c| exit(c, 3));
    let exit_1_or_killed = count(&|c| exit(c, 1) || killed(c));
    let other = cases.len() - exit_0 - exit_3 - exit_1_or_killed;
    let walls: Vec<f64> = cases.iter().filter_map(|c| c["wall_s"].as_f64()).collect();
    let max_wall_s = walls.iter().copied().fold(f64::NAN, f64::max);
    let within = walls.iter().filter(|&&w| w <= TARGET_S).count();
    let machine = r["machine"].as_str().unwrap_or("unknown machine");
    let time_limit = r["time_limit_s"]
        .as_f64()
        .map_or("soar's default --time-limit".to_owned(), |s| {
            format!("--time-limit {s}")
        });
    let watchdog = r["watchdog_s"].as_f64().unwrap_or(f64::NAN);
    let note = format!(
        "`cargo xtask optimize-matrix`: {} cases, {within} ended within {TARGET_S:.0} s; \
         {exit_0} exit 0, {exit_3} exit 3, {exit_1_or_killed} exit 1 or killed by the \
         {watchdog:.0}-s watchdog, {other} other; {time_limit}; an exit 3 must be a true \
         infeasibility (still air, uniform wind): see the cases' rows; release binary {}; \
         {machine}; measured {:.1} h before this report",
        cases.len(),
        built_from(r),
        age_h(r),
    );
    let agrees =
        within == cases.len() && exit_1_or_killed == 0 && other == 0 && !max_wall_s.is_nan();
    let mut rows = vec![
        Row::claim(
            format!("{key}.summary"),
            format!(
                "{quantity}: cases ending exit 0 · exit 3 · exit 1 or killed; longest wall time"
            ),
            "every case within 60 s, exit 0 or 3 (issue 28)",
            format!(
                "{exit_0} · {exit_3} · {exit_1_or_killed} of {}; longest {max_wall_s:.1} s",
                cases.len()
            ),
            Some(max_wall_s),
            agrees,
            note,
        )
        .machine_dependent(),
    ];
    rows.extend(cases.iter().filter_map(|c| {
        let scenario = c["scenario"].as_str()?;
        let objective = c["objective"].as_str()?;
        let turn = c["turn"].as_str()?;
        let wall_s = c["wall_s"].as_f64()?;
        let result = shorten(c["result"].as_str().unwrap_or(""), RESULT_CHARS);
        Some(
            Row::measured(
                format!("{key}.{scenario}.{objective}.{turn}"),
                format!("soar optimize {scenario} --objective {objective} --turn {turn}"),
                "s",
                wall_s,
                Digits::Fixed(2),
                format!("{}: {result}", ending(c)),
            )
            .machine_dependent(),
        )
    }));
    rows
}

/// `soar optimize` beside yapss on Zhao's loop, or a row saying it was not run.
pub(super) fn yapss_rows(root: &Path) -> Vec<Row> {
    let key = "performance.yapss";
    let quantity = "soar optimize / yapss, Zhao's loop, whole process";
    let source = format!("soar at least {YAPSS_TARGET_RATIO:.0}× faster (issue 28)");
    let results = read_json(&root.join("target/bench-yapss/results.json"));
    let number = |pointer: &str| {
        results
            .as_ref()
            .and_then(|r| r.pointer(pointer))
            .and_then(serde_json::Value::as_f64)
    };
    let (Some(r), Some(ratio)) = (&results, number("/ratio_yapss_over_soar")) else {
        return vec![Row::not_run(
            key,
            quantity,
            source,
            "no target/bench-yapss/results.json: run `cargo xtask bench --yapss`",
        )];
    };
    let n = |pointer: &str, decimals: usize| {
        number(pointer).map_or("?".to_owned(), |v| format!("{v:.decimals$}"))
    };
    let version = r
        .pointer("/yapss/version")
        .and_then(serde_json::Value::as_str)
        .unwrap_or("?");
    let machine = r["machine"].as_str().unwrap_or("unknown machine");
    let note = format!(
        "`cargo xtask bench --yapss`, median of {} alternating rounds, whole process: soar {} s \
         ({}–{} s; solve_time_s {} s), yapss {version} {} s ({}–{} s; its dynamic_soaring \
         example, LGL 50 × 6, IPOPT with second derivatives: solve() {} s, IPOPT {} s + NLP \
         evaluations {} s, import {} s); rounds' ratios {}–{}×; β soar {} 1/s, yapss {} 1/s; \
         soar {}; {machine}; measured {:.1} h before this report",
        n("/rounds", 0),
        n("/soar/process_median_s", 3),
        n("/soar/process_range_s/0", 3),
        n("/soar/process_range_s/1", 3),
        n("/soar/solve_time_median_s", 3),
        n("/yapss/process_median_s", 3),
        n("/yapss/process_range_s/0", 3),
        n("/yapss/process_range_s/1", 3),
        n("/yapss/solve_median_s", 3),
        n("/yapss/ipopt_median_s", 3),
        n("/yapss/nlp_evaluations_median_s", 3),
        n("/yapss/import_median_s", 3),
        n("/ratio_range/0", 2),
        n("/ratio_range/1", 2),
        n("/soar/beta_per_s", 6),
        n("/yapss/beta_per_s", 6),
        built_from(r),
        age_h(r),
    );
    vec![
        Row::claim(
            key,
            quantity,
            source,
            format!("{ratio:.2}×"),
            Some(ratio),
            ratio >= YAPSS_TARGET_RATIO,
            note,
        )
        .machine_dependent(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Verdict;

    fn scratch(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("soar-{name}-{}", std::process::id()))
    }

    /// A summary row and one row per case of what `cargo xtask optimize-matrix` writes, and
    /// "not run" without it.
    #[test]
    fn matrix_rows_read_the_matrix() {
        let root = scratch("optimize-matrix-rows");
        let missing = matrix_rows(&root);
        assert_eq!((missing.len(), missing[0].verdict), (1, Verdict::NotRun));
        let dir = root.join("target/optimize-matrix");
        std::fs::create_dir_all(&dir).unwrap();
        let long = "é".repeat(150);
        std::fs::write(
            dir.join("results.json"),
            format!(
                r#"{{"machine": "test CPU", "measured_unix_s": 0, "commit": "05065bc0123",
                    "working_tree_modified": true, "watchdog_s": 90, "time_limit_s": null,
                    "cases": [
                    {{"scenario": "zhao", "objective": "min-wind", "turn": "loop",
                      "exit_code": 0, "killed": false, "wall_s": 1.25,
                      "result": "converged and verified"}},
                    {{"scenario": "still", "objective": "energy", "turn": "weave",
                      "exit_code": 3, "killed": false, "wall_s": 0.1, "result": "error: still air"}},
                    {{"scenario": "barnes", "objective": "progress:upwind", "turn": "weave",
                      "exit_code": null, "killed": true, "wall_s": 90.0, "result": "{long}"}}]}}"#
            ),
        )
        .unwrap();
        let rows = matrix_rows(&root);
        std::fs::remove_dir_all(&root).unwrap();
        assert_eq!(rows.len(), 4);
        assert_eq!(rows[0].key, "performance.optimize_matrix.summary");
        assert_eq!(rows[0].soar, "1 · 1 · 1 of 3; longest 90.0 s");
        assert_eq!(rows[0].verdict, Verdict::Differs);
        for part in [
            "2 ended within 60 s",
            "90-s watchdog",
            "05065bc with uncommitted",
            "test CPU",
        ] {
            assert!(rows[0].note.contains(part), "{part}: {}", rows[0].note);
        }
        assert_eq!(
            rows[1].key,
            "performance.optimize_matrix.zhao.min-wind.loop"
        );
        assert_eq!(rows[1].soar_value, Some(1.25));
        assert_eq!(rows[1].note, "exit 0: converged and verified");
        assert_eq!(rows[2].note, "exit 3: error: still air");
        assert!(
            rows[3]
                .quantity
                .contains("barnes --objective progress:upwind --turn weave")
        );
        assert_eq!(
            rows[3].note.chars().count(),
            "killed: ".len() + RESULT_CHARS
        );
        assert!(rows[3].note.ends_with('…'), "{}", rows[3].note);
    }

    /// The row reads what `cargo xtask bench --yapss` writes, and says "not run" without it.
    #[test]
    fn yapss_rows_read_the_bench_results() {
        let root = scratch("yapss-rows");
        assert_eq!(yapss_rows(&root)[0].verdict, Verdict::NotRun);
        let dir = root.join("target/bench-yapss");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("results.json"),
            r#"{"machine": "test CPU", "measured_unix_s": 0, "commit": "abcdef0123", "rounds": 7,
                "soar": {"process_median_s": 0.8, "process_range_s": [0.7, 1.0],
                         "solve_time_median_s": 0.6, "beta_per_s": 0.0635867},
                "yapss": {"version": "0.2.3", "process_median_s": 3.2,
                          "process_range_s": [3.0, 3.5], "solve_median_s": 1.1,
                          "ipopt_median_s": 0.53, "nlp_evaluations_median_s": 0.26,
                          "import_median_s": 1.8, "beta_per_s": 0.0635866},
                "ratio_yapss_over_soar": 4.0, "ratio_range": [3.1, 4.6]}"#,
        )
        .unwrap();
        let rows = yapss_rows(&root);
        std::fs::remove_dir_all(&root).unwrap();
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0].key, "performance.yapss");
        assert_eq!(rows[0].soar_value, Some(4.0));
        assert_eq!(rows[0].verdict, Verdict::Agrees);
        for part in [
            "7 alternating rounds",
            "soar 0.800 s (0.700–1.000 s; solve_time_s 0.600 s)",
            "yapss 0.2.3 3.200 s",
            "IPOPT 0.530 s",
            "ratios 3.10–4.60×",
            "β soar 0.063587 1/s, yapss 0.063587 1/s",
            "built at abcdef0;",
            "test CPU",
        ] {
            assert!(rows[0].note.contains(part), "{part}: {}", rows[0].note);
        }
    }
}
