//! Figures of one run, and overlays of several runs, as PNG or SVG files or as
//! SVG text.
//!
//! Every figure is first described as data (a title and one or more panels of
//! curves and markers, built from a [`RunData`]) and then drawn by one generic
//! function on any plotters backend, so that the PNG and the SVG of a figure come
//! from the same code. Files are written atomically: into a hidden `.partial`
//! file of the output folder, then renamed.

use crate::data::{Line, Path2, RunData, finite_bounds as bounds};
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::ops::Range;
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

// ---------------------------------------------------------------------------
// Style

const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

const WIDTH: u32 = 1200;
const TITLE_SIZE: u32 = 28;
/// The smallest a long title may shrink to.
const MIN_TITLE_SIZE: u32 = 16;
const CAPTION_SIZE: u32 = 22;
const AXIS_SIZE: u32 = 20;
const TICK_SIZE: u32 = 16;
const LEGEND_SIZE: u32 = 16;
const NOTE_SIZE: u32 = 15;
/// Chart margin on each side, px.
const MARGIN: u32 = 20;
/// Right chart margin, px (room for the last x tick label).
const MARGIN_RIGHT: u32 = 40;
/// Height of the x label area (tick labels and axis label), px.
const X_LABEL_AREA: u32 = 55;
/// Width of the y label area (tick labels and axis label), px.
const Y_LABEL_AREA: u32 = 95;

/// The virtual reference robot.
const REFERENCE: RGBColor = RGBColor(80, 80, 80);
/// The leader.
const LEADER: RGBColor = RGBColor(214, 39, 40);
/// Formation snapshot links.
const LINK: RGBColor = RGBColor(150, 150, 150);
/// Followers, in order (cycled).
const FOLLOWERS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
];

fn follower_color(i: usize) -> RGBColor {
    FOLLOWERS[i % FOLLOWERS.len()]
}

/// Run `k` of a comparison, when a line stands for a whole run.
fn run_color(k: usize) -> RGBColor {
    follower_color(k)
}

/// How a curve is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Stroke {
    Solid,
    /// Dashes and gaps, px.
    Dashed(u32, u32),
}

/// The reference's stroke.
const REFERENCE_STROKE: Stroke = Stroke::Dashed(10, 6);

/// Run `k` of a comparison, when colours stand for robots: solid, then dashed.
fn run_stroke(k: usize) -> Stroke {
    match k {
        0 => Stroke::Solid,
        k => [
            Stroke::Dashed(14, 6),
            Stroke::Dashed(4, 4),
            Stroke::Dashed(20, 4),
        ][(k - 1) % 3],
    }
}

/// Follower `id`'s name (from 1): `r<id>`.
fn follower_name(id: usize) -> String {
    format!("r{id}")
}

/// Follower `id`'s colour (from 1).
fn id_color(id: usize) -> RGBColor {
    follower_color(id.saturating_sub(1))
}

// ---------------------------------------------------------------------------
// Figures as data

/// A polyline in data coordinates.
#[derive(Debug, Clone)]
struct Curve {
    /// Its legend entry, if any.
    label: Option<String>,
    color: RGBColor,
    /// px
    width: u32,
    stroke: Stroke,
    /// Non-finite points break the line.
    points: Vec<(f64, f64)>,
}

