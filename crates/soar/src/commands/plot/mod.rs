//! `soar plot DIR`: figures of a run's `trajectory.csv` and `summary.json`, each as PNG and SVG
//! (plotters).
//!
//! - `speeds`: height, airspeed and ground speed against time;
//! - `energy`: air-relative `m·g·h + ½·m·V_air²` and inertial `m·g·h + ½·m·V_ground²` energy
//!   against time;
//! - `three-view`: plan (east–north), side (north–height) and front (east–height) views of the
//!   flight path, and the plan view in the air-mass frame ("wind off", as in the talk): the
//!   position less the drift of the air, `x_air(t) = x(t) − ∫₀ᵗ W dt` (trapezoidal rule over the
//!   samples, W the wind logged at the aircraft);
//! - `cycle-energy`: air-relative energy at the start of each complete cycle.
//!
//! Labels use DejaVu Sans, compiled into the binary (`assets/DejaVuSans.ttf`, free licence in
//! `assets/DejaVuSans-LICENSE.txt`), so plotting needs no system font; `$SOAR_FONT` names another
//! TrueType file to use instead.

mod chart;
mod data;

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

pub(crate) use chart::FONT_FAMILY;
use chart::{BLUE_, GREEN_, Labels, ORANGE, Path3, Series, line_chart, view_3d};
pub(crate) use data::TimeWindow;
use data::{Cycle, Trajectory, read_summary};

const SIZE: (u32, u32) = (1200, 800);

/// DejaVu Sans (Bitstream Vera licence with DejaVu changes; see assets/DejaVuSans-LICENSE.txt).
const EMBEDDED_FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

pub(crate) fn register_font() -> Result<(), String> {
    static REGISTERED: std::sync::OnceLock<Result<(), String>> = std::sync::OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let bytes: Vec<u8> = match std::env::var_os("SOAR_FONT") {
                Some(path) => std::fs::read(&path).map_err(|e| {
                    format!(
                        "SOAR_FONT={}: cannot read the font: {e}",
                        PathBuf::from(&path).display()
                    )
                })?,
                None => EMBEDDED_FONT.to_vec(),
            };
            // plotters keeps fonts for the life of the program.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, bytes)
                .map_err(|_| "the plot font is not a valid TrueType font".to_owned())
        })
        .clone()
}

/// The panels of the `flight` figure when `--vars` is not given: height and airspeed, then what
/// a soaring cycle asks of the wing — lift coefficient, load factor and bank.
pub(crate) const DEFAULT_VARS: [&str; 5] = [
    "altitude_m",
    "airspeed_mps",
    "lift_coefficient",
    "load_factor",
    "bank_deg",
];

/// What `soar plot` was asked for besides the run folder.
#[derive(Debug, Clone, Default)]
pub(crate) struct PlotOptions {
    /// Columns of the `flight` figure, one panel each; `None`: [`DEFAULT_VARS`].
    pub(crate) vars: Option<Vec<String>>,
    /// The part of the run shown; `None`: all of it.
    pub(crate) time: Option<TimeWindow>,
    /// The title line: the scenario's name and its wind.
    pub(crate) title: String,
}

/// One panel of the `flight` figure: the column's name and its values.
struct Panel {
    name: String,
    values: Vec<f64>,
}

/// The data of all figures, inside the time window.
struct Figures {
    title: String,
    t: Vec<f64>,
    north: Vec<f64>,
    east: Vec<f64>,
    height: Vec<f64>,
    airspeed: Vec<f64>,
    groundspeed: Vec<f64>,
    energy_air: Vec<f64>,
    energy_inertial: Vec<f64>,
    north_air: Vec<f64>,
    east_air: Vec<f64>,
    cycles: Vec<Cycle>,
    panels: Vec<Panel>,
}

