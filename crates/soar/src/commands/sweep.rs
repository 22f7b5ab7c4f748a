//! `soar sweep FILE --param PATH=A..B:S …`: the cross product of parameter ranges, in parallel,
//! sharded and resumable (soar-research's `sweep`).

use std::io::IsTerminal as _;
use std::process::ExitCode;

use soar_research::cluster::{ArraySource, shard_from_environment};
use soar_research::sweep::{ParamRange, Shard, SweepOptions, SweepPlan};
use soar_scenario::ScenarioError;

use super::{default_out, exit_for, input_error};
use crate::args::{ShardArg, SweepArgs};

pub(crate) fn command(args: &SweepArgs) -> ExitCode {
    let plan = args
        .params
        .iter()
        .map(|p| p.parse::<ParamRange>())
        .collect::<Result<Vec<_>, _>>()
        .and_then(SweepPlan::new);
    let (plan, (shard, source)) = match plan.and_then(|plan| Ok((plan, shard(args)?))) {
        Ok(v) => v,
        Err(error) => return input_error(&error),
    };
    if let Some(source) = source
        && !args.quiet
    {
        println!(
            "shard:     {} of {} from the {}",
            shard.index,
            shard.count,
            source.describe()
        );
    }
    if let Err(error) = soar_research::sweep::check_jobs(args.jobs) {
        return input_error(&error);
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out("sweep-", &args.file));
    if let Err(code) = super::check_out_dir("--out", &out) {
        return code;
    }
    let options = SweepOptions {
        jobs: args.jobs,
        shard,
        duration_s: args.duration,
    };
    let bar = progress_bar(args.quiet);
    let progress = |done: usize, total: usize| {
        if let Some(bar) = &bar {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
    };
    let started = std::time::Instant::now();
    let report = soar_research::sweep::sweep(&args.file, &plan, &options, &out, &progress);
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    match report {
        Ok(report) => {
            if !args.quiet {
                println!(
                    "sweep:     {} cases, shard {} of {} owns {}: ran {}, resumed {}, {} could not be built",
                    report.case_count,
                    shard.index,
                    shard.count,
                    report.owned,
                    report.ran,
                    report.resumed,
                    report.failed
                );
                println!("wall time: {:.2} s", started.elapsed().as_secs_f64());
                println!("results:   {}", report.results.display());
            }
            match &report.first_error {
                // Every case of the shard failed to build, run now or resumed: a cluster job
                // must not pass for a success.
                Some((case, message)) if report.failed == report.owned => {
                    eprintln!(
                        "soar: no case of the sweep could be built ({} of {}); the first, case {case}: {message}",
                        report.failed, report.owned
                    );
                    ExitCode::from(super::EXIT_CONFIG)
                }
                Some((case, message)) => {
                    eprintln!(
                        "soar: warning: {} of {} cases could not be built (their rows say why); the first, case {case}: {message}",
                        report.failed, report.owned
                    );
                    ExitCode::SUCCESS
                }
                None => ExitCode::SUCCESS,
            }
        }
        Err(error) => exit_for(&error),
    }
}

/// The shard to run, and the scheduler whose environment gave it (`--shard auto`).
fn shard(args: &SweepArgs) -> Result<(Shard, Option<ArraySource>), ScenarioError> {
    match (args.shard, args.of) {
        (None, None) => Ok((Shard::default(), None)),
        (None, Some(of)) => Err(ScenarioError::invalid(
            "--of",
            "",
            format!("--of {of} without --shard: give --shard I (0 ≤ I < {of}) or --shard auto"),
        )),
        (Some(ShardArg::Index(index)), None) => Err(ScenarioError::invalid(
            "--shard",
            "",
            format!("--shard {index} without --of N: give the number of shards"),
        )),
        (Some(ShardArg::Index(index)), Some(of)) => Ok((Shard::new(index, of)?, None)),
        (Some(ShardArg::Auto), of) => {
            let (shard, source) = shard_from_environment(|name| std::env::var(name).ok(), of)?;
            Ok((shard, Some(source)))
        }
    }
}

/// A progress bar only on a terminal: logs of cluster jobs stay clean.
fn progress_bar(quiet: bool) -> Option<indicatif::ProgressBar> {
    (!quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} cases, eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    })
}
