//! `sin θ` and `cos θ` of many angles at once (docs/method.md §2, §13).
//!
//! Every heading vector `h(θ) = (cos θ, sin θ)` of the crate is computed here,
//! by one kernel on SIMD lanes of two `f64` (`wide::f64x2`, one SSE2 register,
//! the width every x86-64 build has): a slice goes two angles at a time, one
//! angle alone through the same kernel, so both give the same bits.
//!
//! # The kernel
//! With `q = round(|θ|·2/π)` (ties to even) and the reduced angle
//! `r = |θ| − q·π/2 ∈ [−π/4, π/4]`, computed in three parts
//! `q·P₁ + q·P₂ + q·P₃ = q·π/2` (Cody–Waite; `P₁` has 26 significant bits, so
//! `q·P₁` is exact for `q < 2²⁷`):
//!
//! - `sin r ≈ r + r³·S(r²)` and `cos r ≈ 1 − r²/2 + r⁴·C(r²)`, with the degree-5
//!   minimax polynomials `S`, `C` of Cephes (as in Agner Fog's vector class
//!   library);
//! - the quadrant `q mod 4` swaps them and sets their signs, and `sin` takes the
//!   sign of `θ`.
//!
//! Fused multiply–adds are never used, so the result does not depend on the
//! instruction set the compiler targets.
//!
//! # Accuracy
//! For `|θ| ≤` [`KERNEL_RANGE`] (10⁸ rad) the kernel is within 2 ulp of the
//! correctly rounded value wherever the value is at least 10⁻³ in magnitude,
//! and within 2⁻⁵² absolutely everywhere (near the zeros of `sin` and `cos` the
//! three-part reduction's rounding, about `q·2⁻¹⁰⁶`, is what is left);
//! for `|θ| ≤ π/4`, within 1 ulp. Larger angles, infinities and NaN fall back
//! to the C library's `sin_cos` (exact reduction). The tests check these bounds
//! against it over the whole range.

use bytemuck::cast;
use wide::{f64x2, u64x2};

/// The largest `|θ|`, rad, the kernel computes; beyond it the C library does.
pub const KERNEL_RANGE: f64 = 1e8;

/// `2/π`.
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// `π/2 = P₁ + P₂ + P₃` to about 2⁻¹⁰⁶; `P₁` and `P₂` have trailing zero bits.
/// The constants are Cephes' decimals, as published.
#[allow(clippy::excessive_precision)]
const P1: f64 = 7.853981554508209228515625E-1 * 2.0;
#[allow(clippy::excessive_precision)]
const P2: f64 = 7.94662735614792836714E-9 * 2.0;
#[allow(clippy::excessive_precision)]
const P3: f64 = 3.06161699786838294307E-17 * 2.0;
/// `S(z)`, highest degree first: `sin r ≈ r + r³·S(r²)`.
#[allow(clippy::excessive_precision)]
const SIN: [f64; 6] = [
    1.58962301576546568060E-10,
    -2.50507477628578072866E-8,
    2.75573136213857245213E-6,
    -1.98412698295895385996E-4,
    8.33333333332211858878E-3,
    -1.66666666666666307295E-1,
];
/// `C(z)`, highest degree first: `cos r ≈ 1 − r²/2 + r⁴·C(r²)`.
#[allow(clippy::excessive_precision)]
const COS: [f64; 6] = [
    -1.13585365213876817300E-11,
    2.08757008419747316778E-9,
    -2.75573141792967388112E-7,
    2.48015872888517045348E-5,
    -1.38888888888730564116E-3,
    4.16666666666665929218E-2,
];
/// Adding `2⁵²` to `0 ≤ v < 2⁵¹` rounds `v` to an integer, held in the low
/// bits of the sum's significand.
const ROUNDER: f64 = 4_503_599_627_370_496.0;
const SIGN: u64 = 1 << 63;

/// Whether the kernel computes `θ` (false for NaN and infinities too).
#[inline(always)]
fn in_kernel_range(theta: f64) -> bool {
    theta.abs() <= KERNEL_RANGE
}

/// Horner's scheme for a polynomial with coefficients highest degree first.
#[inline(always)]
fn horner(z: f64x2, coefficients: &[f64; 6]) -> f64x2 {
    coefficients
        .iter()
        .fold(f64x2::ZERO, |acc, &c| acc * z + f64x2::splat(c))
}

