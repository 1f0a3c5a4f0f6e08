//! Who senses whom (docs/method.md §14.4): the points of a team hashed into
//! square cells as wide as the sensing radius, so that the robots within the
//! radius of one are found among the nine cells around its own, at a cost
//! bounded by the robots in range rather than by the team's size.
//!
//! The points are sorted by cell `(⌊x/s⌋, ⌊y/s⌋)`; in that lexicographic order
//! the three cells `(cx, cy − 1…cy + 1)` of a column are consecutive, so a query
//! is three binary searches and a scan. Without a radius, everyone senses
//! everyone.

/// Cells are this much wider than the radius, so that rounding in `x/s` never
/// puts two points within the radius more than one cell apart.
const CELL_MARGIN: f64 = 1e-9;

/// The points of a team and their cells; rebuilt at every sample, allocating
/// nothing once it has held as many points.
#[derive(Debug, Clone, Default)]
pub struct Neighbourhood {
    /// The sensing radius, if any.
    radius: Option<f64>,
    side: f64,
    points: Vec<[f64; 2]>,
    /// `(cell x, cell y, point)`, sorted.
    cells: Vec<(i64, i64, u32)>,
}

impl Neighbourhood {
    /// `points` (by robot) sensed within `radius` (m; `None`: everywhere).
    pub fn rebuild(&mut self, points: impl Iterator<Item = [f64; 2]>, radius: Option<f64>) {
        self.radius = radius;
        self.points.clear();
        self.points.extend(points);
        self.cells.clear();
        if let Some(r) = radius {
            self.side = r * (1.0 + CELL_MARGIN);
            let side = self.side;
            self.cells
                .extend(self.points.iter().enumerate().map(|(k, p)| {
                    let (cx, cy) = cell(side, *p);
                    (cx, cy, k as u32)
                }));
            self.cells.sort_unstable();
        }
    }

    /// The point of robot `k`.
    #[inline]
    pub fn point(&self, k: usize) -> [f64; 2] {
        self.points[k]
    }

    /// Number of robots.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Calls `f(j, |p_k − p_j|²)` for every robot `j ≠ k` within the radius of
    /// robot `k`, in increasing `j` without a radius, by cell with one.
    pub fn for_each_within(&self, k: usize, mut f: impl FnMut(usize, f64)) {
        let p = self.points[k];
        let d2 = |q: [f64; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
        let Some(r) = self.radius else {
            for (j, &q) in self.points.iter().enumerate() {
                if j != k {
                    f(j, d2(q));
                }
            }
            return;
        };
        let r2 = r * r;
        let (cx, cy) = cell(self.side, p);
        for x in cx.saturating_sub(1)..=cx.saturating_add(1) {
            let start = self
                .cells
                .partition_point(|&(a, b, _)| (a, b) < (x, cy.saturating_sub(1)));
            for &(a, b, j) in &self.cells[start..] {
                if (a, b) > (x, cy.saturating_add(1)) {
                    break;
                }
                let j = j as usize;
                let q2 = d2(self.points[j]);
                if j != k && q2 <= r2 {
                    f(j, q2);
                }
            }
        }
    }
}

/// The cell of `p` for cells of side `side`.
#[inline]
fn cell(side: f64, p: [f64; 2]) -> (i64, i64) {
    ((p[0] / side).floor() as i64, (p[1] / side).floor() as i64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cells find exactly the pairs a full comparison finds.
    #[test]
    fn cells_find_what_brute_force_finds() {
        // A deterministic scatter, with points on cell edges.
        let points: Vec<[f64; 2]> = (0..400)
            .map(|k| {
                let k = f64::from(k);
                [
                    (k * 0.37).sin() * 7.0,
                    (k * 0.91).cos() * 5.0 + (k % 7.0) * 0.5,
                ]
            })
            .chain([[1.0, 1.0], [2.0, 1.0], [1.0, 2.0], [-1.0, -1.0]])
            .collect();
        let (mut cells, mut all) = (Neighbourhood::default(), Neighbourhood::default());
        cells.rebuild(points.iter().copied(), Some(1.0));
        all.rebuild(points.iter().copied(), None);
        for k in 0..points.len() {
            let mut found = Vec::new();
            cells.for_each_within(k, |j, d2| found.push((j, d2)));
            found.sort_by_key(|&(j, _)| j);
            let mut expected = Vec::new();
            all.for_each_within(k, |j, d2| {
                if d2 <= 1.0 {
                    expected.push((j, d2));
                }
            });
            assert_eq!(found, expected, "robot {k}");
        }
    }
}
