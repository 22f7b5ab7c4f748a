//! The interior-point iteration (module docs of `solver`): the problem's structure with
//! fixed variables removed and slacks added, the iterate, its residuals, the Newton step, the
//! line search and the barrier update.

use super::filter::{Current, Filter};
use super::kkt::Kkt;
use super::{Derivatives, Nlp, Outcome, Progress, SolverOptions, Status, row_violation};

/// The barrier problem counts as solved when its error is below `κ_ε·μ` (IPOPT: 10).
const KAPPA_EPSILON: f64 = 10.0;
/// Barrier decrease `μ ← min(κ_μ·μ, μ^θ_μ)` (IPOPT: 0.2 and 1.5).
const KAPPA_MU: f64 = 0.2;
const THETA_MU: f64 = 1.5;
/// Smallest fraction-to-the-boundary factor `τ = max(τ_min, 1 − μ)` (IPOPT: 0.99).
const TAU_MIN: f64 = 0.99;
/// Multiplier size above which the KKT error is scaled (IPOPT's `s_max`: 100).
const S_MAX: f64 = 100.0;
/// Regularised retries of a failed line search before feasibility restoration, and the least
/// `δ_w` of the first.
const LINE_SEARCH_RETRIES: usize = 3;
const RETRY_DELTA_W: f64 = 1e-4;
/// Two-sided bound push (IPOPT's `κ_2`: the fraction of the bound interval).
const BOUND_FRAC: f64 = 1e-2;
/// A step this small relative to the iterate is taken whole (IPOPT's tiny-step rule: 10·ε).
const TINY_STEP: f64 = 10.0 * f64::EPSILON;

/// Where the free variables, slacks and active rows sit.
struct Structure {
    /// `z` index of each free variable.
    free: Vec<usize>,
    /// Free index of each `z`, if free.
    free_of: Vec<Option<usize>>,
    /// Original row of each active row.
    rows: Vec<usize>,
    /// Active row of each original row.
    row_of: Vec<Option<usize>>,
    /// Slack of each active row (inequalities), as a `w` index.
    slack_of: Vec<Option<usize>>,
    /// The bounds of `w = (free z, slacks)`.
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// The equality value of each active row (unused for inequalities).
    target: Vec<f64>,
}

impl Structure {
    fn new<N: Nlp + ?Sized>(nlp: &N) -> Self {
        let (zlo, zhi) = nlp.variable_bounds();
        let (rlo, rhi) = nlp.row_bounds();
        let mut free = Vec::new();
        let mut free_of = vec![None; nlp.n_vars()];
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        for i in 0..nlp.n_vars() {
            if zlo[i] < zhi[i] {
                free_of[i] = Some(free.len());
                free.push(i);
                lo.push(zlo[i]);
                hi.push(zhi[i]);
            }
        }
        let mut rows = Vec::new();
        let mut row_of = vec![None; nlp.n_rows()];
        let mut inequality = Vec::new();
        let mut target = Vec::new();
        for r in 0..nlp.n_rows() {
            if rlo[r] == f64::NEG_INFINITY && rhi[r] == f64::INFINITY {
                continue;
            }
            row_of[r] = Some(rows.len());
            rows.push(r);
            inequality.push(rlo[r] < rhi[r]);
            target.push(rlo[r]);
        }
        let mut slack_of = vec![None; rows.len()];
        for (k, &r) in rows.iter().enumerate() {
            if inequality[k] {
                slack_of[k] = Some(lo.len());
                lo.push(rlo[r]);
                hi.push(rhi[r]);
            }
        }
        Self {
            free,
            free_of,
            rows,
            row_of,
            slack_of,
            lo,
            hi,
            target,
        }
    }

    fn nw(&self) -> usize {
        self.lo.len()
    }

    fn m(&self) -> usize {
        self.rows.len()
    }

    fn n_bounds(&self) -> usize {
        self.lo.iter().filter(|v| v.is_finite()).count()
            + self.hi.iter().filter(|v| v.is_finite()).count()
    }

