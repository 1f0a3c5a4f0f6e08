//! The sweep's random numbers (docs/sweeps.md, "Seeds"): each run's seed, a
//! SplitMix64 output, and the values of `random` axes, ChaCha8 draws as
//! elsewhere in the crate.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// SplitMix64's increment, `⌊2⁶⁴/φ⌋` (odd).
pub const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function (Steele, Lea and Flood, 2014): the
/// generator's output for state `z`.
pub fn splitmix64_mix(z: u64) -> u64 {
    let z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    let z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of run `index` (from 0) of a sweep of seed `seed`: the
/// `(index + 1)`-th output of SplitMix64 started at `seed`, shifted right one
/// bit so that it is a TOML integer (`0 ≤ seed < 2⁶³`):
/// `mix(seed + (index + 1)·γ) >> 1`, with wrapping arithmetic and
/// `γ` = [`GOLDEN_GAMMA`].
///
/// ```
/// use formation::sweep::seeds::run_seed;
/// // SplitMix64 from 0 first gives 0xE220A8397B1DCDAF.
/// assert_eq!(run_seed(0, 0), 0xE220_A839_7B1D_CDAF >> 1);
/// ```
pub fn run_seed(seed: u64, index: usize) -> u64 {
    let steps = (index as u64).wrapping_add(1);
    splitmix64_mix(seed.wrapping_add(steps.wrapping_mul(GOLDEN_GAMMA))) >> 1
}

/// The distribution of a `random` axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// `low + (high − low)·u`, `u` uniform in `[0, 1)`.
    Uniform {
        /// The smallest value.
        low: f64,
        /// The bound the values stay below (or `low` itself when equal).
        high: f64,
    },
    /// `mean + std·z`, `z` standard normal.
    Normal {
        /// The mean.
        mean: f64,
        /// The standard deviation, ≥ 0.
        std: f64,
    },
}

/// The `count` values of the `random` axis at position `axis` (from 0) of a
/// sweep of seed `seed`: drawn in order from `ChaCha8Rng::seed_from_u64(seed)`
/// on stream `axis`, each uniform value from one `rng.random::<f64>()` in
/// `[0, 1)`, each normal one from one `rng.sample(StandardNormal)`
/// (`rand_distr`'s ziggurat).
pub fn draw(seed: u64, axis: usize, distribution: Distribution, count: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(axis as u64);
    (0..count)
        .map(|_| match distribution {
            Distribution::Uniform { low, high } => low + (high - low) * rng.random::<f64>(),
            Distribution::Normal { mean, std } => {
                let z: f64 = rng.sample(StandardNormal);
                mean + std * z
            }
        })
        .collect()
}

/// `count` evenly spaced values from `start` to `stop`, both included:
/// `start + (stop − start)·k/(count − 1)` for `k = 0…count−1`, the last
/// exactly `stop`; `[start]` when `count = 1`.
pub fn linspace(start: f64, stop: f64, count: usize) -> Vec<f64> {
    (0..count)
        .map(|k| {
            if k == 0 {
                start
            } else if k + 1 == count {
                stop
            } else {
                start + (stop - start) * k as f64 / (count - 1) as f64
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_seeds_are_splitmix64_outputs_by_hand() {
        // SplitMix64's published first output from state 0.
        assert_eq!(splitmix64_mix(GOLDEN_GAMMA), 0xE220_A839_7B1D_CDAF);
        // Computed by hand (Python, 64-bit wrapping) from the definition.
        assert_eq!(
            [0, 1, 2, 3].map(|i| run_seed(0, i)),
            [
                8_147_104_208_329_303_767,
                3_980_143_261_097_177_850,
                243_808_509_735_772_839,
                8_954_805_688_390_271_222
            ]
        );
        assert_eq!(
            [0, 1, 2, 3].map(|i| run_seed(7, i)),
            [
                3_595_544_800_446_187_243,
                154_844_686_297_477_902,
                8_308_050_873_407_804_673,
                5_376_582_964_150_736_101
            ]
        );
        assert!((0..1000).all(|i| run_seed(u64::MAX, i) < 1 << 63));
    }

    #[test]
    fn linspace_includes_both_ends() {
        assert_eq!(linspace(0.0, 1.0, 5), [0.0, 0.25, 0.5, 0.75, 1.0]);
        assert_eq!(linspace(3.0, 9.0, 1), [3.0]);
        assert_eq!(linspace(0.1, 0.7, 3), [0.1, 0.1 + 0.6 * 0.5, 0.7]);
        assert!(linspace(0.0, 1.0, 0).is_empty());
    }

    #[test]
    fn draws_follow_the_documented_generator() {
        let u = draw(
            7,
            1,
            Distribution::Uniform {
                low: 2.0,
                high: 4.0,
            },
            3,
        );
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        rng.set_stream(1);
        let by_hand: Vec<f64> = (0..3).map(|_| 2.0 + 2.0 * rng.random::<f64>()).collect();
        assert_eq!(u, by_hand);
        assert!(u.iter().all(|x| (2.0..4.0).contains(x)));
        // Another axis, another stream; the same axis, the same numbers.
        assert_ne!(
            draw(
                7,
                0,
                Distribution::Uniform {
                    low: 2.0,
                    high: 4.0
                },
                3
            ),
            u
        );
        let n = draw(
            7,
            2,
            Distribution::Normal {
                mean: 1.0,
                std: 0.0,
            },
            4,
        );
        assert_eq!(n, [1.0; 4]);
        let n = draw(
            9,
            0,
            Distribution::Normal {
                mean: 0.0,
                std: 1.0,
            },
            2000,
        );
        let mean = n.iter().sum::<f64>() / 2000.0;
        assert!(mean.abs() < 0.1, "{mean}");
    }
}
