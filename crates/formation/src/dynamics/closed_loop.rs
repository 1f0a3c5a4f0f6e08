//! The closed loop: reference robot, leader, estimator and followers wired together
//! into one ODE (docs/method.md §8).
//!
//! The state vector's layout is [`crate::dynamics::layout`]'s.

use crate::control::formation_reference::{EstimatedLeader, HeadingRule};
use crate::control::law::Tracking;
use crate::control::shunting::Shunting;
use crate::control::tracking::{Controller, FilterState};
use crate::dynamics::bodies::{Bodies, TeamBodies};
use crate::dynamics::layout;
use crate::dynamics::safety::{TeamRobots, TeamSafety};
use crate::estimation::estimator::{Estimates, LeaderEstimate, LeaderState, TeamEstimator};
use crate::model::actuator::Actuation;
use crate::model::robot::Robot;
use crate::model::trig::sin_cos_of;
use crate::model::unicycle::{Heading, Pose, PoseRate, Twist};
use crate::team::parallel::{self, for_each_chunk};
use crate::team::per_follower::PerFollower;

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
    /// The distributed estimator of docs/method.md §6 over the communication graph.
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

/// The commands of one evaluation, and the leader broadcast they imply.
///
/// A robot moves at its command unless its body limits it: then `leader` and
/// `followers` hold the velocity it moves at, and `actuation` what its body
/// did with the controller's command at the step's first evaluation.
#[derive(Debug, Clone, Default)]
pub struct Commands {
    /// `(v_r(t), ω_r(t))`
    pub reference: Twist,
    /// The leader's velocity `(v_0, ω_0)`.
    pub leader: Twist,
    /// `(ξ_0, ξ̇_0, v_0)`.
    pub leader_state: LeaderState,
    /// Each follower's velocity `(v_i, ω_i)`.
    pub followers: Vec<Twist>,
    /// By team number (0 the leader): what each body did at the step's first
    /// evaluation, the controller's command among it. Empty when every robot
    /// is the ideal unicycle.
    pub actuation: Vec<Actuation>,
    /// By team number: each robot's controller command and the safety filter's
    /// command at its last sample. Empty without a safety filter.
    pub safety: Vec<SafeCommand>,
}

/// A robot's controller command and what the safety filter made of it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SafeCommand {
    /// The controller's command.
    pub nominal: Twist,
    /// The filtered command (what the robot's body is given).
    pub filtered: Twist,
    /// Whether the filter changed it.
    pub changed: bool,
}

/// The closed-loop system with its scratch buffers (allocated once; an
/// evaluation allocates nothing). Teams of [`parallel::PARALLEL_FROM`] followers
/// or more are evaluated over chunks of followers in parallel, with the same
/// result on any number of threads.
pub struct ClosedLoop {
    profile: Box<dyn VelocityProfile>,
    leader: Controller,
    shunting: Shunting,
    /// Each follower's `o_i`.
    offsets: Vec<[f64; 2]>,
    controllers: PerFollower<Controller>,
    information: Information,
    heading: HeadingRule,
    /// The last `(t, (v_r, ω_r))`.
    profile_cache: Option<(f64, Twist)>,
    bodies: Bodies,
    safety: Option<TeamSafety>,
    commands: Commands,
    /// Scratch of an evaluation: each follower's `sin θ_i`, `cos θ_i`,
    /// `sin θ̂_i`, `cos θ̂_i`, computed a chunk at a time in SIMD lanes.
    headings: [Vec<f64>; 4],
}

