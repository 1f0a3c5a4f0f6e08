//! A run loaded for drawing: its scenario and summary, and its time series
//! reduced to what a figure or a replay needs.

use super::series::{Interval, Line, Path2};
use formation::io::output::Columns;
use formation::metrics::Summary;
use formation::metrics::summary::RobotLimits;
use formation::model::robot::Robot;
use formation::model::unicycle::Pose;
use formation::scenario::Scenario;
use std::path::PathBuf;

/// The whole team at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// s
    pub t: f64,
    /// The virtual reference robot.
    pub reference: Pose,
    /// The leader.
    pub leader: Pose,
    /// The followers of [`RunData::follower_ids`], in order.
    pub followers: Vec<Pose>,
    /// Their true formation points `p_0 + R(θ_0) o_i`.
    pub formation_points: Vec<[f64; 2]>,
}

/// A robot's body over a run: its columns of `timeseries.csv` (written for each
/// robot whose body is not the ideal unicycle), downsampled like the other
/// lines except the saturated intervals, which are exact.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySeries {
    /// Its team number: 0 for the leader, `k` for follower `k`.
    pub robot: usize,
    /// The controller's command `v`, m/s (`rk_v_cmd`; the robot moved at
    /// `rk_v`).
    pub v_cmd: Line,
    /// The controller's command `ω`, rad/s (`rk_omega_cmd`).
    pub omega_cmd: Line,
    /// The intervals during which a limit acted (`rk_saturated = 1`), each
    /// row's flag holding until the next row ([`set_intervals`](super::set_intervals)).
    pub saturated: Vec<Interval>,
    /// How many rows have `rk_saturated = 1`.
    pub saturated_rows: usize,
    /// Its wheel speeds `ω_R`, `ω_L`, rad/s (`rk_wheel_right`, `rk_wheel_left`),
    /// with wheels.
    pub wheels: Option<[Line; 2]>,
    /// Its wheel torques `τ_R`, `τ_L`, N·m (`rk_torque_right`,
    /// `rk_torque_left`), with torque-level dynamics.
    pub torques: Option<[Line; 2]>,
}

/// What a robot's safety filter did over a run: its safety columns of
/// `timeseries.csv` (written for each robot when the scenario has a `[safety]`
/// section), downsampled like the other lines except the filtered intervals,
/// which are exact.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetySeries {
    /// Its team number: 0 for the leader, `k` for follower `k`.
    pub robot: usize,
    /// The controller's (nominal) command `v̂`, m/s (`rk_v_nominal`).
    pub v_nominal: Line,
    /// The nominal `ω̂`, rad/s (`rk_omega_nominal`).
    pub omega_nominal: Line,
    /// The filter's command `v`, m/s, which the body is given (`rk_v_safe`).
    pub v_safe: Line,
    /// The filter's `ω`, rad/s (`rk_omega_safe`).
    pub omega_safe: Line,
    /// The intervals during which the filter changed the command
    /// (`rk_filtered = 1`), each row's flag holding until the next row
    /// ([`set_intervals`](super::set_intervals)).
    pub filtered: Vec<Interval>,
    /// How many rows have `rk_filtered = 1`.
    pub filtered_rows: usize,
    /// `Σ |v̂ − v|` over the rows, m/s: how much the filter changed its speed.
    pub speed_change: f64,
}

/// A run loaded from its output folder.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The run's name (the scenario's).
    pub name: String,
    /// The folder it was loaded from.
    pub dir: PathBuf,
    /// The scenario file as run.
    pub scenario_toml: String,
    /// The validated scenario.
    pub scenario: Scenario,
    /// `summary.json`.
    pub summary: Summary,
    /// Number of followers `n`.
    pub followers: usize,
    /// Global-information mode (no estimator).
    pub global: bool,
    /// Undirected follower links `(i, j)`, 0-based.
    pub links: Vec<(usize, usize)>,
    /// Followers that hear the leader, 0-based.
    pub hears_leader: Vec<usize>,
    /// Number of rows of `timeseries.csv`.
    pub rows: usize,
    /// The format of `timeseries.csv`.
    pub columns: Columns,
    /// The numbers (from 1) of the followers whose columns the time series
    /// holds, in order: every follower of a full run, the selected ones of an
    /// aggregate run. Every per-follower vector below has one entry for each.
    pub follower_ids: Vec<usize>,

    /// Trajectories.
    pub reference_path: Path2,
    /// Trajectories.
    pub leader_path: Path2,
    /// Trajectories, one per follower of `follower_ids`.
    pub follower_paths: Vec<Path2>,
    /// A few instants, evenly spread, first and last included.
    pub snapshots: Vec<Frame>,
    /// The replay, evenly spread, first and last included.
    pub frames: Vec<Frame>,

    /// `v_r(t)`, `ω_r(t)`.
    pub reference_v: Line,
    /// rad/s
    pub reference_omega: Line,
    /// The leader's commands.
    pub leader_v: Line,
    /// rad/s
    pub leader_omega: Line,
    /// `‖p_0 − p_r‖`, m.
    pub leader_position_error: Line,
    /// `wrap(θ_0 − θ_r)`, rad (signed).
    pub leader_heading_error: Line,
    /// The leader's true `x_0`, `y_0`, `θ_0` (unwrapped), for the estimate figures.
    pub leader_x: Line,
    /// m
    pub leader_y: Line,
    /// rad
    pub leader_theta: Line,

    /// The commands of each follower of `follower_ids`.
    pub follower_v: Vec<Line>,
    /// rad/s
    pub follower_omega: Vec<Line>,
    /// Each follower's `ρ_i`, m.
    pub formation_error: Vec<Line>,
    /// Each follower's `wrap(θ_i − θ_0)`, rad.
    pub formation_heading_error: Vec<Line>,
    /// `E(t)`.
    pub total_error: Line,
    /// `max_i ρ_i` over the whole team, m (empty without followers).
    pub max_position_error: Line,
    /// `mean_i ρ_i` over the whole team, m (empty without followers).
    pub mean_position_error: Line,
    /// `max_i ‖(x̂_i, ŷ_i) − p_0‖` over the whole team, m (0 in global mode;
    /// empty without followers).
    pub max_estimation_position_error: Line,
    /// `max_i |wrap(θ̂_i − θ_0)|`, rad (as above).
    pub max_estimation_heading_error: Line,
    /// `max_i |v̂_i − v_0|`, m/s (as above).
    pub max_estimation_speed_error: Line,

    /// Each follower's `x̂_i`, `ŷ_i`, `θ̂_i`, `v̂_i` (empty in global mode).
    pub estimate_x: Vec<Line>,
    /// m
    pub estimate_y: Vec<Line>,
    /// rad
    pub estimate_theta: Vec<Line>,
    /// m/s
    pub estimate_v: Vec<Line>,
    /// `‖(x̂_i, ŷ_i) − p_0‖`, m (empty in global mode).
    pub estimation_position_error: Vec<Line>,
    /// `wrap(θ̂_i − θ_0)`, rad (empty in global mode).
    pub estimation_heading_error: Vec<Line>,
    /// `v̂_i − v_0`, m/s (empty in global mode).
    pub estimation_speed_error: Vec<Line>,

    /// The bodies of the robots in the file whose body is not the ideal
    /// unicycle, leader first, then by follower number (empty when every body
    /// is ideal).
    pub bodies: Vec<BodySeries>,
    /// What the safety filter did to each robot in the file, leader first, then
    /// by follower number (empty without a `[safety]` section).
    pub safety: Vec<SafetySeries>,
}

