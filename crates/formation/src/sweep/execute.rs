//! Running a sweep's runs: each validated and simulated on one thread, its
//! summary reduced to a row of [`Metrics`]; a run that fails is a row with its
//! message, never a panic.

use super::{Run, Sweep};
use crate::metrics::Summary;
use crate::scenario::Scenario;
use crate::sim::simulation::{Discard, Simulation};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use toml::Value;

/// What a row of `results.csv` keeps of a run's summary (docs/sweeps.md);
/// nothing of the machine (no wall time), so that rows are the same bits
/// wherever and however many at once they run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// `E(t_N)`; absent without followers.
    pub final_e: Option<f64>,
    /// Largest `E` over all steps; absent without followers.
    pub max_e: Option<f64>,
    /// `∫E dt`; absent without followers.
    pub iae_e: Option<f64>,
    /// `√(mean_i ρ_i²)` at `t_N`, m; absent without followers.
    pub final_position_rms: Option<f64>,
    /// When every `ρ_i` settled for good, s; absent if not at the end (or
    /// without followers).
    pub convergence_time: Option<f64>,
    /// Smallest distance between two robots over the output rows, m; absent
    /// with fewer than two robots.
    pub min_separation: Option<f64>,
    /// The worst follower's final estimation position error, m; absent in
    /// global mode (and without followers).
    pub estimation_position_error: Option<f64>,
    /// … heading error, rad.
    pub estimation_heading_error: Option<f64>,
    /// … speed error, m/s.
    pub estimation_speed_error: Option<f64>,
    /// `‖p_0 − p_r‖` at `t_N`, m.
    pub leader_position_error: f64,
}

impl Metrics {
    /// The metrics of a run's summary.
    pub fn of(summary: &Summary) -> Self {
        let f = summary.formation.as_ref();
        let e = summary.estimation.as_ref();
        Self {
            final_e: f.map(|f| f.final_e),
            max_e: f.map(|f| f.max_e),
            iae_e: f.map(|f| f.iae_e),
            final_position_rms: f.map(|f| f.final_position_rms),
            convergence_time: f.and_then(|f| f.convergence_time),
            min_separation: summary.min_separation,
            estimation_position_error: e.map(|e| e.final_max_position_error),
            estimation_heading_error: e.map(|e| e.final_max_heading_error),
            estimation_speed_error: e.map(|e| e.final_max_speed_error),
            leader_position_error: summary.leader.final_position_error,
        }
    }

    /// The values of the metric columns, in the order of
    /// [`METRIC_COLUMNS`](super::METRIC_COLUMNS).
    pub fn cells(&self) -> [Option<f64>; 10] {
        [
            self.final_e,
            self.max_e,
            self.iae_e,
            self.final_position_rms,
            self.convergence_time,
            self.min_separation,
            self.estimation_position_error,
            self.estimation_heading_error,
            self.estimation_speed_error,
            Some(self.leader_position_error),
        ]
    }

    /// The metrics of the cells of [`cells`](Self::cells); `None` without the
    /// leader's error.
    pub fn from_cells(c: [Option<f64>; 10]) -> Option<Self> {
        Some(Self {
            final_e: c[0],
            max_e: c[1],
            iae_e: c[2],
            final_position_rms: c[3],
            convergence_time: c[4],
            min_separation: c[5],
            estimation_position_error: c[6],
            estimation_heading_error: c[7],
            estimation_speed_error: c[8],
            leader_position_error: c[9]?,
        })
    }
}

/// A run and what came of it: one row of `results.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The run's index.
    pub index: usize,
    /// Its axis values.
    pub values: Vec<Value>,
    /// Its replicate.
    pub replicate: usize,
    /// Its seed, if the sweep has a `seed_key`.
    pub seed: Option<u64>,
    /// Its metrics, or why it failed (diverged, or its scenario is invalid),
    /// on one line.
    pub outcome: Result<Metrics, String>,
}

impl RunResult {
    /// `ok` or `failed`, as `results.csv`'s `status` column says.
    pub fn status(&self) -> &'static str {
        if self.outcome.is_ok() { "ok" } else { "failed" }
    }

    fn of(run: &Run, outcome: Result<Metrics, String>) -> Self {
        Self {
            index: run.index,
            values: run.values.clone(),
            replicate: run.replicate,
            seed: run.seed,
            outcome,
        }
    }
}

