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
        overrides: args.overrides.clone(),
        scan_points: args.scan,
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out("min-wind-", &args.file));
    if let Err(code) = super::check_out_dir("--out", &out) {
        return code;
    }
    let mut log = |e: &Evaluation| {
        if !args.quiet {
            println!("{}", evaluation_line(&options.param, e));
        }
    };
    let result = match soar_research::min_wind::min_wind(&args.file, &options, &mut log) {
        Ok(result) => result,
        Err(error) => return exit_for(&error),
    };
    let json = serde_json::to_string_pretty(&result).expect("result is plain data");
    if let Err(error) =
        soar_scenario::output::write_atomic(&out.join("min-wind.json"), json.as_bytes())
    {
        return output_error(&error);
    }
    for band in &result.non_monotone {
        println!(
            "not monotone: {} = {}..{} fails above a value that sustains",
            result.param, band[0], band[1]
        );
    }
    match (&result.refused, result.threshold, result.bracket) {
        (Some(reason), _, _) => {
            eprintln!(
                "soar: {}: {reason} (every evaluation is in {})",
                args.file.display(),
                out.join("min-wind.json").display()
            );
            return ExitCode::from(super::EXIT_CONFIG);
        }
        (None, Some(threshold), Some([lo, hi])) => {
            println!(
                "min wind:  {} = {} sustains {} cycles; bracket [{}, {}] after {} runs",
                result.param,
                threshold,
                result.cycles,
                lo,
                hi,
                result.evaluations.len()
            );
            // The lowest point flown at the threshold, to set against the optimum for it.
            let at_threshold = result.evaluations.iter().find(|e| e.value == threshold);
            if let Some((Some(cg), Some(tip))) =
                at_threshold.map(|e| (e.cycle_altitude_min_m, e.cycle_wingtip_min_m))
            {
                println!("lowest:    CG {cg:.3} m, wingtip {tip:.3} m over its cycles");
            }
        }
        _ => {}
    }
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
