//! Generated swarms: the pure functions behind the `[swarm]` section of a
//! scenario file (offsets of a shape, communication links, the followers that
//! hear the leader, initial poses).
//!
//! Followers are numbered `0…n−1` here and `1…n` in scenario files. Offsets are
//! in the leader's body frame (`x` forward, `y` to the left), m. Every function
//! runs in `O(n)` expected time and memory, or `O(n + links)` where it makes
//! links; the neighbourhood searches ([`Links::Nearest`], [`Links::Geometric`]) hash the
//! offsets into a uniform grid of cells instead of comparing every pair.
//!
//! ```
//! use formation::scenario::swarm::{self, Links, Shape};
//! let offsets = swarm::offsets(Shape::Grid { columns: 2 }, 5, 1.0);
//! assert_eq!(offsets[..3], [[-1.0, 0.5], [-1.0, -0.5], [-2.0, 0.5]]);
//! let links = swarm::links(Links::Grid { columns: 2 }, &offsets, 1.0);
//! assert_eq!(links.len(), 5);
//! ```

mod cells;
mod hears;
mod initial;
mod links;
mod nearest;
mod shape;

pub use hears::{HearsLeader, hears_leader};
pub use initial::{formation_poses, jitter};
pub use links::{LinkCount, Links, geometric_link_count, links};
pub use shape::{Clash, Shape, clashes, default_columns, offsets};

/// Offsets and links for the tests of the neighbourhood searches.
#[cfg(test)]
mod testing {
    use super::{Shape, offsets};
    use proptest::prelude::*;
    use std::collections::BTreeSet;

    /// The links as a set, checking that each is made once with `i < j`.
    pub fn as_set(links: &[(usize, usize, f64)]) -> BTreeSet<(usize, usize)> {
        let set: BTreeSet<(usize, usize)> = links.iter().map(|&(i, j, _)| (i, j)).collect();
        assert_eq!(set.len(), links.len(), "a link made twice");
        assert!(links.iter().all(|&(i, j, _)| i < j));
        set
    }

    /// Random offsets, or a lattice (many equal distances, to exercise the ties).
    pub fn some_offsets() -> impl Strategy<Value = Vec<[f64; 2]>> {
        prop_oneof![
            prop::collection::vec(prop::array::uniform2(-20.0f64..20.0), 2..80),
            (2usize..80, 1usize..9).prop_map(|(n, c)| offsets(Shape::Grid { columns: c }, n, 1.0)),
            (2usize..40).prop_map(|n| offsets(Shape::Line, n, 0.7)),
            (2usize..80, any::<u64>()).prop_map(|(n, seed)| offsets(
                Shape::Random { seed },
                n,
                0.3
            )),
        ]
    }
}
