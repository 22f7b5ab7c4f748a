//! `cargo xtask bench --against REV`: the criterion benches of the working tree beside the same
//! benches of another revision, alternating bench by bench, on one machine in one invocation.
//!
//! Two criterion runs minutes apart cannot be compared on a machine whose speed moves by a third
//! within seconds (this project's 2-core VM: the same bench binary measured 844–1042 ns for one
//! RK4 step within an hour). Here each round runs one benchmark of both trees back to back, in
//! alternating order (current then other, other then current), so the ratio of one round compares
//! two measurements seconds apart; the median of the rounds' ratios is reported with their range.
//!
//! - The other revision is exported with `git archive` into
//!   `target/bench-against/src-<commit>` (no worktree is registered) and built there with its own
//!   target folder, `target/bench-against/target-<commit>`: the first use of a revision is a cold
//!   build of its benches.
//! - Only benchmarks that both trees have (same bench target, same criterion id) are run.
//! - Each run writes criterion's files under `target/bench-against/criterion/`
//!   (`CRITERION_HOME`), not into either tree's own history.
//! - The result goes to `target/bench-against/results.json`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::SystemTime;

use anyhow::{Context, Result, bail};

use crate::bench::{BenchArgs, format_ns, median, read_results, target_dir};

/// One criterion bench executable: its package and bench target, and where cargo built it.
#[derive(Debug, Clone, PartialEq)]
struct BenchBinary {
    /// `package/target`, the key that pairs a binary of one tree with the other's.
    key: String,
    executable: PathBuf,
}

/// One benchmark of both trees, measured over the rounds.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Comparison {
    pub(crate) name: String,
    /// Criterion's median of each round, ns: the working tree's.
    pub(crate) current_ns: Vec<f64>,
    /// The same rounds, the other revision's.
    pub(crate) other_ns: Vec<f64>,
}

/// The summary of one [`Comparison`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Summary {
    pub(crate) current_median_ns: f64,
    pub(crate) other_median_ns: f64,
    /// Median over rounds of `current / other` (0.8 = the working tree takes 80 % of the time).
    pub(crate) ratio_median: f64,
    pub(crate) ratio_min: f64,
    pub(crate) ratio_max: f64,
}

