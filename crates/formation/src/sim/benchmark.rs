//! The scale benchmark shared by `cargo bench` and `formation bench`: generated
//! swarms on a path or a grid graph, the full closed loop (RK4, distributed
//! estimator with its exact sparse solve, bioinspired followers), timed per
//! robot-step; and the *floor*, a kernel that does only the work a robot-step
//! cannot avoid.
//!
//! # The floor
//! Each of a step's four RK4 evaluations must, per follower, rotate by its own
//! heading (one `sin`/`cos` pair: the kinematics and the tracking error) and by
//! its estimate of the leader's heading (a second pair: the formation point and
//! the reference velocity); the differences of angles then need no further
//! trigonometric call. Besides, every evaluation reads the nine state
//! components and writes nine rates, and RK4 combines them. The floor kernel does
//! exactly that over the same structure-of-arrays layout — two `sin_cos` in SIMD
//! lanes ([`crate::model::trig`], as the closed loop computes them) and a few
//! dozen flops per follower and evaluation, the same memory streams — and
//! nothing else: no estimator, no solve, no control law. Its rate bounds what the
//! closed loop can reach on a machine.

use crate::control::safety::filter::{SafetyFilter, SafetySpec};
use crate::dynamics::integrator::{Integrator, Method};
use crate::dynamics::layout::{self, COMPONENTS};
use crate::dynamics::safety::TeamSafety;
use crate::model::body::Body;
use crate::model::trig::sin_cos_of;
use crate::model::unicycle::{Pose, Twist};
use crate::scenario::Scenario;
use crate::sim::simulation::{Discard, Simulation};
use crate::sim::system::RunError;
use crate::team::parallel::{self, for_each_chunk};
use std::time::{Duration, Instant};

/// The communication graph of a benchmark swarm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Graph {
    /// Followers in a column, each linked to the next; the first hears the leader.
    Path,
    /// A square grid of followers, 4-neighbour links; the front row hears the
    /// leader.
    Grid,
}

impl Graph {
    /// `path` or `grid`.
    pub fn name(self) -> &'static str {
        match self {
            Graph::Path => "path",
            Graph::Grid => "grid",
        }
    }

    /// Parses `path` or `grid`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "path" => Some(Graph::Path),
            "grid" => Some(Graph::Grid),
            _ => None,
        }
    }
}

/// The scenario of a benchmark: `n` followers on `graph`, `steps` RK4 steps of
/// 0.01 s, the paper's gains, two output rows. The reference drives straight at
/// the paper's varying speed and the leader starts on it, so that formations
/// hundreds of metres deep stay well-behaved; the work per robot-step does not
/// depend on the path.
pub fn scenario(n: usize, graph: Graph, steps: usize) -> Scenario {
    Scenario::from_toml(&toml(n, graph, steps), "benchmark", "benchmark")
        .expect("benchmark scenarios are valid")
}

/// The scenario file of [`scenario`].
fn toml(n: usize, graph: Graph, steps: usize) -> String {
    let dt = 0.01;
    let duration = steps as f64 * dt;
    let (shape, leaders) = match graph {
        Graph::Path => ("line", 1),
        Graph::Grid => ("grid", (n as f64).sqrt().ceil() as usize),
    };
    format!(
        "name = \"bench-{graph}-{n}\"\n\
         duration = {duration:?}\ndt = {dt:?}\nsample = {duration:?}\n\
         [reference]\npose = [0.0, 0.0, 0.6]\nv = \"3.25 - 0.25*cos(0.24*t)\"\nomega = 0.0\n\
         [leader]\npose = [0.0, 0.0, 0.6]\ncontroller = \"bioinspired\"\ngains = [0.5, 1.6, 2.0]\n\
         [estimator]\nmode = \"distributed\"\n\
         [swarm]\nfollowers = {n}\nshape = \"{shape}\"\nspacing = 0.3\ntopology = \"{topology}\"\n\
         leaders = {leaders}\ninitial = \"jitter\"\njitter = [0.1, 0.05]\nseed = 1\n\
         estimate = [0.0, 0.0, 0.6, 3.0]\ncontroller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\n",
        graph = graph.name(),
        topology = graph.name(),
        leaders = leaders.min(n),
    )
}

/// The safety filter's share of a robot-step (docs/method.md §14), as the
/// closed loop runs it at each step's first evaluation: who senses whom (the
/// cells), then every robot's program. The team stands on a square grid 0.5 m
/// apart, each robot heading about +x with a command of 1 m/s, sensing within
/// 1 m (twelve neighbours in range, the nearest inside the yield band) — so
/// the cost per robot is that of a crowded robot, whatever the team's size.
pub struct FilterBench {
    safety: TeamSafety,
    poses: Vec<Pose>,
    nominal: Twist,
    body: Body,
}

