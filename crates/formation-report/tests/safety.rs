//! Runs with a safety filter (`[safety]`): the safety columns and the `safety`
//! object load, the trajectories draw the obstacles and the arena where they
//! are, the filter's figures and the Safety table appear (and only with
//! `[safety]`), the replay gets the safety drawing, and `compare` adds the
//! safety rows.

mod common;
mod outputs;

use formation::io::output::{Columns, Extras, RunOutput};
use formation::metrics::summary::SafetySummary;
use formation::scenario::Scenario;
use formation::sim::simulation::Simulation;
use formation_report::compare::{Table, table};
use formation_report::data::{Line, RunData, SafetySeries, set_intervals};
use formation_report::figures::{SvgFigure, comparison_svgs, run_svgs};
use formation_report::report::{comparison_report, run_report};
use outputs::{PAPER, columns};
use std::path::{Path, PathBuf};

/// Three followers in a triangle behind a leader at 0.4 m/s, past two
/// obstacles on their way and a third beside it, in an arena much larger than
/// their paths.
const SCENARIO: &str = r#"name = "safe-triangle"
description = "a triangle past obstacles in an arena"
duration = 20.0
dt = 0.01
sample = 0.05

[reference]
pose = [0.0, 0.0, 0.0]
v = "0.4"
omega = "0.0"

[leader]
pose = [0.0, 0.0, 0.0]
controller = "bioinspired"
gains = [0.5, 1.6, 2.0]

[estimator]
mode = "distributed"
xi = [1.0, 1.0, 1.0]
alpha = 2.0
beta = 0.2
sign_width = 0.0

[robot]
model = "unicycle"
max_speed = 1.0
max_turn_rate = 3.0

[[follower]]
pose = [-2.0, 2.0, 0.0]
offset = [-2.0, 2.0]
estimate = [0.0, 0.0, 0.0]
controller = "bioinspired"
gains = [2.0, 3.0, 5.0]

[[follower]]
pose = [-2.0, -2.0, 0.0]
offset = [-2.0, -2.0]
estimate = [0.0, 0.0, 0.0]
controller = "bioinspired"
gains = [2.0, 3.0, 5.0]

[[follower]]
pose = [-4.0, 0.0, 0.0]
offset = [-4.0, 0.0]
estimate = [0.0, 0.0, 0.0]
controller = "bioinspired"
gains = [2.0, 3.0, 5.0]

[topology]
leader = [1]
edges = [[1, 2], [2, 3]]

[safety]
filter = "cbf"
distance = 0.3
boundary = [-8.0, 20.0, -6.0, 9.0]
obstacles = [
  { center = [3.0, 0.5], radius = 0.5 },
  { center = [4.0, 2.2], radius = 0.6 },
  { center = [16.0, 6.0], radius = 1.0 },
]
"#;

/// The obstacles of [`SCENARIO`]: `(x, y, r)`.
const OBSTACLES: [(f64, f64, f64); 3] = [(3.0, 0.5, 0.5), (4.0, 2.2, 0.6), (16.0, 6.0, 1.0)];
/// Its arena `[x_min, x_max, y_min, y_max]`.
const ARENA: [f64; 4] = [-8.0, 20.0, -6.0, 9.0];
/// Its distance between centres.
const DISTANCE: f64 = 0.3;

/// [`SCENARIO`] without its `[safety]` section, named `name`.
fn without_safety(name: &str) -> String {
    let at = SCENARIO.find("[safety]").unwrap();
    SCENARIO[..at].replacen("name = \"safe-triangle\"", &format!("name = {name:?}"), 1)
}

/// Runs `toml` into `dir/<name>` as `formation run` does; returns that folder.
fn run(dir: &Path, name: &str, toml: &str) -> PathBuf {
    let scenario = Scenario::from_toml(toml, name, name).unwrap();
    let out = dir.join(name);
    let offsets: Vec<[f64; 2]> = scenario.followers.iter().map(|f| f.offset).collect();
    let mut output =
        RunOutput::create(&out, &offsets, &Columns::Full, &Extras::of(&scenario)).unwrap();
    let summary = Simulation::of(&scenario, false)
        .unwrap()
        .run(output.recorder())
        .unwrap();
    output.finish(&summary, toml).unwrap();
    out
}

