//! The distribution of a set of values (docs/method.md §13): the minimum,
//! three percentiles and the maximum, in O(n), for summaries of large teams
//! ([`crate::metrics::summary::FollowerDistribution`]).

use serde::{Deserialize, Serialize};
use std::cmp::Ordering;

/// The minimum, median, 90th and 99th percentiles and maximum of a set of
/// values.
///
/// Values are ordered by [`f64::total_cmp`] (a NaN sorts above +∞, or below −∞
/// when its sign bit is set; −0 below +0). Percentiles follow the
/// nearest-rank rule: of `n` values sorted in increasing order, the `p`-th
/// percentile is the value of rank `⌈p/100 · n⌉` (ranks from 1). So with
/// `n = 10`, `p50` is the 5th smallest value, `p90` the 9th and `p99` the 10th;
/// with one value, all five are that value. Every field is one of the values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Distribution {
    /// The smallest value.
    pub min: f64,
    /// The median: rank `⌈n/2⌉`.
    pub p50: f64,
    /// The 90th percentile: rank `⌈0.9 n⌉`.
    pub p90: f64,
    /// The 99th percentile: rank `⌈0.99 n⌉`.
    pub p99: f64,
    /// The largest value.
    pub max: f64,
}

/// The 0-based index, in sorted order, of the nearest-rank `p`-th percentile
/// of `n > 0` values: rank `⌈p·n/100⌉`, in exact integer arithmetic.
fn rank_index(p: usize, n: usize) -> usize {
    (p * n).div_ceil(100).max(1) - 1
}

impl Distribution {
    /// The distribution of `values` (see [`Distribution`] for the rule), `None`
    /// when there are none. Runs in O(n) expected time and allocates nothing;
    /// it reorders `values`.
    pub fn of(values: &mut [f64]) -> Option<Distribution> {
        let n = values.len();
        let extreme = |pick: Ordering| {
            values
                .iter()
                .copied()
                .reduce(|a, b| if b.total_cmp(&a) == pick { b } else { a })
        };
        let min = extreme(Ordering::Less)?;
        let max = extreme(Ordering::Greater)?;
        // Each selection leaves the larger values after the one it places, so
        // the next (a higher rank) is selected among those only.
        let mut start = 0;
        let mut percentile = |p: usize| {
            let at = rank_index(p, n);
            if at >= start {
                values[start..].select_nth_unstable_by(at - start, f64::total_cmp);
                start = at + 1;
            }
            values[at]
        };
        Some(Distribution {
            min,
            p50: percentile(50),
            p90: percentile(90),
            p99: percentile(99),
            max,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn nothing_has_no_distribution() {
        assert_eq!(Distribution::of(&mut []), None);
    }

    #[test]
    fn one_value_is_every_statistic() {
        let d = Distribution::of(&mut [2.5]).unwrap();
        assert_eq!(
            d,
            Distribution {
                min: 2.5,
                p50: 2.5,
                p90: 2.5,
                p99: 2.5,
                max: 2.5
            }
        );
    }

    #[test]
    fn nearest_rank_by_hand() {
        // 1..=10 shuffled: p50 rank 5, p90 rank 9, p99 rank ⌈9.9⌉ = 10.
        let mut v = [7.0, 3.0, 10.0, 1.0, 9.0, 2.0, 8.0, 5.0, 4.0, 6.0];
        let d = Distribution::of(&mut v).unwrap();
        assert_eq!(
            (d.min, d.p50, d.p90, d.p99, d.max),
            (1.0, 5.0, 9.0, 10.0, 10.0)
        );
        // 1..=100: ranks 50, 90, 99 exactly.
        let mut v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        let d = Distribution::of(&mut v).unwrap();
        assert_eq!(
            (d.min, d.p50, d.p90, d.p99, d.max),
            (1.0, 50.0, 90.0, 99.0, 100.0)
        );
        // 1..=101: ranks ⌈50.5⌉ = 51, ⌈90.9⌉ = 91, ⌈99.99⌉ = 100.
        let mut v: Vec<f64> = (1..=101).map(f64::from).collect();
        let d = Distribution::of(&mut v).unwrap();
        assert_eq!((d.p50, d.p90, d.p99), (51.0, 91.0, 100.0));
        // Two values: ranks 1, 2, 2.
        let d = Distribution::of(&mut [4.0, -1.0]).unwrap();
        assert_eq!(
            (d.min, d.p50, d.p90, d.p99, d.max),
            (-1.0, -1.0, 4.0, 4.0, 4.0)
        );
        // Three values with ties: ranks 2, 3, 3.
        let d = Distribution::of(&mut [0.5, 0.5, 0.25]).unwrap();
        assert_eq!(
            (d.min, d.p50, d.p90, d.p99, d.max),
            (0.25, 0.5, 0.5, 0.5, 0.5)
        );
    }

    #[test]
    fn nan_and_signed_zeros_follow_total_order() {
        let d = Distribution::of(&mut [f64::NAN, 0.0, -0.0, 1.0]).unwrap();
        assert!(d.max.is_nan() && d.p99.is_nan() && d.p90.is_nan());
        assert_eq!(d.min.to_bits(), (-0.0f64).to_bits());
        // Rank 2 of [−0, +0, 1, NaN].
        assert_eq!(d.p50.to_bits(), 0.0f64.to_bits());
    }

    #[test]
    fn it_serializes_under_the_field_names() {
        let d = Distribution::of(&mut [1.0, 2.0]).unwrap();
        let json = serde_json::to_value(d).unwrap();
        assert_eq!(
            json,
            serde_json::json!({"min": 1.0, "p50": 1.0, "p90": 2.0, "p99": 2.0, "max": 2.0})
        );
    }

    /// The statistics of a full sort by `total_cmp`, by the nearest rank.
    fn by_sorting(values: &[f64]) -> (f64, f64, f64, f64, f64) {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        // The smallest rank r (from 1) with r ≥ p·n/100.
        let rank = |p: usize| sorted[(1..=n).find(|&r| 100 * r >= p * n).unwrap() - 1];
        (sorted[0], rank(50), rank(90), rank(99), sorted[n - 1])
    }

    proptest! {
        #[test]
        fn selection_agrees_with_a_full_sort(
            values in proptest::collection::vec(
                prop_oneof![
                    -1e6f64..1e6,
                    Just(0.0),
                    Just(-0.0),
                    Just(1.0),
                    Just(f64::INFINITY),
                    Just(f64::NEG_INFINITY),
                    Just(f64::NAN),
                ],
                1..400,
            )
        ) {
            let mut work = values.clone();
            let d = Distribution::of(&mut work).unwrap();
            let (min, p50, p90, p99, max) = by_sorting(&values);
            for (got, want) in [(d.min, min), (d.p50, p50), (d.p90, p90), (d.p99, p99), (d.max, max)] {
                prop_assert_eq!(got.to_bits(), want.to_bits());
            }
            // Only reordered.
            work.sort_by(f64::total_cmp);
            let mut sorted = values;
            sorted.sort_by(f64::total_cmp);
            prop_assert_eq!(
                work.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                sorted.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
        }
    }
}
