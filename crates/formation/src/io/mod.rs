//! Output files (docs/scenario-format.md §6): the time series and the summary,
//! written whole or not at all.

pub mod output;
