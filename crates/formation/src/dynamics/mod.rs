//! The whole team as one ODE (docs/method.md §8): the closed loop and its
//! fixed-step integrators.

pub mod closed_loop;
pub mod integrator;
pub mod layout;
