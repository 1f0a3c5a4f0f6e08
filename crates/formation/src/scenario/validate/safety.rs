//! `[safety]`: the safety filter's section (docs/scenario-format.md §3;
//! docs/method.md §14), its values, then what it asks of the whole team.

use super::checker::{Checker, Rule, item};
use crate::control::safety::filter::{Obstacle, SafetySpec};
use crate::control::safety::neighbourhood::Neighbourhood;
use crate::model::robot::Robot;
use crate::scenario::Scenario;
use crate::scenario::raw::{FilterName, RawSafety};
use toml::Spanned;

/// `γ` when `safety.gamma` is not given (the Robotarium's barrier gain).
pub const DEFAULT_GAMMA: f64 = 100.0;
/// `l` when `safety.lookahead` is not given, m (the Robotarium's projection
/// distance).
pub const DEFAULT_LOOKAHEAD: f64 = 0.05;

/// The section's own values: positive and finite, a non-empty arena, obstacles
/// with positive radii inside it.
pub(super) fn section(c: &mut Checker, raw: &Spanned<RawSafety>) -> Option<SafetySpec> {
    let s = raw.get_ref();
    // The control barrier function filter is the only one.
    let FilterName::Cbf = s.filter;
    let distance = c.real("safety.distance", &s.distance, Rule::Positive);
    let gamma = c.real_or(
        "safety.gamma",
        s.gamma.as_ref(),
        Rule::Positive,
        DEFAULT_GAMMA,
    );
    let lookahead = c.real_or(
        "safety.lookahead",
        s.lookahead.as_ref(),
        Rule::Positive,
        DEFAULT_LOOKAHEAD,
    );
    let sensing_radius = match &s.sensing_radius {
        Some(r) => Some(c.real("safety.sensing_radius", r, Rule::Positive)?),
        None => None,
    };
    let boundary = match &s.boundary {
        Some(b) => {
            let [x0, x1, y0, y1] = c.array::<4>("safety.boundary", b, Rule::Finite)?;
            if !(x0 < x1 && y0 < y1) {
                c.push(
                    "safety.boundary",
                    Some(b.span()),
                    format!(
                        "the arena [x_min, x_max, y_min, y_max] is empty: [{x0}, {x1}, {y0}, {y1}]"
                    ),
                );
                return None;
            }
            Some([x0, x1, y0, y1])
        }
        None => None,
    };
    let obstacles: Vec<Option<Obstacle>> = s
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let key = item("safety.obstacles", i);
            let center = c.array::<2>(&format!("{key}.center"), &o.get_ref().center, Rule::Finite);
            let radius = c.real(&format!("{key}.radius"), &o.get_ref().radius, Rule::Positive);
            let (center, radius) = (center?, radius?);
            if let Some([x0, x1, y0, y1]) = boundary
                && !(x0 <= center[0] - radius
                    && center[0] + radius <= x1
                    && y0 <= center[1] - radius
                    && center[1] + radius <= y1)
            {
                c.push(
                    key,
                    Some(o.span()),
                    format!(
                        "the obstacle at ({}, {}) of radius {radius} m is not inside the arena safety.boundary",
                        center[0], center[1]
                    ),
                );
                return None;
            }
            Some(Obstacle { center, radius })
        })
        .collect();
    Some(SafetySpec {
        distance: distance?,
        gamma: gamma?,
        lookahead: lookahead?,
        sensing_radius,
        boundary,
        obstacles: obstacles.into_iter().collect::<Option<_>>()?,
    })
}

