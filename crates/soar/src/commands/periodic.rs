//! `soar periodic FILE`: close a scheduled point-mass cycle (soar-research's `periodic`) and
//! print the start that closes it as `--set`s.

use std::process::ExitCode;

use soar_research::periodic::{CloseOn, PeriodicOptions, close_scheduled_cycle};
use soar_scenario::output::csv_number;

use super::{default_out, exit_for, output_error};
use crate::args::PeriodicArgs;

pub(crate) fn command(args: &PeriodicArgs) -> ExitCode {
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        eprintln!(
            "soar: --tolerance {}: expected a number > 0",
            args.tolerance
        );
        return ExitCode::from(super::EXIT_CONFIG);
    }
    let file = &args.scenario.file;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out("periodic-", file));
    if let Err(code) = super::check_out_dir("--out", &out) {
        return code;
    }
    let loaded = match args.scenario.load() {
        Ok(loaded) => loaded,
        Err(error) => return exit_for(&error),
    };
    let options = PeriodicOptions {
        tolerance: args.tolerance,
        check_cycles: args.cycles,
        close_on: args.close_on,
        ..Default::default()
    };
    let cycle = match close_scheduled_cycle(&loaded, &options) {
        Ok(cycle) => cycle,
        Err(error) => return exit_for(&error),
    };
    let json = serde_json::to_string_pretty(&cycle).expect("result is plain data");
    if let Err(error) =
        soar_scenario::output::write_atomic(&out.join("periodic.json"), json.as_bytes())
    {
        return output_error(&error);
    }
    let period = csv_number(cycle.period_s);
    let verdict = if cycle.closed {
        "closed"
    } else {
        "return map closed, but the cycle is NOT flyable,"
    };
    println!(
        "periodic:  {verdict} after {} Newton iterations: residual {:.1e} m, {:.1e} m/s per {period} s cycle",
        cycle.iterations, cycle.residual_height_m, cycle.residual_airspeed_mps
    );
    println!(
        "start:     {:.6} m at {:.6} m/s, flight-path mean {:.6} rad (solved: {})",
        cycle.initial_altitude_m,
        cycle.initial_airspeed_mps,
        cycle.flight_path_mean_rad,
        match args.close_on {
            CloseOn::Height => "height and mean",
            CloseOn::Airspeed => "airspeed and mean",
        }
    );
    println!(
        "drift:     {:+.2e} m, {:+.2e} m/s after {} cycles",
        cycle.drift_height_m, cycle.drift_airspeed_mps, cycle.drift_after
    );
    println!(
        "limits:    CL up to {:.3} (polar {}..={}), {:.2} g, lowest {:.3} m",
        cycle.lift_coefficient_max,
        cycle.lift_coefficient_range[0],
        cycle.lift_coefficient_range[1],
        cycle.max_load_factor,
        cycle.altitude_min_m
    );
    if let Some(reason) = &cycle.not_closed_reason {
        println!("outputs:   {}", out.join("periodic.json").display());
        eprintln!("soar: {}: not a closed cycle: {reason}", file.display());
        return ExitCode::from(super::EXIT_CONFIG);
    }
    let sets: Vec<String> = cycle
        .overrides()
        .iter()
        .map(|s| format!("--set {s}"))
        .collect();
    println!("apply:     soar run {} {}", file.display(), sets.join(" "));
    println!("outputs:   {}", out.join("periodic.json").display());
    ExitCode::SUCCESS
}
