#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![warn(clippy::print_stdout, clippy::print_stderr)]

mod condition;
mod environment;
mod error;
pub mod geodetic;
mod gravity;
mod mass;
mod model;
mod observe;
mod ode;
mod point_mass;
mod propulsion;
mod rigid_body;
pub mod trig;
mod trim;

pub use condition::FlightCondition;
pub use environment::{Environment, height_m};
pub use error::{DynamicsError, IntegrationFailure};
pub use geodetic::GeodeticOrigin;
pub use gravity::{GravityModel, STANDARD_GRAVITY_MPS2};
pub use mass::MassProperties;
pub use model::{
    Dynamics, DynamicsSystem, IntervalStart, MAX_WIND_JUMPS_PER_CALL, WIND_JUMP_LOCATE_ITERATIONS,
    WIND_JUMP_LOCATE_TOLERANCE, WorkIntegrals, propagate, propagate_across_wind_jumps,
    propagate_across_wind_jumps_from, propagate_with_work,
};
pub use observe::{AirData, EnergyState, EulerAngles, FlightSnapshot, PowerBudget};
pub use ode::{
    DEFAULT_DT_MIN_S, FnSystem, Integrator, IntegratorSpec, IntegratorStats,
    MAX_ADAPTIVE_STEPS_PER_ADVANCE, MIN_RTOL, OdeSystem, OdeVector,
};
pub use point_mass::{
    InverseModeAngles, POINT_MASS_MIN_AIRSPEED_MPS, POINT_MASS_MIN_COS_GAMMA, POINT_MASS_STATE_LEN,
    PointMassControls, PointMassModel, PointMassState, QuadraticPolar, ScheduledPointMass,
    ScheduledRates, ScheduledSolution,
};
pub use propulsion::{AnyPropulsion, NoPropulsion, PowerOverAirspeed, Propulsion};
pub use rigid_body::{
    Airframe, MIN_AERO_AIRSPEED_MPS, RIGID_BODY_STATE_LEN, RigidBodyLoads, RigidBodyState,
    SixDofModel, SurfaceControls, propulsion_from_data,
};
pub use trim::{Trim, TrimRequest, trim_straight};