fn names(svgs: &[SvgFigure]) -> Vec<&str> {
    svgs.iter().map(|f| f.name.as_str()).collect()
}

fn svg<'a>(svgs: &'a [SvgFigure], name: &str) -> &'a str {
    &svgs.iter().find(|f| f.name == name).unwrap().svg
}

/// The texts of an SVG document.
fn texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_owned())
        .collect()
}

/// The filled circles of an SVG drawn in `fill` at `opacity`: `(cx, cy, r)`.
fn circles(svg: &str, fill: &str, opacity: &str) -> Vec<(f64, f64, f64)> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let number = |n: &roxmltree::Node, a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
    doc.descendants()
        .filter(|n| {
            n.has_tag_name("circle")
                && n.attribute("fill") == Some(fill)
                && n.attribute("opacity") == Some(opacity)
        })
        .map(|n| (number(&n, "cx"), number(&n, "cy"), number(&n, "r")))
        .collect()
}

/// The points of every polyline of an SVG stroked `stroke` at `width`.
fn polylines(svg: &str, stroke: &str, width: &str) -> Vec<Vec<(f64, f64)>> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| {
            n.has_tag_name("polyline")
                && n.attribute("stroke") == Some(stroke)
                && n.attribute("stroke-width") == Some(width)
        })
        .map(|n| {
            n.attribute("points")
                .unwrap()
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect()
}

/// The obstacles' fill and the arena's stroke, as the SVG writes them.
const OBSTACLE_FILL: (&str, &str) = ("#5A5A5A", "0.35");
const WALL: (&str, &str) = ("#282828", "2");

/// The arena's rectangle in the SVG's pixels: `[left, right, bottom, top]`
/// (the polyline of its five corners, drawn 2 px in the walls' colour).
fn arena_pixels(svg: &str) -> [f64; 4] {
    let walls: Vec<Vec<(f64, f64)>> = polylines(svg, WALL.0, WALL.1)
        .into_iter()
        .filter(|p| p.len() == 5)
        .collect();
    assert_eq!(walls.len(), 1, "one arena: {walls:?}");
    let p = &walls[0];
    assert_eq!(p[0], p[4], "the rectangle is closed");
    [p[0].0, p[1].0, p[0].1, p[2].1]
}

#[test]
fn a_run_with_a_safety_filter_loads_its_safety_columns() {
    let dir = common::scratch("safety-load");
    let folder = run(&dir, "safe", SCENARIO);
    let loaded = RunData::load(&folder).unwrap();
    let table = columns(&folder);
    assert_eq!(loaded.rows, 401);
    let robots: Vec<usize> = loaded.safety.iter().map(|s| s.robot).collect();
    assert_eq!(robots, [0, 1, 2, 3]);
    let assert_column = |line: &Line, name: &str| {
        assert_eq!(&line.t, &table["t"], "{name}: times");
        assert_eq!(&line.v, &table[name], "{name}");
    };
    // 401 rows are fewer than the buckets: every row is kept, as written.
    for s in &loaded.safety {
        let k = s.robot;
        assert_column(&s.v_nominal, &format!("r{k}_v_nominal"));
        assert_column(&s.omega_nominal, &format!("r{k}_omega_nominal"));
        assert_column(&s.v_safe, &format!("r{k}_v_safe"));
        assert_column(&s.omega_safe, &format!("r{k}_omega_safe"));
        let flags = &table[&format!("r{k}_filtered")];
        assert_eq!(
            s.filtered,
            set_intervals(table["t"].iter().zip(flags).map(|(&t, &f)| (t, f == 1.0))),
            "r{k}_filtered"
        );
        assert_eq!(s.filtered_rows, flags.iter().filter(|&&f| f == 1.0).count());
    }
    assert!(
        loaded.safety.iter().any(|s| s.filtered_rows > 0),
        "the obstacles make the filter act"
    );
    let safety = loaded.summary.safety.as_ref().unwrap();
    assert_eq!(safety.distance, DISTANCE);
    assert_eq!(safety.min_obstacle_clearance.len(), OBSTACLES.len());
    assert!(loaded.safety_series(2).is_some() && loaded.safety_series(4).is_none());

    // Without `[safety]`: no safety columns, no safety object.
    let plain = RunData::load(&run(&dir, "plain", &without_safety("plain"))).unwrap();
    assert!(plain.safety.is_empty());
    assert!(plain.summary.safety.is_none());
}

#[test]
fn malformed_safety_columns_are_refused() {
    let dir = common::scratch("safety-malformed");
    let folder = run(&dir, "safe", SCENARIO);
    let csv = std::fs::read_to_string(folder.join("timeseries.csv")).unwrap();
    let (header, rows) = csv.split_once('\n').unwrap();
    // (The capped unicycles have body columns: the safety columns follow them.)
    for (from, to, says) in [
        (
            "r2_v_safe",
            "r2_v_sure",
            "followed by the robots' safety columns: column 64 is `r2_v_sure`, expected `r2_v_safe`",
        ),
        (
            "r3_v_nominal",
            "r3_v_nominee",
            "safety columns: column 67 is `r3_v_nominee` where a robot's safety columns should start",
        ),
        // Not known for a safety column, a first one is not a body's either.
        (
            "r0_v_nominal",
            "r0_v_nominee",
            "column 52 is `r0_v_nominee` where a robot's body columns should start",
        ),
        (
            "r1_v_nominal,r1_omega_nominal,r1_v_safe,r1_omega_safe,r1_filtered,\
             r2_v_nominal,r2_omega_nominal,r2_v_safe,r2_omega_safe,r2_filtered",
            "r2_v_nominal,r2_omega_nominal,r2_v_safe,r2_omega_safe,r2_filtered,\
             r1_v_nominal,r1_omega_nominal,r1_v_safe,r1_omega_safe,r1_filtered",
            "must come leader first",
        ),
    ] {
        assert!(header.contains(from), "{from}");
        std::fs::write(
            folder.join("timeseries.csv"),
            format!("{}\n{rows}", header.replacen(from, to, 1)),
        )
        .unwrap();
        let e = RunData::load(&folder).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    }
    // A flag neither 0 nor 1.
    let last = header.split(',').count() - 1;
    let mut bad = String::from(header);
    for (i, row) in rows.lines().enumerate() {
        let mut cells: Vec<&str> = row.split(',').collect();
        if i == 3 {
            cells[last] = "0.5";
        }
        bad.push('\n');
        bad.push_str(&cells.join(","));
    }
    std::fs::write(folder.join("timeseries.csv"), bad + "\n").unwrap();
    let e = RunData::load(&folder).unwrap_err().to_string();
    assert!(e.contains("r3_filtered is 0.5, not 0 or 1"), "{e}");
}

#[test]
fn the_trajectories_draw_the_obstacles_and_the_arena_where_they_are() {
    let dir = common::scratch("safety-trajectories");
    let loaded = RunData::load(&run(&dir, "safe", SCENARIO)).unwrap();
    let svgs = run_svgs(&loaded).unwrap();
    let trajectories = svg(&svgs, "trajectories");
    // The arena, and from it the figure's scale: equal on both axes.
    let [left, right, bottom, top] = arena_pixels(trajectories);
    let scale = (right - left) / (ARENA[1] - ARENA[0]);
    let scale_y = (bottom - top) / (ARENA[3] - ARENA[2]);
    assert!(
        (scale - scale_y).abs() < 0.05 * scale,
        "{scale} vs {scale_y}"
    );
    // The axes hold the whole arena, well beyond the paths.
    let (w, h) = (1200.0, 800.0);
    assert!(
        left > 0.0 && right < w && top > 0.0 && bottom < h,
        "{left} {right} {top} {bottom}"
    );
    let pixel = |x: f64, y: f64| {
        (
            left + (x - ARENA[0]) * scale,
            bottom - (y - ARENA[2]) * scale,
        )
    };
    // Each obstacle a filled disc at its centre, of its radius; plus the
    // legend's swatch.
    let discs = circles(trajectories, OBSTACLE_FILL.0, OBSTACLE_FILL.1);
    assert_eq!(discs.len(), OBSTACLES.len() + 1, "{discs:?}");
    for (x, y, r) in OBSTACLES {
        let (px, py) = pixel(x, y);
        assert!(
            discs.iter().any(|&(cx, cy, cr)| (cx - px).abs() <= 1.5
                && (cy - py).abs() <= 1.5
                && (cr - r * scale).abs() <= 1.5),
            "no disc at ({px}, {py}) of radius {} among {discs:?}",
            r * scale
        );
        // Its keep-out ring, dashed, at its radius + d/2: the dashes' points
        // all at that distance from its centre.
        let ring = (r + 0.5 * DISTANCE) * scale;
        let dashes: Vec<Vec<(f64, f64)>> = polylines(trajectories, OBSTACLE_FILL.0, "1")
            .into_iter()
            .filter(|p| {
                p.iter()
                    .all(|&(qx, qy)| ((qx - px).hypot(qy - py) - ring).abs() <= 1.5)
            })
            .collect();
        assert!(dashes.len() >= 8, "the ring around ({x}, {y}): {dashes:?}");
    }
    let texts = texts(trajectories);
    for label in [
        "obstacle",
        "arena boundary",
        "keep-out of robot centres (d/2)",
    ] {
        assert!(texts.iter().any(|t| t == label), "{label} in {texts:?}");
    }

    // Without `[safety]`: neither discs nor walls.
    let plain = RunData::load(&run(&dir, "plain", &without_safety("plain"))).unwrap();
    let svgs = run_svgs(&plain).unwrap();
    let trajectories = svg(&svgs, "trajectories");
    assert!(circles(trajectories, OBSTACLE_FILL.0, OBSTACLE_FILL.1).is_empty());
    assert!(polylines(trajectories, WALL.0, WALL.1).is_empty());
    assert!(!texts_contain(trajectories, "obstacle"));
}

fn texts_contain(svg: &str, text: &str) -> bool {
    texts(svg).iter().any(|t| t.contains(text))
}

#[test]
fn the_filter_figures_and_the_safety_table_appear_only_with_safety() {
    let dir = common::scratch("safety-report");
    let safe = RunData::load(&run(&dir, "safe", SCENARIO)).unwrap();
    let plain = RunData::load(&run(&dir, "plain", &without_safety("plain"))).unwrap();

    let svgs = run_svgs(&safe).unwrap();
    let mut expected: Vec<&str> = PAPER.to_vec();
    expected.extend(["safety_filter", "safety_filter_turn_rates"]);
    assert_eq!(names(&svgs), expected);
    // One panel per robot (four: all of them), each its nominal and its
    // filtered line, the filter's intervals shaded.
    let filter = svg(&svgs, "safety_filter");
    let texts = texts(filter);
    for robot in ["leader", "r1", "r2", "r3"] {
        assert!(
            texts
                .iter()
                .any(|t| t.starts_with(&format!("{robot}: the filter"))),
            "{robot}'s panel in {texts:?}"
        );
        for what in ["v filtered (applied)", "v nominal (controller)"] {
            let label = format!("{robot} {what}");
            assert!(texts.contains(&label), "{label} in {texts:?}");
        }
    }
    assert!(texts.iter().any(|t| t == "filter acting"));
    let turns = texts_contain(svg(&svgs, "safety_filter_turn_rates"), "r1 ω nominal");
    assert!(turns);

    let inline: Vec<(&str, &str)> = svgs
        .iter()
        .map(|f| (f.title.as_str(), f.svg.as_str()))
        .collect();
    let html = run_report(&safe, &inline);
    assert!(html.contains("<table class=\"metrics\" id=\"metrics-safety\">"));
    assert!(html.contains("<caption>Safety (no two robot centres ever closer than 0.3 m)"));
    for row in [
        "distance the filter keeps between robot centres d",
        "smallest distance between two robot centres",
        "violations: steps with two centres closer than d",
        "smallest clearance from a centre to obstacle 1 (at (3, 0.5), radius 0.5 m)",
        "smallest clearance from a centre to obstacle 3 (at (16, 6), radius 1 m)",
        "smallest clearance from a centre to the arena&#39;s walls",
        "commands the filter changed",
        "no safe command (the robot braked)",
        "time robots were held back (all robots)",
        "longest time one robot was held back",
    ] {
        assert!(
            html.contains(&format!("<tr><th scope=\"row\">{row}</th>")),
            "{row}"
        );
    }
    // The replay draws the world and the robots' discs.
    let data = run_data(&html);
    let s = &data["runs"][0]["safety"];
    assert_eq!(s["distance"], 0.3);
    assert_eq!(s["radius"], 0.15);
    assert_eq!(s["boundary"], serde_json::json!(ARENA));
    assert_eq!(s["obstacles"][2], serde_json::json!([16.0, 6.0, 1.0]));
    for call in [
        "function drawSafetyWorld(run)",
        "drawSafetyWorld(run);",
        "drawSafetyDiscs(run, leader, followers);",
        "add(run.safety.extent, 2);",
    ] {
        assert!(html.contains(call), "{call}");
    }

    // Without `[safety]`: the figures, table, data and script of a run that
    // never had one.
    let svgs = run_svgs(&plain).unwrap();
    assert_eq!(names(&svgs), PAPER);
    let html = run_report(&plain, &[]);
    assert!(!html.contains("metrics-safety"));
    assert!(run_data(&html)["runs"][0].get("safety").is_none());
    let script = include_str!("../assets/replay.js");
    assert!(html.contains(&format!("<script>\n{script}</script>")));
    assert!(!html.contains("drawSafety"));
}

/// The JSON of the page's replay.
fn run_data(html: &str) -> serde_json::Value {
    let start = "<script type=\"application/json\" id=\"run-data\">";
    let at = html.find(start).unwrap() + start.len();
    let end = at + html[at..].find("</script>").unwrap();
    serde_json::from_str(&html[at..end]).unwrap()
}

/// `n` copies of `series` as robots `0..n`, with `rows[k]` filtered rows each.
fn with_filtered_rows(series: &SafetySeries, rows: &[usize]) -> Vec<SafetySeries> {
    rows.iter()
        .enumerate()
        .map(|(k, &filtered_rows)| SafetySeries {
            robot: k,
            filtered_rows,
            ..series.clone()
        })
        .collect()
}

#[test]
fn the_filter_figure_shows_the_robots_the_filter_changed_most() {
    let dir = common::scratch("safety-most");
    let mut loaded = RunData::load(&run(&dir, "safe", SCENARIO)).unwrap();
    let first = loaded.safety[0].clone();
    loaded.safety = with_filtered_rows(&first, &[5, 50, 0, 40, 30, 10]);
    let svgs = run_svgs(&loaded).unwrap();
    let texts = texts(svg(&svgs, "safety_filter"));
    let panels: Vec<&str> = texts
        .iter()
        .filter_map(|t| t.split_once(": the filter").map(|(robot, _)| robot))
        .collect();
    assert_eq!(panels, ["r1", "r3", "r4", "r5"], "{texts:?}");
    assert!(
        texts
            .iter()
            .any(|t| t.ends_with("speeds of the 4 robots it changed most")),
        "{texts:?}"
    );
}

#[test]
fn a_comparison_draws_shared_obstacles_once() {
    let dir = common::scratch("safety-compare-figures");
    let a = RunData::load(&run(&dir, "a", SCENARIO)).unwrap();
    let other = SCENARIO.replacen("name = \"safe-triangle\"", "name = \"other\"", 1);
    let b = RunData::load(&run(&dir, "b", &other)).unwrap();
    let plain = RunData::load(&run(&dir, "plain", &without_safety("plain"))).unwrap();
    let runs = [a, b, plain];
    let svgs = comparison_svgs(&runs).unwrap();
    let trajectories = svg(&svgs, "compare_trajectories");
    let discs = circles(trajectories, OBSTACLE_FILL.0, OBSTACLE_FILL.1);
    assert_eq!(discs.len(), OBSTACLES.len() + 1, "{discs:?}");
    arena_pixels(trajectories);
    // Without a safety filter in any run, none of it.
    let svgs = comparison_svgs(&runs[2..]).unwrap();
    let trajectories = svg(&svgs, "compare_trajectories");
    assert!(circles(trajectories, OBSTACLE_FILL.0, OBSTACLE_FILL.1).is_empty());
    assert!(polylines(trajectories, WALL.0, WALL.1).is_empty());
}

/// A safety object as `summary.json` holds it.
fn safety_summary(violations: u64, min_distance: Option<f64>) -> SafetySummary {
    SafetySummary {
        distance: 0.3,
        pair_distance: 0.401,
        drift: 2.4e-4,
        period: 0.05,
        min_distance,
        min_obstacle_clearance: vec![0.2],
        min_boundary_clearance: Some(1.5),
        violations,
        changed: 1234,
        infeasible: 7,
        blocked_time: 2.5,
        max_blocked_time: 1.25,
    }
}

/// The metric names of `table`, in order.
fn metrics(table: &Table) -> Vec<&str> {
    table.rows.iter().map(|r| r.metric).collect()
}

/// The row `metric` of `table`: its values as shown and exactly.
fn row<'a>(table: &'a Table, metric: &str) -> (&'a [String], &'a [String]) {
    let r = table.rows.iter().find(|r| r.metric == metric).unwrap();
    (&r.shown, &r.exact)
}