/// Position relative to the air mass: the position less the air's displacement ∫W dt
/// (trapezoidal), over the whole run so that a window shows the same path.
fn air_mass_path(trajectory: &Trajectory) -> Result<(Vec<f64>, Vec<f64>), String> {
    let t = trajectory.column("t_s")?;
    let north = trajectory.column("north_m")?;
    let east = trajectory.column("east_m")?;
    let wind_n = trajectory.column("wind_n_mps")?;
    let wind_e = trajectory.column("wind_e_mps")?;
    let (mut drift_n, mut drift_e) = (0.0, 0.0);
    let mut north_air = vec![north[0]];
    let mut east_air = vec![east[0]];
    for i in 1..t.len() {
        let dt = t[i] - t[i - 1];
        drift_n += 0.5 * (wind_n[i] + wind_n[i - 1]) * dt;
        drift_e += 0.5 * (wind_e[i] + wind_e[i - 1]) * dt;
        north_air.push(north[i] - drift_n);
        east_air.push(east[i] - drift_e);
    }
    Ok((north_air, east_air))
}

/// The `flight` figure's panels; a column the file lacks is left out with a note in `notes`.
fn panels(
    trajectory: &Trajectory,
    vars: &[String],
    notes: &mut Vec<String>,
) -> Result<Vec<Panel>, String> {
    let mut panels = Vec::new();
    for name in vars {
        match trajectory.get(name)? {
            Some(values) => panels.push(Panel {
                name: name.clone(),
                values,
            }),
            None => notes.push(format!(
                "trajectory.csv has no column `{name}`; its panel of flight.png is left out"
            )),
        }
    }
    if panels.is_empty() {
        return Err(format!(
            "none of the --vars is a column of trajectory.csv ({}); the columns are: {}",
            vars.join(", "),
            trajectory.names().join(", ")
        ));
    }
    Ok(panels)
}

fn load(dir: &Path, options: &PlotOptions, notes: &mut Vec<String>) -> Result<Figures, String> {
    let trajectory = Trajectory::read(&dir.join("trajectory.csv"))?;
    let (name, cycles) = read_summary(dir)?;
    let vars: Vec<String> = options
        .vars
        .clone()
        .unwrap_or_else(|| DEFAULT_VARS.iter().map(|v| (*v).to_owned()).collect());
    let t = trajectory.column("t_s")?;
    let keep: Vec<bool> = t
        .iter()
        .map(|&t| options.time.is_none_or(|w| w.contains(t)))
        .collect();
    if keep.iter().filter(|k| **k).count() < 2 {
        return Err(format!(
            "--time: fewer than two samples between {} s and {} s (the run spans {} s to {} s)",
            options.time.map_or(0.0, |w| w.start_s),
            options.time.map_or(0.0, |w| w.end_s),
            t[0],
            t[t.len() - 1]
        ));
    }
    let window = |values: Vec<f64>| -> Vec<f64> {
        values
            .into_iter()
            .zip(&keep)
            .filter_map(|(v, k)| k.then_some(v))
            .collect()
    };
    let (north_air, east_air) = air_mass_path(&trajectory)?;
    let panels = panels(&trajectory, &vars, notes)?
        .into_iter()
        .map(|p| Panel {
            name: p.name,
            values: window(p.values),
        })
        .collect();
    let cycles = cycles
        .into_iter()
        .filter(|c| options.time.is_none_or(|w| w.contains(c.start_s)))
        .collect();
    let title = if options.title.is_empty() {
        name
    } else {
        options.title.clone()
    };
    Ok(Figures {
        title,
        height: window(trajectory.column("altitude_m")?),
        airspeed: window(trajectory.column("airspeed_mps")?),
        groundspeed: window(trajectory.column("groundspeed_mps")?),
        energy_air: window(trajectory.column("energy_air_j")?),
        energy_inertial: window(trajectory.column("energy_inertial_j")?),
        north: window(trajectory.column("north_m")?),
        east: window(trajectory.column("east_m")?),
        t: window(t),
        north_air: window(north_air),
        east_air: window(east_air),
        cycles,
        panels,
    })
}

/// A column name as an axis label: `bank_deg` → `bank, deg`, `load_factor` → `load factor`.
fn axis_label(column: &str) -> String {
    const UNITS: [(&str, &str); 9] = [
        ("_mps", "m/s"),
        ("_deg", "deg"),
        ("_dps", "deg/s"),
        ("_m", "m"),
        ("_s", "s"),
        ("_j", "J"),
        ("_n", "N"),
        ("_w", "W"),
        ("_kg", "kg"),
    ];
    for (suffix, unit) in UNITS {
        if let Some(stem) = column.strip_suffix(suffix) {
            return format!("{}, {unit}", stem.replace('_', " "));
        }
    }
    match column {
        "lift_coefficient" => "lift coefficient CL".to_owned(),
        "load_factor" => "load factor, g".to_owned(),
        _ => column.replace('_', " "),
    }
}

