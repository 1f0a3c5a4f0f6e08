//! The distributed estimator of the leader's state (docs/method.md §6, paper eqs. 14–18).
//!
//! Follower `i` keeps `ξ_i = (x̂_i, ŷ_i, θ̂_i)`, its estimate of the leader's pose,
//! and `v̂_i`, its estimate of the leader's speed. The functions at the top of this
//! module are one follower's laws, computed from its own estimate, its neighbours'
//! messages and (if it hears the leader) the leader's broadcast; [`TeamEstimator`]
//! solves the whole team's rates exactly, as the continuous-time system defines
//! them: by the closed form of docs/method.md §6 where it holds, by the sparse
//! solve otherwise.

use crate::estimation::cholesky::{Row, Workspace};
use crate::estimation::graph::CommunicationGraph;
use crate::model::unicycle::{Pose, PoseRate, Twist, kinematics};
use crate::team::parallel::for_each_chunk;
use crate::team::per_follower::PerFollower;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The closed form holds while every estimated heading lies within this many
/// radians of the leader's: any two then differ by at most `2·NEAR < π`, so no
/// difference wraps (the margin below `π/2` absorbs the rounding of the test).
const NEAR: f64 = 1.5;

/// What a follower that hears the leader measures: the leader's pose `ξ_0`, its
/// rate `ξ̇_0 = (v_0 cos θ_0, v_0 sin θ_0, ω_0)` and its speed `v_0`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LeaderState {
    /// `ξ_0`
    pub pose: Pose,
    /// `ξ̇_0`
    pub rate: PoseRate,
    /// `v_0`, m/s
    pub speed: f64,
}

impl LeaderState {
    /// The broadcast of a leader at `pose` commanded with `twist`.
    #[inline]
    pub fn new(pose: Pose, twist: Twist) -> Self {
        Self {
            pose,
            rate: kinematics(&pose, twist),
            speed: twist.v,
        }
    }
}

/// A follower's estimate of the leader: `ξ_i` and `v̂_i`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LeaderEstimate {
    /// `ξ_i = (x̂_i, ŷ_i, θ̂_i)`
    pub pose: Pose,
    /// `v̂_i`, m/s
    pub speed: f64,
}

/// The time derivative of a [`LeaderEstimate`]: `(ξ̇_i, v̂_i')`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LeaderEstimateRate {
    /// `ξ̇_i`; its heading part is `ω̂_i`, the follower's estimate of `ω_0`.
    pub pose: PoseRate,
    /// `v̂_i'`
    pub speed: f64,
}

/// The speed estimator's parameters (eq. 18): `v̂' = −α e − β sgn_ε(e)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedGains {
    /// `α > 0`
    pub alpha: f64,
    /// `β > 0`; the estimate converges when `β` exceeds the bound `γ` of `|v̇_0|`.
    pub beta: f64,
    /// `ε ≥ 0`: the boundary-layer width of the sign; 0 is the exact sign.
    pub sign_width: f64,
}

/// The pose disagreement `e_i = Σ_j a_ij (ξ_i − ξ_j) + a_i0 (ξ_i − ξ_0)` (eq. 15),
/// heading differences wrapped. `neighbours` yields `(a_ij, ξ_j)`; `leader` is
/// `(a_i0, ξ_0)` for a follower that hears the leader.
#[inline]
pub fn pose_disagreement(
    own: &Pose,
    neighbours: impl IntoIterator<Item = (f64, Pose)>,
    leader: Option<(f64, Pose)>,
) -> PoseRate {
    let mut e = PoseRate::default();
    for (w, other) in neighbours.into_iter().chain(leader) {
        let d = own.difference(&other);
        e.x += w * d.x;
        e.y += w * d.y;
        e.theta += w * d.theta;
    }
    e
}

