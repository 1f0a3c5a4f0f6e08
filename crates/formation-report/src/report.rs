//! Self-contained HTML reports: one file with everything inline (CSS, script,
//! figures as inline SVG, the run data as JSON), which works opened from disk
//! and fetches nothing.
//!
//! A page has a header (the scenario's name, description and time grid), the
//! summary metrics as tables, an animated replay of the run on a `<canvas>`, the
//! figures, and the scenario file. The replay's controls have stable ids:
//! `play` (play/pause), `speed` (0.25× to 16× of simulated time),
//! `time-slider` (scrubbing, also while paused), `time-display`
//! (`t = 12.35 s`), `replay-canvas`, `legend` and, in a comparison, `run-select`.
//! The data sits in `<script type="application/json" id="run-data">` as
//! `{"palette": {...}, "runs": [...]}`; the script exposes
//! `window.formationReplay = { time(), robotPositions(), playing() }`.
//!
//! Colours follow [`REFERENCE_COLOR`], [`LEADER_COLOR`] and [`FOLLOWER_COLORS`].

use crate::compare::Table;
use crate::data::{Frame, RunData};
use formation::dynamics::integrator::Method;
use formation::metrics::Summary;
use formation::metrics::distribution::Distribution;
use formation::metrics::summary::{FollowerDistribution, PER_FOLLOWER_LIST_UP_TO};
use serde_json::{Value, json};
use std::fmt::Write as _;

const CSS: &str = include_str!("../assets/report.css");
const SCRIPT: &str = include_str!("../assets/replay.js");

/// The virtual reference robot's colour.
pub const REFERENCE_COLOR: &str = "#505050";
/// The leader's colour.
pub const LEADER_COLOR: &str = "#d62728";
/// The followers' colours, in order, cycling after the last: the Tableau 10
/// palette without its red and grey (which mark the leader and the reference), in
/// the order the figures use.
pub const FOLLOWER_COLORS: [&str; 8] = [
    "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf", "#e377c2", "#bcbd22",
];

/// Follower `i`'s colour (0-based).
pub fn follower_color(i: usize) -> &'static str {
    FOLLOWER_COLORS[i % FOLLOWER_COLORS.len()]
}

/// The speeds offered by the replay, relative to simulated time.
const SPEEDS: [f64; 7] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0];

/// The report of one run: one self-contained HTML page.
///
/// `figures` are `(title, svg)` pairs, shown in order, each under its title; the
/// SVG text is inlined as given, without a leading `<?xml …?>` declaration.
pub fn run_report(run: &RunData, figures: &[(&str, &str)]) -> String {
    let mut body = String::new();
    body.push_str("<header class=\"page-header\">\n<p class=\"kicker\">formation run report</p>\n");
    let _ = writeln!(body, "<h1 id=\"run-name\">{}</h1>", escape(&run.name));
    if let Some(d) = &run.scenario.description {
        let _ = writeln!(body, "<p class=\"description\">{}</p>", escape(d));
    }
    body.push_str(&facts(run));
    body.push_str("</header>\n");
    body.push_str(&toc(&[
        ("replay", "Replay"),
        ("metrics", "Metrics"),
        ("figures", "Figures"),
        ("scenario", "Scenario"),
    ]));
    body.push_str("<main>\n");
    body.push_str(&replay_section(std::slice::from_ref(run)));
    body.push_str("<section id=\"metrics\" class=\"card\">\n<h2>Metrics</h2>\n");
    body.push_str(&summary_tables(run));
    body.push_str("</section>\n");
    body.push_str(&figures_section(figures));
    body.push_str("<section id=\"scenario\" class=\"card\">\n<h2>Scenario</h2>\n");
    let _ = writeln!(
        body,
        "<pre class=\"toml\" id=\"scenario-toml\">{}</pre>",
        escape(&run.scenario_toml)
    );
    body.push_str("</section>\n</main>\n");
    page(
        &format!("{} — formation report", run.name),
        &body,
        std::slice::from_ref(run),
    )
}

