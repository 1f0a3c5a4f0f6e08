//! The robots' colours, the same in the figures and in the report's replay:
//! the Tableau 10 palette, its red for the leader and its grey for the
//! reference robot.

use formation::model::robot::Robot;

/// The virtual reference robot's colour.
pub const REFERENCE_COLOR: &str = "#505050";
/// The leader's colour.
pub const LEADER_COLOR: &str = "#d62728";
/// The followers' colours, in order, cycling after the last: the Tableau 10
/// palette without its red and grey (which mark the leader and the reference), in
/// the order the figures use.
pub const FOLLOWER_COLORS: [&str; 8] = [
    "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf", "#e377c2", "#bcbd22",
];

/// Follower `i`'s colour (0-based).
pub fn follower_color(i: usize) -> &'static str {
    FOLLOWER_COLORS[i % FOLLOWER_COLORS.len()]
}

/// `robot`'s colour.
pub fn robot_color(robot: Robot) -> &'static str {
    match robot {
        Robot::Reference => REFERENCE_COLOR,
        Robot::Leader => LEADER_COLOR,
        Robot::Follower(i) => follower_color(i),
    }
}
