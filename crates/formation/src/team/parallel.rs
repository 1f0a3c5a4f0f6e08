//! Deterministic data parallelism over robots.
//!
//! Work over `n` robots is cut into chunks of [`CHUNK`] consecutive robots, a
//! cut that depends on `n` alone. Each chunk's work, and each chunk's partial
//! result of a reduction, is therefore the same whether the chunks run on one
//! thread or many; partial results are combined in chunk order. So a run gives
//! the same bits on any number of threads.

use std::ops::Range;

/// Robots per chunk.
pub const CHUNK: usize = 1024;

/// Teams of at least this many followers are stepped in parallel.
pub const PARALLEL_FROM: usize = 4 * CHUNK;

/// Whether a team of `n` robots is worth stepping on several threads.
pub fn worth_it(n: usize) -> bool {
    n >= PARALLEL_FROM && rayon::current_num_threads() > 1
}

/// Mutable views that can be cut at a robot index, so that chunks own disjoint
/// parts of them.
pub trait Split: Sized + Send {
    /// The parts of robots `..mid` and `mid..`.
    fn split_at(self, mid: usize) -> (Self, Self);
}

impl<T: Send> Split for &mut [T] {
    #[inline]
    fn split_at(self, mid: usize) -> (Self, Self) {
        self.split_at_mut(mid)
    }
}

impl<const N: usize> Split for [&mut [f64]; N] {
    #[inline]
    fn split_at(self, mid: usize) -> (Self, Self) {
        let mut right: [&mut [f64]; N] = std::array::from_fn(|_| <&mut [f64]>::default());
        let mut k = 0;
        let left = self.map(|s| {
            let (a, b) = s.split_at_mut(mid);
            right[k] = b;
            k += 1;
            a
        });
        (left, right)
    }
}

impl<A: Split, B: Split> Split for (A, B) {
    #[inline]
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split_at(mid);
        let (b0, b1) = self.1.split_at(mid);
        ((a0, b0), (a1, b1))
    }
}

/// One slot per chunk (for partial results of reductions), cut at chunk
/// boundaries.
pub struct PerChunk<'a, T>(pub &'a mut [T]);

impl<T: Send> Split for PerChunk<'_, T> {
    #[inline]
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a, b) = self.0.split_at_mut(mid / CHUNK);
        (PerChunk(a), PerChunk(b))
    }
}

/// A run of values per robot, one run after another: robot `r`'s (counted
/// from the view's first robot) are `values[ends[r] − ends[0]..ends[r + 1] −
/// ends[0]]`, so `ends` has one entry more than the view has robots.
pub struct Segments<'a, T> {
    /// Every robot's values, one robot after another.
    pub values: &'a mut [T],
    /// Where each robot's values end, after where the first one's start.
    pub ends: &'a [usize],
}

impl<T: Send> Split for Segments<'_, T> {
    #[inline]
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (a, b) = self.values.split_at_mut(self.ends[mid] - self.ends[0]);
        let (left, right) = (&self.ends[..=mid], &self.ends[mid..]);
        (
            Segments {
                values: a,
                ends: left,
            },
            Segments {
                values: b,
                ends: right,
            },
        )
    }
}

/// Number of chunks of `n` robots.
pub fn chunks(n: usize) -> usize {
    n.div_ceil(CHUNK)
}

/// Calls `f(robots, parts)` for each chunk of the `n` robots, with the parts
/// cut to that chunk, in parallel when `parallel`.
pub fn for_each_chunk<P: Split>(
    parts: P,
    n: usize,
    parallel: bool,
    f: &(impl Fn(Range<usize>, P) + Sync),
) {
    run(parts, 0, n, parallel, f);
}

fn run<P: Split>(
    parts: P,
    start: usize,
    len: usize,
    parallel: bool,
    f: &(impl Fn(Range<usize>, P) + Sync),
) {
    if len <= CHUNK {
        if len > 0 {
            f(start..start + len, parts);
        }
        return;
    }
    let mid = (len / CHUNK / 2).max(1) * CHUNK;
    let (a, b) = parts.split_at(mid);
    if parallel {
        rayon::join(
            || run(a, start, mid, parallel, f),
            || run(b, start + mid, len - mid, parallel, f),
        );
    } else {
        run(a, start, mid, parallel, f);
        run(b, start + mid, len - mid, parallel, f);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_cover_every_robot_once_and_partials_land_in_their_slot() {
        let n = 5 * CHUNK + 17;
        for parallel in [false, true] {
            let mut out = vec![0usize; n];
            let mut partial = vec![0usize; chunks(n)];
            for_each_chunk(
                (&mut out[..], PerChunk(&mut partial)),
                n,
                parallel,
                &|robots, (o, p): (&mut [usize], PerChunk<usize>)| {
                    assert_eq!(o.len(), robots.len());
                    assert_eq!(p.0.len(), 1);
                    assert_eq!(robots.start % CHUNK, 0);
                    for (k, v) in o.iter_mut().enumerate() {
                        *v += robots.start + k;
                    }
                    p.0[0] = robots.start / CHUNK;
                },
            );
            assert!(out.iter().enumerate().all(|(i, &v)| v == i));
            assert!(partial.iter().enumerate().all(|(c, &v)| v == c));
        }
    }

    #[test]
    fn segments_give_each_chunk_the_runs_of_its_robots() {
        // Robot r has r % 3 values, each r.
        let n = 3 * CHUNK + 5;
        let mut ends = vec![0];
        for r in 0..n {
            ends.push(ends[r] + r % 3);
        }
        for parallel in [false, true] {
            let mut values = vec![usize::MAX; ends[n]];
            for_each_chunk(
                Segments {
                    values: &mut values,
                    ends: &ends,
                },
                n,
                parallel,
                &|robots, s: Segments<usize>| {
                    assert_eq!(s.ends.len(), robots.len() + 1);
                    assert_eq!(s.values.len(), s.ends[robots.len()] - s.ends[0]);
                    for (k, r) in robots.enumerate() {
                        s.values[s.ends[k] - s.ends[0]..s.ends[k + 1] - s.ends[0]].fill(r);
                    }
                },
            );
            let want: Vec<usize> = (0..n).flat_map(|r| vec![r; r % 3]).collect();
            assert_eq!(values, want);
        }
    }

    #[test]
    fn arrays_of_columns_split_together() {
        let (mut a, mut b) = (vec![1.0; 10], vec![2.0; 10]);
        let (l, r) = [&mut a[..], &mut b[..]].split_at(4);
        assert_eq!(
            (l[0].len(), l[1].len(), r[0].len(), r[1].len()),
            (4, 4, 6, 6)
        );
    }
}
