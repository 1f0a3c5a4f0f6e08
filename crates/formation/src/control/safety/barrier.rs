//! Control barrier functions on a robot's look-ahead point (docs/method.md
//! §14.1–14.2), as half-planes of the filter's quadratic program.
//!
//! A unicycle at `(x, y, θ)` moving at `(v, ω)` moves the point `p = (x, y) +
//! l·h(θ)` a distance `l` ahead of it at
//!
//! `ṗ = v·h(θ) + l·ω·h⊥(θ)`, `h = (cos θ, sin θ)`, `h⊥ = (−sin θ, cos θ)`,
//!
//! an invertible map of `z = (v, l·ω)` for `l > 0`, so the point is a single
//! integrator `ṗ = u` with `u = R(θ)·z` and `‖u‖ = ‖z‖`. A constraint `c·u ≤ b` on
//! the point's velocity is the half-plane `(c·h, c·h⊥)·z ≤ b` of `z`.
//!
//! Each barrier `h_k(p) ≥ 0` asks, for a command held over the period `T` from
//! a sample at which `h_k` is known, that `ḣ_k ≥ −α(h_k)` with
//! `α(h) = min(γ·h³, h/T)` for `h ≥ 0` (the Robotarium's cubic, capped by what
//! one period can close) and `α(h) = h/T` for `h < 0` (back to the safe set within
//! one period).

use crate::control::safety::qp::HalfPlane;
use crate::model::unicycle::{Heading, Pose};

/// The class-K function `α(h)` of a barrier with gain `gamma` for commands held
/// over `period` (s).
///
/// ```
/// use formation::control::safety::barrier::alpha;
/// // γh³ while it is below h/T …
/// assert!((alpha(0.1, 100.0, 0.01) - 0.1).abs() < 1e-15);
/// // … h/T above, and below 0.
/// assert_eq!(alpha(1.0, 100.0, 0.01), 100.0);
/// assert_eq!(alpha(-0.5, 100.0, 0.01), -50.0);
/// ```
#[inline]
pub fn alpha(h: f64, gamma: f64, period: f64) -> f64 {
    let linear = h / period;
    if h < 0.0 {
        linear
    } else {
        (gamma * h * h * h).min(linear)
    }
}

/// A robot's look-ahead point and the map from its velocity to `z = (v, l·ω)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LookAhead {
    /// `p = (x, y) + l·h(θ)`, m.
    pub point: [f64; 2],
    heading: Heading,
}

impl LookAhead {
    /// The point `lookahead` (m) ahead of `pose`.
    #[inline]
    pub fn of(pose: &Pose, lookahead: f64) -> Self {
        let heading = Heading::of(pose.theta);
        Self {
            point: point_ahead(pose, heading, lookahead),
            heading,
        }
    }

    /// The point's velocity `u = v·h + (l·ω)·h⊥` for `z = (v, l·ω)`, m/s.
    #[inline]
    pub fn velocity(&self, z: [f64; 2]) -> [f64; 2] {
        let Heading { cos, sin } = self.heading;
        [z[0] * cos - z[1] * sin, z[0] * sin + z[1] * cos]
    }

    /// `z` for the point's velocity `u` (the inverse rotation).
    #[inline]
    pub fn command(&self, u: [f64; 2]) -> [f64; 2] {
        let Heading { cos, sin } = self.heading;
        [u[0] * cos + u[1] * sin, -u[0] * sin + u[1] * cos]
    }

    /// The half-plane of `z` that is `c·u ≤ b`; for `c = 0` (a point on a
    /// disc's centre) none if `b ≥ 0` and the empty one if not.
    #[inline]
    pub fn constraint(&self, c: [f64; 2], b: f64) -> Option<HalfPlane> {
        HalfPlane::or_empty(self.command(c), b)
    }
}

/// `(x, y) + l·h(θ)` of `pose` with `heading = h(θ)`.
#[inline]
pub fn point_ahead(pose: &Pose, heading: Heading, lookahead: f64) -> [f64; 2] {
    [
        pose.x + lookahead * heading.cos,
        pose.y + lookahead * heading.sin,
    ]
}

