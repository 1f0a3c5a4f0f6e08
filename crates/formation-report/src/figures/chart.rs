//! Charts of plain `(x, y)` series, for figures that are not about one run
//! (a study's sweeps, a convergence table drawn as curves): a [`Chart`] is
//! turned into the figure model and drawn like every other figure.

use super::model::{Cell, Curve, Figure, Marker, Note, Panel, Shape};
use super::output::{FigureError, Format, SvgFigure, svg_figures, write_figures};
use super::style::{COMMAND_STROKE, Stroke, run_color};
use plotters::style::RGBColor;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Line width of a series, px.
const SERIES_WIDTH: u32 = 2;
/// Radius of a series' point markers, px.
const MARKER_SIZE: u32 = 4;

/// A chart of plain `(x, y)` series: a title over panels stacked vertically.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chart {
    /// The file stem (letters, digits, `_` and `-`), unique among the charts
    /// drawn together, e.g. `convergence`.
    pub name: String,
    /// The title drawn over the panels.
    pub title: String,
    /// The panels, top to bottom.
    pub panels: Vec<ChartPanel>,
}

/// One panel of a [`Chart`]: its axes and its series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChartPanel {
    /// Drawn above the panel.
    pub caption: Option<String>,
    /// The x axis' label, e.g. `dt (s)`.
    pub x_desc: String,
    /// The y axis' label.
    pub y_desc: String,
    /// A logarithmic y axis: points whose y is not positive are left out (a
    /// line breaks there).
    pub log_y: bool,
    /// The series, drawn in order; series `k` has the `k`-th colour of the
    /// palette.
    pub series: Vec<Series>,
    /// A heat map under the series: filled cells, each coloured by its value
    /// from light (the smallest finite value) to dark (the largest), its value
    /// written at its centre; a cell without a finite value is grey.
    pub cells: Vec<HeatCell>,
}

/// One cell of a heat map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HeatCell {
    /// Its x extent, data units.
    pub x: (f64, f64),
    /// Its y extent, data units.
    pub y: (f64, f64),
    /// The value that colours it.
    pub value: f64,
    /// The text written at its centre.
    pub label: String,
}

/// The heat map's colours: from light yellow (smallest) to dark blue (largest),
/// and grey for a cell without a value.
const HEAT_LOW: (f64, f64, f64) = (255.0, 247.0, 188.0);
const HEAT_HIGH: (f64, f64, f64) = (37.0, 52.0, 148.0);
const HEAT_NONE: RGBColor = RGBColor(200, 200, 200);

/// The colour of `value` in `[low, high]`.
fn heat_color(value: f64, low: f64, high: f64) -> RGBColor {
    if !value.is_finite() {
        return HEAT_NONE;
    }
    let f = if high > low {
        ((value - low) / (high - low)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    RGBColor(
        mix(HEAT_LOW.0, HEAT_HIGH.0),
        mix(HEAT_LOW.1, HEAT_HIGH.1),
        mix(HEAT_LOW.2, HEAT_HIGH.2),
    )
}

/// A series of a [`ChartPanel`]: a polyline through its points, with its legend
/// entry.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Its legend entry.
    pub label: String,
    /// In data coordinates, joined in order; a non-finite coordinate breaks the
    /// line.
    pub points: Vec<(f64, f64)>,
    /// Dashed rather than solid.
    pub dashed: bool,
    /// A small disc at each point.
    pub markers: bool,
}

/// Every chart, written into `dir` (created if missing) in each format as
/// `<name>.<extension>`; returns the files written, in a stable order (chart by
/// chart, each in the order of `formats`).
///
/// A chart whose name is empty, holds other characters than letters, digits,
/// `_` and `-`, or is another chart's, is an error, and nothing is written.
pub fn draw_charts(
    charts: &[Chart],
    dir: &Path,
    formats: &[Format],
) -> Result<Vec<PathBuf>, FigureError> {
    write_figures(&chart_figures(charts)?, dir, formats)
}

/// The same charts as [`draw_charts`] draws, as SVG text (for an HTML page),
/// in order.
pub fn chart_svgs(charts: &[Chart]) -> Result<Vec<SvgFigure>, FigureError> {
    svg_figures(&chart_figures(charts)?)
}

/// The figures of `charts`, after checking their names.
fn chart_figures(charts: &[Chart]) -> Result<Vec<Figure>, FigureError> {
    let mut seen = BTreeSet::new();
    for chart in charts {
        let reason = if chart.name.is_empty() {
            Some("a chart needs a name")
        } else if !chart
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            Some("a chart's name may only hold letters, digits, '_' and '-'")
        } else if !seen.insert(chart.name.as_str()) {
            Some("two charts have this name")
        } else {
            None
        };
        if let Some(reason) = reason {
            return Err(FigureError::Draw {
                name: chart.name.to_owned(),
                reason: reason.to_owned(),
            });
        }
    }
    Ok(charts.iter().map(figure).collect())
}

