//! The heading vectors of a chunk of 1024 followers (docs/method.md §2): the
//! kernel of `model::trig` on SIMD lanes against the C library's `sin_cos`,
//! one angle at a time.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use formation::model::trig::sin_cos_of;
use std::hint::black_box;

fn trig(c: &mut Criterion) {
    let theta: Vec<f64> = (0..1024).map(|i| i as f64 * 0.37 - 150.0).collect();
    let (mut sin, mut cos) = (vec![0.0; theta.len()], vec![0.0; theta.len()]);
    let mut group = c.benchmark_group("sin_cos");
    group.throughput(Throughput::Elements(theta.len() as u64));
    group.bench_function("kernel, 1024 angles", |b| {
        b.iter(|| {
            sin_cos_of(black_box(&theta), &mut sin, &mut cos);
            black_box((&sin, &cos));
        })
    });
    group.bench_function("C library, 1024 angles", |b| {
        b.iter(|| {
            for ((t, s), c) in black_box(&theta).iter().zip(&mut sin).zip(&mut cos) {
                (*s, *c) = t.sin_cos();
            }
            black_box((&sin, &cos));
        })
    });
    group.finish();
}

criterion_group!(benches, trig);
criterion_main!(benches);