    /// Moves `v` inside `[lo, hi]` by the bound push.
    fn push_inside(v: f64, lo: f64, hi: f64, push: f64) -> f64 {
        let pl = if hi.is_finite() {
            (push * lo.abs().max(1.0)).min(BOUND_FRAC * (hi - lo))
        } else {
            push * lo.abs().max(1.0)
        };
        let pu = if lo.is_finite() {
            (push * hi.abs().max(1.0)).min(BOUND_FRAC * (hi - lo))
        } else {
            push * hi.abs().max(1.0)
        };
        let v = if v.is_finite() {
            v
        } else if lo.is_finite() && hi.is_finite() {
            0.5 * (lo + hi)
        } else if lo.is_finite() {
            lo
        } else if hi.is_finite() {
            hi
        } else {
            0.0
        };
        let v = if lo.is_finite() { v.max(lo + pl) } else { v };
        if hi.is_finite() { v.min(hi - pu) } else { v }
    }
}

/// The primal-dual iterate.
#[derive(Clone)]
struct Iterate {
    /// Every variable (fixed ones at their value).
    z: Vec<f64>,
    /// `w = (free z, slacks)`.
    w: Vec<f64>,
    /// Multipliers of the active rows.
    lambda: Vec<f64>,
    /// Bound multipliers of `w` (0 where the bound is infinite).
    zl: Vec<f64>,
    zu: Vec<f64>,
}

impl Iterate {
    fn set_w(&mut self, st: &Structure, w: Vec<f64>) {
        for (p, &i) in st.free.iter().enumerate() {
            self.z[i] = w[p];
        }
        self.w = w;
    }

    fn row_multipliers(&self, st: &Structure, n_rows: usize) -> Vec<f64> {
        let mut out = vec![0.0; n_rows];
        for (k, &r) in st.rows.iter().enumerate() {
            out[r] = self.lambda[k];
        }
        out
    }
}

/// `c(w)` of the active rows from the NLP's row values.
fn residual(st: &Structure, w: &[f64], g: &[f64]) -> Vec<f64> {
    st.rows
        .iter()
        .enumerate()
        .map(|(k, &r)| match st.slack_of[k] {
            Some(s) => g[r] - w[s],
            None => g[r] - st.target[k],
        })
        .collect()
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

/// The barrier term `−μ·Σ ln(slack)` of `w`, or `None` outside the bounds.
// Indices run over `w` and its two bound arrays together.
#[allow(clippy::needless_range_loop)]
fn barrier(st: &Structure, w: &[f64], mu: f64) -> Option<f64> {
    let mut sum = 0.0;
    for i in 0..w.len() {
        if st.lo[i].is_finite() {
            let d = w[i] - st.lo[i];
            if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return None;
            }
            sum -= mu * d.ln();
        }
        if st.hi[i].is_finite() {
            let d = st.hi[i] - w[i];
            if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return None;
            }
            sum -= mu * d.ln();
        }
    }
    Some(sum)
}

/// The linearisation of one iterate in `w` terms.
struct Linearization {
    /// Objective gradient in `w` (zero on slacks).
    grad: Vec<f64>,
    /// `Aᵀλ` in `w`.
    at_lambda: Vec<f64>,
    /// Jacobian of the active rows in `(row, w index, value)`.
    jacobian: Vec<(usize, usize, f64)>,
    /// Hessian in `w` indices (upper triangle).
    hessian: Vec<(usize, usize, f64)>,
    /// `c(w)`.
    c: Vec<f64>,
    objective: f64,
}

fn linearize(st: &Structure, it: &Iterate, der: &Derivatives) -> Linearization {
    let nw = st.nw();
    let mut grad = vec![0.0; nw];
    for (p, &i) in st.free.iter().enumerate() {
        grad[p] = der.gradient[i];
    }
    let mut jacobian = Vec::with_capacity(der.jacobian.len() + nw);
    let mut at_lambda = vec![0.0; nw];
    for &(r, i, v) in &der.jacobian {
        if let (Some(k), Some(p)) = (st.row_of[r], st.free_of[i]) {
            jacobian.push((k, p, v));
            at_lambda[p] += v * it.lambda[k];
        }
    }
    for (k, slack) in st.slack_of.iter().enumerate() {
        if let Some(s) = *slack {
            jacobian.push((k, s, -1.0));
            at_lambda[s] -= it.lambda[k];
        }
    }
    let hessian = der
        .hessian
        .iter()
        .filter_map(|&(i, j, v)| Some((st.free_of[i]?, st.free_of[j]?, v)))
        .collect();
    Linearization {
        grad,
        at_lambda,
        jacobian,
        hessian,
        c: residual(st, &it.w, &der.rows),
        objective: der.objective,
    }
}

