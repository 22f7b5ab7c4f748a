//! The runner's part of a run: stop conditions, trajectory samples and the live observer, hooked
//! into soar-guidance's closed loop (controller at its own period with a zero-order hold,
//! integrator between controller instants).

use std::ops::ControlFlow;
use std::time::Instant;

use soar_atmosphere::{Atmosphere, WindField};
use soar_dynamics::{Dynamics, Environment, FlightSnapshot, Integrator, IntegratorSpec};
use soar_guidance::closed_loop::{ClosedLoop, LoopEnd, LoopSample, LoopSpan};
use soar_guidance::{Controller, ControllerStatus};

use crate::observer::{LiveFrame, ObserverAction, RunObserver};
use crate::output::TrajectorySample;
use crate::schema::{LiftLimitAction, StopConditions};
use crate::summary::{EndReason, LiftLimitExceedance};

/// What a run needs besides the model and controller.
#[derive(Debug, Clone)]
pub(crate) struct FlightLimits {
    pub duration_s: f64,
    pub sample_interval_s: f64,
    pub stop: StopConditions,
    /// Stall angle of attack of the airframe, rad (None: not checked).
    pub stall_alpha_rad: Option<f64>,
    /// Mass (kg), wing area (m²) and CLmax for the 1-g stall speed; None: not checked.
    pub stall_speed: Option<StallSpeed>,
    /// Half the wingspan, m, for the wingtip ground check (0: the CG only).
    pub half_span_m: f64,
    /// The inverse mode's lift range, checked against the lift coefficient the schedule needs
    /// (None: the forward modes, whose CL never leaves the polar).
    pub lift_range: Option<LiftRange>,
}

/// The polar's lift range `cl_min..=cl_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LiftRange {
    pub cl_min: f64,
    pub cl_max: f64,
}

impl LiftRange {
    /// The limit `lift_coefficient` passes, if any (a non-finite CL counts as beyond `cl_max`).
    fn exceeded(&self, lift_coefficient: f64) -> Option<f64> {
        if lift_coefficient < self.cl_min {
            Some(self.cl_min)
        } else if lift_coefficient <= self.cl_max {
            None
        } else {
            Some(self.cl_max)
        }
    }
}

/// The data of the 1-g stall speed V_s = √(2·m·g / (ρ·S·CLmax)) (soar-guidance's
/// `stall_speed_mps`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct StallSpeed {
    pub mass_kg: f64,
    pub area_m2: f64,
    pub cl_max: f64,
}

impl StallSpeed {
    /// The stall speed at `density_kg_m3`. The airframe file guarantees a positive mass, area
    /// and CLmax; in air without density (none of soar's atmospheres has any) the speed test is
    /// off and the angle-of-attack test alone decides.
    pub(crate) fn at_density(&self, density_kg_m3: f64) -> f64 {
        soar_guidance::stall_speed_mps(self.mass_kg, self.area_m2, self.cl_max, density_kg_m3)
            .unwrap_or(0.0)
    }
}

pub(crate) use crate::observer::LoggedControls;

/// Everything the loop produced.
#[derive(Debug)]
pub(crate) struct Flown {
    pub samples: Vec<TrajectorySample>,
    pub cycle_counter: Vec<u64>,
    pub end_reason: EndReason,
    pub sim_time_s: f64,
    pub steps: u64,
    pub wall_time_s: f64,
    pub max_load_factor: f64,
    pub lift_coefficient_max: f64,
    pub altitude_min_m: f64,
    pub lift_limit_exceeded: Option<LiftLimitExceedance>,
    pub kinetic_energy_air_max_j: f64,
    pub kinetic_energy_inertial_max_j: f64,
    pub final_snapshot: FlightSnapshot,
    pub initial_snapshot: FlightSnapshot,
}

/// The controller period actually used: a whole number (≥ 1) of fixed steps, or the controller's
/// own period for an adaptive integrator (whose steps land on the controller instants).
pub(crate) fn effective_period_s(controller_period_s: f64, integrator: &IntegratorSpec) -> f64 {
    match *integrator {
        IntegratorSpec::Rk4 { dt_s } | IntegratorSpec::Euler { dt_s } => {
            (controller_period_s / dt_s).round().max(1.0) * dt_s
        }
        _ => controller_period_s,
    }
}

/// Most trajectory samples reserved before a run (assumed: 65 536 samples, about 20 MB, hold the
/// thesis' scenarios twenty times over; a longer run's vector grows).
const PREALLOCATED_SAMPLES: u64 = 1 << 16;

