//! Estimation of the leader's state (docs/method.md §5, §6, §13): the
//! communication graph and its matrix `H`, the sparse Cholesky factor of `H`,
//! and the distributed estimator.

pub mod cholesky;
pub mod estimator;
pub mod graph;
