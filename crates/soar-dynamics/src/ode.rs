//! Generic, monomorphised ODE integrators: explicit Euler, classical RK4 and Dormand–Prince
//! 5(4) with step-size control.
//!
//! The integrators work on any [`OdeVector`] (fixed-size `SVector<f64, N>` and pairs of them,
//! which is how a power integral is carried alongside a state) and call an [`OdeSystem`] for
//! derivatives. They never allocate. The public face is [`IntegratorSpec`], a serde enum a
//! scenario file names, turned into a stateful [`Integrator`] by [`Integrator::new`].

use nalgebra::SVector;

use crate::error::{DynamicsError, IntegrationFailure, require_positive};

/// A vector space the integrators can step in: fixed size, `Copy`, no allocation.
pub trait OdeVector: Copy + std::fmt::Debug {
    /// `self += a·x`.
    fn axpy(&mut self, a: f64, x: &Self);
    /// Sum over components of `(e_i / (atol + rtol·max(|y0_i|, |y1_i|)))²`, and the number of
    /// components: the pieces of the RMS error norm (Hairer, Nørsett & Wanner, *Solving ODEs I*,
    /// eq. II.4.11).
    fn scaled_error_sum(&self, y0: &Self, y1: &Self, rtol: f64, atol: f64) -> (f64, usize);
    /// Whether every component is finite.
    fn all_finite(&self) -> bool;
}

impl<const N: usize> OdeVector for SVector<f64, N> {
    #[inline]
    fn axpy(&mut self, a: f64, x: &Self) {
        for i in 0..N {
            self[i] += a * x[i];
        }
    }

    fn scaled_error_sum(&self, y0: &Self, y1: &Self, rtol: f64, atol: f64) -> (f64, usize) {
        let mut sum = 0.0;
        for i in 0..N {
            let scale = atol + rtol * y0[i].abs().max(y1[i].abs());
            let e = self[i] / scale;
            sum += e * e;
        }
        (sum, N)
    }

    fn all_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
}

impl<P: OdeVector, Q: OdeVector> OdeVector for (P, Q) {
    #[inline]
    fn axpy(&mut self, a: f64, x: &Self) {
        self.0.axpy(a, &x.0);
        self.1.axpy(a, &x.1);
    }

    fn scaled_error_sum(&self, y0: &Self, y1: &Self, rtol: f64, atol: f64) -> (f64, usize) {
        let (s0, n0) = self.0.scaled_error_sum(&y0.0, &y1.0, rtol, atol);
        let (s1, n1) = self.1.scaled_error_sum(&y0.1, &y1.1, rtol, atol);
        (s0 + s1, n0 + n1)
    }

    fn all_finite(&self) -> bool {
        self.0.all_finite() && self.1.all_finite()
    }
}

/// A first-order system `ẏ = f(t, y)`.
pub trait OdeSystem<V: OdeVector> {
    /// The derivative at `(t, y)`. Must not fail; non-finite results are caught by the integrator.
    fn derivative(&mut self, time_s: f64, y: &V) -> V;

    /// Projects an accepted step back onto the state manifold (e.g. renormalises a quaternion).
    /// The default does nothing. Must not change [`OdeSystem::derivative`]'s value (a quaternion
    /// that the derivative normalises anyway qualifies): Dormand–Prince reuses the derivative at
    /// the unprojected state as the next step's first stage.
    fn project(&self, _y: &mut V) {}
}

/// A closure as an [`OdeSystem`] with no projection.
#[derive(Debug, Clone, Copy)]
pub struct FnSystem<F>(pub F);

impl<V: OdeVector, F: FnMut(f64, &V) -> V> OdeSystem<V> for FnSystem<F> {
    fn derivative(&mut self, time_s: f64, y: &V) -> V {
        (self.0)(time_s, y)
    }
}

/// Default smallest adaptive step, s: assumed, because a flight simulation whose step must fall
/// below a microsecond has met a discontinuity or a singularity it cannot resolve, and
/// reporting that beats grinding on.
pub const DEFAULT_DT_MIN_S: f64 = 1e-6;

/// Smallest relative tolerance of the adaptive integrator: 100 times the machine epsilon
/// (assumed, the usual floor of adaptive solvers: below it the error estimate is round-off and
/// the step shrinks without end).
pub const MIN_RTOL: f64 = 100.0 * f64::EPSILON;

