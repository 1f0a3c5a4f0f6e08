//! The estimators' discrete stability margins at a control period `P`
//! (docs/method.md §9): how much one period of the sampled-data agents'
//! estimator shrinks a disagreement, per follower and for the whole team.
//!
//! With the exact step of [`crate::estimation::discrete`], a follower's gap to
//! the weighted mean of what it heard shrinks by `e^{−c P}` a period, `c` its
//! rate constant: `α d_i` for the speed (`d_i = deg_i + a_i0`, its total
//! weight), `ξ_{i,c}` for pose component `c`. Explicit Euler would multiply it
//! by `1 − c P`, unstable for `c P > 2`.
//!
//! For the team, the linear part of one period maps the deviations `δ_i` from a
//! leader at constant speed by `M = (I − Γ) + Γ D⁻¹ A` (`γ_i = 1 − e^{−c_i P}`,
//! `A` the follower adjacency, `D = diag(d_i)`): nonnegative, irreducible and
//! substochastic with a strictly substochastic row, so its spectral radius is
//! below 1 for every `P` ([`consensus_radius`]). The pose estimator also feeds
//! the rates its neighbours published (eq. 16, one Jacobi sweep one period
//! late) into its step and its extrapolation; [`pose_radius`] is the spectral
//! radius of that whole iteration, which is not guaranteed below 1.

use crate::estimation::graph::{CommunicationGraph, DENSE_ANALYSIS_UP_TO};
use nalgebra::{DMatrix, Matrix3};

/// Above this many followers, [`pose_radius`] with per-follower gains that
/// differ (a dense nonsymmetric eigenproblem of size `3n`) is not computed.
pub const POSE_DENSE_UP_TO: usize = 100;

/// The exact step's per-period factor on a mode decaying at `rate` (1/s):
/// `e^{−rate·P}`.
#[inline]
pub fn exact_factor(rate: f64, period: f64) -> f64 {
    (-rate * period).exp()
}

/// Explicit Euler's per-period factor on the same mode: `|1 − rate·P|`.
#[inline]
pub fn euler_factor(rate: f64, period: f64) -> f64 {
    (1.0 - rate * period).abs()
}

/// `d_i = deg_i + a_i0`: follower `i`'s total weight when every source is fresh.
#[inline]
pub fn total_weight(graph: &CommunicationGraph, i: usize) -> f64 {
    graph.degree(i) + graph.leader_weight(i)
}

/// Each follower's speed-estimator rate constant `α d_i`, 1/s.
pub fn speed_rates(graph: &CommunicationGraph, alpha: f64) -> Vec<f64> {
    (0..graph.followers())
        .map(|i| alpha * total_weight(graph, i))
        .collect()
}

/// The spectral radius of `M = (I − Γ) + Γ D⁻¹ A` with
/// `γ_i = 1 − e^{−rates[i]·P}`: one period of the team's frozen-input
/// consensus about a leader of constant value (the speed estimator's linear
/// part with `rates = α d_i`; the pose estimator's without the rate feed-through
/// with `rates = ξ_{i,c}`). `None` above [`DENSE_ANALYSIS_UP_TO`] followers.
///
/// `M = I − S H` with `S = Γ D⁻¹` diagonal and positive and `H = D − A`
/// symmetric, so `M` is similar to the symmetric `I − S^{1/2} H S^{1/2}`: its
/// eigenvalues are real and found by a dense symmetric eigen-decomposition.
pub fn consensus_radius(graph: &CommunicationGraph, rates: &[f64], period: f64) -> Option<f64> {
    let n = graph.followers();
    if n > DENSE_ANALYSIS_UP_TO {
        return None;
    }
    assert_eq!(rates.len(), n, "one rate per follower");
    let root: Vec<f64> = (0..n)
        .map(|i| (-(-rates[i] * period).exp_m1() / total_weight(graph, i)).sqrt())
        .collect();
    let mut m = DMatrix::<f64>::zeros(n, n);
    for (i, j, h) in graph.h_lower() {
        let v = -root[i] * h * root[j];
        m[(i, j)] += v;
        if i != j {
            m[(j, i)] += v;
        }
    }
    for i in 0..n {
        m[(i, i)] += 1.0;
    }
    Some(
        m.symmetric_eigenvalues()
            .iter()
            .fold(0.0f64, |r, l| r.max(l.abs())),
    )
}

