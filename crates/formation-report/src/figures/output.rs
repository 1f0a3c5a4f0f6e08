//! Figures as files or as SVG text: the formats, the errors, and the writing,
//! on a few threads. Files are written atomically: into a hidden `.partial`
//! file of the output folder, then renamed.

use super::catalogue::run_figures;
use super::comparison::comparison_figures;
use super::model::Figure;
use super::render::render;
use super::style::{FONT, FONT_BYTES};
use crate::data::RunData;
use formation::io::output::PendingFile;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// An image format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Portable Network Graphics, a bitmap.
    Png,
    /// Scalable Vector Graphics, text.
    Svg,
}

impl Format {
    /// The file extension, without the dot: `"png"` or `"svg"`.
    pub fn extension(&self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
        }
    }

    /// The format named `s` (`"png"` or `"svg"`, in any case), `None` otherwise.
    pub fn parse(s: &str) -> Option<Format> {
        match s.to_ascii_lowercase().as_str() {
            "png" => Some(Format::Png),
            "svg" => Some(Format::Svg),
            _ => None,
        }
    }
}

/// A figure drawn in memory: its file stem, its title, and its SVG text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SvgFigure {
    /// The file stem, e.g. `trajectories`.
    pub name: String,
    /// The title drawn on the figure.
    pub title: String,
    /// The whole SVG document.
    pub svg: String,
}

/// Why a figure cannot be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Drawing a figure failed.
    #[error("cannot draw figure {name}: {reason}")]
    Draw {
        /// The figure's file stem.
        name: String,
        /// Why.
        reason: String,
    },
    /// Writing a file (or creating the output folder) failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// Every figure that applies to `run`, written into `dir` (created if missing) in
/// each format; returns the files written, in a stable order (figure by figure,
/// each in the order of `formats`).
pub fn draw_run(
    run: &RunData,
    dir: &Path,
    formats: &[Format],
) -> Result<Vec<PathBuf>, FigureError> {
    write_figures(&run_figures(run), dir, formats)
}

/// The same figures as [`draw_run`] draws, as SVG text, for the HTML report.
pub fn run_svgs(run: &RunData) -> Result<Vec<SvgFigure>, FigureError> {
    svg_figures(&run_figures(run))
}

/// Overlays of several runs (labelled by run name): E(t) (only runs with
/// followers), the leader's and every follower's v and ω, and the trajectories,
/// written into `dir` (created if missing) in each format; returns the files
/// written, in a stable order. Figures that apply to none of the runs are skipped.
pub fn draw_comparison(
    runs: &[RunData],
    dir: &Path,
    formats: &[Format],
) -> Result<Vec<PathBuf>, FigureError> {
    write_figures(&comparison_figures(runs), dir, formats)
}

/// The same figures as [`draw_comparison`] draws, as SVG text.
pub fn comparison_svgs(runs: &[RunData]) -> Result<Vec<SvgFigure>, FigureError> {
    svg_figures(&comparison_figures(runs))
}

fn font_ready(name: &str) -> Result<(), FigureError> {
    static READY: OnceLock<bool> = OnceLock::new();
    if *READY.get_or_init(|| register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()) {
        Ok(())
    } else {
        Err(FigureError::Draw {
            name: name.to_owned(),
            reason: "the embedded font does not load".to_owned(),
        })
    }
}

fn draw_error(figure: &Figure, e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw {
        name: figure.name.to_owned(),
        reason: e.to_string(),
    }
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> FigureError + '_ {
    move |source| FigureError::Io {
        path: path.to_owned(),
        source,
    }
}

fn svg_text(figure: &Figure) -> Result<String, FigureError> {
    font_ready(&figure.name)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, figure.size()).into_drawing_area();
        render(figure, &root, false).map_err(|e| draw_error(figure, e))?;
        root.present().map_err(|e| draw_error(figure, e))?;
    }
    Ok(svg)
}

/// Every figure as SVG text, in order.
pub(super) fn svg_figures(figures: &[Figure]) -> Result<Vec<SvgFigure>, FigureError> {
    in_parallel(figures, |figure| {
        Ok(SvgFigure {
            name: figure.name.to_owned(),
            title: figure.title.clone(),
            svg: svg_text(figure)?,
        })
    })
}

/// Draws the PNG into `partial` (its name must end in `.png`: the encoder goes
/// by the extension).
fn draw_png(figure: &Figure, partial: &Path) -> Result<(), FigureError> {
    font_ready(&figure.name)?;
    let root = BitMapBackend::new(partial, figure.size()).into_drawing_area();
    render(figure, &root, true).map_err(|e| draw_error(figure, e))?;
    root.present().map_err(|e| FigureError::Io {
        path: partial.to_owned(),
        source: std::io::Error::other(e.to_string()),
    })
}

/// Writes one figure in one format, through a hidden `.partial` file renamed
/// into place.
fn write_figure(figure: &Figure, dir: &Path, format: Format) -> Result<PathBuf, FigureError> {
    let ext = format.extension();
    let path = dir.join(format!("{}.{ext}", figure.name));
    let partial = dir.join(format!(".{}.partial.{ext}", figure.name));
    // Removes the partial file unless committed.
    let pending = PendingFile::reserve(partial.clone(), path.clone());
    match format {
        Format::Png => draw_png(figure, &partial),
        Format::Svg => svg_text(figure)
            .and_then(|svg| std::fs::write(&partial, svg).map_err(io_error(&partial))),
    }?;
    pending.commit().map_err(io_error(&path))
}

/// Every figure written into `dir` (created if missing) in each format (each
/// format once); the files written, figure by figure, each in the order of
/// `formats`.
pub(super) fn write_figures(
    figures: &[Figure],
    dir: &Path,
    formats: &[Format],
) -> Result<Vec<PathBuf>, FigureError> {
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let mut unique: Vec<Format> = Vec::new();
    for &f in formats {
        if !unique.contains(&f) {
            unique.push(f);
        }
    }
    let jobs: Vec<(&Figure, Format)> = figures
        .iter()
        .flat_map(|figure| unique.iter().map(move |&f| (figure, f)))
        .collect();
    in_parallel(&jobs, |&(figure, format)| write_figure(figure, dir, format))
}

/// `f` of every item, on a few threads; the results in order, or the first error.
fn in_parallel<T: Sync, R: Send>(
    items: &[T],
    f: impl Fn(&T) -> Result<R, FigureError> + Sync,
) -> Result<Vec<R>, FigureError> {
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(items.len())
        .max(1);
    if threads == 1 {
        return items.iter().map(&f).collect();
    }
    let chunk = items.len().div_ceil(threads);
    let f = &f;
    let results: Vec<Result<Vec<R>, FigureError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .map(|part| scope.spawn(move || part.iter().map(f).collect::<Result<Vec<R>, _>>()))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join().unwrap_or_else(|_| {
                    Err(FigureError::Draw {
                        name: String::new(),
                        reason: "a drawing thread panicked".to_owned(),
                    })
                })
            })
            .collect()
    });
    let mut out = Vec::with_capacity(items.len());
    for part in results {
        out.extend(part?);
    }
    Ok(out)
}
