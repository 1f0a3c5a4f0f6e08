//! The safety filter (docs/method.md §14): each robot's command passed through
//! control barrier functions on its look-ahead point, by a small quadratic
//! program, so that robot centres stay a given distance apart and off obstacles
//! and the arena's walls.
//!
//! - [`barrier`]: the look-ahead point, the class-K function, the pair, disc
//!   and wall barriers as half-planes of the command.
//! - [`qp`]: the nearest point of a polygon, exactly.
//! - [`filter`]: one robot's filter, pure in its own pose, command, body and
//!   what it senses.
//! - [`neighbourhood`]: who senses whom, through cells.

pub mod barrier;
pub mod filter;
pub mod neighbourhood;
pub mod qp;
