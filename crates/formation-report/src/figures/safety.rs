//! What the figures draw of a safety filter (a scenario's `[safety]` section):
//! on the trajectories, each obstacle as a filled disc ringed, dashed, at its
//! radius plus half the guaranteed distance `d` (no robot's centre comes
//! inside), and the arena's walls with, dashed, the line `d/2` inside them;
//! and figures of the filter's effect, per robot the controller's speed (and
//! turn rate) against the filtered one with the intervals the filter acted
//! shaded. A run
//! without `[safety]` draws none of this.

use super::bodies::bands;
use super::model::{Curve, Disc, Figure, Panel};
use super::style::{
    COMMAND_STROKE, KEEP_OUT_STROKE, LIMIT, OBSTACLE, Stroke, id_color, robot_label, trimmed,
};
use crate::data::{Line, RunData, SafetySeries};
use formation::control::safety::filter::SafetySpec;

/// The filter figure shows at most this many robots: those it changed most.
pub(super) const FILTER_ROBOTS: usize = 4;

/// Points on a keep-out ring.
const RING_POINTS: usize = 96;

/// Intervals closer than this fraction of the run apart are shaded as one band.
const MERGE_BELOW: f64 = 1.0 / 2000.0;

/// The legend of an obstacle's disc.
pub(super) const OBSTACLE_LABEL: &str = "obstacle";
/// The legend of the dashed keep-out lines.
pub(super) const KEEP_OUT_LABEL: &str = "keep-out of robot centres (d/2)";
/// The legend of the arena's walls.
pub(super) const BOUNDARY_LABEL: &str = "arena boundary";

/// The circle of radius `r` around `(x, y)`, closed.
fn ring(x: f64, y: f64, r: f64) -> Vec<(f64, f64)> {
    (0..=RING_POINTS)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / RING_POINTS as f64;
            (x + r * a.cos(), y + r * a.sin())
        })
        .collect()
}

/// The rectangle `[x0, x1] × [y0, y1]`, closed.
fn rectangle([x0, x1, y0, y1]: [f64; 4]) -> Vec<(f64, f64)> {
    vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
}

/// Adds to a plane `panel` the world of the safety sections `specs` (one per
/// run drawn; what several share is drawn once): the obstacles as filled
/// discs, and dashed where the robots' centres may not go (around each
/// obstacle at its radius + `d/2`, inside the walls at `d/2`), and the
/// arena's walls; under the paths, one legend entry of each kind.
pub(super) fn decorate_plane(panel: &mut Panel, specs: &[&SafetySpec]) {
    let mut discs: Vec<Disc> = Vec::new();
    let mut keep_out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut walls: Vec<Vec<(f64, f64)>> = Vec::new();
    let add = |list: &mut Vec<Vec<(f64, f64)>>, points: Vec<(f64, f64)>| {
        if !list.contains(&points) {
            list.push(points);
        }
    };
    for spec in specs {
        let half = 0.5 * spec.distance;
        for o in &spec.obstacles {
            let [x, y] = o.center;
            let disc = Disc {
                center: (x, y),
                radius: o.radius,
                color: OBSTACLE,
            };
            if !discs.contains(&disc) {
                discs.push(disc);
            }
            add(&mut keep_out, ring(x, y, o.radius + half));
        }
        if let Some(b @ [x0, x1, y0, y1]) = spec.boundary {
            add(&mut walls, rectangle(b));
            let inset = [x0 + half, x1 - half, y0 + half, y1 - half];
            if inset[0] < inset[1] && inset[2] < inset[3] {
                add(&mut keep_out, rectangle(inset));
            }
        }
    }
    let labelled = |label: &str, k: usize| (k == 0).then(|| label.to_owned());
    let mut curves: Vec<Curve> = walls
        .into_iter()
        .enumerate()
        .map(|(k, points)| Curve::new(labelled(BOUNDARY_LABEL, k), LIMIT, 2, Stroke::Solid, points))
        .collect();
    curves.extend(keep_out.into_iter().enumerate().map(|(k, points)| {
        Curve::new(
            labelled(KEEP_OUT_LABEL, k),
            OBSTACLE,
            1,
            KEEP_OUT_STROKE,
            points,
        )
    }));
    if !discs.is_empty() {
        panel
            .disc_legend
            .push((OBSTACLE_LABEL.to_owned(), OBSTACLE));
    }
    panel.discs.extend(discs);
    panel.curves.splice(0..0, curves);
}