impl ClosedLoop {
    /// The closed loop of a reference profile, a leader controller, followers and
    /// an information structure. A [`TeamEstimator`] must cover every follower;
    /// `bodies` has one body per robot (leader first); `safety`, if given,
    /// filters every robot's command.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        profile: Box<dyn VelocityProfile>,
        leader: Controller,
        shunting: Shunting,
        followers: Vec<FollowerParams>,
        information: Information,
        heading: HeadingRule,
        bodies: Bodies,
        safety: Option<TeamSafety>,
    ) -> Self {
        let n = followers.len();
        let safe = match safety {
            Some(_) => vec![SafeCommand::default(); n + 1],
            None => Vec::new(),
        };
        let actuation = if bodies.is_ideal() {
            Vec::new()
        } else {
            vec![Actuation::default(); n + 1]
        };
        Self {
            profile,
            leader,
            shunting,
            offsets: followers.iter().map(|f| f.offset).collect(),
            controllers: PerFollower::new(followers.iter().map(|f| f.controller).collect()),
            information,
            heading,
            profile_cache: None,
            bodies,
            safety,
            commands: Commands {
                followers: vec![Twist::default(); n],
                actuation,
                safety: safe,
                ..Commands::default()
            },
            headings: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    /// Number of followers.
    pub fn followers(&self) -> usize {
        self.offsets.len()
    }

    /// Whether followers use the leader's true state.
    pub fn is_global(&self) -> bool {
        matches!(self.information, Information::Global)
    }

    /// The commands of the last [`evaluate`](Self::evaluate).
    pub fn commands(&self) -> &Commands {
        &self.commands
    }

    /// The team's bodies.
    pub fn bodies(&self) -> &Bodies {
        &self.bodies
    }

    /// The safety filter, if any.
    pub fn safety(&self) -> Option<&TeamSafety> {
        self.safety.as_ref()
    }

    /// The next evaluation is the first of a step: the bodies step at it, and
    /// the safety filter filters at it.
    pub fn begin_step(&mut self) {
        self.bodies.begin_step();
        if let Some(s) = &mut self.safety {
            s.begin_step();
        }
    }

    /// The rate `dy = f(t, y)` of the closed loop (docs/method.md §8, steps 1–4); the commands
    /// are kept for [`commands`](Self::commands).
    pub fn evaluate(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        use crate::dynamics::layout::*;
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
        let reference_pose = pose(y, REFERENCE);
        let leader_pose = pose(y, LEADER);
        let n = self.offsets.len();
        let filtering = match &mut self.safety {
            Some(s) => {
                let first = s.take_first();
                if first {
                    s.observe(n + 1, |k| robot_pose(y, n, Robot::numbered(k)));
                }
                Some(first)
            }
            None => None,
        };
        // Both heading vectors in one pair of lanes.
        let (mut sin, mut cos) = ([0.0; 2], [0.0; 2]);
        sin_cos_of(
            &[leader_pose.theta, reference_pose.theta],
            &mut sin,
            &mut cos,
        );
        let leader_heading = heading_at(&sin, &cos, 0);
        let reference_heading = heading_at(&sin, &cos, 1);
        let leader_out = Tracking::leader(
            &leader_pose,
            leader_heading,
            &reference_pose,
            reference_heading,
            reference_twist,
        )
        .command(&self.leader, filter(y, LEADER), &self.shunting);
        let leader_command = match (&mut self.safety, filtering) {
            (Some(s), Some(first)) => {
                if first {
                    s.filter_robot(0, &leader_pose, leader_out.twist, self.bodies.body(0));
                }
                self.commands.safety[0] = s.command(0);
                s.held(0)
            }
            _ => leader_out.twist,
        };
        let ideal = self.bodies.is_ideal();
        let leader_twist = if ideal {
            leader_command
        } else {
            let out = &mut self.commands.actuation[0];
            self.bodies.actuate(0, leader_command, out)
        };
        let leader_state = LeaderState {
            pose: leader_pose,
            rate: leader_heading.velocity(leader_twist),
            speed: leader_twist.v,
        };
        let reference_rate = reference_heading.velocity(reference_twist);
        dy[REFERENCE..REFERENCE + 3].copy_from_slice(&[
            reference_rate.x,
            reference_rate.y,
            reference_rate.theta,
        ]);
        write_robot(dy, LEADER, leader_state.rate, leader_out.filter_rate);
        self.commands.reference = reference_twist;
        self.commands.leader = leader_twist;
        self.commands.leader_state = leader_state;

        // 2. The estimator.
        let parallel = parallel::worth_it(n);
        let state = columns(y, n);
        let estimates = Estimates {
            x: state[ESTIMATE],
            y: state[YHAT],
            theta: state[THETAHAT],
            speed: state[VHAT],
        };
        if let Information::Distributed(estimator) = &mut self.information {
            estimator.solve(&leader_state, &estimates, parallel);
        }

        // 3–4. Each follower's reference, command, kinematics and filters.
        let Self {
            offsets,
            controllers,
            information,
            heading,
            shunting,
            commands,
            headings,
            ..
        } = self;
        let (offsets, controllers, information, heading, shunting) = (
            &*offsets,
            &*controllers,
            &*information,
            *heading,
            &*shunting,
        );
        let leader_estimate = EstimatedLeader {
            pose: leader_state.pose,
            heading: leader_heading,
            speed: leader_state.speed,
            turn_rate: leader_state.rate.theta,
        };
        let rates = columns_mut(dy, n);
        let [sin, cos, sin_hat, cos_hat] = headings;
        let scratch = [&mut sin[..], cos, sin_hat, cos_hat];
        for_each_chunk(
            (rates, (&mut commands.followers[..], scratch)),
            n,
            parallel,
            &|robots, (rate, (twists, [sin, cos, sin_hat, cos_hat])): FollowerParts| {
                let first = robots.start;
                sin_cos_of(&state[THETA][robots.clone()], sin, cos);
                if !matches!(information, Information::Global) {
                    sin_cos_of(&state[THETAHAT][robots.clone()], sin_hat, cos_hat);
                }
                for i in robots {
                    let k = i - first;
                    // ω̂_i: the leader's true ω_0 in global mode (docs/method.md §6).
                    let (leader, estimate_rate, speed_rate) = match information {
                        Information::Global => (leader_estimate, PoseRate::default(), 0.0),
                        Information::Distributed(e) => {
                            let rate = e.pose_rate(i);
                            let leader = EstimatedLeader {
                                pose: estimates.pose(i),
                                heading: heading_at(sin_hat, cos_hat, k),
                                speed: estimates.speed[i],
                                turn_rate: rate.theta,
                            };
                            (leader, rate, e.speed_rate(i, &leader_state, &estimates))
                        }
                    };
                    let pose = Pose::new(state[X][i], state[Y][i], state[THETA][i]);
                    let own = heading_at(sin, cos, k);
                    let filter = FilterState {
                        x: state[SX][i],
                        theta: state[STHETA][i],
                    };
                    let out = Tracking::follower(&pose, own, &leader, offsets[i], heading).command(
                        controllers.get(i),
                        filter,
                        shunting,
                    );
                    let v = own.velocity(out.twist);
                    for (c, value) in [
                        v.x,
                        v.y,
                        v.theta,
                        out.filter_rate.x,
                        out.filter_rate.theta,
                        estimate_rate.x,
                        estimate_rate.y,
                        estimate_rate.theta,
                        speed_rate,
                    ]
                    .into_iter()
                    .enumerate()
                    {
                        rate[c][k] = value;
                    }
                    twists[k] = out.twist;
                }
            },
        );
        if let Some(first) = filtering {
            self.filter_followers(first, ideal, y, dy);
        }
        if !ideal {
            self.move_followers_by_their_bodies(dy);
        }
        self.bodies.end_evaluation();
    }

    /// Each follower's command through the safety filter (docs/method.md §14)
    /// at the `first` evaluation of a step, else its command held since; its
    /// pose rate follows here for `ideal` bodies (others move it by their
    /// velocity next).
    fn filter_followers(&mut self, first: bool, ideal: bool, y: &[f64], dy: &mut [f64]) {
        use crate::dynamics::layout::*;
        let n = self.offsets.len();
        let Some(safety) = &mut self.safety else {
            return;
        };
        let (bodies, state) = (&self.bodies, columns(y, n));
        let [sin, cos, ..] = &self.headings;
        let [x, y, theta, ..] = columns_mut(dy, n);
        let Commands {
            followers,
            safety: commands,
            ..
        } = &mut self.commands;
        for_each_chunk(
            (
                [x, y, theta],
                (&mut followers[..], (&mut commands[1..], safety.robots(1))),
            ),
            n,
            parallel::worth_it(n),
            &|robots, ([x, y, theta], (twists, (commands, mut safety))): SafetyParts| {
                for (k, i) in robots.enumerate() {
                    if first {
                        let pose = Pose::new(state[X][i], state[Y][i], state[THETA][i]);
                        safety.filter_robot(k, &pose, twists[k], bodies.body(i + 1));
                    }
                    commands[k] = safety.command(k);
                    twists[k] = commands[k].filtered;
                    if ideal {
                        let rate = heading_at(sin, cos, i).velocity(twists[k]);
                        (x[k], y[k], theta[k]) = (rate.x, rate.y, rate.theta);
                    }
                }
            },
        );
    }

    /// Each follower's pose rate from the velocity its body moves it at under
    /// the command just computed (docs/method.md §1.3), in place of the
    /// command's; over chunks of followers in parallel for large teams.
    fn move_followers_by_their_bodies(&mut self, dy: &mut [f64]) {
        use crate::dynamics::layout::*;
        let n = self.offsets.len();
        let Commands {
            followers,
            actuation,
            ..
        } = &mut self.commands;
        let [sin, cos, ..] = &self.headings;
        let [x, y, theta, ..] = columns_mut(dy, n);
        for_each_chunk(
            (
                [x, y, theta],
                (
                    &mut followers[..],
                    (self.bodies.robots(1), &mut actuation[1..]),
                ),
            ),
            n,
            parallel::worth_it(n),
            &|robots, ([x, y, theta], (twists, (mut bodies, actuation))): BodyParts| {
                for (k, i) in robots.enumerate() {
                    let applied = bodies.actuate(k, twists[k], &mut actuation[k]);
                    let rate = heading_at(sin, cos, i).velocity(applied);
                    (x[k], y[k], theta[k]) = (rate.x, rate.y, rate.theta);
                    twists[k] = applied;
                }
            },
        );
    }
}

/// What a chunk of the safety filter's pass writes: its rows of the pose
/// rates, its followers' commands as filtered and as recorded, and their
/// filters' state.
type SafetyParts<'a> = (
    [&'a mut [f64]; 3],
    (&'a mut [Twist], (&'a mut [SafeCommand], TeamRobots<'a>)),
);

/// What a chunk of the bodies' pass writes: its rows of the pose rates, its
/// followers' velocities, their bodies and their records of actuation.
type BodyParts<'a> = (
    [&'a mut [f64]; 3],
    (&'a mut [Twist], (TeamBodies<'a>, &'a mut [Actuation])),
);

/// What a chunk of the follower loop writes: its rows of the nine rate
/// columns, its followers' commands, and its rows of the heading scratch.
type FollowerParts<'a> = (
    [&'a mut [f64]; layout::COMPONENTS],
    (&'a mut [Twist], [&'a mut [f64]; 4]),
);

/// Follower `i`'s heading vector `h(θ_i)` from the evaluation's scratch
/// columns of `sin θ_i` and `cos θ_i`.
#[inline]
fn heading_at(sin: &[f64], cos: &[f64], i: usize) -> Heading {
    Heading {
        cos: cos[i],
        sin: sin[i],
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
        layout::pose(self.state, layout::REFERENCE)
    }

    /// The leader's pose.
    pub fn leader_pose(&self) -> Pose {
        layout::pose(self.state, layout::LEADER)
    }

    /// Number of followers.
    pub fn followers(&self) -> usize {
        self.commands.followers.len()
    }

    /// Follower `i`'s pose (0-based).
    #[inline]
    pub fn follower_pose(&self, i: usize) -> Pose {
        layout::follower_pose(self.state, self.followers(), i)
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
            let n = self.followers();
            let at = |c| self.state[layout::at(n, c, i)];
            LeaderEstimate {
                pose: Pose::new(at(layout::ESTIMATE), at(layout::YHAT), at(layout::THETAHAT)),
                speed: at(layout::VHAT),
            }
        }
    }
}
