//! Hermite–Simpson collocation (compressed form) of one periodic cycle, as a sparse NLP in
//! scaled variables.
//!
//! Time is `t = T·τ`, `τ ∈ [0, 1]` on `N` equal intervals. Variables: the state `x_i` and the
//! controls `u_i` at the `N + 1` nodes, the controls `u_m` at the `N` interval midpoints, the
//! period `T` and the wind scale `k`. On each interval, with `f = T·rates` and `h = 1/N`:
//!
//! ```text
//! x_m = (x_a + x_b)/2 + h·(f_a − f_b)/8                (Hermite cubic at the midpoint)
//! 0   = x_b − x_a − h·(f_a + 4·f(x_m, u_m) + f_b)/6     (Simpson quadrature)
//! ```
//!
//! Load factor and wingtip constraints hold at nodes and midpoints, the floor at both too.
//! Each interval is one block of 20 variables whose 10 outputs (6 defects, 4 path values) are
//! differentiated exactly by dual numbers; the Lagrangian Hessian is the sum of the blocks'
//! Hessians, each projected onto the positive semidefinite cone (eigenvalues clipped at zero)
//! so the QP subproblems are convex.

use nalgebra::{DMatrix, SMatrix, SVector};
use num_dual::{hessian, jacobian};

use crate::model::Num;

use crate::model::Equations;
use crate::problem::{Closure, Objective, Problem, Turn};
use crate::solver::{self, Derivatives, Nlp as _};

/// State length.
pub const NX: usize = 6;
/// Control length.
pub const NU: usize = 2;
const NODE: usize = NX + NU;
const IV: usize = 2 * NODE + NU + 2;
/// Rows of an interval block: the six defects, then the midpoint's load factor, its two wingtip
/// heights, its height (the floor), its airspeed and its flight-path angle.
const IO: usize = NX + 6;
const NO_NODE: usize = 3;
/// Whether the floor also binds the Hermite midpoint states.
const FLOOR_AT_MIDPOINTS: bool = true;

/// Variable scales and reference values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scales {
    pub(crate) x: [f64; NX],
    pub(crate) u: [f64; NU],
    pub(crate) period_s: f64,
    pub(crate) k: f64,
    pub(crate) objective: f64,
}

/// A trajectory on the collocation mesh, in physical units: what a warm start needs.
///
/// States are `(north m, east m, height m, airspeed m/s, γ rad, ψ rad)`, controls
/// `(CL, bank rad)`; the mesh is `N` equal intervals of the period.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Collocation {
    /// States at the N + 1 nodes.
    pub x: Vec<[f64; NX]>,
    /// Controls at the nodes.
    pub u: Vec<[f64; NU]>,
    /// Controls at the N interval midpoints.
    pub um: Vec<[f64; NU]>,
    /// Period, s.
    pub period_s: f64,
    /// Wind scale k.
    pub k: f64,
}

impl Collocation {
    /// Number of mesh intervals N.
    pub fn intervals(&self) -> usize {
        self.um.len()
    }

    /// The Hermite midpoint state of interval `j`.
    pub(crate) fn midpoint_state(&self, eq: &Equations, j: usize) -> [f64; NX] {
        let h = self.period_s / self.intervals() as f64;
        let fa = eq.rates(&self.x[j], &self.u[j], self.k);
        let fb = eq.rates(&self.x[j + 1], &self.u[j + 1], self.k);
        std::array::from_fn(|s| 0.5 * (self.x[j][s] + self.x[j + 1][s]) + h * (fa[s] - fb[s]) / 8.0)
    }