/// A model ready to fly: the equations, their environment and the integrator.
pub(crate) struct Flight<'a, 'e, M, A: Atmosphere + ?Sized, W: WindField + ?Sized> {
    pub model: &'a M,
    pub env: &'a Environment<'e, A, W>,
    pub integrator: Integrator,
    pub limits: &'a FlightLimits,
    pub mass_kg: f64,
}

impl<M, A, W> Flight<'_, '_, M, A, W>
where
    M: Dynamics,
    M::Controls: Copy,
    A: Atmosphere + ?Sized,
    W: WindField + ?Sized,
{
    /// Flies `controller` from `start` (state and initial controls) for the scenario's duration
    /// through soar-guidance's [`ClosedLoop`], the workspace's one run loop. This runner adds what
    /// a scenario asks of a run at each controller instant: the stop conditions, the trajectory
    /// samples and the live observer.
    ///
    /// `to_controls` turns the controller's command, given the snapshot it was computed from,
    /// into the model's controls and what the trajectory records of them (the throttle schedule
    /// is applied there); `observer` sees every controller instant and may end the run.
    pub(crate) fn fly<C>(
        mut self,
        controller: &mut C,
        start: (M::State, M::Controls),
        to_controls: impl FnMut(&C::Controls, &FlightSnapshot) -> (M::Controls, LoggedControls),
        observer: &mut dyn RunObserver,
    ) -> Flown
    where
        C: Controller + ?Sized,
    {
        let integrator_spec = *self.integrator.spec();
        let period_s = effective_period_s(controller.period_s(), &integrator_spec);
        let limits = self.limits;
        let sample_every = (limits.sample_interval_s / period_s).round().max(1.0) as u64;
        // Reserved up to a bound, then grown as the run goes: a run that ends early (ground
        // contact) after a long `duration_s` reserves no more than it records.
        let periods = (limits.duration_s / period_s).ceil() as u64;
        let capacity = (periods / sample_every)
            .saturating_add(2)
            .min(PREALLOCATED_SAMPLES) as usize;
        let mut record = Record {
            samples: Vec::with_capacity(capacity),
            cycle_counter: Vec::with_capacity(capacity),
            stalled_since: None,
            max_load_factor: 0.0,
            lift_coefficient_max: f64::NEG_INFINITY,
            altitude_min_m: f64::INFINITY,
            lift_limit_exceeded: None,
            ke_air_max: 0.0,
            ke_inertial_max: 0.0,
            last: None,
        };
        let initial_snapshot = self.model.snapshot(0.0, &start.0, &start.1, self.env);
        let mass_kg = self.mass_kg;
        let started = Instant::now();
        let span = LoopSpan {
            start_s: 0.0,
            end_s: limits.duration_s,
            period_s,
        };
        let outcome = ClosedLoop {
            model: self.model,
            env: self.env,
            integrator: &mut self.integrator,
        }
        .fly(controller, start, span, to_controls, |step| {
            record.instant(step, limits, mass_kg, period_s, observer)
        });
        let end_reason = match outcome.end {
            LoopEnd::Completed => EndReason::Completed {
                time_s: outcome.time_s,
            },
            LoopEnd::Stopped(reason) => reason,
            LoopEnd::Failed(failure) => {
                // The last good state, with the controls and status of the last instant.
                let snapshot = self.model.snapshot(
                    outcome.time_s,
                    &outcome.state,
                    &outcome.controls,
                    self.env,
                );
                if let Some((logged, status)) = record.last.take() {
                    record.push(&snapshot, &logged, &status);
                }
                EndReason::NumericalFailure {
                    time_s: outcome.time_s,
                    message: failure.error.to_string(),
                }
            }
        };
        observer.on_end(outcome.time_s);
        let wall_time_s = started.elapsed().as_secs_f64();
        let final_snapshot =
            self.model
                .snapshot(outcome.time_s, &outcome.state, &outcome.controls, self.env);
        Flown {
            samples: record.samples,
            cycle_counter: record.cycle_counter,
            end_reason,
            sim_time_s: outcome.time_s,
            steps: outcome.steps,
            wall_time_s,
            max_load_factor: record.max_load_factor,
            lift_coefficient_max: record.lift_coefficient_max,
            altitude_min_m: record.altitude_min_m,
            lift_limit_exceeded: record.lift_limit_exceeded,
            kinetic_energy_air_max_j: record.ke_air_max,
            kinetic_energy_inertial_max_j: record.ke_inertial_max,
            final_snapshot,
            initial_snapshot,
        }
    }
}

