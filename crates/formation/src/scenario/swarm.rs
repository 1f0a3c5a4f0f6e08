//! Generated swarms: the pure functions behind the `[swarm]` section of a
//! scenario file (offsets of a shape, communication links, the followers that
//! hear the leader, initial poses).
//!
//! Followers are numbered `0…n−1` here and `1…n` in scenario files. Offsets are
//! in the leader's body frame (`x` forward, `y` to the left), m. Every function
//! runs in `O(n)` expected time and memory, or `O(n + links)` where it makes
//! links; the neighbourhood searches ([`Links::Nearest`], [`Links::Geometric`]) hash the
//! offsets into a uniform grid of cells instead of comparing every pair.
//!
//! ```
//! use formation::scenario::swarm::{self, Links, Shape};
//! let offsets = swarm::offsets(Shape::Grid { columns: 2 }, 5, 1.0);
//! assert_eq!(offsets[..3], [[-1.0, 0.5], [-1.0, -0.5], [-2.0, 0.5]]);
//! let links = swarm::links(Links::Grid { columns: 2 }, &offsets, 1.0);
//! assert_eq!(links.len(), 5);
//! ```

use crate::model::unicycle::Pose;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::f64::consts::{PI, TAU};
use std::ops::Range;

/// The arrangement of the formation points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A column behind the leader: `o_i = (−i·s, 0)`.
    Line,
    /// A V behind the leader: with rank `r = ⌈i/2⌉`, `o_i = (−r·s, r·s)` for
    /// odd `i`, `(−r·s, −r·s)` for even `i`.
    Wedge,
    /// Rows of `columns` behind the leader, centred sideways.
    Grid {
        /// Followers per row, ≥ 1.
        columns: usize,
    },
    /// Evenly on a circle centred on the leader, neighbouring points `s` apart.
    Circle,
    /// Evenly along the perimeter of a regular polygon centred on the leader.
    Polygon {
        /// Number of vertices, ≥ 3.
        sides: u64,
    },
    /// Uniform in a square behind the leader, from a seed.
    Random {
        /// Seed of the ChaCha8 generator.
        seed: u64,
    },
}

/// `⌈√n⌉`, the default number of columns of a grid.
pub fn default_columns(n: usize) -> usize {
    let mut c = (n as f64).sqrt().ceil() as usize;
    while c.saturating_mul(c) < n {
        c += 1;
    }
    while c > 1 && (c - 1) * (c - 1) >= n {
        c -= 1;
    }
    c
}

/// The offsets `o_1 … o_n` of `shape` with spacing `s` (m, > 0), follower
/// `i = 1…n` at index `i − 1`:
///
/// - [`Shape::Line`], [`Shape::Wedge`]: as their documentation says.
/// - [`Shape::Grid`]: with `q = i − 1`, `row = q / columns`,
///   `col = q % columns`: `o_i = (−(row + 1)·s, ((columns − 1)/2 − col)·s)`.
/// - [`Shape::Circle`]: radius `R = s / (2 sin(π/n))` (`R = s` for `n = 1`),
///   angle `φ_i = π + 2π(i − 1)/n`, `o_i = R·(cos φ_i, sin φ_i)`.
/// - [`Shape::Polygon`]: `m = sides` vertices `V_k = ρ·(cos α_k, sin α_k)`,
///   `α_k = π + 2πk/m` (vertex 0 directly behind the leader, then
///   counter-clockwise), side length `L = n·s/m`, circumradius
///   `ρ = L / (2 sin(π/m))`. Follower `i` sits at arc length `(i − 1)·s` from
///   `V_0`: on side `e = ⌊(i − 1)·m/n⌋` at the fraction
///   `t = ((i − 1)·m mod n)/n` from `V_e` to `V_{e+1}` (both computed in
///   integers), `o_i = V_e + t·(V_{e+1} − V_e)`.
/// - [`Shape::Random`]: the square of side `a = s·√n` whose front edge is `s`
///   behind the leader, centred sideways. For `i = 1…n`, two numbers `u`, `w`
///   are drawn in that order from `ChaCha8Rng::seed_from_u64(seed)` (stream 0),
///   each `rng.random::<f64>()` in `[0, 1)`: `o_i = (−s − a·u, a·(w − 1/2))`.
pub fn offsets(shape: Shape, n: usize, spacing: f64) -> Vec<[f64; 2]> {
    let s = spacing;
    let mut out = Vec::with_capacity(n);
    match shape {
        Shape::Line => out.extend((1..=n).map(|i| [-(i as f64) * s, 0.0])),
        Shape::Wedge => out.extend((1..=n).map(|i| {
            let r = i.div_ceil(2) as f64;
            let side = if i % 2 == 1 { 1.0 } else { -1.0 };
            [-r * s, side * r * s]
        })),
        Shape::Grid { columns } => {
            let centre = (columns as f64 - 1.0) / 2.0;
            out.extend((0..n).map(|q| {
                let (row, col) = (q / columns, q % columns);
                [-((row + 1) as f64) * s, (centre - col as f64) * s]
            }));
        }
        Shape::Circle => {
            let radius = if n >= 2 {
                s / (2.0 * (PI / n as f64).sin())
            } else {
                s
            };
            out.extend((0..n).map(|q| {
                let (sin, cos) = (PI + TAU * q as f64 / n as f64).sin_cos();
                [radius * cos, radius * sin]
            }));
        }
        Shape::Polygon { sides } => {
            let m = sides;
            let side = n as f64 * s / m as f64;
            let rho = side / (2.0 * (PI / m as f64).sin());
            let vertex = |k: u64| {
                let (sin, cos) = (PI + TAU * (k % m) as f64 / m as f64).sin_cos();
                [rho * cos, rho * sin]
            };
            out.extend((0..n as u128).map(|q| {
                let along = q * u128::from(m);
                let e = (along / n as u128) as u64;
                let t = (along % n as u128) as f64 / n as f64;
                let (a, b) = (vertex(e), vertex(e + 1));
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            }));
        }
        Shape::Random { seed } => {
            let a = s * (n as f64).sqrt();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(0);
            out.extend((0..n).map(|_| {
                let u: f64 = rng.random();
                let w: f64 = rng.random();
                [-s - a * u, a * (w - 0.5)]
            }));
        }
    }
    out
}

