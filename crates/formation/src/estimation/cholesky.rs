//! The sparse Cholesky factor `H = P·L·Lᵀ·Pᵀ` of the estimator's matrix
//! (docs/method.md §5, §6, §13), for teams of any size.
//!
//! The symbolic analysis (an approximate-minimum-degree ordering `P` that keeps
//! the fill of `L` small, the elimination tree and the supernodes) and the numeric
//! factorization are faer's, done once per run; when the graph of the matrix is a
//! forest, `P` is [`ordering::forest`]'s instead, which makes no fill and
//! balanced subtrees. The solve is ours: each
//! evaluation solves `H·X = B` for three right-hand sides stored row by row, and
//! the substitutions below stream the factor once per direction for all three,
//! which is what bounds their speed.
//!
//! # Storage
//! Columns of `L` that share their sparsity pattern below the diagonal form a
//! *supernode*: columns `b…e` (`m = e − b`) with the off-diagonal rows `P_s`
//! (`p = |P_s|`), all ancestors in the elimination tree. Its values are one dense
//! column-major `(m + p) × m` block: the lower-triangular diagonal block on top,
//! the rows `P_s` below. A supernode of one column (all of a forest's) is its
//! diagonal entry followed by its rows, and the substitutions take it without the
//! diagonal block's loop.
//!
//! # Parallel substitution without races
//! Supernodes come in postorder, so every subtree of the elimination tree is a
//! contiguous range. The factor is cut once, at construction, into disjoint
//! subtrees (*tasks*) and the *top* supernodes above them. Forward substitution
//! runs the tasks independently: updates to the task's own rows go in place,
//! updates to top rows go to a per-task buffer, which is then subtracted task by
//! task, in task order, before the top supernodes are solved. Backward
//! substitution solves the top first, then the tasks, which only read top rows.
//! The cut depends on the factor alone, so the arithmetic, and every bit of the
//! result, is the same on any number of threads.

use crate::estimation::ordering;
use faer::Side;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::linalg::{SupernodalThreshold, SymbolicSupernodalParams};
use faer::sparse::{SparseColMat, Triplet};
use std::collections::BinaryHeap;
use std::time::{Duration, Instant};

/// Right-hand sides per solve: the estimator's three pose components.
pub const RHS: usize = 3;

/// A row of the three right-hand sides.
pub type Row = [f64; RHS];

/// Matrices up to this order are factored as one dense block.
const SMALL: usize = 32;

/// Marks a factor row that is not a top row.
const NOT_TOP: u32 = u32::MAX;

/// A task's subtree is split further while it holds more than this fraction of
/// the factor.
const TASK_SHARE: usize = 32;

/// Why a matrix could not be factored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FactorError {
    /// The matrix is not numerically positive definite.
    NotPositiveDefinite,
    /// Too large for 32-bit indices, or out of memory.
    TooLarge,
}

/// One independent subtree of the elimination tree.
#[derive(Debug, Clone, Copy)]
struct Task {
    /// Supernodes `first…=last` (`last` is the subtree's root).
    first: usize,
    last: usize,
}

/// The factor of a symmetric positive definite matrix and its solve.
#[derive(Debug, Clone)]
pub struct SparseCholesky {
    /// `perm[k]`: the original unknown at factor position `k`.
    perm: Vec<u32>,
    /// `position[i]`: the factor position of original unknown `i`.
    position: Vec<u32>,
    /// Supernode `s` has columns `begin[s]…begin[s+1]`.
    begin: Vec<u32>,
    /// Its off-diagonal rows are `rows[pattern[s]…pattern[s+1]]`.
    pattern: Vec<u32>,
    rows: Vec<u32>,
    /// Its block starts at `values[block[s]]`; diagonal entries hold `1/L_jj`.
    block: Vec<usize>,
    values: Vec<f64>,
    /// Disjoint subtrees, ordered by their first column.
    tasks: Vec<Task>,
    /// The top supernodes, in increasing order.
    top: Vec<u32>,
    /// `top_slot[r]`: the slot of factor row `r` among the top rows, or `NOT_TOP`.
    top_slot: Vec<u32>,
    /// The factor rows of the top supernodes' columns, by slot.
    top_rows: Vec<u32>,
    /// Whether supernode `s`'s off-diagonal rows include a top row.
    touches_top: Vec<bool>,
    /// How long the symbolic and numeric factorization took.
    factor_time: Duration,
}