impl FilterBench {
    /// The bench of a team of `n` robots.
    pub fn new(n: usize) -> Self {
        let side = (n as f64).sqrt().ceil() as usize;
        let poses = (0..n)
            .map(|k| {
                let (i, j) = (k % side, k / side);
                let wobble = 0.3 * ((k as f64) * 0.7).sin();
                Pose::new(0.5 * i as f64, 0.5 * j as f64, wobble)
            })
            .collect();
        let spec = SafetySpec {
            distance: 0.3,
            gamma: 100.0,
            lookahead: 0.05,
            sensing_radius: Some(1.0),
            boundary: None,
            obstacles: Vec::new(),
        };
        let body = Body {
            max_speed: Some(1.0),
            max_turn_rate: Some(2.0),
            ..Body::UNICYCLE
        };
        let filter = SafetyFilter::new(spec, 0.01, [1.0, 2.0]);
        Self {
            safety: TeamSafety::new(filter, n),
            poses,
            nominal: Twist { v: 1.0, omega: 0.0 },
            body,
        }
    }

    /// Times `steps` filter passes over the whole team; returns the time and
    /// how many robot-samples the filter changed (so that the work cannot be
    /// optimized away).
    pub fn run(&mut self, steps: usize) -> (Duration, u64) {
        let started = Instant::now();
        let mut changed = 0;
        for _ in 0..steps {
            let poses = &self.poses;
            self.safety.observe(poses.len(), |k| poses[k]);
            for (k, pose) in poses.iter().enumerate() {
                let twist = self.safety.filter_robot(k, pose, self.nominal, &self.body);
                changed += u64::from(twist != self.nominal);
            }
        }
        (started.elapsed(), changed)
    }
}

/// How a benchmark observes the heap (the CLI counts allocations; `None`
/// observes nothing).
pub trait HeapProbe {
    /// Bytes allocated now; restarts the peak from here.
    fn reset(&self) -> usize;
    /// The largest number of bytes allocated since the last reset.
    fn peak(&self) -> usize;
}

/// One measured configuration.
#[derive(Debug, Clone, Copy)]
pub struct Measurement {
    /// Followers.
    pub followers: usize,
    /// The graph.
    pub graph: Graph,
    /// Worker threads.
    pub threads: usize,
    /// RK4 steps timed.
    pub steps: usize,
    /// Generating and validating the swarm, including the factorization.
    pub setup: Duration,
    /// The sparse Cholesky factorization of `H` alone.
    pub factor: Duration,
    /// The median, over the repeats, of the time of the `steps` steps.
    pub run: Duration,
    /// Peak heap bytes per follower over setup and run, if observed.
    pub peak_bytes_per_robot: Option<f64>,
}

impl Measurement {
    /// Robot-steps per second: `followers · steps / run`.
    pub fn robot_steps_per_second(&self) -> f64 {
        (self.followers * self.steps) as f64 / self.run.as_secs_f64()
    }
}

/// The default number of steps for `n` followers: about ten million
/// robot-steps, at least 100 steps.
pub fn default_steps(n: usize) -> usize {
    (10_000_000 / n.max(1)).max(100)
}

/// Generates the swarm and runs `steps` steps `repeats` times on a pool of
/// `threads` threads; the run time is the median. A run that fails is the
/// error, never a time.
pub fn measure(
    n: usize,
    graph: Graph,
    threads: usize,
    steps: usize,
    repeats: usize,
    heap: Option<&dyn HeapProbe>,
) -> Result<Measurement, RunError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    let base = heap.map(|h| h.reset());
    let started = Instant::now();
    let scenario = scenario(n, graph, steps);
    let setup = started.elapsed();
    let factor = scenario
        .graph
        .as_ref()
        .map_or(Duration::ZERO, |g| g.factor().factor_time());
    let mut runs = time_runs(scenario, repeats, &pool)?;
    runs.sort();
    let peak_bytes_per_robot = heap
        .zip(base)
        .map(|(h, base)| h.peak().saturating_sub(base) as f64 / n as f64);
    Ok(Measurement {
        followers: n,
        graph,
        threads,
        steps,
        setup,
        factor,
        run: runs[runs.len() / 2],
        peak_bytes_per_robot,
    })
}

/// Runs `scenario` `repeats` times (at least once) on `pool` and returns the
/// time of each run. A run that stops early (a state, a command or `E` not
/// finite) is an error, never a time. The last run goes without the scenario: a
/// simulation needs none of it, and allocates its run buffers only when it
/// starts.
fn time_runs(
    scenario: Scenario,
    repeats: usize,
    pool: &rayon::ThreadPool,
) -> Result<Vec<Duration>, RunError> {
    let repeats = repeats.max(1);
    let mut scenario = Some(scenario);
    (0..repeats)
        .map(|r| {
            pool.install(|| {
                let simulation =
                    Simulation::new(scenario.as_ref().expect("kept until the last run"))?;
                if r + 1 == repeats {
                    scenario = None;
                }
                let started = Instant::now();
                std::hint::black_box(simulation.run(&mut Discard)?);
                Ok(started.elapsed())
            })
        })
        .collect()
}

/// The floor kernel's state: nine columns of `n` values, as in the closed loop,
/// stepped by the same integrator.
pub struct Floor {
    n: usize,
    y: Vec<f64>,
    k1: Vec<f64>,
    integrator: Integrator,
    /// `sin`, `cos` of each heading and each estimate's heading.
    headings: [Vec<f64>; 4],
}

