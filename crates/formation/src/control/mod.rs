//! Per-robot control (docs/method.md §3, §4, §7): tracking errors and control
//! laws, the shunting filter, each follower's formation point, the per-robot
//! law that chains them ([`law`]), which every mode calls, and the rejoin
//! point a sampled-data robot tracks from afar ([`rejoin`]).

pub mod formation_reference;
pub mod law;
pub mod rejoin;
pub mod safety;
pub mod shunting;
pub mod tracking;