/// Most steps, accepted and rejected, one [`Integrator::advance`] of the adaptive integrator
/// takes before it reports a stall (assumed: a controller period needs tens; a million take about
/// two seconds of the 6-DoF model and mean the tolerances cannot be met).
pub const MAX_ADAPTIVE_STEPS_PER_ADVANCE: u64 = 1_000_000;

fn default_dt_min_s() -> f64 {
    DEFAULT_DT_MIN_S
}

/// Which integrator, with its parameters; deserialised from a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum IntegratorSpec {
    /// Classical fourth-order Runge–Kutta with a fixed step.
    Rk4 {
        /// Step, s.
        dt_s: f64,
    },
    /// Dormand–Prince 5(4) (Dormand & Prince 1980, *J. Comput. Appl. Math.* 6) with local
    /// extrapolation and the standard step-size controller.
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance (same units as each state component).
        atol: f64,
        /// First trial step, s.
        dt_initial_s: f64,
        /// Largest step, s.
        dt_max_s: f64,
        /// Smallest step before the integration is declared stalled, s. Optional in a file;
        /// default [`DEFAULT_DT_MIN_S`].
        #[serde(default = "default_dt_min_s")]
        dt_min_s: f64,
    },
    /// Explicit Euler, first order: for comparison only.
    Euler {
        /// Step, s.
        dt_s: f64,
    },
}

impl IntegratorSpec {
    /// Checks the parameters: steps and tolerances finite and > 0, `dt_min_s ≤ dt_initial_s ≤
    /// dt_max_s`.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        match *self {
            Self::Rk4 { dt_s } | Self::Euler { dt_s } => require_positive("integrator.dt_s", dt_s),
            Self::DormandPrince {
                rtol,
                atol,
                dt_initial_s,
                dt_max_s,
                dt_min_s,
            } => {
                require_positive("integrator.rtol", rtol)?;
                if rtol < MIN_RTOL {
                    return Err(DynamicsError::invalid(
                        "integrator.rtol",
                        format!(
                            "a relative tolerance >= {MIN_RTOL:e} (100 times the precision of a \
                             double: below it no step meets the tolerance)"
                        ),
                        format!("{rtol:e}"),
                    ));
                }
                require_positive("integrator.atol", atol)?;
                require_positive("integrator.dt_initial_s", dt_initial_s)?;
                require_positive("integrator.dt_max_s", dt_max_s)?;
                require_positive("integrator.dt_min_s", dt_min_s)?;
                if dt_min_s > dt_max_s {
                    return Err(DynamicsError::invalid(
                        "integrator.dt_min_s",
                        format!("a value <= integrator.dt_max_s = {dt_max_s}"),
                        dt_min_s,
                    ));
                }
                if !(dt_min_s..=dt_max_s).contains(&dt_initial_s) {
                    return Err(DynamicsError::invalid(
                        "integrator.dt_initial_s",
                        format!(
                            "a value in integrator.dt_min_s..=integrator.dt_max_s = {dt_min_s}..={dt_max_s}"
                        ),
                        dt_initial_s,
                    ));
                }
                Ok(())
            }
        }
    }
}

/// Counters of an integrator's work: per [`Integrator::advance`] call, or cumulative from
/// [`Integrator::stats`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct IntegratorStats {
    /// Accepted steps.
    pub accepted_steps: u64,
    /// Rejected (adaptive) steps.
    pub rejected_steps: u64,
    /// Derivative evaluations.
    pub evaluations: u64,
}

/// An integrator built from a validated [`IntegratorSpec`]. Stateful only in the adaptive step
/// size it carries from one [`Integrator::advance`] to the next, and in its counters.
#[derive(Debug, Clone, PartialEq)]
pub struct Integrator {
    spec: IntegratorSpec,
    next_dt_s: f64,
    stats: IntegratorStats,
}

/// An explicit Runge–Kutta Butcher tableau (at most 7 stages).
trait ButcherTableau {
    const STAGES: usize;
    /// Strictly lower-triangular coefficients, row i has i entries used.
    const A: [[f64; 6]; 7];
    const B: [f64; 7];
    const C: [f64; 7];
    /// `b − b̂` of an embedded pair (error estimate), zeros for a fixed-step method.
    const E: [f64; 7];
    /// Order of the lower-order solution of the pair (for the step controller).
    const ERROR_ORDER: i32;
}

