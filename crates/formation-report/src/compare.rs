//! The metrics of several runs side by side, as Markdown and CSV.
//!
//! When some run has a safety filter (`summary.json`'s `safety`), the rows
//! after `min separation` (which every run has, from its output rows) say what
//! the filter did: `–` for a run without one.

use crate::data::RunData;
use crate::numbers::format_value;
use formation::metrics::summary::{FollowerDistribution, SafetySummary};
use formation::metrics::{EstimationSummary, FollowerSummary, FormationSummary};

/// One row of the table: a metric, its unit, and how to read it from a run.
type Metric = (&'static str, &'static str, fn(&RunData) -> Option<f64>);

/// The largest value over the followers: from the per-follower list, or else
/// the distribution's maximum.
fn worst(
    r: &RunData,
    f: fn(&FollowerSummary) -> f64,
    d: fn(&FollowerDistribution) -> f64,
) -> Option<f64> {
    match &r.summary.per_follower {
        Some(per) => per.iter().map(f).reduce(f64::max),
        None => r.summary.per_follower_distribution.as_ref().map(d),
    }
}

fn formation(r: &RunData) -> Option<&FormationSummary> {
    r.summary.formation.as_ref()
}

fn estimation(r: &RunData) -> Option<&EstimationSummary> {
    r.summary.estimation.as_ref()
}

#[rustfmt::skip]
const METRICS: [Metric; 20] = [
    ("followers", "", |r| Some(r.followers as f64)),
    ("duration", "s", |r| Some(r.summary.duration)),
    ("dt", "s", |r| Some(r.summary.dt)),
    ("steps", "", |r| Some(r.summary.steps as f64)),
    ("leader final position error", "m", |r| Some(r.summary.leader.final_position_error)),
    ("leader max position error", "m", |r| Some(r.summary.leader.max_position_error)),
    ("final E", "", |r| formation(r).map(|f| f.final_e)),
    ("max E", "", |r| formation(r).map(|f| f.max_e)),
    ("IAE of E", "s", |r| formation(r).map(|f| f.iae_e)),
    ("final position RMS", "m", |r| formation(r).map(|f| f.final_position_rms)),
    ("convergence time", "s", |r| formation(r).and_then(|f| f.convergence_time)),
    ("final estimation position error (worst)", "m", |r| estimation(r).map(|e| e.final_max_position_error)),
    ("final estimation heading error (worst)", "rad", |r| estimation(r).map(|e| e.final_max_heading_error)),
    ("final speed estimation error (worst)", "m/s", |r| estimation(r).map(|e| e.final_max_speed_error)),
    ("follower peak linear acceleration (worst)", "m/s²", |r| worst(r, |f| f.peak_linear_accel, |d| d.peak_linear_accel.max)),
    ("follower peak angular acceleration (worst)", "rad/s²", |r| worst(r, |f| f.peak_angular_accel, |d| d.peak_angular_accel.max)),
    ("follower max speed (worst)", "m/s", |r| worst(r, |f| f.max_abs_v, |d| d.max_abs_v.max)),
    ("follower max turn rate (worst)", "rad/s", |r| worst(r, |f| f.max_abs_omega, |d| d.max_abs_omega.max)),
    ("min separation", "m", |r| r.summary.min_separation),
    ("wall time", "s", |r| Some(r.summary.wall_time_s)),
];

/// The row after which the safety rows come.
const BEFORE_SAFETY: &str = "min separation";

/// A row of the safety object: a metric, its unit, and how to read it.
type SafetyMetric = (
    &'static str,
    &'static str,
    fn(&SafetySummary) -> Option<f64>,
);

#[rustfmt::skip]
const SAFETY_METRICS: [SafetyMetric; 3] = [
    ("safety distance d", "m", |s| Some(s.distance)),
    ("violations (centres < distance)", "steps", |s| Some(s.violations as f64)),
    ("smallest distance between centres", "m", |s| s.min_distance),
];

#[rustfmt::skip]
const BLOCKED_METRICS: [SafetyMetric; 2] = [
    ("blocked time", "s", |s| Some(s.blocked_time)),
    ("longest blocked time (one robot)", "s", |s| Some(s.max_blocked_time)),
];

