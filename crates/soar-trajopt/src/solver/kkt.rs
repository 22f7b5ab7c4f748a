//! The primal-dual KKT matrix of one iteration, its inertia-corrected LDLᵀ factorisation and
//! solves with iterative refinement.
//!
//! Layout: the `nw` primal unknowns `w = (free z, slacks)` first, then the `m` active rows.
//! Only the upper triangle is stored (QDLDL's input); every diagonal entry is present, so that
//! `δ_w` and `δ_c` change values, never the pattern, and the ordering and symbolic analysis are
//! done once per iteration.

use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettings, QDLDLSettingsBuilder};

/// Growth of `δ_w` after a first failure with no earlier regularisation (IPOPT's
/// `κ̄_w⁺ = 100`), after one with (`κ_w⁺ = 8`), and the first trial values (`δ̄_w⁰ = 1e-4`,
/// or a third of the last, `κ_w⁻ = 1/3`).
const FIRST_GROWTH: f64 = 100.0;
const GROWTH: f64 = 8.0;
const FIRST_DELTA_W: f64 = 1e-4;
const SHRINK: f64 = 1.0 / 3.0;
const SMALLEST_DELTA_W: f64 = 1e-20;
/// Beyond this the Newton direction is a scaled gradient step: give up.
const LARGEST_DELTA_W: f64 = 1e40;
/// Refinement steps at most, and the relative residual that ends them.
const REFINEMENT_STEPS: usize = 4;
const REFINEMENT_RESIDUAL: f64 = 1e-12;

/// The KKT system of one iterate.
pub(crate) struct Kkt {
    nw: usize,
    matrix: CscMatrix<f64>,
    /// nzval positions of the diagonal entries, `w` block then row block.
    diagonal: Vec<usize>,
    /// The `w` block's diagonal without `δ_w` (Hessian diagonal + Σ).
    base_diagonal: Vec<f64>,
    delta_c: f64,
    delta_w: f64,
    factor: Option<QDLDLFactorisation<f64>>,
}

impl Kkt {
    /// Assembles the matrix from the Hessian (upper triangle in `w` indices), the barrier
    /// diagonal `sigma` (length `nw`) and the Jacobian of the rows in `w` (row, `w` index).
    pub(crate) fn new(
        nw: usize,
        m: usize,
        hessian: &[(usize, usize, f64)],
        sigma: &[f64],
        jacobian: &[(usize, usize, f64)],
        delta_c: f64,
    ) -> Self {
        let n = nw + m;
        let capacity = hessian.len() + jacobian.len() + n;
        let (mut rows, mut cols, mut vals) = (
            Vec::with_capacity(capacity),
            Vec::with_capacity(capacity),
            Vec::with_capacity(capacity),
        );
        for &(i, j, v) in hessian {
            rows.push(i.min(j));
            cols.push(i.max(j));
            vals.push(v);
        }
        for (i, &s) in sigma.iter().enumerate() {
            rows.push(i);
            cols.push(i);
            vals.push(s);
        }
        for &(r, p, v) in jacobian {
            rows.push(p);
            cols.push(nw + r);
            vals.push(v);
        }
        for r in 0..m {
            rows.push(nw + r);
            cols.push(nw + r);
            vals.push(0.0);
        }
        let matrix = CscMatrix::new_from_triplets(n, n, rows, cols, vals);
        let diagonal: Vec<usize> = (0..n)
            .map(|col| {
                (matrix.colptr[col]..matrix.colptr[col + 1])
                    .find(|&idx| matrix.rowval[idx] == col)
                    .unwrap_or(usize::MAX)
            })
            .collect();
        let base_diagonal = (0..nw).map(|i| matrix.nzval[diagonal[i]]).collect();
        Self {
            nw,
            matrix,
            diagonal,
            base_diagonal,
            delta_c,
            delta_w: 0.0,
            factor: None,
        }
    }

