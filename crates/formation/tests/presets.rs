//! The paper's experiments (SPEC §13) at full resolution: the built-in presets
//! agree with the files under `scenarios/`, and show what the method promises.

use formation::metrics::Summary;
use formation::scenario::Scenario;
use formation::scenario::presets::{self, PRESETS};
use formation::sim::simulation::{Discard, Simulation};
use std::path::Path;

fn repo() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn run(scenario: &Scenario) -> Summary {
    Simulation::new(scenario)
        .unwrap()
        .run(&mut Discard)
        .unwrap()
}

fn preset(name: &str) -> Scenario {
    presets::find(name).unwrap().scenario().unwrap()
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
    for p in &PRESETS {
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

#[test]
fn leader_tracking_converges_to_rounding_level() {
    let s = run(&preset("paper-leader-tracking"));
    assert_eq!(s.steps, 350_000);
    assert!(
        s.leader.final_position_error < 1e-6,
        "{}",
        s.leader.final_position_error
    );
    assert!(
        s.leader.final_heading_error < 1e-6,
        "{}",
        s.leader.final_heading_error
    );
    assert!(s.formation.is_none() && s.per_follower.is_none() && s.min_separation.is_none());
}

#[test]
fn formation_estimates_converge_and_the_team_settles() {
    let s = run(&preset("paper-formation"));
    let e = s.estimation.as_ref().unwrap();
    assert!(e.final_max_position_error < 1e-6, "{e:?}");
    assert!(e.final_max_heading_error < 1e-6, "{e:?}");
    // With the exact sign the speed estimate chatters around v_0 by a few cm/s.
    assert!(e.final_max_speed_error < 0.05, "{e:?}");
    let f = s.formation.as_ref().unwrap();
    let settled = f.convergence_time.expect("the formation settles");
    assert!(settled <= 15.0, "convergence at {settled} s");
    assert!(f.final_position_rms < 0.05, "rms {}", f.final_position_rms);
    assert!(s.leader.final_position_error < 1e-6);
}

/// The `path` heading rule removes most of the turning error that the `leader`
/// rule leaves in the comparison experiment (SPEC §7, §13).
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
    assert!(a.final_e > 0.5, "leader rule: E = {}", a.final_e);
    assert!(
        b.final_position_rms < 0.1,
        "path rule: rms = {}",
        b.final_position_rms
    );
    assert!(b.final_position_rms < a.final_position_rms / 5.0);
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
    for (i, (bio, plain)) in peaks(&b).iter().zip(peaks(&p)).enumerate() {
        assert!(
            bio.0 < plain.0,
            "follower {}: {} vs {}",
            i + 1,
            bio.0,
            plain.0
        );
    }
}
