//! What a figure draws of a run: time series and planar paths.

/// A time series ready to draw.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Line {
    /// Times, s, increasing.
    pub t: Vec<f64>,
    /// Values.
    pub v: Vec<f64>,
}

impl Line {
    /// Smallest and largest value, `None` when empty.
    pub fn range(&self) -> Option<(f64, f64)> {
        finite_bounds(self.v.iter().copied())
    }
}

/// A planar path.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Path2 {
    /// m
    pub x: Vec<f64>,
    /// m
    pub y: Vec<f64>,
}

/// A time interval `[start, end)`, s; `end` is `None` when it lasts to the
/// end of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// s
    pub start: f64,
    /// s, excluded; `None`: to the end of the run.
    pub end: Option<f64>,
}

/// The intervals during which a flag of a time series is set, fed row by row:
/// a row's flag holds from its time to the next row's, so a flag set in rows
/// `a..b` (and not in row `b`) gives `[t_a, t_b)`, and one still set in the
/// last row an interval to the end of the run.
#[derive(Debug, Clone, Default)]
pub(super) struct Intervals {
    done: Vec<Interval>,
    open: Option<f64>,
}

impl Intervals {
    /// The flag at time `t` (rows in increasing time).
    pub(super) fn push(&mut self, t: f64, set: bool) {
        match (self.open, set) {
            (None, true) => self.open = Some(t),
            (Some(start), false) => {
                self.done.push(Interval {
                    start,
                    end: Some(t),
                });
                self.open = None;
            }
            _ => {}
        }
    }

    /// The intervals, in time order.
    pub(super) fn finish(mut self) -> Vec<Interval> {
        if let Some(start) = self.open {
            self.done.push(Interval { start, end: None });
        }
        self.done
    }
}

/// The intervals during which `flags` are set, the flag of each row `(t, set)`
/// holding until the next row's time (as [`BodySeries::saturated`](super::BodySeries::saturated)
/// is computed from `rk_saturated`).
///
/// ```
/// use formation_report::data::{Interval, set_intervals};
/// let flags = [(0.0, false), (0.1, true), (0.2, true), (0.3, false), (0.4, true)];
/// assert_eq!(
///     set_intervals(flags),
///     [
///         Interval { start: 0.1, end: Some(0.3) },
///         Interval { start: 0.4, end: None },
///     ]
/// );
/// ```
pub fn set_intervals(flags: impl IntoIterator<Item = (f64, bool)>) -> Vec<Interval> {
    let mut intervals = Intervals::default();
    for (t, set) in flags {
        intervals.push(t, set);
    }
    intervals.finish()
}

/// Smallest and largest finite value, `None` when there is none.
pub(crate) fn finite_bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}
