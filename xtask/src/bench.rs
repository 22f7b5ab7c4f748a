//! `cargo xtask bench`: the criterion benches of the workspace with short warm-up and measurement
//! times, then a compact table (name, median, change against the baseline) read from criterion's
//! own files under `target/criterion/`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

use anyhow::{Context, Result, bail};

/// Options of `cargo xtask bench`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BenchArgs {
    /// Criterion's `--warm-up-time`, s (default 1: enough for these sub-millisecond benches).
    warm_up_s: f64,
    /// Criterion's `--measurement-time`, s (default 2).
    measurement_s: f64,
    /// Save the results as this named baseline.
    save_baseline: Option<String>,
    /// Compare with this named baseline instead of the previous run.
    baseline: Option<String>,
    /// Only these packages (default: the whole workspace).
    packages: Vec<String>,
    /// Criterion's name filter.
    filter: Option<String>,
    /// Instead of the criterion benches: soar beside JSBSim (`--jsbsim`, [`crate::jsbsim`]).
    pub(crate) jsbsim: bool,
    /// Instead of the criterion benches: `soar optimize` beside yapss on Zhao's loop (`--yapss`,
    /// [`crate::yapss`]).
    pub(crate) yapss: bool,
    /// Alternate with this revision's benches (`--against REV`, [`crate::against`]).
    against: Option<String>,
    /// Rounds of `--against` and `--yapss` (default [`DEFAULT_ROUNDS`]).
    rounds: Option<usize>,
}

/// Rounds of `--against`: each round measures every benchmark once in both trees. With seven,
/// up to three rounds caught in a slow phase of the machine cannot carry the median; an A/A run
/// against HEAD (unchanged code) gave 1.029 and 0.984 for the two RK4-step benches.
pub(crate) const DEFAULT_ROUNDS: usize = 7;

impl BenchArgs {
    pub(crate) fn parse(args: &[String]) -> Result<Self> {
        let mut parsed = Self {
            warm_up_s: 1.0,
            measurement_s: 2.0,
            save_baseline: None,
            baseline: None,
            packages: Vec::new(),
            filter: None,
            jsbsim: false,
            yapss: false,
            against: None,
            rounds: None,
        };
        let mut it = args.iter();
        while let Some(arg) = it.next() {
            let mut value = |what: &str| {
                it.next()
                    .cloned()
                    .with_context(|| format!("bench: {arg} expects {what}"))
            };
            match arg.as_str() {
                "--warm-up" => parsed.warm_up_s = seconds(arg, &value("seconds")?)?,
                "--measurement" => parsed.measurement_s = seconds(arg, &value("seconds")?)?,
                "--save-baseline" => parsed.save_baseline = Some(value("a baseline name")?),
                "--baseline" => parsed.baseline = Some(value("a baseline name")?),
                "-p" | "--package" => parsed.packages.push(value("a package name")?),
                "--jsbsim" => parsed.jsbsim = true,
                "--yapss" => parsed.yapss = true,
                "--against" => parsed.against = Some(value("a revision")?),
                "--rounds" => parsed.rounds = Some(rounds(&value("a number of rounds")?)?),
                other if other.starts_with('-') => bail!(
                    "bench: unknown option `{other}`; expected --warm-up S, --measurement S, \
                     --save-baseline NAME, --baseline NAME, --against REV, --rounds N, \
                     -p PACKAGE, --jsbsim, --yapss [--rounds N] or a name filter"
                ),
                other => parsed.filter = Some(other.to_owned()),
            }
        }
        if parsed.jsbsim && args.len() > 1 {
            bail!("bench: --jsbsim takes no other option (it times whole runs, not criterion)");
        }
        let rounds_given = 2 * usize::from(parsed.rounds.is_some());
        if parsed.yapss && args.len() > 1 + rounds_given {
            bail!(
                "bench: --yapss takes no other option than --rounds N (it times whole processes, \
                 not criterion)"
            );
        }
        if parsed.save_baseline.is_some() && parsed.baseline.is_some() {
            bail!("bench: give --save-baseline or --baseline, not both");
        }
        if parsed.against.is_some() && (parsed.save_baseline.is_some() || parsed.baseline.is_some())
        {
            bail!(
                "bench: --against compares with another revision's binaries, not with a saved \
                 baseline: give --against or --save-baseline/--baseline"
            );
        }
        if parsed.rounds.is_some() && parsed.against.is_none() && !parsed.yapss {
            bail!("bench: --rounds counts the rounds of --against REV or --yapss");
        }
        Ok(parsed)
    }

