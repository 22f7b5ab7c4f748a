//! The run loop: a [`Controller`] flying a [`Dynamics`] model with a zero-order hold. It is the
//! only loop of the workspace: soar-scenario's runner flies every scenario through it (adding
//! stop conditions, sampling and live observers in its `observe` hook), and tests, examples and
//! benches of this crate use it directly.
//!
//! At each controller instant `t_k = t_0 + k·T` (`T` = [`LoopSpan::period_s`], no accumulated
//! rounding; the last instant is the end of the span):
//!
//! 1. the model's [`Dynamics::snapshot`] at the current state, evaluated with the controls held
//!    over the previous period (the start's controls at `t_0`), becomes an [`Observation`];
//! 2. the controller's [`Controller::update`] (with the step `T`) returns a command, which
//!    `convert` turns into the model's controls and anything the caller wants to log beside them;
//! 3. `observe` sees the snapshot of the same state evaluated with the **new** controls (so that
//!    every quantity it is shown — load factor, lift coefficient, bank in the inverse mode, the
//!    controls themselves — describes one instant and the interval `[t_k, t_{k+1})` that follows
//!    it), the observed snapshot of step 1, the controller status, the command and that log, and
//!    may stop the run ([`ControlFlow::Break`] with a reason);
//! 4. unless this was the last instant, [`propagate_across_wind_jumps_from`] integrates to
//!    `t_{k+1}` with the controls held, applying the model's jump map where the path crosses a
//!    wind discontinuity (docs/equations.md §4.4). Its first stage is the derivative that step 3's
//!    snapshot was evaluated with ([`Dynamics::snapshot_and_derivative_with_controls`]), so the
//!    instant's state is evaluated once under the new controls. An integration failure ends the
//!    loop with the last good state.
//!
//! The step handed to the controller is always `T`, also before a shortened last interval: the
//! controller runs at its own fixed rate, as a sampled flight computer does.

use std::ops::ControlFlow;

use soar_atmosphere::{Atmosphere, WindField};
use soar_dynamics::{
    Dynamics, Environment, FlightSnapshot, IntegrationFailure, Integrator, IntervalStart,
    propagate_across_wind_jumps_from,
};

use crate::{Controller, ControllerStatus, Observation};

/// What `observe` is shown at each controller instant.
#[derive(Debug, Clone, Copy)]
pub struct LoopSample<'a, U, L> {
    /// The model's snapshot at this instant, evaluated with the new controls (those held over
    /// the interval that starts here): state, control-dependent quantities and the log agree.
    pub snapshot: &'a FlightSnapshot,
    /// The snapshot the controller observed: the same state, evaluated with the controls held
    /// over the previous period (the start's controls at `t_0`).
    pub observed: &'a FlightSnapshot,
    /// The controller's status after this update.
    pub status: ControllerStatus,
    /// The controller's new command.
    pub command: &'a U,
    /// What `convert` logged beside the model's controls.
    pub log: &'a L,
    /// The instant's index k (t = t₀ + k·T).
    pub index: u64,
    /// Whether this is the end of the span: no propagation follows.
    pub is_last: bool,
}

/// The time span of a loop and its controller period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopSpan {
    /// Start time, s.
    pub start_s: f64,
    /// End time, s; an instant within 1e-9 of the span's length (at least 1 s) of it is the end.
    pub end_s: f64,
    /// Controller period T, s (a fixed-step integrator should use a step that divides it).
    pub period_s: f64,
}

/// How a loop ended.
#[derive(Debug)]
pub enum LoopEnd<B, S: std::fmt::Debug> {
    /// The span was flown to its end.
    Completed,
    /// `observe` stopped it with this reason.
    Stopped(B),
    /// The integrator failed; the outcome holds its last good state.
    Failed(IntegrationFailure<S>),
}

/// Where a loop ended and how.
#[derive(Debug)]
pub struct LoopOutcome<S: std::fmt::Debug, C, B> {
    /// The final state (the last good one after a failure).
    pub state: S,
    /// The controls held at the end.
    pub controls: C,
    /// The final time, s.
    pub time_s: f64,
    /// Integrator steps accepted.
    pub steps: u64,
    /// Why it ended.
    pub end: LoopEnd<B, S>,
}

