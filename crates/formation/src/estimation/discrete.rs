//! The exact step of one follower's estimator over a control period with its
//! inputs frozen (docs/method.md §9): what a sampled-data agent integrates its
//! estimate `(ξ_i, v̂_i)` by, instead of explicit Euler.
//!
//! Over a period the agent holds what it heard as last heard: its sources'
//! speeds `v̂_j`, `v_0` as sent, their poses moving along the arc their rates
//! describe (as its extrapolation assumes). With `d_i = Σ_{j∈F_i} a_ij + a_i0`
//! the total weight of its fresh sources, eqs. 15–18 (docs/method.md §6) read
//!
//! - speed: `e_iv = d_i (v̂_i − v̄_i)`, `v̄_i` the weighted mean of the speeds
//!   heard, so `z = v̂_i − v̄_i` obeys `ż = −a z − β sgn_ε(d_i z)`, `a = α d_i`;
//! - pose: `e_i = d_i (ξ_i − ξ̄_i)` (heading differences wrapped), and
//!   `ξ̇_i = −Ξ_i (ξ_i − ξ̄_i) + r̄_i` with `r̄_i` the weighted mean of the rates
//!   heard.
//!
//! Both are solved in closed form ([`speed_gap`], [`pose_step`]): the step is
//! stable for every period, where Euler's is only for `P·α·d_i < 2`, and the
//! sign term does not chatter. Units: m, rad, s; speeds m/s, rates per second.

use crate::estimation::estimator::{
    LeaderEstimate, LeaderEstimateRate, SpeedGains, pose_rate, speed_rate,
};
use crate::model::arc::along_arc;
use crate::model::unicycle::{Pose, PoseRate};

/// What a follower heard at a tick, frozen over the period that follows: the
/// sums of eqs. 15–17 over its fresh sources and their total weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrozenInput {
    /// `e_i = Σ_j a_ij (ξ_i − ξ_j) + a_i0 (ξ_i − ξ_0)`, headings wrapped (eq. 15).
    pub pose_disagreement: PoseRate,
    /// `Σ_j a_ij ξ̇_j + a_i0 ξ̇_0`, the weighted sum of the rates heard.
    pub heard_rates: PoseRate,
    /// `e_iv = Σ_j a_ij (v̂_i − v̂_j) + a_i0 (v̂_i − v_0)` (eq. 17), m/s.
    pub speed_disagreement: f64,
    /// `d_i = Σ_j a_ij + a_i0`, positive.
    pub weight: f64,
}

impl FrozenInput {
    /// The rates of eqs. 16 and 18 at this instant: `ξ̇_i` (published; its
    /// heading part is `ω̂_i`) and `v̂_i'`.
    #[inline]
    pub fn rate(&self, xi: [f64; 3], gains: &SpeedGains) -> LeaderEstimateRate {
        LeaderEstimateRate {
            pose: pose_rate(xi, self.pose_disagreement, self.heard_rates, self.weight),
            speed: speed_rate(self.speed_disagreement, gains),
        }
    }

    /// `r̄_i = Σ_j a_ij ξ̇_j / d_i`: the weighted mean of the rates heard.
    #[inline]
    pub fn mean_rate(&self) -> PoseRate {
        let w = self.weight;
        let r = self.heard_rates;
        PoseRate::new(r.x / w, r.y / w, r.theta / w)
    }

    /// `(ξ_i, v̂_i)` after `dt` (s) of the frozen-input estimator, started at
    /// `own`: [`pose_step`] and [`speed_step`].
    #[inline]
    pub fn step(
        &self,
        own: &LeaderEstimate,
        xi: [f64; 3],
        gains: &SpeedGains,
        dt: f64,
    ) -> LeaderEstimate {
        LeaderEstimate {
            pose: pose_step(
                own.pose,
                self.pose_disagreement,
                self.heard_rates,
                self.weight,
                xi,
                dt,
            ),
            speed: speed_step(own.speed, self.speed_disagreement, self.weight, gains, dt),
        }
    }
}