    /// Warm-up and measurement time, s.
    pub(crate) fn times_s(&self) -> (f64, f64) {
        (self.warm_up_s, self.measurement_s)
    }

    /// The packages given with `-p` (empty: the whole workspace).
    pub(crate) fn packages(&self) -> &[String] {
        &self.packages
    }

    /// Criterion's name filter.
    pub(crate) fn filter(&self) -> Option<&str> {
        self.filter.as_deref()
    }

    /// Rounds of `--against` and `--yapss`.
    pub(crate) fn rounds(&self) -> usize {
        self.rounds.unwrap_or(DEFAULT_ROUNDS)
    }

    /// The `cargo bench` command line (after `cargo`).
    fn cargo_args(&self) -> Vec<String> {
        let mut args = vec!["bench".to_owned()];
        if self.packages.is_empty() {
            args.push("--workspace".to_owned());
        } else {
            for p in &self.packages {
                args.extend(["--package".to_owned(), p.clone()]);
            }
        }
        // Only the criterion targets: a library's libtest harness would reject criterion's flags.
        args.extend(["--bench".to_owned(), "*".to_owned(), "--".to_owned()]);
        args.extend([
            "--warm-up-time".to_owned(),
            self.warm_up_s.to_string(),
            "--measurement-time".to_owned(),
            self.measurement_s.to_string(),
        ]);
        if let Some(name) = &self.save_baseline {
            args.extend(["--save-baseline".to_owned(), name.clone()]);
        }
        if let Some(name) = &self.baseline {
            args.extend(["--baseline".to_owned(), name.clone()]);
        }
        if let Some(filter) = &self.filter {
            args.push(filter.clone());
        }
        args
    }
}

/// The median; NaN of nothing.
pub(crate) fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// Cargo's target folder: `CARGO_TARGET_DIR`, or `target` under the workspace root.
pub(crate) fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from)
}

/// `cargo build --release --package soar` (a no-op when it is up to date), and the binary.
pub(crate) fn build_soar(root: &Path) -> Result<PathBuf> {
    println!("+ cargo build --release --package soar");
    let status = Command::new("cargo")
        .args(["build", "--release", "--package", "soar"])
        .current_dir(root)
        .status()
        .context("could not start `cargo build`")?;
    if !status.success() {
        bail!("`cargo build --release --package soar` failed ({status})");
    }
    Ok(target_dir(root).join("release/soar"))
}

/// The Python of the virtual environment `target/<venv>`, created with `python3 -m venv` and
/// given `package` from PyPI on first use; `module` is what must import for it to count as
/// installed.
pub(crate) fn venv_python(root: &Path, venv: &str, package: &str, module: &str) -> Result<PathBuf> {
    let venv = root.join("target").join(venv);
    let python = venv.join("bin/python");
    let imports = |python: &Path| {
        Command::new(python)
            .args(["-c", &format!("import {module}")])
            .status()
            .is_ok_and(|s| s.success())
    };
    if python.is_file() && imports(&python) {
        return Ok(python);
    }
    println!("+ python3 -m venv {}", venv.display());
    let status = Command::new("python3")
        .args(["-m", "venv"])
        .arg(&venv)
        .status()
        .context("could not start `python3 -m venv` (is Python 3 with venv installed?)")?;
    if !status.success() {
        bail!("`python3 -m venv {}` failed ({status})", venv.display());
    }
    println!("+ {} -m pip install {package}", python.display());
    let status = Command::new(&python)
        .args(["-m", "pip", "install", "--quiet", package])
        .status()
        .context("could not start pip in the virtual environment")?;
    if !status.success() || !imports(&python) {
        bail!("`pip install {package}` failed ({status}): {package} comes from PyPI");
    }
    Ok(python)
}

/// The commit checked out (`git rev-parse HEAD`) and whether the working tree differs from it
/// (`git status --porcelain` prints anything): what the timed binary was built from.
pub(crate) fn head_commit(root: &Path) -> (String, bool) {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .current_dir(root)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
    };
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".to_owned());
    let dirty =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    (commit, dirty)
}

