//! Infrastructure over a team of robots: parameters stored once when shared,
//! and deterministic parallel chunks over followers (docs/method.md §13).

pub mod parallel;
pub mod per_follower;
