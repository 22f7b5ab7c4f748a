//! The CLI as a cluster scheduler meets it: `soar sweep --shard auto` reading a job array's
//! environment, and the exit codes a scheduler acts on (3: a configuration error, permanent;
//! 1: a failure at run time).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;

use common::{soar, workspace_root};

const BASE: &str = "scenarios/thesis-albatross-uav-log-shear.ron";

/// Every variable `--shard auto` reads, removed from the child's environment so that a test run
/// inside a real job array sees only what the test sets.
const ARRAY_VARIABLES: [&str; 8] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
    "AWS_BATCH_JOB_ARRAY_INDEX",
    "AWS_BATCH_JOB_ARRAY_SIZE",
];

/// Variables set for one run of the binary.
type Env<'a> = &'a [(&'a str, &'a str)];

fn soar_with_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_soar"));
    command.args(args).current_dir(workspace_root());
    for name in ARRAY_VARIABLES {
        command.env_remove(name);
    }
    command.envs(env.iter().copied());
    command.output().expect("the soar binary runs")
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

fn scratch_dir(name: &str) -> PathBuf {
    common::scratch_dir("cluster", name)
}

fn sweep_args(out: &str) -> Vec<&str> {
    vec![
        "sweep",
        BASE,
        "--param",
        "wind.reference.speed_mps=8..12:2",
        "--duration",
        "5",
        "--jobs",
        "1",
        "--out",
        out,
    ]
}

fn results(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("results.csv")).unwrap()
}

