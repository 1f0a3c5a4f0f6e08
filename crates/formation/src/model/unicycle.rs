//! The unicycle model (docs/method.md §1, paper eqs. 8–9).
//!
//! World frame: `x` east, `y` north, heading `θ` counter-clockwise from `x`, in
//! radians and unwrapped. A robot's body frame has `x` forward and `y` to its left.

use crate::model::angle::wrap;
use crate::model::trig;

/// A planar pose in the world frame: position in metres, heading in radians
/// (continuous, not wrapped).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// m
    pub x: f64,
    /// m
    pub y: f64,
    /// rad
    pub theta: f64,
}

/// The time derivative of a [`Pose`]: `(ẋ, ẏ, θ̇)` in m/s and rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PoseRate {
    /// m/s
    pub x: f64,
    /// m/s
    pub y: f64,
    /// rad/s
    pub theta: f64,
}

/// A unicycle's inputs: linear speed `v` (m/s) along its heading and angular
/// speed `ω` (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    /// m/s
    pub v: f64,
    /// rad/s
    pub omega: f64,
}

impl Pose {
    /// A pose from its three components.
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    /// `self − other` component-wise, with the heading difference wrapped into
    /// `[−π, π)` (the differences of docs/method.md §6).
    #[inline]
    pub fn difference(&self, other: &Pose) -> PoseRate {
        PoseRate {
            x: self.x - other.x,
            y: self.y - other.y,
            theta: wrap(self.theta - other.theta),
        }
    }

    /// Euclidean distance between the positions, m.
    #[inline]
    pub fn distance(&self, other: &Pose) -> f64 {
        let (dx, dy) = (self.x - other.x, self.y - other.y);
        (dx * dx + dy * dy).sqrt()
    }

    /// The world position of a point given in this pose's body frame:
    /// `p + R(θ)·o` (docs/method.md §7, §10).
    #[inline]
    pub fn body_to_world(&self, offset: [f64; 2]) -> [f64; 2] {
        self.body_to_world_with(Heading::of(self.theta), offset)
    }

    /// [`body_to_world`](Self::body_to_world) when this pose's heading vector is
    /// already known.
    #[inline]
    pub fn body_to_world_with(&self, heading: Heading, offset: [f64; 2]) -> [f64; 2] {
        let Heading { cos: c, sin: s } = heading;
        [
            self.x + offset[0] * c - offset[1] * s,
            self.y + offset[0] * s + offset[1] * c,
        ]
    }
}

impl PoseRate {
    /// A rate from its three components.
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }
}

/// The unit heading vector `h(θ) = (cos θ, sin θ)`: computed once per robot and
/// evaluation, shared by its tracking errors and its kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heading {
    /// `cos θ`
    pub cos: f64,
    /// `sin θ`
    pub sin: f64,
}

impl Heading {
    /// `h(θ)`, by [`trig::sin_cos`].
    #[inline]
    pub fn of(theta: f64) -> Self {
        let (sin, cos) = trig::sin_cos(theta);
        Self { cos, sin }
    }

    /// The heading `h(θ − θ*)` of this heading relative to `reference` = `h(θ*)`,
    /// by the angle-difference identities (no trigonometric call).
    #[inline]
    pub fn relative_to(&self, reference: &Heading) -> Heading {
        Heading {
            cos: self.cos * reference.cos + self.sin * reference.sin,
            sin: self.sin * reference.cos - self.cos * reference.sin,
        }
    }

    /// This heading turned by `turn` = `h(φ)`: `h(θ + φ)`, by the angle-sum
    /// identities.
    #[inline]
    pub fn rotated_by(&self, turn: &Heading) -> Heading {
        Heading {
            cos: self.cos * turn.cos - self.sin * turn.sin,
            sin: self.sin * turn.cos + self.cos * turn.sin,
        }
    }

    /// The unicycle kinematics of a robot with this heading: see [`kinematics`].
    #[inline]
    pub fn velocity(&self, twist: Twist) -> PoseRate {
        PoseRate {
            x: twist.v * self.cos,
            y: twist.v * self.sin,
            theta: twist.omega,
        }
    }
}

/// Unicycle kinematics (eqs. 8–9): `ẋ = v cos θ`, `ẏ = v sin θ`, `θ̇ = ω`.
///
/// ```
/// use formation::model::unicycle::{kinematics, Pose, Twist};
/// let rate = kinematics(&Pose::new(0.0, 0.0, 0.0), Twist { v: 2.0, omega: 0.5 });
/// assert_eq!((rate.x, rate.y, rate.theta), (2.0, 0.0, 0.5));
/// ```
#[inline]
pub fn kinematics(pose: &Pose, twist: Twist) -> PoseRate {
    Heading::of(pose.theta).velocity(twist)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn difference_wraps_only_the_heading() {
        let a = Pose::new(1.0, 2.0, PI - 0.1);
        let b = Pose::new(-1.0, 0.5, -PI + 0.1);
        let d = a.difference(&b);
        assert_eq!((d.x, d.y), (2.0, 1.5));
        assert!((d.theta - (-0.2)).abs() < 1e-12);
    }

    #[test]
    fn body_to_world_rotates_the_offset() {
        // Facing north, a point 2 m behind and 1 m to the left is at (−1, −2).
        let p = Pose::new(0.0, 0.0, FRAC_PI_2).body_to_world([-2.0, 1.0]);
        assert!((p[0] + 1.0).abs() < 1e-15 && (p[1] + 2.0).abs() < 1e-15);
    }

    #[test]
    fn heading_identities_match_the_angles() {
        let (a, b) = (2.5, -1.2);
        let (ha, hb) = (Heading::of(a), Heading::of(b));
        let d = ha.relative_to(&hb);
        let s = ha.rotated_by(&hb);
        assert!((d.cos - (a - b).cos()).abs() < 1e-15 && (d.sin - (a - b).sin()).abs() < 1e-15);
        assert!((s.cos - (a + b).cos()).abs() < 1e-15 && (s.sin - (a + b).sin()).abs() < 1e-15);
    }

    #[test]
    fn kinematics_moves_along_the_heading() {
        let r = kinematics(
            &Pose::new(0.0, 0.0, FRAC_PI_2),
            Twist {
                v: 3.0,
                omega: -1.0,
            },
        );
        assert!(r.x.abs() < 1e-15);
        assert_eq!((r.y, r.theta), (3.0, -1.0));
    }
}