struct Euler;
impl ButcherTableau for Euler {
    const STAGES: usize = 1;
    const A: [[f64; 6]; 7] = [[0.0; 6]; 7];
    const B: [f64; 7] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    const C: [f64; 7] = [0.0; 7];
    const E: [f64; 7] = [0.0; 7];
    const ERROR_ORDER: i32 = 1;
}

/// Classical RK4 (Kutta 1901).
struct Rk4;
impl ButcherTableau for Rk4 {
    const STAGES: usize = 4;
    const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [0.5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0; 6],
        [0.0; 6],
        [0.0; 6],
    ];
    const B: [f64; 7] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0, 0.0, 0.0, 0.0];
    const C: [f64; 7] = [0.0, 0.5, 0.5, 1.0, 0.0, 0.0, 0.0];
    const E: [f64; 7] = [0.0; 7];
    const ERROR_ORDER: i32 = 4;
}

/// Dormand–Prince 5(4), coefficients from Dormand & Prince (1980), Table 2; `E = b − b̂` from
/// Hairer, Nørsett & Wanner, *Solving ODEs I*, Table II.5.2.
struct DormandPrince54;
impl ButcherTableau for DormandPrince54 {
    const STAGES: usize = 7;
    const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    const B: [f64; 7] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ];
    const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    const ERROR_ORDER: i32 = 4;
}

/// One explicit RK step of size `h`: the new state, (for an embedded pair) the error estimate
/// `h·Σ E_i k_i`, and the first and last stages' derivatives. `first`, when given, is the derivative at
/// `(t, y)` and replaces the first evaluation (first-same-as-last reuse).
#[inline]
fn rk_step<T: ButcherTableau, V: OdeVector, S: OdeSystem<V>>(
    system: &mut S,
    t: f64,
    y: &V,
    h: f64,
    first: Option<V>,
    stats: &mut IntegratorStats,
) -> (V, V, V, V) {
    let mut k = [*y; 7];
    for i in 0..T::STAGES {
        if i == 0
            && let Some(k0) = first
        {
            k[0] = k0;
            continue;
        }
        let mut yi = *y;
        for (j, kj) in k.iter().enumerate().take(i) {
            let a = T::A[i][j];
            if a != 0.0 {
                yi.axpy(h * a, kj);
            }
        }
        k[i] = system.derivative(t + T::C[i] * h, &yi);
        stats.evaluations += 1;
    }
    let mut y_new = *y;
    let mut err = *y;
    err.axpy(-1.0, y);
    for (i, ki) in k.iter().enumerate().take(T::STAGES) {
        if T::B[i] != 0.0 {
            y_new.axpy(h * T::B[i], ki);
        }
        if T::E[i] != 0.0 {
            err.axpy(h * T::E[i], ki);
        }
    }
    (y_new, err, k[0], k[T::STAGES - 1])
}

/// One classical RK4 step (Kutta 1901) of size `h`, written out stage by stage.
///
/// The same floating-point operations in the same order as `rk_step::<Rk4>` (stage `i` at
/// `y + (h·a_i)·k_{i−1}`, time `t + c_i·h`, then `y + Σ (h·b_i)·k_i` in stage order), so the
/// result is bit-identical; but without the tableau loop's zero tests, the seven-stage array
/// filled with copies of `y`, and the error estimate a fixed step throws away, which together
/// cost about as much as the 6-DoF derivative's own arithmetic.
///
/// `first`, when given, is the derivative at `(t, y)` and replaces the first evaluation.
#[inline]
fn rk4_step<V: OdeVector, S: OdeSystem<V>>(
    system: &mut S,
    t: f64,
    y: &V,
    h: f64,
    first: Option<V>,
    stats: &mut IntegratorStats,
) -> V {
    let [a1, a2, a3] = [Rk4::A[1][0], Rk4::A[2][1], Rk4::A[3][2]];
    let k1 = match first {
        Some(k1) => k1,
        None => {
            stats.evaluations += 1;
            system.derivative(t + Rk4::C[0] * h, y)
        }
    };
    let mut y2 = *y;
    y2.axpy(h * a1, &k1);
    let k2 = system.derivative(t + Rk4::C[1] * h, &y2);
    let mut y3 = *y;
    y3.axpy(h * a2, &k2);
    let k3 = system.derivative(t + Rk4::C[2] * h, &y3);
    let mut y4 = *y;
    y4.axpy(h * a3, &k3);
    let k4 = system.derivative(t + Rk4::C[3] * h, &y4);
    stats.evaluations += 3;
    let mut y_new = *y;
    y_new.axpy(h * Rk4::B[0], &k1);
    y_new.axpy(h * Rk4::B[1], &k2);
    y_new.axpy(h * Rk4::B[2], &k3);
    y_new.axpy(h * Rk4::B[3], &k4);
    y_new
}

