//! A primal-dual interior-point solver for sparse nonlinear programs, the engine of every
//! collocation solve.
//!
//! The problem, in the form the [`Nlp`] trait states it:
//!
//! ```text
//! min f(z)   s.t.   c_lo ≤ c(z) ≤ c_hi,   z_lo ≤ z ≤ z_hi
//! ```
//!
//! A row with `c_lo = c_hi` is an equality; an inequality row gets a slack `s` with
//! `c(z) − s = 0`, `c_lo ≤ s ≤ c_hi`; a variable with `z_lo = z_hi` is fixed and leaves the
//! problem. Every finite bound of `w = (z, s)` carries a logarithmic barrier of weight `μ`, and
//! each barrier problem is solved by Newton steps on its primal-dual optimality conditions
//! (Wächter & Biegler 2006, the algorithm of IPOPT):
//!
//! ```text
//! ⎡ W + Σ + δ_w·I    Aᵀ   ⎤ ⎡dw⎤     ⎡∇φ_μ(w) + Aᵀλ⎤      W = ∇²(f + λᵀc)
//! ⎣ A             −δ_c·I  ⎦ ⎣dλ⎦ = − ⎣c(w)         ⎦      Σ = Z_L/(w − w_lo) + Z_U/(w_hi − w)
//! ```
//!
//! factorised by sparse LDLᵀ (Clarabel's QDLDL, AMD ordering) whose inertia is checked: `δ_w`
//! grows until the matrix has exactly `dim w` positive eigenvalues, so that the step minimises
//! a model that is convex on the constraints' null space even where `W` is indefinite;
//! `δ_c` (static, 1e-9, with iterative refinement against the unregularised matrix) keeps
//! the factorisation defined when the active constraint gradients are dependent — the
//! degenerate floor-and-wingtip arcs of the soaring cycles, where an active-set method's QP
//! breaks down. The step is cut to the fraction `τ = max(0.99, 1 − μ)` of the distance to each
//! bound, and a backtracking filter line search (`filter.rs`: a trial must improve the
//! violation `θ = ‖c‖₁` or the barrier objective `φ_μ` against the filter, or satisfy Armijo's
//! rule on `φ_μ` when nearly feasible) with one second-order correction (against the Maratos
//! effect) accepts it; where no step is accepted, a feasibility restoration reduces `θ` alone.
//!
//! **Convergence** is decided by the scaled KKT error of IPOPT (its eq. 5):
//!
//! ```text
//! E = max( ‖∇f + Aᵀλ − z_L + z_U‖∞ / s_d,  ‖c‖∞,  ‖(w − w_lo)∘z_L‖∞ / s_c, ‖(w_hi − w)∘z_U‖∞ / s_c )
//! ```
//!
//! with `s_d`, `s_c ≥ 1` growing with the mean multiplier size (`s_max = 100`): converged when
//! `E ≤ tol`; *acceptable* when `E ≤ acceptable_tol` for `acceptable_iterations` iterations in a
//! row, or at an iteration or time limit. `μ` falls by `μ ← max(tol/10, min(κ_μ·μ, μ^θ_μ))`
//! whenever the barrier problem's own error is below `κ_ε·μ` (κ_μ = 0.2, θ_μ = 1.5, κ_ε = 10:
//! IPOPT's defaults, its "monotone" strategy).

mod filter;
mod interior_point;
mod kkt;

#[cfg(test)]
mod tests;

use std::time::Instant;

pub use interior_point::solve;

/// A sparse nonlinear program (module docs: the form).
pub trait Nlp {
    /// Number of variables.
    fn n_vars(&self) -> usize;
    /// Number of constraint rows.
    fn n_rows(&self) -> usize;
    /// Lower and upper variable bounds (`±∞` for none; equal for a fixed variable).
    fn variable_bounds(&self) -> (&[f64], &[f64]);
    /// Lower and upper row bounds (`±∞` for none; equal for an equality).
    fn row_bounds(&self) -> (&[f64], &[f64]);
    /// The objective and the row values at `z`.
    fn values(&self, z: &[f64]) -> (f64, Vec<f64>);
    /// Values, gradient, Jacobian and the Hessian of the Lagrangian `f + Σ λ_r·c_r` at `z`.
    fn derivatives(&self, z: &[f64], multipliers: &[f64]) -> Derivatives;
}

/// The first and second derivatives of an [`Nlp`] at one point.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Derivatives {
    /// Objective.
    pub objective: f64,
    /// Objective gradient, one entry per variable.
    pub gradient: Vec<f64>,
    /// Row values.
    pub rows: Vec<f64>,
    /// Jacobian entries `(row, variable, value)`; repeats are summed.
    pub jacobian: Vec<(usize, usize, f64)>,
    /// Upper-triangle entries `(i, j, value)`, `i ≤ j`, of the Lagrangian's Hessian; repeats are
    /// summed.
    pub hessian: Vec<(usize, usize, f64)>,
}

