//! The flat state vector of a team (docs/method.md §8), and every accessor to
//! it: integrators, the closed loop, the sampled-data loop, metrics and outputs
//! read and write the state only through this module.
//!
//! One flat vector, so that integrators work on plain slices. The followers'
//! part is a structure of arrays: one column of `n` values per component, so that
//! a chunk of followers is a contiguous range of every column.
//!
//! | slots | components |
//! |---|---|
//! | `0…3` | the reference robot: `x_r, y_r, θ_r` |
//! | `3…8` | the leader: `x_0, y_0, θ_0, s_x, s_θ` |
//! | `8 + c·n + i` | component `c` of follower `i`: `x_i, y_i, θ_i, s_x, s_θ, x̂_i, ŷ_i, θ̂_i, v̂_i` |
//!
//! Filter states stay 0 for robots that are not bioinspired; estimator states stay
//! constant in global-information mode.

use crate::control::tracking::FilterState;
use crate::estimation::estimator::LeaderEstimate;
use crate::model::robot::Robot;
use crate::model::unicycle::{Pose, PoseRate};

/// Components of the reference robot's slot.
pub const REFERENCE: usize = 0;
/// First component of the leader's slot.
pub const LEADER: usize = 3;
/// First slot of the followers' columns.
pub const FOLLOWERS: usize = 8;
/// Components (columns) per follower.
pub const COMPONENTS: usize = 9;
/// Column of `x_i`.
pub const X: usize = 0;
/// Column of `y_i`.
pub const Y: usize = 1;
/// Column of `θ_i`.
pub const THETA: usize = 2;
/// Column of the filter state `s_x`.
pub const SX: usize = 3;
/// Column of the filter state `s_θ`.
pub const STHETA: usize = 4;
/// Column of `x̂_i`; `ŷ_i`, `θ̂_i`, `v̂_i` follow.
pub const ESTIMATE: usize = 5;
/// Column of `ŷ_i`.
pub const YHAT: usize = 6;
/// Column of `θ̂_i`.
pub const THETAHAT: usize = 7;
/// Column of `v̂_i`.
pub const VHAT: usize = 8;

/// Slot of component `c` of follower `i` (0-based) in a team of `n`.
#[inline]
pub const fn at(n: usize, c: usize, i: usize) -> usize {
    FOLLOWERS + c * n + i
}

/// State length for `n` followers.
pub const fn len(n: usize) -> usize {
    FOLLOWERS + COMPONENTS * n
}

/// Length of the state's prefix that holds every pose: the reference's and
/// the leader's slots, then the followers' `x`, `y` and `θ` columns.
pub const fn poses_len(n: usize) -> usize {
    FOLLOWERS + (THETA + 1) * n
}

/// The followers' `x`, `y` and `θ` columns of a vector at least
/// [`poses_len`]`(n)` long.
pub fn pose_columns(y: &[f64], n: usize) -> [&[f64]; 3] {
    let mut c = y[FOLLOWERS..poses_len(n)].chunks_exact(n.max(1));
    std::array::from_fn(|_| c.next().unwrap_or(&[]))
}

/// [`pose_columns`], mutable.
pub fn pose_columns_mut(y: &mut [f64], n: usize) -> [&mut [f64]; 3] {
    let mut c = y[FOLLOWERS..poses_len(n)].chunks_exact_mut(n.max(1));
    std::array::from_fn(|_| c.next().unwrap_or_default())
}

/// The followers' columns of a state (or rate) vector of a team of `n`.
pub fn columns(y: &[f64], n: usize) -> [&[f64]; COMPONENTS] {
    split(&y[FOLLOWERS..len(n)], n)
}

/// The followers' columns, mutable.
pub fn columns_mut(y: &mut [f64], n: usize) -> [&mut [f64]; COMPONENTS] {
    split_mut(&mut y[FOLLOWERS..len(n)], n)
}

/// `COMPONENTS · n` values cut into their columns of `n`.
pub fn split(values: &[f64], n: usize) -> [&[f64]; COMPONENTS] {
    let mut c = values.chunks_exact(n.max(1));
    std::array::from_fn(|_| c.next().unwrap_or(&[]))
}

/// [`split`], mutable.
pub fn split_mut(values: &mut [f64], n: usize) -> [&mut [f64]; COMPONENTS] {
    let mut c = values.chunks_exact_mut(n.max(1));
    std::array::from_fn(|_| c.next().unwrap_or_default())
}

