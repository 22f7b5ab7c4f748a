//! `soar run FILE`: fly a scenario, write its outputs, print its summary; optionally paced to the
//! wall clock, streamed to FlightGear and recorded for Tacview.

use std::path::Path;
use std::process::ExitCode;

use soar_interchange::ExtraOutputs;
use soar_interchange::flightgear::{FdmContext, FlightGearStream};
use soar_interchange::realtime::RealtimePacer;
use soar_scenario::RunOptions;

use super::{Observers, check_out_dir, default_out, input_error, output_error};
use crate::args::RunArgs;

pub(crate) fn command(args: &RunArgs) -> ExitCode {
    // Streaming to FlightGear only makes sense at the wall clock's pace.
    let target = args.flightgear.target();
    let realtime = args.realtime || target.is_some();
    if args.speed.is_some() && !realtime {
        eprintln!(
            "soar: --speed paces a run to the wall clock: it needs --realtime or --flightgear"
        );
        return ExitCode::from(super::EXIT_CONFIG);
    }
    let mut pacer = match realtime.then(|| args.speed.unwrap_or(1.0)) {
        None => None,
        Some(speed) => match RealtimePacer::new(speed) {
            Some(pacer) => Some(pacer),
            None => {
                eprintln!("soar: --speed {speed}: expected a finite number > 0");
                return ExitCode::from(super::EXIT_CONFIG);
            }
        },
    };
    let out_dir = args
        .out
        .clone()
        .unwrap_or_else(|| default_out("", &args.scenario.file));
    if let Err(code) = check_out_dir("--out", &out_dir) {
        return code;
    }
    let loaded = match args.scenario.load() {
        Ok(loaded) => loaded,
        Err(error) => return input_error(&error),
    };
    let mut stream = match &target {
        None => None,
        Some((address, rate_hz)) => {
            match FlightGearStream::new(address, *rate_hz, FdmContext::for_scenario(&loaded)) {
                Ok(stream) => Some(stream),
                Err(error) => {
                    eprintln!("soar: {error}");
                    return ExitCode::from(if error.is_input_error() {
                        super::EXIT_CONFIG
                    } else {
                        super::EXIT_RUNTIME
                    });
                }
            }
        }
    };
    // Pace first, then send: each packet leaves when its simulation time is due.
    let mut observers = Observers(Vec::new());
    if let Some(pacer) = pacer.as_mut() {
        observers.0.push(pacer);
    }
    if let Some(stream) = stream.as_mut() {
        observers.0.push(stream);
    }
    let result = soar_scenario::prepare(&loaded, &RunOptions::default())
        .map(|prepared| prepared.fly(&mut observers));
    drop(observers);
    let result = match result {
        Ok(result) => result,
        Err(error) => return input_error(&error),
    };
    let extra = ExtraOutputs { acmi: args.acmi };
    if let Err(error) = soar_interchange::write_run_outputs(&loaded, &result, &out_dir, &extra) {
        return output_error(&error);
    }
    report(
        args,
        &result.summary,
        pacer.as_ref(),
        stream.as_ref(),
        &out_dir,
    );
    ExitCode::SUCCESS
}

fn report(
    args: &RunArgs,
    summary: &soar_scenario::RunSummary,
    pacer: Option<&RealtimePacer>,
    stream: Option<&FlightGearStream>,
    out_dir: &Path,
) {
    if let Some(stream) = stream.filter(|s| !args.quiet || s.send_failures() > 0) {
        eprintln!("soar: flightgear: {}", stream.report());
    }
    // The pacing report goes to stderr as well, so a redirected stdout still shows a late run.
    if let Some(pacer) = pacer.filter(|p| !args.quiet || p.late_frames() > 0) {
        eprintln!("soar: real time: {}", pacer.report());
    }
    if !args.quiet {
        print!("{}", summary.human_report(args.imperial));
        if let Some(pacer) = pacer {
            println!("{}", realtime_line(pacer));
        }
        println!("outputs:   {}", out_dir.display());
    }
}

/// The pacing record printed with the run's report (not part of summary.json: it describes this
/// machine's wall clock, not the flight).
fn realtime_line(pacer: &RealtimePacer) -> String {
    format!(
        "realtime:  speed {}, frames {}, late_frames {}, worst_lag_s {:.4}",
        pacer.speed(),
        pacer.frames(),
        pacer.late_frames(),
        pacer.worst_lag_s()
    )
}
