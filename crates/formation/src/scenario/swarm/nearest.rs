//! The k-nearest-neighbour graph of [`Links::Nearest`](super::Links::Nearest),
//! searched ring by ring of [`Cells`], and the candidate order it shares with
//! [`super::hears_leader`].

use super::cells::{CELL_MARGIN, Cells, distance2};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A candidate neighbour, ordered by `(distance², number)`; `at` is its
/// position in [`Cells`].
#[derive(Clone, Copy)]
pub(super) struct Candidate {
    pub(super) d2: f64,
    pub(super) j: usize,
    pub(super) at: usize,
}

impl PartialEq for Candidate {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Candidate {}

impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> Ordering {
        self.d2.total_cmp(&other.d2).then(self.j.cmp(&other.j))
    }
}

impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The `k` best candidates seen so far, the worst on top.
struct Best {
    k: usize,
    heap: BinaryHeap<Candidate>,
}

impl Best {
    fn offer(&mut self, c: Candidate) {
        if self.heap.len() < self.k {
            self.heap.push(c);
        } else if self.heap.peek().is_some_and(|worst| c < *worst) {
            self.heap.pop();
            self.heap.push(c);
        }
    }

    /// The `k`-th best, once there are `k`.
    fn worst(&self) -> Option<Candidate> {
        self.heap
            .peek()
            .copied()
            .filter(|_| self.heap.len() == self.k)
    }
}

/// The k-nearest-neighbour graph (see [`Links::Nearest`](super::Links::Nearest)).
///
/// Cells of side `max(√(W·H·k/n), max(W, H)·k/n)` (`W×H` the bounding box of
/// the offsets) hold about `k` followers each; each follower searches rings of
/// cells around its own until its `k`-th candidate is nearer than any follower
/// in an unvisited ring can be. `O(n·k log k)` expected for evenly spread offsets.
pub(super) fn nearest(offsets: &[[f64; 2]], k: usize, weight: f64) -> Vec<(usize, usize, f64)> {
    let n = offsets.len();
    assert!(k >= 1 && k < n, "k = {k} must be in 1…n−1");
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for o in offsets {
        lo = [lo[0].min(o[0]), lo[1].min(o[1])];
        hi = [hi[0].max(o[0]), hi[1].max(o[1])];
    }
    let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
    let per = k as f64 / n as f64;
    let side = (w * h * per).sqrt().max(w.max(h) * per);
    let side = if side > 0.0 && side.is_finite() {
        side
    } else {
        1.0
    };
    let cells = Cells::new(offsets, side);
    let points = &cells.points;
    // By position p: `picks[p·k..(p + 1)·k]` the positions of the k nearest,
    // nearest first; `kth[p]` the k-th nearest, so that q is among p's picks
    // iff its candidate is ≤ kth[p].
    let mut picks = vec![0usize; n * k];
    let mut kth = vec![
        Candidate {
            d2: 0.0,
            j: 0,
            at: 0
        };
        n
    ];
    let mut best = Best {
        k,
        heap: BinaryHeap::with_capacity(k + 1),
    };
    for (p, &o) in points.iter().enumerate() {
        best.heap.clear();
        let key = cells.key(o);
        let reach = (key.0.saturating_sub(cells.low[0]))
            .max(cells.high[0].saturating_sub(key.0))
            .max(key.1.saturating_sub(cells.low[1]))
            .max(cells.high[1].saturating_sub(key.1));
        let mut r = 0;
        loop {
            for cell in cells.ring(key, r) {
                for q in cell.filter(|&q| q != p) {
                    best.offer(Candidate {
                        d2: distance2(o, points[q]),
                        j: cells.members[q],
                        at: q,
                    });
                }
            }
            // A follower not seen yet lies beyond ring r: more than r cells away.
            let bound = r as f64 * cells.side * (1.0 - CELL_MARGIN);
            let done = best.worst().is_some_and(|c| c.d2 <= bound * bound);
            if done || r >= reach {
                break;
            }
            r += 1;
        }
        kth[p] = best.worst().unwrap_or(kth[p]);
        for slot in picks[p * k..(p + 1) * k].iter_mut().rev() {
            if let Some(c) = best.heap.pop() {
                *slot = c.at;
            }
        }
    }
    let mut out = Vec::with_capacity(n * k);
    for (p, &i) in cells.members.iter().enumerate() {
        for &q in &picks[p * k..(p + 1) * k] {
            let j = cells.members[q];
            if j > i {
                out.push((i, j, weight));
            } else {
                // Made by j already if j picked i too.
                let mutual = Candidate {
                    d2: distance2(points[q], points[p]),
                    j: i,
                    at: p,
                } <= kth[q];
                if !mutual {
                    out.push((j, i, weight));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::scenario::swarm::cells::distance2;
    use crate::scenario::swarm::testing::{as_set, some_offsets};
    use crate::scenario::swarm::{Links, Shape, links, offsets};
    use proptest::prelude::*;
    use std::collections::BTreeSet;

    /// Brute force: follower i's k nearest by (distance², number).
    fn nearest_brute(o: &[[f64; 2]], k: usize) -> BTreeSet<(usize, usize)> {
        let mut out = BTreeSet::new();
        for i in 0..o.len() {
            let mut others: Vec<usize> = (0..o.len()).filter(|&j| j != i).collect();
            others.sort_by(|&a, &b| {
                distance2(o[i], o[a])
                    .total_cmp(&distance2(o[i], o[b]))
                    .then(a.cmp(&b))
            });
            for &j in &others[..k] {
                out.insert((i.min(j), i.max(j)));
            }
        }
        out
    }

    proptest! {
        #[test]
        fn nearest_agrees_with_brute_force(o in some_offsets(), k in 1usize..12) {
            let k = k.min(o.len() - 1);
            let fast = links(Links::Nearest { k }, &o, 1.0);
            prop_assert_eq!(as_set(&fast), nearest_brute(&o, k));
        }
    }

    #[test]
    fn nearest_on_a_line_of_five() {
        // k = 2 on a line of 5: the inner followers pick their two neighbours,
        // the end ones the next two inwards (1 picks 2 and 3, 5 picks 4 and 3).
        let o = offsets(Shape::Line, 5, 1.0);
        let set = as_set(&links(Links::Nearest { k: 2 }, &o, 1.0));
        let expected: BTreeSet<(usize, usize)> =
            [(0, 1), (0, 2), (1, 2), (2, 3), (2, 4), (3, 4)].into();
        assert_eq!(set, expected);
    }
}
