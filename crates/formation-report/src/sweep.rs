//! A sweep's figures and page (`formation sweep`): each metric against each
//! axis, one line per value of the next axis; a heat map of each metric over
//! the first two axes; and `report.html`, with the failed runs and the rows.
//!
//! A point of a figure is the mean of the metric over the runs that share its
//! axis values (the other axes' values and the replicates): finite values only,
//! a point without one is left out. Axis values that are not all numbers are
//! drawn at their positions 1, 2, … and named in the caption.

use crate::document::{Block, Document, Inline};
use crate::figures::{Chart, ChartPanel, HeatCell, Series};
use crate::numbers::format_value;
use formation::sweep::{Definition, METRIC_COLUMNS, RunResult, cell};

/// One value of an axis.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisValue {
    /// A number.
    Number(f64),
    /// Anything else, as written (a string, a list).
    Text(String),
}

impl AxisValue {
    /// A value of an axis: numbers as numbers, anything else as
    /// `results.csv` writes it.
    pub fn of(value: &toml::Value) -> Self {
        match value {
            toml::Value::Integer(i) => AxisValue::Number(*i as f64),
            toml::Value::Float(x) => AxisValue::Number(*x),
            other => AxisValue::Text(cell(other)),
        }
    }

    fn shown(&self) -> String {
        match self {
            AxisValue::Number(x) => format_value(*x),
            AxisValue::Text(t) => t.clone(),
        }
    }
}

/// One run of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// Its index in the sweep.
    pub index: usize,
    /// One value per axis.
    pub values: Vec<AxisValue>,
    /// One value per metric, `None` when absent (or the run failed).
    pub metrics: Vec<Option<f64>>,
    /// Why the run failed, if it did.
    pub failed: Option<String>,
}

/// A metric column: its name in `results.csv`, and its label with unit.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepMetric {
    /// The column, e.g. `final_e`.
    pub column: String,
    /// The label, e.g. `final E`.
    pub label: String,
}

/// A sweep's results, ready to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    /// The sweep's name (its file's stem).
    pub name: String,
    /// The axes' keys, in order.
    pub axes: Vec<String>,
    /// The metrics.
    pub metrics: Vec<SweepMetric>,
    /// The runs, by index.
    pub rows: Vec<SweepRow>,
}

/// The labels of [`METRIC_COLUMNS`], in order, with units.
const METRIC_LABELS: [&str; 10] = [
    "final E",
    "max E",
    "∫E dt (s)",
    "final position RMS (m)",
    "convergence time (s)",
    "min separation (m)",
    "final estimation position error (m)",
    "final estimation heading error (rad)",
    "final estimation speed error (m/s)",
    "final leader position error (m)",
];

impl SweepTable {
    /// The table of a sweep's `rows` (`name`, its definition).
    pub fn of(name: &str, definition: &Definition, rows: &[RunResult]) -> Self {
        Self {
            name: name.to_owned(),
            axes: definition.axes.iter().map(|a| a.key.clone()).collect(),
            metrics: METRIC_COLUMNS
                .iter()
                .zip(METRIC_LABELS)
                .map(|(c, l)| SweepMetric {
                    column: (*c).to_owned(),
                    label: l.to_owned(),
                })
                .collect(),
            rows: rows
                .iter()
                .map(|r| SweepRow {
                    index: r.index,
                    values: r.values.iter().map(AxisValue::of).collect(),
                    metrics: match &r.outcome {
                        Ok(m) => m.cells().to_vec(),
                        Err(_) => vec![None; METRIC_COLUMNS.len()],
                    },
                    failed: r.outcome.as_ref().err().cloned(),
                })
                .collect(),
        }
    }
}

/// The distinct values of axis `a`, in the order of first appearance.
fn distinct(table: &SweepTable, a: usize) -> Vec<AxisValue> {
    let mut out: Vec<AxisValue> = Vec::new();
    for row in &table.rows {
        if let Some(v) = row.values.get(a)
            && !out.contains(v)
        {
            out.push(v.clone());
        }
    }
    out
}

