//! Aggregate runs of large teams: loading, figures, the report and
//! comparisons, checked against the full run of the same team.

mod common;
mod team;

use formation::io::output::Columns;
use formation::metrics::summary::FollowerDistribution;
use formation_report::compare::table;
use formation_report::data::{Line, RunData};
use formation_report::figures::{comparison_svgs, run_svgs};
use formation_report::report::{comparison_report, format_value, run_report};
use serde_json::{Value, json};

fn selected(robots: &[usize]) -> Columns {
    Columns::Aggregate {
        robots: robots.to_vec(),
    }
}

/// The JSON in `<script type="application/json" id="run-data">`.
fn run_data_json(html: &str) -> Value {
    let open = "<script type=\"application/json\" id=\"run-data\">";
    let start = html.find(open).expect("the run-data element") + open.len();
    let end = start + html[start..].find("</script>").expect("its end");
    serde_json::from_str(&html[start..end]).expect("run-data is JSON")
}

fn assert_close(a: &Line, b: &Line, what: &str) {
    assert_eq!(a.t, b.t, "{what}: times");
    assert!(!a.v.is_empty(), "{what}: empty");
    for (k, (x, y)) in a.v.iter().zip(&b.v).enumerate() {
        assert!(
            (x - y).abs() <= 1e-12 * x.abs().max(1.0),
            "{what} at {k}: {x} vs {y}"
        );
    }
}

/// The 60-follower team run in full and in aggregate with followers 3 and 17.
fn both(scratch: &str) -> (std::path::PathBuf, RunData, RunData) {
    let dir = common::scratch(scratch);
    let toml = team::scenario("team-60", 60, false);
    let full = RunData::load(&team::run(&dir, "full", &toml, &Columns::Full)).unwrap();
    let aggregate =
        RunData::load(&team::run(&dir, "aggregate", &toml, &selected(&[3, 17]))).unwrap();
    (dir, full, aggregate)
}