/// Two robots that would share a formation point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clash {
    /// Follower `follower` sits at the leader's point `(0, 0)`.
    Leader {
        /// Its index.
        follower: usize,
    },
    /// Followers `first < second` have the same offset.
    Followers {
        /// The first follower with that offset.
        first: usize,
        /// A later one.
        second: usize,
    },
}

/// Every follower whose offset is `(0, 0)` or equals an earlier follower's
/// (named by the first follower with that offset), in follower order.
/// `O(n)` expected: the offsets are hashed (`−0` counts as `0`).
pub fn clashes(offsets: &[[f64; 2]]) -> Vec<Clash> {
    let mut first = HashMap::with_capacity(offsets.len());
    let mut out = Vec::new();
    for (i, o) in offsets.iter().enumerate() {
        // Adding 0 turns −0 into +0, so that the bit patterns compare as the values do.
        let key = ((o[0] + 0.0).to_bits(), (o[1] + 0.0).to_bits());
        if o[0] == 0.0 && o[1] == 0.0 {
            out.push(Clash::Leader { follower: i });
        } else if let Some(&j) = first.get(&key) {
            out.push(Clash::Followers {
                first: j,
                second: i,
            });
        } else {
            first.insert(key, i);
        }
    }
    out
}

/// How the followers are linked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Links {
    /// `i – i+1`: `n − 1` links.
    Path,
    /// The path and `n – 1`: `n` links (for `n ≥ 3`; the path for fewer).
    Ring,
    /// Follower 1 to every other: `n − 1` links.
    Star,
    /// The 4-neighbour links of the `columns`-wide index lattice: `i – i+1`
    /// within a row, `i – i+columns` between rows.
    Grid {
        /// Followers per row, ≥ 1.
        columns: usize,
    },
    /// Each follower to its `k` nearest other followers by offset distance
    /// (ties by the smaller number), symmetrised: a link if either picks the
    /// other. `1 ≤ k < n`.
    Nearest {
        /// Neighbours picked by each follower.
        k: usize,
    },
    /// Every pair of followers whose offsets are at most `radius` apart.
    Geometric {
        /// m, > 0.
        radius: f64,
    },
}

/// The links `(i, j, weight)` of `links` between the followers at `offsets`,
/// each once, `i < j`. Deterministic; [`Links::Geometric`] makes every link
/// asked for, so check its size with [`geometric_link_count`] first.
///
/// # Panics
/// If a [`Links::Nearest`] has `k = 0` or `k ≥ n`, or a [`Links::Grid`] has
/// `columns = 0`.
pub fn links(kind: Links, offsets: &[[f64; 2]], weight: f64) -> Vec<(usize, usize, f64)> {
    let n = offsets.len();
    match kind {
        Links::Path => (1..n).map(|j| (j - 1, j, weight)).collect(),
        Links::Ring => {
            let mut out = links(Links::Path, offsets, weight);
            if n >= 3 {
                out.push((0, n - 1, weight));
            }
            out
        }
        Links::Star => (1..n).map(|j| (0, j, weight)).collect(),
        Links::Grid { columns } => {
            assert!(columns >= 1, "a grid has at least one column");
            let mut out = Vec::with_capacity(2 * n);
            for q in 0..n {
                if q % columns + 1 < columns && q + 1 < n {
                    out.push((q, q + 1, weight));
                }
                if q + columns < n {
                    out.push((q, q + columns, weight));
                }
            }
            out
        }
        Links::Nearest { k } => nearest(offsets, k, weight),
        Links::Geometric { radius } => geometric(offsets, radius, weight),
    }
}