/// The report of a comparison: the metrics table of the runs side by side, the
/// comparison figures, and a replay per run (chosen with a run selector,
/// `id="run-select"`), followed by each run's scenario file.
pub fn comparison_report(runs: &[RunData], table: &Table, figures: &[(&str, &str)]) -> String {
    let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    let mut body = String::new();
    body.push_str(
        "<header class=\"page-header\">\n<p class=\"kicker\">formation comparison report</p>\n",
    );
    let _ = writeln!(
        body,
        "<h1 id=\"run-name\">{}</h1>",
        escape(&names.join(" vs "))
    );
    body.push_str("<ul class=\"run-list\">\n");
    for run in runs {
        let _ = write!(body, "<li><strong>{}</strong>", escape(&run.name));
        if let Some(d) = &run.scenario.description {
            let _ = write!(body, " — {}", escape(d));
        }
        let _ = writeln!(
            body,
            " <span class=\"muted\">({} s, dt = {} s, {} follower{}, {})</span></li>",
            run.summary.duration,
            run.summary.dt,
            run.followers,
            if run.followers == 1 { "" } else { "s" },
            mode(run)
        );
    }
    body.push_str("</ul>\n</header>\n");
    body.push_str(&toc(&[
        ("metrics", "Metrics"),
        ("figures", "Figures"),
        ("replay", "Replay"),
        ("scenario", "Scenarios"),
    ]));
    body.push_str("<main>\n<section id=\"metrics\" class=\"card\">\n<h2>Metrics</h2>\n");
    body.push_str(&table_html(table));
    body.push_str("</section>\n");
    body.push_str(&figures_section(figures));
    body.push_str(&replay_section(runs));
    body.push_str("<section id=\"scenario\" class=\"card\">\n<h2>Scenarios</h2>\n");
    for run in runs {
        let _ = writeln!(
            body,
            "<details><summary>{}</summary>\n<pre class=\"toml\">{}</pre></details>",
            escape(&run.name),
            escape(&run.scenario_toml)
        );
    }
    body.push_str("</section>\n</main>\n");
    page(
        &format!("{} — formation comparison", names.join(" vs ")),
        &body,
        runs,
    )
}

/// A metric as the report shows it: whole numbers and numbers of at most 4
/// significant digits as they are,
/// others with 4 significant digits, in scientific notation below 1e-3 and from
/// 1e6.
pub fn format_value(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    // No "-0".
    let x = x + 0.0;
    let plain = format!("{x}");
    if x == x.trunc() && x.abs() < 1e9 {
        return plain;
    }
    if x.abs() < 1e-3 || x.abs() >= 1e6 {
        return format!("{x:.3e}");
    }
    let significant = plain
        .trim_start_matches(['-', '0', '.'])
        .replace('.', "")
        .len();
    if significant <= 4 {
        return plain;
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    format!("{x:.digits$}")
}

/// `text` with `&`, `<`, `>`, `"` and `'` escaped, for HTML text and attributes.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 16);
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The whole page around `body`.
fn page(title: &str, body: &str, runs: &[RunData]) -> String {
    let data = script_json(&data_json(runs));
    let mut out = String::with_capacity(body.len() + data.len() + CSS.len() + SCRIPT.len() + 1024);
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    // Nothing may be fetched: the page is complete as it is.
    out.push_str(
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         style-src 'unsafe-inline'; script-src 'unsafe-inline'; img-src data:\">\n",
    );
    out.push_str("<link rel=\"icon\" href=\"data:,\">\n");
    let _ = writeln!(out, "<title>{}</title>", escape(title));
    let _ = writeln!(out, "<style>\n{CSS}</style>\n</head>\n<body>");
    out.push_str(body);
    let _ = writeln!(
        out,
        "<footer>Generated by formation-report {}. This page is self-contained: it needs no network.</footer>",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        out,
        "<script type=\"application/json\" id=\"run-data\">{data}</script>"
    );
    let _ = writeln!(out, "<script>\n{SCRIPT}</script>\n</body>\n</html>");
    out
}

/// JSON text that cannot end, or change the parsing of, the `<script>` element
/// holding it: `</` becomes `<\/`, any other `<` becomes `\u003c` (a `<` can only
/// be inside a JSON string, where both mean `<`).
fn script_json(value: &Value) -> String {
    let text = value.to_string();
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, chars.peek()) {
            ('<', Some('/')) => out.push_str("<\\"),
            ('<', _) => out.push_str("\\u003c"),
            (c, _) => out.push(c),
        }
    }
    out
}

fn toc(entries: &[(&str, &str)]) -> String {
    let mut out = String::from("<nav class=\"toc\">");
    for (id, label) in entries {
        let _ = write!(out, "<a href=\"#{id}\">{label}</a>");
    }
    out.push_str("</nav>\n");
    out
}

fn mode(run: &RunData) -> &'static str {
    match (run.followers, run.global) {
        (0, _) => "leader only",
        (_, true) => "global information",
        (_, false) => "distributed estimator",
    }
}

/// The communication graph in words, 1-based: `leader → 1; 1–2, 2–3`; for
/// an aggregate run only how many hear the leader and how many links there are.
fn graph_text(run: &RunData) -> String {
    if run.links.is_empty() && run.hears_leader.is_empty() {
        return "none".to_owned();
    }
    if run.is_aggregate() {
        let plural = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
        return format!(
            "{} hearing the leader; {}",
            plural(run.hears_leader.len(), "follower"),
            plural(run.links.len(), "link")
        );
    }
    let hears: Vec<String> = run
        .hears_leader
        .iter()
        .map(|i| (i + 1).to_string())
        .collect();
    let links: Vec<String> = run
        .links
        .iter()
        .map(|(i, j)| format!("{}–{}", i + 1, j + 1))
        .collect();
    let mut out = format!("leader → {}", hears.join(", "));
    if !links.is_empty() {
        let _ = write!(out, "; {}", links.join(", "));
    }
    out
}