/// Step-size controller constants (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4): safety
/// factor 0.9, growth limited to 5×, shrink to 0.2× per step.
const SAFETY: f64 = 0.9;
const MAX_GROWTH: f64 = 5.0;
const MIN_SHRINK: f64 = 0.2;

/// Relative slack when deciding that a fixed-step interval is a whole number of steps: assumed,
/// because `(t1 − t0)/dt` of a controller period that is an exact multiple of dt is off by a few
/// ulps in floating point.
const STEP_COUNT_SLACK: f64 = 1e-9;

impl Integrator {
    /// An integrator from a validated spec.
    pub fn new(spec: IntegratorSpec) -> Result<Self, DynamicsError> {
        spec.validate()?;
        let next_dt_s = match spec {
            IntegratorSpec::Rk4 { dt_s } | IntegratorSpec::Euler { dt_s } => dt_s,
            IntegratorSpec::DormandPrince { dt_initial_s, .. } => dt_initial_s,
        };
        Ok(Self {
            spec,
            next_dt_s,
            stats: IntegratorStats::default(),
        })
    }

    /// The spec this integrator was built from.
    pub fn spec(&self) -> &IntegratorSpec {
        &self.spec
    }

    /// Work counters.
    pub fn stats(&self) -> IntegratorStats {
        self.stats
    }

    /// Advances `y` from `t0_s` to exactly `t1_s`; returns the new state and this call's work.
    ///
    /// Fixed-step methods take `n = ⌈(t1 − t0)/dt⌉` equal steps of `(t1 − t0)/n` (exactly `dt`
    /// when the interval is a multiple of it). Dormand–Prince adapts its step and shortens the
    /// last one to land on `t1_s`; the step it would have taken carries over to the next call.
    /// After each accepted step the system's [`OdeSystem::project`] is applied.
    ///
    /// Fails — returning the last good state — when the state becomes non-finite, or the
    /// adaptive step would fall below `dt_min_s`.
    pub fn advance<V: OdeVector, S: OdeSystem<V>>(
        &mut self,
        system: &mut S,
        t0_s: f64,
        y0: V,
        t1_s: f64,
    ) -> Result<(V, IntegratorStats), IntegrationFailure<V>> {
        self.advance_from(system, t0_s, y0, None, t1_s)
    }

    /// As [`Integrator::advance`], given the derivative at the start, `f(t0_s, y0)`, which
    /// becomes the first step's first stage instead of being evaluated: a caller that has just
    /// evaluated it (a closed loop, from the loads of the snapshot it logs) saves one evaluation
    /// per call. The result is the one `advance` gives when `start_derivative` is exactly the
    /// system's derivative there.
    ///
    /// # Errors
    /// As [`Integrator::advance`].
    pub fn advance_from_derivative<V: OdeVector, S: OdeSystem<V>>(
        &mut self,
        system: &mut S,
        t0_s: f64,
        y0: V,
        start_derivative: V,
        t1_s: f64,
    ) -> Result<(V, IntegratorStats), IntegrationFailure<V>> {
        self.advance_from(system, t0_s, y0, Some(start_derivative), t1_s)
    }