/// `(sin θ, cos θ)` of two angles by the kernel, meaningful for
/// `|θ| ≤ KERNEL_RANGE`, and the lanes where that holds (all bits set).
#[inline(always)]
fn kernel(theta: [f64; 2]) -> ([f64; 2], [f64; 2], f64x2) {
    let theta = f64x2::from(theta);
    let a = theta.abs();
    let inside = a.simd_le(f64x2::splat(KERNEL_RANGE));
    let rounded = a * f64x2::splat(TWO_OVER_PI) + f64x2::splat(ROUNDER);
    let q: u64x2 = cast(rounded);
    let n = rounded - f64x2::splat(ROUNDER);
    let r = ((a - n * f64x2::splat(P1)) - n * f64x2::splat(P2)) - n * f64x2::splat(P3);
    let z = r * r;
    let s = r + r * z * horner(z, &SIN);
    let c = (f64x2::ONE - f64x2::HALF * z) + z * z * horner(z, &COS);
    // Odd quadrants swap sin and cos.
    let one = u64x2::splat(1);
    let swap = u64x2::ZERO - (q & one);
    let (s, c): (u64x2, u64x2) = (cast(s), cast(c));
    let sin = (c & swap) | (s & !swap);
    let cos = (s & swap) | (c & !swap);
    // sin is negative in quadrants 2, 3 (of |θ|) and odd in θ; cos is negative in
    // quadrants 1, 2.
    let two = u64x2::splat(2);
    let sin_sign = ((q & two) << 62) ^ (cast::<_, u64x2>(theta) & u64x2::splat(SIGN));
    let cos_sign = ((q + one) & two) << 62;
    (
        cast::<_, f64x2>(sin ^ sin_sign).to_array(),
        cast::<_, f64x2>(cos ^ cos_sign).to_array(),
        inside,
    )
}

/// `(sin θ, cos θ)` of one angle, with the bits [`sin_cos_of`] gives it.
///
/// ```
/// use formation::model::trig::sin_cos;
/// assert_eq!(sin_cos(0.0), (0.0, 1.0));
/// let (s, c) = sin_cos(std::f64::consts::FRAC_PI_6);
/// assert!((s - 0.5).abs() < 1e-16 && (c - 0.75f64.sqrt()).abs() < 2e-16);
/// ```
#[inline]
pub fn sin_cos(theta: f64) -> (f64, f64) {
    if in_kernel_range(theta) {
        let (s, c, _) = kernel([theta, 0.0]);
        (s[0], c[0])
    } else {
        theta.sin_cos()
    }
}

