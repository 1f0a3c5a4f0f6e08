//! Figures of one run, overlays of several runs, and charts of plain series,
//! as PNG or SVG files or as SVG text.
//!
//! Every figure is first described as data (`model`: a title over panels of
//! curves and markers), built from a [`RunData`](crate::data::RunData) by the
//! catalogue (`catalogue`: the paper's figures of one run, with `bodies` for
//! the robots' limits and `safety` for the safety filter's world and effect;
//! `comparison`: overlays of several runs; `chart`: plain `(x, y)` series
//! given by the caller as [`Chart`]s), then drawn by one generic function on
//! any plotters backend (`render`, with `axes` and `style`), so that the PNG
//! and the SVG of a figure come from the same code. `output` writes them,
//! atomically: into a hidden `.partial` file of the output folder, then
//! renamed.

mod axes;
mod bodies;
mod catalogue;
mod chart;
mod comparison;
mod model;
mod output;
mod render;
mod safety;
mod style;

pub use chart::{Chart, ChartPanel, HeatCell, Series, chart_svgs, draw_charts};
pub use output::{
    FigureError, Format, SvgFigure, comparison_svgs, draw_comparison, draw_run, run_svgs,
};
