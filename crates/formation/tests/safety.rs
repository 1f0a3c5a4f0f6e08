//! The safety filter (docs/method.md §14) in whole runs: the separations it
//! guarantees measured independently of it, from every integration step's
//! poses; the command unchanged when nothing is near; the presets' figures.

use formation::dynamics::closed_loop::Snapshot;
use formation::metrics::Summary;
use formation::scenario::Scenario;
use formation::scenario::presets;
use formation::sim::simulation::{Recorder, Simulation};
use proptest::prelude::*;

/// Every robot's centre at every recorded row (the scenarios here record
/// every step), and the velocities it moved at.
#[derive(Default)]
struct Poses {
    rows: Vec<Vec<[f64; 5]>>,
}

impl Recorder for Poses {
    fn record(&mut self, s: &Snapshot, _: f64) -> std::io::Result<()> {
        let leader = s.leader_pose();
        let c = s.commands;
        let mut row = vec![[leader.x, leader.y, leader.theta, c.leader.v, c.leader.omega]];
        for i in 0..s.followers() {
            let p = s.follower_pose(i);
            row.push([p.x, p.y, p.theta, c.followers[i].v, c.followers[i].omega]);
        }
        self.rows.push(row);
        Ok(())
    }
}

impl Poses {
    /// The smallest distance between two points `ahead` (m) of the centres
    /// over every row, by brute force.
    fn min_distance(&self, ahead: f64) -> f64 {
        let point = |r: &[f64; 5]| [r[0] + ahead * r[2].cos(), r[1] + ahead * r[2].sin()];
        let mut best = f64::INFINITY;
        for row in &self.rows {
            for a in 0..row.len() {
                for b in a + 1..row.len() {
                    let (p, q) = (point(&row[a]), point(&row[b]));
                    best = best.min((p[0] - q[0]).hypot(p[1] - q[1]));
                }
            }
        }
        best
    }
}

fn run(scenario: &Scenario, continuous: bool) -> (Summary, Poses) {
    let mut poses = Poses::default();
    let summary = Simulation::of(scenario, continuous)
        .unwrap()
        .run(&mut poses)
        .unwrap();
    (summary, poses)
}

fn preset(name: &str) -> Scenario {
    presets::find(name).unwrap().scenario().unwrap()
}

/// The preset's text without its `[safety]` section (the section is last).
fn without_safety(name: &str) -> Scenario {
    let text = presets::find(name).unwrap().toml;
    let cut = text.find("[safety]").unwrap();
    Scenario::from_toml(&text[..cut], name, name).unwrap()
}

/// A random crossing scenario: `n` followers (2–6) placed on a ring around
/// the leader, each told to take the place of the one opposite it, so that
/// paths cross near the middle; random gains, a random connected graph (a
/// path in a random order plus random chords), unicycle bodies with caps.
fn crossing(seed: &CrossingCase, network: bool) -> String {
    let n = seed.angles.len();
    let mut text = format!(
        "name = \"crossing\"\nduration = 12.0\ndt = 0.01\nsample = 0.01\n\
         [reference]\npose = [0.0, 0.0, 0.0]\nv = \"{v}\"\nomega = \"{w}\"\n\
         [leader]\npose = [0.0, 0.0, 0.0]\ncontroller = \"bioinspired\"\ngains = [0.5, 1.6, 2.0]\n\
         [estimator]\nmode = \"distributed\"\nxi = [1.0, 1.0, 1.0]\nalpha = 2.0\nbeta = 0.2\nsign_width = 0.0\n\
         [robot]\nmodel = \"unicycle\"\nmax_speed = 1.0\nmax_turn_rate = 3.0\n",
        v = seed.speed,
        w = seed.turn
    );
    for (i, &a) in seed.angles.iter().enumerate() {
        let r = seed.radius;
        let (x, y) = (r * a.cos() - r - 0.8, r * a.sin());
        let opposite = seed.angles[(i + n / 2) % n];
        let (ox, oy) = (r * opposite.cos() - r - 0.8, r * opposite.sin());
        text += &format!(
            "[[follower]]\npose = [{x}, {y}, {th}]\noffset = [{ox}, {oy}]\nestimate = [0.0, 0.0, 0.0]\n\
             controller = \"{c}\"\ngains = [{k1}, {k2}, {k3}]\n",
            th = seed.headings[i],
            c = if seed.backstepping[i] {
                "backstepping"
            } else {
                "bioinspired"
            },
            k1 = seed.gains[i][0],
            k2 = seed.gains[i][1],
            k3 = seed.gains[i][2],
        );
    }
    let mut edges: Vec<String> = (1..n).map(|i| format!("[{i}, {}]", i + 1)).collect();
    if seed.chord && n > 2 {
        edges.push(format!("[1, {n}]"));
    }
    text += &format!(
        "[topology]\nleader = [{}]\nedges = [{}]\n",
        (1..=n)
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        edges.join(", ")
    );
    if network {
        text += "[network]\nperiod = 0.05\n";
    }
    text += &format!(
        "[safety]\nfilter = \"cbf\"\ndistance = {d}\nlookahead = {l}\ngamma = {g}\n",
        d = seed.distance,
        l = seed.lookahead,
        g = seed.gamma
    );
    text
}

