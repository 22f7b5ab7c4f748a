//! Scenarios, runs and sweeps: the CLI's `check`, `run` and `sweep` pipelines, called with the
//! same soar-scenario and soar-research functions, their results handed to Python as JSON text
//! (summary.json, serialised by the same serde code) and columns of trajectory.csv's text.

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use soar_research::sweep::{ParamRange, SweepOptions, SweepPlan};
use soar_scenario::output::trajectory_csv;
use soar_scenario::overrides::Override;
use soar_scenario::{CheckedFile, LoadedScenario, RunOptions, ScenarioError as RustError};

create_exception!(soar, SoarError, PyException, "Base class of soar's errors.");
create_exception!(
    soar,
    ScenarioError,
    SoarError,
    "Invalid input: the message names the file, the line or field, and what was expected (as the CLI prints it)."
);
create_exception!(
    soar,
    OutputError,
    SoarError,
    "An output file or folder could not be written."
);

create_exception!(
    soar,
    InternalError,
    ScenarioError,
    "A failure inside soar, not in the input: a Rust panic, caught and raised as this subclass of ScenarioError (never a PanicException). A bug: please report it with the input."
);

/// Runs `f`, turning a Rust panic into [`InternalError`] (a `soar.ScenarioError`) instead of
/// pyo3's `PanicException`: every entry point of the module runs inside it. A panic inside
/// `py.detach` or a rayon worker unwinds to here too.
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let text = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "(no message)".to_owned());
            Err(InternalError::new_err(format!(
                "internal error (a bug in soar, not in the input; please report it with the input): {text}"
            )))
        }
    }
}

/// Panics with `message` inside [`guard`] (with the GIL released when `detached`, as `run` and
/// `sweep` fly): the test of the panic path (python/tests), private.
#[pyfunction]
#[pyo3(signature = (message, detached = false))]
fn _panic_for_test(py: Python<'_>, message: String, detached: bool) -> PyResult<()> {
    guard(|| -> PyResult<()> {
        if detached {
            py.detach(|| panic!("{message}"))
        } else {
            panic!("{message}")
        }
    })
}

/// The CLI's report of an error: its message and each cause not already contained in it
/// (crates/soar/src/commands/mod.rs `error_report`, without the `soar: ` prefix).
fn message(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let cause_text = cause.to_string();
        if !text.contains(&cause_text) {
            text.push_str("\n  caused by: ");
            text.push_str(&cause_text);
        }
        source = cause.source();
    }
    text
}

/// A soar-scenario error as the Python exception of its kind.
pub(crate) fn to_py(error: &RustError) -> PyErr {
    if error.is_input_error() {
        ScenarioError::new_err(message(error))
    } else {
        OutputError::new_err(message(error))
    }
}

fn parse_overrides(set: &[String]) -> PyResult<Vec<Override>> {
    set.iter()
        .map(|s| {
            s.parse::<Override>()
                .map_err(|e| to_py(&RustError::OverrideSyntax(e)))
        })
        .collect()
}

/// A loaded scenario: the file, its `--set` overrides, and what they give.
#[pyclass(module = "soar._soar", frozen)]
pub(crate) struct Scenario {
    pub(crate) loaded: LoadedScenario,
    overrides: Vec<String>,
}

#[pymethods]
impl Scenario {
    /// The scenario's `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.loaded.scenario.name
    }

    /// The scenario's `description`.
    #[getter]
    fn description(&self) -> &str {
        &self.loaded.scenario.description
    }

    /// The scenario file.
    #[getter]
    fn path(&self) -> PathBuf {
        self.loaded.path.clone()
    }

    /// The airframe file found for it.
    #[getter]
    fn airframe_path(&self) -> PathBuf {
        self.loaded.airframe_path.clone()
    }

    /// The `--set` overrides applied, `PATH=VALUE` each.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.clone()
    }

    /// `"point_mass"` or `"six_dof"`, as summary.json's `model`.
    #[getter]
    fn model(&self) -> &'static str {
        match self.loaded.scenario.model {
            soar_scenario::schema::ModelSpec::PointMass { .. } => "point_mass",
            soar_scenario::schema::ModelSpec::SixDof { .. } => "six_dof",
        }
    }

    /// The scenario's `duration_s`.
    #[getter]
    fn duration_s(&self) -> f64 {
        self.loaded.scenario.duration_s
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, path={:?}, overrides={:?})",
            self.loaded.scenario.name, self.loaded.path, self.overrides
        )
    }
}