/// The robots of `run`'s filter figure: all of them if there are at most
/// [`FILTER_ROBOTS`], else those the filter changed most (in the most rows,
/// then by the most speed), in increasing team number.
pub(super) fn filter_robots(run: &RunData) -> Vec<&SafetySeries> {
    let mut robots: Vec<&SafetySeries> = run.safety.iter().collect();
    if robots.len() > FILTER_ROBOTS {
        robots.sort_by(|a, b| {
            b.filtered_rows
                .cmp(&a.filtered_rows)
                .then(b.speed_change.total_cmp(&a.speed_change))
                .then(a.robot.cmp(&b.robot))
        });
        robots.truncate(FILTER_ROBOTS);
        robots.sort_by_key(|s| s.robot);
    }
    robots
}

/// The figures of the safety filter, with `[safety]`: for each robot of
/// [`filter_robots`], one panel of its nominal speed (the controller's,
/// dashed) against the filtered one (applied, solid), and one of its turn
/// rates likewise, the intervals during which the filter changed its command
/// shaded.
pub(super) fn safety_figures(run: &RunData) -> Vec<Figure> {
    let robots = filter_robots(run);
    if robots.is_empty() {
        return Vec::new();
    }
    let of = if robots.len() < run.safety.len() {
        format!(" of the {} robots it changed most", robots.len())
    } else {
        String::new()
    };
    vec![
        filter_figure(
            run,
            &robots,
            "safety_filter",
            format!("the safety filter's effect on the speeds{of}"),
            ("v", "v (m/s)"),
            |s| [&s.v_nominal, &s.v_safe],
        ),
        filter_figure(
            run,
            &robots,
            "safety_filter_turn_rates",
            format!("the safety filter's effect on the turn rates{of}"),
            ("ω", "ω (rad/s)"),
            |s| [&s.omega_nominal, &s.omega_safe],
        ),
    ]
}

/// One panel per robot of `robots`: its nominal line (dashed) and its filtered
/// one (solid) of `lines` — a quantity named `symbol`, on the y axis `y_desc`
/// — over the intervals the filter acted.
fn filter_figure(
    run: &RunData,
    robots: &[&SafetySeries],
    name: &'static str,
    what: String,
    (symbol, y_desc): (&str, &str),
    lines: fn(&SafetySeries) -> [&Line; 2],
) -> Figure {
    let gap = run.scenario.duration * MERGE_BELOW;
    let rows = run.rows.max(1) as f64;
    let panels = robots
        .iter()
        .map(|s| {
            let color = id_color(s.robot);
            let robot = robot_label(s.robot);
            let caption = if s.filtered_rows == 0 {
                format!("{robot}: the filter never changed its command")
            } else {
                format!(
                    "{robot}: the filter changed its command {} % of the time",
                    trimmed(100.0 * s.filtered_rows as f64 / rows, 1)
                )
            };
            let [nominal, filtered] = lines(s);
            let mut panel = Panel::time(
                Some(&caption),
                y_desc,
                vec![
                    Curve::line(
                        format!("{robot} {symbol} filtered (applied)"),
                        color,
                        filtered,
                    ),
                    Curve::line(
                        format!("{robot} {symbol} nominal (controller)"),
                        color,
                        nominal,
                    )
                    .stroked(2, COMMAND_STROKE),
                ],
            );
            panel.bands = bands(&s.filtered, gap, color, 0);
            if !s.filtered.is_empty() {
                panel.band_legend.push(("filter acting".to_owned(), color));
            }
            panel
        })
        .collect();
    Figure::new(name, format!("{}: {what}", run.name), panels)
}
