//! The animated replay: its section of the page (canvas and controls) and the
//! run data it plays, as JSON.

use super::html::escape;
use crate::data::{Frame, RunData};
use crate::palette::{FOLLOWER_COLORS, LEADER_COLOR, REFERENCE_COLOR};
use serde_json::{Value, json};
use std::fmt::Write as _;

/// The speeds offered by the replay, relative to simulated time.
const SPEEDS: [f64; 7] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0];

/// The replay's section: the canvas, a run selector for several runs, and the
/// controls.
pub(super) fn replay_section(runs: &[RunData]) -> String {
    let mut out = String::from("<section id=\"replay\" class=\"card\">\n<h2>Replay</h2>\n");
    if runs.len() > 1 {
        out.push_str("<label class=\"run-select\">run <select id=\"run-select\">");
        for (k, run) in runs.iter().enumerate() {
            let _ = write!(out, "<option value=\"{k}\">{}</option>", escape(&run.name));
        }
        out.push_str("</select></label>\n");
    }
    let duration = runs.first().map_or(0.0, |r| r.summary.duration);
    out.push_str(
        "<div class=\"stage\"><canvas id=\"replay-canvas\" width=\"960\" height=\"560\" \
         aria-label=\"animated replay of the robots\"></canvas></div>\n<div class=\"controls\">\n\
         <button id=\"play\" type=\"button\" aria-pressed=\"false\">▶ Play</button>\n\
         <label>speed <select id=\"speed\">",
    );
    for s in SPEEDS {
        let _ = write!(
            out,
            "<option value=\"{s}\"{}>{s}×</option>",
            if s == 1.0 { " selected" } else { "" }
        );
    }
    let _ = write!(
        out,
        "</select></label>\n<input id=\"time-slider\" type=\"range\" min=\"0\" max=\"{duration}\" \
         step=\"any\" value=\"0\" aria-label=\"simulated time\">\n\
         <span class=\"clock\"><output id=\"time-display\">t = 0.00 s</output> \
         <span id=\"time-total\" class=\"muted\">/ {duration:.2} s</span></span>\n\
         <label class=\"follow\"><input id=\"follow\" type=\"checkbox\"> follow the leader</label>\n</div>\n"
    );
    out.push_str(
        "<div id=\"legend\" class=\"legend\"></div>\n\
         <noscript><p class=\"note\">The replay needs JavaScript.</p></noscript>\n</section>\n",
    );
    out
}

/// `x` rounded to 4 decimals (0.1 mm, 0.1 mrad, 0.1 ms).
fn r4(x: f64) -> Value {
    if x.is_finite() {
        json!((x * 1e4).round() / 1e4 + 0.0)
    } else {
        Value::Null
    }
}

fn poses(frames: &[Frame], pose: impl Fn(&Frame) -> [f64; 3]) -> Value {
    Value::Array(frames.iter().flat_map(|f| pose(f).map(r4)).collect())
}

/// What the replay needs of a run, compact: per-frame arrays, flat
/// (`[x, y, θ, x, y, θ, …]` for poses, `[x, y, …]` for points), for the
/// followers of `robots` (their numbers from 1; the selected ones of an
/// aggregate run, which has no links).
fn run_json(run: &RunData) -> Value {
    let frames = &run.frames;
    let n = run.follower_ids.len();
    let (links, hears_leader) = if run.is_aggregate() {
        (Vec::new(), Vec::new())
    } else {
        (run.links.clone(), run.hears_leader.clone())
    };
    json!({
        "name": run.name,
        "description": run.scenario.description,
        "duration": run.summary.duration,
        "dt": run.summary.dt,
        "sample": run.scenario.sample,
        "followers": run.followers,
        "robots": run.follower_ids,
        "mode": run.mode().description(),
        "links": links.iter().map(|&(i, j)| [i, j]).collect::<Vec<_>>(),
        "hearsLeader": hears_leader,
        "t": frames.iter().map(|f| r4(f.t)).collect::<Vec<_>>(),
        "reference": poses(frames, |f| [f.reference.x, f.reference.y, f.reference.theta]),
        "leader": poses(frames, |f| [f.leader.x, f.leader.y, f.leader.theta]),
        "followerPoses": (0..n)
            .map(|i| poses(frames, |f| f.followers.get(i).map_or([f64::NAN; 3], |p| [p.x, p.y, p.theta])))
            .collect::<Vec<_>>(),
        "formationPoints": (0..n)
            .map(|i| {
                Value::Array(
                    frames
                        .iter()
                        .flat_map(|f| f.formation_points.get(i).copied().unwrap_or([f64::NAN; 2]).map(r4))
                        .collect(),
                )
            })
            .collect::<Vec<_>>(),
    })
}

/// The data of every run the replay plays, with the palette and the speeds.
pub(super) fn data_json(runs: &[RunData]) -> Value {
    json!({
        "palette": {
            "reference": REFERENCE_COLOR,
            "leader": LEADER_COLOR,
            "followers": FOLLOWER_COLORS,
        },
        "speeds": SPEEDS,
        "runs": runs.iter().map(run_json).collect::<Vec<_>>(),
    })
}
