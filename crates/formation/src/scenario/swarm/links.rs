//! The communication links of a generated swarm: the regular topologies, the
//! geometric graph and its size.

use super::cells::{Cells, distance2};
use super::nearest::nearest;

/// How the followers are linked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Links {
    /// `i – i+1`: `n − 1` links.
    Path,
    /// The path and `n – 1`: `n` links (for `n ≥ 3`; the path for fewer).
    Ring,
    /// Follower 1 to every other: `n − 1` links.
    Star,
    /// The 4-neighbour links of the `columns`-wide index lattice: `i – i+1`
    /// within a row, `i – i+columns` between rows.
    Grid {
        /// Followers per row, ≥ 1.
        columns: usize,
    },
    /// Each follower to its `k` nearest other followers by offset distance
    /// (ties by the smaller number), symmetrised: a link if either picks the
    /// other. `1 ≤ k < n`.
    Nearest {
        /// Neighbours picked by each follower.
        k: usize,
    },
    /// Every pair of followers whose offsets are at most `radius` apart.
    Geometric {
        /// m, > 0.
        radius: f64,
    },
}

/// The links `(i, j, weight)` of `links` between the followers at `offsets`,
/// each once, `i < j`. Deterministic; [`Links::Geometric`] makes every link
/// asked for, so check its size with [`geometric_link_count`] first.
///
/// # Panics
/// If a [`Links::Nearest`] has `k = 0` or `k ≥ n`, or a [`Links::Grid`] has
/// `columns = 0`.
pub fn links(kind: Links, offsets: &[[f64; 2]], weight: f64) -> Vec<(usize, usize, f64)> {
    let n = offsets.len();
    match kind {
        Links::Path => (1..n).map(|j| (j - 1, j, weight)).collect(),
        Links::Ring => {
            let mut out = links(Links::Path, offsets, weight);
            if n >= 3 {
                out.push((0, n - 1, weight));
            }
            out
        }
        Links::Star => (1..n).map(|j| (0, j, weight)).collect(),
        Links::Grid { columns } => {
            assert!(columns >= 1, "a grid has at least one column");
            let mut out = Vec::with_capacity(2 * n);
            for q in 0..n {
                if q % columns + 1 < columns && q + 1 < n {
                    out.push((q, q + 1, weight));
                }
                if q + columns < n {
                    out.push((q, q + columns, weight));
                }
            }
            out
        }
        Links::Nearest { k } => nearest(offsets, k, weight),
        Links::Geometric { radius } => geometric(offsets, radius, weight),
    }
}

/// The geometric graph (see [`Links::Geometric`]): cells of side `radius`, each
/// follower compared with those of the 3×3 cells around its own. `O(n + links)`
/// expected for evenly spread offsets.
fn geometric(offsets: &[[f64; 2]], radius: f64, weight: f64) -> Vec<(usize, usize, f64)> {
    let cells = Cells::new(offsets, radius);
    let r2 = radius * radius;
    let mut out = Vec::new();
    for (p, &o) in cells.points.iter().enumerate() {
        let i = cells.members[p];
        for q in cells.around(cells.key(o)).flatten() {
            let j = cells.members[q];
            if j > i && distance2(o, cells.points[q]) <= r2 {
                out.push((i, j, weight));
            }
        }
    }
    out
}

/// How many links a geometric graph has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkCount {
    /// Exactly this many.
    Exact(usize),
    /// More than the limit asked about, about this many: estimated from the
    /// degrees of an evenly spaced sample of the followers, because counting
    /// them all would compare too many pairs.
    About(usize),
}

/// The most pairs of followers [`geometric_link_count`] compares once the count
/// exceeds its limit.
const COUNT_BUDGET: usize = 100_000_000;

