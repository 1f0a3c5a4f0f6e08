//! The `paper-formation` preset (300 s, dt = 1 ms, RK4, 4 robots), end to end
//! without file output: the closed loop, the metrics and nothing else.

use criterion::{Criterion, criterion_group, criterion_main};
use formation::presets;
use formation::simulation::{Discard, Simulation};
use std::hint::black_box;

fn paper_formation(c: &mut Criterion) {
    let scenario = presets::find("paper-formation")
        .and_then(|p| p.scenario().ok())
        .expect("the paper-formation preset is valid");
    let mut group = c.benchmark_group("preset");
    group.sample_size(10);
    group.bench_function("paper-formation", |b| {
        b.iter(|| {
            let summary = Simulation::new(&scenario).and_then(|s| s.run(&mut Discard));
            black_box(summary.map(|s| s.formation.map(|f| f.final_e)).ok())
        })
    });
    group.finish();
}

criterion_group!(benches, paper_formation);
criterion_main!(benches);