/// What the runner keeps of a run while it flies.
struct Record {
    samples: Vec<TrajectorySample>,
    cycle_counter: Vec<u64>,
    stalled_since: Option<f64>,
    max_load_factor: f64,
    lift_coefficient_max: f64,
    altitude_min_m: f64,
    lift_limit_exceeded: Option<LiftLimitExceedance>,
    ke_air_max: f64,
    ke_inertial_max: f64,
    /// The controls and status of the last instant (for the sample of a failed run's last good
    /// state).
    last: Option<(LoggedControls, ControllerStatus)>,
}

impl Record {
    fn push(
        &mut self,
        snapshot: &FlightSnapshot,
        logged: &LoggedControls,
        status: &ControllerStatus,
    ) {
        self.samples.push(sample(snapshot, logged, status));
        self.cycle_counter.push(u64::from(status.cycle_count));
    }

    /// One controller instant: extremes, stop conditions, sampling, the live observer. The
    /// snapshot is the instant's state with the controls just set (those held until the next
    /// instant), so the stop conditions and the recorded row see what the row shows.
    fn instant<U>(
        &mut self,
        step: &LoopSample<'_, U, LoggedControls>,
        limits: &FlightLimits,
        mass_kg: f64,
        period_s: f64,
        observer: &mut dyn RunObserver,
    ) -> ControlFlow<EndReason> {
        let snapshot = step.snapshot;
        self.max_load_factor = self.max_load_factor.max(snapshot.load_factor.abs());
        self.lift_coefficient_max = self.lift_coefficient_max.max(snapshot.lift_coefficient);
        self.altitude_min_m = self.altitude_min_m.min(snapshot.height_m);
        self.ke_air_max = self
            .ke_air_max
            .max(0.5 * mass_kg * snapshot.air.airspeed_mps.powi(2));
        self.ke_inertial_max = self
            .ke_inertial_max
            .max(0.5 * mass_kg * snapshot.velocity_ned_mps.norm_squared());
        self.last = Some((*step.log, step.status));
        let stop = check_stop(snapshot, limits, &mut self.stalled_since)
            .or_else(|| self.check_lift(snapshot, limits));
        let sample_every = (limits.sample_interval_s / period_s).round().max(1.0) as u64;
        if step.index.is_multiple_of(sample_every) || stop.is_some() || step.is_last {
            self.push(snapshot, step.log, &step.status);
        }
        if let Some(reason) = stop {
            return ControlFlow::Break(reason);
        }
        if step.is_last {
            return ControlFlow::Continue(());
        }
        let frame = LiveFrame {
            snapshot,
            controls: step.log,
            status: &step.status,
            period_s,
        };
        match observer.on_frame(&frame) {
            ObserverAction::Stop(reason) => ControlFlow::Break(EndReason::Interrupted {
                time_s: snapshot.time_s,
                reason,
            }),
            ObserverAction::Continue => ControlFlow::Continue(()),
        }
    }
}

impl Record {
    /// The inverse mode's lift limit: ends the run (`stop.lift_limit: End`) or records the first
    /// excess (`Flag`).
    fn check_lift(
        &mut self,
        snapshot: &FlightSnapshot,
        limits: &FlightLimits,
    ) -> Option<EndReason> {
        let range = limits.lift_range?;
        let lift_coefficient = snapshot.lift_coefficient;
        let limit = range.exceeded(lift_coefficient)?;
        let time_s = snapshot.time_s;
        match limits.stop.lift_limit {
            LiftLimitAction::End => Some(EndReason::LiftLimit {
                time_s,
                lift_coefficient,
                limit,
            }),
            LiftLimitAction::Flag => {
                self.lift_limit_exceeded.get_or_insert(LiftLimitExceedance {
                    time_s,
                    lift_coefficient,
                    limit,
                });
                None
            }
        }
    }
}