/// The `flight` figure: one panel per column, stacked, sharing the time axis.
fn draw_flight<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, f: &Figures) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let rows = area.split_evenly((f.panels.len(), 1));
    for (panel, row) in f.panels.iter().zip(&rows) {
        let label = axis_label(&panel.name);
        line_chart(
            row,
            &Labels {
                caption: "",
                x: "time, s",
                y: &label,
                whole_x: false,
            },
            &[(&panel.name, &f.t, &panel.values, BLUE_)],
            false,
        )?;
    }
    Ok(())
}

/// The `cycle-3d` figure: the last complete cycle in the window, or the whole window's path when
/// no cycle is complete in it.
fn draw_cycle_3d<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &Figures,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let Some(cycle) = f.cycles.last() else {
        let whole = Path3 {
            east: &f.east,
            north: &f.north,
            height: &f.height,
        };
        return view_3d(
            area,
            "Flight path (no complete cycle in the window)",
            &whole,
        );
    };
    let inside: Vec<usize> = (0..f.t.len())
        .filter(|&i| (cycle.start_s..=cycle.start_s + cycle.period_s).contains(&f.t[i]))
        .collect();
    let pick = |values: &[f64]| -> Vec<f64> { inside.iter().map(|&i| values[i]).collect() };
    let (east, north, height) = (pick(&f.east), pick(&f.north), pick(&f.height));
    let caption = format!(
        "Cycle {}: {} s to {} s",
        chart::tick(&cycle.index),
        chart::tick(&cycle.start_s),
        chart::tick(&(cycle.start_s + cycle.period_s))
    );
    let path = Path3 {
        east: &east,
        north: &north,
        height: &height,
    };
    view_3d(area, &caption, &path)
}

/// One panel of the three-view: caption, x and y labels, x and y, colour, equal aspect.
type View<'a> = (
    &'a str,
    &'a str,
    &'a str,
    &'a [f64],
    &'a [f64],
    RGBColor,
    bool,
);

fn draw_three_view<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    f: &Figures,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let panels = area.split_evenly((2, 2));
    let views: [View<'_>; 4] = [
        (
            "Plan view (over the Earth)",
            "east, m",
            "north, m",
            &f.east,
            &f.north,
            BLUE_,
            true,
        ),
        (
            "Plan view in the air mass (wind off)",
            "east, m",
            "north, m",
            &f.east_air,
            &f.north_air,
            ORANGE,
            true,
        ),
        (
            "Side view",
            "north, m",
            "height, m",
            &f.north,
            &f.height,
            BLUE_,
            false,
        ),
        (
            "Front view",
            "east, m",
            "height, m",
            &f.east,
            &f.height,
            BLUE_,
            false,
        ),
    ];
    for (panel, (caption, x, y, xs, ys, color, equal)) in panels.iter().zip(views) {
        let labels = Labels {
            caption,
            x,
            y,
            whole_x: false,
        };
        line_chart(panel, &labels, &[("path", xs, ys, color)], equal)?;
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    name: &str,
    root: DrawingArea<DB, Shift>,
    f: &Figures,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(&f.title, (FONT_FAMILY, 18))
        .map_err(|e| e.to_string())?;
    match name {
        "speeds" => {
            let series: [Series<'_>; 3] = [
                ("height, m", &f.t, &f.height, GREEN_),
                ("airspeed, m/s", &f.t, &f.airspeed, BLUE_),
                ("ground speed, m/s", &f.t, &f.groundspeed, ORANGE),
            ];
            let labels = Labels {
                caption: "Height, airspeed and ground speed",
                x: "time, s",
                y: "m, m/s",
                whole_x: false,
            };
            line_chart(&root, &labels, &series, false)?;
        }
        "energy" => {
            let labels = Labels {
                caption: "Energy: air-relative m·g·h + ½·m·V_air², inertial m·g·h + ½·m·V_ground²",
                x: "time, s",
                y: "J",
                whole_x: false,
            };
            let series: [Series<'_>; 2] = [
                ("air-relative", &f.t, &f.energy_air, BLUE_),
                ("inertial", &f.t, &f.energy_inertial, ORANGE),
            ];
            line_chart(&root, &labels, &series, false)?;
        }
        "flight" => draw_flight(&root, f)?,
        "three-view" => draw_three_view(&root, f)?,
        "cycle-3d" => draw_cycle_3d(&root, f)?,
        _ => {
            // "cycle-energy"
            let (caption, x, y) = if f.cycles.is_empty() {
                (
                    "Air-relative energy at the start of each cycle (no complete cycles)",
                    vec![0.0],
                    vec![f.energy_air[0]],
                )
            } else {
                (
                    "Air-relative energy at the start of each cycle",
                    f.cycles.iter().map(|c| c.index).collect(),
                    f.cycles.iter().map(|c| c.energy_air_start_j).collect(),
                )
            };
            let labels = Labels {
                caption,
                x: "cycle",
                y: "J",
                whole_x: true,
            };
            line_chart(&root, &labels, &[("start of cycle", &x, &y, BLUE_)], false)?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// The figures `soar plot` writes, each as `<name>.png` and `<name>.svg`.
pub(crate) const FIGURES: [&str; 6] = [
    "speeds",
    "energy",
    "flight",
    "three-view",
    "cycle-3d",
    "cycle-energy",
];

/// Why `soar plot` failed: its input (the run's files, the options, the font), exit code 3, or
/// writing a figure, exit code 1.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum PlotError {
    /// The run's files or the options are wrong: a configuration error.
    Input(String),
    /// A figure could not be written.
    Output(String),
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Input(message) | Self::Output(message) => f.write_str(message),
        }
    }
}

