//! `formation compare`: several runs side by side.

use crate::failure::{Failure, invalid};
use crate::input::load;
use crate::run;
use anyhow::Context;
use formation::io::output::write_file;
use formation_report::data::RunData;
use formation_report::figures::{self, Format};
use formation_report::{compare, report};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A run folder as is, or else a scenario file or preset, run first into
/// `dir/runs/<name>/`.
fn obtain(arg: &str, dir: &Path, quiet: bool) -> Result<RunData, Failure> {
    let path = Path::new(arg);
    if path.join("summary.json").is_file() {
        return RunData::load(path)
            .with_context(|| format!("cannot read the run in {arg}"))
            .map_err(Failure::Invalid);
    }
    let (scenario, text) = load(arg)?;
    let folder = dir.join("runs").join(&scenario.name);
    let options = run::Options {
        figures: false,
        formats: Vec::new(),
        quiet,
        continuous: false,
        robots: None,
        mcap: false,
    };
    run::run(&scenario, &text, Some(folder.clone()), &options)?;
    RunData::load(&folder)
        .with_context(|| format!("cannot read back the run in {}", folder.display()))
        .map_err(Failure::Run)
}

/// Compares `args` into `out` (default `out/compare/`); returns the report for
/// stdout.
pub fn compare(
    args: &[String],
    out: Option<PathBuf>,
    formats: &[Format],
    quiet: bool,
) -> Result<String, Failure> {
    let dir = out.unwrap_or_else(|| Path::new("out").join("compare"));
    let mut runs: Vec<RunData> = Vec::new();
    for arg in args {
        let run = obtain(arg, &dir, quiet)?;
        if runs.iter().any(|r| r.name == run.name) {
            return Err(invalid(anyhow::anyhow!(
                "two runs are named {:?}; give the scenarios different names to compare them",
                run.name
            )));
        }
        runs.push(run);
    }
    let cannot_write = || format!("cannot write to {}", dir.display());
    std::fs::create_dir_all(&dir)
        .with_context(cannot_write)
        .map_err(Failure::Run)?;
    let figure_files = figures::draw_comparison(&runs, &dir, formats)
        .context("cannot draw the figures")
        .map_err(Failure::Run)?;
    let svgs = figures::comparison_svgs(&runs)
        .context("cannot draw the figures")
        .map_err(Failure::Run)?;
    let table = compare::table(&runs);
    let markdown = table.markdown();
    let inline: Vec<(&str, &str)> = svgs
        .iter()
        .map(|f| (f.title.as_str(), f.svg.as_str()))
        .collect();
    let html = report::comparison_report(&runs, &table, &inline);
    let written = [
        ("metrics.md", markdown.as_bytes()),
        ("metrics.csv", table.csv().as_bytes()),
        ("report.html", html.as_bytes()),
    ]
    .map(|(name, bytes)| write_file(&dir, name, bytes));
    let mut report = markdown.clone();
    for (i, file) in written.into_iter().enumerate() {
        let file = file.with_context(cannot_write).map_err(Failure::Run)?;
        let _ = writeln!(
            report,
            "{} {}",
            if i == 0 { "wrote" } else { "     " },
            file.display()
        );
    }
    let _ = writeln!(
        report,
        "      {} figures in {}",
        figure_files.len(),
        dir.display()
    );
    Ok(report)
}
