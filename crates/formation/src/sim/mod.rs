//! Running a scenario (docs/method.md §8, §9): the run driver, sampled-data
//! agents over the simulated network, and the scale benchmark.

pub mod benchmark;
pub mod sampled;
pub mod simulation;
pub mod system;
pub mod vehicle;
