//! The metrics as HTML tables: one run's summary (leader, formation,
//! estimation, run, per follower or their distribution, the robots' limits
//! when some body is not the ideal unicycle, and what the safety filter did
//! with a `[safety]` section) and the comparison's table of several runs.

use super::html::escape;
use crate::compare::Table;
use crate::data::{RunData, robot_number};
use crate::numbers::format_value;
use crate::palette::robot_color;
use formation::control::safety::filter::SafetySpec;
use formation::metrics::Summary;
use formation::metrics::distribution::Distribution;
use formation::metrics::summary::{FollowerDistribution, PER_FOLLOWER_LIST_UP_TO};
use formation::metrics::summary::{LimitsSummary, SafetySummary};
use formation::model::robot::Robot;
use std::fmt::Write as _;

/// A table cell with a value: the short form shown, the full one on hover.
fn value_cell(x: Option<f64>, absent: &str) -> String {
    match x {
        Some(x) => format!(
            "<td class=\"num\" title=\"{x:?}\">{}</td>",
            escape(&format_value(x))
        ),
        None => format!("<td class=\"num na\">{}</td>", escape(absent)),
    }
}

/// A table of `(quantity, value, unit)` rows, an absent value shown as
/// `not settled`.
fn metric_table(id: &str, caption: &str, rows: &[(&str, Option<f64>, &str)]) -> String {
    let rows: Vec<(&str, Option<f64>, &str, &str)> = rows
        .iter()
        .map(|&(name, value, unit)| (name, value, unit, "not settled"))
        .collect();
    quantity_table(id, caption, &rows)
}

