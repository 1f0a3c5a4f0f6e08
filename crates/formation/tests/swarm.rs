//! The scenario file's `[swarm]` section: generated followers and graphs, CSV
//! tables, and every rejection reported with its key, position and reason.

mod common;

use common::head;
use formation::estimation::estimator::LeaderEstimate;
use formation::estimation::graph::Topology;
use formation::model::unicycle::Pose;
use formation::scenario::swarm::{self, Links, Shape};
use formation::scenario::{InputFile, Scenario, ScenarioError};
use std::path::{Path, PathBuf};

/// The leader's initial pose in [`common::BASE`].
const LEADER: Pose = Pose::new(2.0, 2.5, 0.6);

/// A scenario whose `[swarm]` (after [`head`], in distributed mode) has the
/// controller, the gains and `keys`.
fn text(keys: &str) -> String {
    let head = head();
    format!("{head}\n[swarm]\ncontroller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\n{keys}\n")
}

/// [`text`] in global mode.
fn global(keys: &str) -> String {
    text(keys).replace("mode = \"distributed\"", "mode = \"global\"")
}

fn load_in(text: &str, dir: &Path) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml_in(text, "swarm.toml", "swarm", dir)
}

fn ok_in(text: &str, dir: &Path) -> Scenario {
    load_in(text, dir).unwrap_or_else(|e| panic!("{e}"))
}

fn ok(text: &str) -> Scenario {
    ok_in(text, Path::new(""))
}

/// A fresh directory for the CSV tables of one test.
fn dir(name: &str) -> PathBuf {
    common::scratch("swarm", name)
}

fn write(dir: &Path, file: &str, content: &str) {
    std::fs::write(dir.join(file), content).unwrap();
}

/// Checks that `text` (CSV tables read from `dir`) is rejected with a problem at
/// `key` whose reason contains `reason`, located on the first line of the
/// `[swarm]` section that contains `marker`.
fn rejects_in(text: &str, dir: &Path, key: &str, reason: &str, marker: &str) -> ScenarioError {
    let e = match load_in(text, dir) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    };
    let Some(problem) = e
        .problems
        .iter()
        .find(|p| p.key == key && p.reason.contains(reason))
    else {
        panic!("no problem at `{key}` with {reason:?}:\n{e}");
    };
    let start = text.find("[swarm]").unwrap_or(0);
    let line = text[..start].lines().count()
        + text[start..]
            .lines()
            .position(|l| l.contains(marker))
            .unwrap_or_else(|| panic!("{marker:?} not in [swarm]"))
        + 1;
    assert_eq!(
        problem.location.map(|(l, _)| l),
        Some(line),
        "wrong line for `{key}`:\n{e}"
    );
    e
}

fn rejects(text: &str, key: &str, reason: &str, marker: &str) -> ScenarioError {
    rejects_in(text, Path::new(""), key, reason, marker)
}

#[test]
fn a_line_swarm_is_the_hand_written_scenario() {
    let generated = ok(&text(
        "followers = 4\nshape = \"line\"\ntopology = \"path\"",
    ));
    let mut hand = String::from(head());
    for i in 1..=4 {
        // p_0 + R(θ_0)·o with o = (−i, 0), written as the loader computes it.
        hand.push_str(&format!(
            "\n[[follower]]\npose = [\"2.0 + (-{i})*cos(0.6) - 0*sin(0.6)\", \
             \"2.5 + (-{i})*sin(0.6) + 0*cos(0.6)\", 0.6]\noffset = [-{i}, 0]\n\
             controller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\n"
        ));
    }
    hand.push_str("\n[topology]\nleader = [1]\nedges = [[1, 2], [2, 3], [3, 4]]\n");
    let hand = ok(&hand);
    assert_eq!(generated.followers, hand.followers);
    let (g, h) = (
        generated.graph.as_ref().unwrap(),
        hand.graph.as_ref().unwrap(),
    );
    assert_eq!(g.edges().collect::<Vec<_>>(), h.edges().collect::<Vec<_>>());
    assert_eq!(g.hears_leader(), h.hears_leader());
    assert_eq!(g.leader_weight(0), h.leader_weight(0));
    assert_eq!(
        g.h_lower().collect::<Vec<_>>(),
        h.h_lower().collect::<Vec<_>>()
    );
    assert!(generated.inputs.is_empty());
}