#[test]
fn an_aggregate_run_loads_like_the_full_run_of_the_same_team() {
    let (dir, full, agg) = both("aggregate-load");
    assert!(!full.is_aggregate() && agg.is_aggregate());
    assert_eq!(agg.columns, selected(&[3, 17]));
    assert_eq!((full.followers, agg.followers), (60, 60));
    assert_eq!(full.follower_ids, (1..=60).collect::<Vec<_>>());
    assert_eq!(agg.follower_ids, [3, 17]);
    assert_eq!(agg.rows, 21);
    // The selected followers' data are the full run's, exactly.
    assert_eq!(
        agg.follower_paths,
        [&full.follower_paths[2], &full.follower_paths[16]].map(Clone::clone)
    );
    assert_eq!(agg.follower_v[1], full.follower_v[16]);
    assert_eq!(agg.follower_omega[0], full.follower_omega[2]);
    assert_eq!(agg.formation_error[0], full.formation_error[2]);
    assert_eq!(agg.estimate_v[1], full.estimate_v[16]);
    assert_eq!(
        agg.estimation_speed_error[0],
        full.estimation_speed_error[2]
    );
    assert_eq!(agg.total_error, full.total_error);
    assert_eq!(agg.leader_v, full.leader_v);
    // The team statistics, written by the run, are those computed from the
    // full run's columns.
    for (a, b, what) in [
        (&agg.max_position_error, &full.max_position_error, "max ρ"),
        (
            &agg.mean_position_error,
            &full.mean_position_error,
            "mean ρ",
        ),
        (
            &agg.max_estimation_position_error,
            &full.max_estimation_position_error,
            "max position estimation error",
        ),
        (
            &agg.max_estimation_heading_error,
            &full.max_estimation_heading_error,
            "max heading estimation error",
        ),
        (
            &agg.max_estimation_speed_error,
            &full.max_estimation_speed_error,
            "max speed estimation error",
        ),
    ] {
        assert_close(a, b, what);
    }
    // The largest ρ is at least every follower's, and the mean in between.
    for (k, &max) in full.max_position_error.v.iter().enumerate() {
        let rhos: Vec<f64> = full.formation_error.iter().map(|l| l.v[k]).collect();
        let largest = rhos.iter().copied().fold(0.0, f64::max);
        assert_eq!(max, largest, "row {k}");
        let mean = rhos.iter().sum::<f64>() / 60.0;
        assert!((full.mean_position_error.v[k] - mean).abs() <= 1e-12 * mean);
    }
    // Frames hold the selected followers and their formation points only.
    assert_eq!(agg.frames.len(), full.frames.len());
    for (a, f) in agg.frames.iter().zip(&full.frames) {
        assert_eq!(a.followers, [f.followers[2], f.followers[16]]);
        assert_eq!(
            a.formation_points,
            [f.formation_points[2], f.formation_points[16]]
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_full_runs_team_statistics_are_those_of_its_followers() {
    let dir = common::scratch("aggregate-paper");
    let run = RunData::load(&common::run_folder(&dir, "paper-formation", 5.0)).unwrap();
    for k in 0..run.rows {
        let rho = run.formation_error.iter().map(|l| l.v[k]);
        assert_eq!(run.max_position_error.v[k], rho.clone().fold(0.0, f64::max));
        let e = run.estimation_speed_error.iter().map(|l| l.v[k].abs());
        assert_eq!(run.max_estimation_speed_error.v[k], e.fold(0.0, f64::max));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_header_of_neither_format_is_an_error() {
    let (dir, _, agg) = both("aggregate-bad-header");
    let csv = agg.dir.join("timeseries.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    // Follower 61 does not exist.
    std::fs::write(&csv, text.replace("r17_", "r61_")).unwrap();
    let err = RunData::load(&agg.dir).unwrap_err().to_string();
    assert!(
        err.contains("neither a full nor an aggregate run of 60 followers"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

fn names(run: &RunData) -> Vec<String> {
    run_svgs(run).unwrap().into_iter().map(|f| f.name).collect()
}

#[test]
fn an_aggregate_run_draws_the_team_figures() {
    let (dir, _, agg) = both("aggregate-figures");
    let svgs = run_svgs(&agg).unwrap();
    let stems: Vec<&str> = svgs.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        stems,
        [
            "trajectories",
            "leader_tracking_errors",
            "leader_velocities",
            "follower_velocities",
            "formation_error_total",
            "position_error_team",
            "estimation_error_team",
        ]
    );
    for f in &svgs {
        let doc = roxmltree::Document::parse(&f.svg).unwrap();
        let texts: Vec<&str> = doc
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text())
            .map(str::trim)
            .collect();
        assert!(texts.contains(&f.title.as_str()), "{}: no title", f.name);
        if matches!(f.name.as_str(), "trajectories" | "follower_velocities") {
            assert!(
                texts.contains(&"r3") && texts.contains(&"r17"),
                "{}: {texts:?}",
                f.name
            );
            assert!(
                !texts.contains(&"r1") && !texts.contains(&"r2"),
                "{}: {texts:?}",
                f.name
            );
        }
    }
    // Without selected followers, no follower figure; in global mode, no
    // estimation figure.
    let toml = team::scenario("global-60", 60, true);
    let global = RunData::load(&team::run(&dir, "global", &toml, &selected(&[]))).unwrap();
    assert_eq!(
        names(&global),
        [
            "trajectories",
            "leader_tracking_errors",
            "leader_velocities",
            "formation_error_total",
            "position_error_team",
        ]
    );
    assert!(
        global
            .max_estimation_speed_error
            .v
            .iter()
            .all(|&e| e == 0.0)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_report_of_an_aggregate_run_replays_the_selected_followers_only() {
    let (dir, _, agg) = both("aggregate-report");
    let html = run_report(&agg, &[]);
    let data = run_data_json(&html);
    let replay = &data["runs"][0];
    assert_eq!(replay["followers"], 60);
    assert_eq!(replay["robots"], json!([3, 17]));
    assert_eq!(replay["followerPoses"].as_array().unwrap().len(), 2);
    assert_eq!(replay["formationPoints"].as_array().unwrap().len(), 2);
    assert_eq!(replay["links"], json!([]));
    assert_eq!(replay["hearsLeader"], json!([]));
    assert!(html.contains("team statistics, followers 3, 17 in full"));
    assert!(html.contains("1 follower hearing the leader; 59 links"));
    // Sixty followers: their distribution, not sixty rows.
    assert!(html.contains("id=\"metrics-follower-distribution\""));
    assert!(!html.contains("id=\"metrics-followers\""));
    // Above 50 followers the summary holds the distribution and no list.
    assert!(agg.summary.per_follower.is_none());
    let d = FollowerDistribution::of_summary(&agg.summary).unwrap();
    let cell = format!(
        "title=\"{:?}\">{}</td>",
        d.peak_linear_accel.p90,
        format_value(d.peak_linear_accel.p90)
    );
    assert!(html.contains(&cell), "no {cell}");
    // A small team keeps its list.
    let small = RunData::load(&common::run_folder(&dir, "paper-formation", 2.0)).unwrap();
    let html = run_report(&small, &[]);
    assert!(html.contains("id=\"metrics-followers\""));
    assert!(!html.contains("id=\"metrics-follower-distribution\""));
    assert_eq!(run_data_json(&html)["runs"][0]["robots"], json!([1, 2, 3]));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn aggregate_runs_compare_by_their_summaries() {
    let (dir, full, agg) = both("aggregate-compare");
    let d = FollowerDistribution::of_summary(&agg.summary).unwrap();
    // The same run with its distribution turned back into a list of followers
    // that have the distribution's extremes.
    let pick = |id: usize, at: fn(&formation::metrics::distribution::Distribution) -> f64| {
        formation::metrics::FollowerSummary {
            id,
            final_position_error: at(&d.final_position_error),
            final_heading_error: at(&d.final_heading_error),
            final_estimation_error: at(&d.final_estimation_error),
            peak_linear_accel: at(&d.peak_linear_accel),
            peak_angular_accel: at(&d.peak_angular_accel),
            initial_v: at(&d.initial_v),
            initial_omega: at(&d.initial_omega),
            max_abs_v: at(&d.max_abs_v),
            max_abs_omega: at(&d.max_abs_omega),
            network: None,
        }
    };
    let mut listed = agg.clone();
    listed.name = "listed".to_owned();
    listed.summary.per_follower_distribution = None;
    listed.summary.per_follower = Some(
        std::iter::once(pick(1, |x| x.max))
            .chain((2..=60).map(|id| pick(id, |x| x.min)))
            .collect(),
    );
    let mut listless = agg;
    listless.name = "listless".to_owned();
    let runs = [full, listed, listless];
    let t = table(&runs);
    let row = |metric: &str| t.rows.iter().find(|r| r.metric == metric).unwrap();
    let worst = row("follower peak linear acceleration (worst)");
    assert_eq!(worst.exact[2], format!("{:?}", d.peak_linear_accel.max));
    assert_eq!(worst.exact[1], worst.exact[2]);
    assert_eq!(worst.exact[0], worst.exact[2]);
    assert_eq!(row("max E").exact[0], row("max E").exact[2]);
    let svgs = comparison_svgs(&runs).unwrap();
    let follower = svgs
        .iter()
        .find(|f| f.name == "compare_follower_velocities")
        .unwrap();
    assert!(follower.svg.contains("listless r17"));
    let html = comparison_report(&runs, &t, &[]);
    assert_eq!(run_data_json(&html)["runs"][2]["robots"], json!([3, 17]));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Ten thousand followers: what is drawn per row and per frame is the
/// selected followers', whatever the team's size.
#[test]
fn a_ten_thousand_follower_run_is_drawn_from_its_selected_followers() {
    let dir = common::scratch("aggregate-10000");
    let toml = team::scenario("team-10000", 10_000, true);
    let run = RunData::load(&team::run(&dir, "big", &toml, &selected(&[1, 9_999]))).unwrap();
    assert_eq!(run.followers, 10_000);
    assert_eq!(run.follower_ids, [1, 9_999]);
    assert!(
        run.frames
            .iter()
            .all(|f| f.followers.len() == 2 && f.formation_points.len() == 2)
    );
    assert!(run.snapshots.iter().all(|f| f.followers.len() == 2));
    assert_eq!(run.follower_v.len(), 2);
    assert_eq!(run.max_position_error.v.len(), run.rows);
    let html = run_report(&run, &[]);
    let data = run_data_json(&html);
    let replay = &data["runs"][0];
    assert_eq!(replay["followerPoses"].as_array().unwrap().len(), 2);
    // The page is the scenario file and a little more.
    assert!(
        html.len() < run.scenario_toml.len() + 200_000,
        "{} bytes for a {}-byte scenario",
        html.len(),
        run.scenario_toml.len()
    );
    assert_eq!(names(&run).len(), 6);
    std::fs::remove_dir_all(&dir).unwrap();
}
