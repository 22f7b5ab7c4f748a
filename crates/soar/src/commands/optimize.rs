//! `soar optimize FILE`: the scenario's optimal periodic cycle (soar-research's `optimize` on
//! soar-trajopt), written as optimal.json, optimal.csv, optimal.ron and its replay; with
//! `--param`, a family of optima as family.csv and family.png.
//!
//! Exit codes: 0 for a verified optimum (every member of a family); 1 for a solve that did not
//! converge (its last iterate is written and says so) or an output that cannot be written; 3 for
//! invalid input, including an infeasible problem (the message names the binding constraint).

use std::path::Path;
use std::process::ExitCode;

use plotters::prelude::*;
use soar_research::optimize::{
    FamilyMember, OptimalReport, OptimizeError, OptimizeRequest, family, family_csv, optimal_csv,
    optimize, problem, replay, replay_scenario, replay_scenario_text,
};
use soar_research::sweep::ParamRange;
use soar_scenario::LoadedScenario;
use soar_scenario::output::write_atomic;
use soar_trajopt::Solution;

use super::{default_out, exit_for, input_error, output_error};
use crate::args::OptimizeArgs;

pub(crate) fn command(args: &OptimizeArgs) -> ExitCode {
    if !(args.time_limit.is_finite() && args.time_limit > 0.0) {
        eprintln!(
            "soar: optimize: --time-limit must be a finite number of seconds > 0, found {}",
            args.time_limit
        );
        return ExitCode::from(super::EXIT_CONFIG);
    }
    let most = soar_trajopt::SolveOptions::default().max_intervals;
    if let Some(nodes) = args.nodes
        && !(4..=most / 2).contains(&nodes)
    {
        eprintln!(
            "soar: optimize: --nodes must be in 4..={} (the first mesh's intervals; the \
             refinement compares at least two meshes, doubling up to {most}), found {nodes}",
            most / 2
        );
        return ExitCode::from(super::EXIT_CONFIG);
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out("optimize-", &args.scenario.file));
    if out.exists() && !out.is_dir() {
        eprintln!(
            "soar: optimize: --out {} is a file; expected a folder (created if missing)",
            out.display()
        );
        return ExitCode::from(super::EXIT_CONFIG);
    }
    let progress = Progress::new(args.quiet, args.verbose);
    let request = OptimizeRequest {
        objective: args.objective,
        turn: args.turn,
        initial_intervals: args.nodes,
        time_limit_s: Some(args.time_limit),
        progress: progress.observer(),
    };
    if let Some(param) = &args.param {
        return family_command(args, param, &request, &out);
    }
    let loaded = match args.scenario.load() {
        Ok(loaded) => loaded,
        Err(error) => return input_error(&error),
    };
    let solved = optimize(&loaded, &request, None);
    progress.finish();
    let (solution, failure) = match solved {
        Ok(solution) => (solution, None),
        Err(OptimizeError::NotConverged { reason, last, .. }) => (*last, Some(reason)),
        Err(error) => return optimize_error(&error),
    };
    let report = match write_optimum(&loaded, &request, &solution, args.periods, &out) {
        Ok(report) => report,
        Err(message) => return output_error(&message),
    };
    if !args.quiet {
        print!("{}", human_report(&report));
        println!("outputs:   {}", out.display());
    } else {
        println!("{}", result_line(&report));
    }
    match failure {
        None if report.converged => match replay_failure(&report) {
            None => ExitCode::SUCCESS,
            Some(why) => {
                eprintln!("soar: optimize: the optimum is not confirmed by its replay: {why}");
                ExitCode::from(super::EXIT_RUNTIME)
            }
        },
        None => {
            eprintln!(
                "soar: optimize: the optimum did not pass its verification; see optimal.json"
            );
            ExitCode::from(super::EXIT_RUNTIME)
        }
        Some(reason) => {
            eprintln!(
                "soar: optimize: not converged ({reason}); the last iterate is in {}",
                out.display()
            );
            ExitCode::from(super::EXIT_RUNTIME)
        }
    }
}

/// The solver's progress on standard error: every iteration with `--verbose`, one line
/// rewritten in place (at most ten times a second) on a terminal, nothing under `--quiet` or
/// when standard error is not a terminal.
struct Progress {
    mode: ProgressMode,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum ProgressMode {
    Silent,
    Line,
    Every,
}

impl Progress {
    fn new(quiet: bool, verbose: bool) -> Self {
        use std::io::IsTerminal;
        let mode = if quiet {
            ProgressMode::Silent
        } else if verbose {
            ProgressMode::Every
        } else if std::io::stderr().is_terminal() {
            ProgressMode::Line
        } else {
            ProgressMode::Silent
        };
        Self { mode }
    }

