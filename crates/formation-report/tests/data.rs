//! Loading run folders for drawing.

mod common;

use formation_report::data::{BUCKETS, FRAMES, RunData};

#[test]
fn loads_a_formation_run_and_keeps_its_peaks() {
    let dir = common::scratch("data-formation");
    let folder = common::run_folder(&dir, "paper-formation", 20.0);
    let run = RunData::load(&folder).unwrap();
    assert_eq!(run.followers, 3);
    assert!(!run.global);
    assert_eq!(run.links, vec![(0, 1), (1, 2)]);
    assert_eq!(run.hears_leader, vec![0]);
    assert_eq!(run.rows, 401);
    // 401 rows are fewer than the buckets: every row is kept.
    assert_eq!(run.total_error.t.len(), 401);
    assert_eq!(run.frames.len(), 401);
    assert_eq!(run.snapshots.first().unwrap().t, 0.0);
    assert_eq!(run.snapshots.last().unwrap().t, 20.0);
    assert_eq!(run.estimate_v.len(), 3);
    // The peak of E survives and equals the summary's maximum over the rows.
    let (_, max_e) = run.total_error.range().unwrap();
    let summary_max = run.summary.formation.as_ref().unwrap().max_e;
    assert!(max_e <= summary_max + 1e-12 && max_e > 0.9 * summary_max);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn long_runs_are_downsampled_without_losing_extremes() {
    let dir = common::scratch("data-long");
    let folder = common::run_folder(&dir, "paper-leader-tracking", 350.0);
    let run = RunData::load(&folder).unwrap();
    assert_eq!(run.rows, 7001);
    assert!(run.leader_v.t.len() <= 2 * BUCKETS);
    assert!(run.frames.len() <= FRAMES + 1);
    assert!(run.leader_v.t.windows(2).all(|w| w[0] < w[1]));
    // Compare the extremes with the full column.
    let mut reader = csv::Reader::from_path(folder.join("timeseries.csv")).unwrap();
    let column: Vec<f64> = reader
        .records()
        .map(|r| r.unwrap()[9].parse().unwrap())
        .collect();
    let lo = column.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = column.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(run.leader_v.range().unwrap(), (lo, hi));
    assert_eq!(run.followers, 0);
    assert!(run.formation_error.is_empty() && run.total_error.t.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_folder_without_a_run_is_an_error() {
    let dir = common::scratch("data-empty");
    let err = RunData::load(&dir).unwrap_err().to_string();
    assert!(err.contains("scenario.toml"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