/// Distances to the bounds (`∞` where there is none).
fn distances(st: &Structure, w: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let dl = (0..w.len())
        .map(|i| {
            if st.lo[i].is_finite() {
                w[i] - st.lo[i]
            } else {
                f64::INFINITY
            }
        })
        .collect();
    let du = (0..w.len())
        .map(|i| {
            if st.hi[i].is_finite() {
                st.hi[i] - w[i]
            } else {
                f64::INFINITY
            }
        })
        .collect();
    (dl, du)
}

/// The scaled optimality error of IPOPT's eq. (5) at barrier weight `mu`.
struct Errors {
    dual: f64,
    primal: f64,
    complementarity_products: Vec<f64>,
    s_d: f64,
    s_c: f64,
}

impl Errors {
    fn new(st: &Structure, it: &Iterate, lin: &Linearization, dl: &[f64], du: &[f64]) -> Self {
        let nw = st.nw();
        let dual = (0..nw)
            .map(|i| (lin.grad[i] + lin.at_lambda[i] - it.zl[i] + it.zu[i]).abs())
            .fold(0.0, f64::max);
        let mut products = Vec::new();
        for i in 0..nw {
            if dl[i].is_finite() {
                products.push(dl[i] * it.zl[i]);
            }
            if du[i].is_finite() {
                products.push(du[i] * it.zu[i]);
            }
        }
        let z_sum: f64 = it.zl.iter().chain(&it.zu).map(|v| v.abs()).sum();
        let lambda_sum: f64 = it.lambda.iter().map(|v| v.abs()).sum();
        let n_b = st.n_bounds().max(1) as f64;
        let s_d = ((lambda_sum + z_sum) / (st.m() as f64 + n_b)).max(S_MAX) / S_MAX;
        let s_c = (z_sum / n_b).max(S_MAX) / S_MAX;
        Self {
            dual,
            primal: norm_inf(&lin.c),
            complementarity_products: products,
            s_d,
            s_c,
        }
    }

    fn at(&self, mu: f64) -> f64 {
        let comp = self
            .complementarity_products
            .iter()
            .fold(0.0f64, |a, p| a.max((p - mu).abs()));
        (self.dual / self.s_d).max(self.primal).max(comp / self.s_c)
    }
}

/// The step-size limit that keeps `v + α·dv ≥ (1 − τ)·v` for every positive `v`.
fn fraction_to_boundary(values: &[f64], steps: &[f64], tau: f64) -> f64 {
    let mut alpha: f64 = 1.0;
    for (&v, &d) in values.iter().zip(steps) {
        if v.is_finite() && d < 0.0 {
            alpha = alpha.min(-tau * v / d);
        }
    }
    alpha
}

/// An accepted step: the new `w`, the multiplier step and its length, whether the filter
/// accepted it by Armijo's rule (f-type), and the point it left.
struct Accepted {
    w: Vec<f64>,
    dlambda: Vec<f64>,
    alpha: f64,
    f_type: bool,
    current: Current,
}

impl Accepted {
    fn new(w: Vec<f64>, dlambda: Vec<f64>, alpha: f64, f_type: bool, current: Current) -> Self {
        Self {
            w,
            dlambda,
            alpha,
            f_type,
            current,
        }
    }
}

/// A trial point and its two measures.
struct Trial {
    w: Vec<f64>,
    /// `θ = ‖c‖₁`.
    theta: f64,
    /// `φ = f − μ·Σ ln(slack)`.
    phi: f64,
    c: Vec<f64>,
}

fn norm1(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum()
}

/// `w + α·dw` evaluated, or `None` outside the bounds.
fn trial<N: Nlp + ?Sized>(
    nlp: &N,
    st: &Structure,
    it: &Iterate,
    dw: &[f64],
    alpha: f64,
    mu: f64,
) -> Option<Trial> {
    let w: Vec<f64> = it.w.iter().zip(dw).map(|(w, d)| w + alpha * d).collect();
    let bar = barrier(st, &w, mu)?;
    let mut z = it.z.clone();
    for (p, &i) in st.free.iter().enumerate() {
        z[i] = w[p];
    }
    let (f, g) = nlp.values(&z);
    let c = residual(st, &w, &g);
    let theta = norm1(&c);
    let phi = f + bar;
    (phi.is_finite() && theta.is_finite()).then_some(Trial { w, theta, phi, c })
}

