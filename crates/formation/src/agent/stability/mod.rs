//! Stability margins of the sampled-data agents at a control period
//! (docs/method.md §9): what `formation check` prints for a scenario with a
//! `[network]` section.
//!
//! - [`estimators`]: the per-period contraction of each follower's estimator
//!   (exact step and, for comparison, explicit Euler) and the spectral radii of
//!   the team's discrete speed and pose iterations.
//! - [`heading_loop`]: the spectral radius of one robot's linearised sampled
//!   heading and cross-track loop, and the longest period it is stable at.

pub mod estimators;
pub mod heading_loop;
