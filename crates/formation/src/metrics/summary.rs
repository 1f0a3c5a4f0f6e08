//! `summary.json`'s schema (docs/scenario-format.md §6): the run summary and
//! its parts, the per-follower list and, for large teams, the per-follower
//! distributions.
//!
//! A summary lists every follower up to [`PER_FOLLOWER_LIST_UP_TO`] of them;
//! above, it gives the [`FollowerDistribution`] instead.

use crate::agent::plausibility::Refusals;
use crate::metrics::distribution::Distribution;
use serde::{Deserialize, Serialize};

/// Summaries list every follower up to this many followers; larger teams get a
/// [`FollowerDistribution`] instead.
pub const PER_FOLLOWER_LIST_UP_TO: usize = 50;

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
    /// `[network] outages`, as given (absent when there are none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outages: Vec<OutageSummary>,
    /// `[network] partitions`, as given (absent when there are none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub partitions: Vec<PartitionSummary>,
}

/// An outage of the simulated network (docs/method.md §15.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutageSummary {
    /// The robots off the network, 0 the leader.
    pub robots: Vec<usize>,
    /// s
    pub from: f64,
    /// s
    pub to: f64,
}

/// A partition of the simulated network (docs/method.md §15.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PartitionSummary {
    /// The groups that do not hear each other, 0 the leader.
    pub groups: Vec<Vec<usize>>,
    /// s
    pub from: f64,
    /// s
    pub to: f64,
}

/// How the formation came back after one fault (docs/method.md §15.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecoverySummary {
    /// The fault's start, s.
    pub from: f64,
    /// Its end, s.
    pub to: f64,
    /// The first `t_k ≥ to` from which `max_i ρ_i ≤ settle` holds until the
    /// next fault starts or the run ends; `None` (`null`) if it never does.
    pub recovered_at: Option<f64>,
    /// `recovered_at − to`, s.
    pub recovery_time: Option<f64>,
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
    /// Decoded messages it refused as implausible, by reason
    /// (docs/method.md §16.1); absent from the reports of agents that predate
    /// the checks.
    #[serde(default)]
    pub refused: Refusals,
    /// Ticks at which its safety filter changed its command (docs/method.md
    /// §14). This and the following fields are present only with a `[safety]`
    /// section (and absent from the reports of agents that predate them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_changed: Option<u64>,
    /// Ticks at which its safety filter's program was infeasible (it braked).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_infeasible: Option<u64>,
    /// Ticks at which its safety filter held it back.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_blocked: Option<u64>,
    /// Surroundings (the poses sensed around it) it accepted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surroundings_received: Option<u64>,
    /// Surroundings refused for their stamp: negative, or not later than those
    /// a tick had already used (those that did not decode or named another
    /// robot are counted in `malformed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surroundings_refused: Option<u64>,
    /// Ticks without surroundings stamped at the tick (lost or late): the
    /// agent filtered against the latest earlier ones it had.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stale_surroundings: Option<u64>,
    /// The first such tick, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_stale_surroundings_at: Option<f64>,
    /// On its own clock (ROS 2 poses, docs/method.md §18): what it heard of
    /// its pose topic and how it kept time; absent when it ticked on the
    /// world's poses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub own_clock: Option<OwnClockReport>,
}

/// What an agent on its own clock did (docs/method.md §18).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OwnClockReport {
    /// Control periods that passed without a tick: the process could not run
    /// in time, and the tick was skipped rather than caught up.
    pub missed_periods: u64,
    /// The largest delay of a tick after its time, s (wall clock).
    pub max_tick_lateness: f64,
    /// Poses taken from its pose topic.
    pub poses_received: u64,
    /// Pose messages refused: replayed (not newer than the last), or stamped
    /// in the future by more than the pose timeout.
    pub poses_refused: u64,
    /// Ticks at which its latest pose was older than the timeout: it stopped
    /// its robot (a zero command) instead of ticking.
    pub stopped_ticks: u64,
    /// When it first stopped its robot so, s.
    pub first_stopped_at: Option<f64>,
    /// The largest age of the pose it ticked with, s of run time.
    pub max_pose_age: f64,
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
    /// Commands stamped after the world's tick (no agent can have computed
    /// them yet), refused (docs/method.md §16.1).
    #[serde(default)]
    pub refused_commands: u64,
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

