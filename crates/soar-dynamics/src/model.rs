//! The [`Dynamics`] trait shared by the 6-DoF and point-mass models, and helpers that drive any
//! model with an [`Integrator`].

use nalgebra::{SVector, Vector3};
use soar_atmosphere::{Atmosphere, WindField};

use crate::environment::Environment;
use crate::error::IntegrationFailure;
use crate::observe::{EnergyState, FlightSnapshot, PowerBudget};
use crate::ode::{Integrator, IntegratorStats, OdeSystem, OdeVector};

/// A model with an explicit equation of motion: (time, state, controls, environment) → state
/// derivative. All inputs are passed in; a model holds only its parameters, so runs are
/// reproducible and order-independent. Evaluation never allocates and never fails.
pub trait Dynamics {
    /// The typed state.
    type State: Copy + std::fmt::Debug;
    /// The flat vector the integrators step (same layout as [`Dynamics::derivative`]'s result).
    type Vector: OdeVector;
    /// Control inputs, held constant over an integration interval.
    type Controls;

    /// Packs a state into a vector.
    fn to_vector(&self, state: &Self::State) -> Self::Vector;

    /// Unpacks a vector into a state, projecting onto the state manifold (a quaternion is
    /// renormalised).
    fn state_from_vector(&self, vector: &Self::Vector) -> Self::State;

    /// The state derivative, laid out as [`Dynamics::Vector`].
    fn derivative<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &Self::State,
        controls: &Self::Controls,
        env: &Environment<'_, A, W>,
    ) -> Self::Vector;

    /// The power budget of the air-relative energy at this instant.
    fn power_budget<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &Self::State,
        controls: &Self::Controls,
        env: &Environment<'_, A, W>,
    ) -> PowerBudget;

    /// Energies of a state.
    fn energy<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &Self::State,
        env: &Environment<'_, A, W>,
    ) -> EnergyState;

    /// The full observation of a state, for controllers and logs.
    fn snapshot<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        time_s: f64,
        state: &Self::State,
        controls: &Self::Controls,
        env: &Environment<'_, A, W>,
    ) -> FlightSnapshot;

    /// The snapshot of the instant of `observed` — a snapshot of this model at `time_s` and
    /// `state` under any controls — under new `controls`: what a closed loop records once its
    /// controller has set them. The result equals `snapshot(time_s, state, controls, env)` bit
    /// for bit. The default evaluates that afresh; a model whose air data and attitude do not
    /// depend on the controls overrides it to evaluate only what the controls change (the 6-DoF
    /// model: its atmosphere, wind, α, β and Euler angles are the state's).
    fn snapshot_with_controls<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        observed: &FlightSnapshot,
        time_s: f64,
        state: &Self::State,
        controls: &Self::Controls,
        env: &Environment<'_, A, W>,
    ) -> FlightSnapshot {
        let _ = observed;
        self.snapshot(time_s, state, controls, env)
    }

    /// [`Dynamics::snapshot_with_controls`] and [`Dynamics::derivative`] of the same instant
    /// under the same `controls`: what a closed loop needs at each controller instant, the
    /// snapshot to record and the derivative as the next interval's first integrator stage
    /// ([`IntervalStart::derivative`]). The default evaluates the two apart; the 6-DoF model
    /// takes the derivative from the loads its snapshot has just computed.
    ///
    /// The derivative is the one at `state` as given. An integrator's own first stage reads the
    /// state back from its vector ([`Dynamics::state_from_vector`]): the same state for a model
    /// whose vector holds it as it is, and for the 6-DoF model the same to the rounding of
    /// renormalising a unit quaternion again.
    fn snapshot_and_derivative_with_controls<A: Atmosphere + ?Sized, W: WindField + ?Sized>(
        &self,
        observed: &FlightSnapshot,
        time_s: f64,
        state: &Self::State,
        controls: &Self::Controls,
        env: &Environment<'_, A, W>,
    ) -> (FlightSnapshot, Self::Vector) {
        (
            self.snapshot_with_controls(observed, time_s, state, controls, env),
            self.derivative(time_s, state, controls, env),
        )
    }

    /// The position of a state, NED, m, with which [`propagate_across_wind_jumps`] finds where a
    /// flight crosses a discontinuity of the wind. The default, `None`, leaves a model's
    /// crossings to its integrator (no location, no jump map); every model of this crate gives
    /// its position.
    fn position_ned_m(&self, state: &Self::State) -> Option<Vector3<f64>> {
        let _ = state;
        None
    }

    /// The state just past a surface across which the wind jumps by `jump_ned_mps` (the wind
    /// past the surface minus the wind before it). No finite force changes the Earth-relative
    /// velocity in no time, so it is continuous and the air-relative velocity changes by
    /// `−jump_ned_mps` (docs/equations.md §4.4).
    ///
    /// The default returns the state unchanged, which is exact for a model whose state holds the
    /// Earth-relative velocity (the 6-DoF model); a model with an air-relative state (the point
    /// mass) overrides it.
    fn across_wind_jump(&self, state: &Self::State, jump_ned_mps: &Vector3<f64>) -> Self::State {
        let _ = jump_ned_mps;
        *state
    }
}