#[test]
fn defaults_of_a_swarm() {
    let s = ok(&global("followers = 3\nshape = \"wedge\""));
    assert!(s.graph.is_none(), "global mode without a topology");
    assert_eq!(
        s.followers.iter().map(|f| f.offset).collect::<Vec<_>>(),
        [[-1.0, 1.0], [-1.0, -1.0], [-2.0, 2.0]]
    );
    for f in &s.followers {
        assert_eq!(f.estimate, LeaderEstimate::default());
        assert_eq!(f.xi, None);
        let [x, y] = LEADER.body_to_world(f.offset);
        assert_eq!(f.pose, Pose::new(x, y, LEADER.theta));
    }
    // A topology in global mode is checked and kept.
    let s = ok(&global(
        "followers = 3\nshape = \"wedge\"\ntopology = \"star\"",
    ));
    let g = s.graph.unwrap();
    assert_eq!(g.links(), 2);
    assert_eq!(g.hears_leader(), [0]);
    assert_eq!(g.leader_weight(0), 1.0);
}

#[test]
fn every_shape_through_the_file() {
    let cases = [
        ("shape = \"line\"\nspacing = 2", Shape::Line, 2.0),
        ("shape = \"wedge\"", Shape::Wedge, 1.0),
        (
            "shape = \"grid\"\ncolumns = 2",
            Shape::Grid { columns: 2 },
            1.0,
        ),
        ("shape = \"grid\"", Shape::Grid { columns: 3 }, 1.0),
        (
            "shape = \"circle\"\nspacing = \"sqrt(2)\"",
            Shape::Circle,
            2f64.sqrt(),
        ),
        (
            "shape = \"polygon\"\nsides = 4",
            Shape::Polygon { sides: 4 },
            1.0,
        ),
        (
            "shape = \"random\"\nseed = 9\nspacing = 0.5",
            Shape::Random { seed: 9 },
            0.5,
        ),
    ];
    for (keys, shape, spacing) in cases {
        let s = ok(&global(&format!("followers = 8\n{keys}")));
        let offsets: Vec<[f64; 2]> = s.followers.iter().map(|f| f.offset).collect();
        assert_eq!(offsets, swarm::offsets(shape, 8, spacing), "{keys}");
    }
}

#[test]
fn topologies_and_who_hears_the_leader() {
    let links = |keys: &str| {
        let s = ok(&text(&format!(
            "followers = 12\nshape = \"grid\"\ncolumns = 4\n{keys}"
        )));
        let g = s.graph.unwrap();
        (
            g.links(),
            g.hears_leader(),
            g.leader_weight(g.hears_leader()[0]),
        )
    };
    assert_eq!(links("topology = \"path\"").0, 11);
    assert_eq!(links("topology = \"ring\"").0, 12);
    assert_eq!(links("topology = \"star\"").0, 11);
    // 3 rows of 4: 3·3 links within rows, 2·4 between.
    assert_eq!(links("topology = \"grid\"").0, 17);
    assert_eq!(links("topology = \"geometric\"\nradius = 1").0, 17);
    // Diagonals too: 17 + 2·(2·3).
    assert_eq!(links("topology = \"geometric\"\nradius = 1.5").0, 29);
    let (_, hearing, w) = links("topology = \"path\"\nleaders = 3\nleader_weight = 2.5");
    assert_eq!((hearing, w), (vec![0, 1, 2], 2.5));
    // The front row is nearest the leader, its middle two first.
    let (_, hearing, _) = links("topology = \"path\"\nhears_leader = \"nearest\"\nleaders = 2");
    assert_eq!(hearing, [1, 2]);
    let (_, hearing, _) = links("topology = \"path\"\nhears_leader = \"all\"");
    assert_eq!(hearing, (0..12).collect::<Vec<_>>());
    let s = ok(&text(
        "followers = 12\nshape = \"grid\"\ncolumns = 4\ntopology = \"nearest\"\nneighbours = 2\nweight = 0.5",
    ));
    let g = s.graph.unwrap();
    let offsets: Vec<[f64; 2]> = s.followers.iter().map(|f| f.offset).collect();
    let expected = swarm::links(Links::Nearest { k: 2 }, &offsets, 0.5);
    assert_eq!(g.links(), expected.len());
    assert!(g.edges().all(|(_, _, w)| w == 0.5));
}

