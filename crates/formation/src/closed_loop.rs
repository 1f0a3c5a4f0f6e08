//! The closed loop: reference robot, leader, estimator and followers wired together
//! into one ODE (SPEC §9).
//!
//! # State layout
//! One flat vector, so that integrators work on plain slices:
//!
//! | slot | components |
//! |---|---|
//! | reference | `x_r, y_r, θ_r` |
//! | leader | `x_0, y_0, θ_0, s_x, s_θ` |
//! | follower `i` | `x_i, y_i, θ_i, s_x, s_θ, x̂_i, ŷ_i, θ̂_i, v̂_i` |
//!
//! Filter states stay 0 for robots that are not bioinspired; estimator states stay
//! constant in global-information mode.

use crate::estimator::{LeaderEstimate, LeaderEstimateRate, LeaderState, TeamEstimator};
use crate::formation_reference::{HeadingRule, follower_reference};
use crate::shunting::Shunting;
use crate::tracking::{Controller, FilterState, TrackingError};
use crate::unicycle::{Heading, Pose, PoseRate, Twist};

/// The virtual reference robot's velocity profiles `(v_r(t), ω_r(t))`.
pub trait VelocityProfile: Send + Sync {
    /// `(v_r, ω_r)` at time `t`.
    fn at(&self, t: f64) -> Twist;
}

impl<F: Fn(f64) -> Twist + Send + Sync> VelocityProfile for F {
    fn at(&self, t: f64) -> Twist {
        self(t)
    }
}

/// How followers learn the leader's state.
#[derive(Debug, Clone)]
pub enum Information {
    /// The distributed estimator of SPEC §6 over the communication graph.
    Distributed(Box<TeamEstimator>),
    /// The baseline: every follower knows the leader's true state.
    Global,
}

/// One follower's fixed parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowerParams {
    /// `o_i` in the leader's body frame, m.
    pub offset: [f64; 2],
    /// Backstepping or bioinspired.
    pub controller: Controller,
}

/// Offsets into the flat state vector.
pub mod layout {
    /// Components of the reference robot's slot.
    pub const REFERENCE: usize = 0;
    /// First component of the leader's slot.
    pub const LEADER: usize = 3;
    /// Components per follower.
    pub const FOLLOWER_LEN: usize = 9;
    /// Offset of the pose estimate inside a follower's slot.
    pub const ESTIMATE: usize = 5;

    /// First component of follower `i`'s slot (0-based `i`).
    #[inline]
    pub const fn follower(i: usize) -> usize {
        8 + FOLLOWER_LEN * i
    }

    /// State length for `n` followers.
    pub const fn len(n: usize) -> usize {
        follower(n)
    }

    /// `(robot, quantity)` of component `index`, for messages: robot `None` is the
    /// reference robot, `Some(0)` the leader, `Some(i)` follower `i` (1-based).
    pub fn describe(index: usize) -> (Option<usize>, &'static str) {
        const ROBOT: [&str; 5] = ["x", "y", "theta", "filter s_x", "filter s_theta"];
        const FOLLOWER: [&str; 9] = [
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
            0..=2 => (None, ROBOT[index]),
            3..=7 => (Some(0), ROBOT[index - LEADER]),
            _ => {
                let k = index - follower(0);
                (Some(k / FOLLOWER_LEN + 1), FOLLOWER[k % FOLLOWER_LEN])
            }
        }
    }
}

#[inline]
fn pose_at(y: &[f64], at: usize) -> Pose {
    Pose::new(y[at], y[at + 1], y[at + 2])
}

#[inline]
fn filter_at(y: &[f64], at: usize) -> FilterState {
    FilterState {
        x: y[at + 3],
        theta: y[at + 4],
    }
}

#[inline]
fn write_robot(dy: &mut [f64], at: usize, rate: PoseRate, filter: FilterState) {
    dy[at] = rate.x;
    dy[at + 1] = rate.y;
    dy[at + 2] = rate.theta;
    dy[at + 3] = filter.x;
    dy[at + 4] = filter.theta;
}

/// The commands of one evaluation, and the leader broadcast they imply.
#[derive(Debug, Clone, Default)]
pub struct Commands {
    /// `(v_r(t), ω_r(t))`
    pub reference: Twist,
    /// The leader's command `(v_0, ω_0)`.
    pub leader: Twist,
    /// `(ξ_0, ξ̇_0, v_0)`.
    pub leader_state: LeaderState,
    /// Each follower's command `(v_i, ω_i)`.
    pub followers: Vec<Twist>,
}

/// The closed-loop system with its scratch buffers (allocated once; an
/// evaluation allocates nothing).
pub struct ClosedLoop {
    profile: Box<dyn VelocityProfile>,
    leader: Controller,
    shunting: Shunting,
    followers: Vec<FollowerParams>,
    information: Information,
    heading: HeadingRule,
    /// The last `(t, (v_r, ω_r))`.
    profile_cache: Option<(f64, Twist)>,
    estimates: Vec<LeaderEstimate>,
    estimate_rates: Vec<LeaderEstimateRate>,
    commands: Commands,
}

impl ClosedLoop {
    /// The closed loop of a reference profile, a leader controller, followers and
    /// an information structure. A [`TeamEstimator`] must cover every follower.
    pub fn new(
        profile: Box<dyn VelocityProfile>,
        leader: Controller,
        shunting: Shunting,
        followers: Vec<FollowerParams>,
        information: Information,
        heading: HeadingRule,
    ) -> Self {
        let n = followers.len();
        Self {
            profile,
            leader,
            shunting,
            followers,
            information,
            heading,
            profile_cache: None,
            estimates: vec![LeaderEstimate::default(); n],
            estimate_rates: vec![LeaderEstimateRate::default(); n],
            commands: Commands {
                followers: vec![Twist::default(); n],
                ..Commands::default()
            },
        }
    }