    fn observer(&self) -> Option<soar_trajopt::ProgressObserver> {
        let line = |p: &soar_trajopt::SolveProgress| {
            format!(
                "mesh {:>3} intervals, iteration {:>4}: objective {:>12.6}, violation {:.2e}, \
                 KKT error {:.2e}, {:.1} s",
                p.intervals, p.iteration, p.objective_value, p.violation, p.error, p.elapsed_s
            )
        };
        match self.mode {
            ProgressMode::Silent => None,
            ProgressMode::Every => Some(std::sync::Arc::new(move |p| eprintln!("{}", line(p)))),
            ProgressMode::Line => {
                let last = std::sync::Mutex::new(None::<std::time::Instant>);
                Some(std::sync::Arc::new(move |p| {
                    let mut last = last
                        .lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner);
                    if last.is_none_or(|t| t.elapsed().as_secs_f64() >= 0.1) {
                        *last = Some(std::time::Instant::now());
                        eprint!("\r\x1b[K{}", line(p));
                    }
                }))
            }
        }
    }

    /// Clears the progress line.
    fn finish(&self) {
        if self.mode == ProgressMode::Line {
            eprint!("\r\x1b[K");
        }
    }
}

fn optimize_error(error: &OptimizeError) -> ExitCode {
    match error {
        OptimizeError::Scenario(e) => exit_for(e),
        other => {
            eprintln!("soar: optimize: {other}");
            ExitCode::from(if other.is_input_error() {
                super::EXIT_CONFIG
            } else {
                super::EXIT_RUNTIME
            })
        }
    }
}

/// Writes optimal.json, optimal.csv, optimal.ron and replay/ for `solution`; returns the report
/// with the replay's outcome.
fn write_optimum(
    loaded: &LoadedScenario,
    request: &OptimizeRequest,
    solution: &Solution,
    periods: u32,
    out: &Path,
) -> Result<OptimalReport, String> {
    let mut report = OptimalReport::new(loaded, solution);
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let ron_path = out.join("optimal.ron");
    let problem = problem(loaded, request).map_err(|e| e.to_string())?;
    let scenario = replay_scenario(loaded, &problem, solution, periods, &ron_path);
    let text = replay_scenario_text(loaded, &scenario).map_err(|e| e.to_string())?;
    write_atomic(&ron_path, text.as_bytes()).map_err(|e| e.to_string())?;
    match replay(&text, &ron_path, solution.period_s) {
        Ok((replayed, result, closure)) => {
            report.replay = Some(closure);
            soar_interchange::write_run_outputs(
                &replayed,
                &result,
                &out.join("replay"),
                &soar_interchange::ExtraOutputs::default(),
            )
            .map_err(|e| e.to_string())?;
        }
        Err(error) => eprintln!("soar: optimize: the replay optimal.ron does not run: {error}"),
    }
    let json = serde_json::to_string_pretty(&report).expect("the report is plain data");
    write_atomic(&out.join("optimal.json"), json.as_bytes()).map_err(|e| e.to_string())?;
    write_atomic(&out.join("optimal.csv"), optimal_csv(solution).as_bytes())
        .map_err(|e| e.to_string())?;
    Ok(report)
}

/// Why a converged optimum's replay does not confirm it, if it does not: `soar run
/// optimal.ron` must complete and, for a periodic cycle flown long enough, be sustained.
fn replay_failure(report: &OptimalReport) -> Option<String> {
    let Some(replay) = &report.replay else {
        return Some("optimal.ron did not run".to_owned());
    };
    if replay.end_reason != "completed" {
        return Some(format!(
            "soar run optimal.ron ended with {} after {:.1} periods",
            replay.end_reason, replay.periods
        ));
    }
    let periodic = report.objective != "energy";
    if periodic && replay.periods >= 5.0 && !replay.sustained {
        return Some("soar run optimal.ron completed but did not sustain soaring".to_owned());
    }
    None
}

fn result_line(r: &OptimalReport) -> String {
    let wind = match (&r.wind_reference_field, r.wind_reference_value) {
        (Some(field), Some(value)) => format!("{field} = {value:.5}"),
        _ => format!("k = {:.5}", r.wind_scale),
    };
    format!(
        "optimum:   {} = {:.6}: {wind}, period {:.3} s, {}",
        r.objective,
        r.objective_value,
        r.period_s,
        if r.converged {
            "converged and verified"
        } else {
            "NOT converged"
        }
    )
}