#[test]
fn compare_adds_the_safety_rows_when_a_run_has_a_safety_object() {
    let dir = common::scratch("safety-compare");
    let mut safe = RunData::load(&run(&dir, "safe", SCENARIO)).unwrap();
    let mut plain = RunData::load(&run(&dir, "plain", &without_safety("plain"))).unwrap();
    safe.summary.safety = Some(safety_summary(2, Some(0.2875)));
    safe.summary.min_separation = Some(0.2875);
    plain.summary.min_separation = Some(0.0125);

    // Runs without: the table of before.
    let preset = RunData::load(&common::run_folder(&dir, "paper-formation", 2.0)).unwrap();
    let before = table(&[preset, plain.clone()]);
    let plain_metrics = metrics(&before);
    assert_eq!(plain_metrics.len(), 21);
    assert!(!plain_metrics.iter().any(|m| m.contains("distance")));

    let both = [safe, plain];
    let t = table(&both);
    let at = plain_metrics
        .iter()
        .position(|&m| m == "min separation")
        .unwrap();
    let mut expected = plain_metrics.clone();
    expected.splice(
        at + 1..at + 1,
        [
            "safety distance d",
            "violations (centres < distance)",
            "smallest distance between centres",
            "filter changed / infeasible",
            "blocked time",
            "longest blocked time (one robot)",
        ],
    );
    assert_eq!(metrics(&t), expected);
    let dash = || "–".to_owned();
    // The run without a safety filter keeps its min separation, the collisions
    // it had; its safety rows are empty.
    assert_eq!(row(&t, "min separation").0, ["0.2875", "0.0125"]);
    for (metric, shown, exact) in [
        ("safety distance d", "0.3", "0.3"),
        ("violations (centres < distance)", "2", "2.0"),
        ("smallest distance between centres", "0.2875", "0.2875"),
        ("filter changed / infeasible", "1234 / 7", "1234 / 7"),
        ("blocked time", "2.5", "2.5"),
        ("longest blocked time (one robot)", "1.25", "1.25"),
    ] {
        let (s, e) = row(&t, metric);
        assert_eq!(s, [shown.to_owned(), dash()], "{metric}");
        assert_eq!(e, [exact.to_owned(), String::new()], "{metric}");
    }
    // No two robots ever within sensing range: no smallest distance.
    let mut apart = both[0].clone();
    apart.summary.safety = Some(safety_summary(0, None));
    let t2 = table(&[apart, both[1].clone()]);
    assert_eq!(
        row(&t2, "smallest distance between centres").0,
        [dash(), dash()]
    );

    let markdown = t.markdown();
    assert!(
        markdown.contains("\n| violations (centres < distance) | steps | 2 | – |\n"),
        "{markdown}"
    );
    assert!(
        markdown.contains("\n| filter changed / infeasible | robot-samples | 1234 / 7 | – |\n")
    );
    assert!(markdown.contains("\n| min separation | m | 0.2875 | 0.0125 |\n"));
    let csv = t.csv();
    assert!(
        csv.contains("\nfilter changed / infeasible,robot-samples,1234 / 7,\n"),
        "{csv}"
    );
    assert!(csv.contains("\nblocked time,s,2.5,\n"), "{csv}");
    let html = comparison_report(&both, &t, &[]);
    assert!(html.contains(
        "<tr><th scope=\"row\">filter changed / infeasible</th><td>robot-samples</td>\
         <td class=\"num\" title=\"1234 / 7\">1234 / 7</td><td class=\"num\" title=\"\">–</td></tr>"
    ));
}