/// Seconds since the Unix epoch, now.
pub(crate) fn unix_now_s() -> u64 {
    SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// A Unix time as `YYYY-MM-DDTHH:MM:SSZ` (UTC; the proleptic Gregorian calendar of days since
/// 1970-01-01, Howard Hinnant's `civil_from_days`).
pub(crate) fn utc_date(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let seconds = unix_s % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let day_of_era = z.rem_euclid(146_097);
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let mp = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        seconds / 3600,
        seconds / 60 % 60,
        seconds % 60
    )
}

fn rounds(text: &str) -> Result<usize> {
    match text.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => bail!("bench: --rounds expects a whole number ≥ 1, got `{text}`"),
    }
}

fn seconds(option: &str, text: &str) -> Result<f64> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        _ => bail!("bench: {option} expects a number of seconds > 0, got `{text}`"),
    }
}

pub(crate) fn run(root: &Path, args: &BenchArgs) -> Result<()> {
    if args.jsbsim {
        return crate::jsbsim::run(root);
    }
    if args.yapss {
        return crate::yapss::run(root, args.rounds());
    }
    if let Some(rev) = &args.against {
        return crate::against::run(root, args, rev);
    }
    let started = SystemTime::now();
    let cargo_args = args.cargo_args();
    println!("+ cargo {}", cargo_args.join(" "));
    let status = Command::new("cargo")
        .args(&cargo_args)
        .current_dir(root)
        .status()
        .context("could not start `cargo bench`")?;
    if !status.success() {
        bail!("`cargo bench` failed ({status})");
    }
    let rows = read_results(&root.join("target/criterion"), started);
    if rows.is_empty() {
        bail!("no criterion results were written under target/criterion");
    }
    let against = args
        .baseline
        .as_deref()
        .map_or("the previous run".to_owned(), |b| format!("baseline `{b}`"));
    print!("{}", table(&rows, &against));
    Ok(())
}

/// One benchmark's result.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BenchRow {
    name: String,
    pub(crate) median_ns: f64,
    /// Relative change of the median against the baseline (0.05 = 5 % slower).
    change: Option<f64>,
}

fn json(path: &Path) -> Option<serde_json::Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

fn fresh(path: &Path, since: SystemTime) -> bool {
    std::fs::metadata(path)
        .and_then(|m| m.modified())
        .is_ok_and(|t| t >= since)
}

/// Every benchmark criterion wrote since `since`: `<id>/new/estimates.json` (and the
/// `<id>/change/estimates.json` it compared with, when it did).
pub(crate) fn read_results(dir: &Path, since: SystemTime) -> Vec<BenchRow> {
    let mut new_dirs = Vec::new();
    collect_new_dirs(dir, &mut new_dirs);
    let mut rows: Vec<BenchRow> = new_dirs
        .into_iter()
        .filter_map(|new| {
            let estimates = new.join("estimates.json");
            if !fresh(&estimates, since) {
                return None;
            }
            let median_ns = json(&estimates)?["median"]["point_estimate"].as_f64()?;
            let name = json(&new.join("benchmark.json"))
                .and_then(|b| b["full_id"].as_str().map(str::to_owned))
                .unwrap_or_else(|| {
                    new.parent()
                        .map_or_else(String::new, |p| p.display().to_string())
                });
            let change_file = new.parent()?.join("change/estimates.json");
            let change = fresh(&change_file, since)
                .then(|| json(&change_file))
                .flatten()
                .and_then(|c| c["median"]["point_estimate"].as_f64());
            Some(BenchRow {
                name,
                median_ns,
                change,
            })
        })
        .collect();
    rows.sort_by(|a, b| a.name.cmp(&b.name));
    rows
}

fn collect_new_dirs(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if !path.is_dir() {
            continue;
        }
        match path.file_name().and_then(|n| n.to_str()) {
            Some("new") => out.push(path),
            Some("report" | "base" | "change") => {}
            _ => collect_new_dirs(&path, out),
        }
    }
}

pub(crate) fn format_ns(ns: f64) -> String {
    if ns < 1e3 {
        format!("{ns:.1} ns")
    } else if ns < 1e6 {
        format!("{:.2} µs", ns / 1e3)
    } else if ns < 1e9 {
        format!("{:.2} ms", ns / 1e6)
    } else {
        format!("{:.2} s", ns / 1e9)
    }
}