fn check_stop(
    snapshot: &FlightSnapshot,
    limits: &FlightLimits,
    stalled_since: &mut Option<f64>,
) -> Option<EndReason> {
    let time_s = snapshot.time_s;
    let stop = &limits.stop;
    if snapshot.height_m <= stop.ground_height_m {
        return Some(EndReason::GroundContact { time_s });
    }
    // The lower wingtip sits at body y = ±b/2; its height below the CG is (b/2)·|sin φ·cos θ|
    // (row 3 of the body-to-NED rotation, 3-2-1 Euler angles).
    if stop.wingtip_contact {
        let euler = &snapshot.euler;
        let drop_m = limits.half_span_m * (euler.roll_rad.sin() * euler.pitch_rad.cos()).abs();
        if snapshot.height_m - drop_m <= stop.ground_height_m {
            return Some(EndReason::GroundContact { time_s });
        }
    }
    let airspeed_mps = snapshot.air.airspeed_mps;
    if airspeed_mps > stop.max_airspeed_mps {
        return Some(EndReason::Diverged {
            time_s,
            airspeed_mps,
        });
    }
    if let Some(limit) = stop.max_load_factor {
        let load_factor = snapshot.load_factor.abs();
        if load_factor > limit {
            return Some(EndReason::LoadFactor {
                time_s,
                load_factor,
            });
        }
    }
    if let Some(allowed_s) = stop.stall_duration_s {
        let alpha_stalled = limits
            .stall_alpha_rad
            .is_some_and(|stall| snapshot.air.alpha_rad > stall);
        let speed_stalled = limits.stall_speed.is_some_and(|stall| {
            airspeed_mps < stop.stall_speed_factor * stall.at_density(snapshot.air.density_kg_m3)
        });
        if alpha_stalled || speed_stalled {
            let since = *stalled_since.get_or_insert(time_s);
            if time_s - since > allowed_s {
                return Some(EndReason::Stall {
                    time_s,
                    stalled_for_s: time_s - since,
                });
            }
        } else {
            *stalled_since = None;
        }
    }
    None
}

fn sample(
    snapshot: &FlightSnapshot,
    controls: &LoggedControls,
    status: &ControllerStatus,
) -> TrajectorySample {
    let v = snapshot.velocity_ned_mps;
    let w = snapshot.air.wind.velocity_ned_mps;
    let rates = snapshot.rates_body_radps;
    TrajectorySample {
        t_s: snapshot.time_s,
        north_m: snapshot.position_ned_m.x,
        east_m: snapshot.position_ned_m.y,
        altitude_m: snapshot.height_m,
        vn_mps: v.x,
        ve_mps: v.y,
        vd_mps: v.z,
        airspeed_mps: snapshot.air.airspeed_mps,
        groundspeed_mps: snapshot.ground_speed_mps,
        alpha_deg: snapshot.air.alpha_rad.to_degrees(),
        beta_deg: snapshot.air.beta_rad.to_degrees(),
        roll_deg: snapshot.euler.roll_rad.to_degrees(),
        pitch_deg: snapshot.euler.pitch_rad.to_degrees(),
        heading_deg: snapshot.euler.yaw_rad.to_degrees().rem_euclid(360.0),
        p_dps: rates.x.to_degrees(),
        q_dps: rates.y.to_degrees(),
        r_dps: rates.z.to_degrees(),
        wind_n_mps: w.x,
        wind_e_mps: w.y,
        wind_d_mps: w.z,
        energy_air_j: snapshot.energy.air_relative_j,
        energy_inertial_j: snapshot.energy.inertial_j,
        load_factor: snapshot.load_factor,
        lift_coefficient: snapshot.lift_coefficient,
        bank_deg: wind_axis_bank_rad(snapshot).to_degrees(),
        elevator_deg: controls.elevator_rad.to_degrees(),
        aileron_deg: controls.aileron_rad.to_degrees(),
        rudder_deg: controls.rudder_rad.to_degrees(),
        throttle: controls.throttle,
        phase: status.phase.to_owned(),
    }
}

/// The bank angle μ of the wind axes: the rotation of the lift direction about the air-relative
/// velocity away from the vertical plane through it, positive right wing down. With the wind axes
/// x_w along the air-relative velocity and z_w = (−sin α, 0, cos α) in body axes (the lift acts
/// along −z_w), y_w = z_w × x_w, and the down components in NED are
/// `y_w,D = sin μ·cos γ`, `z_w,D = cos μ·cos γ` (the third row of the wind-to-NED rotation
/// R_z(χ)·R_y(γ)·R_x(μ)), so μ = atan2(y_w,D, z_w,D). For the point mass (α = β = 0, φ = μ,
/// θ = γ) this is its bank.
fn wind_axis_bank_rad(snapshot: &FlightSnapshot) -> f64 {
    let e = &snapshot.euler;
    let body_to_ned = nalgebra::Rotation3::from_euler_angles(e.roll_rad, e.pitch_rad, e.yaw_rad);
    let (sa, ca) = snapshot.air.alpha_rad.sin_cos();
    let (sb, cb) = snapshot.air.beta_rad.sin_cos();
    let x_w = nalgebra::Vector3::new(ca * cb, sb, sa * cb);
    let z_w = nalgebra::Vector3::new(-sa, 0.0, ca);
    let y_w = z_w.cross(&x_w);
    let y_down = (body_to_ned * y_w).z;
    let z_down = (body_to_ned * z_w).z;
    y_down.atan2(z_down)
}
