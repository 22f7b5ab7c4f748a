//! Section 6: optimal cycles. `soar optimize` (soar-research on soar-trajopt) from the shipped
//! scenario files against the published optimal-control results: Zhao (2004) / Darby et al.
//! (2011) — the minimum wind gradient of a glider's closed loop — and Sachs (2005) / Bousquet et
//! al. (2017) — the wandering albatross' minimum reference wind and its cycle — with the
//! forward-integration closure of each optimum and figures of Sachs' optimal cycle.

use std::path::Path;

use soar_research::optimize::{OptimizeRequest, optimize};
use soar_trajopt::Solution;

use crate::report::{Digits, Figure, Row, Section, Series};
use crate::{ValidationError, load};

const ZHAO: &str = "scenarios/zhao-glider-linear-gradient.ron";
const SACHS: &str = "scenarios/sachs-albatross-log-shear.ron";

/// Relative drift allowed for an optimum on a fresh run (assumed: the interior point stops at a
/// scaled KKT error of 1e-8 and the mesh at 0.1 %; 1e-6 of the value leaves room for the last digits of the
/// iteration to move with the platform's libm, far below the tolerances against the sources).
const OPTIMUM_DRIFT: f64 = 1e-6;

fn solve(root: &Path, file: &str) -> Result<Solution, ValidationError> {
    let loaded = load(root, file, &[])?;
    optimize(&loaded, &OptimizeRequest::default(), None)
        .map_err(|e| ValidationError::Model(format!("{file}: soar optimize: {e}")))
}

/// `row` with a relative drift tolerance for an optimum.
fn optimum(row: Row) -> Row {
    let value = row.soar_value.unwrap_or(0.0);
    row.drift(OPTIMUM_DRIFT * value.abs().max(1e-6))
}

fn zhao_rows(root: &Path, rows: &mut Vec<Row>) -> Result<(), ValidationError> {
    let s = solve(root, ZHAO)?;
    let beta = s.wind_scale * 0.08; // the scenario's generous 0.08 1/s times k
    rows.push(optimum(Row::compared(
        "optimal.zhao.min_gradient",
        "Zhao glider: minimum wind gradient of a closed loop",
        "1/s",
        0.06359,
        "Zhao 2004; Darby et al. 2011, GPOPS-II and yapss",
        beta,
        0.005 * 0.06359,
        Digits::Fixed(6),
        "tolerance 0.5 % (issue 15)",
    )));
    rows.push(optimum(Row::compared(
        "optimal.zhao.period",
        "Zhao glider: period of the optimal loop",
        "s",
        25.0,
        "≈ 25 s, the references",
        s.period_s,
        1.5,
        Digits::Fixed(2),
        "the references give the period to two figures",
    )));
    rows.push(optimum(Row::compared(
        "optimal.zhao.load_factor_max",
        "Zhao glider: largest load factor (the limit active)",
        "g",
        5.0,
        "the bound, active at the optimum",
        s.load_factor_max,
        1e-3,
        Digits::Fixed(4),
        "an active bound holds to the solver's tolerance",
    )));
    closure_rows("zhao", &s, rows);
    Ok(())
}

fn sachs_rows(
    root: &Path,
    rows: &mut Vec<Row>,
    figures: &mut Vec<Figure>,
) -> Result<(), ValidationError> {
    let s = solve(root, SACHS)?;
    let wref = s.wind_scale * 10.0; // the scenario's 10 m/s at 10 m times k
    rows.push(optimum(Row::compared(
        "optimal.sachs.min_wind",
        "wandering albatross: minimum reference wind at 10 m, lowest point 1.5 m",
        "m/s",
        8.6,
        "Sachs 2005",
        wref,
        0.02 * 8.6,
        Digits::Fixed(3),
        "tolerance 2 % (issue 15)",
    )));
    let swing = s.altitude_max_m - s.altitude_min_m;
    for (key, quantity, unit, published, value) in [
        (
            "period",
            "period of the optimal cycle",
            "s",
            7.2,
            s.period_s,
        ),
        ("height_swing", "height swing", "m", 19.2, swing),
        (
            "peak_airspeed",
            "peak airspeed",
            "m/s",
            21.5,
            s.airspeed_max_mps,
        ),
    ] {
        rows.push(optimum(Row::compared(
            format!("optimal.sachs.{key}"),
            format!("wandering albatross: {quantity}"),
            unit,
            published,
            "Bousquet et al. 2017, Table S1, after Sachs",
            value,
            0.05 * published,
            Digits::Fixed(2),
            "tolerance 5 % (issue 15); Sachs' bank, load-factor and period bounds are not stated \
             in the sources, soar uses its defaults (bank ≤ 80°, −2..5 g)",
        )));
    }
    closure_rows("sachs", &s, rows);
    figures.extend(sachs_figures(&s, wref));
    Ok(())
}

