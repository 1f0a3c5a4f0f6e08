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
//! configuration runs [`REPEATS`] times and prints the median of the
//! wall-clock time and, on Linux, of the CPU time of all the process's
//! threads: on a machine shared with other work the wall-clock rate understates
//! what the loop does, its rate per CPU-second does not.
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

/// The CPU time all the process's threads have run for, on Linux
/// (`/proc/self/task/*/schedstat`); `None` elsewhere.
fn cpu_time() -> Option<Duration> {
    let mut ns = 0;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(Duration::from_nanos(ns))
}

/// One run's wall-clock and CPU time.
#[derive(Debug, Clone, Copy)]
struct Times {
    wall: Duration,
    cpu: Option<Duration>,
}

/// The median wall-clock and CPU times of [`REPEATS`] runs of `scenario` on
/// `pool`.
fn median_run(scenario: &Scenario, pool: &rayon::ThreadPool) -> Times {
    let runs: Vec<Times> = (0..REPEATS)
        .map(|_| {
            pool.install(|| {
                let simulation = Simulation::of(scenario, false).expect("a valid swarm");
                let (started, cpu) = (Instant::now(), cpu_time());
                let summary = simulation.run(&mut Discard);
                let wall = started.elapsed();
                let cpu = cpu.zip(cpu_time()).map(|(a, b)| b.saturating_sub(a));
                std::hint::black_box(summary.unwrap_or_else(|e| panic!("{}: {e}", scenario.name)));
                Times { wall, cpu }
            })
        })
        .collect();
    let median = |mut d: Vec<Duration>| {
        d.sort();
        d[d.len() / 2]
    };
    Times {
        wall: median(runs.iter().map(|t| t.wall).collect()),
        cpu: runs
            .iter()
            .map(|t| t.cpu)
            .collect::<Option<Vec<_>>>()
            .map(median),
    }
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
        "robot-ticks/s = followers x ticks / wall-clock time; per CPU-s: / the CPU time of all threads"
    );
    println!(
        "{:>10} {:>7} {:>6} {:>9} {:>9} {:>15} {:>15}",
        "followers", "threads", "ticks", "wall (s)", "CPU (s)", "robot-ticks/s", "per CPU-s"
    );
    for &n in &sizes {
        // About 10^7 robot-ticks, as `formation bench` runs 10^7 robot-steps:
        // enough that the start (the first ticks' allocations, the first
        // output row) is a small part of the run.
        let ticks = (10_000_000 / n).clamp(10, 1000);
        let scenario = swarm(n, ticks);
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool");
            let times = median_run(&scenario, &pool);
            let ticks_in = |d: Duration| (n * ticks) as f64 / d.as_secs_f64() / 1e6;
            let (cpu, per_cpu) = times
                .cpu
                .map_or((f64::NAN, f64::NAN), |c| (c.as_secs_f64(), ticks_in(c)));
            println!(
                "{n:>10} {threads:>7} {ticks:>6} {:>9.3} {cpu:>9.3} {:>13.3} M {per_cpu:>13.3} M",
                times.wall.as_secs_f64(),
                ticks_in(times.wall),
            );
        }
    }
}
