//! The animated replay: its section of the page (canvas and controls), the
//! run data it plays, as JSON, and its script.
//!
//! A run with a safety filter (`[safety]`) adds to its data a `safety` object
//! (the distance `d` between centres, its half, the arena, the obstacles and
//! the points the view must hold), and the page's script gets the drawing of
//! it patched in ([`script`]): the obstacles, their keep-out rings and the
//! arena under the paths, and each robot's safety disc of radius `d/2`, edged
//! red while it overlaps another's. Without one, data and script are as they
//! were.

use super::html::escape;
use crate::data::{Frame, RunData};
use crate::palette::{FOLLOWER_COLORS, LEADER_COLOR, REFERENCE_COLOR};
use formation::control::safety::filter::SafetySpec;
use serde_json::{Value, json};
use std::borrow::Cow;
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
/// aggregate run, which has no links); with a safety filter, its `safety`
/// object ([`safety_json`]).
fn run_json(run: &RunData) -> Value {
    let mut value = frames_json(run);
    if let Some(spec) = &run.scenario.safety {
        value["safety"] = safety_json(spec);
    }
    value
}

/// [`run_json`] without the safety filter.
fn frames_json(run: &RunData) -> Value {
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

/// A run's `safety` object: `distance` (`d`, m), `radius` (`d/2`), `boundary`
/// (`[x_min, x_max, y_min, y_max]` or `null`), `obstacles` (`[x, y, r]` each)
/// and `extent`, flat `[x, y, …]` points the view must hold (the corners of
/// the arena and of each obstacle's keep-out ring).
fn safety_json(spec: &SafetySpec) -> Value {
    let half = 0.5 * spec.distance;
    let mut extent: Vec<Value> = Vec::new();
    let mut corners = |[x0, x1, y0, y1]: [f64; 4]| {
        extent.extend([x0, y0, x1, y1].map(r4));
    };
    for o in &spec.obstacles {
        let r = o.radius + half;
        let [x, y] = o.center;
        corners([x - r, x + r, y - r, y + r]);
    }
    if let Some(b) = spec.boundary {
        corners(b);
    }
    json!({
        "distance": r4(spec.distance),
        "radius": r4(half),
        "boundary": spec.boundary.map(|b| b.map(r4)),
        "obstacles": spec
            .obstacles
            .iter()
            .map(|o| [o.center[0], o.center[1], o.radius].map(r4))
            .collect::<Vec<_>>(),
        "extent": extent,
    })
}

/// The script's lines the safety drawing is patched in at: `(anchor, text,
/// before)`, the text going before the anchor or after it. Each anchor occurs
/// once in the script.
const SAFETY_PATCHES: [(&str, &str, bool); 5] = [
    (
        "    run.formationPoints.forEach(function (p) { add(p, 2); });\n",
        "    if (run.safety) {\n      add(run.safety.extent, 2);\n    }\n",
        false,
    ),
    ("  function draw() {\n", SAFETY_FUNCTIONS, true),
    ("    drawGrid();\n", "    drawSafetyWorld(run);\n", false),
    (
        "    drawRobot(reference, palette.reference, \"\", 0.8);\n",
        "    drawSafetyDiscs(run, leader, followers);\n",
        true,
    ),
    ("    item(swatch(\"trail\"), ", SAFETY_LEGEND, true),
];

/// The drawing of a run's `safety` object, in the script's scope.
const SAFETY_FUNCTIONS: &str = r##"  const OBSTACLE_COLOR = "#5a5a5a";
  const OBSTACLE_FILL = "rgba(90, 90, 90, 0.35)";
  const WALL_COLOR = "#282828";
  const VIOLATION_COLOR = "#d62728";

  /* The safety filter's world, under the paths: each obstacle filled, ringed
   * dashed where no robot centre may go (its radius + d/2), and the arena's
   * walls with, dashed, the line d/2 inside them. */
  function drawSafetyWorld(run) {
    const s = run.safety;
    if (!s) {
      return;
    }
    const scale = state.view.scale;
    const b = s.boundary;
    ctx.save();
    ctx.lineWidth = 1;
    s.obstacles.forEach(function (o) {
      ctx.beginPath();
      ctx.arc(sx(o[0]), sy(o[1]), Math.max(o[2] * scale, 1), 0, 2 * Math.PI);
      ctx.fillStyle = OBSTACLE_FILL;
      ctx.fill();
      ctx.strokeStyle = OBSTACLE_COLOR;
      ctx.stroke();
    });
    if (b) {
      ctx.lineWidth = 2;
      ctx.strokeStyle = WALL_COLOR;
      ctx.strokeRect(sx(b[0]), sy(b[3]), (b[1] - b[0]) * scale, (b[3] - b[2]) * scale);
    }
    ctx.setLineDash([5, 4]);
    ctx.lineWidth = 1;
    ctx.strokeStyle = OBSTACLE_COLOR;
    ctx.beginPath();
    s.obstacles.forEach(function (o) {
      const r = (o[2] + s.radius) * scale;
      ctx.moveTo(sx(o[0]) + r, sy(o[1]));
      ctx.arc(sx(o[0]), sy(o[1]), r, 0, 2 * Math.PI);
    });
    if (b && b[1] - b[0] > 2 * s.radius && b[3] - b[2] > 2 * s.radius) {
      const h = s.radius;
      ctx.rect(sx(b[0] + h), sy(b[3] - h), (b[1] - b[0] - 2 * h) * scale, (b[3] - b[2] - 2 * h) * scale);
    }
    ctx.stroke();
    ctx.restore();
  }

  /* Each robot's safety disc (radius d/2 around its centre), edged red while
   * it overlaps another's: two centres closer than d. */
  function drawSafetyDiscs(run, leader, followers) {
    const s = run.safety;
    if (!s) {
      return;
    }
    const robots = [leader].concat(followers);
    const r = Math.max(s.radius * state.view.scale, 1);
    const d2 = s.distance * s.distance;
    ctx.save();
    robots.forEach(function (p, i) {
      if (!Number.isFinite(p[0]) || !Number.isFinite(p[1])) {
        return;
      }
      let close = false;
      for (let j = 0; j < robots.length && !close; j++) {
        if (j !== i) {
          const dx = robots[j][0] - p[0];
          const dy = robots[j][1] - p[1];
          close = dx * dx + dy * dy < d2;
        }
      }
      const color = i === 0 ? palette.leader : robotColor(run, i - 1);
      ctx.beginPath();
      ctx.arc(sx(p[0]), sy(p[1]), r, 0, 2 * Math.PI);
      ctx.globalAlpha = 0.12;
      ctx.fillStyle = color;
      ctx.fill();
      ctx.globalAlpha = 0.9;
      ctx.lineWidth = close ? 2 : 1;
      ctx.strokeStyle = close ? VIOLATION_COLOR : color;
      ctx.stroke();
    });
    ctx.restore();
  }

"##;

/// The legend entries of a run's `safety` object.
const SAFETY_LEGEND: &str = r##"    if (run.safety) {
      const disc = swatch("ring", "#777");
      disc.style.background = "rgba(119, 119, 119, 0.15)";
      item(disc, "safety disc (d/2 = " + run.safety.radius + " m; red: centres closer than d)");
      if (run.safety.obstacles.length) {
        const obstacle = swatch("ring", OBSTACLE_COLOR);
        obstacle.style.background = OBSTACLE_FILL;
        item(obstacle, "obstacle");
      }
      if (run.safety.boundary) {
        const wall = swatch("ring", WALL_COLOR);
        wall.style.borderRadius = "0";
        item(wall, "arena boundary");
      }
      if (run.safety.obstacles.length || run.safety.boundary) {
        item(swatch("dash"), "keep-out of robot centres (d/2)");
      }
    }
"##;

/// The replay's script for `runs`: `base` (the page's `replay.js`) as it is
/// when no run has a safety filter, else with the drawing of the runs'
/// `safety` objects patched in ([`SAFETY_PATCHES`]). An anchor missing from
/// `base` leaves the script unpatched (the tests check that none is).
pub(super) fn script<'a>(base: &'a str, runs: &[RunData]) -> Cow<'a, str> {
    if runs.iter().all(|r| r.scenario.safety.is_none()) {
        return Cow::Borrowed(base);
    }
    let mut out = base.to_owned();
    for (anchor, text, before) in SAFETY_PATCHES {
        if out.matches(anchor).count() != 1 {
            return Cow::Borrowed(base);
        }
        let at = out.find(anchor).unwrap_or_default() + if before { 0 } else { anchor.len() };
        out.insert_str(at, text);
    }
    Cow::Owned(out)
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

#[cfg(test)]
mod tests {
    use super::SAFETY_PATCHES;

    #[test]
    fn every_safety_patch_has_its_anchor_once_in_the_script() {
        let script = include_str!("../../assets/replay.js");
        for (anchor, _, _) in SAFETY_PATCHES {
            assert_eq!(script.matches(anchor).count(), 1, "{anchor:?}");
        }
    }
}
