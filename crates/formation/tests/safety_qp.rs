//! The safety filter's quadratic program, [`nearest`] (docs/method.md §14.3),
//! on seeded random problems of two variables and 1–20 half-planes, checked
//! three ways:
//!
//! - against its own optimality conditions, which need no other solver: the
//!   answer meets every constraint to rounding and `nominal − z` is a
//!   nonnegative combination of the normals of the constraints active at `z`
//!   (KKT, sufficient for this convex program);
//! - against what the problem's construction fixes: the optimum, the nominal
//!   itself when it is feasible, or whether the polygon is empty;
//! - against the interior point solver Clarabel: both agree on whether the
//!   polygon is empty, and on the optimum to Clarabel's accuracy, and
//!   `nearest`'s objective is never above Clarabel's, which a wrong but nearby
//!   answer cannot fake.
//!
//! The problems are built to cover what the filter meets: the nominal
//! feasible, one or two constraints binding, nearly (and exactly) parallel
//! constraints, empty polygons, and plain random ones. Problems within
//! [`EXACT`] of the feasibility boundary, where solvers may fairly disagree
//! about emptiness, are left out.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverStatus,
};
use formation::control::safety::qp::{HalfPlane, nearest};
use proptest::prelude::*;
use proptest::test_runner::{RngSeed, TestRunner};
use std::cell::Cell;
use std::f64::consts::{PI, TAU};

/// Slack for rounding: on feasibility, activity, the KKT conditions and an
/// answer known by construction (`nearest` is exact up to rounding).
const EXACT: f64 = 1e-9;

/// Slack on the optimum against Clarabel: interior point accuracy.
const INTERIOR: f64 = 1e-6;

/// Problems of each kind.
const CASES: u32 = 100;

/// A program: minimize `‖z − nominal‖²` subject to `constraints`.
#[derive(Debug, Clone)]
struct Problem {
    nominal: [f64; 2],
    constraints: Vec<HalfPlane>,
}

/// What is known of a problem's answer without `nearest`.
#[derive(Debug, Clone, Copy)]
enum Known {
    /// The nominal meets every constraint: `nearest` returns it bit for bit.
    Nominal,
    /// The optimum, by construction.
    Optimum([f64; 2]),
    /// The polygon is not empty, by [`margin`].
    Feasible,
    /// The polygon is empty, at least [`EXACT`] from the feasibility boundary.
    Empty,
}

/// What Clarabel makes of a problem.
#[derive(Debug, Clone, Copy)]
enum Verdict {
    Optimum([f64; 2]),
    Empty,
    /// It stopped short of its tolerances (`AlmostSolved`,
    /// `InsufficientProgress`, …): on a few problems in a thousand.
    Undecided,
}

fn unit(angle: f64) -> [f64; 2] {
    [angle.cos(), angle.sin()]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn plane(a: [f64; 2], b: f64) -> HalfPlane {
    HalfPlane::new(a, b).expect("a unit normal")
}

/// `‖z − nominal‖²`.
fn objective(p: &Problem, z: [f64; 2]) -> f64 {
    let d = distance(z, p.nominal);
    d * d
}

/// The largest excess `a·z − b` of a constraint at `z`.
fn violation(p: &Problem, z: [f64; 2]) -> f64 {
    p.constraints
        .iter()
        .map(|c| c.excess(z))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Clarabel's settings: silent, and with the duality gap closed to `1e-13`
/// instead of `1e-8`. The objective is strongly convex, so a gap `ε` leaves
/// the point up to `√ε` off the optimum: the default's `1e-4`, not
/// [`INTERIOR`].
fn settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-13)
        .tol_gap_rel(1e-13)
        .tol_feas(1e-12)
        .build()
        .expect("valid settings")
}

