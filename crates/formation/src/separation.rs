//! The smallest distance between any two robots (SPEC §10's minimum
//! separation), in `O(m)` expected time for `m` robots rather than `O(m²)`.
//!
//! The robots are bucketed into a uniform grid of square cells of side `h`,
//! chosen so that there are about as many cells as robots. Any two robots closer
//! than `h` lie in the same or in neighbouring cells, so scanning each robot's
//! 3 × 3 block of cells finds the closest pair whenever its distance is below
//! `h`; otherwise the grid is coarsened (`h` doubled) and the scan repeated.

/// Scratch space for closest-pair queries on up to `capacity` points; a query
/// allocates nothing.
#[derive(Debug, Clone)]
pub struct ClosestPair {
    points: Vec<[f64; 2]>,
    cell: Vec<u32>,
    /// Points sorted by cell: cell `c` holds `order[start[c]…start[c+1]]`.
    start: Vec<u32>,
    order: Vec<u32>,
}

impl ClosestPair {
    /// Scratch for up to `capacity` points.
    pub fn new(capacity: usize) -> Self {
        Self {
            points: Vec::with_capacity(capacity),
            cell: vec![0; capacity],
            start: vec![0; 3 * capacity + 3],
            order: vec![0; capacity],
        }
    }

    /// Bytes held.
    pub fn heap_bytes(&self) -> usize {
        16 * self.points.capacity() + 4 * (self.cell.len() + self.start.len() + self.order.len())
    }

    /// The smallest distance between two of `points` (at most the capacity);
    /// `None` for fewer than two.
    pub fn distance(&mut self, points: impl Iterator<Item = [f64; 2]>) -> Option<f64> {
        self.points.clear();
        self.points.extend(points);
        let m = self.points.len();
        assert!(m <= self.order.len(), "more points than the capacity");
        if m < 2 {
            return None;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &self.points {
            for a in 0..2 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        if !(w.is_finite() && h.is_finite()) {
            return Some(f64::NAN);
        }
        let mf = m as f64;
        let mut side = (w * h / mf).sqrt().max(w.max(h) / mf);
        if side == 0.0 {
            return Some(0.0);
        }
        loop {
            let gx = (w / side) as usize + 1;
            let gy = (h / side) as usize + 1;
            let best = self.scan(lo, side, gx, gy);
            if best < side || (gx == 1 && gy == 1) {
                return Some(best);
            }
            side *= 2.0;
        }
    }

    /// The closest distance among pairs in neighbouring cells of a `gx × gy`
    /// grid of side `side` whose corner is `lo` (exact when below `side`).
    fn scan(&mut self, lo: [f64; 2], side: f64, gx: usize, gy: usize) -> f64 {
        let m = self.points.len();
        let cells = gx * gy;
        let start = &mut self.start[..cells + 1];
        start.fill(0);
        for (i, p) in self.points.iter().enumerate() {
            let cx = (((p[0] - lo[0]) / side) as usize).min(gx - 1);
            let cy = (((p[1] - lo[1]) / side) as usize).min(gy - 1);
            let c = cy * gx + cx;
            self.cell[i] = c as u32;
            start[c + 1] += 1;
        }
        for c in 0..cells {
            start[c + 1] += start[c];
        }
        // Counting sort, filling each cell from its end.
        for i in (0..m).rev() {
            let c = self.cell[i] as usize;
            start[c + 1] -= 1;
            self.order[start[c + 1] as usize] = i as u32;
        }
        // After the fill loop start[c + 1] is cell c's first slot; restore ends.
        for c in 0..cells {
            start[c] = start[c + 1];
        }
        start[cells] = m as u32;
        let mut best = f64::INFINITY;
        for i in 0..m {
            let c = self.cell[i] as usize;
            let (cx, cy) = (c % gx, c / gx);
            let p = self.points[i];
            for ny in cy.saturating_sub(1)..=(cy + 1).min(gy - 1) {
                for nx in cx.saturating_sub(1)..=(cx + 1).min(gx - 1) {
                    let nc = ny * gx + nx;
                    for &j in &self.order[start[nc] as usize..start[nc + 1] as usize] {
                        let j = j as usize;
                        if j > i {
                            let q = self.points[j];
                            best = best.min((p[0] - q[0]).hypot(p[1] - q[1]));
                        }
                    }
                }
            }
        }
        best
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
                best = best.min((p[0] - q[0]).hypot(p[1] - q[1]));
            }
        }
        best
    }

    #[test]
    fn hand_computed_cases() {
        let mut c = ClosestPair::new(8);
        assert_eq!(c.distance([[1.0, 1.0]].into_iter()), None);
        assert_eq!(c.distance([[0.0, 0.0], [3.0, 4.0]].into_iter()), Some(5.0));
        // A vertical column: the bounding box has no width.
        let column = (0..6).map(|k| [2.0, k as f64 * 1.5]);
        assert_eq!(c.distance(column), Some(1.5));
        assert_eq!(c.distance([[1.0, 2.0], [1.0, 2.0], [5.0, 5.0]].into_iter()), Some(0.0));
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
            prop_assert_eq!(c.distance(points.iter().copied()), Some(brute(&points)));
        }
    }
}