/// The solver's settings; every constant of the algorithm that a caller may want to change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// Scaled KKT error of convergence (IPOPT's `tol`; default 1e-8).
    pub tol: f64,
    /// Scaled KKT error accepted after `acceptable_iterations` iterations in a row, or at a
    /// limit (IPOPT's `acceptable_tol`; default 1e-6).
    pub acceptable_tol: f64,
    /// Iterations in a row at the acceptable level that end the solve (default 15).
    pub acceptable_iterations: usize,
    /// Iteration limit (default 3000).
    pub max_iterations: usize,
    /// First barrier weight (default 0.1; smaller for a warm start).
    pub mu_init: f64,
    /// Relative distance by which a start on or beyond a bound is moved inside (default 1e-2).
    pub bound_push: f64,
    /// Largest ratio of a bound multiplier to its complementarity value `μ/slack` (default 1e10).
    pub kappa_sigma: f64,
    /// Static regularisation `δ_c` of the constraint block (default 1e-9).
    pub constraint_regularization: f64,
    /// Stop at this instant (the iterate so far is returned).
    pub deadline: Option<Instant>,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            tol: 1e-8,
            acceptable_tol: 1e-6,
            acceptable_iterations: 15,
            max_iterations: 3000,
            mu_init: 0.1,
            bound_push: 1e-2,
            kappa_sigma: 1e10,
            constraint_regularization: 1e-9,
            deadline: None,
        }
    }
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Status {
    /// The scaled KKT error fell below `tol`.
    Converged,
    /// The error stayed below `acceptable_tol` (or was below it at a limit).
    Acceptable,
    /// The iteration limit, above the acceptable level.
    IterationLimit,
    /// The deadline, above the acceptable level.
    TimeLimit,
    /// No step along the Newton direction decreased the merit function, even regularised
    /// towards steepest descent.
    LineSearchFailed,
    /// The KKT matrix could not be factorised with the right inertia at any regularisation.
    FactorizationFailed,
    /// The feasibility restoration could not reduce the constraint violation: the point is a
    /// local minimiser of the violation (not a proof that the problem has no solution).
    LocallyInfeasible,
    /// The objective or a row is not finite at the start.
    NonFiniteStart,
}

impl Status {
    /// Whether the iterate is a solution (converged or acceptable).
    pub fn is_solution(self) -> bool {
        matches!(self, Self::Converged | Self::Acceptable)
    }

    /// In words.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Converged => "converged",
            Self::Acceptable => "converged to the acceptable level",
            Self::IterationLimit => "iteration limit",
            Self::TimeLimit => "time limit",
            Self::LineSearchFailed => "no step decreased the merit function",
            Self::FactorizationFailed => "the KKT matrix could not be factorised",
            Self::LocallyInfeasible => {
                "the constraint violation could not be reduced further (locally infeasible)"
            }
            Self::NonFiniteStart => "the objective or a constraint is not finite at the start",
        }
    }
}

/// One iteration, as a progress report sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Iteration number, from 1.
    pub iteration: usize,
    /// Objective.
    pub objective: f64,
    /// Largest row or bound violation.
    pub violation: f64,
    /// Scaled KKT error.
    pub error: f64,
    /// Barrier weight.
    pub mu: f64,
}

/// The end of a solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The last iterate (every variable, fixed ones included).
    pub z: Vec<f64>,
    /// Row multipliers in the Lagrangian `f + Σ λ_r·c_r`.
    pub multipliers: Vec<f64>,
    /// Iterations taken.
    pub iterations: usize,
    /// How it ended.
    pub status: Status,
    /// Scaled KKT error at the end.
    pub error: f64,
    /// Largest row violation at the end.
    pub violation: f64,
    /// The row with the largest violation, if any is violated.
    pub worst_row: Option<usize>,
}

/// The largest violation of `lo ≤ value ≤ hi` over the rows, and its row.
pub(crate) fn row_violation(values: &[f64], lo: &[f64], hi: &[f64]) -> (f64, Option<usize>) {
    let mut worst = (0.0, None);
    for (r, &v) in values.iter().enumerate() {
        let excess = if v.is_finite() {
            (lo[r] - v).max(v - hi[r]).max(0.0)
        } else {
            f64::INFINITY
        };
        if excess > worst.0 || (excess.is_infinite() && worst.1.is_none()) {
            worst = (excess, Some(r));
        }
    }
    worst
}
