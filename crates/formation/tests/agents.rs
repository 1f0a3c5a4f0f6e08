//! Every robot as its own sampled-data agent over a simulated network: the
//! continuous limit, robustness to delay and loss, failures, determinism.

use formation::io::output::{TimeseriesWriter, write_summary};
use formation::metrics::Summary;
use formation::scenario::Scenario;
use formation::scenario::presets;
use formation::sim::simulation::{Discard, Simulation};

#[path = "common/threads.rs"]
mod threads;
use threads::{first_difference, first_different_bits, rows_and_summary};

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

/// A generated grid swarm of `n` followers over a lossy, delayed, noisy
/// network of seed `seed`, with an outage, a partition and a failure.
fn lossy_swarm(n: usize, seed: u64) -> Scenario {
    let text = format!(
        "duration = 0.3\ndt = 0.01\nsample = 0.05\n\
         [reference]\npose = [0.0, 0.0, 0.6]\nv = \"3.25 - 0.25*cos(0.24*t)\"\nomega = \"0.1*cos(0.2*t)\"\n\
         [leader]\npose = [0.0, 0.0, 0.6]\ncontroller = \"bioinspired\"\ngains = [0.5, 1.6, 2.0]\n\
         [estimator]\nmode = \"distributed\"\n\
         [swarm]\nfollowers = {n}\nshape = \"grid\"\nspacing = 0.3\ntopology = \"grid\"\nleaders = 40\n\
         initial = \"jitter\"\njitter = [0.1, 0.05]\nseed = 1\nestimate = [0.0, 0.0, 0.6, 3.0]\n\
         controller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\n\
         [network]\nperiod = 0.01\nlatency = 0.02\njitter = 0.01\nloss = 0.2\nseed = {seed}\ntimeout = 0.1\n\
         noise = {{ position = 0.01, heading = 0.005 }}\n\
         failures = [{{ robot = 7, at = 0.1 }}]\n\
         outages = [{{ robots = [2, 3000, 5000], from = 0.05, to = 0.15 }}]\n\
         partitions = [{{ groups = [[0, 1, 2, 3, 4], [5, 6]], from = 0.1, to = 0.2 }}]\n"
    );
    Scenario::from_toml(&text, "test", "test").unwrap()
}

/// A team large enough to tick in several chunks in parallel, over a lossy,
/// delayed, noisy network with an outage, a partition and a failure, gives
/// the same bits on one thread and on two: every output row's state and
/// commands, component by component, and the summary, field by field. The
/// comparison sees the network's random numbers: another seed changes the
/// rows.
#[test]
fn agents_on_one_and_two_threads_agree_bit_for_bit() {
    use formation::team::parallel::{CHUNK, PARALLEL_FROM};
    let n = PARALLEL_FROM + 3 * CHUNK / 2;
    let scenario = lossy_swarm(n, 5);
    let (one, two) = (
        rows_and_summary(&scenario, 1),
        rows_and_summary(&scenario, 2),
    );
    assert_eq!(
        first_different_bits(&one.0, &two.0),
        None,
        "the rows differ"
    );
    assert_eq!(first_difference(&one.1, &two.1, "summary"), None);
    let network = &one.1["network"];
    for count in ["messages_lost", "messages_delivered"] {
        assert!(
            network[count].as_u64().unwrap() > 1000,
            "{count}: {network}"
        );
    }
    let reseeded = rows_and_summary(&lossy_swarm(n, 6), 2);
    assert!(first_different_bits(&one.0, &reseeded.0).is_some());
}