/// `z(dt)` for `ż = −a z − β sgn_ε(d z)` from `z(0) = z0`, with `d = weight`,
/// `a = α d` (1/s), `β` (m/s²) and `ε` the boundary-layer width of the sign
/// (docs/method.md §9). In terms of `z` the layer is `|z| ≤ w = ε/d`.
///
/// - Outside it (`|z| > w`): `|z|(t) = (|z0| + β/a) e^{−a t} − β/a`, the sign of
///   `z0` kept, until `|z| = w` at `t_w = ln((|z0| + β/a)/(w + β/a))/a`
///   (`(|z0| − w)/β` when `a = 0`).
/// - Inside it (`ε > 0`): `ż = −(a + β/w) z`, an exponential decay.
/// - With `ε = 0` it stays at 0 once it reaches it (the Filippov sliding
///   solution: `sgn` takes the value that holds `z` at 0).
/// - With `β = 0`: `z(t) = z0 e^{−a t}`.
///
/// `z0` is returned unchanged when `weight` is not positive (nothing heard) or
/// `dt` is not positive. `|z|` never increases and never changes sign.
pub fn speed_gap(z0: f64, weight: f64, gains: &SpeedGains, dt: f64) -> f64 {
    if !(weight > 0.0 && dt > 0.0) || z0 == 0.0 || !z0.is_finite() {
        return z0;
    }
    let a = gains.alpha * weight;
    let beta = gains.beta.max(0.0);
    let w = if gains.sign_width > 0.0 {
        gains.sign_width / weight
    } else {
        0.0
    };
    let mut r = z0.abs();
    let mut t = dt;
    if beta > 0.0 && r > w {
        // Outside the layer: r(t) = r e^{−at} − β (1 − e^{−at})/a.
        let to_layer = if a > 0.0 {
            (a * (r - w) / (a * w + beta)).ln_1p() / a
        } else {
            (r - w) / beta
        };
        if t < to_layer {
            let decay = (-a * t).exp();
            let pushed = if a > 0.0 { -(-a * t).exp_m1() / a } else { t };
            return z0.signum() * (r * decay - beta * pushed).max(w);
        }
        if w == 0.0 {
            return 0.0;
        }
        r = w;
        t -= to_layer;
    }
    // Inside the layer (or without the sign term): an exponential decay.
    let rate = if beta > 0.0 { a + beta / w } else { a };
    z0.signum() * r * (-rate * t).exp()
}

/// `v̂_i` after `dt` of the frozen-input speed estimator (eqs. 17–18):
/// `v̂_i + z(dt) − z0` with `z0 = e_iv/d_i = v̂_i − v̄_i` and `z(dt)` from
/// [`speed_gap`]. Unchanged when `weight` (`d_i`) is not positive.
#[inline]
pub fn speed_step(own: f64, e: f64, weight: f64, gains: &SpeedGains, dt: f64) -> f64 {
    if weight.is_nan() || weight <= 0.0 {
        return own;
    }
    let z0 = e / weight;
    own + (speed_gap(z0, weight, gains, dt) - z0)
}