    /// The same trajectory on a mesh twice as fine: the old midpoints become nodes (Hermite
    /// state, midpoint control), new midpoint controls from the quadratic control interpolant.
    pub(crate) fn refined(&self, eq: &Equations) -> Self {
        let n = self.intervals();
        let mut x = Vec::with_capacity(2 * n + 1);
        let mut u = Vec::with_capacity(2 * n + 1);
        let mut um = Vec::with_capacity(2 * n);
        for j in 0..n {
            x.push(self.x[j]);
            u.push(self.u[j]);
            x.push(self.midpoint_state(eq, j));
            u.push(self.um[j]);
            um.push(quadratic(&self.u[j], &self.um[j], &self.u[j + 1], 0.25));
            um.push(quadratic(&self.u[j], &self.um[j], &self.u[j + 1], 0.75));
        }
        x.push(self.x[n]);
        u.push(self.u[n]);
        Self {
            x,
            u,
            um,
            period_s: self.period_s,
            k: self.k,
        }
    }

    /// The control at `t` (s): on each interval the quadratic through `u_a`, `u_m`, `u_b`, as
    /// Hermite–Simpson collocation defines it.
    pub(crate) fn control_at(&self, t_s: f64) -> [f64; NU] {
        let n = self.intervals();
        let s = (t_s / self.period_s * n as f64).clamp(0.0, n as f64);
        let j = (s.floor() as usize).min(n - 1);
        quadratic(&self.u[j], &self.um[j], &self.u[j + 1], s - j as f64)
    }

    /// Resampled onto `n` intervals by interpolating in τ (linear in the states at the nodes,
    /// the control interpolant for the controls).
    pub(crate) fn resampled(&self, eq: &Equations, n: usize) -> Self {
        if n == self.intervals() {
            return self.clone();
        }
        let m = self.intervals();
        let state_at = |tau: f64| -> [f64; NX] {
            let s = (tau * m as f64).clamp(0.0, m as f64);
            let j = (s.floor() as usize).min(m - 1);
            let f = s - j as f64;
            let xm = self.midpoint_state(eq, j);
            quadratic(&self.x[j], &xm, &self.x[j + 1], f)
        };
        let x = (0..=n).map(|i| state_at(i as f64 / n as f64)).collect();
        let u = (0..=n)
            .map(|i| self.control_at(self.period_s * i as f64 / n as f64))
            .collect();
        let um = (0..n)
            .map(|j| self.control_at(self.period_s * (j as f64 + 0.5) / n as f64))
            .collect();
        Self {
            x,
            u,
            um,
            period_s: self.period_s,
            k: self.k,
        }
    }
}

/// The quadratic through `a` (s = 0), `m` (s = ½), `b` (s = 1) at `s`.
fn quadratic<const L: usize>(a: &[f64; L], m: &[f64; L], b: &[f64; L], s: f64) -> [f64; L] {
    let la = 2.0 * (s - 0.5) * (s - 1.0);
    let lm = -4.0 * s * (s - 1.0);
    let lb = 2.0 * s * (s - 0.5);
    std::array::from_fn(|i| la * a[i] + lm * m[i] + lb * b[i])
}

/// Kinds of constraint rows, for naming the binding one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RowKind {
    Defect(usize),
    LoadFactor,
    Wingtip,
    Floor,
    MidpointAirspeed,
    MidpointFlightPath,
    Periodic(usize),
    Closed(usize),
}

impl RowKind {
    pub(crate) fn name(&self) -> String {
        const S: [&str; NX] = [
            "north",
            "east",
            "height",
            "airspeed",
            "flight_path",
            "heading",
        ];
        match self {
            Self::Defect(s) => format!("dynamics ({} defect)", S[*s]),
            Self::LoadFactor => "limits.load_factor".into(),
            Self::Wingtip => "limits.wingtip_clearance".into(),
            Self::Floor => "limits.floor_height_m".into(),
            Self::MidpointAirspeed => "airspeed bounds at an interval midpoint".into(),
            Self::MidpointFlightPath => "limits.flight_path_max_rad at an interval midpoint".into(),
            Self::Periodic(s) => format!("periodicity of {}", S[*s]),
            Self::Closed(s) => format!("closure of the ground track ({})", S[*s]),
        }
    }
}

/// A linear row `Σ a_i·z_i` (scaled variables).
#[derive(Debug, Clone)]
struct LinearRow {
    terms: Vec<(usize, f64)>,
}

