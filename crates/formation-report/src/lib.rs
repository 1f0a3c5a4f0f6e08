//! Figures, comparisons and self-contained HTML reports of `formation` runs.
//!
//! A run folder (`scenario.toml`, `summary.json`, `timeseries.csv`) is loaded
//! into [`data::RunData`], downsampled for drawing without hiding peaks.
//!
//! The modules depend one way: [`data`] on the core crate only; [`figures`] on
//! [`data`] and [`palette`]; [`compare`] on [`data`] and [`numbers`]; [`report`]
//! on all of them.

pub mod compare;
pub mod data;
pub mod figures;
pub mod numbers;
pub mod palette;
pub mod report;
