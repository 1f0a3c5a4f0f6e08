//! The smallest distance between any two robots (docs/method.md §10's minimum
//! separation), in `O(m log m)` for `m` robots rather than `O(m²)`.
//!
//! Robots `r` and `r + 1` are a pair too, so `δ = min_r ‖p_r − p_{r+1}‖` bounds
//! the answer from above. The robots are bucketed into square cells of side `δ`
//! (sorted by cell, so empty cells cost nothing, however long or thin the
//! formation): any pair closer than `δ` lies in the same or in neighbouring
//! cells, and a cell holds few robots, since they are at least the answer apart.
//! Each cell is compared with itself and with the four neighbours after it.

/// Scratch space for closest-pair queries; a query on at most as many points as
/// the previous largest one allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct ClosestPair {
    /// `(cell key, point)`, sorted.
    cells: Vec<(u64, u32)>,
}

impl ClosestPair {
    /// Scratch for up to `capacity` points.
    pub fn new(capacity: usize) -> Self {
        Self {
            cells: Vec::with_capacity(capacity),
        }
    }

    /// The smallest distance between two of the `m` points `point(0…m−1)`;
    /// `None` for fewer than two, NaN if a coordinate is not finite.
    pub fn distance(&mut self, m: usize, point: impl Fn(usize) -> [f64; 2]) -> Option<f64> {
        if m < 2 {
            return None;
        }
        if (0..m).flat_map(&point).any(|v| !v.is_finite()) {
            return Some(f64::NAN);
        }
        let squared = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
        let mut best = (1..m)
            .map(|i| squared(point(i - 1), point(i)))
            .fold(f64::INFINITY, f64::min);
        if best == 0.0 {
            return Some(0.0);
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in (0..m).map(&point) {
            for a in 0..2 {
                lo[a] = lo[a].min(q[a]);
                hi[a] = hi[a].max(q[a]);
            }
        }
        // Cells of side δ, coarser if the extent would not fit 31-bit indices.
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        let side = best.sqrt().max(extent / f64::from(1u32 << 30));
        let cell = |q: [f64; 2]| {
            let cx = ((q[0] - lo[0]) / side) as u64;
            let cy = ((q[1] - lo[1]) / side) as u64;
            (cx << 32) | cy
        };
        self.cells.clear();
        self.cells
            .extend((0..m).map(|i| (cell(point(i)), i as u32)));
        self.cells.sort_unstable();
        let cells = &self.cells;
        // The run of entries of cells `key…=last` (consecutive in sort order).
        let run = |key: u64, last: u64| {
            let start = cells.partition_point(|&(k, _)| k < key);
            let end = cells.partition_point(|&(k, _)| k <= last);
            &cells[start..end]
        };
        let mut start = 0;
        while start < m {
            let key = cells[start].0;
            let end = start + cells[start..].partition_point(|&(k, _)| k == key);
            let (cx, cy) = (key >> 32, key & 0xffff_ffff);
            let own = &cells[start..end];
            // This cell with itself and the one above it (next in order).
            let above = run(key, key + 1);
            let right = run(
                ((cx + 1) << 32) | cy.saturating_sub(1),
                ((cx + 1) << 32) | (cy + 1),
            );
            for (k, &(_, i)) in own.iter().enumerate() {
                let a = point(i as usize);
                for &(_, j) in above[k + 1..].iter().chain(right) {
                    best = best.min(squared(a, point(j as usize)));
                }
            }
            start = end;
        }
        Some(best.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(points: &[[f64; 2]]) -> f64 {
        let mut best = f64::INFINITY;
        for (i, p) in points.iter().enumerate() {
            for q in &points[i + 1..] {
                best = best.min(((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt());
            }
        }
        best
    }

    #[test]
    fn hand_computed_cases() {
        let mut c = ClosestPair::new(8);
        // The closest pair is not consecutive.
        let scattered = [[0.0, 0.0], [10.0, 0.0], [0.5, 0.2], [20.0, 5.0]];
        assert_eq!(
            c.distance(4, |i| scattered[i]),
            Some((0.5f64.powi(2) + 0.2f64.powi(2)).sqrt())
        );
        assert_eq!(c.distance(1, |_| [1.0, 1.0]), None);
        let two = [[0.0, 0.0], [3.0, 4.0]];
        assert_eq!(c.distance(2, |i| two[i]), Some(5.0));
        // A vertical column: the bounding box has no width.
        assert_eq!(c.distance(6, |k| [2.0, k as f64 * 1.5]), Some(1.5));
        let twins = [[5.0, 5.0], [1.0, 2.0], [1.0, 2.0]];
        assert_eq!(c.distance(3, |i| twins[i]), Some(0.0));
    }

    proptest! {
        #[test]
        fn agrees_with_every_pair(
            points in proptest::collection::vec((-50.0f64..50.0, -50.0f64..50.0), 2..200),
            squash in 0.0f64..1.0,
        ) {
            // Squashed clouds stress thin bounding boxes.
            let points: Vec<[f64; 2]> = points.iter().map(|&(x, y)| [x, y * squash]).collect();
            let mut c = ClosestPair::new(points.len());
            prop_assert_eq!(c.distance(points.len(), |i| points[i]), Some(brute(&points)));
        }
    }
}
