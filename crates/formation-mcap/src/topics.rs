//! The topics of `run.mcap` and their message encodings.

/// Every robot's pose as a `foxglove.FrameTransform`, one message per robot
/// and row. One topic for all robots, as ROS's `/tf`: Foxglove's 3D panel
/// builds its frame tree from the transforms of every topic, keyed by
/// `child_frame_id`, so a topic per robot would add nothing to the scene but
/// one topic per robot to the topic list (thousands in a swarm). Plot one robot
/// with a filter: `/tf{child_frame_id=="follower_1"}.translation.x`.
pub const TF: &str = "/tf";
/// Every robot's `(v, ω)` as a `formation.Command`, one message per robot and
/// row (plot one with `/formation/commands{robot=="leader"}.v`).
pub const COMMANDS: &str = "/formation/commands";
/// The followers' formation points as one `foxglove.PosesInFrame` per row.
pub const POINTS: &str = "/formation/points";
/// The followers' estimates of the leader as one `foxglove.PosesInFrame` per row.
pub const ESTIMATES: &str = "/formation/estimates";
/// The total formation error `E` as one `formation.FormationError` per row.
pub const ERROR: &str = "/formation/error";

/// The message encoding of every topic above.
pub const JSON: &str = "json";
/// The message encoding of the ROS 2 topics (`cmd_vel`).
pub const CDR: &str = "cdr";

/// Where robot `robot` (0 the leader, followers from 1) reads its ROS 2
/// commands in a deployment: `cmd_vel` under its namespace `/robot<N>`, as
/// `formation launch --ros2-domain` names them.
///
/// ```
/// assert_eq!(formation_mcap::topics::cmd_vel(3), "/robot3/cmd_vel");
/// ```
pub fn cmd_vel(robot: usize) -> String {
    format!("/robot{robot}/cmd_vel")
}
