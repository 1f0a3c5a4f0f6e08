//! Figures, comparisons and self-contained HTML reports of `formation` runs.
//!
//! A run folder (`scenario.toml`, `summary.json`, `timeseries.csv`) is loaded
//! into [`data::RunData`], downsampled for drawing without hiding peaks.
//!
//! A [`document::Document`] (headings, paragraphs, tables, figures) is written
//! as Markdown or as a self-contained HTML page, for reports that are not about
//! one run.
//!
//! The modules depend one way: [`data`] on the core crate only; [`figures`] on
//! [`data`] and [`palette`]; [`compare`] on [`data`] and [`numbers`]; [`report`]
//! on all of them; [`document`] on [`figures`] and [`report`].

pub mod compare;
pub mod data;
pub mod document;
pub mod figures;
pub mod numbers;
pub mod palette;
pub mod report;
pub mod reproduction;
pub mod sweep;