/// The step cut to the fraction `τ` of the distance to every bound.
fn step_limit(dl: &[f64], du: &[f64], dw: &[f64], tau: f64) -> f64 {
    let up: Vec<f64> = dw.iter().map(|v| -v).collect();
    fraction_to_boundary(dl, dw, tau).min(fraction_to_boundary(du, &up, tau))
}

/// Multipliers above this size from the least-squares estimate are not trusted (IPOPT's
/// `constr_mult_init_max`).
const LARGEST_INITIAL_MULTIPLIER: f64 = 1e3;

/// IPOPT's initial multipliers: the least-squares solution of the dual residual,
/// `[I Aᵀ; A 0]·[d; λ] = [−(∇f − z_L + z_U); 0]`, or zero when it is larger than
/// [`LARGEST_INITIAL_MULTIPLIER`]. Without them the first Hessian has no constraint curvature and
/// the first step is an unbounded linear-programming step.
fn least_squares_multipliers<N: Nlp + ?Sized>(
    nlp: &N,
    st: &Structure,
    it: &Iterate,
    options: &SolverOptions,
) -> Vec<f64> {
    let nw = st.nw();
    let zero = vec![0.0; st.m()];
    let der = nlp.derivatives(&it.z, &vec![0.0; nlp.n_rows()]);
    let lin = linearize(st, it, &der);
    let mut kkt = Kkt::new(
        nw,
        st.m(),
        &[],
        &vec![1.0; nw],
        &lin.jacobian,
        options.constraint_regularization,
    );
    if kkt.factor_with_inertia(0.0, 0.0).is_none() {
        return zero;
    }
    let mut rhs = vec![0.0; nw + st.m()];
    for (i, r) in rhs.iter_mut().take(nw).enumerate() {
        *r = -(lin.grad[i] - it.zl[i] + it.zu[i]);
    }
    let x = kkt.solve(&rhs);
    let lambda = x[nw..].to_vec();
    if lambda
        .iter()
        .all(|v| v.is_finite() && v.abs() <= LARGEST_INITIAL_MULTIPLIER)
    {
        lambda
    } else {
        zero
    }
}

/// Steps of the feasibility restoration at most, and the weight of its proximity term.
const RESTORATION_STEPS: usize = 40;
const RESTORATION_PROXIMITY: f64 = 1.0;

/// Feasibility restoration (a light form of IPOPT's): Gauss–Newton steps on `‖c‖`, each the
/// least-change step `min ½·dᵀ(Σ_μ + ζ·I)·d + ∇B_μᵀd  s.t.  c + A·d = 0` (the barrier `B_μ`
/// keeps the point interior), backtracked until `θ` falls; it ends when `θ` is 10 % below
/// `theta0` and the point is acceptable to the filter. `None` when `θ` stops falling: the
/// point is (locally) as feasible as these constraints allow.
// tidy: eight inputs, because the restoration is a phase of the iteration and needs the
// iteration's whole state. Indices run over `w`, its distances and the right-hand side.
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn restore<N: Nlp + ?Sized>(
    nlp: &N,
    st: &Structure,
    it: &Iterate,
    mu: f64,
    tau: f64,
    theta0: f64,
    filter: &Filter,
    options: &SolverOptions,
) -> Option<Vec<f64>> {
    let nw = st.nw();
    let mut r = it.clone();
    let mut theta = theta0;
    let zeros = vec![0.0; nlp.n_rows()];
    for _ in 0..RESTORATION_STEPS {
        if options
            .deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
        {
            return None;
        }
        let der = nlp.derivatives(&r.z, &zeros);
        let lin = linearize(st, &r, &der);
        let (dl, du) = distances(st, &r.w);
        let mut sigma = vec![RESTORATION_PROXIMITY; nw];
        let mut rhs = vec![0.0; nw + st.m()];
        for i in 0..nw {
            if dl[i].is_finite() {
                sigma[i] += mu / (dl[i] * dl[i]);
                rhs[i] += mu / dl[i];
            }
            if du[i].is_finite() {
                sigma[i] += mu / (du[i] * du[i]);
                rhs[i] -= mu / du[i];
            }
        }
        for (k, c) in lin.c.iter().enumerate() {
            rhs[nw + k] = -c;
        }
        let mut kkt = Kkt::new(nw, st.m(), &[], &sigma, &lin.jacobian, 1e-8);
        kkt.factor_with_inertia(0.0, 0.0)?;
        let dw = kkt.solve(&rhs)[..nw].to_vec();
        if dw.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut alpha = step_limit(&dl, &du, &dw, tau);
        let mut taken = None;
        while alpha > 1e-8 {
            if let Some(t) = trial(nlp, st, &r, &dw, alpha, mu)
                && t.theta <= (1.0 - 1e-4 * alpha) * theta
            {
                taken = Some(t);
                break;
            }
            alpha *= 0.5;
        }
        let t = taken?;
        theta = t.theta;
        let phi = t.phi;
        r.set_w(st, t.w);
        if theta <= 0.9 * theta0 && filter.admits(theta, phi) {
            return Some(r.w);
        }
    }
    None
}

