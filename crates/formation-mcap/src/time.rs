//! Times in `run.mcap`: a run's time `t` (s, from 0 at its start), as the
//! nanoseconds of MCAP log times and Foxglove timestamps. They are not Unix
//! times: Foxglove shows the run starting at 1970-01-01 00:00:00 UTC.

use serde::Serialize;

/// `t` (s, from the run's start) in whole nanoseconds, `round(t · 10⁹)`; 0 for
/// a negative or non-finite `t`, which no run has.
///
/// ```
/// assert_eq!(formation_mcap::time::nanoseconds(0.05), 50_000_000);
/// assert_eq!(formation_mcap::time::nanoseconds(300.0), 300_000_000_000);
/// ```
pub fn nanoseconds(t: f64) -> u64 {
    let ns = (t * 1e9).round();
    if ns.is_finite() && ns > 0.0 {
        ns as u64
    } else {
        0
    }
}

/// A Foxglove `time`: whole seconds and nanoseconds since the run's start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Timestamp {
    /// Whole seconds.
    pub sec: u64,
    /// Nanoseconds within the second, `0..10⁹`.
    pub nsec: u32,
}

impl Timestamp {
    /// The timestamp of `ns` nanoseconds.
    pub fn of_nanoseconds(ns: u64) -> Self {
        Self {
            sec: ns / 1_000_000_000,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nanoseconds_round_to_the_nearest() {
        assert_eq!(nanoseconds(0.0), 0);
        // 0.1 · 3 is 0.30000000000000004 in f64; it is still 300 ms.
        assert_eq!(nanoseconds(0.1 * 3.0), 300_000_000);
        assert_eq!(nanoseconds(-1.0), 0);
        assert_eq!(nanoseconds(f64::NAN), 0);
        let t = Timestamp::of_nanoseconds(12_345_000_000);
        assert_eq!((t.sec, t.nsec), (12, 345_000_000));
    }
}
