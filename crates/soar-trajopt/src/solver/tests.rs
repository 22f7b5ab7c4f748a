//! The solver on small NLPs with known solutions (each solves in well under a millisecond).

use super::{Derivatives, Nlp, SolverOptions, Status, solve};

/// A small dense NLP from closures: objective, gradient, rows, Jacobian (dense, row-major) and
/// the Lagrangian's Hessian (dense) for given multipliers.
struct Dense {
    n: usize,
    m: usize,
    zlo: Vec<f64>,
    zhi: Vec<f64>,
    rlo: Vec<f64>,
    rhi: Vec<f64>,
    f: fn(&[f64]) -> f64,
    grad: fn(&[f64]) -> Vec<f64>,
    rows: fn(&[f64]) -> Vec<f64>,
    jac: fn(&[f64]) -> Vec<Vec<f64>>,
    hess: fn(&[f64], &[f64]) -> Vec<Vec<f64>>,
}

impl Nlp for Dense {
    fn n_vars(&self) -> usize {
        self.n
    }
    fn n_rows(&self) -> usize {
        self.m
    }
    fn variable_bounds(&self) -> (&[f64], &[f64]) {
        (&self.zlo, &self.zhi)
    }
    fn row_bounds(&self) -> (&[f64], &[f64]) {
        (&self.rlo, &self.rhi)
    }
    fn values(&self, z: &[f64]) -> (f64, Vec<f64>) {
        ((self.f)(z), (self.rows)(z))
    }
    fn derivatives(&self, z: &[f64], lambda: &[f64]) -> Derivatives {
        let jac = (self.jac)(z);
        let hess = (self.hess)(z, lambda);
        let mut jacobian = Vec::new();
        for (r, row) in jac.iter().enumerate() {
            for (i, &v) in row.iter().enumerate() {
                jacobian.push((r, i, v));
            }
        }
        let mut hessian = Vec::new();
        for (i, row) in hess.iter().enumerate() {
            for (j, &v) in row.iter().enumerate().skip(i) {
                hessian.push((i, j, v));
            }
        }
        Derivatives {
            objective: (self.f)(z),
            gradient: (self.grad)(z),
            rows: (self.rows)(z),
            jacobian,
            hessian,
        }
    }
}

const INF: f64 = f64::INFINITY;

fn run(nlp: &Dense, z0: &[f64]) -> super::Outcome {
    solve(nlp, z0, &[], &SolverOptions::default(), &mut |_| {})
}

/// Hock & Schittkowski problem 71 (IPOPT's tutorial problem): f* = 17.0140173,
/// x* = (1, 4.7429994, 3.8211503, 1.3794082) (Hock & Schittkowski 1981).
#[test]
fn hock_schittkowski_71() {
    let nlp = Dense {
        n: 4,
        m: 2,
        zlo: vec![1.0; 4],
        zhi: vec![5.0; 4],
        rlo: vec![25.0, 40.0],
        rhi: vec![INF, 40.0],
        f: |x| x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
        grad: |x| {
            vec![
                x[3] * (2.0 * x[0] + x[1] + x[2]),
                x[0] * x[3],
                x[0] * x[3] + 1.0,
                x[0] * (x[0] + x[1] + x[2]),
            ]
        },
        rows: |x| vec![x[0] * x[1] * x[2] * x[3], x.iter().map(|v| v * v).sum()],
        jac: |x| {
            vec![
                vec![
                    x[1] * x[2] * x[3],
                    x[0] * x[2] * x[3],
                    x[0] * x[1] * x[3],
                    x[0] * x[1] * x[2],
                ],
                x.iter().map(|v| 2.0 * v).collect(),
            ]
        },
        hess: |x, l| {
            let mut h = vec![vec![0.0; 4]; 4];
            h[0][0] = 2.0 * x[3];
            h[0][1] = x[3];
            h[0][2] = x[3];
            h[0][3] = 2.0 * x[0] + x[1] + x[2];
            h[1][3] = x[0];
            h[2][3] = x[0];
            h[0][1] += l[0] * x[2] * x[3];
            h[0][2] += l[0] * x[1] * x[3];
            h[0][3] += l[0] * x[1] * x[2];
            h[1][2] += l[0] * x[0] * x[3];
            h[1][3] += l[0] * x[0] * x[2];
            h[2][3] += l[0] * x[0] * x[1];
            for (i, row) in h.iter_mut().enumerate() {
                row[i] += 2.0 * l[1];
            }
            h
        },
    };
    let out = run(&nlp, &[1.0, 5.0, 5.0, 1.0]);
    assert_eq!(out.status, Status::Converged, "{out:?}");
    let f = (nlp.f)(&out.z);
    assert!((f - 17.014_017_3).abs() < 1e-6, "f = {f}");
    for (x, expected) in out
        .z
        .iter()
        .zip([1.0, 4.742_999_4, 3.821_150_3, 1.379_408_2])
    {
        assert!((x - expected).abs() < 1e-6, "{:?}", out.z);
    }
    assert!(out.violation < 1e-8);
    assert!(out.iterations < 30, "{} iterations", out.iterations);
}

