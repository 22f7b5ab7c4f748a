//! `soar._soar`, the compiled private module of the `soar` Python package (`python/soar/`): the
//! scenario pipeline of soar-scenario (`load_scenario`, `check_file`, `run`), soar-research's
//! parallel sweep, and the point-mass learning environment of [`env`], stepped in Rust.
//!
//! The public Python API (`soar.load`, `soar.run`, `soar.sweep`, the Gymnasium environments) is
//! the pure-Python layer in `python/soar/`, which calls these functions; docstrings and type
//! stubs live there. Errors are soar-scenario's `ScenarioError`, raised as `soar.ScenarioError`
//! (input) or `soar.OutputError` (a file that could not be written), with the CLI's message.
//!
//! Built by maturin (`pip install ./python`), which enables pyo3's `extension-module` feature;
//! `cargo test -p soar-python` runs the Rust tests of the stepping core without Python.

#![warn(missing_docs)]
#![warn(clippy::print_stdout, clippy::print_stderr)]

pub mod env;
pub mod env6;
mod py_api;
mod py_env;

use pyo3::prelude::*;

/// The Python module.
#[pymodule]
fn _soar(m: &Bound<'_, PyModule>) -> PyResult<()> {
    py_api::register(m)?;
    py_env::register(m)?;
    Ok(())
}
