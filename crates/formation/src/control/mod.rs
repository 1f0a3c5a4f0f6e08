//! Per-robot control (docs/method.md §3, §4, §7): tracking errors and control
//! laws, the shunting filter, each follower's formation point, and the
//! per-robot law that chains them ([`law`]), which every mode calls.

pub mod formation_reference;
pub mod law;
pub mod safety;
pub mod shunting;
pub mod tracking;