/// Rosenbrock's valley with its minimum (1, 1) cut off by `x ≤ 0.5`: the solution is on the
/// bound, (0.5, 0.25), f = 0.25; the start (−1.2, 1) is the classic one, where the Hessian is
/// indefinite (the inertia correction must act).
#[test]
fn bounded_rosenbrock() {
    let nlp = Dense {
        n: 2,
        m: 0,
        zlo: vec![-INF, -INF],
        zhi: vec![0.5, INF],
        rlo: vec![],
        rhi: vec![],
        f: |x| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2),
        grad: |x| {
            vec![
                -2.0 * (1.0 - x[0]) - 400.0 * x[0] * (x[1] - x[0] * x[0]),
                200.0 * (x[1] - x[0] * x[0]),
            ]
        },
        rows: |_| vec![],
        jac: |_| vec![],
        hess: |x, _| {
            vec![
                vec![2.0 - 400.0 * x[1] + 1200.0 * x[0] * x[0], -400.0 * x[0]],
                vec![-400.0 * x[0], 200.0],
            ]
        },
    };
    let out = run(&nlp, &[-1.2, 1.0]);
    assert_eq!(out.status, Status::Converged, "{out:?}");
    assert!(
        (out.z[0] - 0.5).abs() < 1e-7 && (out.z[1] - 0.25).abs() < 1e-7,
        "{:?}",
        out.z
    );
}

/// A degenerate solution: two inequality rows that are the same constraint (x + y ≤ 2 and
/// 2x + 2y ≤ 4) and an equality given twice (x = y), so that the active gradients are linearly
/// dependent at the solution (1, 1) of min (x − 2)² + (y − 1)², f = 1 — where an active-set
/// QP's working-set matrix is singular.
#[test]
fn dependent_active_constraints() {
    let nlp = Dense {
        n: 2,
        m: 4,
        zlo: vec![-10.0, -10.0],
        zhi: vec![10.0, 10.0],
        rlo: vec![-INF, -INF, 0.0, 0.0],
        rhi: vec![2.0, 4.0, 0.0, 0.0],
        f: |x| (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2),
        grad: |x| vec![2.0 * (x[0] - 2.0), 2.0 * (x[1] - 1.0)],
        rows: |x| {
            vec![
                x[0] + x[1],
                2.0 * x[0] + 2.0 * x[1],
                x[0] - x[1],
                2.0 * x[0] - 2.0 * x[1],
            ]
        },
        jac: |_| {
            vec![
                vec![1.0, 1.0],
                vec![2.0, 2.0],
                vec![1.0, -1.0],
                vec![2.0, -2.0],
            ]
        },
        hess: |_, _| vec![vec![2.0, 0.0], vec![0.0, 2.0]],
    };
    let out = run(&nlp, &[-3.0, 4.0]);
    assert!(out.status.is_solution(), "{out:?}");
    assert!(
        (out.z[0] - 1.0).abs() < 1e-6 && (out.z[1] - 1.0).abs() < 1e-6,
        "{:?}",
        out.z
    );
    assert!(out.violation < 1e-8);
}

/// A fixed variable leaves the problem and keeps its value; the deadline stops at once.
#[test]
fn fixed_variables_and_deadline() {
    let nlp = Dense {
        n: 2,
        m: 0,
        zlo: vec![-INF, 3.0],
        zhi: vec![INF, 3.0],
        rlo: vec![],
        rhi: vec![],
        f: |x| (x[0] - x[1]).powi(2),
        grad: |x| vec![2.0 * (x[0] - x[1]), -2.0 * (x[0] - x[1])],
        rows: |_| vec![],
        jac: |_| vec![],
        hess: |_, _| vec![vec![2.0, -2.0], vec![-2.0, 2.0]],
    };
    let out = run(&nlp, &[0.0, 0.0]);
    assert_eq!(out.status, Status::Converged);
    assert!(
        (out.z[0] - 3.0).abs() < 1e-8 && out.z[1] == 3.0,
        "{:?}",
        out.z
    );
    let options = SolverOptions {
        deadline: Some(std::time::Instant::now()),
        ..SolverOptions::default()
    };
    let stopped = solve(&nlp, &[0.0, 0.0], &[], &options, &mut |_| {});
    assert_eq!(stopped.status, Status::TimeLimit);
}

/// Infeasible rows (x ≥ 1 and x ≤ −1) end without a solution, never as converged.
#[test]
fn infeasible_rows_are_not_a_solution() {
    let nlp = Dense {
        n: 1,
        m: 2,
        zlo: vec![-INF],
        zhi: vec![INF],
        rlo: vec![1.0, -INF],
        rhi: vec![INF, -1.0],
        f: |x| x[0] * x[0],
        grad: |x| vec![2.0 * x[0]],
        rows: |x| vec![x[0], x[0]],
        jac: |_| vec![vec![1.0], vec![1.0]],
        hess: |_, _| vec![vec![2.0]],
    };
    let options = SolverOptions {
        max_iterations: 200,
        ..SolverOptions::default()
    };
    let out = solve(&nlp, &[0.0], &[], &options, &mut |_| {});
    assert!(!out.status.is_solution(), "{out:?}");
    assert!(out.violation > 0.5, "{out:?}");
}