/// The transcribed NLP.
#[derive(Debug, Clone)]
pub(crate) struct Nlp {
    pub(crate) eq: Equations,
    pub(crate) n: usize,
    pub(crate) scales: Scales,
    objective: Objective,
    pub(crate) var_lo: Vec<f64>,
    pub(crate) var_hi: Vec<f64>,
    pub(crate) row_lo: Vec<f64>,
    pub(crate) row_hi: Vec<f64>,
    pub(crate) row_kind: Vec<RowKind>,
    linear: Vec<LinearRow>,
    mass_kg: f64,
    bearing: [f64; 2],
}

impl Nlp {
    pub(crate) fn new(problem: &Problem, eq: Equations, n: usize, scales: Scales) -> Self {
        let nv = Self::n_vars_for(n);
        let l = &problem.limits;
        let p = &problem.aircraft.polar;
        let inf = f64::INFINITY;
        let mut var_lo = vec![-inf; nv];
        let mut var_hi = vec![inf; nv];
        let sx = scales.x;
        let v_stall = (2.0 * problem.aircraft.mass_kg * problem.gravity_mps2
            / (problem.density_kg_m3(l.floor_height_m) * problem.aircraft.wing_area_m2 * p.cl_max))
            .sqrt();
        for i in 0..=n {
            let o = i * NODE;
            var_lo[o + 2] = l.floor_height_m / sx[2];
            var_lo[o + 3] = 0.25 * v_stall / sx[3];
            var_hi[o + 3] = l.airspeed_max_mps / sx[3];
            var_lo[o + 4] = -l.flight_path_max_rad;
            var_hi[o + 4] = l.flight_path_max_rad;
            var_lo[o + 6] = p.cl_min;
            var_hi[o + 6] = p.cl_max;
            var_lo[o + 7] = -l.bank_max_rad;
            var_hi[o + 7] = l.bank_max_rad;
        }
        // Anchors: the cycle starts at the origin of the ground track, at γ = 0.
        for s in [0, 1, 4] {
            var_lo[s] = 0.0;
            var_hi[s] = 0.0;
        }
        for j in 0..n {
            let o = Self::mid(n, j);
            var_lo[o] = p.cl_min;
            var_hi[o] = p.cl_max;
            var_lo[o + 1] = -l.bank_max_rad;
            var_hi[o + 1] = l.bank_max_rad;
        }
        let it = Self::period_index(n);
        var_lo[it] = l.period_min_s / scales.period_s;
        var_hi[it] = l.period_max_s / scales.period_s;
        if matches!(problem.objective, Objective::MinWind) {
            var_lo[it + 1] = 1e-4;
            var_hi[it + 1] = 1e4;
        } else {
            var_lo[it + 1] = 1.0 / scales.k;
            var_hi[it + 1] = 1.0 / scales.k;
        }

        let tip = if l.wingtip_clearance {
            l.floor_height_m / sx[2]
        } else {
            -inf
        };
        let mut row_lo = Vec::new();
        let mut row_hi = Vec::new();
        let mut row_kind = Vec::new();
        let mut push = |lo: f64, hi: f64, kind: RowKind| {
            row_lo.push(lo);
            row_hi.push(hi);
            row_kind.push(kind);
        };
        for _ in 0..n {
            for s in 0..NX {
                push(0.0, 0.0, RowKind::Defect(s));
            }
            push(l.load_factor_min, l.load_factor_max, RowKind::LoadFactor);
            push(tip, inf, RowKind::Wingtip);
            push(tip, inf, RowKind::Wingtip);
            push(
                if FLOOR_AT_MIDPOINTS {
                    l.floor_height_m / sx[2]
                } else {
                    -inf
                },
                inf,
                RowKind::Floor,
            );
            // The nodes' airspeed and flight-path bounds at the Hermite midpoint too: without
            // them a coarse mesh's optimum can route its midpoint states through V → 0 or
            // γ → 90°, where the rates are unbounded, and "travel" by the discretisation (a
            // 32-interval optimum of 26 m/s upwind in a 15 m/s wind that the 64-interval mesh
            // could not even start from).
            push(var_lo[3], var_hi[3], RowKind::MidpointAirspeed);
            push(
                -l.flight_path_max_rad,
                l.flight_path_max_rad,
                RowKind::MidpointFlightPath,
            );
        }
        for _ in 0..=n {
            push(l.load_factor_min, l.load_factor_max, RowKind::LoadFactor);
            push(tip, inf, RowKind::Wingtip);
            push(tip, inf, RowKind::Wingtip);
        }
        let last = n * NODE;
        let mut linear = Vec::new();
        let mut periodic = |s: usize, offset: f64, kind: RowKind| {
            linear.push(LinearRow {
                terms: vec![(last + s, 1.0), (s, -1.0)],
            });
            push(offset / sx[s], offset / sx[s], kind);
        };
        periodic(2, 0.0, RowKind::Periodic(2));
        if !matches!(problem.objective, Objective::Energy) {
            periodic(3, 0.0, RowKind::Periodic(3));
        }
        periodic(4, 0.0, RowKind::Periodic(4));
        let turns = match problem.turn {
            Turn::Weave => 0.0,
            Turn::Loops(k) => f64::from(k),
        };
        periodic(5, std::f64::consts::TAU * turns, RowKind::Periodic(5));
        if matches!(problem.closure, Closure::Closed) {
            periodic(0, 0.0, RowKind::Closed(0));
            periodic(1, 0.0, RowKind::Closed(1));
        }
        let bearing = match problem.objective {
            Objective::Progress { bearing_deg } => {
                let b = bearing_deg.to_radians();
                [b.cos(), b.sin()]
            }
            _ => [0.0, 0.0],
        };
        Self {
            eq,
            n,
            scales,
            objective: problem.objective,
            var_lo,
            var_hi,
            row_lo,
            row_hi,
            row_kind,
            linear,
            mass_kg: problem.aircraft.mass_kg,
            bearing,
        }
    }

