//! The paper's experiments (docs/method.md §12) at full resolution: the built-in
//! presets agree with the files under `scenarios/`, and end where the README and
//! docs/method.md §12 say they do.

use formation::metrics::Summary;
use formation::scenario::Scenario;
use formation::scenario::presets::{self, PRESETS};
use formation::sim::simulation::{Discard, Simulation};
use std::path::Path;

fn repo() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// The run `scenario` asks for: sampled-data agents with a `[network]`
/// section, the continuous closed loop without.
fn run(scenario: &Scenario) -> Summary {
    Simulation::of(scenario, false)
        .unwrap()
        .run(&mut Discard)
        .unwrap()
}

fn preset(name: &str) -> Scenario {
    presets::find(name).unwrap().scenario().unwrap()
}

/// Asserts that `got` is within 5 % of `quoted`: the figure the README or
/// docs/method.md §12 gives, or the measured value behind a rounder one
/// (`E` about 1).
fn assert_near(what: &str, got: f64, quoted: f64) {
    assert!(
        (got - quoted).abs() <= 0.05 * quoted.abs(),
        "{what}: {got}, quoted as {quoted}"
    );
}

#[test]
fn built_in_presets_are_the_files_under_scenarios() {
    for p in &PRESETS {
        let path = repo().join("scenarios").join(format!("{}.toml", p.name));
        let file =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(
            file,
            p.toml,
            "{} differs from the built-in preset",
            path.display()
        );
        assert_eq!(p.scenario().unwrap().name, p.name);
    }
}

/// The golden outputs' scenarios are coarse copies of the presets: the same file
/// but for the name, `dt` and `sample`.
#[test]
fn presets_match_the_golden_scenarios_but_for_resolution() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    // The paper's four experiments; the others have no independent outputs.
    for p in &PRESETS[..4] {
        let coarse =
            std::fs::read_to_string(golden.join(format!("{}-coarse/scenario.toml", p.name)))
                .unwrap();
        let differing: Vec<(&str, &str)> = p
            .toml
            .lines()
            .zip(coarse.lines())
            .filter(|(a, b)| a != b)
            .collect();
        let keys: Vec<&str> = differing
            .iter()
            .map(|(a, _)| a.split(" = ").next().unwrap())
            .collect();
        assert_eq!(keys, ["name", "dt", "sample"], "{}", p.name);
        assert_eq!(p.toml.lines().count(), coarse.lines().count());
    }
}

/// The bioinspired leader alone, with the paper's small gains, is still closing
/// in at 350 s: 1.08e-8 m and 7.7e-9 rad (the independent implementation of
/// `tests/golden/` ends at the same values).
#[test]
fn leader_tracking_converges() {
    let s = run(&preset("paper-leader-tracking"));
    assert_eq!(s.steps, 350_000);
    assert_near(
        "final position error, m",
        s.leader.final_position_error,
        1.076e-8,
    );
    assert_near(
        "final heading error, rad",
        s.leader.final_heading_error,
        7.70e-9,
    );
    assert!(s.formation.is_none() && s.per_follower.is_none() && s.min_separation.is_none());
}

/// The README's sample output of `formation run paper-formation`.
#[test]
fn formation_estimates_converge_and_the_team_settles() {
    let s = run(&preset("paper-formation"));
    let e = s.estimation.as_ref().unwrap();
    assert!(e.final_max_position_error < 1e-15, "{e:?}");
    assert!(e.final_max_heading_error < 1e-15, "{e:?}");
    // With the exact sign the speed estimate chatters around v_0 by a few mm/s.
    assert_near(
        "speed estimation error, m/s",
        e.final_max_speed_error,
        6.478e-3,
    );
    let f = s.formation.as_ref().unwrap();
    let settled = f.convergence_time.expect("the formation settles");
    assert_near("convergence time, s", settled, 7.02);
    assert_near("final position RMS, m", f.final_position_rms, 0.0327);
    assert_near("final E", f.final_e, 0.1458);
    assert_near(
        "leader tracking error, m",
        s.leader.final_position_error,
        1.271e-12,
    );
    assert_near(
        "leader heading error, rad",
        s.leader.final_heading_error,
        3.034e-12,
    );
}

/// docs/method.md §12: on the hard-turning leader of the comparison the
/// `leader` heading rule leaves a large residual (`E` about 1, positions a
/// third of a metre off) for both controllers, which never settle.
#[test]
fn comparison_leaves_a_large_residual_for_both_controllers() {
    for (name, e, rms) in [
        ("paper-comparison-global", 1.104, 0.346),
        ("paper-comparison-distributed", 1.194, 0.358),
    ] {
        let f = run(&preset(name)).formation.unwrap();
        assert_near(&format!("{name}: final E"), f.final_e, e);
        assert_near(
            &format!("{name}: final position RMS, m"),
            f.final_position_rms,
            rms,
        );
        assert_eq!(f.convergence_time, None, "{name}");
    }
}