    /// Number of followers.
    pub fn followers(&self) -> usize {
        self.followers.len()
    }

    /// Whether followers use the leader's true state.
    pub fn is_global(&self) -> bool {
        matches!(self.information, Information::Global)
    }

    /// The commands of the last [`evaluate`](Self::evaluate).
    pub fn commands(&self) -> &Commands {
        &self.commands
    }

    /// The follower parameters.
    pub fn follower_params(&self) -> &[FollowerParams] {
        &self.followers
    }

    /// The rate `dy = f(t, y)` of the closed loop (SPEC §9 steps 1–4); the commands
    /// are kept for [`commands`](Self::commands).
    pub fn evaluate(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        use layout::*;
        // 1. The reference and the leader.
        // RK4's two midpoint stages share their time: evaluate the profile once.
        let reference_twist = match self.profile_cache {
            Some((at, twist)) if at == t => twist,
            _ => {
                let twist = self.profile.at(t);
                self.profile_cache = Some((t, twist));
                twist
            }
        };
        let reference_pose = pose_at(y, REFERENCE);
        let leader_pose = pose_at(y, LEADER);
        let leader_heading = Heading::of(leader_pose.theta);
        let reference_heading = Heading::of(reference_pose.theta);
        let leader_error = TrackingError::in_frame(
            &leader_pose,
            leader_heading,
            &reference_pose,
            reference_heading,
        );
        let leader_out = self.leader.control(
            &leader_error,
            reference_twist,
            filter_at(y, LEADER),
            &self.shunting,
        );
        let leader_state = LeaderState {
            pose: leader_pose,
            rate: leader_heading.velocity(leader_out.twist),
            speed: leader_out.twist.v,
        };
        let reference_rate = reference_heading.velocity(reference_twist);
        dy[REFERENCE..REFERENCE + 3].copy_from_slice(&[
            reference_rate.x,
            reference_rate.y,
            reference_rate.theta,
        ]);
        write_robot(dy, LEADER, leader_state.rate, leader_out.filter_rate);

        // 2. The estimator.
        if let Information::Distributed(estimator) = &mut self.information {
            for (i, e) in self.estimates.iter_mut().enumerate() {
                let at = follower(i) + ESTIMATE;
                *e = LeaderEstimate {
                    pose: pose_at(y, at),
                    speed: y[at + 3],
                };
            }
            estimator.rates(&leader_state, &self.estimates, &mut self.estimate_rates);
        }

        // 3–4. Each follower's reference, command, kinematics and filters.
        let global = self.is_global();
        for (i, params) in self.followers.iter().enumerate() {
            let at = follower(i);
            let (estimate, speed, turn_rate, rate) = if global {
                (
                    leader_state.pose,
                    leader_state.speed,
                    leader_state.rate.theta,
                    LeaderEstimateRate::default(),
                )
            } else {
                let (e, r) = (self.estimates[i], self.estimate_rates[i]);
                (e.pose, e.speed, r.pose.theta, r)
            };
            let reference =
                follower_reference(&estimate, speed, turn_rate, params.offset, self.heading);
            let pose = pose_at(y, at);
            let heading = Heading::of(pose.theta);
            let error = TrackingError::in_frame(&pose, heading, &reference.pose, reference.heading);
            let out = params.controller.control(
                &error,
                reference.twist,
                filter_at(y, at),
                &self.shunting,
            );
            write_robot(dy, at, heading.velocity(out.twist), out.filter_rate);
            let e = at + ESTIMATE;
            dy[e..e + 4].copy_from_slice(&[rate.pose.x, rate.pose.y, rate.pose.theta, rate.speed]);
            self.commands.followers[i] = out.twist;
        }
        self.commands.reference = reference_twist;
        self.commands.leader = leader_out.twist;
        self.commands.leader_state = leader_state;
    }
}

/// A read-only view of the closed loop at one step: the state `y(t_k)` and the
/// commands of the evaluation at that state.
#[derive(Clone, Copy)]
pub struct Snapshot<'a> {
    /// Step index `k`.
    pub step: usize,
    /// `t_k = k·dt`, s.
    pub t: f64,
    /// `y(t_k)`.
    pub state: &'a [f64],
    /// The commands at `(t_k, y(t_k))`.
    pub commands: &'a Commands,
    /// Whether followers use the leader's true state.
    pub global: bool,
}

impl Snapshot<'_> {
    /// The reference robot's pose.
    pub fn reference_pose(&self) -> Pose {
        pose_at(self.state, layout::REFERENCE)
    }

    /// The leader's pose.
    pub fn leader_pose(&self) -> Pose {
        pose_at(self.state, layout::LEADER)
    }

    /// Number of followers.
    pub fn followers(&self) -> usize {
        self.commands.followers.len()
    }

    /// Follower `i`'s pose (0-based).
    pub fn follower_pose(&self, i: usize) -> Pose {
        pose_at(self.state, layout::follower(i))
    }

    /// Follower `i`'s estimate of the leader; the leader's true pose and speed in
    /// global-information mode.
    pub fn estimate(&self, i: usize) -> LeaderEstimate {
        if self.global {
            LeaderEstimate {
                pose: self.commands.leader_state.pose,
                speed: self.commands.leader_state.speed,
            }
        } else {
            let at = layout::follower(i) + layout::ESTIMATE;
            LeaderEstimate {
                pose: pose_at(self.state, at),
                speed: self.state[at + 3],
            }
        }
    }
}
