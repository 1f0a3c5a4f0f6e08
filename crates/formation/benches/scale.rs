//! Scale: robot-steps of generated swarms on path and grid graphs (RK4,
//! distributed estimator, bioinspired followers) on one thread, the sparse
//! factorization of `H`, and the floor kernel (see `formation::sim::benchmark`).
//! `formation bench` prints the same workloads as robot-steps per second, on
//! one and two threads, up to 10^6 followers.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use formation::estimation::cholesky::SparseCholesky;
use formation::sim::benchmark::{self, Floor, Graph};
use formation::sim::simulation::{Discard, Simulation};
use std::hint::black_box;

fn one_thread() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool")
}

fn closed_loop(c: &mut Criterion) {
    let pool = one_thread();
    let mut group = c.benchmark_group("closed-loop");
    group.sample_size(10);
    for graph in [Graph::Path, Graph::Grid] {
        for n in [100, 10_000, 100_000] {
            let steps = (1_000_000 / n).max(10);
            let scenario = benchmark::scenario(n, graph, steps);
            group.throughput(Throughput::Elements((n * steps) as u64));
            group.bench_function(BenchmarkId::new(graph.name(), n), |b| {
                b.iter(|| {
                    pool.install(|| {
                        let run = Simulation::new(&scenario).and_then(|s| s.run(&mut Discard));
                        black_box(run.unwrap_or_else(|e| panic!("{}: {e}", scenario.name)))
                    })
                })
            });
        }
    }
    group.finish();
}

fn factor(c: &mut Criterion) {
    let mut group = c.benchmark_group("factor");
    group.sample_size(10);
    for graph in [Graph::Path, Graph::Grid] {
        let n = 100_000;
        let scenario = benchmark::scenario(n, graph, 1);
        let h: Vec<(usize, usize, f64)> = scenario
            .graph
            .as_ref()
            .expect("a distributed swarm has a graph")
            .h_lower()
            .collect();
        group.bench_function(BenchmarkId::new(graph.name(), n), |b| {
            b.iter(|| black_box(SparseCholesky::new(n, h.iter().copied()).expect("SPD")))
        });
    }
    group.finish();
}

fn floor(c: &mut Criterion) {
    let pool = one_thread();
    let mut group = c.benchmark_group("floor");
    group.sample_size(10);
    let (n, steps) = (100_000, 10);
    let mut kernel = Floor::new(n);
    group.throughput(Throughput::Elements((n * steps) as u64));
    group.bench_function(BenchmarkId::from_parameter(n), |b| {
        b.iter(|| {
            pool.install(|| kernel.run(steps))
                .unwrap_or_else(|e| panic!("the floor kernel: {e}"))
        })
    });
    group.finish();
}

criterion_group!(benches, closed_loop, factor, floor);
criterion_main!(benches);