/// A model with fixed controls in a fixed environment, as an [`OdeSystem`].
#[derive(Debug)]
pub struct DynamicsSystem<'m, 'e, M: Dynamics, A: Atmosphere + ?Sized, W: WindField + ?Sized> {
    /// The model.
    pub model: &'m M,
    /// Controls held over the interval.
    pub controls: &'m M::Controls,
    /// The environment.
    pub env: Environment<'e, A, W>,
}

impl<M: Dynamics, A: Atmosphere + ?Sized, W: WindField + ?Sized> OdeSystem<M::Vector>
    for DynamicsSystem<'_, '_, M, A, W>
{
    #[inline]
    fn derivative(&mut self, time_s: f64, y: &M::Vector) -> M::Vector {
        let state = self.model.state_from_vector(y);
        self.model
            .derivative(time_s, &state, self.controls, &self.env)
    }

    #[inline]
    fn project(&self, y: &mut M::Vector) {
        *y = self.model.to_vector(&self.model.state_from_vector(y));
    }
}

/// Work done on the air-relative energy over an interval, J: the time integrals of the
/// [`PowerBudget`] terms.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct WorkIntegrals {
    /// ∫ v_air·F_aero dt, J.
    pub drag_work_j: f64,
    /// ∫ v_air·T dt, J.
    pub thrust_work_j: f64,
    /// ∫ −m·v_air·Ẇ dt, J.
    pub wind_gradient_work_j: f64,
    /// ∫ −m·g·W_d dt, J.
    pub wind_vertical_work_j: f64,
}

impl WorkIntegrals {
    /// Sum of all terms, J.
    pub fn total_j(&self) -> f64 {
        self.drag_work_j
            + self.thrust_work_j
            + self.wind_gradient_work_j
            + self.wind_vertical_work_j
    }
}

/// A model augmented with the four power integrals, so that they are integrated with the same
/// stages as the state (the energy identity then holds to integrator tolerance).
struct WorkSystem<'m, 'e, M: Dynamics, A: Atmosphere + ?Sized, W: WindField + ?Sized> {
    inner: DynamicsSystem<'m, 'e, M, A, W>,
}

