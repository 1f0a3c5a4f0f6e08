//! The `paper-formation` preset (300 s, dt = 1 ms, RK4, 4 robots), end to end
//! without file output: the continuous closed loop, and every robot as its own
//! agent over a perfect network at period = dt.

use criterion::{Criterion, criterion_group, criterion_main};
use formation::scenario::Scenario;
use formation::scenario::presets;
use formation::sim::simulation::{Discard, Simulation};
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
            black_box(summary.unwrap_or_else(|e| panic!("paper-formation failed: {e}")))
        })
    });
    let preset = presets::find("paper-formation").map_or("", |p| p.toml);
    let agents = Scenario::from_toml(
        &format!("{preset}\n[network]\nperiod = 0.001\n"),
        "bench",
        "bench",
    )
    .expect("the agents' scenario is valid");
    group.bench_function("paper-formation-agents", |b| {
        b.iter(|| {
            let summary = Simulation::of(&agents, false).and_then(|s| s.run(&mut Discard));
            black_box(summary.unwrap_or_else(|e| panic!("paper-formation's agents failed: {e}")))
        })
    });
    group.finish();
}

criterion_group!(benches, paper_formation);
criterion_main!(benches);