    fn advance_from<V: OdeVector, S: OdeSystem<V>>(
        &mut self,
        system: &mut S,
        t0_s: f64,
        y0: V,
        start_derivative: Option<V>,
        t1_s: f64,
    ) -> Result<(V, IntegratorStats), IntegrationFailure<V>> {
        let before = self.stats;
        let fail = |error, t, y| IntegrationFailure {
            error,
            last_good_time_s: t,
            last_good_state: y,
        };
        if !(t0_s.is_finite() && t1_s.is_finite() && t1_s >= t0_s) {
            return Err(fail(
                DynamicsError::InvalidInterval {
                    start_s: t0_s,
                    end_s: t1_s,
                },
                t0_s,
                y0,
            ));
        }
        if !y0.all_finite() {
            return Err(fail(
                DynamicsError::NonFiniteState { time_s: t0_s },
                t0_s,
                y0,
            ));
        }
        let span = t1_s - t0_s;
        if span == 0.0 {
            return Ok((y0, IntegratorStats::default()));
        }
        let start = (y0, start_derivative);
        let y = match self.spec {
            IntegratorSpec::Rk4 { dt_s } => self.fixed(system, t0_s, start, t1_s, dt_s, rk4_step),
            IntegratorSpec::Euler { dt_s } => self.fixed(
                system,
                t0_s,
                start,
                t1_s,
                dt_s,
                |system, t, y, h, first, stats| {
                    rk_step::<Euler, V, S>(system, t, y, h, first, stats).0
                },
            ),
            IntegratorSpec::DormandPrince {
                rtol,
                atol,
                dt_max_s,
                dt_min_s,
                ..
            } => self.adaptive(system, t0_s, start, t1_s, rtol, atol, dt_max_s, dt_min_s),
        }?;
        let after = self.stats;
        Ok((
            y,
            IntegratorStats {
                accepted_steps: after.accepted_steps - before.accepted_steps,
                rejected_steps: after.rejected_steps - before.rejected_steps,
                evaluations: after.evaluations - before.evaluations,
            },
        ))
    }

    /// `n` equal steps of a fixed-step method `step(system, t, y, h, first, stats) → y(t + h)`
    /// from `(y0, f(t0, y0) if known)`; `first` is the known derivative, for the first step only.
    fn fixed<V: OdeVector, S: OdeSystem<V>>(
        &mut self,
        system: &mut S,
        t0_s: f64,
        (y0, mut first): (V, Option<V>),
        t1_s: f64,
        dt_s: f64,
        step: impl Fn(&mut S, f64, &V, f64, Option<V>, &mut IntegratorStats) -> V,
    ) -> Result<V, IntegrationFailure<V>> {
        let span = t1_s - t0_s;
        let steps = ((span / dt_s) * (1.0 - STEP_COUNT_SLACK)).ceil().max(1.0);
        let h = span / steps;
        let n = steps as u64;
        let mut y = y0;
        let mut t = t0_s;
        for i in 0..n {
            let mut y_new = step(system, t, &y, h, first.take(), &mut self.stats);
            let t_new = if i + 1 == n {
                t1_s
            } else {
                t0_s + (i + 1) as f64 * h
            };
            if !y_new.all_finite() {
                return Err(IntegrationFailure {
                    error: DynamicsError::NonFiniteState { time_s: t_new },
                    last_good_time_s: t,
                    last_good_state: y,
                });
            }
            system.project(&mut y_new);
            self.stats.accepted_steps += 1;
            y = y_new;
            t = t_new;
        }
        Ok(y)
    }