/// Reads, overrides, parses and validates a scenario and loads its airframe (`soar run`'s
/// loading).
#[pyfunction]
#[pyo3(signature = (path, set = Vec::new()))]
fn load(py: Python<'_>, path: PathBuf, set: Vec<String>) -> PyResult<Scenario> {
    guard(|| {
        let overrides = parse_overrides(&set)?;
        let loaded = py
            .detach(|| soar_scenario::load_scenario(&path, &overrides))
            .map_err(|e| to_py(&e))?;
        Ok(Scenario {
            loaded,
            overrides: set,
        })
    })
}

/// `soar check FILE`: `("scenario" | "airframe", name)`.
#[pyfunction]
fn check(py: Python<'_>, path: PathBuf) -> PyResult<(&'static str, String)> {
    guard(|| match py.detach(|| soar_scenario::check_file(&path)) {
        Ok(CheckedFile::Scenario(name)) => Ok(("scenario", name)),
        Ok(CheckedFile::Airframe(name)) => Ok(("airframe", name)),
        Err(error) => Err(to_py(&error)),
    })
}

/// Splits CSV text into its header and columns: a column whose every cell parses as a number
/// becomes a float64 array, any other a list of strings.
fn csv_columns<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyDict>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let mut cells: Vec<Vec<&str>> = vec![Vec::new(); header.len()];
    for line in lines.filter(|l| !l.is_empty()) {
        for (column, cell) in cells.iter_mut().zip(line.split(',')) {
            column.push(cell);
        }
    }
    let out = PyDict::new(py);
    for (name, column) in header.iter().zip(cells) {
        let numbers: Option<Vec<f64>> = column.iter().map(|c| c.parse::<f64>().ok()).collect();
        match numbers {
            Some(values) => out.set_item(*name, PyArray1::from_vec(py, values))?,
            None => out.set_item(*name, PyList::new(py, column)?)?,
        }
    }
    Ok(out)
}

/// Flies a loaded scenario (`soar run`'s `prepare` → `fly`) with the GIL released; returns
/// summary.json's text and trajectory.csv's columns.
#[pyfunction]
#[pyo3(signature = (scenario, duration_s = None))]
fn run<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    duration_s: Option<f64>,
) -> PyResult<(String, Bound<'py, PyDict>)> {
    guard(|| {
        let options = RunOptions { duration_s };
        let (json, csv) = py
            .detach(|| {
                soar_scenario::run(&scenario.loaded, &options).map(|result| {
                    let json = serde_json::to_string_pretty(&result.summary)
                        .expect("summary is plain data");
                    (json, trajectory_csv(&result.trajectory))
                })
            })
            .map_err(|e| to_py(&e))?;
        Ok((json, csv_columns(py, &csv)?))
    })
}

/// `soar sweep FILE --param … --out DIR`: soar-research's parallel sweep with the GIL released;
/// returns the path and the columns of results.csv.
#[pyfunction]
#[pyo3(signature = (path, params, out, jobs = None, duration_s = None))]
fn sweep<'py>(
    py: Python<'py>,
    path: PathBuf,
    params: Vec<String>,
    out: PathBuf,
    jobs: Option<usize>,
    duration_s: Option<f64>,
) -> PyResult<(PathBuf, Bound<'py, PyDict>)> {
    guard(|| sweep_inner(py, &path, &params, &out, jobs, duration_s))
}

fn sweep_inner<'py>(
    py: Python<'py>,
    path: &std::path::Path,
    params: &[String],
    out: &std::path::Path,
    jobs: Option<usize>,
    duration_s: Option<f64>,
) -> PyResult<(PathBuf, Bound<'py, PyDict>)> {
    let ranges = params
        .iter()
        .map(|p| p.parse::<ParamRange>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| to_py(&e))?;
    let plan = SweepPlan::new(ranges).map_err(|e| to_py(&e))?;
    let options = SweepOptions {
        jobs,
        duration_s,
        ..SweepOptions::default()
    };
    let report = py
        .detach(|| soar_research::sweep::sweep(path, &plan, &options, out, &|_, _| {}))
        .map_err(|e| to_py(&e))?;
    let text = std::fs::read_to_string(&report.results).map_err(|source| {
        to_py(&RustError::Read {
            path: report.results.clone(),
            source,
        })
    })?;
    Ok((report.results.clone(), csv_columns(py, &text)?))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SoarError", py.get_type::<SoarError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_class::<Scenario>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    Ok(())
}
