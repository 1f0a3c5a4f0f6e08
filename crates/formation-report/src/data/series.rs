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

/// Smallest and largest finite value, `None` when there is none.
pub(crate) fn finite_bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}