    /// Multipliers for the mesh twice as fine ([`Collocation::refined`]): defect multipliers
    /// approximate the costate and are copied; path-constraint multipliers are measures (∝
    /// interval length) and are halved. The row order is this transcription's: per interval
    /// its `IO` rows, per node its `NO_NODE` rows, then the linear rows.
    pub(crate) fn refined_multipliers(&self, mult: &[f64]) -> Vec<f64> {
        let n = self.n;
        if mult.len() != self.row_lo.len() {
            return Vec::new();
        }
        let mut out = Vec::with_capacity(mult.len() * 2);
        let interval = |j: usize| &mult[j * IO..(j + 1) * IO];
        for j in 0..n {
            for _ in 0..2 {
                let m = interval(j);
                out.extend_from_slice(&m[..NX]);
                out.extend(m[NX..].iter().map(|v| 0.5 * v));
            }
        }
        let node = |i: usize| &mult[n * IO + i * NO_NODE..n * IO + (i + 1) * NO_NODE];
        for i in 0..=n {
            out.extend(node(i).iter().map(|v| 0.5 * v));
            if i < n {
                // The old midpoint becomes a node: its path rows are the interval's rows after
                // the defects (load factor and the two wingtips).
                out.extend(interval(i)[NX..NX + NO_NODE].iter().map(|v| 0.5 * v));
            }
        }
        out.extend_from_slice(&mult[n * IO + (n + 1) * NO_NODE..]);
        out
    }

    pub(crate) fn n_vars_for(n: usize) -> usize {
        NODE * (n + 1) + NU * n + 2
    }

    fn mid(n: usize, j: usize) -> usize {
        NODE * (n + 1) + NU * j
    }

    pub(crate) fn period_index(n: usize) -> usize {
        NODE * (n + 1) + NU * n
    }

    fn interval_vars(&self, j: usize) -> [usize; IV] {
        let a = j * NODE;
        let b = (j + 1) * NODE;
        let m = Self::mid(self.n, j);
        let t = Self::period_index(self.n);
        std::array::from_fn(|i| match i {
            0..NODE => a + i,
            NODE..16 => b + i - NODE,
            16..18 => m + i - 16,
            18 => t,
            _ => t + 1,
        })
    }

