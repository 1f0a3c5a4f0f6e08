//! The metrics of several runs side by side, as Markdown and CSV.

use crate::data::RunData;
use formation::metrics::{EstimationSummary, FollowerSummary, FormationSummary};

/// One row of the table: a metric, its unit, and how to read it from a run.
type Metric = (&'static str, &'static str, fn(&RunData) -> Option<f64>);

fn worst(r: &RunData, f: fn(&FollowerSummary) -> f64) -> Option<f64> {
    r.summary
        .per_follower
        .as_ref()?
        .iter()
        .map(f)
        .reduce(f64::max)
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
    ("follower peak linear acceleration (worst)", "m/s²", |r| worst(r, |f| f.peak_linear_accel)),
    ("follower peak angular acceleration (worst)", "rad/s²", |r| worst(r, |f| f.peak_angular_accel)),
    ("follower max |v| (worst)", "m/s", |r| worst(r, |f| f.max_abs_v)),
    ("follower max |ω| (worst)", "rad/s", |r| worst(r, |f| f.max_abs_omega)),
    ("min separation", "m", |r| r.summary.min_separation),
    ("wall time", "s", |r| Some(r.summary.wall_time_s)),
];

fn mode(r: &RunData) -> &'static str {
    match (r.followers, r.global) {
        (0, _) => "leader only",
        (_, true) => "global",
        (_, false) => "distributed",
    }
}

/// A value for the Markdown table: 4 significant digits, `–` when absent.
fn shown(x: Option<f64>) -> String {
    match x {
        None => "–".to_owned(),
        Some(x) if x == x.trunc() && x.abs() < 1e9 => format!("{x}"),
        Some(x) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) => format!("{x:.3e}"),
        Some(x) => {
            let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
            format!("{x:.digits$}")
        }
    }
}

/// The metrics table in Markdown: one row per metric, one column per run.
pub fn markdown(runs: &[RunData]) -> String {
    let mut out = String::from("| metric | unit |");
    for r in runs {
        out.push_str(&format!(" {} |", r.name));
    }
    out.push_str("\n|---|---|");
    out.push_str(&"---:|".repeat(runs.len()));
    out.push_str("\n| mode | |");
    for r in runs {
        out.push_str(&format!(" {} |", mode(r)));
    }
    for (name, unit, value) in &METRICS {
        out.push_str(&format!("\n| {name} | {unit} |"));
        for r in runs {
            out.push_str(&format!(" {} |", shown(value(r))));
        }
    }
    out.push('\n');
    out
}

/// The metrics table as CSV (full precision; empty cells when absent).
pub fn csv(runs: &[RunData]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["metric".to_owned(), "unit".to_owned()];
    header.extend(runs.iter().map(|r| r.name.clone()));
    let mut rows = vec![header];
    let mut modes = vec!["mode".to_owned(), String::new()];
    modes.extend(runs.iter().map(|r| mode(r).to_owned()));
    rows.push(modes);
    for (name, unit, value) in &METRICS {
        let mut row = vec![name.to_string(), unit.to_string()];
        row.extend(
            runs.iter()
                .map(|r| value(r).map_or(String::new(), |x| format!("{x:?}"))),
        );
        rows.push(row);
    }
    for row in rows {
        // Writing to memory cannot fail.
        let _ = w.write_record(&row);
    }
    w.into_inner()
        .map(|b| String::from_utf8_lossy(&b).into_owned())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::shown;

    #[test]
    fn values_keep_four_significant_digits() {
        assert_eq!(shown(None), "–");
        assert_eq!(shown(Some(3.0)), "3");
        assert_eq!(shown(Some(0.145790)), "0.1458");
        assert_eq!(shown(Some(52.68342)), "52.68");
        assert_eq!(shown(Some(8.03e-13)), "8.030e-13");
        assert_eq!(shown(Some(7.0600000000000005)), "7.060");
    }
}
