//! What the figures show: `trajectory.csv` read by column name, `summary.json`'s cycles, the time
//! window of `--time A..B`, and the title line naming the scenario and its wind.

use std::path::Path;

/// Largest trajectory.csv `soar plot` reads, bytes: 4 GiB, what a run of the most samples it
/// records ([`soar_scenario::MAX_TRAJECTORY_SAMPLES`], about 400 bytes each) writes.
const MAX_TRAJECTORY_BYTES: u64 = 4 << 30;

/// The columns of `trajectory.csv` that hold text, not numbers (the controller's phase).
const TEXT_COLUMNS: [&str; 1] = ["phase"];

/// Columns of `trajectory.csv` by name, read strictly: every cell of a number column is a
/// number (`NaN` and `inf` as soar writes them included), and time never decreases.
#[derive(Debug)]
pub(super) struct Trajectory {
    header: Vec<String>,
    /// Whether each column holds text ([`TEXT_COLUMNS`]); its cells are not kept.
    text: Vec<bool>,
    rows: Vec<Vec<f64>>,
}

impl Trajectory {
    pub(super) fn read(path: &Path) -> Result<Self, String> {
        let text = soar_aero::text_file::read_regular_text_file_limited(path, MAX_TRAJECTORY_BYTES)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Self::parse(&text, path)
    }

    fn parse(text: &str, path: &Path) -> Result<Self, String> {
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| format!("{}: empty file", path.display()))?
            .split(',')
            .map(|h| h.trim().to_owned())
            .collect();
        let is_text: Vec<bool> = header
            .iter()
            .map(|h| TEXT_COLUMNS.contains(&h.as_str()))
            .collect();
        let mut rows = Vec::new();
        for (n, line) in lines.enumerate() {
            let line_number = n + 2;
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != header.len() {
                return Err(format!(
                    "{}:{line_number}: {} cells, the header has {}",
                    path.display(),
                    cells.len(),
                    header.len()
                ));
            }
            let mut row = Vec::with_capacity(cells.len());
            for (column, (cell, &text)) in cells.iter().zip(&is_text).enumerate() {
                if text {
                    row.push(f64::NAN);
                    continue;
                }
                let value = cell.trim().parse::<f64>().map_err(|_| {
                    format!(
                        "{}:{line_number}: column {} (`{}`): `{}` is not a number",
                        path.display(),
                        column + 1,
                        header[column],
                        cell.trim()
                    )
                })?;
                row.push(value);
            }
            rows.push(row);
        }
        if rows.len() < 2 {
            return Err(format!("{}: fewer than two samples", path.display()));
        }
        let trajectory = Self {
            header,
            text: is_text,
            rows,
        };
        trajectory.check_time(path)?;
        Ok(trajectory)
    }

    /// Time is finite, never decreases from one sample to the next, and the run spans some.
    fn check_time(&self, path: &Path) -> Result<(), String> {
        let t = self
            .column("t_s")
            .map_err(|e| format!("{}: {e}", path.display()))?;
        for (i, pair) in t.windows(2).enumerate() {
            if !(pair[0].is_finite() && pair[1].is_finite()) || pair[1] < pair[0] {
                return Err(format!(
                    "{}:{}: `t_s` goes from {} s to {} s: time must increase from sample to sample",
                    path.display(),
                    i + 3,
                    pair[0],
                    pair[1]
                ));
            }
        }
        if t[t.len() - 1] <= t[0] {
            return Err(format!(
                "{}: every sample is at t = {} s: time must increase over the run",
                path.display(),
                t[0]
            ));
        }
        Ok(())
    }

    /// The column `name`: `Ok(None)` if the file lacks it, an error if it holds text.
    pub(super) fn get(&self, name: &str) -> Result<Option<Vec<f64>>, String> {
        let Some(index) = self.header.iter().position(|h| h == name) else {
            return Ok(None);
        };
        if self.text[index] {
            let numbers: Vec<&str> = self
                .header
                .iter()
                .zip(&self.text)
                .filter(|(_, text)| !**text)
                .map(|(h, _)| h.as_str())
                .collect();
            return Err(format!(
                "column `{name}` of trajectory.csv holds text, which cannot be plotted; the \
                 number columns are: {}",
                numbers.join(", ")
            ));
        }
        Ok(Some(self.rows.iter().map(|r| r[index]).collect()))
    }

    /// The column `name`, which every trajectory has.
    pub(super) fn column(&self, name: &str) -> Result<Vec<f64>, String> {
        self.get(name)?
            .ok_or_else(|| format!("trajectory.csv has no column `{name}`"))
    }

    /// The header, for a message that lists what there is.
    pub(super) fn names(&self) -> &[String] {
        &self.header
    }
}

/// `--time A..B`, s: the part of the run shown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TimeWindow {
    pub(crate) start_s: f64,
    pub(crate) end_s: f64,
}