    /// Scaled variables of a physical trajectory (clamped into the bounds).
    pub(crate) fn pack(&self, d: &Collocation) -> Vec<f64> {
        let mut z = vec![0.0; self.n_vars()];
        let s = &self.scales;
        for i in 0..=self.n {
            for k in 0..NX {
                z[i * NODE + k] = d.x[i][k] / s.x[k];
            }
            for k in 0..NU {
                z[i * NODE + NX + k] = d.u[i][k] / s.u[k];
            }
        }
        for j in 0..self.n {
            for k in 0..NU {
                z[Self::mid(self.n, j) + k] = d.um[j][k] / s.u[k];
            }
        }
        let t = Self::period_index(self.n);
        z[t] = d.period_s / s.period_s;
        z[t + 1] = d.k / s.k;
        for (i, zi) in z.iter_mut().enumerate() {
            *zi = zi.clamp(self.var_lo[i], self.var_hi[i]);
        }
        z
    }

    /// The physical trajectory of scaled variables.
    pub(crate) fn unpack(&self, z: &[f64]) -> Collocation {
        let s = &self.scales;
        let x = (0..=self.n)
            .map(|i| std::array::from_fn(|k| z[i * NODE + k] * s.x[k]))
            .collect();
        let u = (0..=self.n)
            .map(|i| std::array::from_fn(|k| z[i * NODE + NX + k] * s.u[k]))
            .collect();
        let um = (0..self.n)
            .map(|j| std::array::from_fn(|k| z[Self::mid(self.n, j) + k] * s.u[k]))
            .collect();
        let t = Self::period_index(self.n);
        Collocation {
            x,
            u,
            um,
            period_s: z[t] * s.period_s,
            k: z[t + 1] * s.k,
        }
    }

    /// The objective's variables: (n_0, e_0, V_0, n_N, e_N, V_N, T, k).
    fn objective_vars(&self) -> [usize; 8] {
        let l = self.n * NODE;
        let t = Self::period_index(self.n);
        [0, 1, 3, l, l + 1, l + 3, t, t + 1]
    }

    fn objective_fn<D: Num>(&self, z: &SVector<D, 8>) -> D {
        let s = &self.scales;
        match self.objective {
            Objective::MinWind => z[7] * (s.k / s.objective),
            Objective::Progress { .. } => {
                let dn = (z[3] - z[0]) * s.x[0];
                let de = (z[4] - z[1]) * s.x[1];
                -(dn * self.bearing[0] + de * self.bearing[1]) / (z[6] * s.period_s) / s.objective
            }
            Objective::Energy => {
                let v0 = z[2] * s.x[3];
                let v1 = z[5] * s.x[3];
                -(v1 * v1 - v0 * v0) * (0.5 * self.mass_kg / s.objective)
            }
        }
    }

    fn gather<const L: usize>(z: &[f64], vars: &[usize; L]) -> SVector<f64, L> {
        SVector::<f64, L>::from_fn(|i, _| z[vars[i]])
    }

    /// Objective and constraint values.
    fn values_at(&self, z: &[f64]) -> (f64, Vec<f64>) {
        let f = self.objective_fn(&Self::gather(z, &self.objective_vars()));
        let mut c = Vec::with_capacity(self.n_rows());
        for j in 0..self.n {
            let zl = Self::gather(z, &self.interval_vars(j));
            c.extend(IntervalBlock { nlp: self }.eval(&zl).iter());
        }
        for i in 0..=self.n {
            let vars: [usize; NODE] = std::array::from_fn(|k| i * NODE + k);
            c.extend(NodeBlock { nlp: self }.eval(&Self::gather(z, &vars)).iter());
        }
        for row in &self.linear {
            c.push(row.terms.iter().map(|&(i, a)| a * z[i]).sum());
        }
        (f, c)
    }

