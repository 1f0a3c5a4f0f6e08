//! The pages: a run's report and a comparison's, each one self-contained HTML
//! file (CSS, script, figures and data inline), and the page of a
//! [`Document`](crate::document::Document) (CSS and figures inline, no script).

use super::html::{escape, inline_svg, script_json};
use super::replay::{data_json, replay_section, script};
use super::tables::{summary_tables, table_html};
use crate::compare::Table;
use crate::data::RunData;
use formation::dynamics::integrator::Method;
use formation::model::robot::Robot;
use std::fmt::Write as _;

const CSS: &str = include_str!("../../assets/report.css");
const SCRIPT: &str = include_str!("../../assets/replay.js");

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
            run.mode().description()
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

/// The whole page around `body`, with the replay's data and script.
fn page(title: &str, body: &str, runs: &[RunData]) -> String {
    let data = script_json(&data_json(runs));
    let mut out = String::with_capacity(body.len() + data.len() + CSS.len() + SCRIPT.len() + 1024);
    head(&mut out, title, true);
    out.push_str(body);
    footer(&mut out);
    let _ = writeln!(
        out,
        "<script type=\"application/json\" id=\"run-data\">{data}</script>"
    );
    let _ = writeln!(
        out,
        "<script>\n{}</script>\n</body>\n</html>",
        script(SCRIPT, runs)
    );
    out
}

/// A page of text and figures around `body` (HTML, escaped by the caller): the
/// same head, stylesheet and footer as a report's, without the replay's data
/// and script; its policy lets no script run.
pub(crate) fn document_page(title: &str, body: &str) -> String {
    let mut out = String::with_capacity(body.len() + CSS.len() + 1024);
    head(&mut out, title, false);
    out.push_str(body);
    footer(&mut out);
    out.push_str("</body>\n</html>\n");
    out
}

/// The page up to and including `<body>`: the content security policy (inline
/// scripts allowed only when `scripts`), the title and the stylesheet.
fn head(out: &mut String, title: &str, scripts: bool) {
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    // Nothing may be fetched: the page is complete as it is.
    let script_src = if scripts {
        " script-src 'unsafe-inline';"
    } else {
        ""
    };
    let _ = writeln!(
        out,
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         style-src 'unsafe-inline';{script_src} img-src data:\">"
    );
    out.push_str("<link rel=\"icon\" href=\"data:,\">\n");
    let _ = writeln!(out, "<title>{}</title>", escape(title));
    let _ = writeln!(out, "<style>\n{CSS}</style>\n</head>\n<body>");
}

/// The footer: which version made the page.
fn footer(out: &mut String) {
    let _ = writeln!(
        out,
        "<footer>Generated by formation-report {}. This page is self-contained: it needs no network.</footer>",
        env!("CARGO_PKG_VERSION")
    );
}

fn toc(entries: &[(&str, &str)]) -> String {
    let mut out = String::from("<nav class=\"toc\">");
    for (id, label) in entries {
        let _ = write!(out, "<a href=\"#{id}\">{label}</a>");
    }
    out.push_str("</nav>\n");
    out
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
        .map(|&i| Robot::Follower(i).team_number().to_string())
        .collect();
    let links: Vec<String> = run
        .links
        .iter()
        .map(|&(i, j)| {
            format!(
                "{}–{}",
                Robot::Follower(i).team_number(),
                Robot::Follower(j).team_number()
            )
        })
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
        ("mode", run.mode().description().to_owned()),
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