/// One follower's pose-estimate rate, eq. 16:
/// `ξ̇_i = (−Ξ_i e_i + Σ_j a_ij ξ̇_j + a_i0 ξ̇_0) / (deg_i + a_i0)`,
/// given `e_i`, the weighted sum of the rates it has heard
/// (`Σ_j a_ij ξ̇_j + a_i0 ξ̇_0`) and `deg_i + a_i0`.
///
/// Its neighbours' rates appear on the right: a sampled-data agent uses the rates
/// its neighbours last sent, one Jacobi sweep of the exact solve of
/// [`TeamEstimator`].
#[inline]
pub fn pose_rate(xi: [f64; 3], e: PoseRate, heard_rates: PoseRate, total_weight: f64) -> PoseRate {
    PoseRate {
        x: (-xi[0] * e.x + heard_rates.x) / total_weight,
        y: (-xi[1] * e.y + heard_rates.y) / total_weight,
        theta: (-xi[2] * e.theta + heard_rates.theta) / total_weight,
    }
}

/// The speed disagreement `e_iv = Σ_j a_ij (v̂_i − v̂_j) + a_i0 (v̂_i − v_0)`
/// (eq. 17). `neighbours` yields `(a_ij, v̂_j)`; `leader` is `(a_i0, v_0)`.
#[inline]
pub fn speed_disagreement(
    own: f64,
    neighbours: impl IntoIterator<Item = (f64, f64)>,
    leader: Option<(f64, f64)>,
) -> f64 {
    neighbours
        .into_iter()
        .chain(leader)
        .map(|(w, other)| w * (own - other))
        .sum()
}

/// The sign with a boundary layer of width `ε`: `clamp(e/ε, −1, 1)`, or the exact
/// `sgn(e)` (with `sgn(0) = 0`) when `ε = 0` (docs/method.md §2, §6).
#[inline]
pub fn smooth_sign(e: f64, width: f64) -> f64 {
    if width > 0.0 {
        (e / width).clamp(-1.0, 1.0)
    } else if e > 0.0 {
        1.0
    } else if e < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The speed-estimate rate, eq. 18: `v̂_i' = −α e_iv − β sgn_ε(e_iv)`.
///
/// ```
/// use formation::estimation::estimator::{speed_rate, SpeedGains};
/// let g = SpeedGains { alpha: 20.0, beta: 5.0, sign_width: 0.0 };
/// assert_eq!(speed_rate(0.1, &g), -7.0);
/// assert_eq!(speed_rate(0.0, &g), 0.0);
/// ```
#[inline]
pub fn speed_rate(e: f64, gains: &SpeedGains) -> f64 {
    -gains.alpha * e - gains.beta * smooth_sign(e, gains.sign_width)
}

/// Every follower's estimate, one column per component (the closed loop's
/// structure-of-arrays state): follower `i` is row `i` of each.
#[derive(Debug, Clone, Copy)]
pub struct Estimates<'a> {
    /// `x̂_i`
    pub x: &'a [f64],
    /// `ŷ_i`
    pub y: &'a [f64],
    /// `θ̂_i`
    pub theta: &'a [f64],
    /// `v̂_i`
    pub speed: &'a [f64],
}

impl Estimates<'_> {
    /// `ξ_i`.
    #[inline]
    pub fn pose(&self, i: usize) -> Pose {
        Pose::new(self.x[i], self.y[i], self.theta[i])
    }
}

/// The whole team's estimator in continuous time: the rates of all followers solve
/// `(H ⊗ I₃)·ξ̇ = −[Ξ_i e_i]_i + a ⊗ ξ̇_0`, one solve with the sparse Cholesky
/// factor of `H` (computed once with the graph) for the three pose components
/// together. Row by row this makes `e_i' = −Ξ_i e_i` (Theorem 1).
///
/// When every follower has the same `Ξ` and no heading difference wraps, the
/// solution is `ξ̇_i = ξ̇_0 − Ξ (ξ_i − ξ_0)` exactly (docs/method.md §6), which
/// [`solve`](Self::solve) computes instead, in `O(n)`.
#[derive(Debug, Clone)]
pub struct TeamEstimator {
    graph: Arc<CommunicationGraph>,
    xi: PerFollower<[f64; 3]>,
    speed: SpeedGains,
    /// The right-hand sides and solution, in the factor's order; allocated once.
    /// After the closed form, the rates in the followers' order instead.
    work: Workspace,
    /// Whether the last solve was the closed form.
    closed: bool,
}