/// Scratch space of a solve: the right-hand sides in factor order and the
/// per-task updates of top rows. Allocated once, reused by every solve.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// The solution in factor order.
    x: Vec<Row>,
    /// `updates[task · |top| + slot]`.
    updates: Vec<Row>,
    /// The solved top rows, by slot, for the backward substitution.
    top_x: Vec<Row>,
}

impl SparseCholesky {
    /// Factors the `n × n` symmetric matrix whose lower triangle (`row ≥ col`)
    /// is given as `(row, col, value)` triplets; repeated entries add up.
    pub fn new(
        n: usize,
        lower: impl IntoIterator<Item = (usize, usize, f64)>,
    ) -> Result<Self, FactorError> {
        if n >= NOT_TOP as usize {
            return Err(FactorError::TooLarge);
        }
        let started = Instant::now();
        let triplets: Vec<Triplet<u32, u32, f64>> = lower
            .into_iter()
            .map(|(r, c, v)| Triplet::new(r as u32, c as u32, v))
            .collect();
        let a = SparseColMat::<u32, f64>::try_new_from_triplets(n, n, &triplets)
            .map_err(|_| FactorError::TooLarge)?;
        let off_diagonal = || triplets.iter().filter(|t| t.row != t.col);
        let forest = (off_diagonal().count() < n)
            .then(|| {
                let edges: Vec<(u32, u32)> = off_diagonal().map(|t| (t.row, t.col)).collect();
                ordering::forest(n, &edges)
            })
            .flatten()
            .map(|order| {
                let mut inverse = vec![0u32; n];
                for (k, &v) in order.iter().enumerate() {
                    inverse[v as usize] = k as u32;
                }
                (order, inverse)
            });
        drop(triplets);
        let ordering = match &forest {
            Some((order, inverse)) => {
                SymmetricOrdering::Custom(PermRef::new_checked(order, inverse, n))
            }
            None => SymmetricOrdering::Amd,
        };
        // Small teams get one dense block (faer's relaxed supernodes), which
        // their solves run through fastest. Large ones get the factor faer picks
        // by its flop count, simplicial or supernodal, with exact supernodes:
        // explicit zeros cost the solve, which streams the factor, as much as
        // real entries.
        let small = n <= SMALL;
        let exact: &[(usize, f64)] = &[(usize::MAX, 0.0)];
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: if small {
                SupernodalThreshold::FORCE_SUPERNODAL
            } else {
                SupernodalThreshold::AUTO
            },
            supernodal_params: SymbolicSupernodalParams {
                relax: if small {
                    Some(&[(SMALL, 1.0)])
                } else {
                    Some(exact)
                },
            },
            ..Default::default()
        };
        let symbolic = factorize_symbolic_cholesky(a.symbolic(), Side::Lower, ordering, params)
            .map_err(|_| FactorError::TooLarge)?;
        let mut values = Vec::new();
        values
            .try_reserve_exact(symbolic.len_val())
            .map_err(|_| FactorError::TooLarge)?;
        values.resize(symbolic.len_val(), 0.0);
        let mut buffer = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(faer::Par::Seq, Default::default()),
        )
        .map_err(|_| FactorError::TooLarge)?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a.as_ref(),
                Side::Lower,
                Default::default(),
                faer::Par::Seq,
                MemStack::new(&mut buffer),
                Default::default(),
            )
            .map_err(|_| FactorError::NotPositiveDefinite)?;
        drop(buffer);
        let (perm, position) = match symbolic.perm() {
            Some(p) => {
                let (fwd, inv) = p.arrays();
                (fwd.to_vec(), inv.to_vec())
            }
            None => ((0..n as u32).collect(), (0..n as u32).collect()),
        };
        let (begin, pattern, rows, block) = match symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => {
                let supernodes = s.n_supernodes();
                let mut begin = s.supernode_begin().to_vec();
                begin.push(n as u32);
                let pattern: Vec<u32> = s.col_ptr_for_row_idx()[..=supernodes].to_vec();
                let rows = s.row_idx()[..pattern[supernodes] as usize].to_vec();
                let block: Vec<usize> = s.col_ptr_for_val()[..=supernodes]
                    .iter()
                    .map(|&v| v as usize)
                    .collect();
                (begin, pattern, rows, block)
            }
            // Faer keeps very sparse factors simplicial: one column per
            // supernode, its diagonal entry first.
            SymbolicCholeskyRaw::Simplicial(s) => {
                let ptr = s.col_ptr();
                let rows = (0..n)
                    .flat_map(|j| {
                        s.row_idx()[ptr[j] as usize + 1..ptr[j + 1] as usize]
                            .iter()
                            .copied()
                    })
                    .collect();
                (
                    (0..=n as u32).collect(),
                    (0..=n).map(|j| ptr[j] - j as u32).collect(),
                    rows,
                    ptr.iter().map(|&v| v as usize).collect(),
                )
            }
        };
        drop(symbolic);
        // Keep 1/L_jj in place of each diagonal entry: substitutions multiply.
        for s in 0..begin.len() - 1 {
            let m = (begin[s + 1] - begin[s]) as usize;
            let ld = m + (pattern[s + 1] - pattern[s]) as usize;
            for j in 0..m {
                let d = &mut values[block[s] + j * ld + j];
                *d = d.recip();
            }
        }
        let mut factor = Self {
            perm,
            position,
            begin,
            pattern,
            rows,
            block,
            values,
            tasks: Vec::new(),
            top: Vec::new(),
            top_slot: Vec::new(),
            top_rows: Vec::new(),
            touches_top: Vec::new(),
            factor_time: started.elapsed(),
        };
        factor.schedule();
        Ok(factor)
    }

    /// Order of the matrix.
    pub fn order(&self) -> usize {
        self.perm.len()
    }

    /// How long the factorization took (symbolic analysis and numeric
    /// factorization, before the solve's schedule).
    pub fn factor_time(&self) -> Duration {
        self.factor_time
    }

    /// Stored entries of `L` (including the zeros inside supernodal blocks).
    pub fn stored_entries(&self) -> usize {
        self.values.len()
    }

    /// The factor position of original unknown `i`.
    #[inline]
    pub fn position(&self, i: usize) -> usize {
        self.position[i] as usize
    }

    /// The original unknown at factor position `k`.
    #[inline]
    pub fn unknown(&self, k: usize) -> usize {
        self.perm[k] as usize
    }

    /// Scratch space for [`solve`](Self::solve).
    pub fn workspace(&self) -> Workspace {
        let top = self.top_rows.len();
        Workspace {
            x: vec![[0.0; RHS]; self.order()],
            updates: vec![[0.0; RHS]; top * self.tasks.len()],
            top_x: vec![[0.0; RHS]; top],
        }
    }

    fn supernodes(&self) -> usize {
        self.begin.len() - 1
    }

    fn columns(&self, s: usize) -> std::ops::Range<usize> {
        self.begin[s] as usize..self.begin[s + 1] as usize
    }

    fn pattern_of(&self, s: usize) -> &[u32] {
        &self.rows[self.pattern[s] as usize..self.pattern[s + 1] as usize]
    }

    /// Cuts the elimination tree into tasks and top supernodes (see the module
    /// documentation). Falls back to one task when the supernodes are not in
    /// postorder.
    fn schedule(&mut self) {
        let ns = self.supernodes();
        let n = self.order();
        let mut parent = vec![usize::MAX; ns];
        let mut column_owner = vec![0u32; n];
        for s in 0..ns {
            for c in self.columns(s) {
                column_owner[c] = s as u32;
            }
        }
        for (s, p) in parent.iter_mut().enumerate() {
            if let Some(&r) = self.pattern_of(s).iter().min() {
                *p = column_owner[r as usize] as usize;
            }
        }
        drop(column_owner);
        // Postorder check: every subtree is the range first[s]…=s.
        let mut first: Vec<usize> = (0..ns).collect();
        let mut size = vec![1usize; ns];
        let mut work: Vec<usize> = (0..ns).map(|s| self.block[s + 1] - self.block[s]).collect();
        for s in 0..ns {
            let p = parent[s];
            if p != usize::MAX {
                if p <= s {
                    return self.single_task();
                }
                first[p] = first[p].min(first[s]);
                size[p] += size[s];
                work[p] += work[s];
            }
        }
        if (0..ns).any(|s| s + 1 - first[s] != size[s]) {
            return self.single_task();
        }
        // Children lists, as a compressed array.
        let mut child_start = vec![0usize; ns + 1];
        for &p in &parent {
            if p != usize::MAX {
                child_start[p + 1] += 1;
            }
        }
        for s in 0..ns {
            child_start[s + 1] += child_start[s];
        }
        let mut fill = child_start.clone();
        let mut children = vec![0usize; child_start[ns]];
        for (s, &p) in parent.iter().enumerate() {
            if p != usize::MAX {
                children[fill[p]] = s;
                fill[p] += 1;
            }
        }
        let total: usize = (0..ns)
            .filter(|&s| parent[s] == usize::MAX)
            .map(|s| work[s])
            .sum();
        let mut heap: BinaryHeap<(usize, usize)> = (0..ns)
            .filter(|&s| parent[s] == usize::MAX)
            .map(|s| (work[s], s))
            .collect();
        let top_budget = (n / 16).max(1);
        let mut top_columns = 0;
        let mut top = Vec::new();
        while let Some(&(w, s)) = heap.peek() {
            let kids = &children[child_start[s]..child_start[s + 1]];
            let columns = self.columns(s).len();
            if w * TASK_SHARE <= total || kids.is_empty() || top_columns + columns > top_budget {
                break;
            }
            heap.pop();
            top.push(s as u32);
            top_columns += columns;
            heap.extend(kids.iter().map(|&c| (work[c], c)));
        }
        let mut tasks: Vec<Task> = heap
            .into_iter()
            .map(|(_, s)| Task {
                first: first[s],
                last: s,
            })
            .collect();
        tasks.sort_by_key(|t| t.first);
        top.sort_unstable();
        let mut top_slot = vec![NOT_TOP; n];
        let mut top_rows = Vec::with_capacity(top_columns);
        for &s in &top {
            for c in self.columns(s as usize) {
                top_slot[c] = top_rows.len() as u32;
                top_rows.push(c as u32);
            }
        }
        self.touches_top = (0..ns)
            .map(|s| {
                self.pattern_of(s)
                    .iter()
                    .any(|&r| top_slot[r as usize] != NOT_TOP)
            })
            .collect();
        self.tasks = tasks;
        self.top = top;
        self.top_slot = top_slot;
        self.top_rows = top_rows;
    }

    fn single_task(&mut self) {
        self.tasks = vec![Task {
            first: 0,
            last: self.supernodes().saturating_sub(1),
        }];
        self.top.clear();
        self.top_rows.clear();
        self.top_slot = vec![NOT_TOP; self.order()];
        self.touches_top = vec![false; self.supernodes()];
    }

    /// Solves `H·X = B` for rows `b` in the original order, through a fresh
    /// workspace: a convenience that allocates; repeated solves keep a
    /// [`Workspace`] and call [`solve`](Self::solve).
    pub fn solve_rows(&self, b: &[Row], parallel: bool) -> Vec<Row> {
        assert_eq!(b.len(), self.order(), "one row per unknown");
        let mut w = self.workspace();
        for (k, row) in w.rhs_mut().iter_mut().enumerate() {
            *row = b[self.unknown(k)];
        }
        self.solve(&mut w, parallel);
        (0..self.order())
            .map(|i| w.solution()[self.position(i)])
            .collect()
    }

    /// Solves `H·X = B` for the right-hand sides already written in factor order
    /// into the workspace (see [`Workspace::rhs_mut`]); the solution replaces them
    /// (read it with [`Workspace::solution`]). Runs the independent subtrees in
    /// parallel when `parallel`; the result does not depend on it. Allocation-free.
    pub fn solve(&self, w: &mut Workspace, parallel: bool) {
        if self.order() == 0 {
            return;
        }
        let top = self.top_rows.len();
        // Forward: L·Z = B, tasks first, their top updates into per-task buffers.
        self.each_task(
            &self.tasks,
            0,
            &mut w.x,
            &mut w.updates[..],
            &|u: &mut [Row], k| u.split_at_mut(k * top),
            parallel,
            &|task, x, first, updates: &mut [Row]| {
                updates.fill([0.0; RHS]);
                self.forward(task.first..=task.last, x, first, Some(updates));
            },
        );
        for (slot, &r) in self.top_rows.iter().enumerate() {
            let x = &mut w.x[r as usize];
            for t in 0..self.tasks.len() {
                let u = w.updates[t * top + slot];
                for k in 0..RHS {
                    x[k] -= u[k];
                }
            }
        }
        self.forward(self.top.iter().map(|&s| s as usize), &mut w.x, 0, None);
        // Backward: Lᵀ·X = Z, the top first, then the tasks reading the top.
        let top = self.top.iter().rev().map(|&s| s as usize);
        self.backward(top, &mut w.x, 0, None);
        for (slot, &r) in self.top_rows.iter().enumerate() {
            w.top_x[slot] = w.x[r as usize];
        }
        let top_x = &w.top_x;
        self.each_task(
            &self.tasks,
            0,
            &mut w.x,
            (),
            &|(), _| ((), ()),
            parallel,
            &|task, x, first, ()| {
                self.backward((task.first..=task.last).rev(), x, first, Some(top_x));
            },
        );
    }

    fn task_columns(&self, t: &Task) -> std::ops::Range<usize> {
        self.begin[t.first] as usize..self.begin[t.last + 1] as usize
    }

    /// Calls `run(task, x, first column, part)` for each of `tasks`, with `x`
    /// cut to the task's columns; `x` starts at column `offset`, and `split(parts,
    /// k)` cuts the per-task parts after the first `k` tasks. In parallel when
    /// asked: tasks touch disjoint columns.
    #[allow(clippy::too_many_arguments)]
    fn each_task<P: Send>(
        &self,
        tasks: &[Task],
        offset: usize,
        x: &mut [Row],
        parts: P,
        split: &(impl Fn(P, usize) -> (P, P) + Sync),
        parallel: bool,
        run: &(impl Fn(&Task, &mut [Row], usize, P) + Sync),
    ) {
        match tasks {
            [] => {}
            [task] => {
                let cols = self.task_columns(task);
                run(
                    task,
                    &mut x[cols.start - offset..cols.end - offset],
                    cols.start,
                    parts,
                );
            }
            _ => {
                let half = tasks.len() / 2;
                let at = self.task_columns(&tasks[half]).start;
                let (xa, xb) = x.split_at_mut(at - offset);
                let (pa, pb) = split(parts, half);
                let (ta, tb) = tasks.split_at(half);
                both(
                    parallel,
                    || self.each_task(ta, offset, xa, pa, split, parallel, run),
                    || self.each_task(tb, at, xb, pb, split, parallel, run),
                );
            }
        }
    }

    /// Supernode `s`: its first column `b`, its number of columns `m`, its
    /// off-diagonal rows `P_s`, and its block (column-major, `m + |P_s|` rows).
    #[inline(always)]
    fn supernode(&self, s: usize) -> (usize, usize, &[u32], &[f64]) {
        let (b, e) = (self.begin[s] as usize, self.begin[s + 1] as usize);
        let pattern = self.pattern_of(s);
        let start = self.block[s];
        let len = (e - b) * (e - b + pattern.len());
        (b, e - b, pattern, &self.values[start..start + len])
    }

    /// Forward substitution over `supernodes`, in that order: for each,
    /// `x_b…e ← L_diag⁻¹ x_b…e`, then `x_P −= L_below · x_b…e`. `x` starts at
    /// column `offset`; with `updates`, top rows accumulate into it instead.
    fn forward(
        &self,
        supernodes: impl Iterator<Item = usize>,
        x: &mut [Row],
        offset: usize,
        mut updates: Option<&mut [Row]>,
    ) {
        for s in supernodes {
            let (b, m, pattern, block) = self.supernode(s);
            let b = b - offset;
            let mut top = updates.as_deref_mut().filter(|_| self.touches_top[s]);
            if m == 1 {
                // One column (a path's, a tree's): its diagonal, then its rows.
                let xj = x[b].map(|v| v * block[0]);
                x[b] = xj;
                self.subtract(pattern, &block[1..], xj, x, offset, top);
                continue;
            }
            let ld = m + pattern.len();
            for j in 0..m {
                let column = &block[j * ld..(j + 1) * ld];
                let xj = x[b + j].map(|v| v * column[j]);
                x[b + j] = xj;
                for (i, &l) in column[j + 1..m].iter().enumerate() {
                    let xi = &mut x[b + j + 1 + i];
                    for k in 0..RHS {
                        xi[k] -= l * xj[k];
                    }
                }
                let top = top.as_deref_mut();
                self.subtract(pattern, &column[m..], xj, x, offset, top);
            }
        }
    }

    /// `x_r −= l_r x_j` for the rows `r` of `pattern`, `l` their entries of
    /// column `j`; with `updates`, top rows accumulate `l_r x_j` into it instead.
    #[inline(always)]
    fn subtract(
        &self,
        pattern: &[u32],
        below: &[f64],
        xj: Row,
        x: &mut [Row],
        offset: usize,
        updates: Option<&mut [Row]>,
    ) {
        let rows = pattern.iter().zip(below);
        match updates {
            Some(u) => {
                for (&r, &l) in rows {
                    let r = r as usize;
                    let (target, sign) = match self.top_slot[r] {
                        NOT_TOP => (&mut x[r - offset], -l),
                        slot => (&mut u[slot as usize], l),
                    };
                    for k in 0..RHS {
                        target[k] += sign * xj[k];
                    }
                }
            }
            None => {
                for (&r, &l) in rows {
                    let target = &mut x[r as usize - offset];
                    for k in 0..RHS {
                        target[k] -= l * xj[k];
                    }
                }
            }
        }
    }

    /// Backward substitution over `supernodes`, in that order: for each,
    /// `x_b…e ← L_diagᵀ⁻¹ (x_b…e − L_belowᵀ x_P)`; with `top_x`, top rows are
    /// read from it.
    fn backward(
        &self,
        supernodes: impl Iterator<Item = usize>,
        x: &mut [Row],
        offset: usize,
        top_x: Option<&[Row]>,
    ) {
        for s in supernodes {
            let (b, m, pattern, block) = self.supernode(s);
            let b = b - offset;
            let top = top_x.filter(|_| self.touches_top[s]);
            if m == 1 {
                // One column: its rows, then its diagonal.
                let acc = self.gather(pattern, &block[1..], x[b], x, offset, top);
                x[b] = acc.map(|v| v * block[0]);
                continue;
            }
            let ld = m + pattern.len();
            for j in (0..m).rev() {
                let column = &block[j * ld..(j + 1) * ld];
                let mut acc = x[b + j];
                for (i, &l) in column[j + 1..m].iter().enumerate() {
                    let xi = x[b + j + 1 + i];
                    for k in 0..RHS {
                        acc[k] -= l * xi[k];
                    }
                }
                let acc = self.gather(pattern, &column[m..], acc, x, offset, top);
                x[b + j] = acc.map(|v| v * column[j]);
            }
        }
    }

    /// `acc − Σ_r l_r x_r` over the rows `r` of `pattern`, `l` their entries of
    /// one column; with `top_x`, top rows are read from it.
    #[inline(always)]
    fn gather(
        &self,
        pattern: &[u32],
        below: &[f64],
        mut acc: Row,
        x: &[Row],
        offset: usize,
        top_x: Option<&[Row]>,
    ) -> Row {
        let rows = pattern.iter().zip(below);
        match top_x {
            Some(t) => {
                for (&r, &l) in rows {
                    let xr = match self.top_slot[r as usize] {
                        NOT_TOP => x[r as usize - offset],
                        slot => t[slot as usize],
                    };
                    for k in 0..RHS {
                        acc[k] -= l * xr[k];
                    }
                }
            }
            None => {
                for (&r, &l) in rows {
                    let xr = x[r as usize - offset];
                    for k in 0..RHS {
                        acc[k] -= l * xr[k];
                    }
                }
            }
        }
        acc
    }
}