impl std::str::FromStr for TimeWindow {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = || format!("`{text}`: expected A..B in seconds with A < B, e.g. 100..160");
        let (a, b) = text.split_once("..").ok_or_else(bad)?;
        let number = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
        match (number(a), number(b)) {
            (Some(start_s), Some(end_s)) if start_s < end_s => Ok(Self { start_s, end_s }),
            _ => Err(bad()),
        }
    }
}

impl TimeWindow {
    pub(super) fn contains(&self, t: f64) -> bool {
        (self.start_s..=self.end_s).contains(&t)
    }
}

/// A complete cycle from `summary.json`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Cycle {
    pub(super) index: f64,
    pub(super) start_s: f64,
    pub(super) period_s: f64,
    pub(super) energy_air_start_j: f64,
}

/// `summary.json`'s scenario name and complete cycles, read strictly: every cycle has its
/// numbers.
pub(super) fn read_summary(dir: &Path) -> Result<(String, Vec<Cycle>), String> {
    let path = dir.join("summary.json");
    let summary: serde_json::Value = serde_json::from_str(
        &soar_aero::read_regular_text_file(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?,
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    let cycles = match &summary["cycles"] {
        serde_json::Value::Null => Vec::new(),
        serde_json::Value::Array(cycles) => cycles
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let number = |key: &str| {
                    c[key].as_f64().ok_or_else(|| {
                        format!(
                            "{}: `cycles[{i}].{key}`: expected a number, found {}",
                            path.display(),
                            c[key]
                        )
                    })
                };
                Ok(Cycle {
                    index: number("index")?,
                    start_s: number("start_s")?,
                    period_s: number("period_s")?,
                    energy_air_start_j: number("energy_air_start_j")?,
                })
            })
            .collect::<Result<_, String>>()?,
        other => {
            return Err(format!(
                "{}: `cycles`: expected a list of cycles, found {other}",
                path.display()
            ));
        }
    };
    let name = summary["scenario"].as_str().unwrap_or("run").to_owned();
    Ok((name, cycles))
}

/// Most characters of the wind in a title (a tabulated profile or a Dryden field is long).
const WIND_TITLE_CHARS: usize = 72;

/// The wind of a scenario as a title writes it: its RON, shortened.
pub(super) fn wind_text(loaded: &soar_scenario::LoadedScenario) -> String {
    let text = soar_scenario::parse::options()
        .to_string(&loaded.scenario.wind)
        .unwrap_or_else(|_| "?".to_owned())
        .replace(',', ", ")
        .replace(':', ": ");
    if text.chars().count() > WIND_TITLE_CHARS {
        let short: String = text.chars().take(WIND_TITLE_CHARS - 1).collect();
        format!("{short}…")
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Trajectory, String> {
        Trajectory::parse(text, Path::new("run/trajectory.csv"))
    }

    /// Issue 32: a text cell in a number column is named by file, line and column; a time axis
    /// that stands still or goes back is refused; a text column cannot be plotted.
    #[test]
    fn the_trajectory_is_read_strictly() {
        let good = "t_s,altitude_m,phase\n0,10,climb\n0.1,NaN,dive, turn\n";
        // A comma in the phase would split it: soar writes a space instead.
        assert!(parse(good).unwrap_err().contains(":3: 4 cells"));
        let good = "t_s,altitude_m,phase\n0,10,climb\n0.1,NaN,dive\n0.1,inf,dive\n";
        let trajectory = parse(good).unwrap();
        assert_eq!(trajectory.column("t_s").unwrap(), vec![0.0, 0.1, 0.1]);
        assert!(trajectory.column("altitude_m").unwrap()[1].is_nan());
        assert_eq!(trajectory.get("missing"), Ok(None));
        let text = trajectory.get("phase").unwrap_err();
        assert!(
            text.contains("`phase`")
                && text.contains("holds text")
                && text.contains("t_s, altitude_m"),
            "{text}"
        );
        let error = parse("t_s,altitude_m,phase\n0,10,climb\n0.1,ten,dive\n").unwrap_err();
        assert_eq!(
            error,
            "run/trajectory.csv:3: column 2 (`altitude_m`): `ten` is not a number"
        );
        let error = parse("t_s,altitude_m\n0,1\n0.2,1\n0.1,1\n").unwrap_err();
        assert!(
            error.starts_with("run/trajectory.csv:4: `t_s` goes from 0.2 s to 0.1 s"),
            "{error}"
        );
        let error = parse("t_s,altitude_m\n5,1\n5,2\n").unwrap_err();
        assert!(error.contains("every sample is at t = 5 s"), "{error}");
        let error = parse("t_s,altitude_m\nNaN,1\n5,2\n").unwrap_err();
        assert!(error.contains("time must increase"), "{error}");
        let error = parse("altitude_m\n1\n2\n").unwrap_err();
        assert!(error.contains("no column `t_s`"), "{error}");
    }
}
