//! Run metrics (docs/method.md §10).
//!
//! [`Metrics`] is fed every step `k = 0…N` with the state at `t_k` and the commands
//! of the evaluation at that state, and the output rows for the minimum
//! separation; it keeps O(robots) memory whatever the duration.

pub mod distribution;
pub mod formation_error;
pub mod limits;
pub mod recovery;
pub mod safety;
pub mod separation;
pub mod summary;

pub use summary::{
    AgentReport, DeploymentSummary, EstimationSummary, FailureSummary, FollowerNetworkSummary,
    FollowerSummary, FormationSummary, LatencySummary, LeaderSummary, NetworkSummary,
    RobotDeployment, Summary,
};

use crate::dynamics::closed_loop::Snapshot;
use crate::metrics::formation_error::{FollowerErrors, formation_error};
use crate::metrics::recovery::Recoveries;
use crate::metrics::separation::ClosestPair;
use crate::metrics::summary::{FollowerDistribution, PER_FOLLOWER_LIST_UP_TO};
use crate::model::angle::wrap;
use crate::model::robot::Robot;
use crate::model::unicycle::{Heading, Twist};
use crate::team::parallel::{self, PerChunk, for_each_chunk};

/// Peak accelerations and extreme commands of one robot.
#[derive(Debug, Clone, Copy, Default)]
struct CommandStats {
    initial: Twist,
    previous: Twist,
    peak_linear: f64,
    peak_angular: f64,
    max_abs_v: f64,
    max_abs_omega: f64,
}

impl CommandStats {
    fn record(&mut self, step: usize, twist: Twist, dt: f64) {
        if step == 0 {
            self.initial = twist;
        } else {
            self.peak_linear = self.peak_linear.max((twist.v - self.previous.v).abs() / dt);
            self.peak_angular = self
                .peak_angular
                .max((twist.omega - self.previous.omega).abs() / dt);
        }
        self.max_abs_v = self.max_abs_v.max(twist.v.abs());
        self.max_abs_omega = self.max_abs_omega.max(twist.omega.abs());
        self.previous = twist;
    }
}

/// One chunk's part of a step's formation error: `Σ ρ_i² + wrap(θ_i − θ_0)²` and
/// `max ρ_i`.
#[derive(Debug, Clone, Copy, Default)]
struct Partial {
    sum: f64,
    worst: f64,
}

/// Streaming accumulator of the metrics of docs/method.md §10. Each step costs `O(n)`, over
/// chunks of followers in parallel for large teams, with partial sums combined
/// in chunk order (the same bits on any number of threads); each output row's
/// minimum separation costs `O(n)` expected, through a uniform grid.
#[derive(Debug, Clone)]
pub struct Metrics {
    offsets: Vec<[f64; 2]>,
    dt: f64,
    settle: f64,
    last_step: usize,
    leader: CommandStats,
    leader_position_error: f64,
    leader_heading_error: f64,
    leader_max_position_error: f64,
    followers: Vec<CommandStats>,
    partials: Vec<Partial>,
    e: f64,
    max_e: f64,
    iae: f64,
    last_unsettled: Option<usize>,
    min_separation: Option<f64>,
    separation: ClosestPair,
    recoveries: Recoveries,
}

impl Metrics {
    /// An accumulator for followers with formation offsets `offsets` (in the
    /// leader's body frame, m), at step `dt`, with the settling threshold `settle`
    /// (m).
    pub fn new(offsets: Vec<[f64; 2]>, dt: f64, settle: f64) -> Self {
        let followers = offsets.len();
        Self {
            offsets,
            dt,
            settle,
            last_step: 0,
            leader: CommandStats::default(),
            leader_position_error: 0.0,
            leader_heading_error: 0.0,
            leader_max_position_error: 0.0,
            followers: vec![CommandStats::default(); followers],
            partials: vec![Partial::default(); parallel::chunks(followers)],
            e: 0.0,
            max_e: 0.0,
            iae: 0.0,
            last_unsettled: None,
            min_separation: None,
            separation: ClosestPair::new(followers + 1),
            recoveries: Recoveries::default(),
        }
    }

    /// The accumulator measuring, too, how the formation comes back after the
    /// network's faults ([`Recoveries`]).
    pub fn with_recoveries(mut self, recoveries: Recoveries) -> Self {
        self.recoveries = recoveries;
        self
    }

    /// The total formation error `E = √(Σ_i ρ_i² + wrap(θ_i − θ_0)²)` of the last
    /// recorded step.
    pub fn formation_error(&self) -> f64 {
        self.e
    }