fn figure(chart: &Chart) -> Figure {
    Figure::new(
        chart.name.clone(),
        chart.title.clone(),
        chart.panels.iter().map(panel).collect(),
    )
}

fn panel(chart: &ChartPanel) -> Panel {
    let mut panel = Panel {
        caption: chart.caption.clone(),
        x_desc: chart.x_desc.clone(),
        y_desc: chart.y_desc.clone(),
        log_y: chart.log_y,
        ..Panel::default()
    };
    let values = chart
        .cells
        .iter()
        .map(|c| c.value)
        .filter(|v| v.is_finite());
    let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    for cell in &chart.cells {
        panel.cells.push(Cell {
            x: cell.x,
            y: cell.y,
            color: heat_color(cell.value, low, high),
        });
        panel.notes.push(Note {
            text: cell.label.clone(),
            at: ((cell.x.0 + cell.x.1) / 2.0, (cell.y.0 + cell.y.1) / 2.0),
        });
    }
    for (k, series) in chart.series.iter().enumerate() {
        let color = run_color(k);
        // On a log axis a point at y <= 0 has no place: it becomes a gap.
        let points: Vec<(f64, f64)> = series
            .points
            .iter()
            .map(|&(x, y)| {
                if chart.log_y && y <= 0.0 {
                    (x, f64::NAN)
                } else {
                    (x, y)
                }
            })
            .collect();
        if series.markers {
            panel.markers.extend(
                points
                    .iter()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .map(|&at| Marker {
                        at,
                        shape: Shape::Circle,
                        color,
                        size: MARKER_SIZE,
                    }),
            );
        }
        let stroke = if series.dashed {
            COMMAND_STROKE
        } else {
            Stroke::Solid
        };
        panel.curves.push(Curve::new(
            Some(series.label.clone()),
            color,
            SERIES_WIDTH,
            stroke,
            points,
        ));
    }
    panel
}

#[cfg(test)]
mod tests {
    use super::{Chart, ChartPanel, Series, chart_figures, chart_svgs, draw_charts};
    use crate::figures::{FigureError, Format};

    fn two_panels() -> Chart {
        Chart {
            name: "convergence".to_owned(),
            title: "Convergence <of> E & ω".to_owned(),
            panels: vec![
                ChartPanel {
                    caption: Some("error vs step".to_owned()),
                    x_desc: "dt (s)".to_owned(),
                    y_desc: "error".to_owned(),
                    log_y: true,
                    series: vec![
                        Series {
                            label: "RK4".to_owned(),
                            points: vec![(0.1, 1e-2), (0.05, 0.0), (0.02, 1e-6), (0.01, -1.0)],
                            dashed: false,
                            markers: true,
                        },
                        Series {
                            label: "Euler".to_owned(),
                            points: vec![(0.1, 0.5), (0.05, 0.2), (0.02, f64::NAN), (0.01, 0.01)],
                            dashed: true,
                            markers: true,
                        },
                    ],
                    cells: Vec::new(),
                },
                ChartPanel {
                    caption: None,
                    x_desc: "followers".to_owned(),
                    y_desc: "time (s)".to_owned(),
                    log_y: false,
                    series: vec![
                        Series {
                            label: "serial".to_owned(),
                            points: vec![(1.0, 2.0), (2.0, 3.5), (4.0, 7.0)],
                            dashed: false,
                            markers: false,
                        },
                        Series {
                            label: "empty".to_owned(),
                            ..Series::default()
                        },
                    ],
                    cells: Vec::new(),
                },
            ],
        }
    }

