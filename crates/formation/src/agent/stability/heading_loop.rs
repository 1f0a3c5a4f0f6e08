//! The sampled heading loop's stability margin (docs/method.md §9): one
//! robot's heading and cross-track errors under its controller, its command
//! computed for the middle of the period and held over it.
//!
//! About zero error at a reference moving straight at speed `v*` (the
//! along-track loop and the reference's turn rate left out, `sinc θ̃ ≈ 1`), the
//! errors of docs/method.md §3 evolve as `ỹ' = v* θ̃`, `θ̃' = u = ω − ω*`, with
//! `u = −k2 θ̃ − k3 v* ỹ` (backstepping) or `u = −k2 s − k3 v* ỹ` and the
//! linearised shunting filter `s' = −A s + B·k2 θ̃` (bioinspired; the filter's
//! gain is `B` for a positive input and `D` for a negative one, so with `B ≠ D`
//! it is not linear at 0 and the larger of the two is used).
//!
//! An agent ticks every `P`. At tick `k` it predicts its own errors half a
//! period ahead as if its last command `u_{k−1}` were still held, steps its
//! filter half a period for those mid-period errors, computes `u_k` from them,
//! and holds `u_k` over the whole period (its filter stepped a whole period for
//! the same errors). With `w_k = P u_{k−1}`, and `c = P/8` for a follower (its
//! pose predicted along the arc of its command) or `0` for the leader (by
//! Euler):
//!
//! ```text
//! θ̃_m = θ̃_k + w_k/2,   ỹ_m = ỹ_k + v* (P/2) θ̃_k + c v* w_k
//! s_m = e^{−AP/2} s_k + B k2 φ(P/2) θ̃_m,   s_{k+1} = e^{−AP} s_k + B k2 φ(P) θ̃_m
//! w_{k+1} = P u_k,   θ̃_{k+1} = θ̃_k + w_{k+1},   ỹ_{k+1} = ỹ_k + v* P θ̃_k + v* (P/2) w_{k+1}
//! ```
//!
//! (`φ(t) = (1 − e^{−At})/A`, `t` when `A = 0`): a linear map of
//! `(ỹ, θ̃, w[, s])` whose spectral radius is the margin. At `v* = 0` the
//! cross-track error is not controlled (a mode at exactly 1) and is left out.

use super::estimators::radius_of;
use crate::control::shunting::Shunting;
use crate::control::tracking::Controller;
use crate::dynamics::closed_loop::VelocityProfile;
use nalgebra::DMatrix;

/// How an agent predicts its own pose to the middle of the period.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MidPeriod {
    /// Along the arc of its last command (a follower's agent).
    AlongArc,
    /// By one Euler step of its last command (the leader's agent).
    Euler,
}

/// One robot's linearised sampled heading loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingLoop {
    /// `k2`, 1/s.
    pub k2: f64,
    /// `k3`, 1/m².
    pub k3: f64,
    /// `v*`, m/s.
    pub speed: f64,
    /// `(A, max(B, D))` of its shunting filters if it is bioinspired.
    pub filter: Option<(f64, f64)>,
    /// Its mid-period prediction.
    pub prediction: MidPeriod,
}

/// Periods at which [`HeadingLoop::longest_stable_period`] looks: from this, s…
const SCAN_FROM: f64 = 1e-4;
/// …up to this, s…
const SCAN_TO: f64 = 1e3;
/// …in steps of this ratio, then bisects the first crossing.
const SCAN_RATIO: f64 = 1.02;

impl HeadingLoop {
    /// The loop of a robot with `controller` tracking a reference at `speed`
    /// (m/s); `None` for the open loop, which has no feedback.
    pub fn new(
        controller: &Controller,
        shunting: &Shunting,
        speed: f64,
        prediction: MidPeriod,
    ) -> Option<Self> {
        let (g, filter) = match controller {
            Controller::Backstepping(g) => (g, None),
            Controller::Bioinspired(g) => (g, Some((shunting.a(), shunting.b().max(shunting.d())))),
            Controller::OpenLoop => return None,
        };
        Some(Self {
            k2: g.k2,
            k3: g.k3,
            speed: speed.abs(),
            filter,
            prediction,
        })
    }