impl RunData {
    /// Whether the time series is aggregate (only some followers in it).
    pub fn is_aggregate(&self) -> bool {
        matches!(self.columns, Columns::Aggregate { .. })
    }

    /// Robot `robot`'s (team number) body series, if it has one.
    pub fn body(&self, robot: usize) -> Option<&BodySeries> {
        self.bodies.iter().find(|b| b.robot == robot)
    }

    /// Robot `robot`'s (team number) safety series, if it has one.
    pub fn safety_series(&self, robot: usize) -> Option<&SafetySeries> {
        self.safety.iter().find(|s| s.robot == robot)
    }

    /// Robot `robot`'s (team number) line of `summary.json`'s
    /// `limits.per_robot`, if listed.
    pub fn robot_limits(&self, robot: usize) -> Option<&RobotLimits> {
        let name = robot_name(robot);
        self.summary
            .limits
            .as_ref()?
            .per_robot
            .as_ref()?
            .iter()
            .find(|r| r.robot == name)
    }

    /// Robot `robot`'s largest wheel speed, rad/s: from `summary.json`'s
    /// `limits`, or else from its body in the scenario.
    pub fn wheel_speed_limit(&self, robot: usize) -> Option<f64> {
        self.robot_limits(robot)
            .and_then(|l| l.wheel_speed_limit)
            .or_else(|| self.scenario_body(robot)?.wheels.map(|w| w.max_speed))
    }

    /// Robot `robot`'s largest wheel torque, N·m: from `summary.json`'s
    /// `limits`, or else from its body in the scenario.
    pub fn torque_limit(&self, robot: usize) -> Option<f64> {
        self.robot_limits(robot)
            .and_then(|l| l.torque_limit)
            .or_else(|| self.scenario_body(robot)?.drive.map(|d| d.max_torque))
    }

    fn scenario_body(&self, robot: usize) -> Option<formation::model::body::Body> {
        self.scenario.bodies().nth(robot).copied()
    }

    /// How its followers know the leader.
    pub fn mode(&self) -> RunMode {
        match (self.followers, self.global) {
            (0, _) => RunMode::LeaderOnly,
            (_, true) => RunMode::Global,
            (_, false) => RunMode::Distributed,
        }
    }
}

/// Robot `robot`'s (team number) name in `summary.json`'s `limits.per_robot`:
/// `leader` or `follower k`.
pub fn robot_name(robot: usize) -> String {
    let name = Robot::numbered(robot).to_string();
    name.trim_start_matches("the ").to_owned()
}

/// The team number of the robot named `name` in `limits.per_robot` (`leader`
/// or `follower k`).
pub fn robot_number(name: &str) -> Option<usize> {
    match name {
        "leader" => Some(0),
        _ => name
            .strip_prefix("follower ")?
            .parse()
            .ok()
            .filter(|&k: &usize| k > 0),
    }
}

/// How a run's followers know the leader, if it has any.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunMode {
    /// No followers.
    LeaderOnly,
    /// Global information: every follower knows the leader's true state.
    Global,
    /// Every follower estimates the leader over the communication graph.
    Distributed,
}

impl RunMode {
    /// Its name in a table: `leader only`, `global` or `distributed`.
    pub fn name(self) -> &'static str {
        match self {
            RunMode::LeaderOnly => "leader only",
            RunMode::Global => "global",
            RunMode::Distributed => "distributed",
        }
    }

    /// Its description on a page: `leader only`, `global information` or
    /// `distributed estimator`.
    pub fn description(self) -> &'static str {
        match self {
            RunMode::LeaderOnly => "leader only",
            RunMode::Global => "global information",
            RunMode::Distributed => "distributed estimator",
        }
    }
}
