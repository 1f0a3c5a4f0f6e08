//! What a run folder holds, read back for the tests: the names of the figures
//! of a plain run, and the time series by column.

use std::collections::BTreeMap;
use std::path::Path;

/// The figures of a distributed run without bodies or a safety filter.
pub const PAPER: [&str; 10] = [
    "trajectories",
    "leader_tracking_errors",
    "leader_velocities",
    "estimates",
    "estimation_errors",
    "formation_errors",
    "speed_estimates",
    "speed_estimation_errors",
    "follower_velocities",
    "formation_error_total",
];

/// Every column of `timeseries.csv`, by name, read on its own.
pub fn columns(folder: &Path) -> BTreeMap<String, Vec<f64>> {
    let mut reader = csv::Reader::from_path(folder.join("timeseries.csv")).unwrap();
    let names: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    let mut out: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for record in reader.records() {
        for (name, field) in names.iter().zip(record.unwrap().iter()) {
            out.entry(name.clone())
                .or_default()
                .push(field.parse().unwrap());
        }
    }
    out
}