fn human_report(r: &OptimalReport) -> String {
    let mut text = format!("scenario:  {}\n{}\n", r.scenario, result_line(r));
    text.push_str(&format!(
        "cycle:     height {:.2}..{:.2} m, airspeed {:.2}..{:.2} m/s, CL max {:.3}, load factor max \
         {:.2}, bank max {:.1}°\n",
        r.altitude_min_m,
        r.altitude_max_m,
        r.airspeed_min_mps,
        r.airspeed_max_mps,
        r.lift_coefficient_max,
        r.load_factor_max,
        r.bank_max_deg
    ));
    text.push_str(&format!(
        "travel:    {:.2} m/s upwind, {:.2} m/s crosswind; energy gain {:.3} J per cycle\n",
        r.net_upwind_mps, r.net_crosswind_mps, r.energy_gain_per_cycle_j
    ));
    text.push_str(&format!(
        "solve:     {} nodes, {} iterations, {:.3} s in all; {}\n",
        r.nodes, r.iterations, r.solve_time_s, r.message
    ));
    if r.stages.len() > 1 {
        for stage in &r.stages {
            text.push_str(&format!(
                "  stage:   {}: {} iterations, {:.2} s, {}\n",
                stage.name, stage.iterations, stage.time_s, stage.message
            ));
        }
    }
    if let Some(replay) = &r.replay {
        text.push_str(&format!(
            "replay:    soar run optimal.ron: {} after {:.1} periods{}; after one period {:.3} m \
             and {:.3} m/s from its start ({:+.1} J)\n",
            replay.end_reason,
            replay.periods,
            if replay.sustained {
                ", sustained"
            } else {
                ", not sustained"
            },
            replay.height_m,
            replay.airspeed_mps,
            replay.energy_change_j
        ));
    }
    text
}

fn family_command(
    args: &OptimizeArgs,
    param: &str,
    request: &OptimizeRequest,
    out: &Path,
) -> ExitCode {
    let range = match param.parse::<ParamRange>() {
        Ok(range) => range,
        Err(error) => return input_error(&error),
    };
    let quiet = args.quiet;
    let mut progress = |m: &FamilyMember| match &m.outcome {
        Ok(r) if !quiet => println!("  {} = {:<10} {}", range.path, m.value, result_line(r)),
        Ok(_) => {}
        // A member's failure is shown under --quiet too: it is what the user must act on.
        Err(e) => eprintln!("  {} = {:<10} no optimum: {e}", range.path, m.value),
    };
    let members = match family(
        &args.scenario.file,
        &args.scenario.overrides,
        &range,
        request,
        &mut progress,
    ) {
        Ok(members) => members,
        Err(error) => return input_error(&error),
    };
    let csv = family_csv(&range.path, &members);
    if let Err(error) = write_atomic(&out.join("family.csv"), csv.as_bytes()) {
        return output_error(&error);
    }
    if let Err(message) = family_figure(&range.path, &members, out) {
        eprintln!("soar: optimize: family figure: {message}");
    }
    let verified = members
        .iter()
        .filter(|m| m.outcome.as_ref().is_ok_and(|r| r.converged))
        .count();
    println!(
        "family:    {verified} of {} optima verified; outputs: {}",
        members.len(),
        out.join("family.csv").display()
    );
    if verified == members.len() {
        ExitCode::SUCCESS
    } else if members.iter().all(|m| {
        m.outcome
            .as_ref()
            .err()
            .is_some_and(OptimizeError::is_input_error)
    }) {
        ExitCode::from(super::EXIT_CONFIG)
    } else {
        ExitCode::from(super::EXIT_RUNTIME)
    }
}

/// family.png and family.svg: the reference wind (or k) of each verified optimum against the
/// parameter.
fn family_figure(parameter: &str, members: &[FamilyMember], out: &Path) -> Result<(), String> {
    super::plot::register_font()?;
    let points: Vec<(f64, f64)> = members
        .iter()
        .filter_map(|m| {
            let r = m.outcome.as_ref().ok().filter(|r| r.converged)?;
            Some((m.value, r.wind_reference_value.unwrap_or(r.objective_value)))
        })
        .collect();
    if points.len() < 2 {
        return Err("fewer than two verified optima".to_owned());
    }
    let y_label = members
        .iter()
        .find_map(|m| m.outcome.as_ref().ok())
        .and_then(|r| r.wind_reference_field.clone())
        .unwrap_or_else(|| "objective".to_owned());
    let png = out.join("family.png");
    let svg = out.join("family.svg");
    draw_family(
        &BitMapBackend::new(&png, (900, 600)).into_drawing_area(),
        parameter,
        &y_label,
        &points,
    )?;
    draw_family(
        &SVGBackend::new(&svg, (900, 600)).into_drawing_area(),
        parameter,
        &y_label,
        &points,
    )
}

fn draw_family<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    parameter: &str,
    y_label: &str,
    points: &[(f64, f64)],
) -> Result<(), String> {
    let font = super::plot::FONT_FAMILY;
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    let (x0, x1) = bounds(points.iter().map(|p| p.0));
    let (y0, y1) = bounds(points.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("Optimal cycles: {y_label} against {parameter}"),
            (font, 22),
        )
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(parameter)
        .y_desc(y_label)
        .label_style((font, 15))
        .draw()
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new(
            points.iter().copied(),
            BLUE.stroke_width(2),
        ))
        .map_err(e)?;
    chart
        .draw_series(points.iter().map(|&p| Circle::new(p, 4, BLUE.filled())))
        .map_err(e)?;
    area.present().map_err(e)
}

fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let pad = ((hi - lo) * 0.08).max(1e-6 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}
