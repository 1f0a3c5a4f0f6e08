//! The metrics of several runs side by side, as Markdown and CSV.

use crate::data::RunData;
use crate::numbers::format_value;
use formation::metrics::summary::FollowerDistribution;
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
    /// The rows, the mode first.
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
    rows.extend(METRICS.iter().map(|(metric, unit, value)| {
        let values: Vec<Option<f64>> = runs.iter().map(value).collect();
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
    }));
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
