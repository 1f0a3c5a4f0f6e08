//! The paper's figures of one run (Figs. 5–18): which figures a run draws, and
//! what each one shows.
//!
//! Every run draws its trajectories with formation snapshots (Figs. 5, 8, 15,
//! 17), the leader's tracking errors and velocities (Figs. 6–7); with
//! followers, their formation errors (Fig. 11), velocities (Fig. 14) and the
//! total formation error `E(t)` (Figs. 16, 18); with a distributed estimator,
//! the followers' estimates of the leader and their errors (Figs. 9–10) and
//! their speed estimates and errors (Figs. 12–13). An aggregate run, which
//! holds only some followers in full, draws their trajectories and velocities
//! and the team's largest and mean errors instead of the per-follower errors and
//! estimates.
//!
//! A run in which some robot's body is not the ideal unicycle also shades, on
//! the velocity figures, the intervals during which a robot's limits acted and
//! dashes its controller's command beside the velocity it moved at; it ends
//! with its wheel speeds against their limits and, with torque-level dynamics,
//! its wheel torques against theirs (`bodies`).

use super::bodies::{body_figures, decorate_velocities};
use super::model::{
    Curve, Figure, Marker, Note, Panel, Shape, ends, log_if_wide, path_points, plane,
    start_end_legend,
};
use super::safety::{decorate_plane, safety_figures};
use super::style::{
    LEADER, LINK, REFERENCE, REFERENCE_STROKE, Stroke, follower_name, id_color, run_color, trimmed,
};
use crate::data::{Line, RunData, RunMode};

/// The figures of `run`, in the order they are drawn and listed.
pub(super) fn run_figures(run: &RunData) -> Vec<Figure> {
    let mode = run.mode();
    let followers = mode != RunMode::LeaderOnly;
    let distributed = mode == RunMode::Distributed;
    let mut figures = vec![
        trajectories(run),
        leader_tracking_errors(run),
        leader_velocities(run),
    ];
    if run.is_aggregate() {
        figures.extend(aggregate_figures(run, followers, distributed));
        figures.extend(body_figures(run));
        figures.extend(safety_figures(run));
        return figures;
    }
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
    figures.extend(body_figures(run));
    figures.extend(safety_figures(run));
    figures
}

/// The figures of an aggregate run after the trajectories and the leader's: the
/// selected followers' commands and the team's statistics.
fn aggregate_figures(run: &RunData, followers: bool, distributed: bool) -> Vec<Figure> {
    let mut figures = Vec::new();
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

/// The robots' paths, with formation snapshots (Figs. 5, 8, 15, 17).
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
    let mut panel = plane(curves, markers, legend, notes);
    if let Some(spec) = &run.scenario.safety {
        decorate_plane(&mut panel, &[spec]);
    }
    Figure::new(
        "trajectories",
        format!("{}: trajectories", run.name),
        vec![panel],
    )
}

/// The leader's position and heading errors against the reference (Fig. 6).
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

/// The leader's velocities over the reference's (Fig. 7).
fn leader_velocities(run: &RunData) -> Figure {
    let mut figure = Figure::new(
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
    );
    decorate_velocities(
        run,
        &mut figure,
        &[0],
        Some(["v₀ command", "ω₀ command"]),
        "limit acting",
    );
    figure
}

/// A linear velocity panel over an angular velocity panel.
pub(super) fn velocity_panels(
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

/// The followers' estimates of the leader's pose (Fig. 9).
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

/// The errors of those estimates (Fig. 10).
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

/// Each follower's distance to its formation point and heading error (Fig. 11).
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

/// The followers' estimates of the leader's speed (Fig. 12).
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

/// The errors of those estimates (Fig. 13).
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

/// The followers' velocities (Fig. 14).
fn follower_velocities(run: &RunData) -> Figure {
    let mut figure = per_follower_figure(
        run,
        "follower_velocities",
        "follower velocities",
        &[
            ("Linear velocity", "vᵢ (m/s)", &run.follower_v),
            ("Angular velocity", "ωᵢ (rad/s)", &run.follower_omega),
        ],
    );
    decorate_velocities(run, &mut figure, &run.follower_ids, None, "limit acting");
    figure
}

/// The y axis of `E(t)`, a sum of distances and angles.
pub(super) const E_DESC: &str = "E (m, rad)";

/// The total formation error `E(t)` (docs/method.md §10; Figs. 16, 18).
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

/// The largest and the mean `ρ_i` over the team (aggregate runs).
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

/// The largest estimation errors over the team (aggregate runs).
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