/// Runs `a` and `b`, in parallel when asked.
fn both(parallel: bool, a: impl FnOnce() + Send, b: impl FnOnce() + Send) {
    if parallel {
        rayon::join(a, b);
    } else {
        a();
        b();
    }
}

impl Workspace {
    /// The right-hand sides, row `k` for the unknown at factor position `k`.
    pub fn rhs_mut(&mut self) -> &mut [Row] {
        &mut self.x
    }

    /// The solution, row `k` for the unknown at factor position `k`.
    pub fn solution(&self) -> &[Row] {
        &self.x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use proptest::prelude::*;

    /// The 5-point Laplacian of a `k × k` grid plus `shift` on node 0.
    fn grid(k: usize, shift: f64) -> (usize, Vec<(usize, usize, f64)>) {
        let n = k * k;
        let mut t = Vec::new();
        for r in 0..k {
            for c in 0..k {
                let i = r * k + c;
                let mut degree = if i == 0 { shift } else { 0.0 };
                for (dr, dc) in [(0i64, 1i64), (1, 0), (0, -1), (-1, 0)] {
                    let (rr, cc) = (r as i64 + dr, c as i64 + dc);
                    if (0..k as i64).contains(&rr) && (0..k as i64).contains(&cc) {
                        degree += 1.0;
                        let j = rr as usize * k + cc as usize;
                        if j > i {
                            t.push((j, i, -1.0));
                        }
                    }
                }
                t.push((i, i, degree));
            }
        }
        (n, t)
    }

    fn dense(n: usize, lower: &[(usize, usize, f64)]) -> DMatrix<f64> {
        let mut h = DMatrix::zeros(n, n);
        for &(r, c, v) in lower {
            h[(r, c)] += v;
            if r != c {
                h[(c, r)] += v;
            }
        }
        h
    }

    #[test]
    fn a_hand_solved_two_by_two() {
        // [[2, −1], [−1, 2]] · x = [1, 1] → x = [1, 1].
        let f = SparseCholesky::new(2, [(0, 0, 2.0), (1, 0, -1.0), (1, 1, 2.0)]).unwrap();
        let x = f.solve_rows(&[[1.0, 0.0, 3.0], [1.0, 3.0, 0.0]], false);
        let expected = [[1.0, 1.0, 2.0], [1.0, 2.0, 1.0]];
        for (a, b) in x.iter().zip(&expected) {
            for k in 0..RHS {
                assert!((a[k] - b[k]).abs() < 1e-15, "{x:?}");
            }
        }
    }

    /// A path of `n` unknowns, its links weighing 0.5…1.5, plus 1 on node 0.
    fn path(n: usize) -> Vec<(usize, usize, f64)> {
        let mut t = vec![(0, 0, 1.0)];
        for i in 1..n {
            let w = 0.5 + (i % 5) as f64 / 4.0;
            t.extend([(i, i - 1, -w), (i, i, w), (i - 1, i - 1, w)]);
        }
        t
    }

    /// Solves `H·X = B` on one thread and on two, checks that they agree bit for
    /// bit, and that the residual is a few ulps of `‖H‖∞ ‖x‖∞` (`norm` bounds
    /// `‖H‖∞`).
    fn solves_to_a_small_residual(f: &SparseCholesky, t: &[(usize, usize, f64)], norm: f64) {
        let n = f.order();
        let b: Vec<Row> = (0..n)
            .map(|i| [i as f64, (i % 7) as f64 - 3.0, 1.0])
            .collect();
        let x = f.solve_rows(&b, true);
        assert_eq!(x, f.solve_rows(&b, false), "parallel and serial differ");
        let mut back = vec![[0.0; RHS]; n];
        for &(r, c, v) in t {
            for k in 0..RHS {
                back[r][k] += v * x[c][k];
                if r != c {
                    back[c][k] += v * x[r][k];
                }
            }
        }
        let scale = norm * x.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            for k in 0..RHS {
                let r = (back[i][k] - b[i][k]).abs();
                assert!(r < 1e-12 * scale, "residual {r} at row {i} (scale {scale})");
            }
        }
    }

