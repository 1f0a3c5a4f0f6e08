//! `formation sweep`: a grid of runs in parallel, a shard of it, or shards
//! merged (docs/sweeps.md); the results table, its figures and report.html.

use crate::failure::{Failure, invalid};
use anyhow::Context;
use formation::sweep::{
    self, Definition, RunResult, Sweep, is_complete, merge, missing, parse_shard, pending, ranges,
    write_results,
};
use formation_report::figures::{Format, chart_svgs, draw_charts};
use formation_report::sweep::{SweepTable, charts, document};
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How often a running sweep rewrites its results, so that a killed job
/// resumes from there.
const CHECKPOINT: Duration = Duration::from_secs(10);

/// What to draw.
pub struct Drawing {
    /// Draw the figures and report.html.
    pub figures: bool,
    /// In these formats.
    pub formats: Vec<Format>,
}

/// Runs the sweep file `path` (its shard `shard`, `I/N`) on `jobs` threads into
/// `out` (default `out/<stem>/`), skipping the runs `out` already holds;
/// returns the report for stdout.
pub fn sweep(
    path: &Path,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    shard: Option<&str>,
    drawing: &Drawing,
    quiet: bool,
) -> Result<String, Failure> {
    let sweep = Sweep::load(path).map_err(invalid)?;
    let name = stem(path);
    let dir = out.unwrap_or_else(|| Path::new("out").join(&name));
    let all = sweep.runs();
    let runs = match shard {
        Some(s) => {
            let (i, n) = parse_shard(s)
                .map_err(|e| invalid(anyhow::Error::new(e).context("invalid --shard")))?;
            sweep::shard(&all, i, n)
                .map_err(|e| invalid(anyhow::Error::new(e).context("invalid --shard")))?
        }
        None => all,
    };
    let cannot = |what: &str| format!("cannot {what} {}", dir.display());
    let (done, todo) = pending(&sweep, &dir, &runs)
        .with_context(|| cannot("resume the sweep in"))
        .map_err(Failure::Invalid)?;
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let bar = progress_bar(&name, runs.len(), done.len(), quiet);
    let failed = AtomicUsize::new(done.iter().filter(|r| r.outcome.is_err()).count());
    let table = Mutex::new((done.clone(), Instant::now()));
    let started = Instant::now();
    let fresh = sweep::run_all(&sweep, &todo, jobs, |r| {
        if r.outcome.is_err() {
            failed.fetch_add(1, Ordering::Relaxed);
        }
        bar.set_prefix(format!("{} failed", failed.load(Ordering::Relaxed)));
        bar.inc(1);
        if let Ok(mut t) = table.lock() {
            t.0.push(r.clone());
            if t.1.elapsed() >= CHECKPOINT {
                t.0.sort_by_key(|r| r.index);
                // A checkpoint that cannot be written is reported at the end,
                // when the table is written whole.
                let _ = write_results(&dir, &sweep, &t.0);
                t.1 = Instant::now();
            }
        }
    });
    let elapsed = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let mut rows = done;
    rows.extend(fresh);
    rows.sort_by_key(|r| r.index);
    let files = write_results(&dir, &sweep, &rows)
        .with_context(|| cannot("write the results into"))
        .map_err(Failure::Run)?;
    let complete = shard.is_none();
    let drawn = if complete && drawing.figures {
        illustrate(&name, sweep.definition(), &rows, &dir, &drawing.formats)?
    } else {
        Vec::new()
    };
    let mut report = format!(
        "sweep {name}: {} runs{}, {} failed; {} ran in {elapsed:.2} s",
        runs.len(),
        shard.map_or(String::new(), |s| format!(
            " (shard {s} of {})",
            sweep.run_count()
        )),
        failed.load(Ordering::Relaxed),
        todo.len(),
    );
    if !todo.is_empty() && elapsed > 0.0 {
        let plural = if jobs == 1 { "" } else { "s" };
        let rate = todo.len() as f64 / elapsed;
        let _ = write!(report, " ({rate:.3} runs/s, {jobs} job{plural})");
    }
    if todo.len() < runs.len() {
        let _ = write!(report, ", {} done before", runs.len() - todo.len());
    }
    report.push('\n');
    list_files(&mut report, files.iter().chain(&drawn));
    Ok(if quiet { String::new() } else { report })
}

