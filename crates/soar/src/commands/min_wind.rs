//! `soar min-wind FILE --param PATH --range LO..HI`: bisect for the weakest value that sustains
//! N cycles (soar-research's `min_wind`), written to min-wind.json.

use std::process::ExitCode;

use soar_research::min_wind::{Evaluation, MinWindOptions};

use super::{default_out, exit_for, output_error};
use crate::args::MinWindArgs;

pub(crate) fn command(args: &MinWindArgs) -> ExitCode {
    let bracket = args.range.split_once("..").and_then(|(lo, hi)| {
        Some((
            lo.trim().parse::<f64>().ok()?,
            hi.trim().parse::<f64>().ok()?,
        ))
    });
    let Some((lo, hi)) = bracket else {
        eprintln!(
            "soar: --range `{}`: expected LO..HI, e.g. 4..12",
            args.range
        );
        return ExitCode::from(super::EXIT_CONFIG);
    };
    let options = MinWindOptions {
        param: args.param.clone(),
        lo,
        hi,
        cycles: args.cycles,
        tol: args.tol,
        margin_fraction: args.margin,
        duration_s: args.duration,
    };
    let mut log = |e: &Evaluation| {
        if !args.quiet {
            println!("{}", evaluation_line(&options.param, e));
        }
    };
    let result = match soar_research::min_wind::min_wind(&args.file, &options, &mut log) {
        Ok(result) => result,
        Err(error) => return exit_for(&error),
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out("min-wind-", &args.file));
    let json = serde_json::to_string_pretty(&result).expect("result is plain data");
    if let Err(error) =
        soar_scenario::output::write_atomic(&out.join("min-wind.json"), json.as_bytes())
    {
        return output_error(&error);
    }
    println!(
        "min wind:  {} = {} sustains {} cycles; bracket [{}, {}] after {} runs",
        result.param,
        result.threshold,
        result.cycles,
        result.bracket[0],
        result.bracket[1],
        result.evaluations.len()
    );
    if !args.quiet {
        println!("outputs:   {}", out.join("min-wind.json").display());
    }
    ExitCode::SUCCESS
}

fn evaluation_line(param: &str, e: &Evaluation) -> String {
    format!(
        "  {} = {:<10} {:<9} {:>2} cycles, {}{}",
        param,
        e.value,
        if e.sustained { "sustains" } else { "fails" },
        e.cycles,
        e.end_reason,
        if e.reason.is_empty() {
            String::new()
        } else {
            format!(": {}", e.reason)
        }
    )
}
