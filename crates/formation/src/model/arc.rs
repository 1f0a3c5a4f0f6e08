//! Motion at constant speed and turn rate over a short time (docs/method.md §1,
//! §9): what a sampled-data agent uses to bring a pose or a rate from the
//! instant it was measured to another.
//!
//! Headings stay unwrapped; every rate is `(ẋ, ẏ, θ̇)` in the world frame.

use crate::model::unicycle::{Pose, PoseRate};

/// `p + dt·r` component-wise (the heading stays unwrapped).
#[inline]
pub fn advanced(p: Pose, r: PoseRate, dt: f64) -> Pose {
    Pose::new(p.x + dt * r.x, p.y + dt * r.y, p.theta + dt * r.theta)
}

/// A rate `r = (ẋ, ẏ, θ̇)` of something turning at `θ̇`, `dt` later: its velocity
/// `(ẋ, ẏ)` rotated by `θ̇·dt` (constant speed and turn rate).
#[inline]
pub fn turned(r: PoseRate, dt: f64) -> PoseRate {
    let (s, c) = (r.theta * dt).sin_cos();
    PoseRate::new(c * r.x - s * r.y, s * r.x + c * r.y, r.theta)
}

/// `p` moved for `dt` along the arc of constant speed and turn rate that starts
/// with rate `r` (the midpoint rule on the arc: the chord direction is the
/// velocity turned half-way).
#[inline]
pub fn along_arc(p: Pose, r: PoseRate, dt: f64) -> Pose {
    advanced(p, turned(r, 0.5 * dt), dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    /// `turned` and `along_arc` on a unicycle at constant `v`, `ω`, whose pose
    /// is on the circle of radius `v/ω`: the rate turned by `ω·dt` is the
    /// circle's, and the arc step has the circle's heading and chord direction
    /// but the arc's length `v·dt` for the chord's `2(v/ω) sin(ω dt/2)`, so that
    /// it is within `v·dt·(ω dt)²/24` of the circle: to 1e-12 for a short step.
    #[test]
    fn turned_and_along_arc_follow_a_circle() {
        let (v, w, th0, x0, y0): (f64, f64, f64, f64, f64) = (1.5, -0.8, 2.0, 0.3, -1.2);
        let at = |t: f64| {
            let th = th0 + w * t;
            let pose = Pose::new(
                x0 + v / w * (th.sin() - th0.sin()),
                y0 - v / w * (th.cos() - th0.cos()),
                th,
            );
            (pose, PoseRate::new(v * th.cos(), v * th.sin(), w))
        };
        let (p0, r0) = at(0.0);
        let mut exact_steps = 0;
        for dt in [1e-5, 1e-4, 1e-3, 0.01, 0.1, 0.5, 2.0] {
            let (p, r) = at(dt);
            let t = turned(r0, dt);
            assert!(
                close(t.x, r.x, 1e-12) && close(t.y, r.y, 1e-12) && t.theta == w,
                "dt = {dt}: {t:?} vs {r:?}"
            );
            let q = along_arc(p0, r0, dt);
            assert!(close(q.theta, p.theta, 1e-12), "dt = {dt}");
            // Along the chord, stretched to the arc's length.
            let h = 0.5 * w * dt;
            let stretch = h / h.sin();
            let (cx, cy) = (p.x - p0.x, p.y - p0.y);
            assert!(
                close(q.x - p0.x, stretch * cx, 1e-12) && close(q.y - p0.y, stretch * cy, 1e-12),
                "dt = {dt}: {q:?} vs {p:?}"
            );
            let gap = q.distance(&p);
            assert!(close(gap, v * dt * (1.0 - h.sin() / h), 1e-12), "dt = {dt}");
            let bound = v * dt * (w * dt).powi(2) / 24.0;
            assert!(gap <= bound + 1e-15, "dt = {dt}: {gap} > {bound}");
            if bound < 1e-13 {
                assert!(
                    close(q.x, p.x, 1e-12) && close(q.y, p.y, 1e-12),
                    "dt = {dt}: {q:?} vs {p:?}"
                );
                exact_steps += 1;
            }
        }
        assert_eq!(exact_steps, 2);
        // Without a turn both are exactly Euler.
        let straight = PoseRate::new(0.7, -1.1, 0.0);
        let p = Pose::new(0.3, -1.2, 2.0);
        assert_eq!(turned(straight, 0.25), straight);
        assert_eq!(
            along_arc(p, straight, 0.25),
            Pose::new(p.x + 0.25 * 0.7, p.y + 0.25 * -1.1, 2.0)
        );
        assert_eq!(along_arc(p, straight, 0.25), advanced(p, straight, 0.25));
    }
}