/// The spectral radius of one period of the team's pose estimator, one pose
/// component with per-follower gains `xi` (1/s), linearised about a leader on a
/// straight line at constant speed, every message arriving one period after it
/// was sent (docs/method.md §9).
///
/// With `W = D⁻¹ A`, `δ_i` the estimate's deviation from the leader and `q_i`
/// that of the rate follower `i` published: follower `i` hears `ξ_j + P ξ̇_j`
/// (the last message extrapolated), so `z(k) = δ(k) − W δ(k−1) − W P q(k−1)`,
/// publishes `q(k) = −Ξ z(k) + W q(k−1)` (eq. 16) and steps
/// `δ(k+1) = δ(k) + W P q(k−1) − Γ z(k)`. On the state
/// `(δ(k), δ(k−1), P q(k−1))` this is the `3n × 3n` matrix
///
/// ```text
/// [ I − Γ   Γ W     (I + Γ) W   ]
/// [ I       0       0           ]
/// [ −ΞP     ΞP W    (I + ΞP) W  ]
/// ```
///
/// When every `ξ_i` is the same it splits into one `3 × 3` block per
/// eigenvalue `μ` of `W` (real: `W` is similar to `D^{−1/2} A D^{−1/2}`),
/// computed up to [`DENSE_ANALYSIS_UP_TO`] followers; otherwise the whole
/// matrix, up to [`POSE_DENSE_UP_TO`]. `None` above.
pub fn pose_radius(graph: &CommunicationGraph, xi: &[f64], period: f64) -> Option<f64> {
    pose_radius_with(graph, xi, period, &mut None)
}

/// [`pose_radius`] for the three pose components of `xi` (one `Ξ_i` diagonal
/// per follower), the eigenvalues of `W` computed once.
pub fn pose_radii(graph: &CommunicationGraph, xi: &[[f64; 3]], period: f64) -> [Option<f64>; 3] {
    let mut walk = None;
    std::array::from_fn(|c| {
        let gains: Vec<f64> = xi.iter().map(|x| x[c]).collect();
        pose_radius_with(graph, &gains, period, &mut walk)
    })
}

/// [`pose_radius`], reusing the eigenvalues of `W` in `walk` (computed there
/// when first needed).
fn pose_radius_with(
    graph: &CommunicationGraph,
    xi: &[f64],
    period: f64,
    walk: &mut Option<Vec<f64>>,
) -> Option<f64> {
    let n = graph.followers();
    assert_eq!(xi.len(), n, "one gain per follower");
    let uniform = xi.iter().all(|&x| x == xi[0]);
    if uniform && n <= DENSE_ANALYSIS_UP_TO {
        let (g, k) = (-(-xi[0] * period).exp_m1(), xi[0] * period);
        let mu = walk.get_or_insert_with(|| walk_eigenvalues(graph));
        let radius = mu.iter().fold(0.0f64, |r, &mu| {
            let block = Matrix3::new(
                1.0 - g,
                g * mu,
                (1.0 + g) * mu,
                1.0,
                0.0,
                0.0,
                -k,
                k * mu,
                (1.0 + k) * mu,
            );
            r.max(radius_of(&block.complex_eigenvalues()))
        });
        return Some(radius);
    }
    if n > POSE_DENSE_UP_TO {
        return None;
    }
    let mut m = DMatrix::<f64>::zeros(3 * n, 3 * n);
    for i in 0..n {
        let (g, k) = (-(-xi[i] * period).exp_m1(), xi[i] * period);
        let d = total_weight(graph, i);
        m[(i, i)] = 1.0 - g;
        m[(n + i, i)] = 1.0;
        m[(2 * n + i, i)] = -k;
        for &(j, a) in graph.neighbours(i) {
            let w = a / d;
            m[(i, n + j)] += g * w;
            m[(i, 2 * n + j)] += (1.0 + g) * w;
            m[(2 * n + i, n + j)] += k * w;
            m[(2 * n + i, 2 * n + j)] += (1.0 + k) * w;
        }
    }
    Some(radius_of(&m.complex_eigenvalues()))
}

