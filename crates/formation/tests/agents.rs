//! Every robot as its own sampled-data agent over a simulated network: the
//! continuous limit, robustness to delay and loss, failures, determinism.

use formation::io::output::{TimeseriesWriter, write_summary};
use formation::metrics::Summary;
use formation::scenario::Scenario;
use formation::scenario::presets;
use formation::sim::simulation::{Discard, Simulation};

/// `paper-formation` with `network` appended as its `[network]` section and the
/// duration replaced.
fn with_network(duration: f64, network: &str) -> Scenario {
    let base = presets::find("paper-formation").unwrap().toml;
    let text = format!(
        "{}\n[network]\n{network}\n",
        base.replacen("duration = 300.0", &format!("duration = {duration:?}"), 1)
    );
    Scenario::from_toml(&text, "test", "test").unwrap()
}

fn run(scenario: &Scenario, continuous: bool) -> Summary {
    Simulation::of(scenario, continuous)
        .unwrap()
        .run(&mut Discard)
        .unwrap()
}

/// The final pose of every follower, from a run that records its rows.
fn final_positions(scenario: &Scenario, continuous: bool) -> Vec<(f64, f64)> {
    let mut csv = TimeseriesWriter::new(Vec::new(), 3).unwrap();
    Simulation::of(scenario, continuous)
        .unwrap()
        .run(&mut csv)
        .unwrap();
    let bytes = csv.finish().unwrap();
    let text = String::from_utf8(bytes).unwrap();
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    (0..3)
        .map(|i| (last[11 + 5 * i], last[12 + 5 * i]))
        .collect()
}

fn rms(s: &Summary) -> f64 {
    s.formation.as_ref().unwrap().final_position_rms
}

#[test]
fn agents_at_the_integration_step_match_the_continuous_closed_loop() {
    let scenario = with_network(300.0, "period = 0.001");
    let agents = final_positions(&scenario, false);
    let continuous = final_positions(&scenario, true);
    for (i, (a, c)) in agents.iter().zip(&continuous).enumerate() {
        let d = (a.0 - c.0).hypot(a.1 - c.1);
        assert!(
            d < 1e-3,
            "follower {}: {d} m from the continuous run",
            i + 1
        );
    }
}

#[test]
fn delay_and_loss_still_converge() {
    let scenario = with_network(300.0, "period = 0.02\nlatency = 0.05\nloss = 0.2\nseed = 3");
    let s = run(&scenario, false);
    // The README and docs/method.md §9 quote 0.041 m (measured 0.04101 m with
    // the exact estimator step; 0.03529 m with the Euler step before it).
    assert!(
        (rms(&s) - 0.041).abs() <= 0.05 * 0.041,
        "final position RMS {}",
        rms(&s)
    );
    let net = s.network.as_ref().unwrap();
    let lost = net.messages_lost as f64 / net.messages_sent as f64;
    assert!((lost - 0.2).abs() < 0.01, "lost fraction {lost}");
    for f in s.per_follower.as_ref().unwrap() {
        let n = f.network.as_ref().unwrap();
        assert!(n.messages_received > 0 && n.messages_lost > 0, "{n:?}");
    }
}

#[test]
fn a_failed_leaf_leaves_the_others_in_formation() {
    let scenario = with_network(
        120.0,
        "period = 0.01\nfailures = [{ robot = 3, at = 20.0 }]",
    );
    let s = run(&scenario, false);
    let per = s.per_follower.as_ref().unwrap();
    for f in &per[..2] {
        assert!(
            f.final_position_error < 0.1,
            "follower {}: {}",
            f.id,
            f.final_position_error
        );
        assert!(f.network.as_ref().unwrap().path_lost_at.is_empty());
    }
    // Follower 2 saw its neighbour 3 go stale, once.
    assert_eq!(per[1].network.as_ref().unwrap().stale_events, 1);
    assert_eq!(per[2].network.as_ref().unwrap().failed_at, Some(20.0));
    assert_eq!(s.network.as_ref().unwrap().failures.len(), 1);
}