/// The `path` heading rule removes most of the turning error that the `leader`
/// rule leaves in the comparison experiment (docs/method.md §7, §12): the
/// positions end 3 cm off instead of 36 cm.
#[test]
fn path_heading_rule_reduces_the_turning_error() {
    let leader_rule = preset("paper-comparison-distributed");
    let mut path_rule = leader_rule.clone();
    path_rule.heading = formation::control::formation_reference::HeadingRule::Path;
    let (a, b) = (run(&leader_rule), run(&path_rule));
    let (a, b) = (a.formation.unwrap(), b.formation.unwrap());
    println!(
        "leader rule: E = {}, rms = {}; path rule: E = {}, rms = {}",
        a.final_e, a.final_position_rms, b.final_e, b.final_position_rms
    );
    assert_near(
        "path rule: final position RMS, m",
        b.final_position_rms,
        0.0304,
    );
    assert!(b.final_position_rms < a.final_position_rms / 10.0);
}

/// The shunting filters bound the `x̃` and `θ̃` feedback, so every bioinspired
/// follower's linear speed jumps less than the plain backstepping one's on the
/// same scenario. The angular peaks are not smaller: they come from the
/// unfiltered `k3 v* ỹ sinc θ̃` term while the estimates are still wrong.
#[test]
fn bioinspired_followers_jump_less_than_backstepping() {
    let bio = preset("paper-formation");
    let mut plain = bio.clone();
    for f in &mut plain.followers {
        if let formation::control::tracking::Controller::Bioinspired(g) = f.controller {
            f.controller = formation::control::tracking::Controller::Backstepping(g);
        }
    }
    let (b, p) = (run(&bio), run(&plain));
    let peaks = |s: &Summary| -> Vec<(f64, f64, f64, f64)> {
        s.per_follower
            .as_ref()
            .unwrap()
            .iter()
            .map(|f| {
                (
                    f.peak_linear_accel,
                    f.peak_angular_accel,
                    f.max_abs_v,
                    f.max_abs_omega,
                )
            })
            .collect()
    };
    println!(
        "bioinspired  (peak dv/dt, peak dw/dt, max |v|, max |w|): {:?}",
        peaks(&b)
    );
    println!(
        "backstepping (peak dv/dt, peak dw/dt, max |v|, max |w|): {:?}",
        peaks(&p)
    );
    // docs/method.md §12: peak |Δv|/dt 750, 527, 50 m/s² against 995, 4010, 135.
    let quoted = [(750.0, 995.0), (527.0, 4010.0), (50.0, 135.0)];
    for (i, ((bio, plain), (q_bio, q_plain))) in
        peaks(&b).iter().zip(peaks(&p)).zip(quoted).enumerate()
    {
        let follower = i + 1;
        assert!(
            bio.0 < plain.0,
            "follower {follower}: {} vs {}",
            bio.0,
            plain.0
        );
        assert_near(
            &format!("follower {follower}: bioinspired peak dv/dt"),
            bio.0,
            q_bio,
        );
        assert_near(
            &format!("follower {follower}: backstepping peak dv/dt"),
            plain.0,
            q_plain,
        );
    }
}

/// The README's figures for `paper-formation-10hz`: the paper's team as agents
/// at 10 Hz, turn rates capped at 5 rad/s, converges — slowly: the pose
/// estimates lag by about 3 cm at this period.
#[test]
fn the_paper_formation_converges_at_10_hz() {
    let s = run(&preset("paper-formation-10hz"));
    let f = s.formation.as_ref().unwrap();
    assert_near("final position RMS, m", f.final_position_rms, 0.0541);
    assert_near(
        "convergence time, s",
        f.convergence_time.unwrap_or(f64::NAN),
        298.6,
    );
    let e = s.estimation.as_ref().unwrap();
    assert_near("estimation error, m", e.final_max_position_error, 0.0282);
}

/// The README's figures for `turtlebot3-formation`: Burger bodies at 10 Hz over
/// a lossy network settle within 0.1 m in 20 s and end 5 mm from their places,
/// every wheel within its 6.67 rad/s.
#[test]
fn turtlebots_converge_within_their_limits() {
    let s = run(&preset("turtlebot3-formation"));
    let f = s.formation.as_ref().unwrap();
    assert_near("final position RMS, m", f.final_position_rms, 0.0048);
    assert_near(
        "convergence time, s",
        f.convergence_time.unwrap_or(f64::NAN),
        19.64,
    );
    let limits = s.limits.as_ref().unwrap();
    assert_eq!(limits.robots_with_limits, 4);
    assert!(limits.max_wheel_speed <= 6.67 * (1.0 + 1e-12), "{limits:?}");
    assert_near(
        "largest saturated fraction",
        limits.max_saturated_fraction,
        0.236,
    );
}