#[derive(Debug, Clone)]
struct CrossingCase {
    angles: Vec<f64>,
    headings: Vec<f64>,
    gains: Vec<[f64; 3]>,
    backstepping: Vec<bool>,
    radius: f64,
    speed: f64,
    turn: f64,
    chord: bool,
    distance: f64,
    lookahead: f64,
    gamma: f64,
}

fn cases() -> impl Strategy<Value = CrossingCase> {
    (2usize..=6).prop_flat_map(|n| {
        (
            // Ring places, at least 1/(2n) of a turn apart.
            proptest::collection::vec(0.0..0.5f64, n),
            proptest::collection::vec(-3.2..3.2f64, n),
            proptest::collection::vec((0.5..3.0f64, 0.5..4.0f64, 0.5..6.0f64), n),
            proptest::collection::vec(any::<bool>(), n),
            (1.0..2.5f64, 0.0..0.4f64, -0.1..0.1f64, any::<bool>()),
            (0.15..0.4f64, 0.02..0.1f64, 1.0..300.0f64),
        )
            .prop_map(
                move |(
                    jitter,
                    headings,
                    gains,
                    backstepping,
                    (radius, speed, turn, chord),
                    (distance, lookahead, gamma),
                )| {
                    let angles = jitter
                        .iter()
                        .enumerate()
                        .map(|(i, j)| std::f64::consts::TAU * (i as f64 + j) / n as f64)
                        .collect();
                    CrossingCase {
                        angles,
                        headings,
                        gains: gains.into_iter().map(|(a, b, c)| [a, b, c]).collect(),
                        backstepping,
                        radius,
                        speed,
                        turn,
                        chord,
                        distance,
                        lookahead,
                        gamma,
                    }
                },
            )
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, ..ProptestConfig::default() })]

    /// Hundreds of random crossings, continuous and sampled at 20 Hz: no two
    /// centres ever closer than `distance`, at any integration step, measured
    /// from the poses alone, and never a sample with centres that close.
    /// Cases outside the guarantee's precondition
    /// (docs/method.md §14.2) are skipped: those the validation refuses (robots
    /// starting closer than `distance`) and those it warns of (look-ahead
    /// points starting inside the margin, where a barrier may be broken from
    /// the start and the filter find no command).
    #[test]
    fn random_crossings_never_come_closer_than_distance(case in cases()) {
        for network in [false, true] {
            let text = crossing(&case, network);
            let Ok(scenario) = Scenario::from_toml(&text, "crossing", "crossing") else {
                return Ok(());
            };
            if scenario.warnings.iter().any(|w| w.contains("start with look-ahead points")) {
                return Ok(());
            }
            let (summary, poses) = run(&scenario, false);
            let safety = summary.safety.unwrap();
            let measured = poses.min_distance(0.0);
            prop_assert!(
                measured >= case.distance,
                "network {network}: centres {measured} m apart, distance {}\n{text}",
                case.distance
            );
            prop_assert_eq!(safety.violations, 0);
            // No assertion on `safety.infeasible`: held commands on arcs may
            // bring look-ahead points inside the filter's distance by the
            // drift margin, where it may find no command and brake
            // (docs/method.md §14.3); the centres keep `distance` all the same.
        }
    }
}

