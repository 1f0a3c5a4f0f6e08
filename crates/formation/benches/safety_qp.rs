//! The safety filter's quadratic program (docs/method.md §14.3) per solve:
//! [`nearest`] against the interior point solver Clarabel, on problems of the
//! filter's sizes — 4, 8 and 16 half-planes — with 0, 1 or 2 of them binding
//! at the optimum.
//!
//! Each problem is built around its optimum `z`, drawn within a TurtleBot3
//! Burger's caps on `z = (v, l·ω)` (`l` = 5 cm): the binding constraints pass
//! through `z`, the others clear it by 1 mm/s to 0.5 m/s, and the nominal is
//! `z` plus a positive combination of the binding normals, in a random order
//! (Seidel's rule does more work the later the binding constraints come).
//! A solve is one problem of a batch of [`BATCH`], in turn; Clarabel's
//! includes building its problem and solver (a new program every control
//! period), with its default tolerances.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus,
};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use formation::control::safety::qp::{HalfPlane, nearest};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};
use std::hint::black_box;

/// Problems per (size, binding) pair, solved in turn.
const BATCH: usize = 256;

/// A program: minimize `‖z − nominal‖²` subject to `constraints`.
struct Problem {
    nominal: [f64; 2],
    constraints: Vec<HalfPlane>,
}

fn unit(angle: f64) -> [f64; 2] {
    [angle.cos(), angle.sin()]
}

/// A problem of `size` constraints, `binding` of them binding at its optimum,
/// which it returns too.
fn problem(rng: &mut ChaCha8Rng, size: usize, binding: usize) -> (Problem, [f64; 2]) {
    let z = [rng.random_range(-0.2..0.2), rng.random_range(-0.13..0.13)];
    let first = rng.random_range(0.0..TAU);
    let mut nominal = z;
    let mut constraints = Vec::with_capacity(size);
    for k in 0..size {
        let (angle, offset) = if k < binding {
            // The second binding normal 0.3 to π − 0.3 from the first: a vertex.
            let angle = first + k as f64 * rng.random_range(0.3..PI - 0.3);
            let lambda = rng.random_range(0.01..0.3);
            nominal[0] += lambda * angle.cos();
            nominal[1] += lambda * angle.sin();
            (angle, 0.0)
        } else {
            (rng.random_range(0.0..TAU), rng.random_range(0.001..0.5))
        };
        let a = unit(angle);
        constraints.extend(HalfPlane::new(a, a[0] * z[0] + a[1] * z[1] + offset));
    }
    constraints.shuffle(rng);
    (
        Problem {
            nominal,
            constraints,
        },
        z,
    )
}

fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .expect("valid settings")
}

/// Clarabel's optimum: minimize `½x'Px + q'x = ‖x‖² − 2·nominal·x` subject to
/// `Ax + s = b`, `s ≥ 0`.
fn clarabel(p: &Problem) -> [f64; 2] {
    let m = p.constraints.len();
    let hessian = CscMatrix::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![2.0, 2.0]);
    let q = [-2.0 * p.nominal[0], -2.0 * p.nominal[1]];
    let a = CscMatrix::new(
        m,
        2,
        vec![0, m, 2 * m],
        (0..m).chain(0..m).collect(),
        p.constraints
            .iter()
            .map(|c| c.a[0])
            .chain(p.constraints.iter().map(|c| c.a[1]))
            .collect(),
    );
    let b: Vec<f64> = p.constraints.iter().map(|c| c.b).collect();
    let mut solver = DefaultSolver::new(&hessian, &q, &a, &b, &[NonnegativeConeT(m)], settings())
        .expect("a well-formed program");
    solver.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    [solver.solution.x[0], solver.solution.x[1]]
}

fn solve(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5afe);
    let mut group = c.benchmark_group("safety-qp");
    for size in [4, 8, 16] {
        for binding in [0, 1, 2] {
            let (batch, optima): (Vec<Problem>, Vec<[f64; 2]>) =
                (0..BATCH).map(|_| problem(&mut rng, size, binding)).unzip();
            // The problems are what they claim: both solvers find the optimum.
            for (p, z) in batch.iter().zip(&optima) {
                for x in [
                    nearest(p.nominal, &p.constraints).expect("feasible"),
                    clarabel(p),
                ] {
                    assert!((x[0] - z[0]).hypot(x[1] - z[1]) < 1e-3, "{x:?}, not {z:?}");
                }
            }
            let parameter = format!("{size}-constraints/{binding}-binding");
            group.bench_function(BenchmarkId::new("nearest", &parameter), |b| {
                let mut k = 0;
                b.iter(|| {
                    let p = &batch[k % BATCH];
                    k += 1;
                    nearest(black_box(p.nominal), black_box(&p.constraints))
                })
            });
            group.bench_function(BenchmarkId::new("clarabel", &parameter), |b| {
                let mut k = 0;
                b.iter(|| {
                    let p = &batch[k % BATCH];
                    k += 1;
                    clarabel(black_box(p))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, solve);
criterion_main!(benches);