impl TeamEstimator {
    /// An estimator over `graph` (shared, not copied) with each follower's `Ξ_i` diagonal (`xi`, one
    /// per follower, all entries positive) and the speed gains.
    ///
    /// # Panics
    /// If `xi` does not have one entry per follower.
    pub fn new(graph: Arc<CommunicationGraph>, xi: Vec<[f64; 3]>, speed: SpeedGains) -> Self {
        assert_eq!(xi.len(), graph.followers(), "one Ξ_i per follower");
        let xi = PerFollower::new(xi);
        let work = graph.factor().workspace();
        Self {
            graph,
            xi,
            speed,
            work,
            closed: false,
        }
    }

    /// The communication graph.
    pub fn graph(&self) -> &CommunicationGraph {
        &self.graph
    }

    /// Follower `i`'s `Ξ_i` diagonal.
    #[inline]
    pub fn xi(&self, i: usize) -> [f64; 3] {
        *self.xi.get(i)
    }

    /// Solves for every follower's pose-estimate rate `ξ̇_i` (read them with
    /// [`pose_rate`](Self::pose_rate)), over chunks of followers in parallel when
    /// `parallel` (the result does not depend on it). Allocation-free.
    ///
    /// With one `Ξ` for all, every estimate finite and every estimated heading
    /// within 1.5 rad (`NEAR`) of the leader's, this is the closed form; otherwise the
    /// sparse solve.
    pub fn solve(&mut self, leader: &LeaderState, estimates: &Estimates, parallel: bool) {
        self.closed = self.xi.stored() == 1 && self.closed_form(leader, estimates, parallel);
        if !self.closed {
            self.solve_exactly(leader, estimates, parallel);
        }
    }

    /// Writes `ξ̇_i = ξ̇_0 − Ξ (ξ_i − ξ_0)` into the workspace, row `i` for
    /// follower `i`, and says whether it holds: whether every estimate is finite
    /// and every estimated heading within [`NEAR`] of the leader's, so that no
    /// difference wraps. `Ξ` is follower 0's, everyone's when the caller uses it.
    ///
    /// Without wraps `e = H·ξ − a ⊗ ξ_0`, and `H·1 = a` (the Laplacian's rows sum to
    /// zero), so `H⁻¹(−Ξ e + a ⊗ ξ̇_0) = −Ξ ξ + 1 ⊗ (Ξ ξ_0 + ξ̇_0)`.
    fn closed_form(&mut self, leader: &LeaderState, estimates: &Estimates, parallel: bool) -> bool {
        let xi = *self.xi.get(0);
        let (l, rate) = (leader.pose, leader.rate);
        let far = AtomicBool::new(false);
        for_each_chunk(
            self.work.rhs_mut(),
            self.graph.followers(),
            parallel,
            &|rows, out: &mut [Row]| {
                let mut near = true;
                let columns = estimates.x[rows.clone()]
                    .iter()
                    .zip(&estimates.y[rows.clone()])
                    .zip(&estimates.theta[rows]);
                for (row, ((&x, &y), &theta)) in out.iter_mut().zip(columns) {
                    let d = [x - l.x, y - l.y, theta - l.theta];
                    // False for NaN: a diverging estimate takes the solve, as before.
                    near &= d[0].is_finite() & d[1].is_finite() & (d[2].abs() <= NEAR);
                    *row = [
                        rate.x - xi[0] * d[0],
                        rate.y - xi[1] * d[1],
                        rate.theta - xi[2] * d[2],
                    ];
                }
                if !near {
                    far.store(true, Ordering::Relaxed);
                }
            },
        );
        !far.into_inner()
    }

    /// The sparse solve: assembles `−Ξ_i e_i + a_i0 ξ̇_0` in the factor's order and
    /// solves with the factor of `H`.
    fn solve_exactly(&mut self, leader: &LeaderState, estimates: &Estimates, parallel: bool) {
        let Self {
            graph, work, xi, ..
        } = self;
        let factor = graph.factor();
        let n = graph.followers();
        let xi = &*xi;
        for_each_chunk(work.rhs_mut(), n, parallel, &|rows, rhs: &mut [Row]| {
            for (k, row) in rows.zip(rhs) {
                let i = factor.unknown(k);
                let a0 = graph.leader_weight(i);
                let e = pose_disagreement(
                    &estimates.pose(i),
                    graph
                        .neighbours(i)
                        .iter()
                        .map(|&(j, w)| (w, estimates.pose(j))),
                    (a0 > 0.0).then_some((a0, leader.pose)),
                );
                let xi = xi.get(i);
                *row = [
                    -xi[0] * e.x + a0 * leader.rate.x,
                    -xi[1] * e.y + a0 * leader.rate.y,
                    -xi[2] * e.theta + a0 * leader.rate.theta,
                ];
            }
        });
        factor.solve(work, parallel);
    }