    #[test]
    fn a_grid_is_cut_into_tasks_and_solved_to_a_small_residual() {
        let (n, t) = grid(80, 1.0);
        let f = SparseCholesky::new(n, t.iter().copied()).unwrap();
        assert!(f.tasks.len() > 2, "{} tasks", f.tasks.len());
        assert!(!f.top.is_empty());
        solves_to_a_small_residual(&f, &t, 8.0);
    }

    /// A path is a forest: no fill, and two halves that run in parallel.
    #[test]
    fn a_path_is_factored_without_fill_in_two_halves() {
        let n = 10_000;
        let t = path(n);
        let f = SparseCholesky::new(n, t.iter().copied()).unwrap();
        assert_eq!(f.stored_entries(), 2 * n - 1);
        let largest = f.tasks.iter().map(|t| f.task_columns(t).len()).max();
        assert!(
            f.tasks.len() >= 2 && largest <= Some(n / 2),
            "{:?}",
            f.tasks
        );
        solves_to_a_small_residual(&f, &t, 7.0);
    }

    /// A path's factor past the dense size has columns of their own: the
    /// substitutions' one-column case, its tasks and top, against nalgebra's
    /// dense solve.
    #[test]
    fn one_column_supernodes_agree_with_a_dense_solve() {
        let n = 200;
        let t = path(n);
        let f = SparseCholesky::new(n, t.iter().copied()).unwrap();
        assert!((0..f.supernodes()).all(|s| f.columns(s).len() == 1));
        assert!(f.tasks.len() >= 2 && !f.top.is_empty());
        let b: Vec<Row> = (0..n)
            .map(|i| [(i as f64 * 0.3).sin(), 1.0, (i % 3) as f64])
            .collect();
        let x = f.solve_rows(&b, true);
        let dense = nalgebra::Cholesky::new(dense(n, &t)).unwrap();
        for k in 0..RHS {
            let want = dense.solve(&DVector::from_iterator(n, b.iter().map(|r| r[k])));
            let scale = want.amax();
            for i in 0..n {
                let error = (x[i][k] - want[i]).abs();
                assert!(error <= 1e-12 * scale, "{error} at row {i} (scale {scale})");
            }
        }
    }

