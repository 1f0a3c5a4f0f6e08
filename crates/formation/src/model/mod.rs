//! The robots themselves (docs/method.md §1, §2): angles, the unicycle model,
//! motion along an arc of constant speed and turn rate, and which robot is
//! which.

pub mod angle;
pub mod arc;
pub mod robot;
pub mod unicycle;
