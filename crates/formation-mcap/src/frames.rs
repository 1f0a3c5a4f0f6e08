//! The names of the coordinate frames in `run.mcap`: the scenario's world
//! frame and one frame per robot, whose origin is the robot's position and
//! whose `x` axis its heading.

/// The scenario's world frame (`x` east, `y` north, `z` up; metres): the parent
/// of every robot's frame and the frame of every pose.
pub const WORLD: &str = "world";
/// The virtual reference robot the leader tracks.
pub const REFERENCE: &str = "reference";
/// The leader, robot 0.
pub const LEADER: &str = "leader";

/// The frame of follower `i` (numbered from 1, as in `timeseries.csv`'s
/// `ri_…` columns): `follower_<i>`.
///
/// ```
/// assert_eq!(formation_mcap::frames::follower(3), "follower_3");
/// ```
pub fn follower(i: usize) -> String {
    format!("follower_{i}")
}