/// A round barrier around `center`: `h = ‖p − center‖² − radius²`, so `ḣ =
/// 2(p − center)·u`, and `ḣ ≥ −share·α(h)` is `−2(p − center)·u ≤ share·α(h)`.
///
/// A pair of robots uses it with the other robot's look-ahead point as
/// `center` and `share = ½`: each robot takes half of the pair's budget, so the
/// two constraints together give `ḣ_ij = 2(p_i − p_j)·(u_i − u_j) ≥ −α(h_ij)`
/// whatever the other robot's command. An obstacle uses `share = 1`.
#[inline]
pub fn disc(
    robot: &LookAhead,
    center: [f64; 2],
    radius: f64,
    share: f64,
    gamma: f64,
    period: f64,
) -> Option<HalfPlane> {
    let d = [robot.point[0] - center[0], robot.point[1] - center[1]];
    let h = d[0] * d[0] + d[1] * d[1] - radius * radius;
    robot.constraint([-2.0 * d[0], -2.0 * d[1]], share * alpha(h, gamma, period))
}

/// A wall: `h = n·p − offset ≥ 0` with unit inward normal `n`, so `ḣ = n·u`
/// and `ḣ ≥ −α(h)` is `−n·u ≤ α(h)`.
#[inline]
pub fn wall(
    robot: &LookAhead,
    normal: [f64; 2],
    offset: f64,
    gamma: f64,
    period: f64,
) -> Option<HalfPlane> {
    let h = normal[0] * robot.point[0] + normal[1] * robot.point[1] - offset;
    robot.constraint([-normal[0], -normal[1]], alpha(h, gamma, period))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// The map `z ↦ u` is the rotation by `θ`, and `command` inverts it.
    #[test]
    fn the_point_moves_at_the_rotated_command() {
        let robot = LookAhead::of(&Pose::new(1.0, 2.0, FRAC_PI_2), 0.1);
        assert!((robot.point[0] - 1.0).abs() < 1e-15 && (robot.point[1] - 2.1).abs() < 1e-15);
        // Facing north: v moves the point north, l·ω west.
        let u = robot.velocity([1.0, 0.5]);
        assert!((u[0] + 0.5).abs() < 1e-15 && (u[1] - 1.0).abs() < 1e-15);
        let z = robot.command(u);
        assert!((z[0] - 1.0).abs() < 1e-15 && (z[1] - 0.5).abs() < 1e-15);
    }

    /// The velocity of the point is the derivative of `p(θ(t), x(t), y(t))`
    /// along the unicycle's motion, by finite differences.
    #[test]
    fn the_map_is_the_derivative_of_the_point() {
        let (pose, l, v, omega, dt) = (Pose::new(0.3, -0.2, 0.7), 0.05, 0.8, -1.3, 1e-6);
        let at = |t: f64| {
            // Exact unicycle arc over t.
            let theta = pose.theta + omega * t;
            let x = pose.x + v / omega * (theta.sin() - pose.theta.sin());
            let y = pose.y - v / omega * (theta.cos() - pose.theta.cos());
            LookAhead::of(&Pose::new(x, y, theta), l).point
        };
        let (a, b) = (at(-dt), at(dt));
        let numeric = [(b[0] - a[0]) / (2.0 * dt), (b[1] - a[1]) / (2.0 * dt)];
        let u = LookAhead::of(&pose, l).velocity([v, l * omega]);
        assert!((numeric[0] - u[0]).abs() < 1e-8 && (numeric[1] - u[1]).abs() < 1e-8);
    }

    /// A robot east of an obstacle, facing it: `h = 2² − 1² = 3`, the
    /// constraint `−2·(2, 0)·u ≤ α(3)` is `v ≥ −α(3)/4`, by hand.
    #[test]
    fn disc_by_hand() {
        let robot = LookAhead::of(&Pose::new(2.0, 0.0, std::f64::consts::PI), 0.0);
        let (gamma, period) = (0.1, 1.0);
        let c = disc(&robot, [0.0, 0.0], 1.0, 1.0, gamma, period).unwrap();
        // Facing west: u = −v·x̂ + …, so −4·u_x = 4v ≤ 2.7: v ≤ 0.675.
        let bound = 0.1 * 27.0 / 4.0;
        assert!((c.a[0] - 1.0).abs() < 1e-12 && c.a[1].abs() < 1e-12);
        assert!((c.b - bound).abs() < 1e-12, "{c:?}");
    }

    /// A point on a disc's centre has broken its barrier and no command
    /// restores it at first order: the constraint is the empty one.
    #[test]
    fn a_point_on_the_centre_is_infeasible() {
        let robot = LookAhead::of(&Pose::new(0.0, 0.0, 0.0), 0.05);
        let c = disc(&robot, robot.point, 0.4, 0.5, 100.0, 0.01).unwrap();
        assert_eq!(c, HalfPlane::EMPTY);
    }
}