    /// Values, gradient, Jacobian and the exact Hessian of the Lagrangian `f + Σ mult_i·c_i`.
    fn derivatives_at(&self, z: &[f64], mult: &[f64]) -> Derivatives {
        let nv = self.n_vars();
        let mut grad = vec![0.0; nv];
        let mut c = Vec::with_capacity(self.n_rows());
        let mut jac = Vec::new();
        let mut hess = Vec::new();

        let ov = self.objective_vars();
        let zo = Self::gather(z, &ov);
        let (f, g, h) = hessian(|zz| self.objective_fn(&zz), &zo);
        for i in 0..8 {
            grad[ov[i]] += g[i];
        }
        push_hessian(&ov, &DMatrix::from_fn(8, 8, |r, q| h[(r, q)]), &mut hess);

        let mut row = 0;
        for j in 0..self.n {
            let vars = self.interval_vars(j);
            let zl = Self::gather(z, &vars);
            let block = IntervalBlock { nlp: self };
            let (val, jm): (SVector<f64, IO>, SMatrix<f64, IO, IV>) =
                jacobian(|zz| block.eval(&zz), &zl);
            push_jac(row, &vars, &jm, &mut jac);
            c.extend(val.iter());
            let w: SVector<f64, IO> = SVector::from_fn(|r, _| mult[row + r]);
            if w.iter().any(|&x| x != 0.0) {
                let (_, _, hm) = hessian(|zz| block.eval(&zz).dot(&w.map(D2::from)), &zl);
                push_hessian(
                    &vars,
                    &DMatrix::from_fn(IV, IV, |r, q| hm[(r, q)]),
                    &mut hess,
                );
            }
            row += IO;
        }
        for i in 0..=self.n {
            let vars: [usize; NODE] = std::array::from_fn(|k| i * NODE + k);
            let zl = Self::gather(z, &vars);
            let block = NodeBlock { nlp: self };
            let (val, jm): (SVector<f64, NO_NODE>, SMatrix<f64, NO_NODE, NODE>) =
                jacobian(|zz| block.eval(&zz), &zl);
            push_jac(row, &vars, &jm, &mut jac);
            c.extend(val.iter());
            let w: SVector<f64, NO_NODE> = SVector::from_fn(|r, _| mult[row + r]);
            if w.iter().any(|&x| x != 0.0) {
                let (_, _, hm) = hessian(|zz| block.eval(&zz).dot(&w.map(D2N::from)), &zl);
                push_hessian(
                    &vars,
                    &DMatrix::from_fn(NODE, NODE, |r, q| hm[(r, q)]),
                    &mut hess,
                );
            }
            row += NO_NODE;
        }
        for lr in &self.linear {
            c.push(lr.terms.iter().map(|&(i, a)| a * z[i]).sum());
            for &(i, a) in &lr.terms {
                jac.push((row, i, a));
            }
            row += 1;
        }
        Derivatives {
            objective: f,
            gradient: grad,
            rows: c,
            jacobian: jac,
            hessian: hess,
        }
    }
}

impl solver::Nlp for Nlp {
    fn n_vars(&self) -> usize {
        Self::n_vars_for(self.n)
    }

    fn n_rows(&self) -> usize {
        self.row_lo.len()
    }

    fn variable_bounds(&self) -> (&[f64], &[f64]) {
        (&self.var_lo, &self.var_hi)
    }

    fn row_bounds(&self) -> (&[f64], &[f64]) {
        (&self.row_lo, &self.row_hi)
    }

    fn values(&self, z: &[f64]) -> (f64, Vec<f64>) {
        self.values_at(z)
    }

    fn derivatives(&self, z: &[f64], multipliers: &[f64]) -> Derivatives {
        self.derivatives_at(z, multipliers)
    }
}

type D2 = num_dual::Dual2Vec<f64, nalgebra::Const<IV>>;
type D2N = num_dual::Dual2Vec<f64, nalgebra::Const<NODE>>;