/// Follower 2 is the cut vertex of the path 1–2–3: when it fails, follower 3
/// loses every path to the leader, flags it, and dead-reckons its last estimate.
#[test]
fn a_failed_cut_vertex_cuts_off_the_leaf() {
    let scenario = with_network(
        60.0,
        "period = 0.01\ntimeout = 0.05\nfailures = [{ robot = 2, at = 20.0 }]",
    );
    let s = run(&scenario, false);
    let per = s.per_follower.as_ref().unwrap();
    let leaf = per[2].network.as_ref().unwrap();
    assert_eq!(leaf.path_lost_at.len(), 1, "{leaf:?}");
    let lost = leaf.path_lost_at[0];
    assert!(
        lost > 20.0 && lost <= 20.0 + 0.05 + 0.02,
        "lost its path at {lost}"
    );
    assert!(leaf.path_regained_at.is_empty());
    // Follower 1 still hears the leader and stays in formation.
    assert!(
        per[0].final_position_error < 0.1,
        "{}",
        per[0].final_position_error
    );
    assert!(per[0].network.as_ref().unwrap().path_lost_at.is_empty());
    // The leaf's estimate drifts from the leader it no longer hears, but stays finite.
    assert!(per[2].final_estimation_error.is_finite());
    assert!(per[2].final_estimation_error > per[0].final_estimation_error);
}

fn outputs(scenario: &Scenario) -> (Vec<u8>, String) {
    let mut csv = TimeseriesWriter::new(Vec::new(), 3).unwrap();
    let mut summary = Simulation::of(scenario, false)
        .unwrap()
        .run(&mut csv)
        .unwrap();
    summary.wall_time_s = 0.0;
    let mut json = Vec::new();
    write_summary(&mut json, &summary).unwrap();
    (csv.finish().unwrap(), String::from_utf8(json).unwrap())
}

#[test]
fn the_same_seed_gives_the_same_run_and_another_seed_another() {
    let net = "period = 0.01\nlatency = 0.02\njitter = 0.01\nloss = 0.3\nnoise = { position = 0.01, heading = 0.01 }";
    let a = outputs(&with_network(10.0, &format!("{net}\nseed = 1")));
    let b = outputs(&with_network(10.0, &format!("{net}\nseed = 1")));
    assert!(a == b, "two runs with seed 1 differ");
    let c = outputs(&with_network(10.0, &format!("{net}\nseed = 2")));
    assert!(a.0 != c.0, "seeds 1 and 2 gave the same time series");
    let lost = |json: &str| -> Vec<u64> {
        let v: serde_json::Value = serde_json::from_str(json).unwrap();
        v["per_follower"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["network"]["messages_lost"].as_u64().unwrap())
            .collect()
    };
    assert_ne!(lost(&a.1), lost(&c.1), "the loss patterns are the same");
}

/// The README's and docs/method.md §9's margins of `paper-formation`'s pose
/// estimators (ξ = 1 on the path leader→1, 1–2, 2–3): the team iteration's
/// spectral radius is 0.957 at P = 0.1 s and 1.058 at 0.2 s, so no step makes
/// the team converge at 0.2 s.
#[test]
fn the_pose_estimators_are_stable_at_10_hz_and_not_at_5() {
    use formation::agent::stability::estimators::pose_radius;
    let s = presets::find("paper-formation")
        .unwrap()
        .scenario()
        .unwrap();
    let g = s.graph.as_ref().unwrap();
    let xi = [1.0; 3];
    let at = |p: f64| pose_radius(g, &xi, p).unwrap();
    assert!((at(0.1) - 0.957).abs() < 0.001, "{}", at(0.1));
    assert!((at(0.2) - 1.058).abs() < 0.001, "{}", at(0.2));
}
