//! Writing time-series rows allocates nothing, in full or aggregate columns: a
//! run's allocation count does not grow with its number of rows.

use formation::output::{Columns, TimeseriesWriter};
use formation::presets;
use formation::scenario::Scenario;
use formation::simulation::Simulation;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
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

/// Allocations made by `Simulation::run` writing rows of `columns`.
fn allocations_of_run(scenario: &Scenario, columns: &Columns) -> usize {
    let offsets: Vec<[f64; 2]> = scenario.followers.iter().map(|f| f.offset).collect();
    let simulation = Simulation::new(scenario).unwrap();
    let mut writer = TimeseriesWriter::with_columns(std::io::sink(), &offsets, columns).unwrap();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let summary = simulation.run(&mut writer).unwrap();
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    drop(summary);
    writer.finish().unwrap();
    after - before
}

#[test]
fn rows_allocate_nothing() {
    let aggregate = Columns::Aggregate { robots: vec![2] };
    for (name, columns) in [
        ("paper-formation", &Columns::Full),
        ("paper-formation", &aggregate),
        ("paper-comparison-global", &aggregate),
    ] {
        let mut scenario = presets::find(name).unwrap().scenario().unwrap();
        scenario.duration = 1.0;
        let short = allocations_of_run(&scenario, columns);
        scenario.duration = 10.0;
        let long = allocations_of_run(&scenario, columns);
        assert_eq!(
            short, long,
            "{name}, {columns:?}: {short} allocations for 1 s, {long} for 10 s"
        );
    }
}