/// `|b − a|²`, the same bits whichever point comes first.
#[inline]
fn distance2(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    dx * dx + dy * dy
}

/// Cells are this much wider than asked for, so that rounding in `x/side` never
/// puts two points less than `side` apart more than one cell apart.
const CELL_MARGIN: f64 = 1e-6;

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
struct Cells {
    side: f64,
    index: CellIndex,
    /// `members[start[c]..start[c + 1]]`: the followers of cell `c`.
    start: Vec<usize>,
    members: Vec<usize>,
    /// `points[p] = offsets[members[p]]`.
    points: Vec<[f64; 2]>,
    /// The smallest and largest cell coordinates, `[x, y]`.
    low: [i64; 2],
    high: [i64; 2],
}

impl Cells {
    /// Cells of side at least `side` (see [`CELL_MARGIN`]), a counting sort of
    /// the followers by cell: `O(n)` expected.
    fn new(offsets: &[[f64; 2]], side: f64) -> Self {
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
    fn key(&self, o: [f64; 2]) -> (i64, i64) {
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
    fn around(&self, key: (i64, i64)) -> impl Iterator<Item = Range<usize>> + '_ {
        (-1..=1)
            .flat_map(move |dy| (-1..=1).map(move |dx| (dx, dy)))
            .map(move |(dx, dy)| self.at(key.0.checked_add(dx), key.1.checked_add(dy)))
    }

    /// The positions of the followers of the cells at Chebyshev distance `r`
    /// from `key`, cell by cell.
    fn ring(&self, key: (i64, i64), r: i64) -> impl Iterator<Item = Range<usize>> + '_ {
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

/// A candidate neighbour, ordered by `(distance², number)`; `at` is its
/// position in [`Cells`].
#[derive(Clone, Copy)]
struct Candidate {
    d2: f64,
    j: usize,
    at: usize,
}

impl PartialEq for Candidate {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Candidate {}

impl Ord for Candidate {
    fn cmp(&self, other: &Self) -> Ordering {
        self.d2.total_cmp(&other.d2).then(self.j.cmp(&other.j))
    }
}

impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The `k` best candidates seen so far, the worst on top.
struct Best {
    k: usize,
    heap: BinaryHeap<Candidate>,
}

impl Best {
    fn offer(&mut self, c: Candidate) {
        if self.heap.len() < self.k {
            self.heap.push(c);
        } else if self.heap.peek().is_some_and(|worst| c < *worst) {
            self.heap.pop();
            self.heap.push(c);
        }
    }

    /// The `k`-th best, once there are `k`.
    fn worst(&self) -> Option<Candidate> {
        self.heap
            .peek()
            .copied()
            .filter(|_| self.heap.len() == self.k)
    }
}

/// The k-nearest-neighbour graph (see [`Links::Nearest`]).
///
/// Cells of side `max(√(W·H·k/n), max(W, H)·k/n)` (`W×H` the bounding box of
/// the offsets) hold about `k` followers each; each follower searches rings of
/// cells around its own until its `k`-th candidate is nearer than any follower
/// in an unvisited ring can be. `O(n·k log k)` expected for evenly spread offsets.
fn nearest(offsets: &[[f64; 2]], k: usize, weight: f64) -> Vec<(usize, usize, f64)> {
    let n = offsets.len();
    assert!(k >= 1 && k < n, "k = {k} must be in 1…n−1");
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for o in offsets {
        lo = [lo[0].min(o[0]), lo[1].min(o[1])];
        hi = [hi[0].max(o[0]), hi[1].max(o[1])];
    }
    let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
    let per = k as f64 / n as f64;
    let side = (w * h * per).sqrt().max(w.max(h) * per);
    let side = if side > 0.0 && side.is_finite() {
        side
    } else {
        1.0
    };
    let cells = Cells::new(offsets, side);
    let points = &cells.points;
    // By position p: `picks[p·k..(p + 1)·k]` the positions of the k nearest,
    // nearest first; `kth[p]` the k-th nearest, so that q is among p's picks
    // iff its candidate is ≤ kth[p].
    let mut picks = vec![0usize; n * k];
    let mut kth = vec![
        Candidate {
            d2: 0.0,
            j: 0,
            at: 0
        };
        n
    ];
    let mut best = Best {
        k,
        heap: BinaryHeap::with_capacity(k + 1),
    };
    for (p, &o) in points.iter().enumerate() {
        best.heap.clear();
        let key = cells.key(o);
        let reach = (key.0.saturating_sub(cells.low[0]))
            .max(cells.high[0].saturating_sub(key.0))
            .max(key.1.saturating_sub(cells.low[1]))
            .max(cells.high[1].saturating_sub(key.1));
        let mut r = 0;
        loop {
            for cell in cells.ring(key, r) {
                for q in cell.filter(|&q| q != p) {
                    best.offer(Candidate {
                        d2: distance2(o, points[q]),
                        j: cells.members[q],
                        at: q,
                    });
                }
            }
            // A follower not seen yet lies beyond ring r: more than r cells away.
            let bound = r as f64 * cells.side * (1.0 - CELL_MARGIN);
            let done = best.worst().is_some_and(|c| c.d2 <= bound * bound);
            if done || r >= reach {
                break;
            }
            r += 1;
        }
        kth[p] = best.worst().unwrap_or(kth[p]);
        for slot in picks[p * k..(p + 1) * k].iter_mut().rev() {
            if let Some(c) = best.heap.pop() {
                *slot = c.at;
            }
        }
    }
    let mut out = Vec::with_capacity(n * k);
    for (p, &i) in cells.members.iter().enumerate() {
        for &q in &picks[p * k..(p + 1) * k] {
            let j = cells.members[q];
            if j > i {
                out.push((i, j, weight));
            } else {
                // Made by j already if j picked i too.
                let mutual = Candidate {
                    d2: distance2(points[q], points[p]),
                    j: i,
                    at: p,
                } <= kth[q];
                if !mutual {
                    out.push((j, i, weight));
                }
            }
        }
    }
    out
}

/// The geometric graph (see [`Links::Geometric`]): cells of side `radius`, each
/// follower compared with those of the 3×3 cells around its own. `O(n + links)`
/// expected for evenly spread offsets.
fn geometric(offsets: &[[f64; 2]], radius: f64, weight: f64) -> Vec<(usize, usize, f64)> {
    let cells = Cells::new(offsets, radius);
    let r2 = radius * radius;
    let mut out = Vec::new();
    for (p, &o) in cells.points.iter().enumerate() {
        let i = cells.members[p];
        for q in cells.around(cells.key(o)).flatten() {
            let j = cells.members[q];
            if j > i && distance2(o, cells.points[q]) <= r2 {
                out.push((i, j, weight));
            }
        }
    }
    out
}

/// How many links a geometric graph has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkCount {
    /// Exactly this many.
    Exact(usize),
    /// More than the limit asked about, about this many: estimated from the
    /// degrees of an evenly spaced sample of the followers, because counting
    /// them all would compare too many pairs.
    About(usize),
}

/// The most pairs of followers [`geometric_link_count`] compares once the count
/// exceeds its limit.
const COUNT_BUDGET: usize = 100_000_000;

/// The number of links [`Links::Geometric`] with `radius` would make, without
/// making them: exact when at most `limit`; above, exact or estimated
/// ([`LinkCount::About`]) so that about 10⁸ pairs are compared at most.
/// `O(n + limit)` expected.
pub fn geometric_link_count(offsets: &[[f64; 2]], radius: f64, limit: usize) -> LinkCount {
    let cells = Cells::new(offsets, radius);
    let r2 = radius * radius;
    // The followers linked to the one at position p, among those `keep` accepts.
    let degree = |p: usize, keep: &dyn Fn(usize) -> bool| -> usize {
        let o = cells.points[p];
        cells
            .around(cells.key(o))
            .flatten()
            .filter(|&q| keep(cells.members[q]) && distance2(o, cells.points[q]) <= r2)
            .count()
    };
    let mut count = 0;
    for (p, &i) in cells.members.iter().enumerate() {
        count += degree(p, &|j| j > i);
        if count > limit {
            break;
        }
    }
    if count <= limit {
        return LinkCount::Exact(count);
    }
    // Too many: a full count would compare every follower of a cell with every
    // follower of the 3×3 cells around it.
    let n = offsets.len();
    let pairs = (0..cells.start.len() - 1)
        .filter(|&c| cells.start[c + 1] > cells.start[c])
        .map(|c| {
            let own = cells.start[c]..cells.start[c + 1];
            let key = cells.key(cells.points[own.start]);
            let around: usize = cells.around(key).map(|r| r.len()).sum();
            own.len().saturating_mul(around)
        })
        .fold(0, usize::saturating_add);
    let stride = pairs.div_ceil(COUNT_BUDGET).max(1);
    let (mut degrees, mut sampled) = (0, 0);
    for (p, &i) in cells.members.iter().enumerate().step_by(stride) {
        degrees += degree(p, &|j| j != i);
        sampled += 1;
    }
    if stride == 1 {
        LinkCount::Exact(degrees / 2)
    } else {
        let estimate = degrees as f64 / sampled as f64 * n as f64 / 2.0;
        LinkCount::About(estimate.round() as usize)
    }
}

/// Which followers hear the leader.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HearsLeader {
    /// Followers `1…k`.
    First(usize),
    /// The `k` followers nearest the leader: the smallest `|o_i|`, ties by the
    /// smaller number.
    Nearest(usize),
    /// Every follower.
    All,
}

/// The followers that hear the leader, in increasing order. `O(n)` expected
/// (a selection, not a sort).
///
/// # Panics
/// If `k` is 0 or exceeds `n`.
pub fn hears_leader(rule: HearsLeader, offsets: &[[f64; 2]]) -> Vec<usize> {
    let n = offsets.len();
    match rule {
        HearsLeader::All => (0..n).collect(),
        HearsLeader::First(k) => {
            assert!(k >= 1 && k <= n, "k = {k} must be in 1…n = {n}");
            (0..k).collect()
        }
        HearsLeader::Nearest(k) => {
            assert!(k >= 1 && k <= n, "k = {k} must be in 1…n = {n}");
            let key = |i: usize| Candidate {
                d2: distance2([0.0; 2], offsets[i]),
                j: i,
                at: i,
            };
            let mut order: Vec<usize> = (0..n).collect();
            order.select_nth_unstable_by(k - 1, |&a, &b| key(a).cmp(&key(b)));
            let mut chosen = vec![false; n];
            for &i in &order[..k] {
                chosen[i] = true;
            }
            (0..n).filter(|&i| chosen[i]).collect()
        }
    }
}

/// Each follower at its formation point of the leader's pose: position
/// `p_0 + R(θ_0)·o_i`, heading `θ_0`.
pub fn formation_poses(leader: Pose, offsets: &[[f64; 2]]) -> Vec<Pose> {
    offsets
        .iter()
        .map(|&o| {
            let [x, y] = leader.body_to_world(o);
            Pose::new(x, y, leader.theta)
        })
        .collect()
}

/// Adds independent uniform noise to each pose: in `[−position, position)` to
/// `x` and `y`, in `[−heading, heading)` to `θ`. For each pose in order, three
/// numbers `u` are drawn, for `x`, `y`, `θ` in that order, from
/// `ChaCha8Rng::seed_from_u64(seed)` on stream 1, each `rng.random::<f64>()` in
/// `[0, 1)`; the noise is `bound·(2u − 1)`. Numbers are drawn whether a bound is
/// zero or not.
pub fn jitter(poses: &mut [Pose], position: f64, heading: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    let mut noise = |bound: f64| bound * (2.0 * rng.random::<f64>() - 1.0);
    for p in poses {
        p.x += noise(position);
        p.y += noise(position);
        p.theta += noise(heading);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::Rng;
    use std::collections::BTreeSet;
    use std::f64::consts::SQRT_2;

    fn close(a: &[[f64; 2]], b: &[[f64; 2]]) {
        assert_eq!(a.len(), b.len());
        for (i, (p, q)) in a.iter().zip(b).enumerate() {
            let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            assert!(d < 1e-12, "offset {}: {p:?} vs {q:?}", i + 1);
        }
    }

    fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
        distance2(a, b).sqrt()
    }

    #[test]
    fn line_and_wedge_go_back_one_spacing_per_rank() {
        assert_eq!(
            offsets(Shape::Line, 3, 2.0),
            [[-2.0, 0.0], [-4.0, 0.0], [-6.0, 0.0]]
        );
        assert_eq!(
            offsets(Shape::Wedge, 4, 1.0),
            [[-1.0, 1.0], [-1.0, -1.0], [-2.0, 2.0], [-2.0, -2.0]]
        );
    }

    #[test]
    fn grid_rows_are_centred_sideways() {
        assert_eq!(
            offsets(Shape::Grid { columns: 2 }, 5, 1.0),
            [
                [-1.0, 0.5],
                [-1.0, -0.5],
                [-2.0, 0.5],
                [-2.0, -0.5],
                [-3.0, 0.5]
            ]
        );
        assert_eq!(
            offsets(Shape::Grid { columns: 3 }, 4, 2.0),
            [[-2.0, 2.0], [-2.0, 0.0], [-2.0, -2.0], [-4.0, 2.0]]
        );
    }

    #[test]
    fn default_columns_is_the_ceiling_of_the_square_root() {
        let cases = [
            (1, 1),
            (2, 2),
            (4, 2),
            (5, 3),
            (10_000, 100),
            (999_999, 1000),
            (1_000_000, 1000),
            (1_000_001, 1001),
        ];
        for (n, c) in cases {
            assert_eq!(default_columns(n), c, "n = {n}");
        }
    }

    #[test]
    fn circle_of_four_puts_neighbours_one_spacing_apart() {
        let r = 1.0 / SQRT_2; // s / (2 sin(π/4))
        let o = offsets(Shape::Circle, 4, 1.0);
        close(&o, &[[-r, 0.0], [0.0, -r], [r, 0.0], [0.0, r]]);
        for i in 0..4 {
            assert!((dist(o[i], [0.0; 2]) - r).abs() < 1e-12);
            assert!((dist(o[i], o[(i + 1) % 4]) - 1.0).abs() < 1e-12);
        }
        close(&offsets(Shape::Circle, 1, 3.0), &[[-3.0, 0.0]]);
        close(&offsets(Shape::Circle, 2, 3.0), &[[-1.5, 0.0], [1.5, 0.0]]);
    }

    #[test]
    fn square_spreads_followers_along_its_perimeter() {
        // Perimeter 8·1, side 2, circumradius √2; vertex 1 behind the leader,
        // then counter-clockwise (to the leader's right first).
        let h = SQRT_2 / 2.0;
        let o = offsets(Shape::Polygon { sides: 4 }, 8, 1.0);
        #[rustfmt::skip]
        let expected = [
            [-SQRT_2, 0.0], [-h, -h], [0.0, -SQRT_2], [h, -h],
            [SQRT_2, 0.0], [h, h], [0.0, SQRT_2], [-h, h],
        ];
        close(&o, &expected);
        for i in 0..8 {
            assert!((dist(o[i], o[(i + 1) % 8]) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn triangle_places_followers_at_arc_length_spacing() {
        // Perimeter 4·1.5 = 6, sides of 2: followers at arc lengths 0, 1.5, 3, 4.5.
        let o = offsets(Shape::Polygon { sides: 3 }, 4, 1.5);
        let rho = 2.0 / (2.0 * (PI / 3.0).sin());
        let v: Vec<[f64; 2]> = (0..3)
            .map(|k| {
                let a = PI + TAU * k as f64 / 3.0;
                [rho * a.cos(), rho * a.sin()]
            })
            .collect();
        let at =
            |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        close(
            &o,
            &[
                v[0],
                at(v[0], v[1], 0.75),
                at(v[1], v[2], 0.5),
                at(v[2], v[0], 0.25),
            ],
        );
        assert!((dist(o[0], o[1]) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn random_offsets_fill_the_square_behind_the_leader() {
        let (n, s) = (400, 0.5);
        let o = offsets(Shape::Random { seed: 3 }, n, s);
        let side = s * (n as f64).sqrt();
        for p in &o {
            assert!((-s - side..=-s).contains(&p[0]), "{p:?}");
            assert!((-side / 2.0..=side / 2.0).contains(&p[1]), "{p:?}");
        }
        // Both halves of the square are used.
        assert!(o.iter().any(|p| p[1] > side / 4.0) && o.iter().any(|p| p[1] < -side / 4.0));
        assert_eq!(o, offsets(Shape::Random { seed: 3 }, n, s));
        assert_ne!(o, offsets(Shape::Random { seed: 4 }, n, s));
    }

    #[test]
    fn clashes_name_both_followers_and_the_leader_point() {
        let o = [[1.0, 2.0], [0.0, -0.0], [3.0, 0.0], [1.0, 2.0], [3.0, -0.0]];
        assert_eq!(
            clashes(&o),
            [
                Clash::Leader { follower: 1 },
                Clash::Followers {
                    first: 0,
                    second: 3
                },
                Clash::Followers {
                    first: 2,
                    second: 4
                },
            ]
        );
        assert!(clashes(&offsets(Shape::Grid { columns: 7 }, 100, 1.0)).is_empty());
    }

    #[test]
    fn link_counts_of_the_regular_topologies() {
        let o = offsets(Shape::Line, 10, 1.0);
        assert_eq!(links(Links::Path, &o, 1.0).len(), 9);
        assert_eq!(links(Links::Ring, &o, 1.0).len(), 10);
        assert_eq!(links(Links::Star, &o, 1.0).len(), 9);
        // 3 rows of 4: 3·3 links within rows, 2·4 between.
        let o = offsets(Shape::Line, 12, 1.0);
        assert_eq!(links(Links::Grid { columns: 4 }, &o, 1.0).len(), 17);
        // Rows 1 2 | 3 4 | 5.
        let o = offsets(Shape::Line, 5, 1.0);
        assert_eq!(
            links(Links::Grid { columns: 2 }, &o, 0.5),
            [
                (0, 1, 0.5),
                (0, 2, 0.5),
                (1, 3, 0.5),
                (2, 3, 0.5),
                (2, 4, 0.5)
            ]
        );
        assert_eq!(
            links(Links::Ring, &offsets(Shape::Line, 4, 1.0), 1.0),
            [(0, 1, 1.0), (1, 2, 1.0), (2, 3, 1.0), (0, 3, 1.0)]
        );
        assert_eq!(
            links(Links::Star, &offsets(Shape::Line, 3, 1.0), 2.0),
            [(0, 1, 2.0), (0, 2, 2.0)]
        );
        assert!(links(Links::Path, &offsets(Shape::Line, 1, 1.0), 1.0).is_empty());
    }

    #[test]
    fn grid_topology_on_the_grid_shape_links_lattice_neighbours() {
        let o = offsets(Shape::Grid { columns: 5 }, 23, 1.0);
        let lattice = links(Links::Grid { columns: 5 }, &o, 1.0);
        // Here they are exactly the pairs one spacing apart.
        let mut near = links(Links::Geometric { radius: 1.0 }, &o, 1.0);
        near.sort_by_key(|&(i, j, _)| (i, j));
        let mut lattice_sorted = lattice.clone();
        lattice_sorted.sort_by_key(|&(i, j, _)| (i, j));
        assert_eq!(near, lattice_sorted);
        // 4 full rows of 5 (4 links each) and a row of 3 (2), 4·5 links between rows
        // less the 2 missing below the last row: 4·4 + 2 + 3·5 + 3.
        assert_eq!(lattice.len(), 16 + 2 + 15 + 3);
    }

    /// Brute force: follower i's k nearest by (distance², number).
    fn nearest_brute(o: &[[f64; 2]], k: usize) -> BTreeSet<(usize, usize)> {
        let mut out = BTreeSet::new();
        for i in 0..o.len() {
            let mut others: Vec<usize> = (0..o.len()).filter(|&j| j != i).collect();
            others.sort_by(|&a, &b| {
                distance2(o[i], o[a])
                    .total_cmp(&distance2(o[i], o[b]))
                    .then(a.cmp(&b))
            });
            for &j in &others[..k] {
                out.insert((i.min(j), i.max(j)));
            }
        }
        out
    }

    fn geometric_brute(o: &[[f64; 2]], radius: f64) -> BTreeSet<(usize, usize)> {
        let mut out = BTreeSet::new();
        for i in 0..o.len() {
            for j in i + 1..o.len() {
                if distance2(o[i], o[j]) <= radius * radius {
                    out.insert((i, j));
                }
            }
        }
        out
    }

    /// The links as a set, checking that each is made once with `i < j`.
    fn as_set(links: &[(usize, usize, f64)]) -> BTreeSet<(usize, usize)> {
        let set: BTreeSet<(usize, usize)> = links.iter().map(|&(i, j, _)| (i, j)).collect();
        assert_eq!(set.len(), links.len(), "a link made twice");
        assert!(links.iter().all(|&(i, j, _)| i < j));
        set
    }

    /// Random offsets, or a lattice (many equal distances, to exercise the ties).
    fn some_offsets() -> impl Strategy<Value = Vec<[f64; 2]>> {
        prop_oneof![
            prop::collection::vec(prop::array::uniform2(-20.0f64..20.0), 2..80),
            (2usize..80, 1usize..9).prop_map(|(n, c)| offsets(Shape::Grid { columns: c }, n, 1.0)),
            (2usize..40).prop_map(|n| offsets(Shape::Line, n, 0.7)),
            (2usize..80, any::<u64>()).prop_map(|(n, seed)| offsets(
                Shape::Random { seed },
                n,
                0.3
            )),
        ]
    }

    proptest! {
        #[test]
        fn nearest_agrees_with_brute_force(o in some_offsets(), k in 1usize..12) {
            let k = k.min(o.len() - 1);
            let fast = links(Links::Nearest { k }, &o, 1.0);
            prop_assert_eq!(as_set(&fast), nearest_brute(&o, k));
        }

        #[test]
        fn geometric_agrees_with_brute_force(o in some_offsets(), radius in 0.05f64..12.0) {
            let fast = links(Links::Geometric { radius }, &o, 1.0);
            let brute = geometric_brute(&o, radius);
            prop_assert_eq!(as_set(&fast), brute.clone());
            prop_assert_eq!(geometric_link_count(&o, radius, usize::MAX), LinkCount::Exact(brute.len()));
            // Over a limit the count is still exact while counting them all is cheap.
            if !brute.is_empty() {
                prop_assert_eq!(
                    geometric_link_count(&o, radius, brute.len() - 1),
                    LinkCount::Exact(brute.len())
                );
            }
        }

        #[test]
        fn nearest_to_the_leader_agrees_with_a_sort(o in some_offsets(), k in 1usize..80) {
            let k = k.min(o.len());
            let mut sorted: Vec<usize> = (0..o.len()).collect();
            sorted.sort_by(|&a, &b| {
                distance2([0.0; 2], o[a]).total_cmp(&distance2([0.0; 2], o[b])).then(a.cmp(&b))
            });
            let mut expected = sorted[..k].to_vec();
            expected.sort_unstable();
            prop_assert_eq!(hears_leader(HearsLeader::Nearest(k), &o), expected);
        }
    }

    #[test]
    fn nearest_on_a_line_of_five() {
        // k = 2 on a line of 5: the inner followers pick their two neighbours,
        // the end ones the next two inwards (1 picks 2 and 3, 5 picks 4 and 3).
        let o = offsets(Shape::Line, 5, 1.0);
        let set = as_set(&links(Links::Nearest { k: 2 }, &o, 1.0));
        let expected: BTreeSet<(usize, usize)> =
            [(0, 1), (0, 2), (1, 2), (2, 3), (2, 4), (3, 4)].into();
        assert_eq!(set, expected);
    }

    #[test]
    fn a_huge_radius_is_counted_from_a_sample() {
        // 20 000 followers in one cell: 2·10⁸ pairs, more than a full count compares.
        let n = 20_000;
        let o = offsets(Shape::Random { seed: 1 }, n, 1e-3);
        match geometric_link_count(&o, 1e3, 50 * n) {
            LinkCount::About(k) => assert_eq!(k, n * (n - 1) / 2),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn hears_leader_first_and_all() {
        let o = offsets(Shape::Line, 4, 1.0);
        assert_eq!(hears_leader(HearsLeader::First(2), &o), [0, 1]);
        assert_eq!(hears_leader(HearsLeader::All, &o), [0, 1, 2, 3]);
        // Ties by number: followers 1 and 2 of the wedge are equally near.
        let o = offsets(Shape::Wedge, 4, 1.0);
        assert_eq!(hears_leader(HearsLeader::Nearest(1), &o), [0]);
        let o = offsets(Shape::Grid { columns: 3 }, 6, 1.0);
        // The middle of the first row, then its two ends.
        assert_eq!(hears_leader(HearsLeader::Nearest(1), &o), [1]);
        assert_eq!(hears_leader(HearsLeader::Nearest(2), &o), [0, 1]);
    }

    #[test]
    fn formation_poses_carry_the_offsets_in_the_leader_frame() {
        let leader = Pose::new(1.0, 2.0, PI / 2.0);
        let poses = formation_poses(leader, &[[-1.0, 0.0], [0.0, 1.0]]);
        // Behind a leader heading north is south; its left is west.
        assert!((poses[0].x - 1.0).abs() < 1e-12 && (poses[0].y - 1.0).abs() < 1e-12);
        assert!((poses[1].x - 0.0).abs() < 1e-12 && (poses[1].y - 2.0).abs() < 1e-12);
        assert!(poses.iter().all(|p| p.theta == PI / 2.0));
    }

    #[test]
    fn jitter_is_reproducible_bounded_and_seeded() {
        let base = formation_poses(Pose::default(), &offsets(Shape::Line, 50, 1.0));
        let jittered = |seed| {
            let mut p = base.clone();
            jitter(&mut p, 0.5, 0.1, seed);
            p
        };
        let a = jittered(7);
        assert_eq!(a, jittered(7));
        assert_ne!(a, jittered(8));
        for (p, q) in a.iter().zip(&base) {
            assert!((p.x - q.x).abs() <= 0.5 && (p.y - q.y).abs() <= 0.5);
            assert!((p.theta - q.theta).abs() <= 0.1);
            assert!(p != q);
        }
        // The draw order: x, y, θ of each pose in turn.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        rng.set_stream(1);
        let mut u = || 2.0 * rng.random::<f64>() - 1.0;
        let (dx, dy, dth) = (0.5 * u(), 0.5 * u(), 0.1 * u());
        assert_eq!(a[0].x, base[0].x + dx);
        assert_eq!(a[0].y, base[0].y + dy);
        assert_eq!(a[0].theta, base[0].theta + dth);
    }
}