    /// The map of one period `P` on `(ỹ, θ̃, w[, s])` (`ỹ` left out at
    /// `v* = 0`), row-major as a dense matrix.
    pub fn matrix(&self, period: f64) -> DMatrix<f64> {
        let (p, v) = (period, self.speed);
        let n = 3 + usize::from(self.filter.is_some());
        let unit = |k: usize| {
            let mut r = vec![0.0; n];
            r[k] = 1.0;
            r
        };
        let comb = |terms: &[(f64, &Vec<f64>)]| -> Vec<f64> {
            (0..n)
                .map(|c| terms.iter().map(|(a, r)| a * r[c]).sum())
                .collect()
        };
        let (y, theta, w) = (unit(0), unit(1), unit(2));
        let c = match self.prediction {
            MidPeriod::AlongArc => p / 8.0,
            MidPeriod::Euler => 0.0,
        };
        let theta_mid = comb(&[(1.0, &theta), (0.5, &w)]);
        let y_mid = comb(&[(1.0, &y), (v * p / 2.0, &theta), (c * v, &w)]);
        let (u, s_next) = match self.filter {
            None => (
                comb(&[(-self.k2, &theta_mid), (-self.k3 * v, &y_mid)]),
                None,
            ),
            Some((a, b)) => {
                let s = unit(3);
                let phi = |t: f64| if a > 0.0 { -(-a * t).exp_m1() / a } else { t };
                let s_mid = comb(&[
                    ((-a * p / 2.0).exp(), &s),
                    (b * self.k2 * phi(p / 2.0), &theta_mid),
                ]);
                let s_next = comb(&[((-a * p).exp(), &s), (b * self.k2 * phi(p), &theta_mid)]);
                (
                    comb(&[(-self.k2, &s_mid), (-self.k3 * v, &y_mid)]),
                    Some(s_next),
                )
            }
        };
        let w_next = comb(&[(p, &u)]);
        let theta_next = comb(&[(1.0, &theta), (1.0, &w_next)]);
        let y_next = comb(&[(1.0, &y), (v * p, &theta), (v * p / 2.0, &w_next)]);
        let mut rows = vec![y_next, theta_next, w_next];
        rows.extend(s_next);
        let full = DMatrix::from_fn(n, n, |i, j| rows[i][j]);
        if v > 0.0 {
            full
        } else {
            full.remove_row(0).remove_column(0)
        }
    }

    /// The spectral radius of [`matrix`](Self::matrix): the loop is stable at
    /// `P` if it is below 1.
    pub fn radius(&self, period: f64) -> f64 {
        radius_of(&self.matrix(period).complex_eigenvalues())
    }

    /// The first period at which the loop stops being stable, s (scanned from
    /// 0.1 ms up to 1000 s in steps of 2 %, then bisected); `None` if it is
    /// stable throughout.
    pub fn longest_stable_period(&self) -> Option<f64> {
        let mut below = SCAN_FROM;
        if self.radius(below) >= 1.0 {
            return Some(below);
        }
        while below < SCAN_TO {
            let above = below * SCAN_RATIO;
            if self.radius(above) >= 1.0 {
                let (mut lo, mut hi) = (below, above);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if self.radius(mid) >= 1.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(hi);
            }
            below = above;
        }
        None
    }
}

