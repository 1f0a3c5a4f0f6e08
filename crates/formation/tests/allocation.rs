//! The closed loop allocates nothing per step: a run's allocation count does not
//! grow with its number of steps.

use formation::presets;
use formation::scenario::Scenario;
use formation::simulation::{Discard, Simulation};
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

/// Allocations made by `Simulation::run` alone.
fn allocations_of_run(scenario: &Scenario) -> usize {
    let simulation = Simulation::new(scenario).unwrap();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let summary = simulation.run(&mut Discard).unwrap();
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    drop(summary);
    after - before
}

#[test]
fn run_allocations_do_not_depend_on_the_number_of_steps() {
    for name in [
        "paper-formation",
        "paper-comparison-global",
        "paper-leader-tracking",
    ] {
        let mut scenario = presets::find(name).unwrap().scenario().unwrap();
        scenario.duration = 1.0;
        let short = allocations_of_run(&scenario);
        scenario.duration = 10.0;
        let long = allocations_of_run(&scenario);
        assert_eq!(
            short, long,
            "{name}: {short} allocations for 1 s, {long} for 10 s"
        );
        // Only the summary itself is allocated.
        assert!(short < 10, "{name}: {short}");
    }
}
