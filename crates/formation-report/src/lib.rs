//! Figures, comparisons and self-contained HTML reports of `formation` runs.
//!
//! A run folder (`scenario.toml`, `summary.json`, `timeseries.csv`) is loaded
//! into [`data::RunData`], downsampled for drawing without hiding peaks.

pub mod compare;
pub mod data;
pub mod figures;
pub mod report;