/// With nothing near, the filter changes nothing: a sampled-data run (whose
/// agents hold their commands anyway) is bit-identical with and without a
/// `[safety]` section whose robots never come within reach of each other.
#[test]
fn a_filter_with_nothing_near_changes_nothing() {
    let text = presets::find("turtlebot3-formation").unwrap().toml;
    let with = format!("{text}\n[safety]\nfilter = \"cbf\"\ndistance = 0.05\nlookahead = 0.01\n");
    let plain = Scenario::from_toml(text, "plain", "plain").unwrap();
    let safe = Scenario::from_toml(&with, "safe", "safe").unwrap();
    let (a, pa) = run(&plain, false);
    let (b, pb) = run(&safe, false);
    let s = b.safety.as_ref().unwrap();
    assert_eq!((s.changed, s.violations, s.infeasible), (0, 0, 0), "{s:?}");
    if let Some(k) = (0..pa.rows.len()).find(|&k| pa.rows[k] != pb.rows[k]) {
        panic!("row {k}: {:?}\n vs {:?}", pa.rows[k], pb.rows[k]);
    }
    assert_eq!(a.formation, b.formation);
}

/// `formation-swap`: without the filter the crossing followers collide; with
/// it no two centres come within 0.3 m, and the formation is still reached
/// (the README's figures).
#[test]
fn formation_swap_avoids_the_collisions_and_still_converges() {
    let (bare, bare_poses) = run(&without_safety("formation-swap"), false);
    assert!(
        bare_poses.min_distance(0.0) < 0.01,
        "{}",
        bare_poses.min_distance(0.0)
    );
    let (safe, poses) = run(&preset("formation-swap"), false);
    let s = safe.safety.as_ref().unwrap();
    assert_eq!((s.violations, s.infeasible), (0, 0));
    let measured = poses.min_distance(0.0);
    assert!((measured - 0.4768).abs() < 0.001, "{measured}");
    let f = safe.formation.as_ref().unwrap();
    assert!((f.final_position_rms - 0.0418).abs() < 0.002, "{f:?}");
    let g = bare.formation.as_ref().unwrap();
    assert!((g.final_position_rms - 0.0453).abs() < 0.002, "{g:?}");
}

/// `obstacle-field`: every centre stays distance/2 = 0.15 m off every
/// obstacle's edge and inside the arena, and the triangle recovers.
#[test]
fn obstacle_field_keeps_clear_and_recovers() {
    let scenario = preset("obstacle-field");
    let spec = scenario.safety.clone().unwrap();
    let (summary, poses) = run(&scenario, false);
    let mut clearance = f64::INFINITY;
    for row in &poses.rows {
        for r in row {
            for o in &spec.obstacles {
                clearance =
                    clearance.min((r[0] - o.center[0]).hypot(r[1] - o.center[1]) - o.radius);
            }
            let [x0, x1, y0, y1] = spec.boundary.unwrap();
            assert!(
                x0 + 0.15 <= r[0] && r[0] <= x1 - 0.15 && y0 + 0.15 <= r[1] && r[1] <= y1 - 0.15
            );
        }
    }
    assert!(clearance >= 0.15, "{clearance}");
    assert!((clearance - 0.1805).abs() < 0.001, "{clearance}");
    let f = summary.formation.as_ref().unwrap();
    assert!((f.final_position_rms - 0.0118).abs() < 0.001, "{f:?}");
}