/// The header's facts about the run.
fn facts(run: &RunData) -> String {
    let s = &run.scenario;
    let integrator = match s.integrator {
        Method::Rk4 => "RK4",
        Method::Euler => "Euler",
    };
    let mut rows = vec![
        ("duration", format!("{} s", s.duration)),
        ("dt", format!("{} s", s.dt)),
        ("sample", format!("{} s", s.sample)),
        ("steps", run.summary.steps.to_string()),
        ("integrator", integrator.to_owned()),
        ("followers", run.followers.to_string()),
        ("mode", mode(run).to_owned()),
    ];
    if run.followers > 0 && !run.global {
        rows.push(("communication", graph_text(run)));
    }
    if run.is_aggregate() && run.followers > 0 {
        let written = if run.follower_ids.is_empty() {
            "no follower".to_owned()
        } else {
            let ids: Vec<String> = run.follower_ids.iter().map(usize::to_string).collect();
            format!("followers {}", ids.join(", "))
        };
        rows.push(("time series", format!("team statistics, {written} in full")));
    }
    let mut out = String::from("<dl class=\"facts\">\n");
    for (k, v) in rows {
        let _ = writeln!(
            out,
            "<div><dt>{}</dt><dd id=\"fact-{}\">{}</dd></div>",
            k,
            k,
            escape(&v)
        );
    }
    out.push_str("</dl>\n");
    out
}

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

/// A table of `(quantity, value, unit)` rows.
fn metric_table(id: &str, caption: &str, rows: &[(&str, Option<f64>, &str)]) -> String {
    let mut out = format!(
        "<table class=\"metrics\" id=\"{id}\">\n<caption>{}</caption>\n\
         <thead><tr><th>quantity</th><th class=\"num\">value</th><th>unit</th></tr></thead>\n<tbody>\n",
        escape(caption)
    );
    for (name, value, unit) in rows {
        let _ = writeln!(
            out,
            "<tr><th scope=\"row\">{}</th>{}<td class=\"unit\">{}</td></tr>",
            escape(name),
            value_cell(*value, "not settled"),
            escape(unit)
        );
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

fn summary_tables(run: &RunData) -> String {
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
                follower_color(f.id.saturating_sub(1)),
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

/// `svg` without a leading XML declaration or doctype.
fn inline_svg(svg: &str) -> &str {
    let mut s = svg.trim_start();
    loop {
        let skip = if s.starts_with("<?xml") {
            s.find("?>").map(|i| i + 2)
        } else if s.starts_with("<!DOCTYPE") || s.starts_with("<!doctype") {
            s.find('>').map(|i| i + 1)
        } else {
            None
        };
        match skip {
            Some(i) => s = s[i..].trim_start(),
            None => return s,
        }
    }
}

fn figures_section(figures: &[(&str, &str)]) -> String {
    let mut out = String::from("<section id=\"figures\" class=\"card\">\n<h2>Figures</h2>\n");
    if figures.is_empty() {
        out.push_str("<p class=\"note\">No figures.</p>\n");
    }
    out.push_str("<div class=\"figures\">\n");
    for (k, (title, svg)) in figures.iter().enumerate() {
        let _ = writeln!(
            out,
            "<figure class=\"figure\" id=\"figure-{}\">\n<h3>{}</h3>\n<div class=\"svg\">{}</div>\n</figure>",
            k + 1,
            escape(title),
            inline_svg(svg)
        );
    }
    out.push_str("</div>\n</section>\n");
    out
}

fn replay_section(runs: &[RunData]) -> String {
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
        "mode": mode(run),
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

fn data_json(runs: &[RunData]) -> Value {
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

/// The comparison table as HTML: metrics as row headers, one column per run.
fn table_html(table: &Table) -> String {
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

#[cfg(test)]
mod tests {
    use super::{escape, format_value, inline_svg, script_json};
    use serde_json::json;

    #[test]
    fn values_keep_four_significant_digits() {
        assert_eq!(format_value(3.0), "3");
        assert_eq!(format_value(0.145790), "0.1458");
        assert_eq!(format_value(52.68342), "52.68");
        assert_eq!(format_value(8.03e-13), "8.030e-13");
        assert_eq!(format_value(0.001), "0.001");
        assert_eq!(format_value(-2.5), "-2.5");
        assert_eq!(format_value(7.0600000000000005), "7.060");
        assert_eq!(format_value(-0.0), "0");
    }

    #[test]
    fn text_and_json_cannot_break_out() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        let s = script_json(&json!({"a": "</script><!--"}));
        assert!(!s.contains("</") && !s.contains("<!--"), "{s}");
        let back: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(back["a"], "</script><!--");
    }

    #[test]
    fn svg_declarations_are_dropped() {
        assert_eq!(
            inline_svg("<?xml version=\"1.0\"?>\n<!DOCTYPE svg>\n<svg/>"),
            "<svg/>"
        );
        assert_eq!(inline_svg("<svg/>"), "<svg/>");
    }
}