    /// The `δ_w` of the current factorisation.
    fn set_diagonal(&mut self, delta_w: f64, delta_c: f64) {
        for i in 0..self.diagonal.len() {
            self.matrix.nzval[self.diagonal[i]] = if i < self.nw {
                self.base_diagonal[i] + delta_w
            } else {
                -delta_c
            };
        }
    }

    /// Factorises with this `δ_w`; whether the inertia is `(nw, m, 0)`.
    fn try_factor(&mut self, delta_w: f64) -> bool {
        self.delta_w = delta_w;
        self.set_diagonal(delta_w, self.delta_c);
        let factored = match &mut self.factor {
            Some(factor) => {
                let all: Vec<usize> = (0..self.matrix.nzval.len()).collect();
                factor.update_values(&all, &self.matrix.nzval);
                factor.refactor().is_ok()
            }
            None => {
                let settings: QDLDLSettings<f64> = QDLDLSettingsBuilder::default()
                    .regularize_enable(false)
                    .build()
                    .unwrap_or_default();
                match QDLDLFactorisation::new(&self.matrix, Some(settings)) {
                    Ok(factor) => {
                        self.factor = Some(factor);
                        true
                    }
                    Err(_) => false,
                }
            }
        };
        let Some(factor) = self.factor.as_ref().filter(|_| factored) else {
            return false;
        };
        factor.D.iter().all(|d| d.is_finite() && *d != 0.0) && factor.positive_inertia() == self.nw
    }

    /// Factorises with the smallest `δ_w` of IPOPT's inertia-correction sequence that gives the
    /// right inertia, starting from the last iteration's `last_delta_w`; `None` when none does.
    pub(crate) fn factor_with_inertia(&mut self, last_delta_w: f64, at_least: f64) -> Option<f64> {
        if at_least == 0.0 && self.try_factor(0.0) {
            return Some(0.0);
        }
        let (mut delta_w, growth) = if last_delta_w == 0.0 {
            (FIRST_DELTA_W, FIRST_GROWTH)
        } else {
            ((last_delta_w * SHRINK).max(SMALLEST_DELTA_W), GROWTH)
        };
        delta_w = delta_w.max(at_least);
        while delta_w <= LARGEST_DELTA_W {
            if self.try_factor(delta_w) {
                return Some(delta_w);
            }
            delta_w *= growth;
        }
        None
    }

    /// `y = K·x` for the matrix without its `δ_c` (the system the refinement aims at).
    fn multiply(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        for col in 0..x.len() {
            for idx in self.matrix.colptr[col]..self.matrix.colptr[col + 1] {
                let row = self.matrix.rowval[idx];
                let mut v = self.matrix.nzval[idx];
                if row == col {
                    if row >= self.nw {
                        v += self.delta_c;
                    }
                    y[row] += v * x[col];
                } else {
                    y[row] += v * x[col];
                    y[col] += v * x[row];
                }
            }
        }
        y
    }

    /// Solves `K·x = b` (after a successful factorisation), refined against the matrix without
    /// `δ_c`.
    pub(crate) fn solve(&mut self, b: &[f64]) -> Vec<f64> {
        let mut x = b.to_vec();
        let Some(factor) = self.factor.as_mut() else {
            return vec![f64::NAN; b.len()];
        };
        factor.solve(&mut x);
        let scale = b.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
        for _ in 0..REFINEMENT_STEPS {
            let kx = self.multiply(&x);
            let mut residual: Vec<f64> = b.iter().zip(&kx).map(|(bi, ki)| bi - ki).collect();
            let size = residual.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if size <= REFINEMENT_RESIDUAL * scale || !size.is_finite() {
                break;
            }
            if let Some(factor) = self.factor.as_mut() {
                factor.solve(&mut residual);
            }
            for (xi, ri) in x.iter_mut().zip(&residual) {
                *xi += ri;
            }
        }
        x
    }
}
