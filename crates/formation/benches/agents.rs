//! Agents at scale: the sampled-data loop (docs/method.md §9) of generated grid
//! swarms, timed per robot-tick (followers × ticks / time) on one and two
//! threads.
//!
//! Each swarm is the scale benchmark's grid (`formation::sim::benchmark`: RK4
//! at `dt = 0.01 s`, distributed estimator, bioinspired followers) with a
//! `[network]` of period `P = dt = 0.01 s`, so that every step is a tick: 10 ms
//! latency, 5 ms jitter, 5 % loss, no sensing noise. A run is `ticks` ticks (the
//! first one at `t = 0` and one per step after it); its time is that of the
//! run alone, not of generating the swarm nor of building its agents. Each
//! configuration runs [`REPEATS`] times and prints the median.
//!
//! `cargo bench -p formation --bench agents` (arguments: the team sizes, default
//! `10000 100000`).

use formation::scenario::Scenario;
use formation::sim::benchmark::{self, Graph};
use formation::sim::simulation::{Discard, Simulation};
use formation::transport::faults::Faults;
use formation::transport::network::{DEFAULT_SILENCE, LinkSpec, NetworkSpec};
use std::time::{Duration, Instant};

/// Runs per configuration; the median is reported.
const REPEATS: usize = 5;

/// The control period and the integration step, s.
const PERIOD: f64 = 0.01;

/// The benchmark's network: every step a tick, messages a period late and
/// more, some lost.
fn network() -> NetworkSpec {
    NetworkSpec {
        period: PERIOD,
        timeout: 0.05,
        seed: 1,
        link: LinkSpec {
            latency: 0.01,
            jitter: 0.005,
            loss: 0.05,
        },
        overrides: Vec::new(),
        position_noise: 0.0,
        heading_noise: 0.0,
        failures: Vec::new(),
        faults: Faults::default(),
        silence: DEFAULT_SILENCE,
        catch_up: None,
    }
}

/// `n` followers on the benchmark's grid, ticking `ticks` times over the
/// network of [`network`].
fn swarm(n: usize, ticks: usize) -> Scenario {
    let mut scenario = benchmark::scenario(n, Graph::Grid, ticks - 1);
    assert_eq!(scenario.dt, PERIOD, "every step is a tick");
    scenario.network = Some(network());
    scenario
}

/// The median time of [`REPEATS`] runs of `scenario` on `pool`.
fn median_run(scenario: &Scenario, pool: &rayon::ThreadPool) -> Duration {
    let mut runs: Vec<Duration> = (0..REPEATS)
        .map(|_| {
            pool.install(|| {
                let simulation = Simulation::of(scenario, false).expect("a valid swarm");
                let started = Instant::now();
                let summary = simulation.run(&mut Discard);
                let took = started.elapsed();
                std::hint::black_box(summary.unwrap_or_else(|e| panic!("{}: {e}", scenario.name)));
                took
            })
        })
        .collect();
    runs.sort();
    runs[REPEATS / 2]
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() {
        vec![10_000, 100_000]
    } else {
        sizes
    };
    println!("sampled-data loop, grid swarms, P = dt = {PERIOD} s, RK4; median of {REPEATS} runs");
    println!(
        "{:>10} {:>7} {:>6} {:>10} {:>18}",
        "followers", "threads", "ticks", "run (s)", "robot-ticks/s"
    );
    for &n in &sizes {
        let ticks = (2_000_000 / n).clamp(10, 1000);
        let scenario = swarm(n, ticks);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool");
            let run = median_run(&scenario, &pool);
            let rate = (n * ticks) as f64 / run.as_secs_f64();
            println!(
                "{n:>10} {threads:>7} {ticks:>6} {:>10.3} {:>16.3} M",
                run.as_secs_f64(),
                rate / 1e6
            );
        }
    }
}