impl<M: Dynamics, A: Atmosphere + ?Sized, W: WindField + ?Sized>
    OdeSystem<(M::Vector, SVector<f64, 4>)> for WorkSystem<'_, '_, M, A, W>
{
    #[inline]
    fn derivative(
        &mut self,
        time_s: f64,
        y: &(M::Vector, SVector<f64, 4>),
    ) -> (M::Vector, SVector<f64, 4>) {
        let model = self.inner.model;
        let state = model.state_from_vector(&y.0);
        let d = model.derivative(time_s, &state, self.inner.controls, &self.inner.env);
        let p = model.power_budget(time_s, &state, self.inner.controls, &self.inner.env);
        (
            d,
            SVector::<f64, 4>::new(
                p.drag_power_w,
                p.thrust_power_w,
                p.wind_gradient_power_w,
                p.wind_vertical_power_w,
            ),
        )
    }

    fn project(&self, y: &mut (M::Vector, SVector<f64, 4>)) {
        self.inner.project(&mut y.0);
    }
}

/// Advances a model's state from `t0_s` to exactly `t1_s` with fixed controls (a controller
/// period); returns the state at `t1_s` and the integrator's work for this call.
///
/// # Errors
/// [`IntegrationFailure`] with the last good state when the state became non-finite or an
/// adaptive step underflowed.
pub fn propagate<M: Dynamics, A: Atmosphere + ?Sized, W: WindField + ?Sized>(
    model: &M,
    integrator: &mut Integrator,
    t0_s: f64,
    state: &M::State,
    controls: &M::Controls,
    env: &Environment<'_, A, W>,
    t1_s: f64,
) -> Result<(M::State, IntegratorStats), IntegrationFailure<M::State>> {
    let start = IntervalStart {
        time_s: t0_s,
        state,
        derivative: None,
    };
    propagate_from(model, integrator, start, controls, env, t1_s)
}

/// Where an integration interval starts: its time and state, and — when the caller already has
/// it — the state derivative there under the interval's controls ([`Dynamics::derivative`] at
/// `(time_s, state)`), which the integrator then takes as its first stage instead of evaluating
/// it ([`Integrator::advance_from_derivative`]).
#[derive(Debug, Clone, Copy)]
pub struct IntervalStart<'s, S, V> {
    /// Start time, s.
    pub time_s: f64,
    /// The state at `time_s`.
    pub state: &'s S,
    /// The derivative at `(time_s, state)` under the interval's controls, if known.
    pub derivative: Option<V>,
}

/// [`propagate`] from an [`IntervalStart`].
fn propagate_from<M: Dynamics, A: Atmosphere + ?Sized, W: WindField + ?Sized>(
    model: &M,
    integrator: &mut Integrator,
    start: IntervalStart<'_, M::State, M::Vector>,
    controls: &M::Controls,
    env: &Environment<'_, A, W>,
    t1_s: f64,
) -> Result<(M::State, IntegratorStats), IntegrationFailure<M::State>> {
    let mut system = DynamicsSystem {
        model,
        controls,
        env: *env,
    };
    let y0 = model.to_vector(start.state);
    match start.derivative {
        Some(k1) => integrator.advance_from_derivative(&mut system, start.time_s, y0, k1, t1_s),
        None => integrator.advance(&mut system, start.time_s, y0, t1_s),
    }
    .map(|(y, stats)| (model.state_from_vector(&y), stats))
    .map_err(|f| f.map_state(|y| model.state_from_vector(&y)))
}

/// As [`propagate`], also integrating the power budget as four extra states with the same
/// stages, so that `ΔE_air = Σ work` holds to integrator tolerance; returns the state at `t1_s`,
/// the work done over the interval and the integrator's work.
///
/// # Errors
/// As [`propagate`].
pub fn propagate_with_work<M: Dynamics, A: Atmosphere + ?Sized, W: WindField + ?Sized>(
    model: &M,
    integrator: &mut Integrator,
    t0_s: f64,
    state: &M::State,
    controls: &M::Controls,
    env: &Environment<'_, A, W>,
    t1_s: f64,
) -> Result<(M::State, WorkIntegrals, IntegratorStats), IntegrationFailure<M::State>> {
    let mut system = WorkSystem {
        inner: DynamicsSystem {
            model,
            controls,
            env: *env,
        },
    };
    integrator
        .advance(
            &mut system,
            t0_s,
            (model.to_vector(state), SVector::<f64, 4>::zeros()),
            t1_s,
        )
        .map(|((y, w), stats)| {
            (
                model.state_from_vector(&y),
                WorkIntegrals {
                    drag_work_j: w[0],
                    thrust_work_j: w[1],
                    wind_gradient_work_j: w[2],
                    wind_vertical_work_j: w[3],
                },
                stats,
            )
        })
        .map_err(|f| f.map_state(|(y, _)| model.state_from_vector(&y)))
}