/// The `m × n` matrix with dense `columns` (each of length `m`), in CSC form.
fn csc(m: usize, columns: &[Vec<f64>]) -> CscMatrix<f64> {
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for column in columns {
        for (i, &v) in column.iter().enumerate().filter(|(_, v)| **v != 0.0) {
            rowval.push(i);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(m, columns.len(), colptr, rowval, nzval)
}

/// Column `i` of the constraints' normals, then `tail`.
fn normals(p: &Problem, i: usize, tail: &[f64]) -> Vec<f64> {
    p.constraints
        .iter()
        .map(|c| c.a[i])
        .chain(tail.iter().copied())
        .collect()
}

/// The constraints' `b`, then `tail`.
fn bounds(p: &Problem, tail: &[f64]) -> Vec<f64> {
    p.constraints
        .iter()
        .map(|c| c.b)
        .chain(tail.iter().copied())
        .collect()
}

/// Clarabel's answer. It minimizes `½x'Px + q'x`, here `‖x‖² − 2·nominal·x`,
/// subject to `Ax + s = b`, `s ≥ 0`.
fn clarabel(p: &Problem) -> Verdict {
    let m = p.constraints.len();
    let hessian = csc(2, &[vec![2.0, 0.0], vec![0.0, 2.0]]);
    let q = [-2.0 * p.nominal[0], -2.0 * p.nominal[1]];
    let a = csc(m, &[normals(p, 0, &[]), normals(p, 1, &[])]);
    let cones = [NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&hessian, &q, &a, &bounds(p, &[]), &cones, settings())
        .expect("a well-formed program");
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved => Verdict::Optimum([solver.solution.x[0], solver.solution.x[1]]),
        SolverStatus::PrimalInfeasible => Verdict::Empty,
        _ => Verdict::Undecided,
    }
}

/// How far the problem is from the feasibility boundary: the largest `t ≤ 1`
/// such that some `z` meets every constraint tightened by `t` (`a·z + t ≤ b`),
/// negative when the polygon is empty; `None` when Clarabel, which solves
/// it as a linear program in `(z, t)`, does not.
fn margin(p: &Problem) -> Option<f64> {
    let m = p.constraints.len();
    let a = csc(
        m + 1,
        &[
            normals(p, 0, &[0.0]),
            normals(p, 1, &[0.0]),
            vec![1.0; m + 1],
        ],
    );
    let cones = [NonnegativeConeT(m + 1)];
    let q = [0.0, 0.0, -1.0];
    let mut solver = DefaultSolver::new(
        &CscMatrix::zeros((3, 3)),
        &q,
        &a,
        &bounds(p, &[1.0]),
        &cones,
        settings(),
    )
    .expect("a well-formed program");
    solver.solve();
    (solver.solution.status == SolverStatus::Solved).then(|| solver.solution.x[2])
}

/// Whether `z` meets the KKT conditions: `nominal − z = Σ λ_k a_k` with
/// `λ_k ≥ 0` over the constraints active at `z` (within [`EXACT`]). In the
/// plane a vector in the cone of some normals is a nonnegative combination of
/// at most two of them (Carathéodory), so trying no normal, each one and each
/// non-parallel pair decides it, however many constraints are active.
fn kkt(p: &Problem, z: [f64; 2]) -> bool {
    let r = [p.nominal[0] - z[0], p.nominal[1] - z[1]];
    let tol = EXACT * (1.0 + r[0].hypot(r[1]));
    let active: Vec<[f64; 2]> = p
        .constraints
        .iter()
        .filter(|c| c.excess(z).abs() <= EXACT)
        .map(|c| c.a)
        .collect();
    let one = |a: [f64; 2]| {
        let lambda = dot(r, a);
        lambda >= -tol && distance(r, [lambda * a[0], lambda * a[1]]) <= tol
    };
    let two = |a: [f64; 2], c: [f64; 2]| {
        let det = a[0] * c[1] - a[1] * c[0];
        det.abs() > f64::EPSILON
            && (r[0] * c[1] - r[1] * c[0]) / det >= -tol
            && (a[0] * r[1] - a[1] * r[0]) / det >= -tol
    };
    r[0].hypot(r[1]) <= tol
        || active.iter().any(|&a| one(a))
        || active
            .iter()
            .enumerate()
            .any(|(i, &a)| active[i + 1..].iter().any(|&c| two(a, c)))
}

/// Every check on one problem; `undecided` counts the problems Clarabel
/// left undecided, on which it is not compared.
fn check(p: &Problem, known: Known, undecided: &Cell<u32>) -> Result<(), TestCaseError> {
    let ours = nearest(p.nominal, &p.constraints);
    match known {
        Known::Nominal => prop_assert_eq!(ours, Some(p.nominal)),
        Known::Optimum(optimum) => {
            let z = ours.ok_or_else(|| TestCaseError::fail("no answer"))?;
            prop_assert!(
                distance(z, optimum) <= EXACT * (1.0 + optimum[0].hypot(optimum[1])),
                "{z:?}, not the optimum {optimum:?}"
            );
        }
        Known::Feasible => prop_assert!(ours.is_some(), "no answer"),
        Known::Empty => prop_assert_eq!(ours, None),
    }
    if let Some(z) = ours {
        prop_assert!(violation(p, z) <= EXACT, "{z:?} is infeasible");
        prop_assert!(kkt(p, z), "{z:?} fails the KKT conditions");
    }
    match (ours, clarabel(p)) {
        (_, Verdict::Undecided) => undecided.set(undecided.get() + 1),
        (None, Verdict::Empty) => {}
        (Some(z), Verdict::Optimum(x)) => {
            prop_assert!(distance(z, x) <= INTERIOR, "{z:?}, Clarabel {x:?}");
            prop_assert!(
                objective(p, z) <= objective(p, x) + EXACT,
                "{z:?} costs {}, Clarabel's {x:?} {}",
                objective(p, z),
                objective(p, x)
            );
        }
        (ours, theirs) => prop_assert!(false, "nearest {ours:?}, Clarabel {theirs:?}"),
    }
    Ok(())
}

/// [`check`] on [`CASES`] problems drawn from `problems` with `seed`; at most
/// one in fifty left undecided by Clarabel.
fn run(seed: u64, problems: impl Strategy<Value = (Problem, Known)>) {
    let undecided = Cell::new(0);
    let mut runner = TestRunner::new(ProptestConfig {
        cases: CASES,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    if let Err(e) = runner.run(&problems, |(p, known)| check(&p, known, &undecided)) {
        panic!("{e}");
    }
    assert!(
        undecided.get() <= CASES / 50,
        "Clarabel left {} of {CASES} undecided",
        undecided.get()
    );
}

/// Log-uniform on `[low, high)`.
fn log_uniform(low: f64, high: f64) -> impl Strategy<Value = f64> {
    (low.ln()..high.ln()).prop_map(f64::exp)
}

fn point() -> impl Strategy<Value = [f64; 2]> {
    [-2.0..2.0f64, -2.0..2.0f64]
}

/// Constraints at a point, each `(unit normal, number)`: a multiplier when
/// they bind there, a slack when they clear it.
type Planes = Vec<([f64; 2], f64)>;

/// `count` constraints clear of a point, the slack `1e-6` to 2.
fn clear(count: std::ops::RangeInclusive<usize>) -> impl Strategy<Value = Planes> {
    prop::collection::vec(((0.0..TAU).prop_map(unit), log_uniform(1e-6, 2.0)), count)
}

/// A problem whose optimum is `z` (random) by construction, from `parts`:
/// each binding constraint `(a, λ)` passes through `z`, each clear one `(a, s)`
/// lies `s` beyond it, and the nominal is `z + Σ λ·a` — the KKT conditions,
/// sufficient for this convex program. In a random order, which is all that
/// changes the work of Seidel's rule.
fn optimal_at(
    parts: impl Strategy<Value = (Planes, Planes)>,
) -> impl Strategy<Value = (Problem, Known)> {
    (point(), parts).prop_flat_map(|(z, (binding, clear))| {
        let mut nominal = z;
        for &(a, lambda) in &binding {
            nominal[0] += lambda * a[0];
            nominal[1] += lambda * a[1];
        }
        let constraints: Vec<HalfPlane> = binding
            .iter()
            .map(|&(a, _)| plane(a, dot(a, z)))
            .chain(clear.iter().map(|&(a, s)| plane(a, dot(a, z) + s)))
            .collect();
        let known = if binding.is_empty() {
            Known::Nominal
        } else {
            Known::Optimum(z)
        };
        Just(constraints)
            .prop_shuffle()
            .prop_map(move |constraints| {
                (
                    Problem {
                        nominal,
                        constraints,
                    },
                    known,
                )
            })
    })
}

/// A binding constraint, `(unit normal, multiplier)`, with a random normal.
fn binding() -> impl Strategy<Value = ([f64; 2], f64)> {
    ((0.0..TAU).prop_map(unit), log_uniform(1e-3, 3.0))
}

/// An empty polygon: three constraints whose normals `a_k` positively span
/// the plane (`Σ λ_k a_k = 0`, `λ_k ≥ 0`), each `g_k` (`1e-6` to 1) short of a
/// point `c`, so that `Σ λ_k a_k·z ≤ Σ λ_k b_k < 0` cannot hold; the margin is
/// `−Σ λ_k g_k / Σ λ_k ≤ −1e-6`, and random `extra` constraints only lower it.
/// The first two normals are 0.05 to π − 0.05 apart, nearly opposite (π −
/// `1e-2` to π − `1e-4`), or exactly opposite (negated, as the filter's caps
/// are: a slab of negative width, which alone is empty).
fn empty() -> impl Strategy<Value = (Problem, Known)> {
    let gap = prop_oneof![
        0.05..PI - 0.05,
        log_uniform(1e-4, 1e-2).prop_map(|d| PI - d),
        Just(PI),
    ];
    (
        (0.0..TAU, gap, 0.01..0.99f64),
        [0; 3].map(|_| log_uniform(1e-6, 1.0)),
        point(),
        point(),
        prop::collection::vec((0.0..TAU, -1.0..2.0f64), 0..=17),
    )
        .prop_flat_map(|((t, alpha, beta), short, c, nominal, extra)| {
            let first = unit(t);
            let second = if alpha == PI {
                [-first[0], -first[1]]
            } else {
                unit(t + alpha)
            };
            // The third normal π − (1 − β)·α past the second and π − β·α short
            // of the first: the three gaps all at most π.
            let third = unit(t + PI + beta * alpha);
            let constraints: Vec<HalfPlane> = [first, second, third]
                .into_iter()
                .zip(short)
                .map(|(a, g)| plane(a, dot(a, c) - g))
                .chain(
                    extra
                        .iter()
                        .map(|&(t, b)| plane(unit(t), dot(unit(t), c) + b)),
                )
                .collect();
            Just(constraints)
                .prop_shuffle()
                .prop_map(move |constraints| {
                    (
                        Problem {
                            nominal,
                            constraints,
                        },
                        Known::Empty,
                    )
                })
        })
}

/// A plain random problem: 1–20 random half-planes at −0.5 to 2 from the
/// origin and a nominal in `[−3, 3]²`, feasible or not by [`margin`], and not
/// within [`EXACT`] of the feasibility boundary.
fn random() -> impl Strategy<Value = (Problem, Known)> {
    (
        [-3.0..3.0f64, -3.0..3.0f64],
        prop::collection::vec((0.0..TAU, -0.5..2.0f64), 1..=20),
    )
        .prop_filter_map("near the feasibility boundary", |(nominal, planes)| {
            let p = Problem {
                nominal,
                constraints: planes.iter().map(|&(t, b)| plane(unit(t), b)).collect(),
            };
            let known = match margin(&p)? {
                t if t > EXACT => Known::Feasible,
                t if t < -EXACT => Known::Empty,
                _ => return None,
            };
            Some((p, known))
        })
}

/// The nominal feasible: returned as it is.
#[test]
fn a_feasible_nominal() {
    run(0x5afe_0001, optimal_at((Just(Vec::new()), clear(1..=20))));
}

/// One constraint binding: the nominal's projection on its line.
#[test]
fn one_binds() {
    run(
        0x5afe_0002,
        optimal_at((binding().prop_map(|b| vec![b]), clear(0..=19))),
    );
}

/// Two constraints binding at a vertex, 0.05 to π − 0.05 apart.
#[test]
fn two_bind() {
    let pair = (binding(), 0.05..PI - 0.05, log_uniform(1e-3, 3.0)).prop_map(|(b, gap, lambda)| {
        let t = b.0[1].atan2(b.0[0]) + gap;
        vec![b, (unit(t), lambda)]
    });
    run(0x5afe_0003, optimal_at((pair, clear(0..=18))));
}

/// A binding constraint and a partner at `δ` (0, or `1e-4` to 0.1) from its
/// normal or from the opposite one: binding too (a vertex with a thin normal
/// cone, or the apex of a thin wedge) or clear by `1e-6` to 0.1 (a line
/// crossing far away, or a thin slab). An exactly opposite partner always
/// clears: through `z` it would leave a line, on the feasibility boundary.
/// Below `δ = 1e-4` a vertex is so ill-conditioned that `nearest`'s slack of
/// `1e-12` on a constraint may move it by more than [`EXACT`].
#[test]
fn nearly_parallel() {
    let parts = (
        binding(),
        prop_oneof![Just(0.0), log_uniform(1e-4, 0.1)],
        any::<bool>(),
        prop_oneof![log_uniform(1e-3, 3.0).prop_map(Some), Just(None)],
        log_uniform(1e-6, 0.1),
        clear(0..=18),
    )
        .prop_map(|(b, delta, opposite, lambda, slack, mut clear)| {
            let t = b.0[1].atan2(b.0[0]);
            let partner = unit(if opposite { t + PI - delta } else { t + delta });
            match lambda.filter(|_| !(opposite && delta == 0.0)) {
                Some(lambda) => (vec![b, (partner, lambda)], clear),
                None => {
                    clear.push((partner, slack));
                    (vec![b], clear)
                }
            }
        });
    run(0x5afe_0004, optimal_at(parts));
}

/// An empty polygon: `None`, and Clarabel's certificate of infeasibility.
#[test]
fn an_empty_polygon() {
    run(0x5afe_0005, empty());
}

/// Random problems, away from the feasibility boundary.
#[test]
fn random_problems() {
    run(0x5afe_0006, random());
}