/// A one-thread rayon pool, so that a run never steps its team in parallel
/// and its result cannot depend on the machine.
fn one_thread() -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| format!("cannot start a thread for the run: {e}"))
}

/// `text` on one line: a multi-line message's lines joined by `; `.
fn one_line(text: &str) -> String {
    let lines: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    lines.join("; ")
}

/// Runs `run` on `pool`.
fn run_on(pool: &rayon::ThreadPool, sweep: &Sweep, run: &Run) -> RunResult {
    let outcome = catch_unwind(AssertUnwindSafe(|| pool.install(|| simulate(sweep, run))))
        .unwrap_or_else(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(format!("the run panicked: {what}"))
        });
    RunResult::of(run, outcome.map_err(|e| one_line(&e)))
}

/// Validates and simulates one run.
fn simulate(sweep: &Sweep, run: &Run) -> Result<Metrics, String> {
    let text = sweep
        .scenario_text(run)
        .map_err(|e| format!("cannot apply the run's overrides: {e}"))?;
    let source = format!("{} run {}", sweep.source(), run.index);
    let scenario = Scenario::from_toml_in(&text, &source, "sweep", sweep.scenario_dir())
        .map_err(|e| format!("the run's scenario is invalid: {}", super::reasons(&e)))?;
    let summary = Simulation::of(&scenario, false)
        .and_then(|s| s.run(&mut Discard))
        .map_err(|e| e.to_string())?;
    Ok(Metrics::of(&summary))
}

/// Validates and runs `run` of `sweep` on one thread (a rayon pool of one):
/// its row, `failed` with the reason if its scenario is invalid or the run
/// diverges (or panics).
pub fn run(sweep: &Sweep, run: &Run) -> RunResult {
    match one_thread() {
        Ok(pool) => run_on(&pool, sweep, run),
        Err(e) => RunResult::of(run, Err(e)),
    }
}

/// Runs `runs` on `jobs` threads (at least one, at most one per run), each
/// run on one thread as [`run`] does; workers take the next run in `runs`'
/// order as they finish one, and `on_done` is called with each row as it is
/// ready (in completion order, from the workers' threads). The rows are
/// returned in index order, and are the same whatever `jobs`.
pub fn run_all(
    sweep: &Sweep,
    runs: &[Run],
    jobs: usize,
    on_done: impl Fn(&RunResult) + Sync,
) -> Vec<RunResult> {
    let workers = jobs.clamp(1, runs.len().max(1));
    let next = AtomicUsize::new(0);
    let rows: Mutex<Vec<Option<RunResult>>> = Mutex::new(vec![None; runs.len()]);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                let pool = one_thread();
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(r) = runs.get(k) else { break };
                    let row = match &pool {
                        Ok(pool) => run_on(pool, sweep, r),
                        Err(e) => RunResult::of(r, Err(e.clone())),
                    };
                    on_done(&row);
                    rows.lock().unwrap_or_else(|e| e.into_inner())[k] = Some(row);
                }
            });
        }
    });
    let mut rows: Vec<RunResult> = rows
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .flatten()
        .collect();
    rows.sort_by_key(|r| r.index);
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_put_on_one_line() {
        assert_eq!(
            one_line("invalid scenario x: 2 problems\n  x: `a`: b\n  x: `c`: d"),
            "invalid scenario x: 2 problems; x: `a`: b; x: `c`: d"
        );
        assert_eq!(one_line("one"), "one");
    }

    #[test]
    fn cells_round_trip() {
        let m = Metrics {
            final_e: Some(1.0),
            max_e: Some(2.0),
            iae_e: Some(3.0),
            final_position_rms: Some(4.0),
            convergence_time: None,
            min_separation: Some(5.0),
            estimation_position_error: None,
            estimation_heading_error: None,
            estimation_speed_error: None,
            leader_position_error: 6.0,
        };
        assert_eq!(Metrics::from_cells(m.cells()), Some(m));
        let mut cells = m.cells();
        cells[9] = None;
        assert_eq!(Metrics::from_cells(cells), None);
    }
}
