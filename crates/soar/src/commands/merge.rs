//! `soar merge DIR… --out DIR`: join the shards of one sweep.

use std::process::ExitCode;

use super::exit_for;
use crate::args::MergeArgs;

pub(crate) fn command(args: &MergeArgs) -> ExitCode {
    if let Err(code) = super::check_out_dir("--out", &args.out) {
        return code;
    }
    match soar_research::sweep::merge(&args.dirs, &args.out) {
        Ok(report) => {
            println!(
                "merged:    {} of {} cases into {}",
                report.found,
                report.case_count,
                report.results.display()
            );
            if report.missing.is_empty() {
                ExitCode::SUCCESS
            } else {
                let shown: Vec<String> = report
                    .missing
                    .iter()
                    .take(20)
                    .map(ToString::to_string)
                    .collect();
                eprintln!(
                    "soar: {} cases missing (first: {}); run their shards, then merge again",
                    report.missing.len(),
                    shown.join(", ")
                );
                ExitCode::from(super::EXIT_RUNTIME)
            }
        }
        Err(error) => exit_for(&error),
    }
}
