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
    /// End with the table in Markdown, as the README gives it.
    pub markdown: bool,
}

fn rate(x: f64) -> String {
    if x >= 1e6 {
        format!("{:.2} M", x / 1e6)
    } else {
        format!("{:.0} k", x / 1e3)
    }
}

/// The robot-steps per second a team of `n` needs to evaluate every robot's
/// law at 10 Hz in real time: one RK4 step of 0.1 s per 0.1 s of wall time.
fn real_time_at_10_hz(n: usize) -> f64 {
    10.0 * n as f64
}

/// The floor's rate for `n` followers on `threads` threads: the median of
/// `repeats` runs of `steps` steps.
fn floor_rate(n: usize, threads: usize, steps: usize, repeats: usize) -> Result<f64, RunError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    let mut floor = Floor::new(n);
    let mut rates = (0..repeats.max(1))
        .map(|_| {
            let took = pool.install(|| floor.run(steps))?;
            Ok((n * steps) as f64 / took.as_secs_f64())
        })
        .collect::<Result<Vec<f64>, RunError>>()?;
    rates.sort_by(f64::total_cmp);
    Ok(rates[rates.len() / 2])
}

/// Runs the plan, printing each line as it is measured (`print`), and returns
/// the whole output.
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
    let mut measured: Vec<Measurement> = Vec::new();
    for &graph in &plan.graphs {
        for &n in &plan.sizes {
            let steps = plan.steps.unwrap_or_else(|| benchmark::default_steps(n));
            let mut single: Option<f64> = None;
            for (k, &threads) in plan.threads.iter().enumerate() {
                let heap = (k == 0).then_some(&Heap as &dyn HeapProbe);
                let m: Measurement =
                    benchmark::measure(n, graph, threads, steps, plan.repeats, heap)?;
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
                measured.push(m);
            }
        }
    }
    let closed_loop = |graph: Graph, n: usize, threads: usize| {
        measured
            .iter()
            .find(|m| m.graph == graph && m.followers == n && m.threads == threads)
            .map(Measurement::robot_steps_per_second)
    };
    // (followers, threads, robot-steps/s)
    let mut floors: Vec<(usize, usize, f64)> = Vec::new();
    if plan.floor {
        line(String::new(), &mut out);
        line(
            format!(
                "floor: two sin_cos in SIMD lanes and the state's memory traffic per follower and evaluation, nothing else (median of {})",
                plan.repeats
            ),
            &mut out,
        );
        for &n in &plan.sizes {
            let steps = plan.steps.unwrap_or_else(|| benchmark::default_steps(n));
            let mut text = format!("  {n:>9} followers:");
            for &threads in &plan.threads {
                let r = floor_rate(n, threads, steps, plan.repeats)?;
                floors.push((n, threads, r));
                let _ = write!(text, " {} robot-steps/s on {threads}", rate(r));
            }
            line(text, &mut out);
        }
        line(
            "the closed loop against the floor, same size and threads:".to_owned(),
            &mut out,
        );
        for &graph in &plan.graphs {
            for &(n, threads, floor) in &floors {
                if let Some(r) = closed_loop(graph, n, threads) {
                    line(
                        format!(
                            "  {:<5} {n:>9} on {threads}: {:.0} % of the floor",
                            graph.name(),
                            100.0 * r / floor
                        ),
                        &mut out,
                    );
                }
            }
        }
    }
    let large: Vec<&Measurement> = measured
        .iter()
        .filter(|m| m.followers >= 1_000_000)
        .collect();
    if !large.is_empty() {
        line(String::new(), &mut out);
        line(
            "10 Hz in real time (every robot's law at 10 Hz: one RK4 step of 0.1 s per 0.1 s of wall time):"
                .to_owned(),
            &mut out,
        );
        for m in large {
            let (need, got) = (real_time_at_10_hz(m.followers), m.robot_steps_per_second());
            line(
                format!(
                    "  {:<5} {:>9} on {}: needs {} robot-steps/s, reaches {}: {}",
                    m.graph.name(),
                    m.followers,
                    m.threads,
                    rate(need),
                    rate(got),
                    if got >= need {
                        "in real time".to_owned()
                    } else {
                        format!("{:.1}x short", need / got)
                    }
                ),
                &mut out,
            );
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
    if plan.markdown {
        line(String::new(), &mut out);
        for text in markdown(&measured, &floors, &plan.threads) {
            line(text, &mut out);
        }
    }
    Ok(out)
}

/// The README's table: a row per graph and size, a column per thread count,
/// the speed-up from the first to the last, the share of the floor on each.
fn markdown(
    measured: &[Measurement],
    floors: &[(usize, usize, f64)],
    threads: &[usize],
) -> Vec<String> {
    let mut header = "| graph | followers | factor of `H` |".to_owned();
    for t in threads {
        let _ = write!(header, " {t} thread{} |", if *t == 1 { "" } else { "s" });
    }
    header.push_str(" speed-up | of the floor | peak heap / robot |");
    let columns = header.matches('|').count() - 1;
    let mut rows = vec![header, format!("|{}", "---|".repeat(columns))];
    let mut configurations: Vec<(Graph, usize)> = Vec::new();
    for m in measured {
        if !configurations.contains(&(m.graph, m.followers)) {
            configurations.push((m.graph, m.followers));
        }
    }
    for (graph, n) in configurations {
        let of = |t: usize| {
            measured
                .iter()
                .find(|m| m.graph == graph && m.followers == n && m.threads == t)
        };
        let first = of(threads[0]).expect("every thread count was measured");
        let factor = if n <= 32 {
            "–".to_owned()
        } else {
            let s = first.factor.as_secs_f64();
            if s < 1.0 {
                format!("{:.0} ms", s * 1e3)
            } else {
                format!("{s:.1} s")
            }
        };
        let mut row = format!("| {} | {} | {factor} |", graph.name(), size(n));
        let mut shares = Vec::new();
        for &t in threads {
            let m = of(t).expect("every thread count was measured");
            let r = m.robot_steps_per_second();
            let _ = write!(row, " {} |", rate(r));
            if let Some((.., floor)) = floors.iter().find(|(fn_, ft, _)| *fn_ == n && *ft == t) {
                shares.push(format!("{:.0} %", 100.0 * r / floor));
            }
        }
        let last = of(*threads.last().expect("a thread count")).expect("measured");
        let _ = write!(
            row,
            " {:.2}× | {} | {} |",
            last.robot_steps_per_second() / first.robot_steps_per_second(),
            if shares.is_empty() {
                "–".to_owned()
            } else {
                shares.join(" / ")
            },
            first
                .peak_bytes_per_robot
                .map_or("–".to_owned(), |b| format!("{b:.0} B"))
        );
        rows.push(row);
    }
    rows
}

/// `n` as the README writes team sizes: `100`, `10⁴`, `10⁵`, `10⁶`.
fn size(n: usize) -> String {
    const POWERS: [(usize, &str); 4] = [
        (10_000, "10⁴"),
        (100_000, "10⁵"),
        (1_000_000, "10⁶"),
        (10_000_000, "10⁷"),
    ];
    POWERS
        .iter()
        .find(|(p, _)| *p == n)
        .map_or(n.to_string(), |(_, s)| (*s).to_owned())
}