impl Floor {
    /// `n` followers at arbitrary headings.
    pub fn new(n: usize) -> Self {
        let len = COMPONENTS * n;
        Self {
            n,
            y: (0..len).map(|i| (i % 1000) as f64 * 1e-3).collect(),
            k1: vec![0.0; len],
            integrator: Integrator::new(Method::Rk4, len),
            headings: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    /// Runs `steps` RK4 steps of the floor's rates; returns the time taken, or
    /// the error of a state that left the finite numbers (the time of
    /// arithmetic on NaN measures nothing).
    pub fn run(&mut self, steps: usize) -> Result<Duration, RunError> {
        let (n, dt) = (self.n, 0.01);
        let parallel = parallel::worth_it(n);
        let started = Instant::now();
        for step in 0..steps {
            let t = step as f64 * dt;
            let headings = &mut self.headings;
            rates(&self.y, &mut self.k1, headings, parallel);
            self.integrator.complete_step(
                |_, y, dy| rates(y, dy, headings, parallel),
                t,
                dt,
                &mut self.y,
                &mut self.k1,
            );
        }
        std::hint::black_box(&self.y);
        let took = started.elapsed();
        if self.y.iter().all(|v| v.is_finite()) {
            Ok(took)
        } else {
            Err(RunError::NonFinite {
                robot: "the floor kernel".to_owned(),
                quantity: "the state".to_owned(),
                t: steps as f64 * dt,
                step: steps,
            })
        }
    }
}

/// The floor's rates: per follower, `sin_cos` of its heading and of its
/// estimate's (a chunk at a time, in SIMD lanes), and the rotations and
/// products that use them.
fn rates(y: &[f64], dy: &mut [f64], headings: &mut [Vec<f64>; 4], parallel: bool) {
    let n = headings[0].len();
    let c = layout::split(y, n);
    let out = layout::split_mut(dy, n);
    let [sin, cos, sin_hat, cos_hat] = headings;
    let scratch = [&mut sin[..], cos, sin_hat, cos_hat];
    for_each_chunk((out, scratch), n, parallel, &|robots,
                                                  (
        out,
        [sin, cos, sin_hat, cos_hat],
    ): (
        [&mut [f64]; COMPONENTS],
        [&mut [f64]; 4],
    )| {
        let first = robots.start;
        sin_cos_of(&c[2][robots.clone()], sin, cos);
        sin_cos_of(&c[7][robots.clone()], sin_hat, cos_hat);
        for i in robots {
            let k = i - first;
            let (s, co, sh, ch) = (sin[k], cos[k], sin_hat[k], cos_hat[k]);
            let dx = c[5][i] + 0.5 * ch - 0.2 * sh - c[0][i];
            let dy = c[6][i] + 0.5 * sh + 0.2 * ch - c[1][i];
            let ex = co * dx + s * dy;
            let ey = co * dy - s * dx;
            let ct = co * ch + s * sh;
            let v = c[8][i] * ct + 2.0 * ex - c[3][i];
            let w = 3.0 * ey + 0.5 * (s * ch - co * sh) - c[4][i];
            out[0][k] = v * co;
            out[1][k] = v * s;
            out[2][k] = w;
            out[3][k] = ex - c[3][i];
            out[4][k] = ey - c[4][i];
            out[5][k] = c[8][i] * ch;
            out[6][k] = c[8][i] * sh;
            out[7][k] = -0.1 * w;
            out[8][k] = -0.01 * v;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_thread() -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
    }

    /// A reference speed `1/(1 − t)` goes infinite at t = 1 s, halfway through
    /// the 2 s run: the benchmark reports the failure, not the time of the
    /// truncated run.
    #[test]
    fn a_run_that_goes_non_finite_is_an_error_not_a_time() {
        let text = toml(4, Graph::Path, 200);
        let diverging = text.replace("v = \"3.25 - 0.25*cos(0.24*t)\"", "v = \"1/(1 - t)\"");
        assert_ne!(diverging, text);
        let diverging = Scenario::from_toml(&diverging, "test", "test").unwrap();
        match time_runs(diverging, 3, &one_thread()) {
            Err(RunError::NonFinite { t, .. }) => assert!((t - 1.0).abs() <= 0.1, "at t = {t} s"),
            other => panic!("a diverging benchmark gave {other:?}"),
        }
        let runs = time_runs(scenario(4, Graph::Path, 200), 3, &one_thread()).unwrap();
        assert_eq!(runs.len(), 3);
    }

    /// A floor kernel whose state holds a NaN reports it instead of a time.
    #[test]
    fn a_floor_that_goes_non_finite_is_an_error_not_a_time() {
        assert!(Floor::new(4).run(10).is_ok());
        let mut floor = Floor::new(4);
        floor.y[7] = f64::NAN;
        match floor.run(10) {
            Err(RunError::NonFinite { step, .. }) => assert_eq!(step, 10),
            other => panic!("a diverging floor gave {other:?}"),
        }
    }
}
