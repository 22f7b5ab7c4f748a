//! `soar feasibility FILE`: the talk's feasibility test w'·(V/g)·(L/D)·sin γ > 1 over height as
//! CSV, with its peak on standard error.

use std::process::ExitCode;

use soar_research::feasibility::{
    FeasibilityOptions, FeasibilityRow, feasibility, feasibility_csv,
};
use soar_research::profile::parse_altitudes;

use super::{emit, input_error};
use crate::args::FeasibilityArgs;

pub(crate) fn command(args: &FeasibilityArgs) -> ExitCode {
    if let Some(out) = &args.table.out
        && let Err(code) = super::check_out_file("--out", out)
    {
        return code;
    }
    let options = FeasibilityOptions {
        airspeed_mps: args.airspeed,
        climb_deg: args.climb_deg,
    };
    let rows = parse_altitudes(&args.table.altitudes).and_then(|altitudes| {
        let loaded = args.scenario.load()?;
        feasibility(&loaded, &altitudes, &options)
    });
    match rows {
        Ok(rows) => {
            if let Some(line) = peak_line(&rows) {
                eprintln!("{line}");
            }
            emit(&feasibility_csv(&rows), args.table.out.as_deref())
        }
        Err(error) => input_error(&error),
    }
}

fn peak_line(rows: &[FeasibilityRow]) -> Option<String> {
    let feasible: Vec<f64> = rows
        .iter()
        .filter(|r| r.feasible)
        .map(|r| r.altitude_m)
        .collect();
    let best = rows
        .iter()
        .max_by(|a, b| a.feasibility.total_cmp(&b.feasibility))?;
    Some(format!(
        "feasibility: F = w'·(V/g)·(L/D)·sin γ peaks at {:.3} at {} m (L/D {:.1}, γ {:.0}°); F > 1 at {} of {} heights{}",
        best.feasibility,
        best.altitude_m,
        best.lift_to_drag,
        best.climb_rad.to_degrees(),
        feasible.len(),
        rows.len(),
        match (feasible.first(), feasible.last()) {
            (Some(lo), Some(hi)) => format!(" ({lo} to {hi} m)"),
            _ => String::new(),
        }
    ))
}