    #[test]
    fn an_indefinite_matrix_is_rejected() {
        let r = SparseCholesky::new(2, [(0, 0, 1.0), (1, 0, 2.0), (1, 1, 1.0)]);
        assert_eq!(r.unwrap_err(), FactorError::NotPositiveDefinite);
    }

    proptest! {
        #[test]
        fn residual_of_random_sparse_spd_systems(
            n in 1usize..60,
            links in proptest::collection::vec((0usize..60, 0usize..60, 0.1f64..3.0), 0..150),
            b in proptest::collection::vec(-5.0f64..5.0, 180),
        ) {
            // A weighted Laplacian plus a positive diagonal: SPD.
            let mut t: Vec<(usize, usize, f64)> = (0..n).map(|i| (i, i, 0.5 + i as f64 * 0.01)).collect();
            for &(i, j, w) in &links {
                let (i, j) = (i % n, j % n);
                if i != j {
                    t.push((i.max(j), i.min(j), -w));
                    t.push((i, i, w));
                    t.push((j, j, w));
                }
            }
            let f = SparseCholesky::new(n, t.iter().copied()).unwrap();
            let rhs: Vec<Row> = (0..n).map(|i| [b[3 * i], b[3 * i + 1], b[3 * i + 2]]).collect();
            let x = f.solve_rows(&rhs, true);
            let h = dense(n, &t);
            for k in 0..RHS {
                let xk = DVector::from_iterator(n, x.iter().map(|r| r[k]));
                let back = &h * xk;
                for i in 0..n {
                    prop_assert!((back[i] - rhs[i][k]).abs() < 1e-9, "residual {}", back[i] - rhs[i][k]);
                }
            }
        }
    }
}
