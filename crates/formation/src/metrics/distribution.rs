//! Distributions of per-follower quantities, for summaries of large teams: the
//! minimum, three percentiles and the maximum of each quantity of
//! [`FollowerSummary`], in O(n).
//!
//! A summary lists every follower up to [`PER_FOLLOWER_LIST_UP_TO`] of them;
//! above, it gives the [`FollowerDistribution`] instead.

use crate::metrics::{FollowerSummary, Summary};
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;

/// Summaries list every follower up to this many followers; larger teams get a
/// [`FollowerDistribution`] instead.
pub const PER_FOLLOWER_LIST_UP_TO: usize = 50;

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

/// The distribution over the followers of each quantity of
/// [`FollowerSummary`] (same names, same units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowerDistribution {
    /// `ρ_i(t_N)`, m.
    pub final_position_error: Distribution,
    /// `|wrap(θ_i − θ_0)|` at `t_N`, rad.
    pub final_heading_error: Distribution,
    /// `‖(x̂_i, ŷ_i) − p_0‖` at `t_N` (0 in global mode), m.
    pub final_estimation_error: Distribution,
    /// Peak linear accelerations, m/s².
    pub peak_linear_accel: Distribution,
    /// Peak angular accelerations, rad/s².
    pub peak_angular_accel: Distribution,
    /// `v` at `t = 0`, m/s.
    pub initial_v: Distribution,
    /// `ω` at `t = 0`, rad/s.
    pub initial_omega: Distribution,
    /// Largest `|v_i|`, m/s.
    pub max_abs_v: Distribution,
    /// Largest `|ω_i|`, rad/s.
    pub max_abs_omega: Distribution,
}

impl FollowerDistribution {
    /// The distributions of `followers`' quantities, `None` when there are no
    /// followers. O(n) per quantity, with one scratch buffer of `n` values.
    pub fn of(followers: &[FollowerSummary]) -> Option<Self> {
        Self::from_fn(followers.len(), |i| followers[i].clone())
    }

    /// The distributions over `n` followers whose summaries `follower(i)` gives
    /// (`i` from 0), without holding them all: `follower` is called once per
    /// follower and quantity. `None` when `n = 0`.
    pub fn from_fn(n: usize, follower: impl Fn(usize) -> FollowerSummary) -> Option<Self> {
        if n == 0 {
            return None;
        }
        let mut scratch = Vec::with_capacity(n);
        let mut of = |quantity: fn(&FollowerSummary) -> f64| {
            scratch.clear();
            scratch.extend((0..n).map(|i| quantity(&follower(i))));
            Distribution::of(&mut scratch)
        };
        Some(Self {
            final_position_error: of(|f| f.final_position_error)?,
            final_heading_error: of(|f| f.final_heading_error)?,
            final_estimation_error: of(|f| f.final_estimation_error)?,
            peak_linear_accel: of(|f| f.peak_linear_accel)?,
            peak_angular_accel: of(|f| f.peak_angular_accel)?,
            initial_v: of(|f| f.initial_v)?,
            initial_omega: of(|f| f.initial_omega)?,
            max_abs_v: of(|f| f.max_abs_v)?,
            max_abs_omega: of(|f| f.max_abs_omega)?,
        })
    }

    /// The per-follower distribution of `summary`: the one it holds, or else
    /// the one of its per-follower list; `None` without followers.
    pub fn of_summary(summary: &Summary) -> Option<Self> {
        summary
            .per_follower_distribution
            .clone()
            .or_else(|| Self::of(summary.per_follower.as_deref()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn follower(id: usize, x: f64) -> FollowerSummary {
        FollowerSummary {
            id,
            final_position_error: x,
            final_heading_error: 2.0 * x,
            final_estimation_error: -x,
            peak_linear_accel: x + 1.0,
            peak_angular_accel: x * x,
            initial_v: 3.0,
            initial_omega: x - 10.0,
            max_abs_v: 100.0 - x,
            max_abs_omega: x / 4.0,
            network: None,
        }
    }

    #[test]
    fn nothing_has_no_distribution() {
        assert_eq!(Distribution::of(&mut []), None);
        assert_eq!(FollowerDistribution::of(&[]), None);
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
    fn every_follower_quantity_has_its_distribution() {
        // x = 1..=20, listed out of order.
        let followers: Vec<FollowerSummary> = (1..=20)
            .map(|k| follower(k, f64::from(((k * 7) % 20 + 1) as u32)))
            .collect();
        let d = FollowerDistribution::of(&followers).unwrap();
        // Ranks 10, 18, 20 of 20.
        let stats = |d: Distribution| (d.min, d.p50, d.p90, d.p99, d.max);
        assert_eq!(stats(d.final_position_error), (1.0, 10.0, 18.0, 20.0, 20.0));
        assert_eq!(stats(d.final_heading_error), (2.0, 20.0, 36.0, 40.0, 40.0));
        assert_eq!(
            stats(d.final_estimation_error),
            (-20.0, -11.0, -3.0, -1.0, -1.0)
        );
        assert_eq!(stats(d.peak_linear_accel), (2.0, 11.0, 19.0, 21.0, 21.0));
        assert_eq!(
            stats(d.peak_angular_accel),
            (1.0, 100.0, 324.0, 400.0, 400.0)
        );
        assert_eq!(stats(d.initial_v), (3.0, 3.0, 3.0, 3.0, 3.0));
        assert_eq!(stats(d.initial_omega), (-9.0, 0.0, 8.0, 10.0, 10.0));
        assert_eq!(stats(d.max_abs_v), (80.0, 89.0, 97.0, 99.0, 99.0));
        assert_eq!(stats(d.max_abs_omega), (0.25, 2.5, 4.5, 5.0, 5.0));
    }

    #[test]
    fn it_serializes_under_the_field_names() {
        let d = Distribution::of(&mut [1.0, 2.0]).unwrap();
        let json = serde_json::to_value(d).unwrap();
        assert_eq!(
            json,
            serde_json::json!({"min": 1.0, "p50": 1.0, "p90": 2.0, "p99": 2.0, "max": 2.0})
        );
        let followers = [follower(1, 1.0), follower(2, 2.0)];
        let all = FollowerDistribution::of(&followers).unwrap();
        let back: FollowerDistribution =
            serde_json::from_value(serde_json::to_value(&all).unwrap()).unwrap();
        assert_eq!(back, all);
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
