//! `formation reproduce`: every claim of the paper, measured, into a report.

use crate::failure::Failure;
use anyhow::Context;
use formation_report::figures::Format;
use formation_report::reproduction;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Runs the experiments and writes the report into `out` (default
/// `out/reproduce/`); returns the verdicts for stdout.
pub fn reproduce(out: Option<PathBuf>, formats: &[Format], quiet: bool) -> Result<String, Failure> {
    let dir = out.unwrap_or_else(|| Path::new("out").join("reproduce"));
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    if !quiet {
        eprintln!("running the reproduction's experiments on {workers} threads");
    }
    let report = reproduction::reproduce(workers)
        .context("the reproduction could not run")
        .map_err(Failure::Run)?;
    let files = report
        .write(&dir, formats)
        .with_context(|| format!("cannot write the report into {}", dir.display()))
        .map_err(Failure::Run)?;
    let mut text = String::new();
    let width = report
        .claims
        .iter()
        .map(|c| c.title.len())
        .max()
        .unwrap_or(0);
    for c in &report.claims {
        let _ = writeln!(text, "{:width$}  {}", c.title, c.verdict.words());
    }
    let _ = writeln!(
        text,
        "wrote {} (open report.html in a browser), {} files in {}",
        dir.join("reproduction.md").display(),
        files.len(),
        dir.display()
    );
    Ok(text)
}
