//! Drawing a figure on any plotters backend: the title, then each panel's
//! mesh, bands, discs, curves, markers, notes and legend. The PNG and the SVG of a figure
//! come from this one code.

use super::axes::{legend_corner, linear_tick, log_tick, plot_size, ranges};
use super::model::{Curve, Figure, Panel, Shape};
use super::style::{
    AXIS_SIZE, BAND_OPACITY, CAPTION_SIZE, DISC_OPACITY, FONT, LEGEND_SIZE, MARGIN, MARGIN_RIGHT,
    MIN_TITLE_SIZE, NOTE_SIZE, STRIP, STRIP_OPACITY, Stroke, TICK_SIZE, TITLE_SIZE, X_LABEL_AREA,
    Y_LABEL_AREA,
};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::ops::Range;

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Draws `figure` on `root`; `raster` when `root` is a bitmap (thick lines are
/// then stroked as several 1 px lines: plotters' polygons of thick polylines
/// spike and leave holes at sharp turns).
pub(super) fn render<DB: DrawingBackend>(
    figure: &Figure,
    root: &DrawingArea<DB, Shift>,
    raster: bool,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    // Long titles (comparisons of long names) shrink to fit the width.
    let width = root.dim_in_pixel().0;
    let mut size = TITLE_SIZE;
    while size > MIN_TITLE_SIZE
        && root
            .estimate_text_size(&figure.title, &(FONT, size).into_text_style(root))?
            .0
            + 40
            > width
    {
        size -= 2;
    }
    let body = root.titled(&figure.title, (FONT, size).into_font().color(&BLACK))?;
    let areas = body.split_evenly((figure.panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(&figure.panels) {
        draw_panel(area, panel, raster)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    raster: bool,
) -> DrawResult<DB> {
    let plot = plot_size(area, panel);
    let (x, y) = ranges(panel, plot);
    let corner = legend_corner(panel, &x, &y, plot);
    if panel.log_y {
        let log = (y.start..y.end).log_scale();
        draw_chart(area, panel, x, log, &log_tick, corner, raster)
    } else {
        draw_chart(area, panel, x, y, &linear_tick, corner, raster)
    }
}

/// Finite runs of `points` (a non-finite point breaks the line).
fn segments(points: &[(f64, f64)]) -> impl Iterator<Item = &[(f64, f64)]> {
    points
        .split(|p| !(p.0.is_finite() && p.1.is_finite()))
        .filter(|s| !s.is_empty())
}

/// Draws `curve` in the pixel space of `area` (dashes laid out along the whole
/// line, thick lines stroked without joins on bitmaps).
fn draw_curve<DB, CT>(area: &DrawingArea<DB, CT>, curve: &Curve, raster: bool) -> DrawResult<DB>
where
    DB: DrawingBackend,
    CT: CoordTranslate<From = (f64, f64)>,
{
    let (bx, by) = area.get_base_pixel();
    let screen = area.strip_coord_spec();
    for segment in segments(&curve.points) {
        let mut pixels: Vec<(i32, i32)> = Vec::with_capacity(segment.len());
        for p in segment {
            let (x, y) = area.map_coordinate(p);
            let q = (x - bx, y - by);
            if pixels.last() != Some(&q) {
                pixels.push(q);
            }
        }
        if pixels.len() == 1 {
            pixels.push(pixels[0]);
        }
        match curve.stroke {
            Stroke::Solid => stroke(&screen, &pixels, curve.color, curve.width, raster)?,
            Stroke::Dashed(dash, gap) => {
                for piece in dashes(&pixels, f64::from(dash.max(1)), f64::from(gap)) {
                    stroke(&screen, &piece, curve.color, curve.width, raster)?;
                }
            }
        }
    }
    Ok(())
}

/// The dashes of a pixel polyline: pieces `dash` px long every `dash + gap` px.
fn dashes(pixels: &[(i32, i32)], dash: f64, gap: f64) -> Vec<Vec<(i32, i32)>> {
    let to_i = |(x, y): (f64, f64)| (x.round() as i32, y.round() as i32);
    let mut pieces = Vec::new();
    let mut piece = Vec::new();
    let mut solid = true;
    let mut left = dash;
    let mut points = pixels.iter().map(|&(x, y)| (f64::from(x), f64::from(y)));
    let Some(mut at) = points.next() else {
        return pieces;
    };
    piece.push(to_i(at));
    for end in points {
        loop {
            let (dx, dy) = (end.0 - at.0, end.1 - at.1);
            let d = dx.hypot(dy);
            if d <= left {
                left -= d;
                at = end;
                if solid {
                    piece.push(to_i(at));
                }
                break;
            }
            at = (at.0 + dx * left / d, at.1 + dy * left / d);
            if solid {
                piece.push(to_i(at));
                pieces.push(std::mem::take(&mut piece));
                left = gap;
            } else {
                piece.push(to_i(at));
                left = dash;
            }
            solid = !solid;
        }
    }
    if solid && piece.len() > 1 {
        pieces.push(piece);
    }
    pieces
}

/// Strokes a pixel polyline; on a bitmap, a thick line is several 1 px lines
/// side by side.
fn stroke<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pixels: &[(i32, i32)],
    color: RGBColor,
    width: u32,
    raster: bool,
) -> DrawResult<DB> {
    if pixels.len() < 2 {
        return Ok(());
    }
    if !raster || width <= 1 {
        return area.draw(&PathElement::new(
            pixels.to_vec(),
            color.stroke_width(width),
        ));
    }
    let w = width as i32;
    let lo = -(w - 1) / 2;
    for dx in lo..lo + w {
        for dy in lo..lo + w {
            let shifted: Vec<(i32, i32)> = pixels.iter().map(|&(x, y)| (x + dx, y + dy)).collect();
            area.draw(&PathElement::new(shifted, color.stroke_width(1)))?;
        }
    }
    Ok(())
}

fn marker_style(color: RGBColor, shape: Shape) -> ShapeStyle {
    match shape {
        Shape::Cross => color.stroke_width(2),
        Shape::Circle | Shape::Triangle => color.filled(),
    }
}

fn draw_chart<DB, Y>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    x: Range<f64>,
    y: Y,
    y_format: &dyn Fn(&f64) -> String,
    corner: SeriesLabelPosition,
    raster: bool,
) -> DrawResult<DB>
where
    DB: DrawingBackend,
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(MARGIN)
        .margin_right(MARGIN_RIGHT)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    if let Some(caption) = &panel.caption {
        builder.caption(caption, (FONT, CAPTION_SIZE));
    }
    let mut chart = builder.build_cartesian_2d(x, y)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(panel.x_desc.as_str())
        .y_desc(panel.y_desc.as_str())
        .axis_desc_style((FONT, AXIS_SIZE))
        .label_style((FONT, TICK_SIZE))
        .bold_line_style(BLACK.mix(0.15))
        .light_line_style(BLACK.mix(0.05))
        .x_labels(10)
        .y_labels(8)
        .x_label_formatter(&linear_tick)
        .y_label_formatter(y_format);
    mesh.draw()?;

    // The bands, clipped to the x axis, under everything else; their strips
    // in pixels from the top of the plotting area.
    let (xs, ys) = (chart.x_range(), chart.y_range());
    let (bx, by) = chart.plotting_area().get_base_pixel();
    let screen = chart.plotting_area().strip_coord_spec();
    for band in &panel.bands {
        let from = band.from.max(xs.start);
        let to = band.to.unwrap_or(xs.end).min(xs.end);
        if to > from {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(from, ys.end), (to, ys.start)],
                band.color.mix(BAND_OPACITY).filled(),
            )))?;
            let (x0, top) = chart.backend_coord(&(from, ys.end));
            let (x1, _) = chart.backend_coord(&(to, ys.end));
            let y0 = top - by + STRIP * band.lane as i32;
            screen.draw(&Rectangle::new(
                [(x0 - bx, y0), (x1 - bx, y0 + STRIP - 1)],
                band.color.mix(STRIP_OPACITY).filled(),
            ))?;
        }
    }

    // The cells of a heat map, edged in white.
    for cell in &panel.cells {
        let corners = [(cell.x.0, cell.y.1), (cell.x.1, cell.y.0)];
        if corners.iter().all(|(x, y)| x.is_finite() && y.is_finite()) {
            chart.draw_series([
                Rectangle::new(corners, cell.color.filled()),
                Rectangle::new(corners, WHITE.stroke_width(1)),
            ])?;
        }
    }

    // The discs, filled then edged, their radius in pixels of the x axis
    // (a plane's axes have equal scales).
    for disc in &panel.discs {
        let (cx, cy) = disc.center;
        if !(cx.is_finite() && cy.is_finite() && disc.radius.is_finite()) {
            continue;
        }
        let (px, _) = chart.backend_coord(&(cx, cy));
        let (qx, _) = chart.backend_coord(&(cx + disc.radius, cy));
        let r = (qx - px).abs().max(1);
        chart.draw_series([
            Circle::new(disc.center, r, disc.color.mix(DISC_OPACITY).filled()),
            Circle::new(disc.center, r, disc.color.stroke_width(1)),
        ])?;
    }

    for curve in &panel.curves {
        draw_curve(chart.plotting_area(), curve, raster)?;
        let Some(label) = &curve.label else { continue };
        let sample = curve.color.stroke_width(curve.width.max(2));
        let anno = chart.draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?;
        anno.label(label.as_str());
        match curve.stroke {
            Stroke::Solid => {
                anno.legend(move |(lx, ly)| {
                    PathElement::new(vec![(lx, ly), (lx + 24, ly)], sample)
                });
            }
            Stroke::Dashed(dash, gap) => {
                let (dash, gap) = ((dash as i32).min(8), (gap as i32).min(4));
                anno.legend(move |(lx, ly)| {
                    DashedPathElement::new(vec![(lx, ly), (lx + 24, ly)], dash, gap, sample)
                });
            }
        }
    }

    for (label, color) in &panel.band_legend {
        let swatch = color.mix(BAND_OPACITY * 2.0).filled();
        let anno = chart.draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())?;
        anno.label(label.as_str())
            .legend(move |(lx, ly)| Rectangle::new([(lx, ly - 7), (lx + 24, ly + 7)], swatch));
    }

    for (label, color) in &panel.disc_legend {
        let swatch = color.mix(DISC_OPACITY).filled();
        let edge = color.stroke_width(1);
        let anno = chart.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?;
        anno.label(label.as_str()).legend(move |(lx, ly)| {
            EmptyElement::at((lx + 12, ly))
                + Circle::new((0, 0), 7, swatch)
                + Circle::new((0, 0), 7, edge)
        });
    }

    for m in &panel.markers {
        if !(m.at.0.is_finite() && m.at.1.is_finite()) {
            continue;
        }
        let style = marker_style(m.color, m.shape);
        let size = m.size as i32;
        match m.shape {
            Shape::Circle => chart.draw_series(std::iter::once(Circle::new(m.at, size, style)))?,
            Shape::Triangle => {
                chart.draw_series(std::iter::once(TriangleMarker::new(m.at, size, style)))?
            }
            Shape::Cross => chart.draw_series(std::iter::once(Cross::new(m.at, size, style)))?,
        };
    }
    for (label, shape) in &panel.marker_legend {
        let style = marker_style(BLACK, *shape);
        let anno = chart.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?;
        anno.label(label.as_str());
        match shape {
            Shape::Circle => anno.legend(move |(lx, ly)| Circle::new((lx + 12, ly), 6, style)),
            Shape::Triangle => {
                anno.legend(move |(lx, ly)| TriangleMarker::new((lx + 12, ly), 8, style))
            }
            Shape::Cross => anno.legend(move |(lx, ly)| Cross::new((lx + 12, ly), 6, style)),
        };
    }
    let note_style = (FONT, NOTE_SIZE).into_font().color(&BLACK);
    for note in &panel.notes {
        if !(note.at.0.is_finite() && note.at.1.is_finite()) {
            continue;
        }
        chart.draw_series(std::iter::once(
            EmptyElement::at(note.at) + Text::new(note.text.clone(), (10, 6), note_style.clone()),
        ))?;
    }

    let has_legend = panel.curves.iter().any(|c| c.label.is_some())
        || !panel.band_legend.is_empty()
        || !panel.disc_legend.is_empty()
        || !panel.marker_legend.is_empty();
    if has_legend {
        chart
            .configure_series_labels()
            .position(corner)
            .margin(10)
            .legend_area_size(34)
            .label_font((FONT, LEGEND_SIZE))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()?;
    }
    Ok(())
}