/// Where value `k` of `values` is drawn: the number itself when every value is
/// one, else its position from 1.
fn positions(values: &[AxisValue]) -> (Vec<f64>, Option<String>) {
    let numbers: Option<Vec<f64>> = values
        .iter()
        .map(|v| match v {
            AxisValue::Number(x) => Some(*x),
            AxisValue::Text(_) => None,
        })
        .collect();
    match numbers {
        Some(xs) => (xs, None),
        None => {
            let legend: Vec<String> = values
                .iter()
                .enumerate()
                .map(|(k, v)| format!("{} = {}", k + 1, v.shown()))
                .collect();
            (
                (1..=values.len()).map(|k| k as f64).collect(),
                Some(legend.join(", ")),
            )
        }
    }
}

/// The mean of metric `m` over the rows whose axis `a` is `va` and, when
/// given, whose axis `b` is `vb`; NaN when no row has a finite value.
fn mean(
    table: &SweepTable,
    m: usize,
    (a, va): (usize, &AxisValue),
    b: Option<(usize, &AxisValue)>,
) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for row in &table.rows {
        let matches =
            row.values.get(a) == Some(va) && b.is_none_or(|(b, vb)| row.values.get(b) == Some(vb));
        if let Some(Some(x)) = row.metrics.get(m).filter(|_| matches)
            && x.is_finite()
        {
            sum += x;
            count += 1;
        }
    }
    if count == 0 {
        f64::NAN
    } else {
        sum / count as f64
    }
}