#[test]
fn estimates_and_per_swarm_xi() {
    let s = ok(&text(
        "followers = 2\nshape = \"line\"\ntopology = \"path\"\nestimate = \"leader\"\nxi = [1, 2, 3]\ncontroller = \"backstepping\"",
    )
    .replace("controller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\n", "gains = [2.0, 3.0, 5.0]\n"));
    for f in &s.followers {
        assert_eq!(f.estimate.pose, LEADER);
        assert_eq!(f.estimate.speed, 0.0);
        assert_eq!(f.xi, Some([1.0, 2.0, 3.0]));
        assert!(matches!(
            f.controller,
            formation::control::tracking::Controller::Backstepping(_)
        ));
    }
    let s = ok(&text(
        "followers = 2\nshape = \"line\"\ntopology = \"path\"\nestimate = [1, 2, \"pi\", 4]",
    ));
    assert_eq!(
        s.followers[1].estimate,
        LeaderEstimate {
            pose: Pose::new(1.0, 2.0, std::f64::consts::PI),
            speed: 4.0
        }
    );
}

#[test]
fn jitter_is_reproducible_and_seeded() {
    let poses = |seed: u64| {
        ok(&text(&format!(
            "followers = 20\nshape = \"circle\"\ntopology = \"ring\"\ninitial = \"jitter\"\njitter = [0.5, 0.1]\nseed = {seed}"
        )))
        .followers
        .iter()
        .map(|f| f.pose)
        .collect::<Vec<_>>()
    };
    assert_eq!(poses(1), poses(1));
    assert_ne!(poses(1), poses(2));
    let s = ok(&text(
        "followers = 20\nshape = \"circle\"\ntopology = \"ring\"",
    ));
    for (f, p) in s.followers.iter().zip(poses(1)) {
        assert!((f.pose.x - p.x).abs() <= 0.5 && (f.pose.y - p.y).abs() <= 0.5);
        assert!((f.pose.theta - p.theta).abs() <= 0.1);
    }
    // The default seed is 0.
    let zero = |seed: &str| {
        ok(&text(&format!(
            "followers = 5\nshape = \"line\"\ntopology = \"path\"\ninitial = \"jitter\"\njitter = [1, 1]\n{seed}"
        )))
        .followers
    };
    assert_eq!(zero(""), zero("seed = 0"));
}