impl Comparison {
    /// Ratios are taken round by round, never between medians: a round's two runs are seconds
    /// apart, two medians are not.
    pub(crate) fn summary(&self) -> Summary {
        let ratios: Vec<f64> = self
            .current_ns
            .iter()
            .zip(&self.other_ns)
            .map(|(c, o)| c / o)
            .collect();
        Summary {
            current_median_ns: median(self.current_ns.clone()),
            other_median_ns: median(self.other_ns.clone()),
            ratio_median: median(ratios.clone()),
            ratio_min: ratios.iter().copied().fold(f64::INFINITY, f64::min),
            ratio_max: ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// The full commit hash `rev` names.
fn commit(root: &Path, rev: &str) -> Result<String> {
    let output = Command::new("git")
        .args(["rev-parse", "--verify", "--quiet"])
        .arg(format!("{rev}^{{commit}}"))
        .current_dir(root)
        .output()
        .context("could not start git")?;
    let hash = String::from_utf8_lossy(&output.stdout).trim().to_owned();
    if !output.status.success() || hash.len() < 12 {
        bail!("bench: --against `{rev}` is not a commit of this repository");
    }
    Ok(hash)
}

/// The commit's files in `dir` (`git archive | tar -x`), unless a complete export is there.
fn export(root: &Path, hash: &str, dir: &Path) -> Result<()> {
    let done = dir.join(".exported");
    if done.is_file() {
        return Ok(());
    }
    if dir.exists() {
        std::fs::remove_dir_all(dir).with_context(|| format!("removing {}", dir.display()))?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    println!("+ git archive {hash} | tar -x -C {}", dir.display());
    let mut archive = Command::new("git")
        .args(["archive", "--format=tar", hash])
        .current_dir(root)
        .stdout(Stdio::piped())
        .spawn()
        .context("could not start `git archive`")?;
    let stdout = archive.stdout.take().context("git archive's output")?;
    let tar = Command::new("tar")
        .arg("-x")
        .arg("-C")
        .arg(dir)
        .stdin(stdout)
        .status()
        .context("could not start tar")?;
    let archived = archive.wait().context("waiting for git archive")?;
    if !archived.success() || !tar.success() {
        bail!("exporting {hash} into {} failed", dir.display());
    }
    std::fs::write(&done, hash).with_context(|| format!("writing {}", done.display()))?;
    Ok(())
}

/// The package name of a cargo `package_id` (`path+file:///…/crates/soar-dynamics#0.1.0` or
/// `path+file:///…#soar-dynamics@0.1.0`).
fn package_name(package_id: &str) -> String {
    let fragment = package_id.rsplit('#').next().unwrap_or(package_id);
    match fragment.split_once('@') {
        Some((name, _)) => name.to_owned(),
        // `…/soar-dynamics#0.1.0`: the name is the path's last component.
        None => package_id
            .split('#')
            .next()
            .and_then(|path| path.rsplit('/').next())
            .unwrap_or(fragment)
            .to_owned(),
    }
}

/// The bench executables of cargo's `--message-format=json` output.
fn bench_binaries(json_lines: &str) -> Vec<BenchBinary> {
    json_lines
        .lines()
        .filter_map(|line| serde_json::from_str::<serde_json::Value>(line).ok())
        .filter(|m| m["reason"] == "compiler-artifact")
        .filter(|m| {
            m["target"]["kind"]
                .as_array()
                .is_some_and(|kinds| kinds.iter().any(|k| k == "bench"))
        })
        .filter_map(|m| {
            let executable = PathBuf::from(m["executable"].as_str()?);
            let package = package_name(m["package_id"].as_str()?);
            let target = m["target"]["name"].as_str()?;
            Some(BenchBinary {
                key: format!("{package}/{target}"),
                executable,
            })
        })
        .collect()
}

/// Builds the criterion benches of the tree at `root` (in `target`, if given) and lists them.
fn build(root: &Path, target: Option<&Path>, packages: &[String]) -> Result<Vec<BenchBinary>> {
    let mut command = Command::new("cargo");
    command.args([
        "bench",
        "--no-run",
        "--message-format=json-render-diagnostics",
    ]);
    if packages.is_empty() {
        command.arg("--workspace");
    }
    for p in packages {
        command.args(["--package", p]);
    }
    command.args(["--bench", "*"]).current_dir(root);
    if let Some(target) = target {
        command.env("CARGO_TARGET_DIR", target);
    }
    println!("+ (in {}) cargo bench --no-run", root.display());
    let output = command
        .stderr(Stdio::inherit())
        .output()
        .context("could not start `cargo bench --no-run`")?;
    if !output.status.success() {
        bail!(
            "`cargo bench --no-run` failed in {} ({})",
            root.display(),
            output.status
        );
    }
    Ok(bench_binaries(&String::from_utf8_lossy(&output.stdout)))
}

/// The benchmark ids a bench executable holds that match `filter` (criterion's `--list`).
fn list(binary: &BenchBinary, cwd: &Path, filter: Option<&str>) -> Result<Vec<String>> {
    let mut command = Command::new(&binary.executable);
    command.args(["--bench", "--list"]).current_dir(cwd);
    if let Some(filter) = filter {
        command.arg(filter);
    }
    let output = command
        .output()
        .with_context(|| format!("could not start {}", binary.executable.display()))?;
    if !output.status.success() {
        bail!("{} --list failed ({})", binary.key, output.status);
    }
    Ok(String::from_utf8_lossy(&output.stdout)
        .lines()
        .filter_map(|line| line.strip_suffix(": benchmark"))
        .map(str::to_owned)
        .collect())
}

/// One criterion measurement of one benchmark: its median, ns.
fn measure(
    binary: &BenchBinary,
    cwd: &Path,
    id: &str,
    args: &BenchArgs,
    home: &Path,
) -> Result<f64> {
    if home.exists() {
        std::fs::remove_dir_all(home).with_context(|| format!("removing {}", home.display()))?;
    }
    let started = SystemTime::now();
    let (warm_up_s, measurement_s) = args.times_s();
    let output = Command::new(&binary.executable)
        .args(["--bench", "--noplot", "--exact", "--warm-up-time"])
        .arg(warm_up_s.to_string())
        .arg("--measurement-time")
        .arg(measurement_s.to_string())
        .arg(id)
        .env("CRITERION_HOME", home)
        .current_dir(cwd)
        .output()
        .with_context(|| format!("could not start {}", binary.executable.display()))?;
    // Criterion's progress lines go to standard error; they are shown only when a run failed.
    if !output.status.success() {
        bail!(
            "{} `{id}` failed ({}): {}",
            binary.key,
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    let rows = read_results(home, started);
    match rows.as_slice() {
        [row] => Ok(row.median_ns),
        _ => bail!(
            "{} `{id}`: expected one criterion result under {}, found {}",
            binary.key,
            home.display(),
            rows.len()
        ),
    }
}

pub(crate) fn run(root: &Path, args: &BenchArgs, rev: &str) -> Result<()> {
    let hash = commit(root, rev)?;
    let short = &hash[..12];
    let scratch = target_dir(root).join("bench-against");
    let other_root = scratch.join(format!("src-{short}"));
    export(root, &hash, &other_root)?;
    let current = build(root, None, args.packages())?;
    let other = build(
        &other_root,
        Some(&scratch.join(format!("target-{short}"))),
        args.packages(),
    )?;

    // (current binary, other binary, benchmark id), for every id both trees have.
    let mut plan = Vec::new();
    for c in &current {
        let Some(o) = other.iter().find(|o| o.key == c.key) else {
            println!("  {}: not in {short}, skipped", c.key);
            continue;
        };
        let theirs = list(o, &other_root, args.filter())?;
        for id in list(c, root, args.filter())? {
            if theirs.contains(&id) {
                plan.push((c, o, id));
            } else {
                println!("  {id}: not in {short}, skipped");
            }
        }
    }
    if plan.is_empty() {
        bail!("bench: no benchmark matching the filter exists in both trees");
    }

    let rounds = args.rounds();
    let mut comparisons: Vec<Comparison> = plan
        .iter()
        .map(|(_, _, id)| Comparison {
            name: id.clone(),
            current_ns: Vec::new(),
            other_ns: Vec::new(),
        })
        .collect();
    let home = scratch.join("criterion");
    for round in 0..rounds {
        for ((c, o, id), comparison) in plan.iter().zip(&mut comparisons) {
            // Current first in even rounds, the other revision first in odd ones: a drift of the
            // machine's speed within a pair falls on each side equally often.
            let measure_current = || measure(c, root, id, args, &home.join("current"));
            let measure_other = || measure(o, &other_root, id, args, &home.join("other"));
            let (current_ns, other_ns) = if round % 2 == 0 {
                let current_ns = measure_current()?;
                (current_ns, measure_other()?)
            } else {
                let other_ns = measure_other()?;
                (measure_current()?, other_ns)
            };
            println!(
                "round {}/{rounds}: {id}: {} here, {} at {short} ({:.3})",
                round + 1,
                format_ns(current_ns),
                format_ns(other_ns),
                current_ns / other_ns
            );
            comparison.current_ns.push(current_ns);
            comparison.other_ns.push(other_ns);
        }
    }

    let machine = crate::jsbsim::machine();
    print!("{}", table(&comparisons, short, rounds, &machine));
    let measured_unix_s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let results = serde_json::json!({
        "machine": machine,
        "measured_unix_s": measured_unix_s,
        "against": {"revision": rev, "commit": hash},
        "rounds": rounds,
        "benchmarks": comparisons.iter().map(|c| {
            let s = c.summary();
            serde_json::json!({
                "name": c.name,
                "current_ns": c.current_ns,
                "other_ns": c.other_ns,
                "current_median_ns": s.current_median_ns,
                "other_median_ns": s.other_median_ns,
                "ratio_median": s.ratio_median,
                "ratio_range": [s.ratio_min, s.ratio_max],
            })
        }).collect::<Vec<_>>(),
    });
    let path = scratch.join("results.json");
    std::fs::write(&path, serde_json::to_string_pretty(&results)? + "\n")
        .with_context(|| format!("writing {}", path.display()))?;
    println!("written to {}", path.display());
    Ok(())
}

fn table(comparisons: &[Comparison], short: &str, rounds: usize, machine: &str) -> String {
    let width = comparisons
        .iter()
        .map(|c| c.name.chars().count())
        .max()
        .unwrap_or(4)
        .max(4);
    let mut out = format!(
        "\nmachine: {machine}\n{:<width$}  {:>10}  {:>12}  {:>7}  {:>13}\n",
        "name",
        "here",
        format!("at {}", &short[..short.len().min(7)]),
        "ratio",
        "range"
    );
    for c in comparisons {
        let s = c.summary();
        let _ = writeln!(
            out,
            "{:<width$}  {:>10}  {:>12}  {:>7.3}  {:>6.3}–{:.3}",
            c.name,
            format_ns(s.current_median_ns),
            format_ns(s.other_median_ns),
            s.ratio_median,
            s.ratio_min,
            s.ratio_max
        );
    }
    let _ = writeln!(
        out,
        "\nmedians of {rounds} rounds; ratio: the median of the rounds' here / there (below 1: \
         faster here), range: the smallest and largest of them"
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_are_taken_round_by_round() {
        // The machine halves its speed between rounds: each round's pair sees the same speed,
        // so every round says "0.5", while the ratio of the two medians would say 0.75.
        let c = Comparison {
            name: "x".into(),
            current_ns: vec![50.0, 100.0, 50.0, 100.0],
            other_ns: vec![100.0, 200.0, 100.0, 200.0],
        };
        let s = c.summary();
        assert_eq!(s.ratio_median, 0.5);
        assert_eq!((s.ratio_min, s.ratio_max), (0.5, 0.5));
        assert_eq!((s.current_median_ns, s.other_median_ns), (75.0, 150.0));
        let t = table(&[c], "e04f1f373269", 4, "test machine");
        assert!(t.contains("0.500") && t.contains("at e04f1f3"), "{t}");
    }

    #[test]
    fn package_names_come_from_both_package_id_forms() {
        assert_eq!(
            package_name("path+file:///work/main/crates/soar-dynamics#0.1.0"),
            "soar-dynamics"
        );
        assert_eq!(
            package_name("path+file:///work/main/crates/dynamics#soar-dynamics@0.1.0"),
            "soar-dynamics"
        );
    }

    #[test]
    fn bench_executables_are_read_from_cargos_messages() {
        let lines = [
            r#"{"reason":"compiler-artifact","package_id":"path+file:///w/crates/soar-dynamics#0.1.0","target":{"kind":["bench"],"name":"dynamics"},"executable":"/w/target/release/deps/dynamics-1"}"#,
            r#"{"reason":"compiler-artifact","package_id":"path+file:///w/crates/soar-dynamics#0.1.0","target":{"kind":["lib"],"name":"soar_dynamics"},"executable":null}"#,
            r#"{"reason":"build-finished","success":true}"#,
            "not json",
        ]
        .join("\n");
        assert_eq!(
            bench_binaries(&lines),
            vec![BenchBinary {
                key: "soar-dynamics/dynamics".into(),
                executable: PathBuf::from("/w/target/release/deps/dynamics-1"),
            }]
        );
    }
}
