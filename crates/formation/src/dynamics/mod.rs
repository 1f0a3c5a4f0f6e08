//! The whole team as one ODE (docs/method.md §8): the layout of its state
//! vector, the team's bodies, the closed loop and its fixed-step integrators.

pub mod bodies;
pub mod closed_loop;
pub mod integrator;
pub mod layout;
pub mod safety;