#[test]
fn csv_tables_are_read_next_to_the_scenario() {
    let d = dir("tables");
    write(
        &d,
        "offsets.csv",
        "x,y\n-1, 1\n-1,-1\n\n# the back row\n-2,0.5\n-2,-0.5\n",
    );
    write(&d, "edges.csv", "i,j,w\n1,2\n2,3,0.5\n3,4,2\n");
    write(
        &d,
        "poses.csv",
        "x,y,theta\n0,0,0\n1,1,1\n2,2,2\n3,3,\"pi\"\n",
    );
    let keys = "followers = 4\nshape = \"csv\"\noffsets = \"offsets.csv\"\ntopology = \"csv\"\nedges = \"edges.csv\"\nweight = 3\ninitial = \"csv\"\nposes = \"poses.csv\"";
    let scenario = text(keys);
    // `pi` is no number in a CSV table.
    rejects_in(
        &scenario,
        &d,
        "swarm.poses",
        "poses.csv:5: field 3: \"pi\" is not a number",
        "poses =",
    );
    write(&d, "poses.csv", "0,0,0\n1,1,1\n2,2,2\n3,3,3.5\n");
    std::fs::write(d.join("scenario.toml"), &scenario).unwrap();
    let s = Scenario::load(&d.join("scenario.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        s.followers.iter().map(|f| f.offset).collect::<Vec<_>>(),
        [[-1.0, 1.0], [-1.0, -1.0], [-2.0, 0.5], [-2.0, -0.5]]
    );
    assert_eq!(s.followers[3].pose, Pose::new(3.0, 3.0, 3.5));
    let g = s.graph.unwrap();
    assert_eq!(
        g.edges().collect::<Vec<_>>(),
        [(0, 1, 3.0), (1, 2, 0.5), (2, 3, 2.0)]
    );
    let input = |key: &str, file: &str| InputFile {
        key: key.to_owned(),
        written: file.to_owned(),
        path: d.join(file),
    };
    assert_eq!(
        s.inputs,
        [
            input("swarm.offsets", "offsets.csv"),
            input("swarm.edges", "edges.csv"),
            input("swarm.poses", "poses.csv"),
        ]
    );
}

#[test]
fn unknown_and_misplaced_keys() {
    let base = "followers = 4\nshape = \"line\"\ntopology = \"path\"";
    let e = rejects(
        &text(&format!("{base}\nradiuss = 2")),
        "swarm.radiuss",
        "unknown field `radiuss`",
        "radiuss",
    );
    assert_eq!(e.problems.len(), 1);
    let misplaced = [
        (
            "radius = 2",
            "swarm.radius",
            "applies only to topology = \"geometric\"",
        ),
        (
            "neighbours = 2",
            "swarm.neighbours",
            "applies only to topology = \"nearest\"",
        ),
        (
            "edges = \"e.csv\"",
            "swarm.edges",
            "applies only to topology = \"csv\"",
        ),
        (
            "columns = 2",
            "swarm.columns",
            "applies only to shape = \"grid\" or topology = \"grid\"",
        ),
        (
            "sides = 5",
            "swarm.sides",
            "applies only to shape = \"polygon\"",
        ),
        (
            "offsets = \"o.csv\"",
            "swarm.offsets",
            "applies only to shape = \"csv\"",
        ),
        (
            "seed = 1",
            "swarm.seed",
            "applies only to shape = \"random\" or initial = \"jitter\"",
        ),
        (
            "jitter = [1, 1]",
            "swarm.jitter",
            "applies only to initial = \"jitter\"",
        ),
        (
            "poses = \"p.csv\"",
            "swarm.poses",
            "applies only to initial = \"csv\"",
        ),
        (
            "hears_leader = \"all\"\nleaders = 2",
            "swarm.leaders",
            "applies only to hears_leader = \"first\" or \"nearest\"",
        ),
    ];
    for (extra, key, reason) in misplaced {
        let marker = extra.lines().last().unwrap();
        rejects(&text(&format!("{base}\n{extra}")), key, reason, marker);
    }
    rejects(
        &text(
            "followers = 4\nshape = \"csv\"\noffsets = \"o.csv\"\ntopology = \"path\"\nspacing = 2",
        ),
        "swarm.spacing",
        "applies only to shape = \"line\", \"wedge\", \"grid\", \"circle\", \"polygon\" or \"random\"",
        "spacing",
    );
    // Without a topology the graph's keys do not apply.
    for extra in [
        "weight = 2",
        "leaders = 2",
        "leader_weight = 2",
        "hears_leader = \"all\"",
    ] {
        rejects(
            &global(&format!("followers = 4\nshape = \"line\"\n{extra}")),
            &format!("swarm.{}", extra.split(' ').next().unwrap()),
            "applies only to a topology (swarm.topology)",
            extra,
        );
    }
}

#[test]
fn missing_and_bad_values() {
    let cases = [
        (
            "followers = 0\nshape = \"line\"\ntopology = \"path\"",
            "swarm.followers",
            "must be at least 1, found 0",
            "followers",
        ),
        (
            "followers = 10000001\nshape = \"line\"\ntopology = \"path\"",
            "swarm.followers",
            "must be at most 10000000",
            "followers",
        ),
        (
            "followers = 4\nshape = \"line\"",
            "swarm.topology",
            "missing: required in distributed mode",
            "[swarm]",
        ),
        (
            "followers = 4\nshape = \"polygon\"\ntopology = \"path\"",
            "swarm.sides",
            "missing: required with shape = \"polygon\"",
            "[swarm]",
        ),
        (
            "followers = 4\nshape = \"polygon\"\nsides = 2\ntopology = \"path\"",
            "swarm.sides",
            "must be at least 3, found 2",
            "sides",
        ),
        (
            "followers = 4\nshape = \"csv\"\ntopology = \"path\"",
            "swarm.offsets",
            "missing: required with shape = \"csv\"",
            "[swarm]",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"geometric\"",
            "swarm.radius",
            "missing: required with topology = \"geometric\"",
            "[swarm]",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"nearest\"",
            "swarm.neighbours",
            "missing: required with topology = \"nearest\"",
            "[swarm]",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"csv\"",
            "swarm.edges",
            "missing: required with topology = \"csv\"",
            "[swarm]",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"path\"\ninitial = \"jitter\"",
            "swarm.jitter",
            "missing: required with initial = \"jitter\"",
            "[swarm]",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"path\"\ninitial = \"csv\"",
            "swarm.poses",
            "missing: required with initial = \"csv\"",
            "[swarm]",
        ),
        (
            "followers = 2\nshape = \"line\"\ntopology = \"ring\"",
            "swarm.topology",
            "a ring needs at least 3 followers, found 2",
            "topology",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"nearest\"\nneighbours = 4",
            "swarm.neighbours",
            "4 is too many: there are 3 other followers",
            "neighbours",
        ),
        (
            "followers = 400\nshape = \"line\"\ntopology = \"nearest\"\nneighbours = 51",
            "swarm.neighbours",
            "must be at most 50, found 51",
            "neighbours",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"geometric\"\nradius = 0",
            "swarm.radius",
            "must be positive, found 0",
            "radius",
        ),
        (
            "followers = 4\nshape = \"line\"\nspacing = \"-1\"\ntopology = \"path\"",
            "swarm.spacing",
            "must be positive, found -1",
            "spacing",
        ),
        (
            "followers = 4\nshape = \"grid\"\ncolumns = 0\ntopology = \"path\"",
            "swarm.columns",
            "must be at least 1, found 0",
            "columns",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"path\"\nweight = 0",
            "swarm.weight",
            "must be positive",
            "weight",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"path\"\nleader_weight = -2",
            "swarm.leader_weight",
            "must be positive",
            "leader_weight",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"path\"\nleaders = 5",
            "swarm.leaders",
            "must be at most 4, found 5",
            "leaders",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"path\"\ninitial = \"jitter\"\njitter = [-1, 0]",
            "swarm.jitter[1]",
            "must not be negative",
            "jitter =",
        ),
        (
            "followers = 4\nshape = \"random\"\nseed = -3\ntopology = \"path\"",
            "swarm.seed",
            "must be at least 0, found -3",
            "seed",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"path\"\nestimate = \"lead\"",
            "swarm.estimate",
            "expected 3 or 4 numbers or \"leader\", found \"lead\"",
            "estimate",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"path\"\nestimate = [1, 2]",
            "swarm.estimate",
            "expected 3 or 4 numbers, found 2",
            "estimate",
        ),
        (
            "followers = 4\nshape = \"line\"\ntopology = \"path\"\nxi = [1, 0, 1]",
            "swarm.xi[2]",
            "must be positive",
            "xi",
        ),
    ];
    for (keys, key, reason, marker) in cases {
        rejects(&text(keys), key, reason, marker);
    }
    // Structure: a wrong type or an unknown name.
    let e = load_in(
        &text("followers = 4.5\nshape = \"line\"\ntopology = \"path\""),
        Path::new(""),
    )
    .unwrap_err();
    assert_eq!(e.problems[0].key, "swarm.followers", "{e}");
    let e = load_in(
        &text("followers = 4\nshape = \"square\"\ntopology = \"path\""),
        Path::new(""),
    )
    .unwrap_err();
    assert_eq!(e.problems[0].key, "swarm.shape", "{e}");
    assert!(
        e.problems[0].reason.contains("unknown variant `square`"),
        "{e}"
    );
    let e = load_in(
        &format!("{}\n[swarm]\nfollowers = 4\nshape = \"line\"\n", head()),
        Path::new(""),
    )
    .unwrap_err();
    assert_eq!(e.problems[0].key, "swarm.controller", "{e}");
}

#[test]
fn a_swarm_replaces_followers_and_topology() {
    let keys = "followers = 4\nshape = \"line\"\ntopology = \"path\"";
    let follower = "\n[[follower]]\npose = [0, 0, 0]\noffset = [-1, 0]\ncontroller = \"bioinspired\"\ngains = [1, 1, 1]\n";
    rejects(
        &format!("{}{follower}", text(keys)),
        "swarm",
        "cannot be combined with [[follower]] tables",
        "[swarm]",
    );
    let e = rejects(
        &format!("{}\n[topology]\nleader = [1]\n", text(keys)),
        "swarm",
        "cannot be combined with [topology] (line",
        "[swarm]",
    );
    assert_eq!(e.problems.len(), 1, "{e}");
}

#[test]
fn graph_problems_are_reported_on_the_swarm_keys() {
    rejects(
        &text(
            "followers = 6\nshape = \"line\"\nspacing = 1\ntopology = \"geometric\"\nradius = 0.5",
        ),
        "swarm.radius",
        "the follower graph is not connected (Assumption 2): followers {1} | {2} | {3} | {4} | {5} | {6} are cut off from each other; a larger radius links more followers",
        "radius",
    );
    // Two clusters of three: nearest neighbours stay within each.
    let d = dir("clusters");
    write(&d, "o.csv", "0,1\n0,2\n0,3\n100,1\n100,2\n100,3\n");
    rejects_in(
        &text(
            "followers = 6\nshape = \"csv\"\noffsets = \"o.csv\"\ntopology = \"nearest\"\nneighbours = 2",
        ),
        &d,
        "swarm.neighbours",
        "followers {1, 2, 3} | {4, 5, 6} are cut off from each other; more neighbours link more followers",
        "neighbours",
    );
    // 200 followers all within the radius: 19 900 pairs.
    let e = rejects(
        &text("followers = 200\nshape = \"random\"\ntopology = \"geometric\"\nradius = 100"),
        "swarm.radius",
        "radius = 100 links 19900 pairs of followers, more than 50·n = 10000; use a smaller radius (about 70.8 or less",
        "radius",
    );
    assert_eq!(e.problems.len(), 1, "{e}");
}

#[test]
fn csv_problems_name_the_key_the_file_the_line_and_the_reason() {
    let d = dir("bad");
    let keys = "followers = 4\nshape = \"csv\"\noffsets = \"offsets.csv\"\ntopology = \"path\"";
    let scenario = text(keys);
    let missing = d.join("offsets.csv");
    rejects_in(
        &scenario,
        &d,
        "swarm.offsets",
        &format!("cannot read {}", missing.display()),
        "offsets =",
    );
    write(&d, "offsets.csv", "x,y\n1,2\n3,4,5\n1,\n-1,inf\n");
    let e = rejects_in(
        &scenario,
        &d,
        "swarm.offsets",
        "offsets.csv:3: expected 2 numbers, found 3",
        "offsets =",
    );
    let reasons: Vec<&str> = e.problems.iter().map(|p| p.reason.as_str()).collect();
    assert_eq!(
        reasons,
        [
            "offsets.csv:3: expected 2 numbers, found 3",
            "offsets.csv:4: field 2: \"\" is not a number",
            "offsets.csv:5: field 2: inf is not a finite number",
        ]
    );
    let shown = format!("{e}");
    assert!(
        shown.contains(
            "swarm.toml:35:11: `swarm.offsets`: offsets.csv:3: expected 2 numbers, found 3"
        ),
        "{shown}"
    );
    write(&d, "offsets.csv", "1,2\n3,4\n5,6\n");
    rejects_in(
        &scenario,
        &d,
        "swarm.offsets",
        "offsets.csv: 3 rows, expected 4 (one per follower)",
        "offsets =",
    );
    // Only the first 10 bad rows are listed.
    write(&d, "offsets.csv", &"a,b\n".repeat(14));
    let e = rejects_in(
        &scenario,
        &d,
        "swarm.offsets",
        "offsets.csv: … and 4 more bad rows",
        "offsets =",
    );
    assert_eq!(e.problems.len(), 11);
    write(&d, "offsets.csv", "1,2\n0,0\n1,2\n3,-0.5\n");
    let e = rejects_in(
        &scenario,
        &d,
        "swarm.offsets",
        "followers 1 and 3 share the formation point (1, 2)",
        "offsets =",
    );
    assert!(
        e.problems
            .iter()
            .any(|p| p.reason == "follower 2 sits at the leader's point (0, 0)"),
        "{e}"
    );

    write(&d, "offsets.csv", "1,2\n3,4\n5,6\n7,8\n");
    let keys = "followers = 4\nshape = \"csv\"\noffsets = \"offsets.csv\"\ntopology = \"csv\"\nedges = \"edges.csv\"";
    let scenario = text(keys);
    write(&d, "edges.csv", "i,j\n1,2\n2,3\n2,1\n3,3\n3,4\n");
    let e = rejects_in(
        &scenario,
        &d,
        "swarm.edges",
        "edges.csv:4: duplicate edge 2–1 (already on line 2; edges are undirected)",
        "edges =",
    );
    assert!(
        e.problems
            .iter()
            .any(|p| p.reason == "edges.csv:5: edge from follower 3 to itself"),
        "{e}"
    );
    write(
        &d,
        "edges.csv",
        &format!("{}2,3\n3,4\n", "1,2\n".repeat(13)),
    );
    let e = rejects_in(
        &scenario,
        &d,
        "swarm.edges",
        "edges.csv: … and 2 more bad rows",
        "edges =",
    );
    assert_eq!(e.problems.len(), 11, "{e}");
    assert_eq!(
        e.problems[0].reason,
        "edges.csv:2: duplicate edge 1–2 (already on line 1; edges are undirected)"
    );
    write(&d, "edges.csv", "1,2\n2,5\n0,1\n1,x\n1,2,3,4\n3,4,0\n");
    let e = rejects_in(
        &scenario,
        &d,
        "swarm.edges",
        "edges.csv:2: follower 5 does not exist (there are 4, numbered from 1)",
        "edges =",
    );
    let reasons: Vec<&str> = e.problems.iter().map(|p| p.reason.as_str()).collect();
    assert_eq!(
        reasons,
        [
            "edges.csv:2: follower 5 does not exist (there are 4, numbered from 1)",
            "edges.csv:3: follower 0 does not exist (there are 4, numbered from 1)",
            "edges.csv:4: field 2: \"x\" is not a follower number (an integer from 1)",
            "edges.csv:5: expected 2 or 3 fields (i,j or i,j,w), found 4",
            "edges.csv:6: field 3: the weight must be positive, found 0",
        ],
        "connectivity is judged only on a complete table"
    );
    write(&d, "edges.csv", "1,2\n3,4\n");
    rejects_in(
        &scenario,
        &d,
        "swarm.edges",
        "edges.csv: the follower graph is not connected (Assumption 2): followers {1, 2} | {3, 4}",
        "edges =",
    );
}

#[test]
fn the_swarm_examples_validate() {
    let scenarios = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"));
    let s =
        Scenario::load(&scenarios.join("swarm-geometric.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.followers.len() >= 100);
    assert!(s.graph.is_some());
    // The graph's `H` is factored as a dense matrix, which is slow for the
    // 10 000 followers of the grid example: check it with fewer.
    let grid = std::fs::read_to_string(scenarios.join("swarm-grid.toml")).unwrap();
    assert!(grid.contains("followers = 10000\n"));
    let small = grid.replace("followers = 10000\n", "followers = 400\n");
    let s = ok_in(&small, scenarios);
    assert_eq!(s.followers.len(), 400);
    assert_eq!(s.graph.unwrap().links(), 2 * 20 * 19);
}

#[test]
fn a_million_followers_are_generated_in_linear_time() {
    let n = 1_000_000;
    let s = ok(&global(&format!("followers = {n}\nshape = \"grid\"")));
    assert_eq!(s.followers.len(), n);
    assert_eq!(s.followers[n - 1].offset, [-1000.0, -499.5]);
    // The grid topology of the same size passes the graph's checks.
    let offsets: Vec<[f64; 2]> = s.followers.iter().map(|f| f.offset).collect();
    let topology = Topology {
        followers: n,
        leader: vec![(0, 1.0)],
        edges: swarm::links(Links::Grid { columns: 1000 }, &offsets, 1.0),
    };
    assert_eq!(topology.edges.len(), 2 * 1000 * 999);
    assert!(topology.problems().is_empty());
}