/// A model in its environment with an integrator: what the loop advances.
#[derive(Debug)]
pub struct ClosedLoop<'a, 'e, M, A: Atmosphere + ?Sized, W: WindField + ?Sized> {
    /// The equations of motion.
    pub model: &'a M,
    /// Atmosphere, wind and gravity.
    pub env: &'a Environment<'e, A, W>,
    /// The integrator (its state, e.g. an adaptive step, carries over between intervals).
    pub integrator: &'a mut Integrator,
}

impl<M, A, W> ClosedLoop<'_, '_, M, A, W>
where
    M: Dynamics,
    M::Controls: Copy,
    A: Atmosphere + ?Sized,
    W: WindField + ?Sized,
{
    /// Flies `controller` from `start` (state, and the controls the first snapshot is evaluated
    /// with) over `span` (module docs: the sequence at each instant).
    pub fn fly<C, L, B>(
        &mut self,
        controller: &mut C,
        start: (M::State, M::Controls),
        span: LoopSpan,
        mut convert: impl FnMut(&C::Controls, &FlightSnapshot) -> (M::Controls, L),
        mut observe: impl FnMut(&LoopSample<'_, C::Controls, L>) -> ControlFlow<B>,
    ) -> LoopOutcome<M::State, M::Controls, B>
    where
        C: Controller + ?Sized,
    {
        let (mut state, mut controls) = start;
        let period_s = span.period_s;
        let end_tolerance_s = 1e-9 * (span.end_s - span.start_s).max(1.0);
        let mut time_s = span.start_s;
        let mut steps: u64 = 0;
        let mut k: u64 = 0;
        let end = loop {
            let observed = self.model.snapshot(time_s, &state, &controls, self.env);
            let command = controller.update(&Observation::from_snapshot(&observed), period_s);
            let (new_controls, log) = convert(&command, &observed);
            controls = new_controls;
            let (snapshot, start_derivative) = self.model.snapshot_and_derivative_with_controls(
                &observed, time_s, &state, &controls, self.env,
            );
            let is_last = time_s >= span.end_s - end_tolerance_s;
            let sample = LoopSample {
                snapshot: &snapshot,
                observed: &observed,
                status: controller.status(),
                command: &command,
                log: &log,
                index: k,
                is_last,
            };
            if let ControlFlow::Break(reason) = observe(&sample) {
                break LoopEnd::Stopped(reason);
            }
            if is_last {
                break LoopEnd::Completed;
            }
            let next_s = (span.start_s + period_s * (k + 1) as f64).min(span.end_s);
            let start = IntervalStart {
                time_s,
                state: &state,
                derivative: Some(start_derivative),
            };
            match propagate_across_wind_jumps_from(
                self.model,
                self.integrator,
                start,
                &controls,
                self.env,
                next_s,
            ) {
                Ok((next, stats)) => {
                    state = next;
                    steps += stats.accepted_steps;
                }
                Err(failure) => {
                    state = failure.last_good_state;
                    time_s = failure.last_good_time_s;
                    break LoopEnd::Failed(failure);
                }
            }
            time_s = next_s;
            k += 1;
        };
        LoopOutcome {
            state,
            controls,
            time_s,
            steps,
            end,
        }
    }
}

impl<S: std::fmt::Debug, C, B> LoopOutcome<S, C, B> {
    /// The final state and time, or the integrator's failure (which holds the last good state);
    /// a stop by `observe` counts as an end like the span's.
    ///
    /// # Errors
    /// The [`IntegrationFailure`] of a loop that ended with [`LoopEnd::Failed`].
    pub fn into_result(self) -> Result<(S, f64), IntegrationFailure<S>> {
        match self.end {
            LoopEnd::Failed(failure) => Err(failure),
            LoopEnd::Completed | LoopEnd::Stopped(_) => Ok((self.state, self.time_s)),
        }
    }
}