impl Curve {
    fn new(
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
    fn line(label: impl Into<String>, color: RGBColor, line: &Line) -> Self {
        Self::new(
            Some(label.into()),
            color,
            2,
            Stroke::Solid,
            line_points(line),
        )
    }

    fn stroked(mut self, width: u32, stroke: Stroke) -> Self {
        self.width = width;
        self.stroke = stroke;
        self
    }
}

fn line_points(line: &Line) -> Vec<(f64, f64)> {
    line.t.iter().copied().zip(line.v.iter().copied()).collect()
}

fn path_points(path: &Path2) -> Vec<(f64, f64)> {
    path.x.iter().copied().zip(path.y.iter().copied()).collect()
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    Circle,
    Triangle,
    Cross,
}

/// A marker in data coordinates.
#[derive(Debug, Clone)]
struct Marker {
    at: (f64, f64),
    shape: Shape,
    color: RGBColor,
    /// px
    size: u32,
}

/// A short text drawn just right of and below a point.
#[derive(Debug, Clone)]
struct Note {
    text: String,
    at: (f64, f64),
}

/// One chart.
#[derive(Debug, Clone, Default)]
struct Panel {
    /// Drawn above the chart.
    caption: Option<String>,
    x_desc: String,
    y_desc: String,
    curves: Vec<Curve>,
    markers: Vec<Marker>,
    /// Legend entries for marker shapes (drawn black).
    marker_legend: Vec<(String, Shape)>,
    notes: Vec<Note>,
    /// Logarithmic y axis (every finite y must be positive).
    log_y: bool,
    /// Same scale on both axes (a plane).
    equal_aspect: bool,
}

impl Panel {
    /// A panel of time series.
    fn time(caption: Option<&str>, y_desc: &str, curves: Vec<Curve>) -> Self {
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
struct Figure {
    name: &'static str,
    title: String,
    panels: Vec<Panel>,
}

impl Figure {
    fn new(name: &'static str, title: String, panels: Vec<Panel>) -> Self {
        Self {
            name,
            title,
            panels,
        }
    }

    /// Width and height, px.
    fn size(&self) -> (u32, u32) {
        let height = match self.panels.len() {
            0 | 1 => 800,
            2 => 1000,
            n => 400 * n as u32,
        };
        (WIDTH, height)
    }
}

// ---------------------------------------------------------------------------
// The figures of one run

fn run_figures(run: &RunData) -> Vec<Figure> {
    let followers = run.followers > 0;
    let distributed = followers && !run.global;
    if run.is_aggregate() {
        return aggregate_figures(run, followers, distributed);
    }
    let mut figures = vec![
        trajectories(run),
        leader_tracking_errors(run),
        leader_velocities(run),
    ];
    if distributed {
        figures.push(estimates(run));
        figures.push(estimation_errors(run));
    }
    if followers {
        figures.push(formation_errors(run));
    }
    if distributed {
        figures.push(speed_estimates(run));
        figures.push(speed_estimation_errors(run));
    }
    if followers {
        figures.push(follower_velocities(run));
        figures.push(formation_error_total(run));
    }
    figures
}

/// The figures of an aggregate run: the leader's, the selected followers'
/// trajectories and commands, and the team's statistics.
fn aggregate_figures(run: &RunData, followers: bool, distributed: bool) -> Vec<Figure> {
    let mut figures = vec![
        trajectories(run),
        leader_tracking_errors(run),
        leader_velocities(run),
    ];
    if !run.follower_ids.is_empty() {
        figures.push(follower_velocities(run));
    }
    if followers {
        figures.push(formation_error_total(run));
        figures.push(position_error_team(run));
    }
    if distributed {
        figures.push(estimation_error_team(run));
    }
    figures
}

/// Start (circle) and end (triangle) markers of a path.
fn ends(path: &Path2, color: RGBColor) -> Vec<Marker> {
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

fn start_end_legend() -> Vec<(String, Shape)> {
    vec![
        ("start".to_owned(), Shape::Circle),
        ("end".to_owned(), Shape::Triangle),
    ]
}

/// A plane panel, x (m) vs y (m).
fn plane(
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

fn trajectories(run: &RunData) -> Figure {
    let mut curves = vec![
        Curve::new(
            Some("reference".to_owned()),
            REFERENCE,
            2,
            REFERENCE_STROKE,
            path_points(&run.reference_path),
        ),
        Curve::new(
            Some("leader".to_owned()),
            LEADER,
            3,
            Stroke::Solid,
            path_points(&run.leader_path),
        ),
    ];
    let mut markers = ends(&run.leader_path, LEADER);
    for (path, &id) in run.follower_paths.iter().zip(&run.follower_ids) {
        curves.push(Curve::new(
            Some(follower_name(id)),
            id_color(id),
            2,
            Stroke::Solid,
            path_points(path),
        ));
        markers.extend(ends(path, id_color(id)));
    }
    let mut legend = start_end_legend();
    let mut notes = Vec::new();
    if !run.follower_ids.is_empty() {
        for frame in &run.snapshots {
            let leader = (frame.leader.x, frame.leader.y);
            for (i, (f, &id)) in frame.followers.iter().zip(&run.follower_ids).enumerate() {
                let label = (curves.len() == 2 + run.follower_paths.len())
                    .then(|| "formation snapshot".to_owned());
                curves.push(Curve::new(
                    label,
                    LINK,
                    1,
                    Stroke::Solid,
                    vec![leader, (f.x, f.y)],
                ));
                if let Some(&[x, y]) = frame.formation_points.get(i) {
                    markers.push(Marker {
                        at: (x, y),
                        shape: Shape::Cross,
                        color: id_color(id),
                        size: 6,
                    });
                }
            }
            notes.push(Note {
                text: format!("t = {} s", trimmed(frame.t, 2)),
                at: leader,
            });
        }
        legend.push(("formation point".to_owned(), Shape::Cross));
    }
    Figure::new(
        "trajectories",
        format!("{}: trajectories", run.name),
        vec![plane(curves, markers, legend, notes)],
    )
}

/// `v` with at most `decimals` decimals, without trailing zeros.
fn trimmed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

fn leader_tracking_errors(run: &RunData) -> Figure {
    Figure::new(
        "leader_tracking_errors",
        format!("{}: leader tracking errors", run.name),
        vec![
            Panel::time(
                Some("Leader position error"),
                "‖p₀ − pᵣ‖ (m)",
                vec![Curve::line("‖p₀ − pᵣ‖", LEADER, &run.leader_position_error)],
            ),
            Panel::time(
                Some("Leader heading error"),
                "θ₀ − θᵣ (rad)",
                vec![Curve::line(
                    "wrap(θ₀ − θᵣ)",
                    LEADER,
                    &run.leader_heading_error,
                )],
            ),
        ],
    )
}

/// The reference's line, under the leader's.
fn reference_line(label: &str, line: &Line) -> Curve {
    Curve::line(label, REFERENCE, line).stroked(2, REFERENCE_STROKE)
}

fn leader_velocities(run: &RunData) -> Figure {
    Figure::new(
        "leader_velocities",
        format!("{}: leader velocities", run.name),
        velocity_panels(
            ["Linear velocity", "Angular velocity"],
            ["v (m/s)", "ω (rad/s)"],
            vec![
                Curve::line("v₀ (leader)", LEADER, &run.leader_v).stroked(3, Stroke::Solid),
                reference_line("vᵣ (reference)", &run.reference_v),
            ],
            vec![
                Curve::line("ω₀ (leader)", LEADER, &run.leader_omega).stroked(3, Stroke::Solid),
                reference_line("ωᵣ (reference)", &run.reference_omega),
            ],
        ),
    )
}

/// A linear velocity panel over an angular velocity panel.
fn velocity_panels(
    captions: [&str; 2],
    y_desc: [&str; 2],
    v: Vec<Curve>,
    omega: Vec<Curve>,
) -> Vec<Panel> {
    vec![
        Panel::time(Some(captions[0]), y_desc[0], v),
        Panel::time(Some(captions[1]), y_desc[1], omega),
    ]
}

/// One curve per follower of `ids` (numbers from 1), labelled by its name.
fn per_follower(ids: &[usize], lines: &[Line]) -> Vec<Curve> {
    lines
        .iter()
        .zip(ids)
        .map(|(line, &id)| Curve::line(follower_name(id), id_color(id), line))
        .collect()
}

/// The leader's true value (wide, red, under the followers') then the followers'.
fn with_leader(label: &str, leader: &Line, followers: Vec<Curve>) -> Vec<Curve> {
    let mut curves = vec![Curve::line(label, LEADER, leader).stroked(4, Stroke::Solid)];
    curves.extend(followers);
    curves
}

fn estimates(run: &RunData) -> Figure {
    Figure::new(
        "estimates",
        format!("{}: estimates of the leader's pose", run.name),
        vec![
            Panel::time(
                Some("Estimates of the leader's x₀"),
                "x (m)",
                with_leader(
                    "x₀ (leader)",
                    &run.leader_x,
                    per_follower(&run.follower_ids, &run.estimate_x),
                ),
            ),
            Panel::time(
                Some("Estimates of the leader's y₀"),
                "y (m)",
                with_leader(
                    "y₀ (leader)",
                    &run.leader_y,
                    per_follower(&run.follower_ids, &run.estimate_y),
                ),
            ),
            Panel::time(
                Some("Estimates of the leader's θ₀"),
                "θ (rad)",
                with_leader(
                    "θ₀ (leader)",
                    &run.leader_theta,
                    per_follower(&run.follower_ids, &run.estimate_theta),
                ),
            ),
        ],
    )
}

/// A figure of panels of one line per follower each: (caption, y axis, lines).
fn per_follower_figure(
    run: &RunData,
    name: &'static str,
    what: &str,
    panels: &[(&str, &str, &[Line])],
) -> Figure {
    let panels = panels
        .iter()
        .map(|&(caption, y_desc, lines)| {
            Panel::time(
                Some(caption),
                y_desc,
                per_follower(&run.follower_ids, lines),
            )
        })
        .collect();
    Figure::new(name, format!("{}: {what}", run.name), panels)
}

fn estimation_errors(run: &RunData) -> Figure {
    per_follower_figure(
        run,
        "estimation_errors",
        "estimation errors",
        &[
            (
                "Position estimation error ‖estimate − p₀‖",
                "error (m)",
                &run.estimation_position_error,
            ),
            (
                "Heading estimation error wrap(estimate − θ₀)",
                "error (rad)",
                &run.estimation_heading_error,
            ),
        ],
    )
}

fn formation_errors(run: &RunData) -> Figure {
    per_follower_figure(
        run,
        "formation_errors",
        "formation errors",
        &[
            (
                "Distance to the formation point",
                "ρᵢ (m)",
                &run.formation_error,
            ),
            (
                "Heading error",
                "θᵢ − θ₀ (rad)",
                &run.formation_heading_error,
            ),
        ],
    )
}

fn speed_estimates(run: &RunData) -> Figure {
    Figure::new(
        "speed_estimates",
        format!("{}: speed estimates", run.name),
        vec![Panel::time(
            Some("Followers' estimates of the leader's speed v₀"),
            "v (m/s)",
            with_leader(
                "v₀ (leader)",
                &run.leader_v,
                per_follower(&run.follower_ids, &run.estimate_v),
            ),
        )],
    )
}

fn speed_estimation_errors(run: &RunData) -> Figure {
    per_follower_figure(
        run,
        "speed_estimation_errors",
        "speed estimation errors",
        &[(
            "Speed estimation error (estimate − v₀)",
            "error (m/s)",
            &run.estimation_speed_error,
        )],
    )
}

fn follower_velocities(run: &RunData) -> Figure {
    per_follower_figure(
        run,
        "follower_velocities",
        "follower velocities",
        &[
            ("Linear velocity", "vᵢ (m/s)", &run.follower_v),
            ("Angular velocity", "ωᵢ (rad/s)", &run.follower_omega),
        ],
    )
}

const E_DESC: &str = "E (m, rad)";

fn formation_error_total(run: &RunData) -> Figure {
    let mut panel = Panel::time(
        None,
        E_DESC,
        vec![Curve::line("E(t)", run_color(0), &run.total_error)],
    );
    log_if_wide(&mut panel);
    Figure::new(
        "formation_error_total",
        format!("{}: total formation error E(t)", run.name),
        vec![panel],
    )
}

fn position_error_team(run: &RunData) -> Figure {
    let mut panel = Panel::time(
        Some("Distance to the formation point over the team"),
        "ρᵢ (m)",
        vec![
            Curve::line("max ρᵢ", run_color(0), &run.max_position_error),
            Curve::line("mean ρᵢ", run_color(2), &run.mean_position_error),
        ],
    );
    log_if_wide(&mut panel);
    Figure::new(
        "position_error_team",
        format!(
            "{}: largest and mean position error of {} followers",
            run.name, run.followers
        ),
        vec![panel],
    )
}

fn estimation_error_team(run: &RunData) -> Figure {
    let panel = |caption: &str, y_desc: &str, label: &str, line: &Line| {
        let mut panel = Panel::time(
            Some(caption),
            y_desc,
            vec![Curve::line(label, run_color(0), line)],
        );
        log_if_wide(&mut panel);
        panel
    };
    Figure::new(
        "estimation_error_team",
        format!(
            "{}: largest estimation errors of {} followers",
            run.name, run.followers
        ),
        vec![
            panel(
                "Largest position estimation error",
                "error (m)",
                "max ‖estimate − p₀‖",
                &run.max_estimation_position_error,
            ),
            panel(
                "Largest heading estimation error",
                "error (rad)",
                "max |estimate − θ₀|",
                &run.max_estimation_heading_error,
            ),
            panel(
                "Largest speed estimation error",
                "error (m/s)",
                "max |estimate − v₀|",
                &run.max_estimation_speed_error,
            ),
        ],
    )
}

/// Switches `panel` to a logarithmic y axis when its positive values span more
/// than two decades, clipping the other finite values to the smallest positive
/// one.
fn log_if_wide(panel: &mut Panel) {
    let positive = bounds(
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

// ---------------------------------------------------------------------------
// Comparisons

fn comparison_figures(runs: &[RunData]) -> Vec<Figure> {
    if runs.is_empty() {
        return Vec::new();
    }
    let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    let title = |what: &str| format!("{}: {what}", names.join(" vs "));
    let mut figures = Vec::new();

    let e: Vec<Curve> = runs
        .iter()
        .enumerate()
        .filter(|(_, r)| r.followers > 0)
        .map(|(k, r)| Curve::line(r.name.as_str(), run_color(k), &r.total_error))
        .collect();
    if !e.is_empty() {
        let mut panel = Panel::time(None, E_DESC, e);
        log_if_wide(&mut panel);
        figures.push(Figure::new(
            "compare_formation_error_total",
            title("total formation error E(t)"),
            vec![panel],
        ));
    }

    let leader = |line: fn(&RunData) -> &Line| -> Vec<Curve> {
        runs.iter()
            .enumerate()
            .map(|(k, r)| Curve::line(r.name.as_str(), run_color(k), line(r)))
            .collect()
    };
    figures.push(Figure::new(
        "compare_leader_velocities",
        title("leader velocities"),
        velocity_panels(
            ["Leader linear velocity", "Leader angular velocity"],
            ["v₀ (m/s)", "ω₀ (rad/s)"],
            leader(|r| &r.leader_v),
            leader(|r| &r.leader_omega),
        ),
    ));

    let followers = |lines: fn(&RunData) -> &[Line]| -> Vec<Curve> {
        runs.iter()
            .enumerate()
            .flat_map(|(k, r)| {
                lines(r)
                    .iter()
                    .zip(&r.follower_ids)
                    .map(move |(line, &id)| {
                        Curve::line(
                            format!("{} {}", r.name, follower_name(id)),
                            id_color(id),
                            line,
                        )
                        .stroked(2, run_stroke(k))
                    })
            })
            .collect()
    };
    if runs.iter().any(|r| !r.follower_ids.is_empty()) {
        figures.push(Figure::new(
            "compare_follower_velocities",
            title("follower velocities"),
            velocity_panels(
                ["Follower linear velocity", "Follower angular velocity"],
                ["vᵢ (m/s)", "ωᵢ (rad/s)"],
                followers(|r| &r.follower_v),
                followers(|r| &r.follower_omega),
            ),
        ));
    }

    figures.push(compare_trajectories(runs, title("trajectories")));
    figures
}

fn compare_trajectories(runs: &[RunData], title: String) -> Figure {
    let mut curves = Vec::new();
    let shared = runs
        .windows(2)
        .all(|w| w[0].reference_path == w[1].reference_path);
    for (k, run) in runs.iter().enumerate() {
        if shared && k > 0 {
            continue;
        }
        let label = if shared {
            "reference".to_owned()
        } else {
            format!("{} reference", run.name)
        };
        curves.push(Curve::new(
            Some(label),
            REFERENCE,
            1,
            REFERENCE_STROKE,
            path_points(&run.reference_path),
        ));
    }
    let mut markers = Vec::new();
    for (k, run) in runs.iter().enumerate() {
        curves.push(Curve::new(
            Some(format!("{} leader", run.name)),
            LEADER,
            3,
            run_stroke(k),
            path_points(&run.leader_path),
        ));
        markers.extend(ends(&run.leader_path, LEADER));
        for (path, &id) in run.follower_paths.iter().zip(&run.follower_ids) {
            curves.push(Curve::new(
                Some(format!("{} {}", run.name, follower_name(id))),
                id_color(id),
                2,
                run_stroke(k),
                path_points(path),
            ));
            markers.extend(ends(path, id_color(id)));
        }
    }
    Figure::new(
        "compare_trajectories",
        title,
        vec![plane(curves, markers, start_end_legend(), Vec::new())],
    )
}

// ---------------------------------------------------------------------------
// Writing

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
    font_ready(figure.name)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, figure.size()).into_drawing_area();
        render(figure, &root, false).map_err(|e| draw_error(figure, e))?;
        root.present().map_err(|e| draw_error(figure, e))?;
    }
    Ok(svg)
}

fn svg_figures(figures: &[Figure]) -> Result<Vec<SvgFigure>, FigureError> {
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
    font_ready(figure.name)?;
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
    let written = match format {
        Format::Png => draw_png(figure, &partial),
        Format::Svg => svg_text(figure)
            .and_then(|svg| std::fs::write(&partial, svg).map_err(io_error(&partial))),
    };
    let result = written.and_then(|()| std::fs::rename(&partial, &path).map_err(io_error(&path)));
    if result.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    result.map(|()| path)
}

fn write_figures(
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

// ---------------------------------------------------------------------------
// Drawing, on any backend

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Draws `figure` on `root`; `raster` when `root` is a bitmap (thick lines are
/// then stroked as several 1 px lines: plotters' polygons of thick polylines
/// spike and leave holes at sharp turns).
fn render<DB: DrawingBackend>(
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
fn log_tick(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 || !(1e-3..1e4).contains(&a) {
        format!("{v:.0e}")
    } else {
        trimmed(*v, 3)
    }
}

/// Tick labels of a linear axis: plotters' own, without a useless `.0`.
fn linear_tick(v: &f64) -> String {
    let s = <RangedCoordf64 as ValueFormatter<f64>>::format(v);
    let s = s.strip_suffix(".0").unwrap_or(&s);
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

/// Pixel size of the plotting area of `panel` drawn on `area`.
fn plot_size<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> (f64, f64) {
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
/// time axis), equal scales on a plane.
fn ranges(panel: &Panel, plot: (f64, f64)) -> (Range<f64>, Range<f64>) {
    let xs = || {
        panel
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.0))
            .chain(panel.markers.iter().map(|m| m.at.0))
    };
    let ys = || {
        panel
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .chain(panel.markers.iter().map(|m| m.at.1))
    };
    if panel.equal_aspect {
        let (x0, x1) = widen(bounds(xs()), 0.05);
        let (y0, y1) = widen(bounds(ys()), 0.05);
        let scale = ((x1 - x0) / plot.0).max((y1 - y0) / plot.1);
        let (xc, yc) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let (hw, hh) = (scale * plot.0 / 2.0, scale * plot.1 / 2.0);
        return (xc - hw..xc + hw, yc - hh..yc + hh);
    }
    let (x0, x1) = widen(bounds(xs()), 0.0);
    let (y0, y1) = if panel.log_y {
        widen_log(bounds(ys().filter(|&y| y > 0.0)))
    } else {
        widen(bounds(ys()), 0.05)
    };
    (x0..x1, y0..y1)
}

/// The corner of the plotting area where the legend hides the fewest points.
fn legend_corner(
    panel: &Panel,
    x: &Range<f64>,
    y: &Range<f64>,
    plot: (f64, f64),
) -> SeriesLabelPosition {
    let labels: Vec<&str> = panel
        .curves
        .iter()
        .filter_map(|c| c.label.as_deref())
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
    // Markers and notes count as a few points each.
    let points: Vec<(f64, f64)> = panel
        .curves
        .iter()
        .flat_map(|c| c.points.iter().copied())
        .chain(panel.markers.iter().flat_map(|m| [m.at; 4]))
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

    let has_legend =
        panel.curves.iter().any(|c| c.label.is_some()) || !panel.marker_legend.is_empty();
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
