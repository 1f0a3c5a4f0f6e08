//! The formation points of a generated swarm: the offsets of each
//! [`Shape`] and the points two robots would share ([`clashes`]).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::swarm::cells::distance2;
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
}