/// The Newton step of the barrier problem: `(dw, dλ)` from the factorised KKT matrix.
fn newton_step(
    kkt: &mut Kkt,
    st: &Structure,
    lin: &Linearization,
    grad_phi: &[f64],
    c: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let nw = st.nw();
    let mut rhs = Vec::with_capacity(nw + st.m());
    rhs.extend((0..nw).map(|i| -(grad_phi[i] + lin.at_lambda[i])));
    rhs.extend(c.iter().map(|v| -v));
    let x = kkt.solve(&rhs);
    (x[..nw].to_vec(), x[nw..].to_vec())
}

/// Solves `nlp` from `z0` (clamped into the bounds) and row multipliers `multipliers0`
/// (missing ones are 0), reporting each iteration to `observer`.
// tidy: the interior-point iteration — errors and barrier update, inertia-corrected Newton
// step, fraction to the boundary, penalty update, line search with second-order correction,
// multiplier update — is one algorithm whose steps share the iterate, μ and ν; the helpers
// above hold every piece that does not need them all.
#[allow(clippy::too_many_lines)]
pub fn solve<N: Nlp + ?Sized>(
    nlp: &N,
    z0: &[f64],
    multipliers0: &[f64],
    options: &SolverOptions,
    observer: &mut dyn FnMut(&Progress),
) -> Outcome {
    let st = Structure::new(nlp);
    let nw = st.nw();
    let (zlo, zhi) = nlp.variable_bounds();
    let mut z: Vec<f64> = (0..nlp.n_vars())
        .map(|i| {
            let v = z0.get(i).copied().unwrap_or(0.0);
            if zlo[i] == zhi[i] {
                zlo[i]
            } else {
                Structure::push_inside(v, zlo[i], zhi[i], options.bound_push)
            }
        })
        .collect();
    let mut mu = options.mu_init;
    let (_, g0) = nlp.values(&z);
    let mut w: Vec<f64> = st.free.iter().map(|&i| z[i]).collect();
    for (k, &r) in st.rows.iter().enumerate() {
        if let Some(s) = st.slack_of[k] {
            let v = g0[r];
            w.push(Structure::push_inside(
                v,
                st.lo[s],
                st.hi[s],
                options.bound_push,
            ));
        }
    }
    for (p, &i) in st.free.iter().enumerate() {
        z[i] = w[p];
    }
    let (dl, du) = distances(&st, &w);
    let mut it = Iterate {
        lambda: st
            .rows
            .iter()
            .map(|&r| multipliers0.get(r).copied().unwrap_or(0.0))
            .collect(),
        zl: dl
            .iter()
            .map(|d| if d.is_finite() { mu / d } else { 0.0 })
            .collect(),
        zu: du
            .iter()
            .map(|d| if d.is_finite() { mu / d } else { 0.0 })
            .collect(),
        z,
        w,
    };
    if multipliers0.is_empty() {
        it.lambda = least_squares_multipliers(nlp, &st, &it, options);
    }
    let mut filter = Filter::new(norm1(&residual(&st, &it.w, &g0)));
    let mut last_delta_w = 0.0;
    let mut acceptable_count = 0;
    let mut status = Status::IterationLimit;
    let mut iterations = 0;
    let mut error = f64::INFINITY;
    let mu_min = options.tol / 10.0;
    for iteration in 1..=options.max_iterations.max(1) {
        let der = nlp.derivatives(&it.z, &it.row_multipliers(&st, nlp.n_rows()));
        let lin = linearize(&st, &it, &der);
        if !lin.objective.is_finite() || lin.c.iter().any(|v| !v.is_finite()) {
            status = if iteration == 1 {
                Status::NonFiniteStart
            } else {
                Status::LineSearchFailed
            };
            break;
        }
        let (dl, du) = distances(&st, &it.w);
        let errors = Errors::new(&st, &it, &lin, &dl, &du);
        error = errors.at(0.0);
        observer(&Progress {
            iteration,
            objective: lin.objective,
            violation: errors.primal,
            error,
            mu,
        });
        if error <= options.tol {
            status = Status::Converged;
            break;
        }
        acceptable_count = if error <= options.acceptable_tol {
            acceptable_count + 1
        } else {
            0
        };
        if acceptable_count >= options.acceptable_iterations {
            status = Status::Acceptable;
            break;
        }
        if options
            .deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
        {
            status = Status::TimeLimit;
            break;
        }
        iterations = iteration;
        while mu > mu_min && errors.at(mu) <= KAPPA_EPSILON * mu {
            mu = mu_min.max((KAPPA_MU * mu).min(mu.powf(THETA_MU)));
            filter.reset();
        }
        let tau = TAU_MIN.max(1.0 - mu);
        let sigma: Vec<f64> = (0..nw)
            .map(|i| {
                let mut s = 0.0;
                if dl[i].is_finite() {
                    s += it.zl[i] / dl[i];
                }
                if du[i].is_finite() {
                    s += it.zu[i] / du[i];
                }
                s
            })
            .collect();
        let grad_phi: Vec<f64> = (0..nw)
            .map(|i| {
                let mut g = lin.grad[i];
                if dl[i].is_finite() {
                    g -= mu / dl[i];
                }
                if du[i].is_finite() {
                    g += mu / du[i];
                }
                g
            })
            .collect();
        let mut kkt = Kkt::new(
            nw,
            st.m(),
            &lin.hessian,
            &sigma,
            &lin.jacobian,
            options.constraint_regularization,
        );
        let current_phi = lin.objective + barrier(&st, &it.w, mu).unwrap_or(f64::INFINITY);
        let theta = norm1(&lin.c);
        let mut at_least = 0.0;
        let mut accepted: Option<Accepted> = None;
        for _retry in 0..LINE_SEARCH_RETRIES {
            let Some(delta_w) = kkt.factor_with_inertia(last_delta_w, at_least) else {
                break;
            };
            last_delta_w = delta_w;
            let (dw, dlambda) = newton_step(&mut kkt, &st, &lin, &grad_phi, &lin.c);
            if dw.iter().chain(&dlambda).any(|v| !v.is_finite()) {
                at_least = (10.0 * delta_w).max(RETRY_DELTA_W);
                continue;
            }
            let current = Current {
                theta,
                phi: current_phi,
                slope: grad_phi.iter().zip(&dw).map(|(g, d)| g * d).sum(),
            };
            let alpha_max = step_limit(&dl, &du, &dw, tau);
            let tiny = dw
                .iter()
                .zip(&it.w)
                .all(|(d, w)| d.abs() <= TINY_STEP * (1.0 + w.abs()));
            let alpha_min = filter.smallest_step(&current);
            let mut alpha = alpha_max;
            let mut first = true;
            while alpha >= alpha_min || tiny {
                if let Some(t) = trial(nlp, &st, &it, &dw, alpha, mu) {
                    if tiny {
                        accepted = Some(Accepted::new(t.w, dlambda.clone(), alpha, true, current));
                        break;
                    }
                    if let Some(f_type) = filter.accepts(&current, alpha, t.theta, t.phi) {
                        accepted =
                            Some(Accepted::new(t.w, dlambda.clone(), alpha, f_type, current));
                        break;
                    }
                    if first && t.theta >= theta {
                        // Second-order correction against the Maratos effect (IPOPT's eq. 27):
                        // the rows' curvature along the step, c_soc = α·c(w) + c(w + α·d).
                        let c_soc: Vec<f64> =
                            lin.c.iter().zip(&t.c).map(|(a, b)| alpha * a + b).collect();
                        let (dw_soc, dl_soc) = newton_step(&mut kkt, &st, &lin, &grad_phi, &c_soc);
                        if dw_soc.iter().chain(&dl_soc).all(|v| v.is_finite()) {
                            let a_soc = step_limit(&dl, &du, &dw_soc, tau);
                            if let Some(ts) = trial(nlp, &st, &it, &dw_soc, a_soc, mu)
                                && let Some(f_type) =
                                    filter.accepts(&current, alpha, ts.theta, ts.phi)
                            {
                                accepted =
                                    Some(Accepted::new(ts.w, dl_soc, a_soc, f_type, current));
                                break;
                            }
                        }
                    }
                }
                if tiny {
                    break;
                }
                first = false;
                alpha *= 0.5;
            }
            if accepted.is_some() {
                break;
            }
            at_least = (10.0 * delta_w).max(RETRY_DELTA_W);
        }
        let (w_new, dlambda, alpha, restored) = match accepted {
            Some(Accepted {
                w,
                dlambda,
                alpha,
                f_type,
                current,
            }) => {
                if !f_type {
                    filter.augment(&current);
                }
                (w, dlambda, alpha, false)
            }
            None => {
                // Feasibility restoration: steps that reduce θ alone, until the point is
                // acceptable to the filter (with the current point added) and θ fell by 10 %.
                filter.augment(&Current {
                    theta,
                    phi: current_phi,
                    slope: 0.0,
                });
                match restore(nlp, &st, &it, mu, tau, theta, &filter, options) {
                    Some(w_new) => (w_new, vec![0.0; st.m()], 0.0, true),
                    None => {
                        status = if errors.primal > options.acceptable_tol {
                            Status::LocallyInfeasible
                        } else {
                            Status::LineSearchFailed
                        };
                        break;
                    }
                }
            }
        };
        let dw: Vec<f64> = w_new.iter().zip(&it.w).map(|(a, b)| a - b).collect();
        // Bound multipliers: Newton's dz for the step actually taken, cut to the boundary.
        let dzl: Vec<f64> = (0..nw)
            .map(|i| {
                if dl[i].is_finite() {
                    mu / dl[i] - it.zl[i] - it.zl[i] / dl[i] * dw[i]
                } else {
                    0.0
                }
            })
            .collect();
        let dzu: Vec<f64> = (0..nw)
            .map(|i| {
                if du[i].is_finite() {
                    mu / du[i] - it.zu[i] + it.zu[i] / du[i] * dw[i]
                } else {
                    0.0
                }
            })
            .collect();
        let alpha_z =
            fraction_to_boundary(&it.zl, &dzl, tau).min(fraction_to_boundary(&it.zu, &dzu, tau));
        for (l, d) in it.lambda.iter_mut().zip(&dlambda) {
            *l += alpha * d;
        }
        it.set_w(&st, w_new);
        let (dl_new, du_new) = distances(&st, &it.w);
        if restored {
            // The restoration moved the point without the bound multipliers: re-centre them.
            for i in 0..nw {
                it.zl[i] = if dl_new[i].is_finite() {
                    mu / dl_new[i]
                } else {
                    0.0
                };
                it.zu[i] = if du_new[i].is_finite() {
                    mu / du_new[i]
                } else {
                    0.0
                };
            }
            continue;
        }
        for i in 0..nw {
            if dl_new[i].is_finite() {
                let v = it.zl[i] + alpha_z * dzl[i];
                let r = mu / dl_new[i];
                it.zl[i] = v.clamp(r / options.kappa_sigma, r * options.kappa_sigma);
            }
            if du_new[i].is_finite() {
                let v = it.zu[i] + alpha_z * dzu[i];
                let r = mu / du_new[i];
                it.zu[i] = v.clamp(r / options.kappa_sigma, r * options.kappa_sigma);
            }
        }
    }
    if matches!(
        status,
        Status::IterationLimit | Status::TimeLimit | Status::LineSearchFailed
    ) && error <= options.acceptable_tol
    {
        status = Status::Acceptable;
    }
    let (_, g) = nlp.values(&it.z);
    let (rlo, rhi) = nlp.row_bounds();
    let (violation, worst_row) = row_violation(&g, rlo, rhi);
    Outcome {
        multipliers: it.row_multipliers(&st, nlp.n_rows()),
        z: it.z,
        iterations,
        status,
        error,
        violation,
        worst_row: worst_row.filter(|_| violation > 0.0),
    }
}
