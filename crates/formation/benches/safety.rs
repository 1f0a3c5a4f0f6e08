//! The safety filter's cost per robot-step (docs/method.md §14) at 10, 10³
//! and 10⁵ robots: the cells and every robot's program, as the closed loop
//! runs them once per step ([`FilterBench`]). The cost per robot stays flat as
//! the team grows, since each robot's work is bounded by the robots in its
//! sensing radius.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use formation::sim::benchmark::FilterBench;
use std::hint::black_box;

fn filter(c: &mut Criterion) {
    let mut group = c.benchmark_group("safety-filter");
    for n in [10usize, 1_000, 100_000] {
        group.throughput(Throughput::Elements(n as u64));
        if n >= 100_000 {
            group.sample_size(10);
        }
        let mut bench = FilterBench::new(n);
        group.bench_function(format!("{n} robots"), |b| {
            b.iter(|| black_box(bench.run(1)));
        });
    }
    group.finish();
}

criterion_group!(benches, filter);
criterion_main!(benches);