/// What the section asks of the valid scenario `s`: every robot's speed and
/// turn rate bounded (the filter's margin rests on them), a sensing radius long
/// enough that no robot beyond it can breach the barrier within a period, and
/// no robot starting closer than `distance` to another, or to an obstacle's
/// edge or a wall than `distance/2`. A start inside the margins the guarantee
/// needs but outside `distance` is a warning.
pub(super) fn team(c: &mut Checker, s: &Scenario, span: std::ops::Range<usize>) {
    let Some(spec) = &s.safety else { return };
    let name = |k: usize| Robot::numbered(k).to_string();
    for (k, body) in s.bodies().enumerate() {
        if body.speed_cap().is_none() || body.turn_cap().is_none() {
            c.push(
                "safety",
                Some(span),
                format!(
                    "the filter's guarantee needs every robot's |v| and |ω| bounded, and {}'s body bounds {}: give [robot] (or its robot = {{…}}) max_speed and max_turn_rate, or wheels",
                    name(k),
                    if body.speed_cap().is_none() { "no |v|" } else { "no |ω|" }
                ),
            );
            return;
        }
    }
    let Some(filter) = s.safety_filter() else {
        return;
    };
    let caps = s.speed_caps();
    let shortest = filter.shortest_sensing_radius(caps);
    if let Some(r) = spec.sensing_radius
        && r < shortest
    {
        c.push(
            "safety.sensing_radius",
            Some(span.clone()),
            format!(
                "{r} m is too short: two robots beyond it can close the {:.4} m barrier distance within one {} s period; it must be at least {shortest:.4} m",
                filter.pair_distance(),
                filter.period()
            ),
        );
    }
    let poses: Vec<_> = std::iter::once(s.leader.pose)
        .chain(s.followers.iter().map(|f| f.pose))
        .collect();
    // The starts the guarantee covers: look-ahead points D − 2ε apart, R − ε
    // off obstacles and walls (docs/method.md §14.2).
    let d = spec.distance;
    let pair_start = filter.pair_distance() - 2.0 * filter.drift();
    let clearance_start = filter.clearance() - filter.drift();
    let mut centres = Neighbourhood::default();
    centres.rebuild(
        poses.iter().map(|p| [p.x, p.y]),
        Some(pair_start + 2.0 * spec.lookahead),
    );
    let mut close = 0;
    for a in 0..poses.len() {
        centres.for_each_within(a, |b, d2| {
            if b <= a {
                return;
            }
            let apart = d2.sqrt();
            let (pa, pb) = (filter.point(&poses[a]), filter.point(&poses[b]));
            let points = (pa[0] - pb[0]).hypot(pa[1] - pb[1]);
            if apart < d {
                close += 1;
                if close <= 5 {
                    c.push(
                        "safety.distance",
                        Some(span.clone()),
                        format!(
                            "{} and {} start {apart:.4} m apart, closer than the {d} m the filter keeps",
                            name(a),
                            name(b)
                        ),
                    );
                }
            } else if points < pair_start {
                c.warnings.push(format!(
                    "{} and {} start with look-ahead points {points:.4} m apart, inside the {pair_start:.4} m from which the filter guarantees {d} m between centres (docs/method.md §14.2)",
                    name(a),
                    name(b)
                ));
            }
        });
    }
    if close > 5 {
        c.push(
            "safety.distance",
            Some(span.clone()),
            format!("… and {} more pairs closer than {d} m", close - 5),
        );
    }
    for (k, pose) in poses.iter().enumerate() {
        for (i, o) in spec.obstacles.iter().enumerate() {
            let edge = (pose.x - o.center[0]).hypot(pose.y - o.center[1]) - o.radius;
            let p = filter.point(pose);
            let point_edge = (p[0] - o.center[0]).hypot(p[1] - o.center[1]) - o.radius;
            if edge < 0.5 * d {
                c.push(
                    item("safety.obstacles", i),
                    Some(span.clone()),
                    format!(
                        "{} starts {edge:.4} m from the obstacle's edge, closer than distance/2 = {} m",
                        name(k),
                        0.5 * d
                    ),
                );
            } else if point_edge < clearance_start {
                c.warnings.push(format!(
                    "{} starts with its look-ahead point {point_edge:.4} m off obstacle {}'s edge, inside the {clearance_start:.4} m the guarantee starts from",
                    name(k),
                    i + 1
                ));
            }
        }
        if let Some([x0, x1, y0, y1]) = spec.boundary {
            let wall = (pose.x - x0)
                .min(x1 - pose.x)
                .min(pose.y - y0)
                .min(y1 - pose.y);
            let p = filter.point(pose);
            let point_wall = (p[0] - x0).min(x1 - p[0]).min(p[1] - y0).min(y1 - p[1]);
            if wall < 0.5 * d {
                c.push(
                    "safety.boundary",
                    Some(span.clone()),
                    format!(
                        "{} starts {wall:.4} m from the arena's wall, closer than distance/2 = {} m (or outside it)",
                        name(k),
                        0.5 * d
                    ),
                );
            } else if point_wall < clearance_start {
                c.warnings.push(format!(
                    "{} starts with its look-ahead point {point_wall:.4} m off the arena's wall, inside the {clearance_start:.4} m the guarantee starts from",
                    name(k)
                ));
            }
        }
    }
}
