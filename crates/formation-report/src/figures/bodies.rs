//! The figures of the robots' bodies, for runs in which some body is not the
//! ideal unicycle: the saturated intervals shaded and the controller's command
//! dashed on the velocity figures, the wheel speeds against their limits, and
//! (with torque-level dynamics) the wheel torques against theirs. A run without
//! bodies draws none of this.

use super::model::{Band, Curve, Figure, Panel};
use super::style::{
    ANY_ROBOT, COMMAND_STROKE, LIMIT, LIMIT_STROKE, id_color, robot_label, trimmed,
};
use crate::data::{BodySeries, Interval, Line, RunData};
use plotters::style::RGBColor;

/// Intervals closer than this fraction of the run apart are shaded as one
/// band (less than a pixel at the figures' width).
const MERGE_BELOW: f64 = 1.0 / 2000.0;

/// The bands of `intervals` in `color` and `lane`, gaps narrower than `gap`
/// (s) closed.
pub(super) fn bands(intervals: &[Interval], gap: f64, color: RGBColor, lane: usize) -> Vec<Band> {
    let mut out: Vec<Band> = Vec::new();
    for i in intervals {
        if let Some(last) = out.last_mut()
            && let Some(to) = last.to
            && i.start - to < gap
        {
            last.to = i.end;
            continue;
        }
        out.push(Band {
            from: i.start,
            to: i.end,
            color,
            lane,
        });
    }
    out
}

/// The gap below which two saturated intervals of `run` are one band.
fn merge_gap(run: &RunData) -> f64 {
    run.scenario.duration * MERGE_BELOW
}

/// Adds to a velocity figure's panels (`v` over `ω`) the bodies of `robots`
/// (team numbers): each one's saturated intervals shaded in its colour, and
/// its command dashed. `labels` names the command curves (`None`: unlabelled,
/// with one legend entry for all of them); `band_label` names the shading.
pub(super) fn decorate_velocities(
    run: &RunData,
    figure: &mut Figure,
    robots: &[usize],
    labels: Option<[&str; 2]>,
    band_label: &str,
) {
    let bodies: Vec<&BodySeries> = robots.iter().filter_map(|&k| run.body(k)).collect();
    if bodies.is_empty() {
        return;
    }
    let gap = merge_gap(run);
    for (p, panel) in figure.panels.iter_mut().take(2).enumerate() {
        for (lane, body) in bodies.iter().enumerate() {
            let color = id_color(body.robot);
            panel.bands.extend(bands(&body.saturated, gap, color, lane));
            let line = if p == 0 { &body.v_cmd } else { &body.omega_cmd };
            let mut curve = Curve::line("", color, line).stroked(1, COMMAND_STROKE);
            curve.label = labels.map(|l| l[p].to_owned());
            panel.curves.push(curve);
        }
        if labels.is_none() {
            panel
                .curves
                .push(legend_only("controller command", ANY_ROBOT));
        }
        if bodies.iter().any(|b| !b.saturated.is_empty()) {
            let color = match bodies.as_slice() {
                [one] => id_color(one.robot),
                _ => ANY_ROBOT,
            };
            panel.band_legend.push((band_label.to_owned(), color));
        }
    }
}

/// A legend entry in the command's stroke, without points.
fn legend_only(label: &str, color: RGBColor) -> Curve {
    Curve::new(Some(label.to_owned()), color, 1, COMMAND_STROKE, Vec::new())
}

