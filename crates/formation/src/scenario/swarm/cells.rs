//! The spatial cells behind the neighbourhood searches of
//! [`super::links`]: the offsets hashed into a uniform grid of square cells,
//! so that a search compares a follower with those of the cells around its
//! own instead of with every other follower.

use std::collections::HashMap;
use std::ops::Range;

/// `|b − a|²`, the same bits whichever point comes first.
#[inline]
pub(super) fn distance2(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    dx * dx + dy * dy
}

/// Cells are this much wider than asked for, so that rounding in `x/side` never
/// puts two points less than `side` apart more than one cell apart.
pub(super) const CELL_MARGIN: f64 = 1e-6;

/// How cell coordinates find their cell.
enum CellIndex {
    /// Every cell of the bounding box, row by row: cell `(x, y)` is number
    /// `(y − low_y)·width + (x − low_x)`. Used when the box has few enough cells.
    Dense { width: usize },
    /// Only the occupied cells, numbered in order of first appearance.
    Sparse(HashMap<(i64, i64), usize>),
}

/// The offsets hashed into square cells of side `side`: cell `(⌊x/side⌋,
/// ⌊y/side⌋)`. The followers of a cell are stored together (in increasing order),
/// with copies of their offsets, so that a search reads neighbouring memory;
/// positions in this order are what the searches work with.
pub(super) struct Cells {
    pub(super) side: f64,
    index: CellIndex,
    /// `members[start[c]..start[c + 1]]`: the followers of cell `c`.
    pub(super) start: Vec<usize>,
    pub(super) members: Vec<usize>,
    /// `points[p] = offsets[members[p]]`.
    pub(super) points: Vec<[f64; 2]>,
    /// The smallest and largest cell coordinates, `[x, y]`.
    pub(super) low: [i64; 2],
    pub(super) high: [i64; 2],
}

impl Cells {
    /// Cells of side at least `side` (see [`CELL_MARGIN`]), a counting sort of
    /// the followers by cell: `O(n)` expected.
    pub(super) fn new(offsets: &[[f64; 2]], side: f64) -> Self {
        let side = side * (1.0 + CELL_MARGIN);
        let n = offsets.len();
        let (mut low, mut high) = ([i64::MAX; 2], [i64::MIN; 2]);
        for &o in offsets {
            let (x, y) = Self::key_of(side, o);
            low = [low[0].min(x), low[1].min(y)];
            high = [high[0].max(x), high[1].max(y)];
        }
        let span = |a: usize| (i128::from(high[a]) - i128::from(low[a]) + 1).max(0);
        let boxed = span(0) * span(1);
        // A dense index costs a word per cell of the box: allow about 2 per follower.
        let (index, cells) = if boxed <= 2 * n as i128 + 16 {
            let width = span(0) as usize;
            (CellIndex::Dense { width }, boxed as usize)
        } else {
            let mut map = HashMap::with_capacity(n);
            for &o in offsets {
                let next = map.len();
                map.entry(Self::key_of(side, o)).or_insert(next);
            }
            let cells = map.len();
            (CellIndex::Sparse(map), cells)
        };
        let mut cells = Self {
            side,
            index,
            start: vec![0; cells + 1],
            members: vec![0; n],
            points: vec![[0.0; 2]; n],
            low,
            high,
        };
        let cell_of = |cells: &Self, o| {
            let (x, y) = cells.key(o);
            cells.id(x, y).unwrap_or(0)
        };
        for &o in offsets {
            let c = cell_of(&cells, o);
            cells.start[c + 1] += 1;
        }
        for c in 0..cells.start.len() - 1 {
            cells.start[c + 1] += cells.start[c];
        }
        // Each cell's next free slot.
        let mut next = cells.start.clone();
        for (i, &o) in offsets.iter().enumerate() {
            let c = cell_of(&cells, o);
            cells.members[next[c]] = i;
            cells.points[next[c]] = o;
            next[c] += 1;
        }
        cells
    }

    /// Float-to-integer casts saturate, so far-away points share the border cells.
    #[inline]
    fn key_of(side: f64, o: [f64; 2]) -> (i64, i64) {
        ((o[0] / side).floor() as i64, (o[1] / side).floor() as i64)
    }

    #[inline]
    pub(super) fn key(&self, o: [f64; 2]) -> (i64, i64) {
        Self::key_of(self.side, o)
    }

    /// The number of the cell at `(x, y)`, if it is in the index.
    #[inline]
    fn id(&self, x: i64, y: i64) -> Option<usize> {
        match &self.index {
            CellIndex::Dense { width } => {
                let inside = (self.low[0]..=self.high[0]).contains(&x)
                    && (self.low[1]..=self.high[1]).contains(&y);
                inside.then(|| (y - self.low[1]) as usize * width + (x - self.low[0]) as usize)
            }
            CellIndex::Sparse(map) => map.get(&(x, y)).copied(),
        }
    }

    /// The positions of the followers of the cell at `(x, y)` (empty if none,
    /// or out of range).
    #[inline]
    fn at(&self, x: Option<i64>, y: Option<i64>) -> Range<usize> {
        match (x, y) {
            (Some(x), Some(y)) => self
                .id(x, y)
                .map_or(0..0, |c| self.start[c]..self.start[c + 1]),
            _ => 0..0,
        }
    }

    /// The positions of the followers of the 3×3 cells around `key`, cell by cell.
    pub(super) fn around(&self, key: (i64, i64)) -> impl Iterator<Item = Range<usize>> + '_ {
        (-1..=1)
            .flat_map(move |dy| (-1..=1).map(move |dx| (dx, dy)))
            .map(move |(dx, dy)| self.at(key.0.checked_add(dx), key.1.checked_add(dy)))
    }

    /// The positions of the followers of the cells at Chebyshev distance `r`
    /// from `key`, cell by cell.
    pub(super) fn ring(&self, key: (i64, i64), r: i64) -> impl Iterator<Item = Range<usize>> + '_ {
        let (cx, cy) = key;
        // Top and bottom rows (one row when r = 0), then the left and right
        // columns between them.
        let rows = [-r, r].into_iter().take(if r == 0 { 1 } else { 2 });
        let horizontal = rows.flat_map(move |dy| (-r..=r).map(move |dx| (dx, dy)));
        let vertical = ((1 - r)..r).flat_map(move |dy| [(-r, dy), (r, dy)]);
        horizontal
            .chain(vertical)
            .map(move |(dx, dy)| self.at(cx.checked_add(dx), cy.checked_add(dy)))
    }
}
