//! Run metrics (SPEC §10) and the run summary (SPEC §12).
//!
//! [`Metrics`] is fed every step `k = 0…N` with the state at `t_k` and the commands
//! of the evaluation at that state, and the output rows for the minimum
//! separation; it keeps O(robots) memory whatever the duration.

pub mod distribution;
pub mod formation_error;
pub mod separation;

use crate::dynamics::closed_loop::Snapshot;
use crate::metrics::distribution::{FollowerDistribution, PER_FOLLOWER_LIST_UP_TO};
use crate::metrics::formation_error::{FollowerErrors, formation_error};
use crate::metrics::separation::ClosestPair;
use crate::model::angle::wrap;
use crate::model::robot::Robot;
use crate::model::unicycle::{Heading, Twist};
use crate::team::parallel::{self, PerChunk, for_each_chunk};
use serde::{Deserialize, Serialize};

/// The leader's part of the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LeaderSummary {
    /// `‖p_0 − p_r‖` at `t_N`, m.
    pub final_position_error: f64,
    /// `|wrap(θ_0 − θ_r)|` at `t_N`, rad.
    pub final_heading_error: f64,
    /// Largest `‖p_0 − p_r‖` over all steps, m.
    pub max_position_error: f64,
    /// `max_k |v_k − v_{k−1}|/dt`, m/s².
    pub peak_linear_accel: f64,
    /// `max_k |ω_k − ω_{k−1}|/dt`, rad/s².
    pub peak_angular_accel: f64,
    /// `v` at `t = 0`, m/s.
    pub initial_v: f64,
    /// `ω` at `t = 0`, rad/s.
    pub initial_omega: f64,
}

/// The formation's part of the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FormationSummary {
    /// `E(t_N)`.
    #[serde(rename = "final_E")]
    pub final_e: f64,
    /// Largest `E` over all steps.
    #[serde(rename = "max_E")]
    pub max_e: f64,
    /// `∫E dt` by the trapezoidal rule over all steps.
    #[serde(rename = "iae_E")]
    pub iae_e: f64,
    /// `√(mean_i ρ_i²)` at `t_N`, m.
    pub final_position_rms: f64,
    /// The first `t_k` from which `max_i ρ_i ≤ settle` holds to the end; `None`
    /// (`null`) if it fails at `t_N`.
    pub convergence_time: Option<f64>,
}

/// The estimator's part of the summary (distributed mode only).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EstimationSummary {
    /// `max_i ‖(x̂_i, ŷ_i) − p_0‖` at `t_N`, m.
    pub final_max_position_error: f64,
    /// `max_i |wrap(θ̂_i − θ_0)|` at `t_N`, rad.
    pub final_max_heading_error: f64,
    /// `max_i |v̂_i − v_0|` at `t_N`, m/s.
    pub final_max_speed_error: f64,
}

/// One follower's part of the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowerSummary {
    /// Follower number, from 1.
    pub id: usize,
    /// `ρ_i(t_N)`, m.
    pub final_position_error: f64,
    /// `|wrap(θ_i − θ_0)|` at `t_N`, rad.
    pub final_heading_error: f64,
    /// `‖(x̂_i, ŷ_i) − p_0‖` at `t_N` (0 in global mode), m.
    pub final_estimation_error: f64,
    /// m/s²
    pub peak_linear_accel: f64,
    /// rad/s²
    pub peak_angular_accel: f64,
    /// m/s
    pub initial_v: f64,
    /// rad/s
    pub initial_omega: f64,
    /// Largest `|v_i|`, m/s.
    pub max_abs_v: f64,
    /// Largest `|ω_i|`, rad/s.
    pub max_abs_omega: f64,
    /// Its messages and paths to the leader (sampled-data runs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub network: Option<FollowerNetworkSummary>,
}

/// One follower's side of the network in a sampled-data run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowerNetworkSummary {
    /// Messages that reached it.
    pub messages_received: u64,
    /// Messages to it that the network lost (or that arrived after it failed).
    pub messages_lost: u64,
    /// Received messages that did not decode (dropped).
    pub undecodable: u64,
    /// Times a neighbour (or the leader) it listens to went stale.
    pub stale_events: u64,
    /// When it lost every path to the leader, s.
    pub path_lost_at: Vec<f64>,
    /// When it found a path again, s.
    pub path_regained_at: Vec<f64>,
    /// When it failed, if it did, s.
    pub failed_at: Option<f64>,
}

/// A robot's failure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailureSummary {
    /// 0 the leader, 1… the followers.
    pub robot: usize,
    /// s
    pub at: f64,
}

/// The network of a sampled-data run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NetworkSummary {
    /// Control period of the agents, s.
    pub period: f64,
    /// Copies of messages put on the network (one per receiver).
    pub messages_sent: u64,
    /// Copies delivered.
    pub messages_delivered: u64,
    /// Copies lost.
    pub messages_lost: u64,
    /// The robots that failed.
    pub failures: Vec<FailureSummary>,
}

/// The spread of message latencies, publish to receipt, ms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatencySummary {
    /// Messages measured.
    pub samples: u64,
    /// ms
    pub median_ms: f64,
    /// 99th percentile, ms.
    pub p99_ms: f64,
    /// ms
    pub max_ms: f64,
}

