//! The per-robot law (docs/method.md §3, §7): what one robot computes at one
//! instant from its own local inputs — the reference it tracks, its tracking
//! errors against it, and its command.
//!
//! The continuous-time closed loop, the sampled-data agents and a deployed
//! agent compute every robot's command here and nowhere else; they differ only
//! in the instant they evaluate it at (a sampled-data agent evaluates it for the
//! middle of the period its command is held over) and in how they integrate the
//! filter states (the loop integrates their rates, an agent steps them exactly).
//!
//! - The leader tracks the virtual reference robot (eqs. 10–13).
//! - Follower `i` tracks its formation point, computed from its own estimate of
//!   the leader (pose `ξ̂_i`, speed `v̂_i`, turn rate `ω̂_i`) and its offset `o_i`
//!   (docs/method.md §7), with the errors of eqs. 21–22.
//! - Both then apply their controller (eqs. 13, 24, 27–31).

use crate::control::formation_reference::{EstimatedLeader, HeadingRule, follower_reference};
use crate::control::shunting::Shunting;
use crate::control::tracking::{ControlOutput, Controller, FilterState, TrackingError};
use crate::model::unicycle::{Heading, Pose, Twist};

/// What a robot tracks at one instant: its errors against its reference, in its
/// own frame, and the reference's velocities `(v*, ω*)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracking {
    /// `(x̃, ỹ, θ̃)` against the reference.
    pub error: TrackingError,
    /// `(v*, ω*)`: the reference's speed (m/s) and turn rate (rad/s).
    pub reference: Twist,
}

impl Tracking {
    /// The leader at `pose` (heading vector `heading = h(θ_0)`) tracking the
    /// reference robot at `reference` (heading vector `reference_heading`)
    /// moving at `reference_twist = (v_r, ω_r)`.
    #[inline]
    pub fn leader(
        pose: &Pose,
        heading: Heading,
        reference: &Pose,
        reference_heading: Heading,
        reference_twist: Twist,
    ) -> Self {
        Self {
            error: TrackingError::in_frame(pose, heading, reference, reference_heading),
            reference: reference_twist,
        }
    }

    /// A follower at `pose` (heading vector `heading`) tracking its formation
    /// point: offset `offset` (m, leader's body frame) from its estimate of the
    /// leader `leader`, with the reference heading chosen by `rule`.
    ///
    /// ```
    /// use formation::control::formation_reference::{EstimatedLeader, HeadingRule};
    /// use formation::control::law::Tracking;
    /// use formation::model::unicycle::{Heading, Pose};
    /// // The estimated leader at the origin facing +x at 2 m/s; the follower's
    /// // point is 2 m behind it, and the follower stands 0.5 m short of it.
    /// let leader = EstimatedLeader::new(Pose::new(0.0, 0.0, 0.0), 2.0, 0.0);
    /// let t = Tracking::follower(&Pose::new(-2.5, 0.0, 0.0), Heading::of(0.0),
    ///     &leader, [-2.0, 0.0], HeadingRule::Leader);
    /// assert_eq!((t.error.x, t.error.y, t.error.theta), (-0.5, 0.0, 0.0));
    /// assert_eq!((t.reference.v, t.reference.omega), (2.0, 0.0));
    /// ```
    #[inline]
    pub fn follower(
        pose: &Pose,
        heading: Heading,
        leader: &EstimatedLeader,
        offset: [f64; 2],
        rule: HeadingRule,
    ) -> Self {
        let point = follower_reference(leader, offset, rule);
        Self {
            error: TrackingError::in_frame(pose, heading, &point.pose, point.heading),
            reference: point.twist,
        }
    }

    /// The robot's command `(v, ω)` and its filters' rates, by `controller`
    /// with filter states `filter`.
    #[inline]
    pub fn command(
        &self,
        controller: &Controller,
        filter: FilterState,
        shunting: &Shunting,
    ) -> ControlOutput {
        controller.control(&self.error, self.reference, filter, shunting)
    }

    /// The filter states `dt` later with their inputs held at this instant's
    /// errors ([`Controller::advance_filters`]).
    #[inline]
    pub fn advance_filters(
        &self,
        controller: &Controller,
        shunting: &Shunting,
        filter: FilterState,
        dt: f64,
    ) -> FilterState {
        controller.advance_filters(shunting, filter, &self.error, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::tracking::Gains;
    use std::f64::consts::FRAC_PI_2;

    /// A follower north of its point, facing north, behind a leader estimate
    /// facing north: its along-track error is its distance ahead, by hand.
    #[test]
    fn follower_errors_and_command_by_hand() {
        // Leader estimate at (0, 10) facing north at 1 m/s, not turning; offset
        // 3 m behind: the point is (0, 7). The follower at (0, 8) is 1 m ahead.
        let north = Pose::new(0.0, 8.0, FRAC_PI_2);
        let t = Tracking::follower(
            &north,
            Heading::of(north.theta),
            &EstimatedLeader::new(Pose::new(0.0, 10.0, FRAC_PI_2), 1.0, 0.0),
            [-3.0, 0.0],
            HeadingRule::Leader,
        );
        assert!((t.error.x - 1.0).abs() < 1e-15 && t.error.y.abs() < 1e-15);
        assert_eq!(t.error.theta, 0.0);
        // Backstepping: v = v* cos 0 − k1·1 = 1 − 0.5; ω = 0.
        let c = Controller::Backstepping(Gains {
            k1: 0.5,
            k2: 1.0,
            k3: 1.0,
        });
        let out = t.command(&c, FilterState::default(), &Shunting::default());
        assert!((out.twist.v - 0.5).abs() < 1e-15 && out.twist.omega.abs() < 1e-15);
    }

    /// The leader's tracking is the error transform against the reference robot.
    #[test]
    fn leader_tracking_is_the_error_against_the_reference() {
        let (p, r) = (Pose::new(1.0, 2.0, 0.3), Pose::new(-1.0, 0.5, -0.2));
        let twist = Twist { v: 2.0, omega: 0.1 };
        let t = Tracking::leader(&p, Heading::of(p.theta), &r, Heading::of(r.theta), twist);
        assert_eq!(t.error, TrackingError::between(&p, &r));
        assert_eq!(t.reference, twist);
    }
}