    /// `ξ̇_i` of the last [`solve`](Self::solve).
    #[inline]
    pub fn pose_rate(&self, i: usize) -> PoseRate {
        let row = if self.closed {
            i
        } else {
            self.graph.factor().position(i)
        };
        let [x, y, theta] = self.work.solution()[row];
        PoseRate::new(x, y, theta)
    }

    /// Follower `i`'s speed-estimate rate `v̂_i'` (eqs. 17–18).
    #[inline]
    pub fn speed_rate(&self, i: usize, leader: &LeaderState, estimates: &Estimates) -> f64 {
        let a0 = self.graph.leader_weight(i);
        let e = speed_disagreement(
            estimates.speed[i],
            self.graph
                .neighbours(i)
                .iter()
                .map(|&(j, w)| (w, estimates.speed[j])),
            (a0 > 0.0).then_some((a0, leader.speed)),
        );
        speed_rate(e, &self.speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::graph::Topology;

    fn team(xi: Vec<[f64; 3]>) -> TeamEstimator {
        let t = Topology {
            followers: 4,
            leader: vec![(0, 1.5), (3, 0.5)],
            edges: vec![(0, 1, 1.0), (1, 2, 2.0), (2, 3, 0.7), (0, 2, 0.3)],
        };
        let speed = SpeedGains {
            alpha: 20.0,
            beta: 5.0,
            sign_width: 0.0,
        };
        TeamEstimator::new(Arc::new(CommunicationGraph::new(&t).unwrap()), xi, speed)
    }

    fn estimates() -> Vec<LeaderEstimate> {
        [
            (1.0, -0.99, 1.0, 0.0),
            (1.0, -1.0, 1.1, 0.5),
            (-1.0, -1.0, 0.3, 2.0),
            (4.0, 2.0, -2.0, 1.0),
        ]
        .iter()
        .map(|&(x, y, th, v)| LeaderEstimate {
            pose: Pose::new(x, y, th),
            speed: v,
        })
        .collect()
    }

    /// The exact rates of `estimates`, as `(ξ̇_i, v̂_i')`.
    fn rates(
        est: &mut TeamEstimator,
        l: &LeaderState,
        x: &[LeaderEstimate],
    ) -> Vec<LeaderEstimateRate> {
        let column = |f: fn(&LeaderEstimate) -> f64| x.iter().map(f).collect::<Vec<f64>>();
        let (cx, cy, ct, cv) = (
            column(|e| e.pose.x),
            column(|e| e.pose.y),
            column(|e| e.pose.theta),
            column(|e| e.speed),
        );
        let columns = Estimates {
            x: &cx,
            y: &cy,
            theta: &ct,
            speed: &cv,
        };
        est.solve(l, &columns, false);
        (0..x.len())
            .map(|i| LeaderEstimateRate {
                pose: est.pose_rate(i),
                speed: est.speed_rate(i, l, &columns),
            })
            .collect()
    }

    fn leader() -> LeaderState {
        LeaderState::new(
            Pose::new(2.0, 2.5, 0.6),
            Twist {
                v: 2.9,
                omega: -0.4,
            },
        )
    }

    #[test]
    fn disagreement_and_speed_law_by_hand() {
        let own = Pose::new(1.0, 2.0, 3.0);
        let e = pose_disagreement(
            &own,
            [(2.0, Pose::new(0.0, 0.0, -3.0))],
            Some((0.5, Pose::new(1.0, 1.0, 3.0))),
        );
        // θ difference 3 − (−3) = 6 wraps to 6 − 2π.
        assert_eq!((e.x, e.y), (2.0, 4.5));
        assert!((e.theta - 2.0 * (6.0 - std::f64::consts::TAU)).abs() < 1e-12);
        let ev = speed_disagreement(1.0, [(1.0, 0.5), (2.0, 2.0)], Some((0.5, 3.0)));
        assert_eq!(ev, 0.5 - 2.0 - 1.0);
        let g = SpeedGains {
            alpha: 2.0,
            beta: 3.0,
            sign_width: 0.5,
        };
        assert_eq!(speed_rate(0.25, &g), -0.5 - 1.5);
        assert_eq!(speed_rate(-4.0, &g), 8.0 + 3.0);
        assert_eq!(smooth_sign(-0.0, 0.0), 0.0);
    }

    /// The exact solve and the fixed point of the per-follower Jacobi law (the
    /// sampled-data path) are two independent computations of the same rates.
    #[test]
    fn exact_solve_is_the_fixed_point_of_the_local_law() {
        let xi = vec![
            [1.0, 2.0, 0.5],
            [3.0, 1.0, 1.0],
            [0.2, 0.2, 4.0],
            [1.0, 1.0, 1.0],
        ];
        let mut est = team(xi.clone());
        let (l, x) = (leader(), estimates());
        let exact = rates(&mut est, &l, &x);

        let g = est.graph();
        let mut rates = vec![PoseRate::default(); 4];
        for _ in 0..500 {
            let previous = rates.clone();
            for i in 0..4 {
                let a0 = g.leader_weight(i);
                let hears = (a0 > 0.0).then_some((a0, l.pose));
                let e = pose_disagreement(
                    &x[i].pose,
                    g.neighbours(i).iter().map(|&(j, w)| (w, x[j].pose)),
                    hears,
                );
                let mut heard = PoseRate::new(a0 * l.rate.x, a0 * l.rate.y, a0 * l.rate.theta);
                for &(j, w) in g.neighbours(i) {
                    heard.x += w * previous[j].x;
                    heard.y += w * previous[j].y;
                    heard.theta += w * previous[j].theta;
                }
                rates[i] = pose_rate(xi[i], e, heard, g.degree(i) + a0);
            }
        }
        for i in 0..4 {
            let (a, b) = (rates[i], exact[i].pose);
            assert!(
                (a.x - b.x).abs() < 1e-12
                    && (a.y - b.y).abs() < 1e-12
                    && (a.theta - b.theta).abs() < 1e-12
            );
        }
    }

    /// A `k × k` grid (4-neighbour links, weights 0.5…1.5) whose first row hears
    /// the leader, and a path of `k²` followers whose first hears it.
    fn lattices(k: usize) -> [CommunicationGraph; 2] {
        let weight = |i: usize| 0.5 + (i % 7) as f64 / 6.0;
        let mut grid = Topology {
            followers: k * k,
            leader: (0..k).map(|c| (c, weight(c))).collect(),
            edges: Vec::new(),
        };
        for r in 0..k {
            for c in 0..k {
                let i = r * k + c;
                if c + 1 < k {
                    grid.edges.push((i, i + 1, weight(i)));
                }
                if r + 1 < k {
                    grid.edges.push((i, i + k, weight(i + 3)));
                }
            }
        }
        let path = Topology {
            followers: k * k,
            leader: vec![(0, 1.0)],
            edges: (1..k * k).map(|i| (i - 1, i, weight(i))).collect(),
        };
        [grid, path].map(|t| CommunicationGraph::new(&t).unwrap())
    }

    /// Columns of estimates `ξ_i = ξ_0 + spread · wave(i)`.
    fn waves(n: usize, l: &LeaderState, spread: [f64; 3]) -> [Vec<f64>; 4] {
        let wave = |i: usize, k: f64| (i as f64 * 0.37 + k).sin();
        [
            (0..n)
                .map(|i| l.pose.x + spread[0] * wave(i, 0.0))
                .collect(),
            (0..n)
                .map(|i| l.pose.y + spread[1] * wave(i, 1.0))
                .collect(),
            (0..n)
                .map(|i| l.pose.theta + spread[2] * wave(i, 2.0))
                .collect(),
            vec![0.0; n],
        ]
    }

    fn view(c: &[Vec<f64>; 4]) -> Estimates<'_> {
        Estimates {
            x: &c[0],
            y: &c[1],
            theta: &c[2],
            speed: &c[3],
        }
    }

    fn pose_rates(est: &TeamEstimator) -> Vec<[f64; 3]> {
        (0..est.graph().followers())
            .map(|i| {
                let r = est.pose_rate(i);
                [r.x, r.y, r.theta]
            })
            .collect()
    }

    /// The closed form against the sparse solve it replaces, on graphs large
    /// enough to be cut into tasks; the solve on one and on two threads.
    #[test]
    fn the_closed_form_is_the_sparse_solve() {
        let l = leader();
        let xi = [1.0, 2.0, 0.5];
        for graph in lattices(60) {
            let n = graph.followers();
            let mut est = TeamEstimator::new(Arc::new(graph), vec![xi; n], team(vec![xi; 4]).speed);
            let columns = waves(n, &l, [3.0, 2.0, 1.4]);
            let x = view(&columns);
            est.solve(&l, &x, true);
            assert!(est.closed);
            let closed = pose_rates(&est);
            for (i, r) in closed.iter().enumerate() {
                let p = x.pose(i);
                let want = [
                    l.rate.x - xi[0] * (p.x - l.pose.x),
                    l.rate.y - xi[1] * (p.y - l.pose.y),
                    l.rate.theta - xi[2] * (p.theta - l.pose.theta),
                ];
                assert_eq!(*r, want);
            }
            est.solve_exactly(&l, &x, false);
            est.closed = false;
            let serial = pose_rates(&est);
            est.solve_exactly(&l, &x, true);
            assert_eq!(pose_rates(&est), serial, "the solve depends on the threads");
            for (a, b) in closed.iter().zip(&serial) {
                for k in 0..3 {
                    assert!((a[k] - b[k]).abs() < 1e-9, "{a:?} vs {b:?}");
                }
            }
        }
    }

    /// Headings far from the leader's, a non-finite
    /// estimate, or different gains: the sparse solve.
    #[test]
    fn otherwise_the_rates_are_the_sparse_solve() {
        let l = leader();
        let [grid, _] = lattices(20);
        let n = grid.followers();
        let graph = Arc::new(grid);
        let speed = team(vec![[1.0; 3]; 4]).speed;
        let mut own = vec![[1.0, 2.0, 0.5]; n];
        own[7] = [1.0, 2.0, 0.6];
        let far = waves(n, &l, [3.0, 2.0, 2.5]);
        let mut diverged = waves(n, &l, [3.0, 2.0, 1.0]);
        diverged[1][5] = f64::NAN;
        for (xi, columns) in [
            (vec![[1.0, 2.0, 0.5]; n], far),
            (vec![[1.0, 2.0, 0.5]; n], diverged),
            (own, waves(n, &l, [3.0, 2.0, 1.0])),
        ] {
            let mut est = TeamEstimator::new(graph.clone(), xi, speed);
            let x = view(&columns);
            est.solve(&l, &x, false);
            assert!(!est.closed);
            let rates = pose_rates(&est);
            est.solve_exactly(&l, &x, false);
            let same = pose_rates(&est)
                .iter()
                .flatten()
                .zip(rates.iter().flatten())
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same);
        }
    }

    /// docs/method.md §6: with one Ξ for all, `ξ̇_i = ξ̇_0 − Ξ (ξ_i − ξ_0)`.
    #[test]
    fn uniform_xi_behaves_as_if_every_follower_saw_the_leader() {
        let xi = [1.0, 2.0, 3.0];
        let mut est = team(vec![xi; 4]);
        let (l, x) = (leader(), estimates());
        let out = rates(&mut est, &l, &x);
        for i in 0..4 {
            let d = x[i].pose.difference(&l.pose);
            assert!((out[i].pose.x - (l.rate.x - xi[0] * d.x)).abs() < 1e-12);
            assert!((out[i].pose.y - (l.rate.y - xi[1] * d.y)).abs() < 1e-12);
            assert!((out[i].pose.theta - (l.rate.theta - xi[2] * d.theta)).abs() < 1e-12);
        }
    }
}