/// The forward-integration closure errors of an optimum against their tolerances.
fn closure_rows(name: &str, s: &Solution, rows: &mut Vec<Row>) {
    let (e, t) = (&s.closure_error, &s.closure_tolerance);
    for (state, unit, error, tolerance) in [
        ("height", "m", e.height_m, t.height_m),
        ("airspeed", "m/s", e.airspeed_mps, t.airspeed_mps),
        ("flight_path", "rad", e.flight_path_rad, t.flight_path_rad),
        ("heading", "rad", e.heading_rad, t.heading_rad),
        ("position", "m", e.position_m, t.position_m),
    ] {
        let (Some(error), Some(tolerance)) = (error, tolerance) else {
            continue;
        };
        rows.push(
            Row::bounded(
                format!("optimal.{name}.closure.{state}"),
                format!("{name}: one period flown with soar-dynamics' RK4, {state} closure error"),
                unit,
                0.0,
                "a periodic cycle closes exactly",
                error,
                tolerance,
                Digits::Sci(2),
                "open loop over one unstable period; bound: the optimizer's closure tolerance",
            )
            // The closure error is the residue of a converged solve: its value moves with the
            // solver's last iterations, the bound is what is checked.
            .drift(tolerance),
        );
    }
}

fn sachs_figures(s: &Solution, wref: f64) -> Vec<Figure> {
    let h = &s.history;
    let t: Vec<f64> = h.iter().map(|p| p.t_s).collect();
    let north: Vec<f64> = h.iter().map(|p| p.position_ned_m[0]).collect();
    let east: Vec<f64> = h.iter().map(|p| p.position_ned_m[1]).collect();
    let height: Vec<f64> = h.iter().map(|p| -p.position_ned_m[2]).collect();
    let title = format!("Sachs' albatross, optimal minimum-wind cycle (W_ref = {wref:.2} m/s)");
    vec![
        Figure {
            file_stem: "optimal-sachs-views".into(),
            title: format!("{title}: three views"),
            x_label: "east or north, m".into(),
            y_label: "north or height, m".into(),
            series: vec![
                Series::line("plan (east, north)", east.clone(), north.clone()),
                Series::line("side (north, height)", north, height.clone()),
                Series::line("front (east, height)", east, height),
            ],
            caption: "The optimal cycle of `scenarios/sachs-albatross-log-shear.ron` at the \
                      collocation points: plan, side and front views on one set of axes (the \
                      wind blows from the west, 270°)."
                .into(),
        },
        Figure {
            file_stem: "optimal-sachs-controls".into(),
            title: format!("{title}: CL, bank and load factor"),
            x_label: "time, s".into(),
            y_label: "CL, bank (rad), load factor (g)".into(),
            series: vec![
                Series::line(
                    "CL",
                    t.clone(),
                    h.iter().map(|p| p.lift_coefficient).collect(),
                ),
                Series::line(
                    "bank, rad",
                    t.clone(),
                    h.iter().map(|p| p.bank_rad).collect(),
                ),
                Series::line("load factor", t, h.iter().map(|p| p.load_factor).collect()),
            ],
            caption: "The optimal controls and the load factor over one period: CL rides its \
                      1.5 limit where the bird pulls up out of the dive."
                .into(),
        },
    ]
}

/// The section.
///
/// # Errors
/// A scenario that does not load, or an optimum that does not converge.
pub fn section(root: &Path) -> Result<Section, ValidationError> {
    let mut rows = Vec::new();
    let mut figures = Vec::new();
    zhao_rows(root, &mut rows)?;
    sachs_rows(root, &mut rows, &mut figures)?;
    Ok(Section {
        number: 6,
        title: "Optimal cycles".into(),
        intro: "`soar optimize` (soar-research on soar-trajopt: Hermite–Simpson collocation, an \
                interior-point NLP solver with exact dual-number derivatives, mesh refinement to \
                0.1 %) \
                from the shipped scenario files `scenarios/zhao-glider-linear-gradient.ron` and \
                `scenarios/sachs-albatross-log-shear.ron`, against the published optimal-control \
                results; every optimum is flown forward with soar-dynamics' point mass and RK4 \
                for one period, and its closure errors are bounded by the optimizer's \
                tolerances (docs/research-tools.md)."
            .into(),
        rows,
        notes: Vec::new(),
        figures,
    })
}
