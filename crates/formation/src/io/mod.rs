//! Output files (docs/method.md §12): the time series and the summary,
//! written whole or not at all.

pub mod output;
