//! Figures of one run, and overlays of several runs, as PNG or SVG files or as
//! SVG text.
//!
//! Every figure is first described as data (`model`: a title over panels of
//! curves and markers), built from a [`RunData`](crate::data::RunData) by the
//! catalogue (`catalogue`: the paper's figures of one run, with `bodies` for
//! the robots' limits and `safety` for the safety filter's world and effect;
//! `comparison`:
//! overlays of several runs), then drawn by one generic function on any plotters
//! backend (`render`, with `axes` and `style`), so that the PNG and the SVG of a
//! figure come from the same code. `output` writes them, atomically: into a
//! hidden `.partial` file of the output folder, then renamed.

mod axes;
mod bodies;
mod catalogue;
mod comparison;
mod model;
mod output;
mod render;
mod safety;
mod style;

pub use output::{
    FigureError, Format, SvgFigure, comparison_svgs, draw_comparison, draw_run, run_svgs,
};
