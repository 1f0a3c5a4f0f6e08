//! The robots themselves: angles and the unicycle model (docs/method.md §1–§2).

pub mod angle;
pub mod arc;
pub mod robot;
pub mod unicycle;