/// A file stem from a metric's column and an axis key.
fn stem(parts: &[&str]) -> String {
    parts
        .iter()
        .map(|p| {
            p.chars()
                .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("-")
}

/// The charts of a sweep: for each metric, one panel per axis (lines per value
/// of the next axis when there are two or more), and a heat map over the first
/// two axes.
pub fn charts(table: &SweepTable) -> Vec<Chart> {
    let n = table.axes.len();
    let values: Vec<Vec<AxisValue>> = (0..n).map(|a| distinct(table, a)).collect();
    let mut charts = Vec::new();
    for (m, metric) in table.metrics.iter().enumerate() {
        let has_values = table.rows.iter().any(|r| {
            r.metrics
                .get(m)
                .copied()
                .flatten()
                .is_some_and(f64::is_finite)
        });
        if n == 0 || !has_values {
            continue;
        }
        let mut panels = Vec::new();
        for a in 0..n {
            let (xs, legend) = positions(&values[a]);
            let line = |b: Option<(usize, &AxisValue)>| -> Vec<(f64, f64)> {
                values[a]
                    .iter()
                    .zip(&xs)
                    .map(|(va, &x)| (x, mean(table, m, (a, va), b)))
                    .filter(|p| p.1.is_finite())
                    .collect()
            };
            let series = if n >= 2 {
                let b = (a + 1) % n;
                values[b]
                    .iter()
                    .map(|vb| Series {
                        label: format!("{} = {}", table.axes[b], vb.shown()),
                        points: line(Some((b, vb))),
                        dashed: false,
                        markers: true,
                    })
                    .collect()
            } else {
                vec![Series {
                    label: metric.label.clone(),
                    points: line(None),
                    dashed: false,
                    markers: true,
                }]
            };
            panels.push(ChartPanel {
                caption: legend.map(|l| format!("{}: {l}", table.axes[a])),
                x_desc: table.axes[a].clone(),
                y_desc: metric.label.clone(),
                log_y: false,
                series,
                cells: Vec::new(),
            });
        }
        charts.push(Chart {
            name: stem(&["sweep", &metric.column]),
            title: format!("{}: {}", table.name, metric.label),
            panels,
        });
        if n >= 2 {
            charts.push(heat_map(table, m, &values));
        }
    }
    charts
}

/// Metric `m` over the first two axes, at their positions 1, 2, ….
fn heat_map(table: &SweepTable, m: usize, values: &[Vec<AxisValue>]) -> Chart {
    let metric = &table.metrics[m];
    let mut cells = Vec::new();
    for (i, va) in values[0].iter().enumerate() {
        for (j, vb) in values[1].iter().enumerate() {
            let value = mean(table, m, (0, va), Some((1, vb)));
            let (x, y) = ((i + 1) as f64, (j + 1) as f64);
            cells.push(HeatCell {
                x: (x - 0.5, x + 0.5),
                y: (y - 0.5, y + 0.5),
                value,
                label: if value.is_finite() {
                    format_value(value)
                } else {
                    "–".to_owned()
                },
            });
        }
    }
    let names = |a: usize| {
        values[a]
            .iter()
            .enumerate()
            .map(|(k, v)| format!("{} = {}", k + 1, v.shown()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    Chart {
        name: stem(&["sweep", &metric.column, "heat"]),
        title: format!("{}: {} (mean)", table.name, metric.label),
        panels: vec![ChartPanel {
            caption: Some(format!(
                "{}: {}; {}: {}",
                table.axes[0],
                names(0),
                table.axes[1],
                names(1)
            )),
            x_desc: table.axes[0].clone(),
            y_desc: table.axes[1].clone(),
            log_y: false,
            series: Vec::new(),
            cells,
        }],
    }
}

/// The rows shown on the page at most; `results.csv` has them all.
const ROWS_SHOWN: usize = 200;

/// The sweep's page: what it ran, its figures (`charts`, by name), the failed
/// runs and the rows.
pub fn document(table: &SweepTable, charts: &[Chart]) -> Document {
    let failed: Vec<&SweepRow> = table.rows.iter().filter(|r| r.failed.is_some()).collect();
    let mut blocks = vec![Block::Paragraph(vec![Inline::Text(format!(
        "{} runs over {} ({} failed); each point of a figure is the mean over the runs that share \
         its axis values. The full table is results.csv.",
        table.rows.len(),
        if table.axes.is_empty() {
            "no axis".to_owned()
        } else {
            table.axes.join(" × ")
        },
        failed.len()
    ))])];
    blocks.push(Block::Table {
        header: vec!["axis".to_owned(), "values".to_owned()],
        right: vec![false, false],
        rows: (0..table.axes.len())
            .map(|a| {
                let vs: Vec<String> = distinct(table, a).iter().map(AxisValue::shown).collect();
                vec![table.axes[a].clone(), vs.join(", ")]
            })
            .collect(),
    });
    blocks.push(Block::Heading {
        level: 1,
        id: "figures".to_owned(),
        text: "Figures".to_owned(),
    });
    for chart in charts {
        blocks.push(Block::Figure {
            name: chart.name.clone(),
            caption: chart.title.clone(),
        });
    }
    if !failed.is_empty() {
        blocks.push(Block::Heading {
            level: 1,
            id: "failed".to_owned(),
            text: "Failed runs".to_owned(),
        });
        blocks.push(Block::Table {
            header: vec!["index".to_owned(), "error".to_owned()],
            right: vec![true, false],
            rows: failed
                .iter()
                .map(|r| vec![r.index.to_string(), r.failed.clone().unwrap_or_default()])
                .collect(),
        });
    }
    blocks.push(Block::Heading {
        level: 1,
        id: "runs".to_owned(),
        text: if table.rows.len() > ROWS_SHOWN {
            format!("The first {ROWS_SHOWN} runs")
        } else {
            "Runs".to_owned()
        },
    });
    let mut header = vec!["index".to_owned()];
    header.extend(table.axes.iter().cloned());
    header.extend(table.metrics.iter().map(|m| m.label.clone()));
    let right = (0..header.len())
        .map(|k| k == 0 || k > table.axes.len())
        .collect();
    blocks.push(Block::Table {
        header,
        right,
        rows: table
            .rows
            .iter()
            .take(ROWS_SHOWN)
            .map(|r| {
                let mut cells = vec![r.index.to_string()];
                cells.extend(r.values.iter().map(AxisValue::shown));
                cells.extend(
                    r.metrics
                        .iter()
                        .map(|m| m.map_or("–".to_owned(), format_value)),
                );
                cells
            })
            .collect(),
    });
    Document {
        title: format!("Sweep {}", table.name),
        blocks,
    }
}

#[cfg(test)]
mod tests {
    use super::{AxisValue, SweepMetric, SweepRow, SweepTable, charts, document};

    /// Two axes (alpha 1, 2; mode "a", "b"), two replicates each: metric =
    /// alpha·10 + replicate, except run 7, failed.
    fn table() -> SweepTable {
        let mut rows = Vec::new();
        for (i, alpha) in [1.0, 2.0].into_iter().enumerate() {
            for (j, mode) in ["a", "b"].into_iter().enumerate() {
                for rep in 0..2 {
                    let index = (i * 2 + j) * 2 + rep;
                    let failed = index == 7;
                    rows.push(SweepRow {
                        index,
                        values: vec![AxisValue::Number(alpha), AxisValue::Text(mode.to_owned())],
                        metrics: vec![(!failed).then_some(alpha * 10.0 + rep as f64)],
                        failed: failed.then(|| "diverged".to_owned()),
                    });
                }
            }
        }
        SweepTable {
            name: "s".to_owned(),
            axes: vec!["estimator.alpha".to_owned(), "estimator.mode".to_owned()],
            metrics: vec![SweepMetric {
                column: "final_e".to_owned(),
                label: "final E".to_owned(),
            }],
            rows,
        }
    }

    #[test]
    fn points_are_means_over_the_other_runs_and_text_axes_are_positions() {
        let t = table();
        let c = charts(&t);
        let names: Vec<&str> = c.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["sweep-final_e", "sweep-final_e-heat"]);
        // Against alpha, one line per mode: mode a has runs (10, 11) and
        // (20, 21); mode b (10, 11) and (20) only, run 7 having failed.
        let alpha = &c[0].panels[0];
        assert_eq!(alpha.series[0].points, [(1.0, 10.5), (2.0, 20.5)]);
        assert_eq!(alpha.series[1].points, [(1.0, 10.5), (2.0, 20.0)]);
        assert_eq!(alpha.series[1].label, "estimator.mode = b");
        // Against the mode (text), at positions 1 and 2, named in the caption.
        let mode = &c[0].panels[1];
        assert_eq!(
            mode.caption.as_deref(),
            Some("estimator.mode: 1 = a, 2 = b")
        );
        assert_eq!(mode.series[1].points, [(1.0, 20.5), (2.0, 20.0)]);
        let heat: Vec<(f64, f64, String)> = c[1].panels[0]
            .cells
            .iter()
            .map(|h| (h.x.0 + 0.5, h.y.0 + 0.5, h.label.clone()))
            .collect();
        assert_eq!(
            heat,
            [
                (1.0, 1.0, "10.5".to_owned()),
                (1.0, 2.0, "10.5".to_owned()),
                (2.0, 1.0, "20.5".to_owned()),
                (2.0, 2.0, "20".to_owned())
            ]
        );
    }

    #[test]
    fn the_page_lists_the_failed_runs_and_every_figure() {
        let t = table();
        let c = charts(&t);
        let md = document(&t, &c).markdown("figures");
        assert!(
            md.contains("8 runs over estimator.alpha × estimator.mode (1 failed)"),
            "{md}"
        );
        assert!(md.contains("| 7 | diverged |"), "{md}");
        assert!(md.contains("(figures/sweep-final_e-heat.png)"), "{md}");
    }
}