/// The figures of the bodies' wheels: their speeds against their limits (with
/// wheels), their torques against theirs (with dynamics).
pub(super) fn body_figures(run: &RunData) -> Vec<Figure> {
    let mut figures = Vec::new();
    let wheels: Vec<(usize, &[Line; 2], Option<f64>)> = run
        .bodies
        .iter()
        .filter_map(|b| Some((b.robot, b.wheels.as_ref()?, run.wheel_speed_limit(b.robot))))
        .collect();
    if !wheels.is_empty() {
        figures.push(wheel_figure(
            run,
            "wheel_speeds",
            "wheel speeds and their limits",
            [
                ("Right wheel speed", "ω_R (rad/s)"),
                ("Left wheel speed", "ω_L (rad/s)"),
            ],
            ("max wheel speed", "rad/s"),
            &wheels,
        ));
    }
    let torques: Vec<(usize, &[Line; 2], Option<f64>)> = run
        .bodies
        .iter()
        .filter_map(|b| Some((b.robot, b.torques.as_ref()?, run.torque_limit(b.robot))))
        .collect();
    if !torques.is_empty() {
        figures.push(wheel_figure(
            run,
            "wheel_torques",
            "wheel torques and their limits",
            [
                ("Right wheel torque", "τ_R (N·m)"),
                ("Left wheel torque", "τ_L (N·m)"),
            ],
            ("max torque", "N·m"),
            &torques,
        ));
    }
    figures
}

/// A limit more than this many times the largest value drawn is only named in
/// the legend: its lines would flatten every curve.
const OFF_SCALE: f64 = 4.0;

/// A right-wheel panel over a left-wheel panel: one curve per robot of
/// `robots` (team number, `[right, left]` lines, limit), and `±limit` dashed:
/// one pair of lines when the robots share it, else one per robot in its
/// colour; a limit far beyond every value ([`OFF_SCALE`]) is only named in the
/// legend.
fn wheel_figure(
    run: &RunData,
    name: &'static str,
    what: &str,
    panels: [(&str, &str); 2],
    (limit_name, unit): (&str, &str),
    robots: &[(usize, &[Line; 2], Option<f64>)],
) -> Figure {
    let times = robots
        .iter()
        .flat_map(|(_, lines, _)| lines.iter())
        .flat_map(|l| l.t.first().into_iter().chain(l.t.last()).copied());
    let (t0, t1) = crate::data::finite_bounds(times).unwrap_or((0.0, run.scenario.duration));
    let mut limits: Vec<(usize, f64)> = robots
        .iter()
        .filter_map(|&(k, _, limit)| Some((k, limit?)))
        .collect();
    let shared = limits.windows(2).all(|w| w[0].1 == w[1].1);
    if shared {
        limits.truncate(1);
    }
    let peak = robots
        .iter()
        .flat_map(|(_, lines, _)| lines.iter())
        .filter_map(Line::range)
        .fold(0.0f64, |m, (lo, hi)| m.max(lo.abs()).max(hi.abs()));
    let limit_curves: Vec<Curve> = limits
        .iter()
        .map(|&(k, limit)| {
            let off = !limit.is_finite() || limit > OFF_SCALE * peak;
            let value = format!(
                "{} {unit}{}",
                trimmed(limit, 3),
                if off { ", off the axis" } else { "" }
            );
            let (label, color) = if shared {
                (format!("±{limit_name} ({value})"), LIMIT)
            } else {
                (
                    format!("±{limit_name} of {} ({value})", robot_label(k)),
                    id_color(k),
                )
            };
            let points = if off {
                Vec::new()
            } else {
                vec![
                    (t0, limit),
                    (t1, limit),
                    (f64::NAN, f64::NAN),
                    (t0, -limit),
                    (t1, -limit),
                ]
            };
            Curve::new(Some(label), color, 2, LIMIT_STROKE, points)
        })
        .collect();
    let panels = panels
        .iter()
        .enumerate()
        .map(|(side, &(caption, y_desc))| {
            let mut curves: Vec<Curve> = robots
                .iter()
                .map(|&(k, lines, _)| Curve::line(robot_label(k), id_color(k), &lines[side]))
                .collect();
            curves.extend(limit_curves.iter().cloned());
            Panel::time(Some(caption), y_desc, curves)
        })
        .collect();
    Figure::new(name, format!("{}: {what}", run.name), panels)
}