/// `summary.json` (docs/scenario-format.md §6).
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
    /// What the robots' limits did (only when some body is not the ideal
    /// unicycle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitsSummary>,
    /// What the safety filter did and the separations it kept (only with a
    /// `[safety]` section).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety: Option<SafetySummary>,
    /// How the formation came back after each of the network's faults, in the
    /// order of `network.outages` then `network.partitions` (absent without
    /// faults).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub recovery: Vec<RecoverySummary>,
    /// Smallest distance between two robots (leader and followers) over the output
    /// rows, m; `None` with fewer than two robots.
    pub min_separation: Option<f64>,
    /// Wall-clock time of the run, s.
    pub wall_time_s: f64,
}

/// The distribution over the followers of each quantity of
/// [`FollowerSummary`] (same names, same units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowerDistribution {
    /// `ρ_i(t_N)`, m.
    pub final_position_error: Distribution,
    /// `|wrap(θ_i − θ_0)|` at `t_N`, rad.
    pub final_heading_error: Distribution,
    /// `‖(x̂_i, ŷ_i) − p_0‖` at `t_N` (0 in global mode), m.
    pub final_estimation_error: Distribution,
    /// Peak linear accelerations, m/s².
    pub peak_linear_accel: Distribution,
    /// Peak angular accelerations, rad/s².
    pub peak_angular_accel: Distribution,
    /// `v` at `t = 0`, m/s.
    pub initial_v: Distribution,
    /// `ω` at `t = 0`, rad/s.
    pub initial_omega: Distribution,
    /// Largest `|v_i|`, m/s.
    pub max_abs_v: Distribution,
    /// Largest `|ω_i|`, rad/s.
    pub max_abs_omega: Distribution,
}

impl FollowerDistribution {
    /// The distributions of `followers`' quantities, `None` when there are no
    /// followers. O(n) per quantity, with one scratch buffer of `n` values.
    pub fn of(followers: &[FollowerSummary]) -> Option<Self> {
        Self::from_fn(followers.len(), |i| followers[i].clone())
    }

    /// The distributions over `n` followers whose summaries `follower(i)` gives
    /// (`i` from 0), without holding them all: `follower` is called once per
    /// follower and quantity. `None` when `n = 0`.
    pub fn from_fn(n: usize, follower: impl Fn(usize) -> FollowerSummary) -> Option<Self> {
        if n == 0 {
            return None;
        }
        let mut scratch = Vec::with_capacity(n);
        let mut of = |quantity: fn(&FollowerSummary) -> f64| {
            scratch.clear();
            scratch.extend((0..n).map(|i| quantity(&follower(i))));
            Distribution::of(&mut scratch)
        };
        Some(Self {
            final_position_error: of(|f| f.final_position_error)?,
            final_heading_error: of(|f| f.final_heading_error)?,
            final_estimation_error: of(|f| f.final_estimation_error)?,
            peak_linear_accel: of(|f| f.peak_linear_accel)?,
            peak_angular_accel: of(|f| f.peak_angular_accel)?,
            initial_v: of(|f| f.initial_v)?,
            initial_omega: of(|f| f.initial_omega)?,
            max_abs_v: of(|f| f.max_abs_v)?,
            max_abs_omega: of(|f| f.max_abs_omega)?,
        })
    }

    /// The per-follower distribution of `summary`: the one it holds, or else
    /// the one of its per-follower list; `None` without followers.
    pub fn of_summary(summary: &Summary) -> Option<Self> {
        summary
            .per_follower_distribution
            .clone()
            .or_else(|| Self::of(summary.per_follower.as_deref()?))
    }
}

/// The `safety` object of `summary.json` (docs/method.md §14): the filter's
/// margins, the separations over every integration step, and what the filter
/// did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SafetySummary {
    /// `d`: the distance between centres the filter keeps, m.
    pub distance: f64,
    /// `D`: the look-ahead points' barrier distance, m.
    pub pair_distance: f64,
    /// `ε`: a look-ahead point's largest drift off its line in one period, m.
    pub drift: f64,
    /// `T`: the period commands are held over, s.
    pub period: f64,
    /// The smallest distance between two robot centres over every step (among
    /// robots within sensing range of each other), m; `None` if no two ever were.
    pub min_distance: Option<f64>,
    /// The smallest distance from a robot centre to each obstacle's edge, m.
    pub min_obstacle_clearance: Vec<f64>,
    /// The smallest distance from a robot centre to the arena's walls, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_boundary_clearance: Option<f64>,
    /// Steps at which two centres were closer than `distance`.
    pub violations: u64,
    /// Robot-samples at which the filter changed the command.
    pub changed: u64,
    /// Robot-samples at which the program was infeasible and the robot braked.
    pub infeasible: u64,
    /// The time robots spent held back by the filter (summed over robots), s.
    pub blocked_time: f64,
    /// The longest time one robot spent held back, s.
    pub max_blocked_time: f64,
}