fn table(rows: &[BenchRow], against: &str) -> String {
    let width = rows
        .iter()
        .map(|r| r.name.chars().count())
        .max()
        .unwrap_or(4)
        .max(4);
    let mut out = format!("\n{:<width$}  {:>12}  {:>9}\n", "name", "median", "change");
    for r in rows {
        let change = r
            .change
            .map_or("—".to_owned(), |c| format!("{:+.1} %", 100.0 * c));
        let _ = writeln!(
            out,
            "{:<width$}  {:>12}  {:>9}",
            r.name,
            format_ns(r.median_ns),
            change
        );
    }
    let _ = writeln!(
        out,
        "\nchange: median against {against} (criterion's change/estimates.json; — when there \
         was nothing to compare with)"
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<BenchArgs> {
        BenchArgs::parse(&args.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>())
    }

    #[test]
    fn defaults_run_every_bench_target_briefly() {
        let a = parse(&[]).unwrap();
        assert_eq!(
            a.cargo_args().join(" "),
            "bench --workspace --bench * -- --warm-up-time 1 --measurement-time 2"
        );
    }

    #[test]
    fn options_reach_criterion() {
        let a = parse(&[
            "--warm-up",
            "0.5",
            "--measurement",
            "3",
            "--baseline",
            "main",
            "-p",
            "soar-dynamics",
            "rk4",
        ])
        .unwrap();
        assert_eq!(
            a.cargo_args().join(" "),
            "bench --package soar-dynamics --bench * -- --warm-up-time 0.5 --measurement-time 3 --baseline main rk4"
        );
        assert!(parse(&["--warm-up", "-1"]).is_err());
        assert!(parse(&["--save-baseline", "a", "--baseline", "b"]).is_err());
        assert!(parse(&["--bogus"]).is_err());
        assert!(parse(&["--jsbsim"]).unwrap().jsbsim);
        assert!(parse(&["--jsbsim", "rk4"]).is_err());
    }

    #[test]
    fn the_median_of_an_even_count_is_the_mean_of_the_middle_two() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(Vec::new()).is_nan());
    }

    #[test]
    fn against_takes_a_revision_and_rounds() {
        let a = parse(&[
            "--against",
            "HEAD~3",
            "--rounds",
            "9",
            "-p",
            "soar-dynamics",
            "rk4",
        ])
        .unwrap();
        assert_eq!(a.against.as_deref(), Some("HEAD~3"));
        assert_eq!(a.rounds(), 9);
        assert_eq!(a.packages(), ["soar-dynamics".to_owned()]);
        assert_eq!(a.filter(), Some("rk4"));
        assert_eq!(
            parse(&["--against", "main"]).unwrap().rounds(),
            DEFAULT_ROUNDS
        );
        assert!(parse(&["--against"]).is_err());
        assert!(parse(&["--against", "main", "--rounds", "0"]).is_err());
        assert!(parse(&["--rounds", "3"]).is_err());
        assert!(parse(&["--against", "main", "--baseline", "b"]).is_err());
    }

    #[test]
    fn yapss_takes_rounds_and_nothing_else() {
        let a = parse(&["--yapss"]).unwrap();
        assert!(a.yapss && !a.jsbsim);
        assert_eq!(a.rounds(), DEFAULT_ROUNDS);
        assert_eq!(parse(&["--yapss", "--rounds", "3"]).unwrap().rounds(), 3);
        assert_eq!(parse(&["--rounds", "3", "--yapss"]).unwrap().rounds(), 3);
        assert!(parse(&["--yapss", "--rounds", "0"]).is_err());
        assert!(parse(&["--yapss", "rk4"]).is_err());
        assert!(parse(&["--yapss", "--jsbsim"]).is_err());
        assert!(parse(&["--yapss", "--against", "main"]).is_err());
    }

    #[test]
    fn dates_are_utc_calendar_dates() {
        assert_eq!(utc_date(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc_date(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(utc_date(1_798_462_454), "2026-12-28T12:54:14Z");
    }

    #[test]
    fn the_table_shows_median_and_change() {
        let rows = [BenchRow {
            name: "six_dof/rk4_step".into(),
            median_ns: 855.4,
            change: Some(-0.031),
        }];
        let t = table(&rows, "the previous run");
        assert!(t.contains("855.4 ns") && t.contains("-3.1 %"), "{t}");
    }
}