/// A table of `(quantity, value, unit, shown when absent)` rows.
fn quantity_table(id: &str, caption: &str, rows: &[(&str, Option<f64>, &str, &str)]) -> String {
    let mut out = format!(
        "<table class=\"metrics\" id=\"{id}\">\n<caption>{}</caption>\n\
         <thead><tr><th>quantity</th><th class=\"num\">value</th><th>unit</th></tr></thead>\n<tbody>\n",
        escape(caption)
    );
    for &(name, value, unit, absent) in rows {
        let _ = writeln!(
            out,
            "<tr><th scope=\"row\">{}</th>{}<td class=\"unit\">{}</td></tr>",
            escape(name),
            value_cell(value, absent),
            escape(unit)
        );
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

/// The summary of one run as tables.
pub(super) fn summary_tables(run: &RunData) -> String {
    let s: &Summary = &run.summary;
    let l = &s.leader;
    let mut out = String::from("<div class=\"tables\">\n");
    out.push_str(&metric_table(
        "metrics-leader",
        "Leader",
        &[
            (
                "final position error ‖p₀ − pᵣ‖",
                Some(l.final_position_error),
                "m",
            ),
            (
                "final heading error |θ₀ − θᵣ|",
                Some(l.final_heading_error),
                "rad",
            ),
            ("max position error", Some(l.max_position_error), "m"),
            (
                "peak linear acceleration",
                Some(l.peak_linear_accel),
                "m/s²",
            ),
            (
                "peak angular acceleration",
                Some(l.peak_angular_accel),
                "rad/s²",
            ),
            ("initial v", Some(l.initial_v), "m/s"),
            ("initial ω", Some(l.initial_omega), "rad/s"),
        ],
    ));
    if let Some(f) = &s.formation {
        out.push_str(&metric_table(
            "metrics-formation",
            "Formation",
            &[
                ("final E", Some(f.final_e), "—"),
                ("max E", Some(f.max_e), "—"),
                ("IAE of E (∫E dt)", Some(f.iae_e), "s"),
                ("final position RMS", Some(f.final_position_rms), "m"),
                (
                    &format!("convergence time (all ρᵢ ≤ {} m)", run.scenario.settle),
                    f.convergence_time,
                    "s",
                ),
            ],
        ));
    }
    if let Some(e) = &s.estimation {
        out.push_str(&metric_table(
            "metrics-estimation",
            "Estimation (worst follower, at the end)",
            &[
                (
                    "position error ‖(x̂ᵢ, ŷᵢ) − p₀‖",
                    Some(e.final_max_position_error),
                    "m",
                ),
                (
                    "heading error |θ̂ᵢ − θ₀|",
                    Some(e.final_max_heading_error),
                    "rad",
                ),
                (
                    "speed error |v̂ᵢ − v₀|",
                    Some(e.final_max_speed_error),
                    "m/s",
                ),
            ],
        ));
    } else if run.followers > 0 {
        out.push_str(
            "<p class=\"note\">Global-information mode: every follower knows the leader's \
             true state, there is no estimator.</p>\n",
        );
    }
    out.push_str(&metric_table(
        "metrics-run",
        "Run",
        &[
            ("steps", Some(s.steps as f64), ""),
            ("min separation between robots", s.min_separation, "m"),
            ("wall time", Some(s.wall_time_s), "s"),
        ],
    ));
    out.push_str("</div>\n");
    let list = s
        .per_follower
        .as_ref()
        .filter(|per| per.len() <= PER_FOLLOWER_LIST_UP_TO);
    if list.is_none()
        && let Some(d) = FollowerDistribution::of_summary(s)
    {
        out.push_str(&distribution_table(&d, run.followers));
    }
    if let Some(per) = list {
        out.push_str(
            "<div class=\"wide\"><table class=\"metrics\" id=\"metrics-followers\">\n\
             <caption>Per follower</caption>\n<thead><tr><th>follower</th>",
        );
        for (name, unit) in [
            ("final\u{a0}ρᵢ", "m"),
            ("final |θᵢ\u{a0}−\u{a0}θ₀|", "rad"),
            ("final estimation error", "m"),
            ("peak linear accel.", "m/s²"),
            ("peak angular accel.", "rad/s²"),
            ("initial\u{a0}v", "m/s"),
            ("initial\u{a0}ω", "rad/s"),
            ("max\u{a0}|v|", "m/s"),
            ("max\u{a0}|ω|", "rad/s"),
        ] {
            let _ = write!(
                out,
                "<th class=\"num\">{}<br><span class=\"unit\">{}</span></th>",
                escape(name),
                escape(unit)
            );
        }
        out.push_str("</tr></thead>\n<tbody>\n");
        for f in per {
            let _ = write!(
                out,
                "<tr><th scope=\"row\"><span class=\"swatch\" style=\"background:{}\"></span>{}</th>",
                robot_color(Robot::numbered(f.id)),
                f.id
            );
            for v in [
                f.final_position_error,
                f.final_heading_error,
                f.final_estimation_error,
                f.peak_linear_accel,
                f.peak_angular_accel,
                f.initial_v,
                f.initial_omega,
                f.max_abs_v,
                f.max_abs_omega,
            ] {
                out.push_str(&value_cell(Some(v), "–"));
            }
            out.push_str("</tr>\n");
        }
        out.push_str("</tbody>\n</table></div>\n");
    }
    if let Some(limits) = &s.limits {
        out.push_str(&limits_table(limits));
    }
    if let Some(safety) = &s.safety {
        out.push_str(&safety_table(safety, run.scenario.safety.as_ref()));
    }
    out
}

/// What the safety filter did (`summary.json`'s `safety`), in words: the
/// distance it keeps between centres and the smallest there was, the
/// clearances to the obstacles (described from the scenario's `spec`) and
/// walls, the violations, how often it changed a command or found none, how
/// long it held robots back, and the margins it worked with.
fn safety_table(safety: &SafetySummary, spec: Option<&SafetySpec>) -> String {
    let d = format_value(safety.distance);
    let caption = match safety.violations {
        0 => format!("Safety (no two robot centres ever closer than {d} m)"),
        1 => format!("Safety (1 step with two robot centres closer than {d} m)"),
        n => format!("Safety ({n} steps with two robot centres closer than {d} m)"),
    };
    let obstacles: Vec<String> = safety
        .min_obstacle_clearance
        .iter()
        .enumerate()
        .map(|(i, _)| {
            let mut name = format!("smallest clearance from a centre to obstacle {}", i + 1);
            if let Some(o) = spec.and_then(|s| s.obstacles.get(i)) {
                let _ = write!(
                    name,
                    " (at ({}, {}), radius {} m)",
                    format_value(o.center[0]),
                    format_value(o.center[1]),
                    format_value(o.radius)
                );
            }
            name
        })
        .collect();
    let count = |n: u64| Some(n as f64);
    let mut rows: Vec<(&str, Option<f64>, &str, &str)> = vec![
        (
            "distance the filter keeps between robot centres d",
            Some(safety.distance),
            "m",
            "–",
        ),
        (
            if spec.is_some_and(|s| s.sensing_radius.is_some()) {
                "smallest distance between two robot centres (within sensing range)"
            } else {
                "smallest distance between two robot centres"
            },
            safety.min_distance,
            "m",
            "no two robots within sensing range",
        ),
        (
            "violations: steps with two centres closer than d",
            count(safety.violations),
            "steps",
            "–",
        ),
    ];
    for (name, &clearance) in obstacles.iter().zip(&safety.min_obstacle_clearance) {
        rows.push((name, Some(clearance), "m", "–"));
    }
    if safety.min_boundary_clearance.is_some() {
        rows.push((
            "smallest clearance from a centre to the arena's walls",
            safety.min_boundary_clearance,
            "m",
            "–",
        ));
    }
    rows.extend([
        (
            "commands the filter changed",
            count(safety.changed),
            "robot-samples",
            "–",
        ),
        (
            "no safe command (the robot braked)",
            count(safety.infeasible),
            "robot-samples",
            "–",
        ),
        (
            "time robots were held back (all robots)",
            Some(safety.blocked_time),
            "s",
            "–",
        ),
        (
            "longest time one robot was held back",
            Some(safety.max_blocked_time),
            "s",
            "–",
        ),
        (
            "barrier distance between look-ahead points D",
            Some(safety.pair_distance),
            "m",
            "–",
        ),
        (
            "drift of a look-ahead point in one period ε",
            Some(safety.drift),
            "m",
            "–",
        ),
        ("period a command is held T", Some(safety.period), "s", "–"),
    ]);
    format!(
        "<div class=\"wide\">{}</div>\n",
        quantity_table("metrics-safety", &caption, &rows)
    )
}

/// A cell of `text`, with `exact` on hover.
fn text_cell(text: &str, exact: &str) -> String {
    format!(
        "<td class=\"num\" title=\"{}\">{}</td>",
        escape(exact),
        escape(text)
    )
}

/// A fraction as a percentage: `12.5 %`.
fn percent_cell(fraction: f64) -> String {
    text_cell(
        &format!("{} %", format_value(100.0 * fraction)),
        &format!("{fraction:?}"),
    )
}

/// The largest value and its limit: `6.2 / 6.67`; `–` without either.
fn of_limit_cell(largest: Option<f64>, limit: Option<f64>) -> String {
    match (largest, limit) {
        (Some(x), Some(l)) => text_cell(
            &format!("{} / {}", format_value(x), format_value(l)),
            &format!("{x:?} / {l:?}"),
        ),
        (Some(x), None) => value_cell(Some(x), "–"),
        _ => value_cell(None, "–"),
    }
}

/// What the robots' limits did (`summary.json`'s `limits`): per robot with
/// limits, the share of the steps during which a limit acted, its largest
/// wheel speed and wheel torque against their limits; for a team too large to
/// list, the largest of each.
fn limits_table(limits: &LimitsSummary) -> String {
    let with = match limits.robots_with_limits {
        1 => "the robot".to_owned(),
        n => format!("the {n} robots"),
    };
    let mut out = format!(
        "<div class=\"wide\"><table class=\"metrics\" id=\"metrics-limits\">\n\
         <caption>Limits (a limit acted on {} of {with} with limits)</caption>\n\
         <thead><tr><th>robot</th>",
        limits.robots_saturated
    );
    for (name, unit) in [
        ("limit acting", "% of the steps"),
        ("largest wheel speed / limit", "rad/s"),
        ("largest torque / limit", "N·m"),
    ] {
        let _ = write!(
            out,
            "<th class=\"num\">{}<br><span class=\"unit\">{}</span></th>",
            escape(name),
            escape(unit)
        );
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    match &limits.per_robot {
        Some(per) => {
            for r in per {
                out.push_str("<tr><th scope=\"row\">");
                if let Some(k) = robot_number(&r.robot) {
                    let _ = write!(
                        out,
                        "<span class=\"swatch\" style=\"background:{}\"></span>",
                        robot_color(Robot::numbered(k))
                    );
                }
                let _ = write!(out, "{}</th>", escape(&r.robot));
                out.push_str(&percent_cell(r.saturated_fraction));
                out.push_str(&of_limit_cell(r.max_wheel_speed, r.wheel_speed_limit));
                out.push_str(&of_limit_cell(r.max_torque, r.torque_limit));
                out.push_str("</tr>\n");
            }
        }
        None => {
            let _ = write!(
                out,
                "<tr><th scope=\"row\">largest of the {} robots</th>",
                limits.robots_with_limits
            );
            out.push_str(&percent_cell(limits.max_saturated_fraction));
            out.push_str(&value_cell(Some(limits.max_wheel_speed), "–"));
            out.push_str(&value_cell(Some(limits.max_torque), "–"));
            out.push_str("</tr>\n");
        }
    }
    out.push_str("</tbody>\n</table></div>\n");
    out
}

/// The per-follower quantities' distributions: one row per quantity.
fn distribution_table(d: &FollowerDistribution, followers: usize) -> String {
    let mut out = format!(
        "<div class=\"wide\"><table class=\"metrics\" id=\"metrics-follower-distribution\">\n\
         <caption>Per follower: distribution over the {followers} followers</caption>\n\
         <thead><tr><th>quantity</th>"
    );
    for name in ["min", "p50", "p90", "p99", "max"] {
        let _ = write!(out, "<th class=\"num\">{name}</th>");
    }
    out.push_str("<th>unit</th></tr></thead>\n<tbody>\n");
    let rows: [(&str, &Distribution, &str); 9] = [
        ("final ρᵢ", &d.final_position_error, "m"),
        ("final |θᵢ − θ₀|", &d.final_heading_error, "rad"),
        ("final estimation error", &d.final_estimation_error, "m"),
        ("peak linear acceleration", &d.peak_linear_accel, "m/s²"),
        ("peak angular acceleration", &d.peak_angular_accel, "rad/s²"),
        ("initial v", &d.initial_v, "m/s"),
        ("initial ω", &d.initial_omega, "rad/s"),
        ("max |v|", &d.max_abs_v, "m/s"),
        ("max |ω|", &d.max_abs_omega, "rad/s"),
    ];
    for (name, q, unit) in rows {
        let _ = write!(out, "<tr><th scope=\"row\">{}</th>", escape(name));
        for v in [q.min, q.p50, q.p90, q.p99, q.max] {
            out.push_str(&value_cell(Some(v), "–"));
        }
        let _ = writeln!(out, "<td class=\"unit\">{}</td></tr>", escape(unit));
    }
    out.push_str(
        "</tbody>\n</table>\n<p class=\"note\">Nearest-rank percentiles: pN is the \
                  value of rank ⌈N/100 · n⌉ in increasing order.</p></div>\n",
    );
    out
}

/// The comparison table as HTML: metrics as row headers, one column per run.
pub(super) fn table_html(table: &Table) -> String {
    let mut out = String::from(
        "<div class=\"wide\"><table class=\"metrics comparison\">\n<thead><tr><th>metric</th><th>unit</th>",
    );
    for run in &table.runs {
        let _ = write!(out, "<th class=\"num\">{}</th>", escape(run));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in &table.rows {
        let _ = write!(
            out,
            "<tr><th scope=\"row\">{}</th><td>{}</td>",
            escape(row.metric),
            escape(row.unit)
        );
        for (shown, exact) in row.shown.iter().zip(&row.exact) {
            let _ = write!(
                out,
                "<td class=\"num\" title=\"{}\">{}</td>",
                escape(exact),
                escape(shown)
            );
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table></div>\n");
    out
}