/// Writes every figure of the run in `dir` into `out` (created if needed); returns the files and
/// the notes (panels left out) for the user.
pub(crate) fn plot(
    dir: &Path,
    out: &Path,
    options: &PlotOptions,
) -> Result<(Vec<PathBuf>, Vec<String>), PlotError> {
    let mut notes = Vec::new();
    let figures = load(dir, options, &mut notes).map_err(PlotError::Input)?;
    register_font().map_err(PlotError::Input)?;
    plot_figures(&figures, out).map(|written| (written, notes))
}

fn plot_figures(figures: &Figures, out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let fail = |e: String| PlotError::Output(e);
    std::fs::create_dir_all(out).map_err(|e| fail(format!("{}: {e}", out.display())))?;
    let mut written = Vec::new();
    for name in FIGURES {
        let png = out.join(format!("{name}.png"));
        draw(
            name,
            BitMapBackend::new(&png, SIZE).into_drawing_area(),
            figures,
        )
        .map_err(|e| fail(format!("{}: {e}", png.display())))?;
        let svg = out.join(format!("{name}.svg"));
        draw(
            name,
            SVGBackend::new(&svg, SIZE).into_drawing_area(),
            figures,
        )
        .map_err(|e| fail(format!("{}: {e}", svg.display())))?;
        written.push(png);
        written.push(svg);
    }
    Ok(written)
}

/// `soar plot DIR [--scenario FILE] [--vars A,B] [--time A..B] [--out DIR]`.
pub(crate) fn command(args: &crate::args::PlotArgs) -> std::process::ExitCode {
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("plots"));
    if let Err(code) = super::check_out_dir("--out", &out) {
        return code;
    }
    let title = match &args.scenario {
        Some(file) => match soar_scenario::load_scenario(file, &[]) {
            Ok(loaded) => format!(
                "{}, wind {}",
                loaded.scenario.name,
                data::wind_text(&loaded)
            ),
            Err(error) => return super::input_error(&error),
        },
        None => String::new(),
    };
    let options = PlotOptions {
        vars: args.vars.clone(),
        time: args.time,
        title,
    };
    match plot(&args.dir, &out, &options) {
        Ok((files, notes)) => {
            for note in notes {
                eprintln!("soar: plot: note: {note}");
            }
            println!("plots:     {} files in {}", files.len(), out.display());
            std::process::ExitCode::SUCCESS
        }
        Err(error) => {
            eprintln!("soar: plot: {error}");
            std::process::ExitCode::from(match error {
                PlotError::Input(_) => super::EXIT_CONFIG,
                PlotError::Output(_) => super::EXIT_RUNTIME,
            })
        }
    }
}