impl LatencySummary {
    /// The summary of `latencies` (s, any order; sorted in place), or `None` if
    /// there are none. Percentiles are nearest-rank: the `⌈p·m⌉`-th smallest
    /// of `m`.
    ///
    /// ```
    /// use formation::metrics::LatencySummary;
    /// let mut l: Vec<f64> = (1..=200).rev().map(|k| f64::from(k) * 1e-3).collect();
    /// let s = LatencySummary::of(&mut l).unwrap();
    /// assert_eq!((s.samples, s.median_ms, s.p99_ms, s.max_ms), (200, 100.0, 198.0, 200.0));
    /// ```
    pub fn of(latencies: &mut [f64]) -> Option<Self> {
        let m = latencies.len();
        if m == 0 {
            return None;
        }
        latencies.sort_by(f64::total_cmp);
        let rank = |p: f64| latencies[((p * m as f64).ceil() as usize).clamp(1, m) - 1];
        let ms = |s: f64| (s * 1e3 * 1e6).round() / 1e6;
        Some(Self {
            samples: m as u64,
            median_ms: ms(rank(0.5)),
            p99_ms: ms(rank(0.99)),
            max_ms: ms(latencies[m - 1]),
        })
    }
}

/// What one robot's agent process reported when its run ended.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct AgentReport {
    /// Control ticks it ran.
    pub ticks: u64,
    /// Messages from other agents that decoded.
    pub messages_received: u64,
    /// Byte strings on its keys that did not decode, or that named another robot
    /// or an unexpected kind (dropped).
    pub malformed: u64,
    /// Times a neighbour (or the leader) it listens to went stale.
    pub stale_events: u64,
    /// When it lost every path to the leader, s.
    pub path_lost_at: Vec<f64>,
    /// When it found a path again, s.
    pub path_regained_at: Vec<f64>,
    /// Messages from other agents that arrived after the tick that follows the
    /// one they were sent at (so were used a period or more late).
    pub late_messages: u64,
    /// The earliest tick such a message missed, s.
    pub first_late_at: Option<f64>,
    /// Its own messages and commands it could not publish.
    pub publish_errors: u64,
    /// Latency of the messages it received (poses and other agents').
    pub latency: Option<LatencySummary>,
}

/// One robot in a deployed run, as the world saw it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotDeployment {
    /// 0 the leader, 1… the followers.
    pub robot: usize,
    /// Commands that reached the world.
    pub commands_received: u64,
    /// Of these, commands that arrived after the end of the period they were
    /// for (applied late).
    pub late_commands: u64,
    /// Byte strings on its command key that did not decode or named another
    /// robot (dropped).
    pub malformed: u64,
    /// When the world found it silent (no command for the timeout) and held it
    /// at zero speed, s.
    pub silent_at: Vec<f64>,
    /// When its commands came back, s.
    pub resumed_at: Vec<f64>,
    /// Its agent's own report; `None` if the agent did not send one (it had
    /// stopped).
    pub agent: Option<AgentReport>,
}

/// A deployed run: a world process simulating the plant, one agent process
/// per robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeploymentSummary {
    /// Simulated seconds per wall-clock second.
    pub rate: f64,
    /// Control period of the agents, s.
    pub period: f64,
    /// Control periods of the run.
    pub periods: u64,
    /// Periods at whose end at least one running robot's command for it had not
    /// arrived.
    pub missed_periods: u64,
    /// The start of the first missed period, s.
    pub first_missed_at: Option<f64>,
    /// Latency of the commands the world received.
    pub command_latency: Option<LatencySummary>,
    /// The robots that fell silent (the first time each did), with when.
    pub failures: Vec<FailureSummary>,
    /// Messages on the team's command keys that named no robot of the team
    /// (dropped).
    pub stray_messages: u64,
    /// Per robot: 0 the leader, then the followers.
    pub robots: Vec<RobotDeployment>,
}

/// `summary.json` (SPEC §12).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// s
    pub duration: f64,
    /// s
    pub dt: f64,
    /// `N`
    pub steps: usize,
    /// `n`
    pub followers: usize,
    /// Leader tracking.
    pub leader: LeaderSummary,
    /// Absent without followers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub formation: Option<FormationSummary>,
    /// Absent without followers and in global mode.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimation: Option<EstimationSummary>,
    /// Absent without followers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub per_follower: Option<Vec<FollowerSummary>>,
    /// The distribution over the followers of each per-follower quantity
    /// (absent when not computed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub per_follower_distribution: Option<FollowerDistribution>,
    /// The network (sampled-data runs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub network: Option<NetworkSummary>,
    /// The agents' processes and their messages (deployed runs only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deployment: Option<DeploymentSummary>,
    /// Smallest distance between two robots (leader and followers) over the output
    /// rows, m; `None` with fewer than two robots.
    pub min_separation: Option<f64>,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
}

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

/// Streaming accumulator of the SPEC §10 metrics. Each step costs `O(n)`, over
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
        }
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
            min_separation: self.min_separation,
            wall_time_s,
        }
    }
}
