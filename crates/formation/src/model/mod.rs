//! The robots themselves (docs/method.md §1, §2): angles, the unicycle model,
//! motion along an arc of constant speed and turn rate, which robot is which,
//! and a robot's body: its limits, its torque-level dynamics and its actuator.

pub mod actuator;
pub mod angle;
pub mod arc;
pub mod body;
pub mod drive;
pub mod robot;
pub mod trig;
pub mod unicycle;