/// Largest number of wind discontinuities [`propagate_across_wind_jumps`] applies in one call:
/// assumed, because a controller period (≤ 1 s in every scenario) crosses one or two surfaces;
/// after 16 the rest of the interval is left to the integrator alone.
pub const MAX_WIND_JUMPS_PER_CALL: usize = 16;

/// Width, relative to the call's interval, to which [`propagate_across_wind_jumps`] brackets a
/// crossing time: assumed, because the jump is then applied within `1e-6·(t1 − t0)` of the
/// crossing, which changes the jump's energy by `m·|ΔW|·|v̇|·1e-6·(t1 − t0)` — for a 10-kg bird,
/// a 5-m/s step, 10 m/s² and a 0.02-s period, 1e-5 J against a jump of the order of 1 kJ.
pub const WIND_JUMP_LOCATE_TOLERANCE: f64 = 1e-6;

/// Largest number of regula-falsi iterations per crossing: assumed, because each iteration
/// shrinks the bracket by about the path's curvature over it (`ḧ·Δt/ḣ`, 0.03 for a 0.01-s step),
/// so 8 reach the tolerance above from any controller period of the scenarios; if they do not,
/// the jump is applied at the end of the bracket, at most the bracket's width late.
pub const WIND_JUMP_LOCATE_ITERATIONS: usize = 8;

/// Overshoot, relative to the bracket, added to each estimate of the crossing time: assumed,
/// because a chord estimate landing just short of the surface would leave the upper end of the
/// bracket where it is; aiming 1e-3 of the bracket past the estimate makes the next iterate fall
/// past the surface and shrinks the bracket from both sides.
const WIND_JUMP_OVERSHOOT: f64 = 1e-3;

fn add_stats(total: &mut IntegratorStats, more: &IntegratorStats) {
    total.accepted_steps += more.accepted_steps;
    total.rejected_steps += more.rejected_steps;
    total.evaluations += more.evaluations;
}

/// As [`propagate`], applying the jump map of [`Dynamics::across_wind_jump`] wherever the flight
/// crosses a discontinuity of the wind ([`WindField::first_discontinuity`]).
///
/// The interval is integrated as usual; if the wind reports a surface between the positions at
/// its two ends, the crossing time is bracketed by regula falsi on the chord fraction the field
/// reports (each iterate is integrated from the bracket's lower end, with a small overshoot so
/// that the bracket closes from both sides), to [`WIND_JUMP_LOCATE_TOLERANCE`] of the interval.
/// At the upper end of the bracket — the first state found past the surface — the jump is
/// applied, and the rest of the interval is integrated from there (again watching for
/// surfaces, up to [`MAX_WIND_JUMPS_PER_CALL`]). Every integration ends on a state, so no
/// integrator step straddles a jump that has been applied.
///
/// Accuracy: the jump is applied at most the bracket's width after the true crossing, so its
/// energy is off by about `m·|ΔW|·|v̇|·width`; the one integrator step that straddles the surface
/// before the jump (within the bracket) carries the usual local error of a discontinuous
/// right-hand side over that width only. A path that crosses a surface and returns within one
/// call is not seen (the chord's ends are on the same side): keep controller periods short
/// against the time a flight spends on the far side of a step.
///
/// For a model that gives no position ([`Dynamics::position_ned_m`]) this is [`propagate`].
/// The returned statistics count every integration, including the bracketing ones.
///
/// # Errors
/// As [`propagate`].
pub fn propagate_across_wind_jumps<M: Dynamics, A: Atmosphere + ?Sized, W: WindField + ?Sized>(
    model: &M,
    integrator: &mut Integrator,
    t0_s: f64,
    state: &M::State,
    controls: &M::Controls,
    env: &Environment<'_, A, W>,
    t1_s: f64,
) -> Result<(M::State, IntegratorStats), IntegrationFailure<M::State>> {
    let start = IntervalStart {
        time_s: t0_s,
        state,
        derivative: None,
    };
    propagate_across_wind_jumps_from(model, integrator, start, controls, env, t1_s)
}