/// The row of `values` (one per run, `None` when absent).
fn value_row(metric: &'static str, unit: &'static str, values: &[Option<f64>]) -> TableRow {
    TableRow {
        metric,
        unit,
        shown: values
            .iter()
            .map(|v| v.map_or("–".to_owned(), format_value))
            .collect(),
        exact: values
            .iter()
            .map(|v| v.map_or(String::new(), |x| format!("{x:?}")))
            .collect(),
    }
}

/// The rows of the runs' safety objects, when one has one: the distance the
/// filter keeps, the violations, the smallest distance between centres, how
/// often the filter changed a command and found none, and how long it held
/// robots back; `–` for a run without a safety filter.
fn safety_rows(runs: &[RunData]) -> Vec<TableRow> {
    let safety: Vec<Option<&SafetySummary>> =
        runs.iter().map(|r| r.summary.safety.as_ref()).collect();
    if safety.iter().all(Option::is_none) {
        return Vec::new();
    }
    let row = |&(metric, unit, value): &SafetyMetric| {
        let values: Vec<Option<f64>> = safety.iter().map(|s| s.and_then(value)).collect();
        value_row(metric, unit, &values)
    };
    let mut rows: Vec<TableRow> = SAFETY_METRICS.iter().map(row).collect();
    let counts = |s: &Option<&SafetySummary>, exact: bool| match s {
        Some(s) if exact => format!("{} / {}", s.changed, s.infeasible),
        Some(s) => format!(
            "{} / {}",
            format_value(s.changed as f64),
            format_value(s.infeasible as f64)
        ),
        None if exact => String::new(),
        None => "–".to_owned(),
    };
    rows.push(TableRow {
        metric: "filter changed / infeasible",
        unit: "robot-samples",
        shown: safety.iter().map(|s| counts(s, false)).collect(),
        exact: safety.iter().map(|s| counts(s, true)).collect(),
    });
    rows.extend(BLOCKED_METRICS.iter().map(row));
    rows
}

/// One metric of every run.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// What is measured.
    pub metric: &'static str,
    /// Its unit, empty when it has none.
    pub unit: &'static str,
    /// One value per run, as shown (4 significant digits, `–` when absent).
    pub shown: Vec<String>,
    /// One value per run at full precision (empty when absent).
    pub exact: Vec<String>,
}

/// The metrics of several runs side by side: one row per metric, one column per
/// run.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The runs' names, in order.
    pub runs: Vec<String>,
    /// The rows, the mode first (then the safety rows, after `min
    /// separation`, when a run has a safety filter).
    pub rows: Vec<TableRow>,
}

/// The table of `runs`.
pub fn table(runs: &[RunData]) -> Table {
    let modes: Vec<String> = runs.iter().map(|r| r.mode().name().to_owned()).collect();
    let mut rows = vec![TableRow {
        metric: "mode",
        unit: "",
        shown: modes.clone(),
        exact: modes,
    }];
    for (metric, unit, value) in METRICS {
        let values: Vec<Option<f64>> = runs.iter().map(value).collect();
        rows.push(value_row(metric, unit, &values));
        if metric == BEFORE_SAFETY {
            rows.extend(safety_rows(runs));
        }
    }
    Table {
        runs: runs.iter().map(|r| r.name.clone()).collect(),
        rows,
    }
}

impl Table {
    /// As a Markdown table.
    pub fn markdown(&self) -> String {
        let mut out = format!("| metric | unit | {} |\n|---|---|", self.runs.join(" | "));
        out.push_str(&"---:|".repeat(self.runs.len()));
        for row in &self.rows {
            out.push_str(&format!(
                "\n| {} | {} | {} |",
                row.metric,
                row.unit,
                row.shown.join(" | ")
            ));
        }
        out.push('\n');
        out
    }

    /// As CSV, at full precision.
    pub fn csv(&self) -> String {
        let mut w = csv::Writer::from_writer(Vec::new());
        let header = ["metric", "unit"]
            .into_iter()
            .chain(self.runs.iter().map(String::as_str));
        // Writing to memory cannot fail.
        let _ = w.write_record(header);
        for row in &self.rows {
            let _ = w.write_record(
                [row.metric, row.unit]
                    .into_iter()
                    .chain(row.exact.iter().map(String::as_str)),
            );
        }
        w.into_inner()
            .map(|b| String::from_utf8_lossy(&b).into_owned())
            .unwrap_or_default()
    }
}