    #[test]
    fn a_chart_becomes_a_figure() {
        let figures = chart_figures(&[two_panels()]).unwrap();
        let [figure] = figures.as_slice() else {
            panic!("{} figures", figures.len())
        };
        assert_eq!(figure.panels.len(), 2);
        let log = &figure.panels[0];
        assert!(log.log_y);
        // Non-positive points leave gaps and get no marker.
        assert!(log.curves[0].points[1].1.is_nan());
        assert!(log.curves[0].points[3].1.is_nan());
        assert_eq!(log.markers.len(), 2 + 3);
        assert_ne!(log.curves[0].color, log.curves[1].color);
        assert!(figure.panels[1].markers.is_empty());
    }

    #[test]
    fn a_chart_draws_as_svg_with_its_title_and_labels() {
        let svgs = chart_svgs(&[two_panels()]).unwrap();
        let [svg] = svgs.as_slice() else {
            panic!("{} figures", svgs.len())
        };
        assert_eq!(svg.name, "convergence");
        assert_eq!(svg.title, "Convergence <of> E & ω");
        let doc = roxmltree::Document::parse(&svg.svg).unwrap();
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        let texts: Vec<&str> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text())
            .map(str::trim)
            .collect();
        for wanted in [
            "Convergence <of> E & ω",
            "error vs step",
            "RK4",
            "Euler",
            "serial",
            "empty",
        ] {
            assert!(texts.contains(&wanted), "{wanted:?} not in {texts:?}");
        }
    }

    #[test]
    fn charts_are_written_in_each_format() {
        let dir = std::env::temp_dir().join(format!(
            "formation-report-charts-{}-{:?}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap_or_default()
                .as_nanos()
        ));
        let result = draw_charts(
            &[two_panels()],
            &dir,
            &[Format::Png, Format::Svg, Format::Png],
        );
        let listing: Vec<String> = std::fs::read_dir(&dir)
            .map(|entries| {
                let mut names: Vec<String> = entries
                    .filter_map(Result::ok)
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect();
                names.sort();
                names
            })
            .unwrap_or_default();
        let png = std::fs::read(dir.join("convergence.png")).unwrap_or_default();
        let _ = std::fs::remove_dir_all(&dir);
        let files = result.unwrap();
        assert_eq!(
            files,
            vec![dir.join("convergence.png"), dir.join("convergence.svg")]
        );
        assert_eq!(listing, ["convergence.png", "convergence.svg"]);
        assert!(png.starts_with(b"\x89PNG"), "not a PNG");
    }

    #[test]
    fn bad_or_repeated_names_are_errors() {
        for names in [&["a", "a"][..], &[""], &["../up"], &["a b"]] {
            let charts: Vec<Chart> = names
                .iter()
                .map(|&name| Chart {
                    name: name.to_owned(),
                    ..Chart::default()
                })
                .collect();
            match chart_svgs(&charts) {
                Err(FigureError::Draw { name, .. }) => assert_eq!(name, *names.last().unwrap()),
                other => panic!("{names:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn empty_charts_still_draw() {
        let charts = [
            Chart {
                name: "nothing".to_owned(),
                title: "Nothing".to_owned(),
                panels: Vec::new(),
            },
            Chart {
                name: "log_of_nothing".to_owned(),
                title: "Log of nothing".to_owned(),
                panels: vec![ChartPanel {
                    log_y: true,
                    series: vec![Series {
                        label: "zeros".to_owned(),
                        points: vec![(0.0, 0.0), (1.0, -2.0)],
                        dashed: true,
                        markers: true,
                    }],
                    ..ChartPanel::default()
                }],
            },
        ];
        let svgs = chart_svgs(&charts).unwrap();
        assert_eq!(svgs.len(), 2);
        for svg in &svgs {
            roxmltree::Document::parse(&svg.svg).unwrap();
        }
    }
}
