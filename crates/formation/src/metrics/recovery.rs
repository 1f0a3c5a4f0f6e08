//! How long the formation takes to come back after each temporary fault of
//! the network (docs/method.md §15.5).
//!
//! After a fault ends at `to`, the formation is back at the first step `t_k ≥
//! to` from which `max_i ρ_i ≤ settle` holds until the next fault starts (or
//! the run ends) — the convergence time of docs/method.md §10, restarted at
//! the end of the fault.

use crate::metrics::summary::RecoverySummary;

/// One fault's window: from its end to the start of the next one.
#[derive(Debug, Clone, PartialEq)]
struct Window {
    from: f64,
    to: f64,
    /// The first start of a fault after `to`, or `+∞`.
    until: f64,
    /// The first and last steps recorded in `[to, until)`.
    first: Option<usize>,
    last: Option<usize>,
    /// The last of them with `max_i ρ_i > settle`.
    unsettled: Option<usize>,
}

/// The windows after every fault of a run, fed each step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recoveries {
    windows: Vec<Window>,
}

impl Recoveries {
    /// The windows after faults over `(from, to)` (s), in the order given.
    pub fn new(faults: impl IntoIterator<Item = (f64, f64)>) -> Self {
        let faults: Vec<(f64, f64)> = faults.into_iter().collect();
        let windows = faults
            .iter()
            .map(|&(from, to)| Window {
                from,
                to,
                until: faults
                    .iter()
                    .map(|&(start, _)| start)
                    .filter(|&start| start >= to)
                    .fold(f64::INFINITY, f64::min),
                first: None,
                last: None,
                unsettled: None,
            })
            .collect();
        Self { windows }
    }

    /// Step `k` at `t` (s), and whether the formation was out (`max_i ρ_i >
    /// settle`) then.
    pub fn record(&mut self, k: usize, t: f64, out: bool) {
        for w in &mut self.windows {
            if (w.to..w.until).contains(&t) {
                w.first.get_or_insert(k);
                w.last = Some(k);
                if out {
                    w.unsettled = Some(k);
                }
            }
        }
    }

    /// Each fault's recovery, at step `dt` (s).
    pub fn summary(&self, dt: f64) -> Vec<RecoverySummary> {
        self.windows
            .iter()
            .map(|w| {
                let back = match (w.first, w.unsettled) {
                    (None, _) => None,
                    (Some(first), None) => Some(first),
                    (Some(_), Some(k)) if Some(k) == w.last => None,
                    (Some(_), Some(k)) => Some(k + 1),
                };
                let recovered_at = back.map(|k| k as f64 * dt);
                RecoverySummary {
                    from: w.from,
                    to: w.to,
                    recovered_at,
                    recovery_time: recovered_at.map(|t| t - w.to),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steps of 0.5 s; a fault over [1, 2), another over [4, 5).
    #[test]
    fn back_when_settled_until_the_next_fault_by_hand() {
        let mut r = Recoveries::new([(1.0, 2.0), (4.0, 5.0)]);
        // Out at 2.0 and 2.5, in from 3.0; the second fault's window never
        // settles (out at its last step, 6.0).
        let out = [
            false, false, true, true, true, true, false, false, true, true, true, true, true,
        ];
        for (k, &o) in out.iter().enumerate() {
            r.record(k, 0.5 * k as f64, o);
        }
        let s = r.summary(0.5);
        assert_eq!(
            (s[0].recovered_at, s[0].recovery_time),
            (Some(3.0), Some(1.0))
        );
        assert_eq!((s[1].from, s[1].to, s[1].recovered_at), (4.0, 5.0, None));
        // In from its end: back at once. A fault ending after the run: no step.
        let mut r = Recoveries::new([(0.0, 0.5), (9.0, 10.0)]);
        for k in 0..4 {
            r.record(k, 0.5 * k as f64, k == 0);
        }
        let s = r.summary(0.5);
        assert_eq!(s[0].recovery_time, Some(0.0));
        assert_eq!(s[1].recovered_at, None);
        assert!(Recoveries::new([]).summary(0.5).is_empty());
    }
}
