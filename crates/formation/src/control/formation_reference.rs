//! The follower's reference: its formation point, computed from its own estimate of
//! the leader (docs/method.md §7).
//!
//! Follower `i` holds an offset `o_i = (o_ix, o_iy)` in the leader's body frame
//! (x forward, y to the left). Its reference position is
//! `p_ir = ξ̂_i + R(θ̂_i)·o_i`, turning at `ω_ir = ω̂_i`. The formation point of an
//! estimated leader moving at `v̂_i` along `θ̂_i` and turning at `ω̂_i` moves at
//! `u_f = v̂_i − ω̂_i o_iy` along `θ̂_i` and `u_l = ω̂_i o_ix` to its left.

use crate::model::unicycle::{Heading, Pose, Twist};

/// How the follower's reference heading and speed are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HeadingRule {
    /// The paper's rule: `θ_ir = θ̂_i`, `v_ir = u_f`. In turns the sideways motion
    /// `u_l` of the formation point, which a unicycle at the leader's heading cannot
    /// follow, leaves a residual error.
    #[default]
    Leader,
    /// Head where the formation point moves: `θ_ir = θ̂_i + atan2(u_l, u_f)`,
    /// `v_ir = √(u_f² + u_l²)` (the rate of the `atan2` term is neglected in
    /// `ω_ir`).
    Path,
}

/// A reference pose with its velocities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// `(x_ir, y_ir, θ_ir)`
    pub pose: Pose,
    /// `h(θ_ir)`, computed along the way.
    pub heading: Heading,
    /// `(v_ir, ω_ir)`
    pub twist: Twist,
}

/// A follower's estimate of the leader, as its formation point needs it: pose
/// `ξ̂_i` with its heading vector `h(θ̂_i)`, speed `v̂_i` (m/s) and turn rate
/// `ω̂_i` (rad/s, the heading part of `ξ̇_i`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatedLeader {
    /// `ξ̂_i`
    pub pose: Pose,
    /// `h(θ̂_i)`
    pub heading: Heading,
    /// `v̂_i`, m/s
    pub speed: f64,
    /// `ω̂_i`, rad/s
    pub turn_rate: f64,
}

impl EstimatedLeader {
    /// The estimate at `pose` moving at `speed` and turning at `turn_rate`, its
    /// heading vector computed.
    #[inline]
    pub fn new(pose: Pose, speed: f64, turn_rate: f64) -> Self {
        Self {
            pose,
            heading: Heading::of(pose.theta),
            speed,
            turn_rate,
        }
    }
}

/// Follower `i`'s reference from its estimate of the leader and its offset.
///
/// ```
/// use formation::control::formation_reference::{follower_reference, EstimatedLeader, HeadingRule};
/// use formation::model::unicycle::Pose;
/// // Leader estimate at the origin facing +x, driving straight at 2 m/s.
/// let leader = EstimatedLeader::new(Pose::new(0.0, 0.0, 0.0), 2.0, 0.0);
/// let r = follower_reference(&leader, [-2.0, 2.0], HeadingRule::Leader);
/// assert_eq!((r.pose.x, r.pose.y, r.pose.theta), (-2.0, 2.0, 0.0));
/// assert_eq!((r.twist.v, r.twist.omega), (2.0, 0.0));
/// ```
#[inline]
pub fn follower_reference(
    leader: &EstimatedLeader,
    offset: [f64; 2],
    rule: HeadingRule,
) -> Reference {
    let EstimatedLeader {
        pose: estimate,
        heading: leader_heading,
        speed,
        turn_rate,
    } = *leader;
    let [x, y] = estimate.body_to_world_with(leader_heading, offset);
    let forward = speed - turn_rate * offset[1];
    let left = turn_rate * offset[0];
    let (theta, heading, v) = match rule {
        HeadingRule::Leader => (estimate.theta, leader_heading, forward),
        HeadingRule::Path => {
            let v = forward.hypot(left);
            // h(atan2(u_l, u_f)), with atan2(0, 0) = 0.
            let turn = if v > 0.0 {
                Heading {
                    cos: forward / v,
                    sin: left / v,
                }
            } else {
                Heading { cos: 1.0, sin: 0.0 }
            };
            (
                estimate.theta + left.atan2(forward),
                leader_heading.rotated_by(&turn),
                v,
            )
        }
    };
    Reference {
        pose: Pose::new(x, y, theta),
        heading,
        twist: Twist {
            v,
            omega: turn_rate,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn turning_leader_by_hand() {
        // Leader estimate at (1, 1) facing north, 3 m/s, turning left at 0.5 rad/s;
        // offset 2 m behind and 1 m to the left: u_f = 3 − 0.5·1 = 2.5, u_l = −1.
        let est = Pose::new(1.0, 1.0, FRAC_PI_2);
        let l = follower_reference(
            &EstimatedLeader::new(est, 3.0, 0.5),
            [-2.0, 1.0],
            HeadingRule::Leader,
        );
        assert!((l.pose.x - 0.0).abs() < 1e-15 && (l.pose.y - (-1.0)).abs() < 1e-15);
        assert_eq!(
            (l.pose.theta, l.twist.v, l.twist.omega),
            (FRAC_PI_2, 2.5, 0.5)
        );
        let p = follower_reference(
            &EstimatedLeader::new(est, 3.0, 0.5),
            [-2.0, 1.0],
            HeadingRule::Path,
        );
        assert_eq!((p.pose.x, p.pose.y), (l.pose.x, l.pose.y));
        assert!((p.pose.theta - (FRAC_PI_2 + (-1f64).atan2(2.5))).abs() < 1e-15);
        assert!((p.twist.v - 7.25f64.sqrt()).abs() < 1e-15);
        // The heading vectors are those of the reference headings.
        for r in [l, p] {
            assert!((r.heading.cos - r.pose.theta.cos()).abs() < 1e-15);
            assert!((r.heading.sin - r.pose.theta.sin()).abs() < 1e-15);
        }
        assert_eq!(p.twist.omega, 0.5);
    }

    /// The path rule's velocity is the exact velocity of the formation point:
    /// compare with a finite difference of p_ir along the estimated leader's motion.
    #[test]
    fn path_rule_follows_the_formation_point() {
        let (v, w, o) = (2.0, 0.8, [-4.0, 1.5]);
        let at = |t: f64| {
            // A leader on a circle: θ = wt, position integrated in closed form.
            let th = 0.3 + w * t;
            let x = v / w * (th.sin() - 0.3f64.sin());
            let y = -v / w * (th.cos() - 0.3f64.cos());
            Pose::new(x, y, th)
        };
        let h = 1e-6;
        let (a, b) = (at(1.0 - h).body_to_world(o), at(1.0 + h).body_to_world(o));
        let (dx, dy) = ((b[0] - a[0]) / (2.0 * h), (b[1] - a[1]) / (2.0 * h));
        let r = follower_reference(&EstimatedLeader::new(at(1.0), v, w), o, HeadingRule::Path);
        assert!((r.twist.v - dx.hypot(dy)).abs() < 1e-6);
        assert!((r.pose.theta - dy.atan2(dx)).abs() < 1e-6);
    }
}