/// `sin[k] = sin θ[k]` and `cos[k] = cos θ[k]` for every `k`, two at a time.
///
/// # Panics
/// If the three slices differ in length.
pub fn sin_cos_of(theta: &[f64], sin: &mut [f64], cos: &mut [f64]) {
    assert!(
        theta.len() == sin.len() && theta.len() == cos.len(),
        "one sine and one cosine per angle"
    );
    let mut pairs = theta.chunks_exact(2);
    let mut sines = sin.chunks_exact_mut(2);
    let mut cosines = cos.chunks_exact_mut(2);
    let mut inside = f64x2::splat(f64::from_bits(u64::MAX));
    for ((t, s), c) in (&mut pairs).zip(&mut sines).zip(&mut cosines) {
        let (ts, tc, lanes) = kernel([t[0], t[1]]);
        s.copy_from_slice(&ts);
        c.copy_from_slice(&tc);
        inside &= lanes;
    }
    if let [last] = pairs.remainder() {
        let (ts, tc, lanes) = kernel([*last, 0.0]);
        sines.into_remainder()[0] = ts[0];
        cosines.into_remainder()[0] = tc[0];
        inside &= lanes;
    }
    if !inside.all() {
        for ((&t, s), c) in theta.iter().zip(sin).zip(cos) {
            if !in_kernel_range(t) {
                (*s, *c) = t.sin_cos();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

    /// The error of `got` against `exact` in units of the last place of `exact`.
    fn ulps(got: f64, exact: f64) -> f64 {
        if got == exact {
            return 0.0;
        }
        let ulp = f64::from_bits(exact.abs().to_bits() + 1) - exact.abs();
        (got - exact).abs() / ulp
    }

    /// The largest errors (ulp where `|value| ≥ 10⁻³`, absolute everywhere) of
    /// the slice kernel against the C library over `angles`; the one-angle
    /// function must give the same bits.
    fn errors(angles: &[f64]) -> (f64, f64) {
        let (mut sin, mut cos) = (vec![0.0; angles.len()], vec![0.0; angles.len()]);
        sin_cos_of(angles, &mut sin, &mut cos);
        let (mut ulp, mut absolute) = (0.0f64, 0.0f64);
        for (k, &t) in angles.iter().enumerate() {
            let (es, ec) = t.sin_cos();
            let one = sin_cos(t);
            assert_eq!(
                (one.0.to_bits(), one.1.to_bits()),
                (sin[k].to_bits(), cos[k].to_bits()),
                "one angle and a slice agree at {t}"
            );
            for (got, exact) in [(sin[k], es), (cos[k], ec)] {
                if exact.abs() >= 1e-3 {
                    ulp = ulp.max(ulps(got, exact));
                }
                absolute = absolute.max((got - exact).abs());
            }
        }
        (ulp, absolute)
    }

    fn uniform(range: f64, count: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..count)
            .map(|_| rng.random_range(-range..range))
            .collect()
    }

    #[test]
    fn within_one_ulp_on_the_reduced_range() {
        let angles = uniform(FRAC_PI_4, 200_000, 1);
        let (mut sin, mut cos) = (vec![0.0; angles.len()], vec![0.0; angles.len()]);
        sin_cos_of(&angles, &mut sin, &mut cos);
        for (k, &t) in angles.iter().enumerate() {
            let (es, ec) = t.sin_cos();
            assert!(ulps(sin[k], es) <= 1.0, "sin {t}: {} ulp", ulps(sin[k], es));
            assert!(ulps(cos[k], ec) <= 1.0, "cos {t}: {} ulp", ulps(cos[k], ec));
        }
    }

    /// 2 ulp and 2⁻⁵² over every magnitude of angle up to the kernel's range,
    /// and the C library's exact values beyond it.
    #[test]
    fn within_two_ulp_over_the_whole_range() {
        for (seed, range) in [10.0, 1e3, 1e5, 1e7, KERNEL_RANGE].into_iter().enumerate() {
            let (ulp, absolute) = errors(&uniform(range, 200_000, seed as u64));
            assert!(ulp <= 2.0, "|θ| < {range:e}: {ulp} ulp");
            assert!(absolute <= f64::EPSILON, "|θ| < {range:e}: {absolute:e}");
        }
        let beyond = uniform(1e300, 10_000, 7);
        let (mut sin, mut cos) = (vec![0.0; beyond.len()], vec![0.0; beyond.len()]);
        sin_cos_of(&beyond, &mut sin, &mut cos);
        for (k, &t) in beyond.iter().enumerate() {
            assert_eq!((sin[k], cos[k]), t.sin_cos());
        }
    }

    /// The hardest arguments of the reduction: the doubles nearest multiples
    /// of π/2, where `sin` or `cos` nearly vanishes.
    #[test]
    fn within_two_to_the_minus_52_next_to_multiples_of_a_right_angle() {
        let mut angles = Vec::new();
        for k in (1..60_000_000i64).step_by(997) {
            let x = k as f64 * FRAC_PI_2;
            for step in [-1i64, 0, 1] {
                angles.push(f64::from_bits((x.to_bits() as i64 + step) as u64));
            }
        }
        let (ulp, absolute) = errors(&angles);
        assert!(ulp <= 2.0, "{ulp} ulp");
        assert!(absolute <= f64::EPSILON, "{absolute:e}");
    }

    #[test]
    fn special_values() {
        for t in [0.0, -0.0, 5e-324, -1e-300, 1e-8] {
            let (s, c) = sin_cos(t);
            assert_eq!(s.to_bits(), t.to_bits(), "sin {t} = {t}, its sign kept");
            assert_eq!(c, 1.0);
        }
        for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(t);
            assert!(s.is_nan() && c.is_nan(), "{t}");
        }
        let (s, c) = sin_cos(-3.0 * FRAC_PI_4);
        assert!((s + 0.5f64.sqrt()).abs() <= 1.2e-16 && (c + 0.5f64.sqrt()).abs() <= 1.2e-16);
    }
}
