//! Figures as data: a figure is a title over panels stacked vertically; a
//! panel holds curves (polylines in data coordinates), markers, notes, shaded
//! bands and filled discs, with its axis labels and scales. The catalogue builds them, the renderer draws them.

use super::style::{Stroke, WIDTH};
use crate::data::{Line, Path2, finite_bounds};
use plotters::style::RGBColor;

/// A polyline in data coordinates.
#[derive(Debug, Clone)]
pub(super) struct Curve {
    /// Its legend entry, if any.
    pub(super) label: Option<String>,
    pub(super) color: RGBColor,
    /// px
    pub(super) width: u32,
    pub(super) stroke: Stroke,
    /// Non-finite points break the line.
    pub(super) points: Vec<(f64, f64)>,
}

impl Curve {
    pub(super) fn new(
        label: Option<String>,
        color: RGBColor,
        width: u32,
        stroke: Stroke,
        points: Vec<(f64, f64)>,
    ) -> Self {
        Self {
            label,
            color,
            width,
            stroke,
            points,
        }
    }

    /// A time series, solid, 2 px.
    pub(super) fn line(label: impl Into<String>, color: RGBColor, line: &Line) -> Self {
        Self::new(
            Some(label.into()),
            color,
            2,
            Stroke::Solid,
            line_points(line),
        )
    }

    pub(super) fn stroked(mut self, width: u32, stroke: Stroke) -> Self {
        self.width = width;
        self.stroke = stroke;
        self
    }
}

fn line_points(line: &Line) -> Vec<(f64, f64)> {
    line.t.iter().copied().zip(line.v.iter().copied()).collect()
}

pub(super) fn path_points(path: &Path2) -> Vec<(f64, f64)> {
    path.x.iter().copied().zip(path.y.iter().copied()).collect()
}

/// A marker's shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Shape {
    Circle,
    Triangle,
    Cross,
}

/// A marker in data coordinates.
#[derive(Debug, Clone)]
pub(super) struct Marker {
    pub(super) at: (f64, f64),
    pub(super) shape: Shape,
    pub(super) color: RGBColor,
    /// px
    pub(super) size: u32,
}

/// A short text drawn just right of and below a point.
#[derive(Debug, Clone)]
pub(super) struct Note {
    pub(super) text: String,
    pub(super) at: (f64, f64),
}

/// A shaded time interval: a light band of the chart's whole height, and a
/// strip of its colour along the top in its lane (one lane per robot, so that
/// overlapping bands stay told apart).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Band {
    /// s
    pub(super) from: f64,
    /// s; `None`: to the end of the x axis.
    pub(super) to: Option<f64>,
    pub(super) color: RGBColor,
    /// Its strip's lane, from the top.
    pub(super) lane: usize,
}

/// A disc in data coordinates (an obstacle on a plane), filled, with its edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Disc {
    pub(super) center: (f64, f64),
    /// In data units (a plane's axes have equal scales).
    pub(super) radius: f64,
    pub(super) color: RGBColor,
}

/// A filled rectangle in data coordinates (a heat map's cell).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Cell {
    /// Its x extent, data units.
    pub(super) x: (f64, f64),
    /// Its y extent, data units.
    pub(super) y: (f64, f64),
    pub(super) color: RGBColor,
}

/// One chart.
#[derive(Debug, Clone, Default)]
pub(super) struct Panel {
    /// Drawn above the chart.
    pub(super) caption: Option<String>,
    pub(super) x_desc: String,
    pub(super) y_desc: String,
    pub(super) curves: Vec<Curve>,
    pub(super) markers: Vec<Marker>,
    /// Legend entries for marker shapes (drawn black).
    pub(super) marker_legend: Vec<(String, Shape)>,
    pub(super) notes: Vec<Note>,
    /// Shaded intervals, under the curves.
    pub(super) bands: Vec<Band>,
    /// Legend entries for the bands: a label and the colour of its swatch.
    pub(super) band_legend: Vec<(String, RGBColor)>,
    /// Filled discs, under the curves.
    pub(super) discs: Vec<Disc>,
    /// Filled rectangles under the curves (a heat map).
    pub(super) cells: Vec<Cell>,
    /// Legend entries for the discs: a label and the colour of its swatch.
    pub(super) disc_legend: Vec<(String, RGBColor)>,
    /// Logarithmic y axis (every finite y must be positive).
    pub(super) log_y: bool,
    /// Same scale on both axes (a plane).
    pub(super) equal_aspect: bool,
}

impl Panel {
    /// A panel of time series.
    pub(super) fn time(caption: Option<&str>, y_desc: &str, curves: Vec<Curve>) -> Self {
        Self {
            caption: caption.map(str::to_owned),
            x_desc: "t (s)".to_owned(),
            y_desc: y_desc.to_owned(),
            curves,
            ..Self::default()
        }
    }
}

/// A whole figure: panels stacked vertically under a title.
#[derive(Debug, Clone)]
pub(super) struct Figure {
    pub(super) name: String,
    pub(super) title: String,
    pub(super) panels: Vec<Panel>,
}

impl Figure {
    pub(super) fn new(name: impl Into<String>, title: String, panels: Vec<Panel>) -> Self {
        Self {
            name: name.into(),
            title,
            panels,
        }
    }

    /// Width and height, px.
    pub(super) fn size(&self) -> (u32, u32) {
        let height = match self.panels.len() {
            0 | 1 => 800,
            2 => 1000,
            n => 400 * n as u32,
        };
        (WIDTH, height)
    }
}

/// Start (circle) and end (triangle) markers of a path.
pub(super) fn ends(path: &Path2, color: RGBColor) -> Vec<Marker> {
    let points = path_points(path);
    let mut markers = Vec::new();
    if let Some(&at) = points.first() {
        markers.push(Marker {
            at,
            shape: Shape::Circle,
            color,
            size: 7,
        });
    }
    if let Some(&at) = points.last() {
        markers.push(Marker {
            at,
            shape: Shape::Triangle,
            color,
            size: 10,
        });
    }
    markers
}

/// The legend of the markers of [`ends`].
pub(super) fn start_end_legend() -> Vec<(String, Shape)> {
    vec![
        ("start".to_owned(), Shape::Circle),
        ("end".to_owned(), Shape::Triangle),
    ]
}

/// A plane panel, x (m) vs y (m).
pub(super) fn plane(
    curves: Vec<Curve>,
    markers: Vec<Marker>,
    marker_legend: Vec<(String, Shape)>,
    notes: Vec<Note>,
) -> Panel {
    Panel {
        x_desc: "x (m)".to_owned(),
        y_desc: "y (m)".to_owned(),
        curves,
        markers,
        marker_legend,
        notes,
        equal_aspect: true,
        ..Panel::default()
    }
}

/// Switches `panel` to a logarithmic y axis when its positive values span more
/// than two decades, clipping the other finite values to the smallest positive
/// one.
pub(super) fn log_if_wide(panel: &mut Panel) {
    let positive = finite_bounds(
        panel
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .filter(|&y| y > 0.0),
    );
    let Some((lo, hi)) = positive else { return };
    if hi / lo <= 100.0 {
        return;
    }
    for curve in &mut panel.curves {
        for p in &mut curve.points {
            if p.1.is_finite() && p.1 <= 0.0 {
                p.1 = lo;
            }
        }
    }
    panel.log_y = true;
}