/// `robotarium-swap` judged by the Robotarium's own rules, from the poses and
/// velocities alone: no two points 0.025 m ahead of the centres closer than
/// 0.135 m, no wheel above 12.5 rad/s (to rounding), no centre outside the 3.2 m × 2 m
/// arena. Every count is 0; without the filter the robots collide.
#[test]
fn robotarium_swap_passes_the_robotariums_rules() {
    let (summary, poses) = run(&preset("robotarium-swap"), false);
    let (radius, base) = (0.016, 0.11);
    let (mut collisions, mut wheels, mut outside) = (0, 0, 0);
    for row in &poses.rows {
        let one = Poses {
            rows: vec![row.clone()],
        };
        collisions += u32::from(one.min_distance(0.025) < 0.135);
        for r in row {
            let (v, w) = (r[3], r[4]);
            let fastest = ((v + w * base / 2.0) / radius)
                .abs()
                .max(((v - w * base / 2.0) / radius).abs());
            // To rounding: a body scaled to its limit may land an ulp above it.
            wheels += u32::from(fastest > 12.5 * (1.0 + 1e-12));
            outside += u32::from(!(r[0].abs() <= 1.6 && r[1].abs() <= 1.0));
        }
    }
    assert_eq!((collisions, wheels, outside), (0, 0, 0));
    assert_eq!(summary.safety.as_ref().unwrap().violations, 0);
    let (bare_summary, bare) = run(&without_safety("robotarium-swap"), false);
    assert!(bare.min_distance(0.025) < 0.135);
    // docs/method.md §14.6: slow to settle, with or without the filter.
    let rms = |s: &Summary| s.formation.as_ref().unwrap().final_position_rms;
    assert!((rms(&summary) - 0.3056).abs() < 0.005, "{}", rms(&summary));
    assert!(
        (rms(&bare_summary) - 0.2347).abs() < 0.005,
        "{}",
        rms(&bare_summary)
    );
}

/// The README's motivation: without a filter, two robots of `paper-formation`
/// pass 0.119 m apart (its output rows' minimum separation).
#[test]
fn paper_formation_robots_pass_close_without_a_filter() {
    let (summary, _) = run(&preset("paper-formation"), false);
    let closest = summary.min_separation.unwrap();
    assert!((closest - 0.1188).abs() < 0.0005, "{closest}");
}

/// `[safety]` validated like every section: each bad value named by its key
/// with the reason, robots starting too close named with their distance.
#[test]
fn bad_safety_sections_are_refused_with_their_key() {
    let base = presets::find("formation-swap").unwrap().toml;
    let section = base.find("[safety]").unwrap();
    let with = |lines: &str| format!("{}[safety]\nfilter = \"cbf\"\n{lines}", &base[..section]);
    let cases: [(String, &[&str]); 10] = [
        (
            with("distance = -0.3\n"),
            &["`safety.distance`", "must be positive"],
        ),
        (
            with("distance = 0.3\ngamma = 0.0\n"),
            &["`safety.gamma`", "must be positive"],
        ),
        (
            with("distance = 0.3\nboundary = [1.0, 0.0, -1.0, 1.0]\n"),
            &["`safety.boundary`", "empty"],
        ),
        (
            with(
                "distance = 0.3\nboundary = [-10.0, 30.0, -5.0, 5.0]\nobstacles = [{ center = [0.0, 9.0], radius = 1.0 }]\n",
            ),
            &["`safety.obstacles[1]`", "not inside the arena"],
        ),
        (
            with("distance = 0.3\nobstacles = [{ center = [0.0, 9.0], radius = 0.0 }]\n"),
            &["`safety.obstacles[1].radius`", "must be positive"],
        ),
        (
            with("distance = 1.5\n"),
            &[
                "`safety.distance`",
                "follower 1 and follower 3 start 1.2000 m apart, closer than the 1.5 m",
            ],
        ),
        (
            with("distance = 0.3\nsensing_radius = 0.2\n"),
            &["`safety.sensing_radius`", "0.2 m is too short"],
        ),
        (
            with("distance = 0.3\nradius = 1.0\n"),
            &["safety", "unknown field `radius`"],
        ),
        (
            with("distance = 0.3\nobstacles = [{ center = [-1.5, -1.6], radius = 0.1 }]\n"),
            &[
                "`safety.obstacles[1]`",
                "starts",
                "from the obstacle's edge",
            ],
        ),
        (
            with("distance = 0.3\n").replace("max_speed = 1.0\n", ""),
            &["`safety`", "bounds no |v|", "max_speed"],
        ),
    ];
    for (text, expected) in &cases {
        let message = match Scenario::from_toml(text, "bad.toml", "bad") {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e.to_string(),
        };
        for needle in *expected {
            assert!(message.contains(needle), "{needle:?} not in:\n{message}");
        }
    }
    let bad_filter = with("distance = 0.3\n").replace("filter = \"cbf\"", "filter = \"qp\"");
    let message = Scenario::from_toml(&bad_filter, "bad.toml", "bad")
        .unwrap_err()
        .to_string();
    assert!(message.contains("safety.filter"), "{message}");
}
