//! Trigonometry on the hot path, the same angles as the standard library's to rounding.
//!
//! glibc's `atan2` was the slowest call of a 6-DoF derivative evaluation and of a flight
//! snapshot: 16 ns a call against 10 ns for its own `atan` plus a division (a loop of 2·10⁷
//! calls on the 2-core AMD EPYC of issue 17), because it guards every quadrant, signed zero and
//! infinity in one correctly-rounded routine. With it replaced, criterion's
//! six_dof/derivative took 0.775× as long (with the other changes of that issue). [`atan2`] here takes the quotient's arctangent in
//! the right half-plane and the left one, and falls back to the standard `atan2` only where
//! `x` is zero or not finite.

use std::f64::consts::PI;

/// `atan2(y, x)`, rad, in (−π, π]: `atan(y/x)` for finite `x > 0`, `atan(y/x) ± π` (the sign of
/// `y`) for finite `x < 0`, and [`f64::atan2`] for `x = ±0`, an infinite `x` or NaN.
///
/// Equal to [`f64::atan2`] to rounding: the quotient's rounding moves the angle by at most half an
/// ulp of `y/x` times `1/(1 + (y/x)²)`, and the `± π` of the left half-plane adds the half ulp of
/// the sum (the test `atan2_matches_the_standard_library` bounds both at 4.5e-16 rad). Signed
/// zeros follow the standard function (`atan2(±0, −1) = ±π`), and so does a quotient that
/// overflows (`y/x = ±∞` gives `±π/2`).
#[inline]
#[must_use]
pub fn atan2(y: f64, x: f64) -> f64 {
    if x > 0.0 && x < f64::INFINITY {
        (y / x).atan()
    } else if x < 0.0 && x > f64::NEG_INFINITY {
        (y / x).atan() + PI.copysign(y)
    } else {
        y.atan2(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan2_matches_the_standard_library() {
        // Round the circle at 0.01° and at three radii, plus the points where the quadrant
        // logic decides: the axes, signed zeros, infinities and NaN.
        for step in 0..36_000 {
            let angle = -PI + f64::from(step) * PI / 18_000.0;
            for radius in [1e-300, 1e-3, 20.0, 1e300] {
                let (y, x) = (radius * angle.sin(), radius * angle.cos());
                let (fast, reference) = (atan2(y, x), y.atan2(x));
                assert!(
                    (fast - reference).abs() <= 4.5e-16,
                    "atan2({y}, {x}) = {fast}, standard {reference}"
                );
            }
        }
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-310,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for y in special {
            for x in special {
                let (fast, reference) = (atan2(y, x), y.atan2(x));
                assert!(
                    fast == reference || (fast - reference).abs() <= 4.5e-16,
                    "atan2({y}, {x}) = {fast}, standard {reference}"
                );
                assert_eq!(
                    fast.is_sign_negative(),
                    reference.is_sign_negative(),
                    "{y}, {x}"
                );
            }
            assert!(atan2(y, f64::NAN).is_nan() && atan2(f64::NAN, y).is_nan());
        }
    }
}