/// [`propagate_across_wind_jumps`] from an [`IntervalStart`]: a derivative given there is the
/// first integration's first stage (the integrations after a jump start from states of their
/// own).
///
/// # Errors
/// As [`propagate`].
pub fn propagate_across_wind_jumps_from<
    M: Dynamics,
    A: Atmosphere + ?Sized,
    W: WindField + ?Sized,
>(
    model: &M,
    integrator: &mut Integrator,
    interval_start: IntervalStart<'_, M::State, M::Vector>,
    controls: &M::Controls,
    env: &Environment<'_, A, W>,
    t1_s: f64,
) -> Result<(M::State, IntegratorStats), IntegrationFailure<M::State>> {
    let t0_s = interval_start.time_s;
    let mut start_derivative = interval_start.derivative;
    let mut total = IntegratorStats::default();
    let mut t_start = t0_s;
    let mut start = *interval_start.state;
    let tolerance_s = WIND_JUMP_LOCATE_TOLERANCE * (t1_s - t0_s).abs();
    for _ in 0..MAX_WIND_JUMPS_PER_CALL {
        let from = IntervalStart {
            time_s: t_start,
            state: &start,
            derivative: start_derivative.take(),
        };
        let (end, stats) = propagate_from(model, integrator, from, controls, env, t1_s)?;
        add_stats(&mut total, &stats);
        let crossing = |a: &M::State, b: &M::State, t: f64| {
            let (pa, pb) = (model.position_ned_m(a)?, model.position_ned_m(b)?);
            env.wind.first_discontinuity(&pa, &pb, t)
        };
        let Some(first) = crossing(&start, &end, t_start) else {
            return Ok((end, total));
        };
        // Bracket [lo, hi]: `lo` before every surface, `hi` past the first one.
        let (mut lo_s, mut lo) = (t_start, start);
        let (mut hi_s, mut hi) = (t1_s, end);
        let mut fraction = first.fraction;
        for _ in 0..WIND_JUMP_LOCATE_ITERATIONS {
            if hi_s - lo_s <= tolerance_s {
                break;
            }
            let width = hi_s - lo_s;
            let guess_s = lo_s + ((fraction + WIND_JUMP_OVERSHOOT) * width).min(width);
            if !(guess_s > lo_s && guess_s < hi_s) {
                break;
            }
            let (mid, stats) = propagate(model, integrator, lo_s, &lo, controls, env, guess_s)?;
            add_stats(&mut total, &stats);
            if let Some(d) = crossing(&lo, &mid, lo_s) {
                (hi_s, hi) = (guess_s, mid);
                fraction = d.fraction;
            } else {
                (lo_s, lo) = (guess_s, mid);
                match crossing(&lo, &hi, lo_s) {
                    Some(d) => fraction = d.fraction,
                    None => break,
                }
            }
        }
        let jump = crossing(&lo, &hi, lo_s).map_or(first.jump_ned_mps, |d| d.jump_ned_mps);
        start = model.across_wind_jump(&hi, &jump);
        t_start = hi_s;
        if t_start >= t1_s {
            return Ok((start, total));
        }
    }
    let (end, stats) = propagate(model, integrator, t_start, &start, controls, env, t1_s)?;
    add_stats(&mut total, &stats);
    Ok((end, total))
}