/// The eigenvalues of `W = D⁻¹ A`, through the symmetric `D^{−1/2} A D^{−1/2}`.
fn walk_eigenvalues(graph: &CommunicationGraph) -> Vec<f64> {
    let n = graph.followers();
    let scale: Vec<f64> = (0..n)
        .map(|i| 1.0 / total_weight(graph, i).sqrt())
        .collect();
    let mut s = DMatrix::<f64>::zeros(n, n);
    for (i, j, h) in graph.h_lower() {
        if i != j {
            let v = -h * scale[i] * scale[j];
            s[(i, j)] += v;
            s[(j, i)] += v;
        }
    }
    s.symmetric_eigenvalues().iter().copied().collect()
}

/// The largest modulus of `eigenvalues`.
pub(super) fn radius_of<'a>(
    eigenvalues: impl IntoIterator<Item = &'a nalgebra::Complex<f64>>,
) -> f64 {
    eigenvalues.into_iter().fold(0.0f64, |r, l| r.max(l.norm()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::message::{LeaderMessage, Message};
    use crate::agent::{FollowerAgent, FollowerConfig};
    use crate::control::formation_reference::HeadingRule;
    use crate::control::shunting::Shunting;
    use crate::control::tracking::{Controller, Gains};
    use crate::estimation::discrete::FrozenInput;
    use crate::estimation::estimator::{
        LeaderEstimate, LeaderEstimateRate, LeaderState, SpeedGains, pose_disagreement,
        speed_disagreement,
    };
    use crate::estimation::graph::Topology;
    use crate::model::arc::along_arc;
    use crate::model::unicycle::{Pose, PoseRate, Twist};
    use std::sync::Arc;

    /// paper-formation's graph: the leader heard by follower 1, links 1–2,
    /// 2–3 (0-based 0, 0–1, 1–2), all of weight 1: `d = (2, 2, 1)`.
    fn paper_graph() -> CommunicationGraph {
        CommunicationGraph::new(&Topology {
            followers: 3,
            leader: vec![(0, 1.0)],
            edges: vec![(0, 1, 1.0), (1, 2, 1.0)],
        })
        .unwrap()
    }

    const ALPHA: f64 = 20.0;
    const P: f64 = 0.1;

    /// The largest modulus of the roots of `λ³ + c2 λ² + c1 λ + c0`.
    fn cubic_radius(c2: f64, c1: f64, c0: f64) -> f64 {
        let companion = Matrix3::new(-c2, -c1, -c0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        radius_of(&companion.complex_eigenvalues())
    }

    /// Two followers on a link, the first hearing the leader, weights 1: `d =
    /// (2, 1)`, `D⁻¹ A = [[0, 1/2], [1, 0]]`. With the same `γ` for both,
    /// `M = [[1 − γ, γ/2], [γ, 1 − γ]]`, eigenvalues `1 − γ ± γ/√2`; with
    /// `γ_1 ≠ γ_2` the trace and determinant give them.
    #[test]
    fn consensus_radius_of_a_two_follower_chain_by_hand() {
        let g = CommunicationGraph::new(&Topology {
            followers: 2,
            leader: vec![(0, 1.0)],
            edges: vec![(0, 1, 1.0)],
        })
        .unwrap();
        let (rate, p): (f64, f64) = (3.0, 0.2);
        let gamma = 1.0 - (-rate * p).exp();
        let want = 1.0 - gamma + gamma / 2f64.sqrt();
        let got = consensus_radius(&g, &[rate, rate], p).unwrap();
        assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        assert!(got < 1.0);
        // α d_i: rates 2α and α.
        let rates = speed_rates(&g, ALPHA);
        assert_eq!(rates, vec![40.0, 20.0]);
        let (g1, g2) = (1.0 - (-40.0 * P).exp(), 1.0 - (-20.0 * P).exp());
        let (tr, det) = (2.0 - g1 - g2, (1.0 - g1) * (1.0 - g2) - g1 * g2 / 2.0);
        let want = 0.5 * (tr + (tr * tr - 4.0 * det).sqrt());
        let got = consensus_radius(&g, &rates, P).unwrap();
        assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        // Euler's "γ_i = P α d_i" would be 4 and 2: factors 3 and 1.
        assert_eq!((euler_factor(40.0, P), euler_factor(20.0, P)), (3.0, 1.0));
        assert!((exact_factor(40.0, P) - (-4.0f64).exp()).abs() < 1e-16);
    }

    /// The radius stays below 1 for every period, short or long, and tends to
    /// `ρ(D⁻¹ A)` as `γ → 1`: `√3/2` on paper-formation's graph (`D⁻¹ A` has
    /// eigenvalues 0 and `±√(3/4)`).
    #[test]
    fn the_speed_iteration_is_stable_for_every_period() {
        let g = paper_graph();
        let rates = speed_rates(&g, ALPHA);
        assert_eq!(rates, vec![40.0, 40.0, 20.0]);
        let mut last = 1.0;
        for p in [1e-4, 1e-3, 0.01, 0.1, 1.0, 10.0] {
            let r = consensus_radius(&g, &rates, p).unwrap();
            assert!(r < 1.0 && r < last, "P = {p}: {r}");
            last = r;
        }
        assert!((last - 0.75f64.sqrt()).abs() < 1e-12, "{last}");
    }

    /// The pose iteration: its `3 × 3` blocks agree with the dense `3n` matrix
    /// (the route of differing gains), match the characteristic polynomial
    /// written out by hand, and on paper-formation's graph it is stable at
    /// `ξP = 0.1` and not at `ξP = 0.2`.
    #[test]
    fn pose_radius_uniform_and_dense_agree() {
        let g = paper_graph();
        for xi in [0.5, 1.0, 2.0, 10.0] {
            let uniform = pose_radius(&g, &[xi; 3], P).unwrap();
            // The same gains, perturbed by 1e-13 to take the dense route.
            let dense = pose_radius(&g, &[xi, xi * (1.0 + 1e-13), xi], P).unwrap();
            assert!(
                (uniform - dense).abs() < 1e-9,
                "ξ = {xi}: {uniform} vs {dense}"
            );
        }
        assert!(pose_radius(&g, &[1.0; 3], P).unwrap() < 1.0);
        assert!(pose_radius(&g, &[2.0; 3], P).unwrap() > 1.0);
        // All three components at once, one per column of Ξ_i.
        let xi = [[1.0, 2.0, 0.5], [1.0, 2.0, 0.7], [1.0, 2.0, 0.5]];
        let radii = pose_radii(&g, &xi, P);
        for (c, r) in radii.into_iter().enumerate() {
            let gains: Vec<f64> = xi.iter().map(|x| x[c]).collect();
            assert_eq!(r, pose_radius(&g, &gains, P), "component {c}");
        }
        // The block of μ = 0 is [[1 − γ, 0, 0], [1, 0, 0], [−k, 0, 0]]: 1 − γ.
        // Without links (one follower hearing the leader) that is all.
        let alone = CommunicationGraph::new(&Topology {
            followers: 1,
            leader: vec![(0, 1.0)],
            edges: vec![],
        })
        .unwrap();
        let r = pose_radius(&alone, &[3.0], P).unwrap();
        assert!((r - (-0.3f64).exp()).abs() < 1e-14, "{r}");
        // Two followers (d = (2, 1), μ = ±1/√2): the block's characteristic
        // polynomial by hand, det(λI − B), for μ = 1/√2.
        let pair = CommunicationGraph::new(&Topology {
            followers: 2,
            leader: vec![(0, 1.0)],
            edges: vec![(0, 1, 1.0)],
        })
        .unwrap();
        let xi = 1.5;
        let (gm, k) = (1.0 - (-xi * P).exp(), xi * P);
        let radius = [1.0 / 2f64.sqrt(), -1.0 / 2f64.sqrt()]
            .into_iter()
            .map(|mu| {
                // det(λI − B), expanded along its second row:
                // λ³ − (1 − γ + (1 + k)μ) λ² + ((1 − γ)(1 + k)μ + k(1 + γ)μ − γμ) λ
                //    + (γ − k) μ².
                let c2 = -((1.0 - gm) + (1.0 + k) * mu);
                let c1 = (1.0 - gm) * (1.0 + k) * mu + k * (1.0 + gm) * mu - gm * mu;
                let c0 = (gm - k) * mu * mu;
                cubic_radius(c2, c1, c0)
            })
            .fold(0.0f64, f64::max);
        let got = pose_radius(&pair, &[xi; 2], P).unwrap();
        assert!((got - radius).abs() < 1e-12, "{got} vs {radius}");
    }

    /// The leader on a straight line at constant speed `v0`.
    fn leader_at(t: f64) -> LeaderState {
        let (v, th): (f64, f64) = (3.0, 0.4);
        LeaderState::new(
            Pose::new(1.0 + v * t * th.cos(), -2.0 + v * t * th.sin(), th),
            Twist { v, omega: 0.0 },
        )
    }

    /// One follower of the harness: its estimate and the rate it published.
    #[derive(Clone, Copy)]
    struct Hand {
        estimate: LeaderEstimate,
        rate: PoseRate,
    }

    /// Runs the three estimators of paper-formation's graph as the agents do —
    /// each hears the others' last messages (one period old, extrapolated along
    /// their rates) and the leader's, computes eqs. 15–18 over them, publishes
    /// its rate and steps by `step` — for `ticks` periods; returns the largest
    /// speed and position errors at the end.
    fn harness(
        ticks: u32,
        step: impl Fn(&FrozenInput, &LeaderEstimate, &LeaderEstimateRate) -> LeaderEstimate,
    ) -> (f64, f64) {
        let g = paper_graph();
        let xi = [1.0; 3];
        let gains = SpeedGains {
            alpha: ALPHA,
            beta: 5.0,
            sign_width: 0.0,
        };
        let start = [
            (1.0, -0.99, 0.5, 0.0),
            (1.0, -1.0, 0.3, 1.0),
            (-1.0, -1.0, 0.2, 6.0),
        ];
        let mut team: Vec<Hand> = start
            .iter()
            .map(|&(x, y, th, v)| Hand {
                estimate: LeaderEstimate {
                    pose: Pose::new(x, y, th),
                    speed: v,
                },
                rate: PoseRate::default(),
            })
            .collect();
        // What each published at the last tick (none before the first).
        let mut sent: Option<(Vec<Hand>, LeaderState)> = None;
        for k in 0..ticks {
            let t = f64::from(k) * P;
            // What each publishes at this tick: the estimate it uses now and
            // the rate it computes from it.
            let mut now = team.clone();
            for (i, f) in team.iter_mut().enumerate() {
                let own = now[i].estimate;
                let Some((heard, leader)) = &sent else {
                    continue;
                };
                let sources: Vec<(f64, Pose, PoseRate, f64)> = g
                    .neighbours(i)
                    .iter()
                    .map(|&(j, w)| {
                        let h = heard[j];
                        (
                            w,
                            along_arc(h.estimate.pose, h.rate, P),
                            h.rate,
                            h.estimate.speed,
                        )
                    })
                    .chain((g.leader_weight(i) > 0.0).then(|| {
                        let l = leader;
                        (
                            g.leader_weight(i),
                            along_arc(l.pose, l.rate, P),
                            l.rate,
                            l.speed,
                        )
                    }))
                    .collect();
                let mut heard_rates = PoseRate::default();
                for &(w, _, r, _) in &sources {
                    heard_rates.x += w * r.x;
                    heard_rates.y += w * r.y;
                    heard_rates.theta += w * r.theta;
                }
                let input = FrozenInput {
                    pose_disagreement: pose_disagreement(
                        &own.pose,
                        sources.iter().map(|&(w, p, _, _)| (w, p)),
                        None,
                    ),
                    heard_rates,
                    speed_disagreement: speed_disagreement(
                        own.speed,
                        sources.iter().map(|&(w, _, _, v)| (w, v)),
                        None,
                    ),
                    weight: sources.iter().map(|s| s.0).sum(),
                };
                let rate = input.rate(xi, &gains);
                now[i].rate = rate.pose;
                f.rate = rate.pose;
                f.estimate = step(&input, &own, &rate);
            }
            sent = Some((now, leader_at(t)));
        }
        // The estimates stepped to the next tick.
        let truth = leader_at(f64::from(ticks) * P);
        team.iter().fold((0.0f64, 0.0f64), |(v, p), f| {
            let e = f.estimate;
            let position = e.pose.distance(&truth.pose);
            let speed = (e.speed - truth.speed).abs();
            (
                if speed.is_finite() {
                    v.max(speed)
                } else {
                    f64::INFINITY
                },
                if position.is_finite() {
                    p.max(position)
                } else {
                    f64::INFINITY
                },
            )
        })
    }

    /// At `P = 0.1 s` with `α = 20` (`α d P = 4` for followers 1 and 2): the
    /// exact step converges, explicit Euler's (`v̂ += P v̂'`, `ξ` along the arc
    /// of `ξ̇`, the step the agents took before) diverges.
    #[test]
    fn at_a_tenth_of_a_second_the_exact_step_converges_and_euler_diverges() {
        let gains = SpeedGains {
            alpha: ALPHA,
            beta: 5.0,
            sign_width: 0.0,
        };
        let (speed, position) = harness(3000, |input, own, _| input.step(own, [1.0; 3], &gains, P));
        assert!(
            speed < 1e-9 && position < 1e-6,
            "exact: {speed}, {position}"
        );
        let (speed, _) = harness(3000, |_, own, rate| LeaderEstimate {
            pose: along_arc(own.pose, rate.pose, P),
            speed: own.speed + P * rate.speed,
        });
        assert!(speed > 1e6, "Euler: {speed}");
    }

    /// Real agents exchanging their bytes one period late, at `P = 0.1 s`, on
    /// paper-formation's graph: with `ξ = 1` and `α = 20` they converge; with
    /// `ξ = 2` (`ξP = 0.2`) the pose estimates diverge at the rate
    /// [`pose_radius`] predicts, per period.
    #[test]
    fn agents_follow_the_predicted_pose_iteration() {
        let g = Arc::new(paper_graph());
        let run = |xi: f64, ticks: u32| -> Vec<f64> {
            let mut agents: Vec<FollowerAgent> = (0..3)
                .map(|i| {
                    let config = FollowerConfig {
                        id: i,
                        followers: 3,
                        offset: [-2.0, 0.0],
                        controller: Controller::Bioinspired(Gains {
                            k1: 2.0,
                            k2: 3.0,
                            k3: 5.0,
                        }),
                        shunting: Shunting::default(),
                        xi: [xi; 3],
                        speed: SpeedGains {
                            alpha: ALPHA,
                            beta: 5.0,
                            sign_width: 0.0,
                        },
                        heading: HeadingRule::Leader,
                        neighbours: g.neighbours(i).to_vec(),
                        leader_weight: g.leader_weight(i),
                        body: crate::model::body::Body::UNICYCLE,
                        period: P,
                        timeout: 0.5,
                        recovery: None,
                    };
                    // Headings start right (the iteration is then linear), the
                    // positions a millimetre off.
                    let l = leader_at(0.0).pose;
                    let off = [1e-3, -2e-3, 1.5e-3][i];
                    let estimate = LeaderEstimate {
                        pose: Pose::new(l.x + off, l.y - off, l.theta),
                        speed: [0.0, 1.0, 6.0][i],
                    };
                    FollowerAgent::new(config, estimate)
                })
                .collect();
            let mut outs = vec![Vec::new(); 3];
            let mut leader_out = Vec::new();
            let mut errors = Vec::new();
            for k in 0..ticks {
                let t = f64::from(k) * P;
                if k > 0 {
                    for (i, agent) in agents.iter_mut().enumerate() {
                        for &(j, _) in g.neighbours(i) {
                            agent.receive(&outs[j], t);
                        }
                        agent.receive(&leader_out, t);
                    }
                }
                for (i, agent) in agents.iter_mut().enumerate() {
                    agent.tick(t, Pose::new(0.0, 0.0, 0.0), &[], &mut outs[i]);
                }
                leader_out.clear();
                Message::Leader(LeaderMessage {
                    seq: k + 1,
                    stamp: t,
                    state: leader_at(t),
                })
                .encode(&mut leader_out);
                let truth = leader_at(t);
                errors.push(
                    agents
                        .iter()
                        .map(|a| a.estimate().pose.distance(&truth.pose))
                        .fold(0.0f64, f64::max)
                        .max(
                            agents
                                .iter()
                                .map(|a| (a.estimate().speed - truth.speed).abs())
                                .fold(0.0, f64::max),
                        ),
                );
            }
            errors
        };
        let stable = run(1.0, 3000);
        assert!(*stable.last().unwrap() < 1e-9, "{:?}", stable.last());
        let (from, to) = (100usize, 300usize);
        let unstable = run(2.0, to as u32 + 1);
        let growth = (unstable[to] / unstable[from]).powf(1.0 / (to - from) as f64);
        let predicted = pose_radius(&g, &[2.0; 3], P).unwrap();
        assert!(predicted > 1.05, "{predicted}");
        assert!((growth - predicted).abs() < 5e-3, "{growth} vs {predicted}");
    }
}
