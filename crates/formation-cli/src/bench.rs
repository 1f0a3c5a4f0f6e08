//! `formation bench`: robot-steps per second of generated swarms on path and
//! grid graphs, on one or more threads, with the factorization time, the peak
//! heap per robot and the hardware floor (see `formation::sim::benchmark`).

use formation::sim::benchmark::{self, FilterBench, Floor, Graph, HeapProbe, Measurement};
use formation::sim::system::RunError;
use std::alloc::{GlobalAlloc, Layout, System};
use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, counting the bytes in use and their peak.
pub struct Counting;

static IN_USE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to the system allocator unchanged; the
// counters only observe sizes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = IN_USE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                let now = IN_USE.fetch_add(new_size - layout.size(), Ordering::Relaxed)
                    + (new_size - layout.size());
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                IN_USE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

struct Heap;

impl HeapProbe for Heap {
    fn reset(&self) -> usize {
        let now = IN_USE.load(Ordering::Relaxed);
        PEAK.store(now, Ordering::Relaxed);
        now
    }

    fn peak(&self) -> usize {
        PEAK.load(Ordering::Relaxed)
    }
}

/// What to measure.
pub struct Plan {
    /// Team sizes.
    pub sizes: Vec<usize>,
    /// Graphs.
    pub graphs: Vec<Graph>,
    /// Thread counts.
    pub threads: Vec<usize>,
    /// Steps per run; `None`: [`benchmark::default_steps`].
    pub steps: Option<usize>,
    /// Runs per configuration (the median is reported).
    pub repeats: usize,
    /// Also measure the floor kernel.
    pub floor: bool,
    /// Also measure the safety filter's cost per robot-step.
    pub safety: bool,
}

fn rate(x: f64) -> String {
    if x >= 1e6 {
        format!("{:.2} M", x / 1e6)
    } else {
        format!("{:.0} k", x / 1e3)
    }
}

/// Runs the plan, printing each line as it is measured (`print`), and returns
/// the whole table.
pub fn bench(plan: &Plan, print: &mut dyn FnMut(&str)) -> Result<String, RunError> {
    let mut out = String::new();
    let mut line = |text: String, out: &mut String| {
        print(&text);
        out.push_str(&text);
        out.push('\n');
    };
    line(
        format!(
            "{:<5} {:>9} {:>7} {:>6} {:>8} {:>8} {:>8} {:>13} {:>8} {:>10}",
            "graph",
            "followers",
            "threads",
            "steps",
            "setup s",
            "factor s",
            "run s",
            "robot-steps/s",
            "speed-up",
            "heap/robot"
        ),
        &mut out,
    );
    for &graph in &plan.graphs {
        for &n in &plan.sizes {
            let steps = plan.steps.unwrap_or_else(|| benchmark::default_steps(n));
            let repeats = if n >= 1_000_000 { 1 } else { plan.repeats };
            let mut single: Option<f64> = None;
            for (k, &threads) in plan.threads.iter().enumerate() {
                let heap = (k == 0).then_some(&Heap as &dyn HeapProbe);
                let m: Measurement = benchmark::measure(n, graph, threads, steps, repeats, heap)?;
                let r = m.robot_steps_per_second();
                let speedup = single.map_or(String::new(), |s| format!("{:.2}x", r / s));
                single.get_or_insert(r);
                let heap = m
                    .peak_bytes_per_robot
                    .map_or(String::new(), |b| format!("{b:.0} B"));
                line(
                    format!(
                        "{:<5} {:>9} {:>7} {:>6} {:>8.3} {:>8.3} {:>8.3} {:>13} {:>8} {:>10}",
                        graph.name(),
                        n,
                        threads,
                        steps,
                        m.setup.as_secs_f64(),
                        m.factor.as_secs_f64(),
                        m.run.as_secs_f64(),
                        rate(r),
                        speedup,
                        heap
                    ),
                    &mut out,
                );
            }
        }
    }
    if plan.floor {
        line(String::new(), &mut out);
        line(
            "floor: two sin_cos and the state's memory traffic per follower and evaluation, nothing else"
                .to_owned(),
            &mut out,
        );
        for &n in &plan.sizes {
            let steps = plan.steps.unwrap_or_else(|| benchmark::default_steps(n));
            let mut text = format!("  {n:>9} followers:");
            for &threads in &plan.threads {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .expect("a thread pool");
                let mut floor = Floor::new(n);
                let took = pool.install(|| floor.run(steps))?;
                let r = (n * steps) as f64 / took.as_secs_f64();
                let _ = write!(text, " {} robot-steps/s on {threads}", rate(r));
            }
            line(text, &mut out);
        }
    }
    if plan.safety {
        line(String::new(), &mut out);
        line(
            "safety filter: the cells and every robot's program, once per step, on a crowded grid (12 robots in range each)"
                .to_owned(),
            &mut out,
        );
        for &n in &plan.sizes {
            // About 10^6 robot-samples, at least 3 steps; the median of the repeats.
            let steps = (1_000_000 / n).max(3);
            let mut bench = FilterBench::new(n);
            let mut times: Vec<f64> = (0..plan.repeats)
                .map(|_| bench.run(steps).0.as_secs_f64())
                .collect();
            times.sort_by(f64::total_cmp);
            let median = times[times.len() / 2];
            line(
                format!(
                    "  {n:>9} robots: {:.2} µs per robot-step ({steps} steps, median of {})",
                    1e6 * median / (n * steps) as f64,
                    plan.repeats
                ),
                &mut out,
            );
        }
    }
    Ok(out)
}