    #[allow(clippy::too_many_arguments)]
    // tidy: eight parameters: the system, the interval and the four step-control settings of the
    // Dormand–Prince spec, each used in the step-size law.
    fn adaptive<V: OdeVector, S: OdeSystem<V>>(
        &mut self,
        system: &mut S,
        t0_s: f64,
        (y0, start_derivative): (V, Option<V>),
        t1_s: f64,
        rtol: f64,
        atol: f64,
        dt_max_s: f64,
        dt_min_s: f64,
    ) -> Result<V, IntegrationFailure<V>> {
        let exponent = -1.0 / (DormandPrince54::ERROR_ORDER as f64 + 1.0);
        let mut y = y0;
        let mut t = t0_s;
        let mut h = self.next_dt_s.clamp(dt_min_s, dt_max_s);
        // First same as last: Dormand–Prince's 7th stage is the derivative at the accepted
        // state, which is the next step's first stage (the projection does not change the
        // derivative, see `OdeSystem::project`); a rejected step keeps its first stage. The
        // first step starts from the caller's derivative when given.
        let mut k_first: Option<V> = start_derivative;
        let steps_before = self.stats.accepted_steps + self.stats.rejected_steps;
        loop {
            let steps = self.stats.accepted_steps + self.stats.rejected_steps - steps_before;
            if steps >= MAX_ADAPTIVE_STEPS_PER_ADVANCE {
                return Err(IntegrationFailure {
                    error: DynamicsError::TooManySteps {
                        time_s: t,
                        start_s: t0_s,
                        end_s: t1_s,
                        steps,
                        max_steps: MAX_ADAPTIVE_STEPS_PER_ADVANCE,
                    },
                    last_good_time_s: t,
                    last_good_state: y,
                });
            }
            let remaining = t1_s - t;
            // Land exactly on t1: take the remainder when it is shorter than the step (or only
            // slightly longer, to avoid a sliver step).
            let last = remaining <= h * (1.0 + STEP_COUNT_SLACK);
            let h_try = if last { remaining } else { h };
            if !last && t + h_try == t {
                // A step below the spacing of doubles at t: time would stand still.
                return Err(IntegrationFailure {
                    error: DynamicsError::StepSizeUnderflow {
                        time_s: t,
                        dt_s: h_try,
                        dt_min_s,
                    },
                    last_good_time_s: t,
                    last_good_state: y,
                });
            }
            let (mut y_new, err, k0, k_last) =
                rk_step::<DormandPrince54, V, S>(system, t, &y, h_try, k_first, &mut self.stats);
            let norm = if y_new.all_finite() && err.all_finite() {
                let (sum, n) = err.scaled_error_sum(&y, &y_new, rtol, atol);
                (sum / n as f64).sqrt()
            } else {
                f64::INFINITY
            };
            if norm <= 1.0 {
                system.project(&mut y_new);
                k_first = Some(k_last);
                self.stats.accepted_steps += 1;
                t = if last { t1_s } else { t + h_try };
                y = y_new;
                let factor = if norm == 0.0 {
                    MAX_GROWTH
                } else {
                    (SAFETY * norm.powf(exponent)).clamp(MIN_SHRINK, MAX_GROWTH)
                };
                // A shortened final step says nothing about the natural step: keep h unless
                // the error asks for a smaller one.
                let proposed = if last {
                    h.min(h_try * factor).max(h_try.min(h))
                } else {
                    h * factor
                };
                h = proposed.clamp(dt_min_s, dt_max_s);
                if last {
                    self.next_dt_s = h;
                    return Ok(y);
                }
            } else {
                k_first = Some(k0);
                self.stats.rejected_steps += 1;
                let factor = if norm.is_finite() {
                    (SAFETY * norm.powf(exponent)).clamp(MIN_SHRINK, 1.0)
                } else {
                    MIN_SHRINK
                };
                let h_new = h_try * factor;
                if h_new < dt_min_s {
                    let error = if norm.is_finite() {
                        DynamicsError::StepSizeUnderflow {
                            time_s: t,
                            dt_s: h_new,
                            dt_min_s,
                        }
                    } else {
                        DynamicsError::NonFiniteState { time_s: t + h_try }
                    };
                    // A remainder shorter than dt_min_s that still fails is equally a stall.
                    return Err(IntegrationFailure {
                        error,
                        last_good_time_s: t,
                        last_good_state: y,
                    });
                }
                h = h_new;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Harmonic oscillator ẍ = −x: solution (cos t, −sin t) from (1, 0).
    fn oscillator() -> FnSystem<impl FnMut(f64, &Vector2<f64>) -> Vector2<f64>> {
        FnSystem(|_t: f64, y: &Vector2<f64>| Vector2::new(y[1], -y[0]))
    }

    fn global_error(spec: IntegratorSpec, t_end: f64) -> f64 {
        let mut integ = Integrator::new(spec).unwrap();
        let (y, _) = integ
            .advance(&mut oscillator(), 0.0, Vector2::new(1.0, 0.0), t_end)
            .unwrap();
        ((y[0] - t_end.cos()).powi(2) + (y[1] + t_end.sin()).powi(2)).sqrt()
    }

    #[test]
    fn rk4_global_error_falls_as_dt_to_the_fourth() {
        // Halving dt must divide the error by 2⁴ = 16; the observed order over three halvings
        // must be 4 within 0.1 (asymptotic regime reached at these dt for ω = 1 over 10 s).
        let errors: Vec<f64> = [0.1, 0.05, 0.025, 0.0125]
            .iter()
            .map(|&dt| global_error(IntegratorSpec::Rk4 { dt_s: dt }, 10.0))
            .collect();
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (order - 4.0).abs() < 0.1,
                "observed order {order}, errors {errors:?}"
            );
        }
    }

    #[test]
    fn written_out_rk4_is_bit_identical_to_the_tableau_step() {
        // A nonlinear, time-dependent system, so that every stage's time and state matter.
        let mut sys = FnSystem(|t: f64, y: &SVector<f64, 3>| {
            SVector::<f64, 3>::new(y[1] * y[2].sin(), -y[0] + t.cos(), y[0] * y[1] - 0.3 * y[2])
        });
        let mut stats = IntegratorStats::default();
        let mut y = SVector::<f64, 3>::new(0.7, -1.3, 0.4);
        let mut t = 0.1;
        for h in [0.01, 0.37, 1e-5, 2.5] {
            let a = rk4_step(&mut sys, t, &y, h, None, &mut stats);
            let (b, _, _, _) = rk_step::<Rk4, _, _>(&mut sys, t, &y, h, None, &mut stats);
            assert_eq!(a, b, "h = {h}");
            (t, y) = (t + h, a);
        }
        assert_eq!(stats.evaluations, 32);
    }

    #[test]
    fn a_given_start_derivative_saves_one_evaluation_and_changes_nothing() {
        // For each integrator: from the system's own derivative at the start, the same state
        // bit for bit, and one evaluation fewer per call.
        let f = |t: f64, y: &SVector<f64, 3>| {
            SVector::<f64, 3>::new(y[1] * y[2].sin(), -y[0] + t.cos(), y[0] * y[1] - 0.3 * y[2])
        };
        let y0 = SVector::<f64, 3>::new(0.7, -1.3, 0.4);
        for spec in [
            IntegratorSpec::Rk4 { dt_s: 0.01 },
            IntegratorSpec::Euler { dt_s: 0.01 },
            IntegratorSpec::DormandPrince {
                rtol: 1e-9,
                atol: 1e-9,
                dt_initial_s: 0.01,
                dt_max_s: 0.5,
                dt_min_s: 1e-9,
            },
        ] {
            let (mut plain, mut given) = (
                Integrator::new(spec).unwrap(),
                Integrator::new(spec).unwrap(),
            );
            let mut t = 0.1;
            let mut y = y0;
            for t1 in [0.13, 0.5, 0.5001, 2.0] {
                let (a, stats_a) = plain.advance(&mut FnSystem(f), t, y, t1).unwrap();
                let (b, stats_b) = given
                    .advance_from_derivative(&mut FnSystem(f), t, y, f(t, &y), t1)
                    .unwrap();
                assert_eq!(a, b, "{spec:?} to {t1}");
                assert_eq!(
                    stats_b.evaluations + 1,
                    stats_a.evaluations,
                    "{spec:?} to {t1}"
                );
                assert_eq!(stats_b.accepted_steps, stats_a.accepted_steps);
                (t, y) = (t1, a);
            }
        }
    }

    #[test]
    fn euler_is_first_order() {
        let e1 = global_error(IntegratorSpec::Euler { dt_s: 1e-3 }, 1.0);
        let e2 = global_error(IntegratorSpec::Euler { dt_s: 5e-4 }, 1.0);
        let order = (e1 / e2).log2();
        assert!((order - 1.0).abs() < 0.05, "{order}");
    }

    #[test]
    fn dormand_prince_meets_its_tolerance_and_lands_on_output_times() {
        let spec = IntegratorSpec::DormandPrince {
            rtol: 1e-9,
            atol: 1e-12,
            dt_initial_s: 0.01,
            dt_max_s: 1.0,
            dt_min_s: 1e-9,
        };
        let mut integ = Integrator::new(spec).unwrap();
        let mut sys = oscillator();
        // Advance in controller periods of 0.37 s: each call must land exactly on its end time.
        let mut y = Vector2::new(1.0, 0.0);
        let mut t = 0.0;
        for k in 1..=27 {
            let t1 = 0.37 * k as f64;
            y = integ.advance(&mut sys, t, y, t1).unwrap().0;
            t = t1;
        }
        let err = ((y[0] - t.cos()).powi(2) + (y[1] + t.sin()).powi(2)).sqrt();
        // Local tolerance 1e-9 per step over ~10 s: global error of the same order; 1e-7 is a
        // bound that fails if step control is broken (fixed 0.37-s RK4 steps give ~1e-3).
        assert!(err < 1e-7, "{err}");
        assert!(integ.stats().accepted_steps > 27);
        // First same as last: 6 new evaluations per step (accepted or rejected) plus the first
        // stage of each of the 27 calls.
        let st = integ.stats();
        assert_eq!(
            st.evaluations,
            6 * (st.accepted_steps + st.rejected_steps) + 27,
            "{st:?}"
        );
    }

    #[test]
    fn divergence_returns_the_last_good_state() {
        // ẏ = y²: blows up at t = 1 from y(0) = 1.
        let spec = IntegratorSpec::DormandPrince {
            rtol: 1e-8,
            atol: 1e-8,
            dt_initial_s: 0.01,
            dt_max_s: 0.1,
            dt_min_s: 1e-6,
        };
        let mut integ = Integrator::new(spec).unwrap();
        let mut sys = FnSystem(|_t: f64, y: &SVector<f64, 1>| SVector::<f64, 1>::new(y[0] * y[0]));
        let err = integ
            .advance(&mut sys, 0.0, SVector::<f64, 1>::new(1.0), 2.0)
            .unwrap_err();
        assert!(
            matches!(
                err.error,
                DynamicsError::StepSizeUnderflow { .. } | DynamicsError::NonFiniteState { .. }
            ),
            "{err}"
        );
        assert!(
            err.last_good_time_s < 1.0 && err.last_good_time_s > 0.9,
            "{}",
            err.last_good_time_s
        );
        assert!(err.last_good_state[0].is_finite());
        // Fixed-step RK4 overflows to non-finite and reports it.
        let mut rk = Integrator::new(IntegratorSpec::Rk4 { dt_s: 0.1 }).unwrap();
        let err = rk
            .advance(&mut sys, 0.0, SVector::<f64, 1>::new(1.0), 5.0)
            .unwrap_err();
        assert!(
            matches!(err.error, DynamicsError::NonFiniteState { .. }),
            "{err}"
        );
    }

    #[test]
    fn specs_are_validated_and_parsed_strictly() {
        let err = Integrator::new(IntegratorSpec::Rk4 { dt_s: -0.1 }).unwrap_err();
        assert_eq!(
            err.to_string(),
            "integrator.dt_s: expected a finite value > 0, got -0.1"
        );
        let err = Integrator::new(IntegratorSpec::DormandPrince {
            rtol: 1e-6,
            atol: 1e-6,
            dt_initial_s: 1.0,
            dt_max_s: 0.5,
            dt_min_s: 1e-6,
        })
        .unwrap_err();
        assert!(
            err.to_string()
                .starts_with("integrator.dt_initial_s: expected a value in"),
            "{err}"
        );
        assert!(Integrator::new(IntegratorSpec::Euler { dt_s: f64::NAN }).is_err());
        // Issue 32: a relative tolerance below what a double resolves.
        let err = IntegratorSpec::DormandPrince {
            rtol: 1e-300,
            atol: 1e-6,
            dt_initial_s: 0.01,
            dt_max_s: 0.5,
            dt_min_s: 1e-6,
        }
        .validate()
        .unwrap_err();
        assert!(
            err.to_string().starts_with(
                "integrator.rtol: expected a relative tolerance >= 2.220446049250313e-14"
            ),
            "{err}"
        );
    }

    /// Issue 32: tolerances no step can meet, with a minimum step that allows any, end with a
    /// stall after a bounded number of steps instead of stepping without end.
    #[test]
    fn an_unreachable_tolerance_stalls_after_a_bounded_number_of_steps() {
        let mut integrator = Integrator::new(IntegratorSpec::DormandPrince {
            rtol: MIN_RTOL,
            atol: 1e-300,
            dt_initial_s: 1e-3,
            dt_max_s: 1.0,
            dt_min_s: 1e-300,
        })
        .unwrap();
        // A derivative with noise at the last bits: no error estimate meets atol 1e-300.
        let mut noisy =
            FnSystem(|t: f64, y: &Vector2<f64>| Vector2::new(y[1] + 1e-9 * (1e9 * t).sin(), -y[0]));
        let started = std::time::Instant::now();
        let failure = integrator
            .advance(&mut noisy, 0.0, Vector2::new(1.0, 0.0), 1e6)
            .unwrap_err();
        assert!(
            matches!(
                failure.error,
                DynamicsError::TooManySteps { .. } | DynamicsError::StepSizeUnderflow { .. }
            ),
            "{}",
            failure.error
        );
        assert!(started.elapsed().as_secs() < 30, "{:?}", started.elapsed());
    }
}