/// Three shards, each from another scheduler's variables, merge byte for byte into the unsharded
/// sweep; each says which scheduler it read.
#[test]
fn shard_auto_reads_slurm_kubernetes_and_aws_batch() {
    let dir = scratch_dir("auto");
    let d = |name: &str| dir.join(name).display().to_string();
    let whole = soar_with_env(&sweep_args(&d("whole")), &[]);
    assert!(whole.status.success(), "{}", text(&whole));

    // `sbatch --array=1-5:2` (tasks 1, 3, 5): task 3 is shard 1 of 3.
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_MAX", "5"),
        ("SLURM_ARRAY_TASK_STEP", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
    ];
    let s1 = d("s1");
    let output = soar_with_env(
        &[&sweep_args(&s1)[..], &["--shard", "auto"]].concat(),
        &slurm,
    );
    assert!(output.status.success(), "{}", text(&output));
    assert!(
        text(&output).contains("shard:     1 of 3 from the SLURM job array"),
        "{}",
        text(&output)
    );
    // A Kubernetes Indexed Job of 3 completions, index 0.
    let s0 = d("s0");
    let output = soar_with_env(
        &[&sweep_args(&s0)[..], &["--shard", "auto", "--of", "3"]].concat(),
        &[("JOB_COMPLETION_INDEX", "0")],
    );
    assert!(output.status.success(), "{}", text(&output));
    assert!(
        text(&output).contains("shard:     0 of 3 from the Kubernetes Indexed Job"),
        "{}",
        text(&output)
    );
    // An AWS Batch array job of size 3, index 2.
    let s2 = d("s2");
    let output = soar_with_env(
        &[&sweep_args(&s2)[..], &["--shard", "auto"]].concat(),
        &[
            ("AWS_BATCH_JOB_ARRAY_INDEX", "2"),
            ("AWS_BATCH_JOB_ARRAY_SIZE", "3"),
        ],
    );
    assert!(output.status.success(), "{}", text(&output));
    assert!(
        text(&output).contains("shard:     2 of 3 from the AWS Batch array job"),
        "{}",
        text(&output)
    );

    let merged = soar(&["merge", &s0, &s1, &s2, "--out", &d("merged")]);
    assert!(merged.status.success(), "{}", text(&merged));
    assert_eq!(results(&dir.join("merged")), results(&dir.join("whole")));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// No array environment, an inconsistent one, or a shard without its count: exit 3 before any
/// case runs, with a message naming the variables.
#[test]
fn shard_auto_refuses_a_missing_or_inconsistent_environment() {
    let dir = scratch_dir("refused");
    let out = dir.join("out").display().to_string();
    let auto = [&sweep_args(&out)[..], &["--shard", "auto"]].concat();
    let cases: [(Env<'_>, &[&str]); 4] = [
        (
            &[],
            &[
                "SLURM_ARRAY_TASK_ID",
                "JOB_COMPLETION_INDEX",
                "AWS_BATCH_JOB_ARRAY_INDEX",
            ],
        ),
        (
            &[
                ("AWS_BATCH_JOB_ARRAY_INDEX", "4"),
                ("AWS_BATCH_JOB_ARRAY_SIZE", "4"),
            ],
            &["not below the count AWS_BATCH_JOB_ARRAY_SIZE=4"],
        ),
        (
            &[
                ("SLURM_ARRAY_TASK_ID", "x"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ],
            &["SLURM_ARRAY_TASK_ID=\"x\" is not a non-negative integer"],
        ),
        (&[("JOB_COMPLETION_INDEX", "1")], &["--of N"]),
    ];
    for (env, fragments) in cases {
        let output = soar_with_env(&auto, env);
        assert_eq!(output.status.code(), Some(3), "{env:?}: {}", text(&output));
        for fragment in fragments {
            assert!(
                text(&output).contains(fragment),
                "{env:?}: {}",
                text(&output)
            );
        }
        assert!(
            !dir.join("out").join("cases").exists(),
            "a case ran: {env:?}"
        );
    }
    let output = soar_with_env(&[&sweep_args(&out)[..], &["--shard", "1"]].concat(), &[]);
    assert_eq!(output.status.code(), Some(3), "{}", text(&output));
    assert!(
        text(&output).contains("without --of N"),
        "{}",
        text(&output)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A bad scenario file or an output folder that is a file is a configuration error (3) for `run`
/// and `sweep` alike; an output that cannot be written is a failure at run time (1); a command
/// line clap cannot parse is clap's 2.
#[test]
fn exit_codes_tell_configuration_from_runtime_failures() {
    let dir = scratch_dir("codes");
    let bad = dir.join("bad.ron");
    std::fs::write(&bad, "Scenario(name: \"x\", duration_s: oops)").unwrap();
    let bad = bad.display().to_string();
    let out = dir.join("out").display().to_string();
    let run = soar(&["run", &bad, "--out", &out]);
    assert_eq!(run.status.code(), Some(3), "{}", text(&run));
    assert!(text(&run).contains("bad.ron"), "{}", text(&run));
    let sweep = soar(&["sweep", &bad, "--param", "duration_s=1..2:1", "--out", &out]);
    assert_eq!(sweep.status.code(), Some(3), "{}", text(&sweep));
    let set = soar(&[
        "run",
        BASE,
        "--set",
        "wind.reference.speed_mpz=8",
        "--out",
        &out,
    ]);
    assert_eq!(set.status.code(), Some(3), "{}", text(&set));

    // The output folder is a path under a regular file: the user gave a file where a folder is
    // expected, a configuration error found before the run (issue 32; before, exit 1 after it).
    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    let blocked = file.join("out").display().to_string();
    let run = soar(&["run", BASE, "--set", "duration_s=1", "--out", &blocked]);
    assert_eq!(run.status.code(), Some(3), "{}", text(&run));
    assert!(text(&run).contains("--out"), "{}", text(&run));
    let sweep = soar(&sweep_args(&blocked));
    assert_eq!(sweep.status.code(), Some(3), "{}", text(&sweep));
    // A folder the system does not let anyone create in (even root): a failure at run time.
    #[cfg(target_os = "linux")]
    {
        let denied = "/proc/self/soar-out";
        let run = soar(&["run", BASE, "--set", "duration_s=1", "--out", denied]);
        assert_eq!(run.status.code(), Some(1), "{}", text(&run));
        let sweep = soar(&sweep_args(denied));
        assert_eq!(sweep.status.code(), Some(1), "{}", text(&sweep));
    }

    let usage = soar(&["sweep", BASE, "--no-such-option"]);
    assert_eq!(usage.status.code(), Some(2), "{}", text(&usage));
    std::fs::remove_dir_all(&dir).unwrap();
}