/// The largest `|v(t)|` of `profile` at `t = 0, step, 2·step, …` up to
/// `duration` (both ends included), m/s.
pub fn largest_speed(profile: &impl VelocityProfile, duration: f64, step: f64) -> f64 {
    let samples = (duration / step).round().max(0.0) as usize;
    (0..=samples)
        .map(|k| profile.at((k as f64 * step).min(duration)).v.abs())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::tracking::Gains;
    use crate::model::unicycle::Twist;
    use nalgebra::{Complex, Matrix2, Matrix3};

    fn backstepping(k2: f64, k3: f64, speed: f64, prediction: MidPeriod) -> HeadingLoop {
        HeadingLoop::new(
            &Controller::Backstepping(Gains { k1: 1.0, k2, k3 }),
            &Shunting::default(),
            speed,
            prediction,
        )
        .unwrap()
    }

    /// With `k3 = 0` the heading loop is scalar: `P u_k = −g θ̃_k − (g/2) w_k`
    /// (`g = P k2`), so `(θ̃, w)` maps by `[[1 − g, −g/2], [−g, −g/2]]`, whose
    /// poles solve `λ² − (1 − 1.5 g) λ − g/2 = 0`: by Jury's test (`|−g/2| < 1`,
    /// `p(1) = g > 0`, `p(−1) = 2 − 2g > 0`) stable iff `g < 1`, with a pole at
    /// −1 at `g = 1`. `ỹ` then integrates `θ̃` without feedback: a pole at 1.
    #[test]
    fn without_cross_track_feedback_the_loop_is_scalar_and_stable_iff_p_k2_below_one() {
        let (k2, v) = (4.0, 2.0);
        let l = backstepping(k2, 0.0, v, MidPeriod::AlongArc);
        for g in [0.1, 0.5, 0.9, 0.999, 1.001, 1.2, 1.9] {
            let m = l.matrix(g / k2);
            let hand = Matrix2::new(1.0 - g, -g / 2.0, -g, -g / 2.0);
            let sub = m.view((1, 1), (2, 2));
            assert!((sub - hand).abs().max() < 1e-15, "g = {g}: {m}");
            // The roots of λ² − (1 − 1.5g)λ − g/2.
            let (b, c) = (-(1.0 - 1.5 * g), -g / 2.0);
            let disc = (b * b - 4.0 * c).sqrt();
            let roots = [(-b + disc) / 2.0, (-b - disc) / 2.0];
            let mut got: Vec<Complex<f64>> = m.complex_eigenvalues().iter().copied().collect();
            got.sort_by(|a, b| a.re.total_cmp(&b.re));
            let mut want = vec![roots[0], roots[1], 1.0];
            want.sort_by(f64::total_cmp);
            for (g_, w_) in got.iter().zip(&want) {
                assert!(
                    (g_.re - w_).abs() < 1e-12 && g_.im.abs() < 1e-12,
                    "g = {g}: {got:?} vs {want:?}"
                );
            }
            let pole = roots[0].abs().max(roots[1].abs());
            assert_eq!(pole < 1.0, g < 1.0, "g = {g}: {pole}");
        }
        let at_one = backstepping(k2, 0.0, v, MidPeriod::AlongArc).matrix(1.0 / k2);
        let mut re: Vec<f64> = at_one.complex_eigenvalues().iter().map(|l| l.re).collect();
        re.sort_by(f64::total_cmp);
        assert!((re[0] + 1.0).abs() < 1e-12 && (re[1] - 0.5).abs() < 1e-12);
    }

    /// For a short period the slowest pole is `e^{sP}` to first order, `s` the
    /// slowest pole of the continuous loop (`s² + k2 s + k3 v*² = 0` for
    /// backstepping; the eigenvalues of the linearised `(ỹ, θ̃, s)` system for
    /// bioinspired), whatever the prediction.
    #[test]
    fn a_short_period_recovers_the_continuous_loop() {
        let p = 1e-4;
        let (k2, k3, v) = (3.0, 5.0, 1.5);
        let continuous = Matrix2::new(0.0, v, -k3 * v, -k2);
        let s_max = continuous
            .complex_eigenvalues()
            .iter()
            .map(|s| s.re)
            .fold(f64::NEG_INFINITY, f64::max);
        for prediction in [MidPeriod::AlongArc, MidPeriod::Euler] {
            let r = backstepping(k2, k3, v, prediction).radius(p);
            assert!(
                (r - (s_max * p).exp()).abs() < 1e-6,
                "{r} vs {}",
                (s_max * p).exp()
            );
        }
        // Bioinspired, A = 1, B = D = 2: ỹ' = vθ̃, θ̃' = −k2 s − k3 v ỹ,
        // s' = −A s + B k2 θ̃.
        let shunting = Shunting::new(1.0, 2.0, 2.0).unwrap();
        let continuous = Matrix3::new(0.0, v, 0.0, -k3 * v, 0.0, -k2, 0.0, 2.0 * k2, -1.0);
        let s_max = continuous
            .complex_eigenvalues()
            .iter()
            .map(|s| s.re)
            .fold(f64::NEG_INFINITY, f64::max);
        let l = HeadingLoop::new(
            &Controller::Bioinspired(Gains { k1: 1.0, k2, k3 }),
            &shunting,
            v,
            MidPeriod::AlongArc,
        )
        .unwrap();
        assert_eq!(l.filter, Some((1.0, 2.0)));
        // The state's w = P u adds a pole near 0.
        let r = l.radius(p);
        assert!(
            (r - (s_max * p).exp()).abs() < 1e-6,
            "{r} vs {}",
            (s_max * p).exp()
        );
    }

    /// The longest stable period is where the radius crosses 1: `1/k2` with
    /// `k3 = 0`; with cross-track feedback, a period just below is stable and
    /// one just above is not. The open loop has none.
    #[test]
    fn the_longest_stable_period_is_where_the_radius_crosses_one() {
        // k3 = 0: ỹ's pole sits at 1, so the radius is ≥ 1 at every period;
        // with a small k3 the scalar loop's limit g = P k2 = 1 shows.
        let l = backstepping(4.0, 1e-3, 1.0, MidPeriod::AlongArc);
        let p = l.longest_stable_period().unwrap();
        assert!((p - 0.25).abs() < 2e-3, "{p}");
        for l in [
            backstepping(3.0, 5.0, 3.5, MidPeriod::AlongArc),
            backstepping(1.6, 2.0, 3.5, MidPeriod::Euler),
        ] {
            let p = l.longest_stable_period().unwrap();
            assert!(l.radius(0.99 * p) < 1.0 && l.radius(1.01 * p) >= 1.0, "{p}");
        }
        assert!(
            HeadingLoop::new(
                &Controller::OpenLoop,
                &Shunting::default(),
                1.0,
                MidPeriod::Euler
            )
            .is_none()
        );
        // Standing still: the cross-track mode is left out.
        let still = backstepping(4.0, 1.0, 0.0, MidPeriod::AlongArc);
        assert_eq!(still.matrix(0.1).nrows(), 2);
        assert!(still.radius(0.1) < 1.0);
    }

    struct Ramp;
    impl VelocityProfile for Ramp {
        fn at(&self, t: f64) -> Twist {
            Twist {
                v: 1.0 - t,
                omega: 0.0,
            }
        }
    }

    #[test]
    fn largest_speed_samples_both_ends() {
        assert_eq!(largest_speed(&Ramp, 3.0, 0.5), 2.0);
        assert_eq!(largest_speed(&Ramp, 0.5, 0.5), 1.0);
    }
}