/// `(robot, quantity)` of component `index` in a team of `n`, for messages:
/// robot `None` is the reference robot, `Some(0)` the leader, `Some(i)`
/// follower `i` (1-based).
/// The robot and the quantity of component `index` in a team of `n`, for
/// messages.
pub fn describe(index: usize, n: usize) -> (Robot, &'static str) {
    const ROBOT: [&str; 5] = ["x", "y", "theta", "filter s_x", "filter s_theta"];
    const FOLLOWER: [&str; COMPONENTS] = [
        "x",
        "y",
        "theta",
        "filter s_x",
        "filter s_theta",
        "estimate x_hat",
        "estimate y_hat",
        "estimate theta_hat",
        "estimate v_hat",
    ];
    match index {
        0..=2 => (Robot::Reference, ROBOT[index]),
        3..=7 => (Robot::Leader, ROBOT[index - LEADER]),
        _ => {
            let k = index - FOLLOWERS;
            (Robot::Follower(k % n), FOLLOWER[k / n])
        }
    }
}

/// Follower `i`'s pose.
#[inline]
pub fn follower_pose(y: &[f64], n: usize, i: usize) -> Pose {
    Pose::new(y[at(n, X, i)], y[at(n, Y, i)], y[at(n, THETA, i)])
}

/// The pose in slots `at…at+3`.
#[inline]
pub fn pose(y: &[f64], at: usize) -> Pose {
    Pose::new(y[at], y[at + 1], y[at + 2])
}

/// The filter states of the robot whose slot starts at `at` (the leader's:
/// [`LEADER`]).
#[inline]
pub fn filter(y: &[f64], at: usize) -> FilterState {
    FilterState {
        x: y[at + 3],
        theta: y[at + 4],
    }
}

/// Writes a robot's pose rate and filter rates into its slot at `at`.
#[inline]
pub fn write_robot(dy: &mut [f64], at: usize, rate: PoseRate, filter: FilterState) {
    dy[at] = rate.x;
    dy[at + 1] = rate.y;
    dy[at + 2] = rate.theta;
    dy[at + 3] = filter.x;
    dy[at + 4] = filter.theta;
}

/// The reference robot's pose.
#[inline]
pub fn reference_pose(y: &[f64]) -> Pose {
    pose(y, REFERENCE)
}

/// The leader's pose.
#[inline]
pub fn leader_pose(y: &[f64]) -> Pose {
    pose(y, LEADER)
}

/// The pose of `robot` in a team of `n`.
#[inline]
pub fn robot_pose(y: &[f64], n: usize, robot: Robot) -> Pose {
    match robot {
        Robot::Reference => reference_pose(y),
        Robot::Leader => leader_pose(y),
        Robot::Follower(i) => follower_pose(y, n, i),
    }
}

/// Writes the leader agent's filter state `(s_x, s_θ)` into `state`, so that the
/// outputs of a sampled-data run show it as in the continuous mode.
pub fn mirror_leader(state: &mut [f64], filter: FilterState) {
    state[LEADER + 3] = filter.x;
    state[LEADER + 4] = filter.theta;
}

/// Writes follower `i`'s (0-based, of `n`) agent filter state and estimate into
/// `state`.
pub fn mirror_follower(
    state: &mut [f64],
    n: usize,
    i: usize,
    filter: FilterState,
    estimate: LeaderEstimate,
) {
    mirror_into_columns(&mut columns_mut(state, n), i, filter, estimate);
}

/// [`mirror_follower`] into the followers' columns (or a chunk of them, `i`
/// counted from the chunk's first follower).
pub fn mirror_into_columns(
    columns: &mut [&mut [f64]; COMPONENTS],
    i: usize,
    filter: FilterState,
    estimate: LeaderEstimate,
) {
    let e = estimate.pose;
    for (c, value) in [
        (SX, filter.x),
        (STHETA, filter.theta),
        (ESTIMATE, e.x),
        (YHAT, e.y),
        (THETAHAT, e.theta),
        (VHAT, estimate.speed),
    ] {
        columns[c][i] = value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every slot of a team of 3 is described once, in the documented order.
    #[test]
    fn slots_are_described_by_hand() {
        let n = 3;
        assert_eq!(len(n), 8 + 9 * 3);
        assert_eq!(describe(2, n), (Robot::Reference, "theta"));
        assert_eq!(describe(LEADER + 4, n), (Robot::Leader, "filter s_theta"));
        assert_eq!(at(n, VHAT, 1), 8 + 8 * 3 + 1);
        assert_eq!(
            describe(at(n, VHAT, 1), n),
            (Robot::Follower(1), "estimate v_hat")
        );
        assert_eq!(describe(at(n, X, 2), n), (Robot::Follower(2), "x"));
        let mut y = vec![0.0; len(n)];
        mirror_follower(
            &mut y,
            n,
            2,
            FilterState { x: 1.0, theta: 2.0 },
            LeaderEstimate {
                pose: Pose::new(3.0, 4.0, 5.0),
                speed: 6.0,
            },
        );
        let cols = columns(&y, n);
        let written: Vec<f64> = (SX..=VHAT).map(|c| cols[c][2]).collect();
        assert_eq!(written, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(y.iter().filter(|&&v| v != 0.0).count(), 6);
    }
}
