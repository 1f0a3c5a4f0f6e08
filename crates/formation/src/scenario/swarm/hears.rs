//! Which followers of a generated swarm hear the leader.

use super::cells::distance2;
use super::nearest::Candidate;

/// Which followers hear the leader.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HearsLeader {
    /// Followers `1…k`.
    First(usize),
    /// The `k` followers nearest the leader: the smallest `|o_i|`, ties by the
    /// smaller number.
    Nearest(usize),
    /// Every follower.
    All,
}

/// The followers that hear the leader, in increasing order. `O(n)` expected
/// (a selection, not a sort).
///
/// # Panics
/// If `k` is 0 or exceeds `n`.
pub fn hears_leader(rule: HearsLeader, offsets: &[[f64; 2]]) -> Vec<usize> {
    let n = offsets.len();
    match rule {
        HearsLeader::All => (0..n).collect(),
        HearsLeader::First(k) => {
            assert!(k >= 1 && k <= n, "k = {k} must be in 1…n = {n}");
            (0..k).collect()
        }
        HearsLeader::Nearest(k) => {
            assert!(k >= 1 && k <= n, "k = {k} must be in 1…n = {n}");
            let key = |i: usize| Candidate {
                d2: distance2([0.0; 2], offsets[i]),
                j: i,
                at: i,
            };
            let mut order: Vec<usize> = (0..n).collect();
            order.select_nth_unstable_by(k - 1, |&a, &b| key(a).cmp(&key(b)));
            let mut chosen = vec![false; n];
            for &i in &order[..k] {
                chosen[i] = true;
            }
            (0..n).filter(|&i| chosen[i]).collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::swarm::testing::some_offsets;
    use crate::scenario::swarm::{Shape, offsets};
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn nearest_to_the_leader_agrees_with_a_sort(o in some_offsets(), k in 1usize..80) {
            let k = k.min(o.len());
            let mut sorted: Vec<usize> = (0..o.len()).collect();
            sorted.sort_by(|&a, &b| {
                distance2([0.0; 2], o[a]).total_cmp(&distance2([0.0; 2], o[b])).then(a.cmp(&b))
            });
            let mut expected = sorted[..k].to_vec();
            expected.sort_unstable();
            prop_assert_eq!(hears_leader(HearsLeader::Nearest(k), &o), expected);
        }
    }

    #[test]
    fn hears_leader_first_and_all() {
        let o = offsets(Shape::Line, 4, 1.0);
        assert_eq!(hears_leader(HearsLeader::First(2), &o), [0, 1]);
        assert_eq!(hears_leader(HearsLeader::All, &o), [0, 1, 2, 3]);
        // Ties by number: followers 1 and 2 of the wedge are equally near.
        let o = offsets(Shape::Wedge, 4, 1.0);
        assert_eq!(hears_leader(HearsLeader::Nearest(1), &o), [0]);
        let o = offsets(Shape::Grid { columns: 3 }, 6, 1.0);
        // The middle of the first row, then its two ends.
        assert_eq!(hears_leader(HearsLeader::Nearest(1), &o), [1]);
        assert_eq!(hears_leader(HearsLeader::Nearest(2), &o), [0, 1]);
    }
}
