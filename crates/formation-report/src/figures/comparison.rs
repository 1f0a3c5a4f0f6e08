//! Overlays of several runs, each labelled by its run's name: `E(t)` (the runs
//! with followers), the leader's and every follower's velocities, and the
//! trajectories (with the obstacles and arenas of the runs with a safety
//! filter). Where colours stand for robots, run `k` has its own stroke.

use super::catalogue::{E_DESC, velocity_panels};
use super::model::{Curve, Figure, Panel, ends, log_if_wide, path_points, plane, start_end_legend};
use super::safety::decorate_plane;
use super::style::{
    LEADER, REFERENCE, REFERENCE_STROKE, follower_name, id_color, run_color, run_stroke,
};
use crate::data::{Line, RunData};

/// The overlays of `runs`, without those that apply to none of them.
pub(super) fn comparison_figures(runs: &[RunData]) -> Vec<Figure> {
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

/// Every run's trajectories in one plane (the reference once when all runs share
/// it), over the obstacles and arenas of their safety sections.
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
    let mut panel = plane(curves, markers, start_end_legend(), Vec::new());
    let specs: Vec<_> = runs
        .iter()
        .filter_map(|r| r.scenario.safety.as_ref())
        .collect();
    if !specs.is_empty() {
        decorate_plane(&mut panel, &specs);
    }
    Figure::new("compare_trajectories", title, vec![panel])
}
