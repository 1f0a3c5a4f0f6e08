//! Per-robot control (docs/method.md §3, §4, §7): tracking errors and control
//! laws, the shunting filter, and each follower's formation point.

pub mod formation_reference;
pub mod law;
pub mod shunting;
pub mod tracking;
