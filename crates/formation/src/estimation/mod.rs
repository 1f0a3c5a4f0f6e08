//! Estimation of the leader's state (docs/method.md §5, §6, §13): the
//! communication graph and its matrix `H`, the sparse Cholesky factor of `H` and
//! its ordering on forests, the distributed estimator, and its exact step over a
//! control period (§9).

pub mod cholesky;
pub mod discrete;
pub mod estimator;
pub mod graph;
pub mod ordering;
