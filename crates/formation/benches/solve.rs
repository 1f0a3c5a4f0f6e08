//! The estimator's share of an RK4 evaluation on the benchmark swarms (see
//! `formation::sim::benchmark`), on one and two threads: the sparse solve
//! `H·X = B` alone, and `TeamEstimator::solve` — the closed form when every
//! follower has the same `Ξ`, the right-hand sides' assembly and the sparse
//! solve when each has its own (docs/method.md §6, §13).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use formation::estimation::cholesky::SparseCholesky;
use formation::estimation::estimator::{Estimates, LeaderState, SpeedGains, TeamEstimator};
use formation::estimation::graph::CommunicationGraph;
use formation::model::unicycle::{Pose, Twist};
use formation::sim::benchmark::{self, Graph};
use std::hint::black_box;
use std::sync::Arc;

const SIZES: [(Graph, usize); 3] = [
    (Graph::Path, 100_000),
    (Graph::Grid, 100_000),
    (Graph::Grid, 1_000_000),
];

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
}

fn graph(g: Graph, n: usize) -> Arc<CommunicationGraph> {
    benchmark::scenario(n, g, 1)
        .graph
        .expect("a distributed swarm has a graph")
}

fn sparse_solve(c: &mut Criterion) {
    let mut group = c.benchmark_group("sparse-solve");
    group.sample_size(10);
    for (g, n) in SIZES {
        let graph = graph(g, n);
        let factor: &SparseCholesky = graph.factor();
        let mut work = factor.workspace();
        for threads in [1, 2] {
            let pool = pool(threads);
            let id = BenchmarkId::new(format!("{}/{threads}", g.name()), n);
            group.bench_function(id, |b| {
                b.iter(|| {
                    for (k, row) in work.rhs_mut().iter_mut().enumerate() {
                        *row = [1.0, (k % 7) as f64, -0.5];
                    }
                    pool.install(|| factor.solve(&mut work, threads > 1));
                    black_box(work.solution()[0])
                })
            });
        }
    }
    group.finish();
}

fn estimator(c: &mut Criterion) {
    let mut group = c.benchmark_group("estimator");
    group.sample_size(10);
    let leader = LeaderState::new(Pose::new(1.0, 2.0, 0.6), Twist { v: 3.0, omega: 0.1 });
    let gains = SpeedGains {
        alpha: 20.0,
        beta: 5.0,
        sign_width: 0.0,
    };
    for (g, n) in SIZES {
        let graph = graph(g, n);
        // Estimates about the leader's pose, headings within 0.5 rad of its.
        let wave = |base: f64, k: f64, spread: f64| -> Vec<f64> {
            (0..n)
                .map(|i| base + spread * (i as f64 * 0.37 + k).sin())
                .collect()
        };
        let p = leader.pose;
        let (x, y, theta, speed) = (
            wave(p.x, 0.0, 3.0),
            wave(p.y, 1.0, 3.0),
            wave(p.theta, 2.0, 0.5),
            vec![3.0; n],
        );
        let estimates = Estimates {
            x: &x,
            y: &y,
            theta: &theta,
            speed: &speed,
        };
        for (xi, name) in [
            (vec![[1.0, 2.0, 0.5]; n], "shared-xi"),
            (
                (0..n).map(|i| [1.0 + (i % 3) as f64, 2.0, 0.5]).collect(),
                "own-xi",
            ),
        ] {
            let mut est = TeamEstimator::new(graph.clone(), xi, gains);
            for threads in [1, 2] {
                let pool = pool(threads);
                let id = BenchmarkId::new(format!("{}/{name}/{threads}", g.name()), n);
                group.bench_function(id, |b| {
                    b.iter(|| {
                        pool.install(|| est.solve(&leader, &estimates, threads > 1));
                        black_box(est.pose_rate(0))
                    })
                });
            }
        }
    }
    group.finish();
}

criterion_group!(benches, sparse_solve, estimator);
criterion_main!(benches);