    /// Records step `snapshot.step`; steps must come in order `0, 1, …`.
    pub fn record(&mut self, s: &Snapshot) {
        let k = s.step;
        let leader = s.leader_pose();
        let reference = s.reference_pose();
        self.leader.record(k, s.commands.leader, self.dt);
        self.leader_position_error = leader.distance(&reference);
        self.leader_heading_error = wrap(leader.theta - reference.theta).abs();
        self.leader_max_position_error = self
            .leader_max_position_error
            .max(self.leader_position_error);

        let heading = Heading::of(leader.theta);
        let n = self.followers.len();
        let (dt, offsets) = (self.dt, &self.offsets);
        for_each_chunk(
            (&mut self.followers[..], PerChunk(&mut self.partials)),
            n,
            parallel::worth_it(n),
            &|robots, (stats, partial): (&mut [CommandStats], PerChunk<Partial>)| {
                let mut p = Partial::default();
                for (i, stats) in robots.zip(stats) {
                    stats.record(k, s.commands.followers[i], dt);
                    let (rho, theta) =
                        formation_error(&s.follower_pose(i), &leader, heading, offsets[i]);
                    p.sum += rho * rho + theta * theta;
                    p.worst = p.worst.max(rho);
                }
                partial.0[0] = p;
            },
        );
        let (sum, worst) = self.partials.iter().fold((0.0, 0.0f64), |(sum, worst), p| {
            (sum + p.sum, worst.max(p.worst))
        });
        let e = sum.sqrt();
        if k == 0 {
            self.max_e = e;
        } else {
            self.iae += 0.5 * (self.e + e) * self.dt;
            self.max_e = self.max_e.max(e);
        }
        self.e = e;
        if worst > self.settle {
            self.last_unsettled = Some(k);
        }
        self.recoveries
            .record(k, k as f64 * self.dt, worst > self.settle);
        self.last_step = k;
    }

    /// Records an output row, for the minimum separation between robots.
    pub fn record_sample(&mut self, s: &Snapshot) {
        let n = s.followers();
        let position = |r: usize| {
            let p = if r == 0 {
                s.leader_pose()
            } else {
                s.follower_pose(r - 1)
            };
            [p.x, p.y]
        };
        if let Some(d) = self.separation.distance(n + 1, position) {
            self.min_separation = Some(self.min_separation.map_or(d, |m| m.min(d)));
        }
    }

    /// The summary, once the last step, `last`, has been recorded.
    pub fn summary(
        &self,
        last: &Snapshot,
        scenario: &str,
        duration: f64,
        global: bool,
        wall_time_s: f64,
    ) -> Summary {
        let n = self.followers.len();
        let leader = LeaderSummary {
            final_position_error: self.leader_position_error,
            final_heading_error: self.leader_heading_error,
            max_position_error: self.leader_max_position_error,
            peak_linear_accel: self.leader.peak_linear,
            peak_angular_accel: self.leader.peak_angular,
            initial_v: self.leader.initial.v,
            initial_omega: self.leader.initial.omega,
        };
        let has_followers = n > 0;
        let leader_pose = last.leader_pose();
        let heading = Heading::of(leader_pose.theta);
        let v0 = last.commands.leader.v;
        let errors = |i: usize| {
            FollowerErrors::of(
                &last.follower_pose(i),
                self.offsets[i],
                &last.estimate(i),
                &leader_pose,
                heading,
                v0,
            )
        };
        let (mut squares, mut worst) = (0.0, [0.0f64; 3]);
        for e in (0..n).map(errors) {
            squares += e.position * e.position;
            for (w, v) in
                worst
                    .iter_mut()
                    .zip([e.estimate_position, e.estimate_heading, e.estimate_speed])
            {
                *w = w.max(v);
            }
        }
        let formation = has_followers.then(|| FormationSummary {
            final_e: self.e,
            max_e: self.max_e,
            iae_e: self.iae,
            final_position_rms: (squares / n as f64).sqrt(),
            convergence_time: match self.last_unsettled {
                None => Some(0.0),
                Some(k) if k >= self.last_step => None,
                Some(k) => Some((k + 1) as f64 * self.dt),
            },
        });
        let estimation = (has_followers && !global).then(|| EstimationSummary {
            final_max_position_error: worst[0],
            final_max_heading_error: worst[1],
            final_max_speed_error: worst[2],
        });
        let follower = |i: usize| {
            let (c, e) = (&self.followers[i], errors(i));
            FollowerSummary {
                id: Robot::Follower(i).team_number(),
                final_position_error: e.position,
                final_heading_error: e.heading.abs(),
                final_estimation_error: if global { 0.0 } else { e.estimate_position },
                peak_linear_accel: c.peak_linear,
                peak_angular_accel: c.peak_angular,
                initial_v: c.initial.v,
                initial_omega: c.initial.omega,
                max_abs_v: c.max_abs_v,
                max_abs_omega: c.max_abs_omega,
                network: None,
            }
        };
        let listed = has_followers && n <= PER_FOLLOWER_LIST_UP_TO;
        let per_follower = listed.then(|| (0..n).map(follower).collect());
        let per_follower_distribution = if listed {
            None
        } else {
            FollowerDistribution::from_fn(n, follower)
        };
        Summary {
            scenario: scenario.to_owned(),
            duration,
            dt: self.dt,
            steps: self.last_step,
            followers: n,
            leader,
            formation,
            estimation,
            per_follower,
            per_follower_distribution,
            network: None,
            deployment: None,
            limits: None,
            safety: None,
            recovery: self.recoveries.summary(self.dt),
            min_separation: self.min_separation,
            wall_time_s,
        }
    }
}
