//! The closed loop allocates nothing per step, and writing time-series rows
//! nothing per row, in full or aggregate columns: a run's allocation count does
//! not grow with its number of steps.
//!
//! The runs here are of small teams, stepped on the calling thread; only that
//! thread's allocations are counted. Other threads' (the thread pool's
//! workers', the test harness's) come whenever the scheduler runs them, and
//! are not the run's: counted, they made the counts differ by a few on a
//! loaded machine.

use formation::io::output::{Columns, TimeseriesWriter};
use formation::scenario::Scenario;
use formation::scenario::presets;
use formation::sim::simulation::{Discard, Recorder, Simulation};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether this thread's allocations are counted.
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTED.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made on this thread by `Simulation::run` recording into
/// `recorder`.
fn allocations_of_run(scenario: &Scenario, recorder: &mut dyn Recorder) -> usize {
    let simulation = Simulation::new(scenario).unwrap();
    assert!(!formation::team::parallel::worth_it(
        scenario.followers.len()
    ));
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    COUNTED.with(|c| c.set(true));
    let summary = simulation.run(recorder).unwrap();
    COUNTED.with(|c| c.set(false));
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    drop(summary);
    after - before
}

#[test]
fn run_allocations_do_not_depend_on_the_number_of_steps_or_rows() {
    steps_allocate_nothing();
    rows_allocate_nothing();
}

fn steps_allocate_nothing() {
    for name in [
        "paper-formation",
        "paper-comparison-global",
        "paper-leader-tracking",
    ] {
        let mut scenario = presets::find(name).unwrap().scenario().unwrap();
        scenario.duration = 1.0;
        let short = allocations_of_run(&scenario, &mut Discard);
        scenario.duration = 10.0;
        let long = allocations_of_run(&scenario, &mut Discard);
        assert_eq!(
            short, long,
            "{name}: {short} allocations for 1 s, {long} for 10 s"
        );
        // Only the summary itself is allocated.
        assert!(short < 10, "{name}: {short}");
    }
}

/// Part of the one test of this file: tests run on parallel threads, and the
/// allocation counter is global.
fn rows_allocate_nothing() {
    let aggregate = Columns::Aggregate { robots: vec![2] };
    for (name, columns) in [
        ("paper-formation", &Columns::Full),
        ("paper-formation", &aggregate),
        ("paper-comparison-global", &aggregate),
    ] {
        let mut scenario = presets::find(name).unwrap().scenario().unwrap();
        let offsets: Vec<[f64; 2]> = scenario.followers.iter().map(|f| f.offset).collect();
        let mut count = |duration: f64| {
            scenario.duration = duration;
            let mut writer =
                TimeseriesWriter::with_columns(std::io::sink(), &offsets, columns).unwrap();
            let n = allocations_of_run(&scenario, &mut writer);
            writer.finish().unwrap();
            n
        };
        let (short, long) = (count(1.0), count(10.0));
        assert_eq!(
            short, long,
            "{name}, {columns:?}: {short} allocations for 1 s, {long} for 10 s"
        );
    }
}