fn push_jac<const R: usize, const C: usize>(
    row: usize,
    vars: &[usize; C],
    jm: &SMatrix<f64, R, C>,
    out: &mut Vec<(usize, usize, f64)>,
) {
    for r in 0..R {
        for q in 0..C {
            let v = jm[(r, q)];
            if v != 0.0 {
                out.push((row + r, vars[q], v));
            }
        }
    }
}

/// Adds a block Hessian (symmetrised) as upper-triangular triplets.
fn push_hessian(vars: &[usize], h: &DMatrix<f64>, out: &mut Vec<(usize, usize, f64)>) {
    for r in 0..vars.len() {
        for q in r..vars.len() {
            let v = 0.5 * (h[(r, q)] + h[(q, r)]);
            if v != 0.0 {
                out.push((vars[r].min(vars[q]), vars[r].max(vars[q]), v));
            }
        }
    }
}

/// One interval: 6 Simpson defects, then load factor, the two wingtip heights and the height
/// at the midpoint.
struct IntervalBlock<'a> {
    nlp: &'a Nlp,
}

impl IntervalBlock<'_> {
    fn eval<D: Num>(&self, z: &SVector<D, IV>) -> SVector<D, IO> {
        let s = &self.nlp.scales;
        let eq = &self.nlp.eq;
        let xa: [D; NX] = std::array::from_fn(|i| z[i] * s.x[i]);
        let ua: [D; NU] = std::array::from_fn(|i| z[NX + i] * s.u[i]);
        let xb: [D; NX] = std::array::from_fn(|i| z[NODE + i] * s.x[i]);
        let ub: [D; NU] = std::array::from_fn(|i| z[NODE + NX + i] * s.u[i]);
        let um: [D; NU] = std::array::from_fn(|i| z[2 * NODE + i] * s.u[i]);
        let period = z[IV - 2] * s.period_s;
        let k = z[IV - 1] * s.k;
        let h = period * (1.0 / self.nlp.n as f64);
        let fa = eq.rates(&xa, &ua, k);
        let fb = eq.rates(&xb, &ub, k);
        let xm: [D; NX] =
            std::array::from_fn(|i| (xa[i] + xb[i]) * 0.5 + h * (fa[i] - fb[i]) * 0.125);
        let fm = eq.rates(&xm, &um, k);
        let tip = sin_cos_tip(eq, &xm, &um);
        SVector::<D, IO>::from_fn(|r, _| match r {
            0..NX => {
                (xb[r] - xa[r] - h * (fa[r] + fm[r] * 4.0 + fb[r]) * (1.0 / 6.0)) * (1.0 / s.x[r])
            }
            6 => eq.load_factor(xm[2], xm[3], um[0]),
            7 => (xm[2] - tip) * (1.0 / s.x[2]),
            8 => (xm[2] + tip) * (1.0 / s.x[2]),
            9 => xm[2] * (1.0 / s.x[2]),
            10 => xm[3] * (1.0 / s.x[3]),
            _ => xm[4],
        })
    }
}

/// `(b/2)·sin μ·cos γ`, the wingtip's height below (or above) the CG.
fn sin_cos_tip<D: Num>(eq: &Equations, x: &[D; NX], u: &[D; NU]) -> D {
    u[1].sin() * x[4].cos() * eq.half_span_m
}

/// One node: load factor and the two wingtip heights.
struct NodeBlock<'a> {
    nlp: &'a Nlp,
}

impl NodeBlock<'_> {
    fn eval<D: Num>(&self, z: &SVector<D, NODE>) -> SVector<D, NO_NODE> {
        let s = &self.nlp.scales;
        let eq = &self.nlp.eq;
        let x: [D; NX] = std::array::from_fn(|i| z[i] * s.x[i]);
        let u: [D; NU] = std::array::from_fn(|i| z[NX + i] * s.u[i]);
        let tip = sin_cos_tip(eq, &x, &u);
        SVector::<D, NO_NODE>::new(
            eq.load_factor(x[2], x[3], u[0]),
            (x[2] - tip) * (1.0 / s.x[2]),
            (x[2] + tip) * (1.0 / s.x[2]),
        )
    }
}
