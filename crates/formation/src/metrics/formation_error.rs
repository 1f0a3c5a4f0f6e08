//! One follower's errors against the leader (docs/method.md §10): the distance
//! `ρ_i` to its formation point, its heading error, and its estimate's errors.
//! The metrics, the aggregate output rows and the report compute them here.

use crate::estimation::estimator::LeaderEstimate;
use crate::model::angle::wrap;
use crate::model::unicycle::{Heading, Pose};

/// Follower position error `ρ_i = ‖p_i − (p_0 + R(θ_0)·o_i)‖` (m) and heading
/// error `wrap(θ_i − θ_0)` (rad) of a follower at `pose` with formation offset
/// `offset`, against the leader at `leader` with heading vector `h(θ_0)`.
///
/// ```
/// use formation::metrics::formation_error::formation_error;
/// use formation::model::unicycle::{Heading, Pose};
/// // Leader at the origin facing +x; the follower's point is 2 m behind it.
/// let leader = Pose::new(0.0, 0.0, 0.0);
/// let (rho, theta) = formation_error(&Pose::new(-2.0, 3.0, 0.5), &leader, Heading::of(0.0), [-2.0, -1.0]);
/// assert_eq!((rho, theta), (4.0, 0.5));
/// ```
#[inline]
pub fn formation_error(
    pose: &Pose,
    leader: &Pose,
    leader_heading: Heading,
    offset: [f64; 2],
) -> (f64, f64) {
    let [fx, fy] = leader.body_to_world_with(leader_heading, offset);
    (
        pose.distance(&Pose::new(fx, fy, 0.0)),
        wrap(pose.theta - leader.theta),
    )
}

/// Every error of one follower at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FollowerErrors {
    /// `ρ_i`, m.
    pub position: f64,
    /// `wrap(θ_i − θ_0)`, rad.
    pub heading: f64,
    /// `‖(x̂_i, ŷ_i) − (x_0, y_0)‖`, m.
    pub estimate_position: f64,
    /// `|wrap(θ̂_i − θ_0)|`, rad.
    pub estimate_heading: f64,
    /// `|v̂_i − v_0|`, m/s.
    pub estimate_speed: f64,
}

impl FollowerErrors {
    /// The errors of a follower at `pose` with offset `offset` and estimate
    /// `estimate` (the leader's true state in global-information mode), against
    /// the leader at `leader` (heading vector `leader_heading`) commanding speed
    /// `leader_speed`.
    #[inline]
    pub fn of(
        pose: &Pose,
        offset: [f64; 2],
        estimate: &LeaderEstimate,
        leader: &Pose,
        leader_heading: Heading,
        leader_speed: f64,
    ) -> Self {
        let (position, heading) = formation_error(pose, leader, leader_heading, offset);
        Self {
            position,
            heading,
            estimate_position: estimate.pose.distance(leader),
            estimate_heading: wrap(estimate.pose.theta - leader.theta).abs(),
            estimate_speed: (estimate.speed - leader_speed).abs(),
        }
    }
}
