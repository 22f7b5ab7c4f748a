#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

mod error;
mod geometry;
mod lattice;
mod solve;

pub use error::VlmError;
pub use geometry::{
    Camber, Configuration, ControlSurface, MAX_LENGTH_M, MAX_PANELS, Reference, Section, Spacing,
    Surface, WARN_PANELS,
};
pub use lattice::Lattice;
pub use solve::{
    BodyCoefficients, Derivatives, FlightCondition, Solution, StabilityCoefficients, Trefftz,
};