/// The team-level `limits` object of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitsSummary {
    /// Robots whose body is not the ideal unicycle.
    pub robots_with_limits: usize,
    /// Of those, the robots a limit acted on at least once.
    pub robots_saturated: usize,
    /// The largest fraction of the steps during which a robot's limits acted.
    pub max_saturated_fraction: f64,
    /// The largest wheel speed of any robot, rad/s (0 without wheels).
    pub max_wheel_speed: f64,
    /// The largest wheel torque of any robot, N·m (0 without dynamics).
    pub max_torque: f64,
    /// Each robot with limits, leader first (when there are at most
    /// [`PER_FOLLOWER_LIST_UP_TO`] of them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub per_robot: Option<Vec<RobotLimits>>,
}

/// One robot's line of [`LimitsSummary`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotLimits {
    /// "leader" or "follower N".
    pub robot: String,
    /// Fraction of the steps during which a limit acted.
    pub saturated_fraction: f64,
    /// Largest `|ω_R|, |ω_L|`, rad/s (differential drive only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_wheel_speed: Option<f64>,
    /// Its `max_wheel_speed`, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_speed_limit: Option<f64>,
    /// Largest `|τ_R|, |τ_L|`, N·m (with dynamics only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_torque: Option<f64>,
    /// Its `max_torque`, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<f64>,
    /// Largest `|v|` it moved at, m/s.
    pub max_speed: f64,
    /// Largest `|ω|` it moved at, rad/s.
    pub max_turn_rate: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn follower(id: usize, x: f64) -> FollowerSummary {
        FollowerSummary {
            id,
            final_position_error: x,
            final_heading_error: 2.0 * x,
            final_estimation_error: -x,
            peak_linear_accel: x + 1.0,
            peak_angular_accel: x * x,
            initial_v: 3.0,
            initial_omega: x - 10.0,
            max_abs_v: 100.0 - x,
            max_abs_omega: x / 4.0,
            network: None,
        }
    }

    #[test]
    fn every_follower_quantity_has_its_distribution() {
        // x = 1..=20, listed out of order.
        let followers: Vec<FollowerSummary> = (1..=20)
            .map(|k| follower(k, f64::from(((k * 7) % 20 + 1) as u32)))
            .collect();
        let d = FollowerDistribution::of(&followers).unwrap();
        // Ranks 10, 18, 20 of 20.
        let stats = |d: Distribution| (d.min, d.p50, d.p90, d.p99, d.max);
        assert_eq!(stats(d.final_position_error), (1.0, 10.0, 18.0, 20.0, 20.0));
        assert_eq!(stats(d.final_heading_error), (2.0, 20.0, 36.0, 40.0, 40.0));
        assert_eq!(
            stats(d.final_estimation_error),
            (-20.0, -11.0, -3.0, -1.0, -1.0)
        );
        assert_eq!(stats(d.peak_linear_accel), (2.0, 11.0, 19.0, 21.0, 21.0));
        assert_eq!(
            stats(d.peak_angular_accel),
            (1.0, 100.0, 324.0, 400.0, 400.0)
        );
        assert_eq!(stats(d.initial_v), (3.0, 3.0, 3.0, 3.0, 3.0));
        assert_eq!(stats(d.initial_omega), (-9.0, 0.0, 8.0, 10.0, 10.0));
        assert_eq!(stats(d.max_abs_v), (80.0, 89.0, 97.0, 99.0, 99.0));
        assert_eq!(stats(d.max_abs_omega), (0.25, 2.5, 4.5, 5.0, 5.0));
    }

    #[test]
    fn follower_distributions_round_trip_through_json() {
        assert_eq!(FollowerDistribution::of(&[]), None);
        let followers = [follower(1, 1.0), follower(2, 2.0)];
        let all = FollowerDistribution::of(&followers).unwrap();
        let back: FollowerDistribution =
            serde_json::from_value(serde_json::to_value(&all).unwrap()).unwrap();
        assert_eq!(back, all);
    }
}