/// `ξ_i` after `dt` of the frozen-input pose estimator (eq. 16), given
/// `e = e_i`, `heard_rates = Σ a_ij ξ̇_j + a_i0 ξ̇_0` and `weight = d_i`:
///
/// `ξ_i(dt) = along_arc(ξ_i, r̄_i, dt) − (1 − e^{−Ξ_i dt}) ⊙ (ξ_i − ξ̄_i)`
///
/// with `r̄_i = heard_rates/d_i` and `ξ_i − ξ̄_i = e_i/d_i` (heading wrapped).
/// If the heard mean `ξ̄_i` moves along the arc of `r̄_i` — as the agent's
/// extrapolation of each source assumes — then `z = ξ_i − ξ̄_i` obeys
/// `ż = −Ξ_i z` exactly, so `z(dt) = e^{−Ξ_i dt} z(0)` and
/// `ξ_i(dt) = ξ̄_i(dt) + z(dt)`. [`along_arc`] moves a pose by a displacement
/// that depends only on the (world-frame) rate, not on the pose, so
/// `ξ̄_i(dt) + z(0) = along_arc(ξ_i, r̄_i, dt)`. Headings stay unwrapped.
/// Unchanged when `weight` is not positive.
#[inline]
pub fn pose_step(
    own: Pose,
    e: PoseRate,
    heard_rates: PoseRate,
    weight: f64,
    xi: [f64; 3],
    dt: f64,
) -> Pose {
    if weight.is_nan() || weight <= 0.0 {
        return own;
    }
    let mean_rate = PoseRate::new(
        heard_rates.x / weight,
        heard_rates.y / weight,
        heard_rates.theta / weight,
    );
    let moved = along_arc(own, mean_rate, dt);
    // (1 − e^{−ξ dt})·z, the part of the gap z closed over dt.
    let closed = |xi: f64, e: f64| -(-xi * dt).exp_m1() * (e / weight);
    Pose::new(
        moved.x - closed(xi[0], e.x),
        moved.y - closed(xi[1], e.y),
        moved.theta - closed(xi[2], e.theta),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::estimator::{pose_disagreement, smooth_sign};
    use crate::model::arc::turned;

    fn gains(alpha: f64, beta: f64, sign_width: f64) -> SpeedGains {
        SpeedGains {
            alpha,
            beta,
            sign_width,
        }
    }

    /// Classical RK4 of `ẏ = f(t, y)` over `[0, t]` in `steps` steps.
    fn rk4<const N: usize>(
        f: impl Fn(f64, [f64; N]) -> [f64; N],
        y0: [f64; N],
        t: f64,
        steps: usize,
    ) -> [f64; N] {
        let h = t / steps as f64;
        let add = |y: [f64; N], k: [f64; N], s: f64| std::array::from_fn(|c| y[c] + s * k[c]);
        let mut y = y0;
        for n in 0..steps {
            let t = n as f64 * h;
            let k1 = f(t, y);
            let k2 = f(t + h / 2.0, add(y, k1, h / 2.0));
            let k3 = f(t + h / 2.0, add(y, k2, h / 2.0));
            let k4 = f(t + h, add(y, k3, h));
            y = std::array::from_fn(|c| {
                y[c] + h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c])
            });
        }
        y
    }

    /// `ż = −α d z − β sgn_ε(d z)`, the speed law of eq. 18 in terms of `z`.
    fn speed_ode(z0: f64, d: f64, g: &SpeedGains, t: f64) -> f64 {
        let f =
            |_: f64, [z]: [f64; 1]| [-g.alpha * d * z - g.beta * smooth_sign(d * z, g.sign_width)];
        rk4(f, [z0], t, 200_000)[0]
    }

    /// With a boundary layer (`ε > 0`) the right-hand side is continuous: the
    /// closed form matches a fine RK4 outside the layer, inside it, and across
    /// its edge; so it does without the sign term.
    #[test]
    fn speed_gap_matches_rk4_with_a_layer_and_without_the_sign() {
        for (z0, d, g, t) in [
            // Outside the layer the whole time: |z| from 2 down to ≈ 0.26 > w.
            (2.0, 2.0, gains(1.0, 5.0, 0.2), 0.3),
            // Starts outside, crosses into the layer (w = 0.1) and decays in it.
            (-1.5, 2.0, gains(20.0, 5.0, 0.2), 0.1),
            (0.7, 1.0, gains(20.0, 5.0, 0.5), 0.2),
            // Starts inside the layer.
            (0.05, 2.0, gains(20.0, 5.0, 0.2), 0.1),
            (-0.05, 0.5, gains(3.0, 1.0, 0.1), 0.4),
            // β = 0: a plain exponential, whatever the layer.
            (1.2, 2.0, gains(20.0, 0.0, 0.0), 0.1),
            (-1.2, 1.5, gains(4.0, 0.0, 0.3), 0.25),
        ] {
            let want = speed_ode(z0, d, &g, t);
            let got = speed_gap(z0, d, &g, t);
            assert!(
                (got - want).abs() < 1e-9,
                "{z0}, {d}, {g:?}: {got} vs {want}"
            );
            assert!(got.abs() <= z0.abs() && got * z0 >= 0.0);
        }
        // β = 0 by hand.
        let got = speed_gap(1.2, 2.0, &gains(20.0, 0.0, 0.0), 0.1);
        assert!((got - 1.2 * (-4.0f64).exp()).abs() < 1e-15);
    }

    /// With the exact sign (`ε = 0`) the right-hand side jumps at 0, where
    /// RK4 would chatter: up to the crossing time `t0 = ln(1 + a|z0|/β)/a` the
    /// closed form matches RK4 (no jump on the way), from `t0` on it is 0.
    #[test]
    fn speed_gap_with_the_exact_sign_reaches_zero_and_stays() {
        for (z0, d, g) in [
            (1.0, 2.0, gains(20.0, 5.0, 0.0)),
            (-0.3, 1.0, gains(2.0, 1.0, 0.0)),
            (4.0, 0.5, gains(0.5, 3.0, 0.0)),
        ] {
            let a = g.alpha * d;
            let t0 = (1.0 + a * f64::abs(z0) / g.beta).ln() / a;
            for t in [0.25 * t0, 0.5 * t0, 0.99 * t0] {
                let want = speed_ode(z0, d, &g, t);
                let got = speed_gap(z0, d, &g, t);
                assert!((got - want).abs() < 1e-9, "t = {t}: {got} vs {want}");
            }
            for t in [t0 * (1.0 + 1e-9), 1.5 * t0, 10.0 * t0, 1e3] {
                assert_eq!(speed_gap(z0, d, &g, t), 0.0, "t = {t}");
            }
        }
        // Already at 0: it stays there.
        assert_eq!(speed_gap(0.0, 2.0, &gains(20.0, 5.0, 0.0), 0.1), 0.0);
    }

    /// Without a source or a step nothing moves; `speed_step` is `v̂ + Δz`.
    #[test]
    fn speed_step_moves_the_estimate_by_the_change_of_its_gap() {
        let g = gains(20.0, 5.0, 0.0);
        assert_eq!(speed_step(1.5, 0.7, 0.0, &g, 0.1), 1.5);
        assert_eq!(speed_step(1.5, 0.7, 2.0, &g, 0.0), 1.5);
        // v̂ = 3 against a mean of 2 (d = 2, e = 2): z from 1; a = 40, β/a = 1/8.
        let z = (1.0 + 0.125) * (-40.0f64 * 0.01).exp() - 0.125;
        assert!((speed_step(3.0, 2.0, 2.0, &g, 0.01) - (2.0 + z)).abs() < 1e-15);
        // Long enough to reach the mean: exactly the mean.
        assert_eq!(speed_step(3.0, 2.0, 2.0, &g, 0.1), 2.0);
    }

    /// A source mean that moves as [`along_arc`] says: position
    /// `p̄0 + t·turned(r̄, t/2)`, heading `θ̄0 + t·r̄_θ`, and its velocity.
    fn arc_mean(p0: Pose, r: PoseRate, t: f64) -> ([f64; 3], [f64; 3]) {
        let q = along_arc(p0, r, t);
        // d/dt [t·R(ωt/2) v] = R(ωt/2) v + (ωt/2)·R(ωt/2 + π/2) v.
        let c = turned(r, 0.5 * t);
        let half = 0.5 * r.theta * t;
        (
            [q.x, q.y, q.theta],
            [c.x - half * c.y, c.y + half * c.x, r.theta],
        )
    }

    /// The pose step against RK4 of `ξ̇ = −Ξ (ξ − ξ̄(t)) + ξ̄'(t)` with the
    /// heard mean `ξ̄` moving along the arc of `r̄`: to 1e-9 on a straight line
    /// and on a turn. Built from two sources whose headings straddle ±π, so
    /// that the wrapped difference matters.
    #[test]
    fn pose_step_matches_rk4_of_the_frozen_input_ode() {
        let xi = [1.0, 20.0, 3.0];
        let own = Pose::new(1.0, -2.0, 3.0);
        let sources = [
            (1.0, Pose::new(0.0, 0.5, -3.0)),
            (0.5, Pose::new(2.0, 1.0, 3.1)),
        ];
        for (turn, dt) in [(0.0, 0.1), (0.0, 0.5), (0.8, 0.1), (-1.5, 0.3)] {
            let rates = [
                PoseRate::new(1.0, 2.0, turn),
                PoseRate::new(0.4, -1.0, turn),
            ];
            let e = pose_disagreement(&own, sources, None);
            let weight = 1.5;
            let mut heard = PoseRate::default();
            for ((w, _), r) in sources.iter().zip(rates) {
                heard.x += w * r.x;
                heard.y += w * r.y;
                heard.theta += w * r.theta;
            }
            let mean_rate = PoseRate::new(heard.x / weight, heard.y / weight, heard.theta / weight);
            // ξ̄(0) = ξ_i − e_i/d_i: the weighted mean, headings taken next to ξ_i.
            let mean = Pose::new(
                own.x - e.x / weight,
                own.y - e.y / weight,
                own.theta - e.theta / weight,
            );
            let f = |t: f64, y: [f64; 3]| {
                let (m, dm) = arc_mean(mean, mean_rate, t);
                std::array::from_fn(|c| -xi[c] * (y[c] - m[c]) + dm[c])
            };
            let want = rk4(f, [own.x, own.y, own.theta], dt, 20_000);
            let got = pose_step(own, e, heard, weight, xi, dt);
            for (c, g) in [got.x, got.y, got.theta].into_iter().enumerate() {
                assert!(
                    (g - want[c]).abs() < 1e-9,
                    "turn {turn}, dt {dt}, {c}: {g} vs {}",
                    want[c]
                );
            }
            // The gap to the mean closed by exactly e^{−ξ dt}.
            let (m, _) = arc_mean(mean, mean_rate, dt);
            for (c, g) in [got.x, got.y, got.theta].into_iter().enumerate() {
                let z0 = [own.x - mean.x, own.y - mean.y, own.theta - mean.theta][c];
                assert!(((g - m[c]) - (-xi[c] * dt).exp() * z0).abs() < 1e-12);
            }
            // And the published rate is eq. 16's.
            let input = FrozenInput {
                pose_disagreement: e,
                heard_rates: heard,
                speed_disagreement: 0.0,
                weight,
            };
            let r = input.rate(xi, &gains(1.0, 1.0, 0.0)).pose;
            assert!((r.x - (mean_rate.x - xi[0] * e.x / weight)).abs() < 1e-12);
            assert!((r.theta - (mean_rate.theta - xi[2] * e.theta / weight)).abs() < 1e-12);
        }
        // No source: unchanged.
        assert_eq!(
            pose_step(
                own,
                PoseRate::default(),
                PoseRate::new(1.0, 1.0, 1.0),
                0.0,
                xi,
                0.1
            ),
            own
        );
    }

    /// On the exact circle of the mean rate (constant speed and turn rate)
    /// instead of along_arc's chord the step is off by at most
    /// `v·dt·(ω dt)²/24`, the arc step's own error.
    #[test]
    fn pose_step_on_a_circle_is_within_the_arc_steps_error() {
        let (v, w, dt) = (3.0, 0.5, 0.2);
        let own = Pose::new(0.5, 0.2, 0.1);
        let mean_rate = PoseRate::new(v, 0.0, w);
        // One source at the origin heading along x, weight 1.
        let e = pose_disagreement(&own, [(1.0, Pose::new(0.0, 0.0, 0.0))], None);
        let xi = [1.0, 2.0, 0.5];
        let circle = |t: f64| {
            let th = w * t;
            (
                [v / w * th.sin(), v / w * (1.0 - th.cos()), th],
                [v * th.cos(), v * th.sin(), w],
            )
        };
        let f = |t: f64, y: [f64; 3]| {
            let (m, dm) = circle(t);
            std::array::from_fn(|c| -xi[c] * (y[c] - m[c]) + dm[c])
        };
        let want = rk4(f, [own.x, own.y, own.theta], dt, 20_000);
        let got = pose_step(own, e, mean_rate, 1.0, xi, dt);
        let gap = ((got.x - want[0]).powi(2) + (got.y - want[1]).powi(2)).sqrt();
        let bound = v * dt * (w * dt).powi(2) / 24.0;
        assert!(
            gap <= bound * 1.0001 && gap > 0.5 * bound,
            "{gap} vs {bound}"
        );
        assert!((got.theta - want[2]).abs() < 1e-9);
    }
}