/// Joins the shards in `dirs` into `out`; refuses an incomplete sweep unless
/// `partial`. Returns the report for stdout.
pub fn merge_shards(
    dirs: &[PathBuf],
    out: &Path,
    partial: bool,
    drawing: &Drawing,
    quiet: bool,
) -> Result<String, Failure> {
    let (definition, rows) = merge(dirs)
        .context("cannot merge the shards")
        .map_err(Failure::Invalid)?;
    let complete = is_complete(&definition, &rows);
    if !complete && !partial {
        return Err(Failure::Run(anyhow::anyhow!(
            "the shards hold {} of the sweep's {} runs; missing: {} (--partial merges them all the same)",
            rows.len(),
            definition.run_count,
            ranges(&missing(&definition, &rows))
        )));
    }
    let files = write_results(out, &definition, &rows)
        .with_context(|| format!("cannot write the results into {}", out.display()))
        .map_err(Failure::Run)?;
    let name = out
        .file_name()
        .map_or("sweep".to_owned(), |n| n.to_string_lossy().into_owned());
    let drawn = if complete && drawing.figures {
        illustrate(&name, &definition, &rows, out, &drawing.formats)?
    } else {
        Vec::new()
    };
    let mut report = format!(
        "merged {} folders: {} of {} runs\n",
        dirs.len(),
        rows.len(),
        definition.run_count
    );
    list_files(&mut report, files.iter().chain(&drawn));
    Ok(if quiet { String::new() } else { report })
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map_or("sweep".to_owned(), |s| s.to_string_lossy().into_owned())
}

fn progress_bar(name: &str, total: usize, done: usize, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    // Draws on stderr, and only when it is a terminal.
    let bar = ProgressBar::new(total as u64);
    if let Ok(style) = ProgressStyle::with_template(
        "{msg} [{bar:40}] {pos}/{len} runs, {prefix} {elapsed_precise} (eta {eta})",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(name.to_owned());
    bar.set_prefix("0 failed");
    bar.set_position(done as u64);
    bar
}

/// The files written, the figures counted rather than listed.
fn list_files<'a>(report: &mut String, files: impl Iterator<Item = &'a PathBuf>) {
    let (figures, others): (Vec<&PathBuf>, Vec<&PathBuf>) = files.partition(|f| {
        f.parent()
            .and_then(Path::file_name)
            .is_some_and(|d| d == FIGURES)
    });
    for (i, f) in others.iter().enumerate() {
        let _ = writeln!(
            report,
            "{} {}",
            if i == 0 { "  wrote" } else { "       " },
            f.display()
        );
    }
    if let Some(dir) = figures.first().and_then(|f| f.parent()) {
        let _ = writeln!(
            report,
            "        {} figures in {}",
            figures.len(),
            dir.display()
        );
    }
}

/// The figures' folder in a results folder.
const FIGURES: &str = "figures";

/// Draws the figures into `dir/figures/` and writes `dir/report.html`;
/// returns the files.
fn illustrate(
    name: &str,
    definition: &Definition,
    rows: &[RunResult],
    dir: &Path,
    formats: &[Format],
) -> Result<Vec<PathBuf>, Failure> {
    let t = SweepTable::of(name, definition, rows);
    let charts = charts(&t);
    let fail = |e: anyhow::Error| Failure::Run(e.context("cannot draw the sweep's figures"));
    let mut files =
        draw_charts(&charts, &dir.join(FIGURES), formats).map_err(|e| fail(e.into()))?;
    let svgs = chart_svgs(&charts).map_err(|e| fail(e.into()))?;
    let html = document(&t, &charts)
        .html(&svgs)
        .map_err(|e| fail(e.into()))?;
    let page = formation::io::output::write_file(dir, "report.html", html.as_bytes())
        .with_context(|| format!("cannot write {}", dir.join("report.html").display()))
        .map_err(Failure::Run)?;
    files.push(page);
    Ok(files)
}
