//! Angle conventions (docs/method.md §2).
//!
//! Headings are integrated as continuous, unwrapped values; every angle
//! *difference* is wrapped into `[−π, π)` with [`wrap`].

use std::f64::consts::{PI, TAU};

/// Wraps an angle into `[−π, π)`: `wrap(a) = ((a + π) mod 2π) − π` with a floored
/// modulo (docs/method.md §2).
///
/// ```
/// use formation::model::angle::wrap;
/// use std::f64::consts::PI;
/// assert_eq!(wrap(PI), -PI);
/// assert_eq!(wrap(-PI), -PI);
/// assert!((wrap(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
/// ```
#[inline]
pub fn wrap(a: f64) -> f64 {
    let shifted = a + PI;
    // `rem_euclid` is the identity on [0, 2π): skipping it there changes no bit.
    let turned = if (0.0..TAU).contains(&shifted) {
        shifted
    } else {
        shifted.rem_euclid(TAU)
    };
    turned - PI
}

/// `sinc(a) = sin(a)/a`, with `sinc(0) = 1` and the series `1 − a²/6` for
/// `|a| < 1e−8`, where it is exact to rounding (docs/method.md §2).
///
/// ```
/// use formation::model::angle::sinc;
/// assert_eq!(sinc(0.0), 1.0);
/// assert!((sinc(std::f64::consts::FRAC_PI_2) - 2.0 / std::f64::consts::PI).abs() < 1e-15);
/// ```
#[inline]
pub fn sinc(a: f64) -> f64 {
    sinc_given_sin(a, a.sin())
}

/// [`sinc`] when `sin a` is already known.
#[inline]
pub fn sinc_given_sin(a: f64, sin_a: f64) -> f64 {
    if a.abs() < 1e-8 {
        1.0 - a * a / 6.0
    } else {
        sin_a / a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn wrap_maps_the_boundaries_to_minus_pi() {
        assert_eq!(wrap(PI), -PI);
        assert_eq!(wrap(-PI), -PI);
        assert_eq!(wrap(0.0), 0.0);
        assert_eq!(wrap(3.0 * PI), -PI);
        // Just below π stays put.
        let below = PI - 1e-12;
        assert!((wrap(below) - below).abs() < 1e-15);
        assert!((wrap(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-15);
        assert!((wrap(7.0) - (7.0 - TAU)).abs() < 1e-15);
    }

    #[test]
    fn sinc_is_continuous_at_zero() {
        assert_eq!(sinc(0.0), 1.0);
        // Across the switch to the series the two branches agree to rounding.
        for a in [0.99e-8, 1.01e-8, -0.99e-8, -1.01e-8, 1e-5] {
            assert!(
                (sinc(a) - (1.0 - a * a / 6.0)).abs() <= f64::EPSILON,
                "a = {a}"
            );
        }
        assert!((sinc(1.0) - 1f64.sin()).abs() < 1e-16);
        assert!((sinc(-2.0) - 2f64.sin() / 2.0).abs() < 1e-16);
    }

    proptest! {
        #[test]
        fn wrap_is_the_floored_modulo_formula(a in -1e3f64..1e3) {
            prop_assert_eq!(wrap(a).to_bits(), ((a + PI).rem_euclid(TAU) - PI).to_bits());
        }

        #[test]
        fn wrap_lands_in_range_and_is_idempotent(a in -1e6f64..1e6) {
            let w = wrap(a);
            prop_assert!((-PI..PI).contains(&w));
            prop_assert_eq!(wrap(w), w);
            // a − w is a whole number of turns.
            let turns = (a - w) / TAU;
            prop_assert!((turns - turns.round()).abs() < 1e-9);
        }
    }
}
