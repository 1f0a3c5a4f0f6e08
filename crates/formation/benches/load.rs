//! Loading: a scenario file that lists 10^5 followers explicitly
//! ([`formation::scenario::listing::explicit`]) read by `Scenario::from_toml`.
//! Criterion times it; this binary's global allocator counts the heap, and the
//! peak while loading, the file's text included, is printed per robot.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use formation::scenario::Scenario;
use formation::scenario::listing;
use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, keeping count of the bytes in use and their peak.
struct Counting;

/// Bytes allocated and not yet freed.
static IN_USE: AtomicUsize = AtomicUsize::new(0);
/// The largest [`IN_USE`] since it was last reset.
static PEAK: AtomicUsize = AtomicUsize::new(0);

/// Counts `size` more bytes in use.
fn grow(size: usize) {
    let now = IN_USE.fetch_add(size, Ordering::Relaxed) + size;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

// SAFETY: every call is passed on to `System` unchanged; only counters change.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is `System`'s.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grow(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is `System`'s.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grow(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract is `System`'s.
        unsafe { System.dealloc(ptr, layout) };
        IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: the caller's contract is `System`'s.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            IN_USE.fetch_sub(layout.size(), Ordering::Relaxed);
            grow(new_size);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// How many followers the listing has.
const FOLLOWERS: usize = 100_000;

/// Loads the listing once, counting: prints the peak heap while loading (the
/// text included) and what the scenario keeps, per robot.
fn peak_heap(text: &str) {
    let before = IN_USE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let scenario = Scenario::from_toml(text, "listing", "listing").expect("the listing is valid");
    let peak = PEAK.load(Ordering::Relaxed);
    let kept = IN_USE.load(Ordering::Relaxed) - before;
    assert_eq!(scenario.followers.len(), FOLLOWERS);
    drop(scenario);
    let per_robot = |bytes: usize| bytes / FOLLOWERS;
    println!(
        "load {FOLLOWERS} explicit followers: peak heap {} B/robot \
         (the text {} B/robot; the scenario keeps {} B/robot)",
        per_robot(peak - before + text.len()),
        per_robot(text.len()),
        per_robot(kept),
    );
}

fn load(c: &mut Criterion) {
    let text = listing::explicit(FOLLOWERS);
    peak_heap(&text);
    let mut group = c.benchmark_group("load");
    group.sample_size(10);
    group.bench_function(BenchmarkId::new("explicit", FOLLOWERS), |b| {
        b.iter(|| black_box(Scenario::from_toml(&text, "listing", "listing").is_ok()))
    });
    group.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