/// The number of links [`Links::Geometric`] with `radius` would make, without
/// making them: exact when at most `limit`; above, exact or estimated
/// ([`LinkCount::About`]) so that about 10⁸ pairs are compared at most.
/// `O(n + limit)` expected.
pub fn geometric_link_count(offsets: &[[f64; 2]], radius: f64, limit: usize) -> LinkCount {
    let cells = Cells::new(offsets, radius);
    let r2 = radius * radius;
    // The followers linked to the one at position p, among those `keep` accepts.
    let degree = |p: usize, keep: &dyn Fn(usize) -> bool| -> usize {
        let o = cells.points[p];
        cells
            .around(cells.key(o))
            .flatten()
            .filter(|&q| keep(cells.members[q]) && distance2(o, cells.points[q]) <= r2)
            .count()
    };
    let mut count = 0;
    for (p, &i) in cells.members.iter().enumerate() {
        count += degree(p, &|j| j > i);
        if count > limit {
            break;
        }
    }
    if count <= limit {
        return LinkCount::Exact(count);
    }
    // Too many: a full count would compare every follower of a cell with every
    // follower of the 3×3 cells around it.
    let n = offsets.len();
    let pairs = (0..cells.start.len() - 1)
        .filter(|&c| cells.start[c + 1] > cells.start[c])
        .map(|c| {
            let own = cells.start[c]..cells.start[c + 1];
            let key = cells.key(cells.points[own.start]);
            let around: usize = cells.around(key).map(|r| r.len()).sum();
            own.len().saturating_mul(around)
        })
        .fold(0, usize::saturating_add);
    let stride = pairs.div_ceil(COUNT_BUDGET).max(1);
    let (mut degrees, mut sampled) = (0, 0);
    for (p, &i) in cells.members.iter().enumerate().step_by(stride) {
        degrees += degree(p, &|j| j != i);
        sampled += 1;
    }
    if stride == 1 {
        LinkCount::Exact(degrees / 2)
    } else {
        let estimate = degrees as f64 / sampled as f64 * n as f64 / 2.0;
        LinkCount::About(estimate.round() as usize)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::swarm::Shape;
    use crate::scenario::swarm::offsets;
    use crate::scenario::swarm::testing::{as_set, some_offsets};
    use proptest::prelude::*;
    use std::collections::BTreeSet;

    #[test]
    fn link_counts_of_the_regular_topologies() {
        let o = offsets(Shape::Line, 10, 1.0);
        assert_eq!(links(Links::Path, &o, 1.0).len(), 9);
        assert_eq!(links(Links::Ring, &o, 1.0).len(), 10);
        assert_eq!(links(Links::Star, &o, 1.0).len(), 9);
        // 3 rows of 4: 3·3 links within rows, 2·4 between.
        let o = offsets(Shape::Line, 12, 1.0);
        assert_eq!(links(Links::Grid { columns: 4 }, &o, 1.0).len(), 17);
        // Rows 1 2 | 3 4 | 5.
        let o = offsets(Shape::Line, 5, 1.0);
        assert_eq!(
            links(Links::Grid { columns: 2 }, &o, 0.5),
            [
                (0, 1, 0.5),
                (0, 2, 0.5),
                (1, 3, 0.5),
                (2, 3, 0.5),
                (2, 4, 0.5)
            ]
        );
        assert_eq!(
            links(Links::Ring, &offsets(Shape::Line, 4, 1.0), 1.0),
            [(0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.0), (0, 3, 1.0)]
        );
        assert_eq!(
            links(Links::Star, &offsets(Shape::Line, 3, 1.0), 2.0),
            [(0, 1, 2.0), (0, 2, 2.0)]
        );
        assert!(links(Links::Path, &offsets(Shape::Line, 1, 1.0), 1.0).is_empty());
    }

    #[test]
    fn grid_topology_on_the_grid_shape_links_lattice_neighbours() {
        let o = offsets(Shape::Grid { columns: 5 }, 23, 1.0);
        let lattice = links(Links::Grid { columns: 5 }, &o, 1.0);
        // Here they are exactly the pairs one spacing apart.
        let mut near = links(Links::Geometric { radius: 1.0 }, &o, 1.0);
        near.sort_by_key(|&(i, j, _)| (i, j));
        let mut lattice_sorted = lattice.clone();
        lattice_sorted.sort_by_key(|&(i, j, _)| (i, j));
        assert_eq!(near, lattice_sorted);
        // 4 full rows of 5 (4 links each) and a row of 3 (2), 4·5 links between rows
        // less the 2 missing below the last row: 4·4 + 2 + 3·5 + 3.
        assert_eq!(lattice.len(), 16 + 2 + 15 + 3);
    }

    fn geometric_brute(o: &[[f64; 2]], radius: f64) -> BTreeSet<(usize, usize)> {
        let mut out = BTreeSet::new();
        for i in 0..o.len() {
            for j in i + 1..o.len() {
                if distance2(o[i], o[j]) <= radius * radius {
                    out.insert((i, j));
                }
            }
        }
        out
    }

    proptest! {
        #[test]
        fn geometric_agrees_with_brute_force(o in some_offsets(), radius in 0.05f64..12.0) {
            let fast = links(Links::Geometric { radius }, &o, 1.0);
            let brute = geometric_brute(&o, radius);
            prop_assert_eq!(as_set(&fast), brute.clone());
            prop_assert_eq!(geometric_link_count(&o, radius, usize::MAX), LinkCount::Exact(brute.len()));
            // Over a limit the count is still exact while counting them all is cheap.
            if !brute.is_empty() {
                prop_assert_eq!(
                    geometric_link_count(&o, radius, brute.len() - 1),
                    LinkCount::Exact(brute.len())
                );
            }
        }
    }

    #[test]
    fn a_huge_radius_is_counted_from_a_sample() {
        // 20 000 followers in one cell: 2·10⁸ pairs, more than a full count compares.
        let n = 20_000;
        let o = offsets(Shape::Random { seed: 1 }, n, 1e-3);
        match geometric_link_count(&o, 1e3, 50 * n) {
            LinkCount::About(k) => assert_eq!(k, n * (n - 1) / 2),
            other => panic!("{other:?}"),
        }
    }
}
