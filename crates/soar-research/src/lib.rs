#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![warn(clippy::print_stdout, clippy::print_stderr)]

pub mod cluster;
pub mod feasibility;
pub mod min_wind;
pub mod optimize;
pub mod periodic;
pub mod profile;
pub mod sweep;
