//! Downsampling for drawing, without hiding peaks: the rows of a time series are
//! cut into at most [`BUCKETS`] buckets and each line keeps, per bucket, its
//! minimum and its maximum (in time order). Paths and replay frames, which are
//! smooth, are decimated uniformly: [`picked`] rows, evenly spread.

use super::series::Line;

/// Buckets per line: a line has at most twice as many points.
pub const BUCKETS: usize = 1000;
/// Points per trajectory, at most.
pub const PATH_POINTS: usize = 4000;
/// Frames of the replay, at most.
pub const FRAMES: usize = 1500;
/// Formation snapshots drawn on the trajectory figure.
pub const SNAPSHOTS: usize = 5;

/// Min/max-per-bucket downsampling of one line, fed row by row.
#[derive(Debug, Clone)]
pub(super) struct Bucketed {
    rows: usize,
    line: Line,
    bucket: Option<usize>,
    /// `(t, v)` of the current bucket's minimum and maximum.
    low: (f64, f64),
    high: (f64, f64),
}

impl Bucketed {
    /// An empty line of a time series of `rows` rows.
    pub(super) fn new(rows: usize) -> Self {
        Self {
            rows,
            line: Line::default(),
            bucket: None,
            low: (0.0, f64::INFINITY),
            high: (0.0, f64::NEG_INFINITY),
        }
    }

    fn flush(&mut self) {
        if self.bucket.is_none() {
            return;
        }
        let (a, b) = if self.low.0 <= self.high.0 {
            (self.low, self.high)
        } else {
            (self.high, self.low)
        };
        for (i, (t, v)) in [a, b].into_iter().enumerate() {
            if i == 0 || t != a.0 {
                self.line.t.push(t);
                self.line.v.push(v);
            }
        }
        self.low = (0.0, f64::INFINITY);
        self.high = (0.0, f64::NEG_INFINITY);
    }

    /// Adds the value `v` at time `t` of row `row`.
    pub(super) fn push(&mut self, row: usize, t: f64, v: f64) {
        let bucket = row * BUCKETS / self.rows.max(1);
        if self.bucket != Some(bucket) {
            self.flush();
            self.bucket = Some(bucket);
        }
        if v < self.low.1 {
            self.low = (t, v);
        }
        if v > self.high.1 {
            self.high = (t, v);
        }
    }

    /// The downsampled line.
    pub(super) fn finish(mut self) -> Line {
        self.flush();
        self.line
    }
}

/// Whether row `row` of `rows` is one of `count` evenly spread picks (the first
/// and last rows always are).
pub(super) fn picked(row: usize, rows: usize, count: usize) -> bool {
    if rows <= count || row + 1 == rows {
        return true;
    }
    let every = (rows - 1).div_ceil(count.max(2) - 1);
    row.is_multiple_of(every)
}
