//! The filter line search's acceptance test (Wächter & Biegler 2006, §2.3; IPOPT's
//! defaults): a trial point is taken when it improves either the constraint violation
//! `θ = ‖c‖₁` or the barrier objective `φ` enough against the current point and against every
//! point of the filter, or — in an "f-type" iteration, where the step is a good descent
//! direction for `φ` and the point nearly feasible — when it decreases `φ` by Armijo's rule.

/// Margins of the filter envelope (IPOPT's `γ_θ`, `γ_φ`).
const GAMMA_THETA: f64 = 1e-5;
const GAMMA_PHI: f64 = 1e-8;
/// Switching condition `α·(−∇φᵀd)^s_φ > δ·θ^s_θ` (IPOPT's `s_φ = 2.3`, `s_θ = 1.1`, `δ = 1`).
const S_PHI: f64 = 2.3;
const S_THETA: f64 = 1.1;
const DELTA: f64 = 1.0;
/// Armijo's fraction (IPOPT's `η_φ`).
const ETA_PHI: f64 = 1e-4;
/// Safety factor of the smallest step (IPOPT's `γ_α`).
const GAMMA_ALPHA: f64 = 0.05;

/// The filter: pairs `(θ, φ)` a trial point must improve upon, and the violation bounds.
#[derive(Debug, Clone)]
pub(crate) struct Filter {
    entries: Vec<(f64, f64)>,
    theta_max: f64,
    theta_min: f64,
}

/// The current point and step as the acceptance test sees them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Current {
    /// Constraint violation `θ`.
    pub(crate) theta: f64,
    /// Barrier objective `φ`.
    pub(crate) phi: f64,
    /// Directional derivative `∇φᵀd`.
    pub(crate) slope: f64,
}

impl Filter {
    /// An empty filter for a start with violation `theta0` (IPOPT: `θ_max = 10⁴·max(1, θ₀)`,
    /// `θ_min = 10⁻⁴·max(1, θ₀)`).
    pub(crate) fn new(theta0: f64) -> Self {
        let base = theta0.max(1.0);
        Self {
            entries: Vec::new(),
            theta_max: 1e4 * base,
            theta_min: 1e-4 * base,
        }
    }

    /// Empties the filter (a new barrier problem).
    pub(crate) fn reset(&mut self) {
        self.entries.clear();
    }

    fn switching(&self, current: &Current, alpha: f64) -> bool {
        current.slope < 0.0
            && alpha * (-current.slope).powf(S_PHI) > DELTA * current.theta.powf(S_THETA)
    }

    /// Whether `(θ, φ)` lies outside the filter's envelope.
    pub(crate) fn admits(&self, theta: f64, phi: f64) -> bool {
        theta <= self.theta_max && self.entries.iter().all(|&(t, p)| theta <= t || phi <= p)
    }

    /// Whether the trial `(θ, φ)` at step `alpha` is accepted, and whether it was an f-type
    /// (Armijo) acceptance, which leaves the filter unchanged.
    pub(crate) fn accepts(
        &self,
        current: &Current,
        alpha: f64,
        theta: f64,
        phi: f64,
    ) -> Option<bool> {
        if !(theta.is_finite() && phi.is_finite() && self.admits(theta, phi)) {
            return None;
        }
        if current.theta <= self.theta_min && self.switching(current, alpha) {
            return (phi <= current.phi + ETA_PHI * alpha * current.slope).then_some(true);
        }
        let better = theta <= (1.0 - GAMMA_THETA) * current.theta
            || phi <= current.phi - GAMMA_PHI * current.theta;
        better.then_some(false)
    }

    /// Adds the current point's envelope (after a step that was not f-type).
    pub(crate) fn augment(&mut self, current: &Current) {
        let entry = (
            (1.0 - GAMMA_THETA) * current.theta,
            current.phi - GAMMA_PHI * current.theta,
        );
        self.entries
            .retain(|&(t, p)| !(t >= entry.0 && p >= entry.1));
        self.entries.push(entry);
    }

    /// The smallest step worth trying before feasibility restoration (IPOPT's eq. 23).
    pub(crate) fn smallest_step(&self, current: &Current) -> f64 {
        let Current { theta, slope, .. } = *current;
        let bound = if slope < 0.0 {
            let mut b = GAMMA_THETA.min(GAMMA_PHI * theta / -slope);
            if theta <= self.theta_min {
                b = b.min(DELTA * theta.powf(S_THETA) / (-slope).powf(S_PHI));
            }
            b
        } else {
            GAMMA_THETA
        };
        (GAMMA_ALPHA * bound).max(1e-14)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_better_in_either_measure_is_accepted_and_a_dominated_one_refused() {
        let mut filter = Filter::new(1.0);
        let current = Current {
            theta: 0.5,
            phi: 10.0,
            slope: -1e-3,
        };
        assert_eq!(filter.accepts(&current, 1.0, 0.4, 11.0), Some(false));
        assert_eq!(filter.accepts(&current, 1.0, 0.6, 9.0), Some(false));
        assert_eq!(filter.accepts(&current, 1.0, 0.6, 11.0), None);
        filter.augment(&current);
        // The envelope of (0.5, 10) now refuses what is worse in both.
        assert!(!filter.admits(0.6, 10.5));
        assert!(filter.admits(0.4, 10.5));
    }

    #[test]
    fn a_nearly_feasible_descent_step_needs_armijo() {
        let filter = Filter::new(1.0);
        let current = Current {
            theta: 1e-9,
            phi: 1.0,
            slope: -1.0,
        };
        assert_eq!(filter.accepts(&current, 1.0, 1e-9, 0.5), Some(true));
        // Feasibility alone does not buy an f-type step: φ must fall.
        assert_eq!(filter.accepts(&current, 1.0, 0.0, 1.0), None);
    }
}
