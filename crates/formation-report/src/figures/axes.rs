//! The axes of a panel: their ranges (from the data, equal scales on a plane,
//! logarithmic when asked), their tick labels, and the corner of the legend.

use super::model::Panel;
use super::style::{CAPTION_SIZE, FONT, MARGIN, MARGIN_RIGHT, X_LABEL_AREA, Y_LABEL_AREA, trimmed};
use crate::data::finite_bounds;
use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::ops::Range;

/// `range` widened by `margin` of its width on each side, never of zero width.
fn widen(range: Option<(f64, f64)>, margin: f64) -> (f64, f64) {
    let Some((lo, hi)) = range else {
        return (0.0, 1.0);
    };
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    let widened = if span > 1e-9 * scale && span > f64::MIN_POSITIVE {
        (lo - margin * span, hi + margin * span)
    } else {
        let pad = if scale > 0.0 { 0.1 * scale } else { 1.0 };
        (lo - pad, hi + pad)
    };
    if widened.0.is_finite() && widened.1.is_finite() && widened.0 < widened.1 {
        widened
    } else {
        (-1.0, 1.0)
    }
}

/// `(lo, hi)` of positive values widened by a few percent in log space.
fn widen_log(range: Option<(f64, f64)>) -> (f64, f64) {
    match range {
        Some((lo, hi)) if lo > 0.0 && hi > lo => {
            let factor = (hi / lo).powf(0.04);
            (lo / factor, hi * factor)
        }
        Some((lo, _)) if lo > 0.0 => (lo / 2.0, lo * 2.0),
        _ => (1e-3, 1.0),
    }
}

/// Tick labels of a logarithmic axis.
pub(super) fn log_tick(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 || !(1e-3..1e4).contains(&a) {
        format!("{v:.0e}")
    } else {
        trimmed(*v, 3)
    }
}

/// Tick labels of a linear axis: plotters' own, without a useless `.0`.
pub(super) fn linear_tick(v: &f64) -> String {
    let s = <RangedCoordf64 as ValueFormatter<f64>>::format(v);
    let s = s.strip_suffix(".0").unwrap_or(&s);
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

/// Pixel size of the plotting area of `panel` drawn on `area`.
pub(super) fn plot_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
) -> (f64, f64) {
    let (w, h) = area.dim_in_pixel();
    let caption = panel
        .caption
        .as_ref()
        .and_then(|c| {
            area.estimate_text_size(c, &TextStyle::from((FONT, CAPTION_SIZE).into_font()))
                .ok()
        })
        .map_or(0, |(_, th)| th + 2 * (th / 2).min(5));
    let pw = w
        .saturating_sub(MARGIN + MARGIN_RIGHT + Y_LABEL_AREA)
        .max(1);
    let ph = h.saturating_sub(2 * MARGIN + X_LABEL_AREA + caption).max(1);
    (f64::from(pw), f64::from(ph))
}

/// The x and y ranges of `panel`: from the data with a small margin (none on a
/// time axis), equal scales on a plane; discs whole.
pub(super) fn ranges(panel: &Panel, plot: (f64, f64)) -> (Range<f64>, Range<f64>) {
    let xs = || {
        panel
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.0))
            .chain(panel.markers.iter().map(|m| m.at.0))
            .chain(
                panel
                    .discs
                    .iter()
                    .flat_map(|d| [d.center.0 - d.radius, d.center.0 + d.radius]),
            )
            .chain(panel.cells.iter().flat_map(|c| [c.x.0, c.x.1]))
    };
    let ys = || {
        panel
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .chain(panel.markers.iter().map(|m| m.at.1))
            .chain(
                panel
                    .discs
                    .iter()
                    .flat_map(|d| [d.center.1 - d.radius, d.center.1 + d.radius]),
            )
            .chain(panel.cells.iter().flat_map(|c| [c.y.0, c.y.1]))
    };
    if panel.equal_aspect {
        let (x0, x1) = widen(finite_bounds(xs()), 0.05);
        let (y0, y1) = widen(finite_bounds(ys()), 0.05);
        let scale = ((x1 - x0) / plot.0).max((y1 - y0) / plot.1);
        let (xc, yc) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let (hw, hh) = (scale * plot.0 / 2.0, scale * plot.1 / 2.0);
        return (xc - hw..xc + hw, yc - hh..yc + hh);
    }
    let (x0, x1) = widen(finite_bounds(xs()), 0.0);
    let (y0, y1) = if panel.log_y {
        widen_log(finite_bounds(ys().filter(|&y| y > 0.0)))
    } else {
        widen(finite_bounds(ys()), 0.05)
    };
    (x0..x1, y0..y1)
}

/// The corner of the plotting area where the legend hides the fewest points.
pub(super) fn legend_corner(
    panel: &Panel,
    x: &Range<f64>,
    y: &Range<f64>,
    plot: (f64, f64),
) -> SeriesLabelPosition {
    let labels: Vec<&str> = panel
        .curves
        .iter()
        .filter_map(|c| c.label.as_deref())
        .chain(panel.band_legend.iter().map(|(l, _)| l.as_str()))
        .chain(panel.disc_legend.iter().map(|(l, _)| l.as_str()))
        .chain(panel.marker_legend.iter().map(|(l, _)| l.as_str()))
        .collect();
    let longest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
    let fw = ((longest * 9.0 + 90.0) / plot.0).min(1.0);
    let fh = ((labels.len() as f64 * 21.0 + 40.0) / plot.1).min(1.0);
    let ny = |v: f64| {
        if panel.log_y {
            (v.ln() - y.start.ln()) / (y.end.ln() - y.start.ln())
        } else {
            (v - y.start) / (y.end - y.start)
        }
    };
    // Markers, notes and discs count as a few points each.
    let points: Vec<(f64, f64)> = panel
        .curves
        .iter()
        .flat_map(|c| c.points.iter().copied())
        .chain(panel.markers.iter().flat_map(|m| [m.at; 4]))
        .chain(panel.discs.iter().flat_map(|d| [d.center; 8]))
        .chain(panel.notes.iter().flat_map(|n| [n.at; 8]))
        .map(|(px, py)| ((px - x.start) / (x.end - x.start), ny(py)))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    let corners = [
        (
            SeriesLabelPosition::UpperRight,
            1.0 - fw,
            1.0,
            1.0 - fh,
            1.0,
        ),
        (SeriesLabelPosition::UpperLeft, 0.0, fw, 1.0 - fh, 1.0),
        (SeriesLabelPosition::LowerRight, 1.0 - fw, 1.0, 0.0, fh),
        (SeriesLabelPosition::LowerLeft, 0.0, fw, 0.0, fh),
    ];
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (position, xa, xb, ya, yb) in corners {
        let hidden = points
            .iter()
            .filter(|&&(a, b)| a >= xa && a <= xb && b >= ya && b <= yb)
            .count();
        if hidden < best.0 {
            best = (hidden, position);
        }
    }
    best.1
}
