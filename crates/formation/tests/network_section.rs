//! The scenario file's `[network]` section: defaults, overrides, and every
//! rejection reported with its key path and position.

mod common;

use common::{BASE, leader_only};
use formation::scenario::{Scenario, ScenarioError};
use formation::transport::network::LinkSpec;

fn with(base: &str, extra: &str) -> String {
    format!("{base}\n{extra}\n")
}

fn load(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml(text, "net.toml", "net")
}

fn ok(extra: &str) -> Scenario {
    load(&with(BASE, extra)).unwrap_or_else(|e| panic!("{e}"))
}

fn err(text: &str) -> ScenarioError {
    match load(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

/// 1-based line of the first line of `text` containing `marker`, after `skip` lines.
fn line_of(text: &str, marker: &str, skip: usize) -> usize {
    text.lines()
        .enumerate()
        .skip(skip)
        .find(|(_, l)| l.contains(marker))
        .map(|(i, _)| i + 1)
        .unwrap_or_else(|| panic!("{marker:?} not in the text"))
}

/// Checks that the formation preset plus `extra` is rejected with a problem at
/// `key` whose reason contains `reason`, located on the line of the appended text
/// that contains `marker` (or the section's header with `marker` = `"[network]"`).
fn rejects(extra: &str, key: &str, reason: &str, marker: &str) -> ScenarioError {
    rejects_in(BASE, extra, key, reason, marker)
}

fn rejects_in(base: &str, extra: &str, key: &str, reason: &str, marker: &str) -> ScenarioError {
    let text = with(base, extra);
    let e = err(&text);
    let found = e
        .problems
        .iter()
        .find(|p| p.key == key && p.reason.contains(reason));
    let Some(problem) = found else {
        panic!("no problem at `{key}` with {reason:?}:\n{e}");
    };
    let line = line_of(&text, marker, base.lines().count());
    match problem.location {
        Some((l, _)) => assert_eq!(l, line, "wrong line for `{key}`:\n{e}"),
        None => panic!("no location for `{key}`:\n{e}"),
    }
    let shown = e.to_string();
    assert!(
        shown.contains(&format!("net.toml:{line}:")) && shown.contains(&format!("`{key}`")),
        "{shown}"
    );
    e
}

#[test]
fn without_network_there_is_none() {
    let s = load(BASE).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.network.is_none());
}

#[test]
fn defaults_when_keys_are_absent() {
    let s = ok("[network]\nperiod = 0.02");
    let net = s.network.unwrap_or_else(|| panic!("no network"));
    assert_eq!(net.period, 0.02);
    assert_eq!(net.timeout, 5.0 * 0.02);
    assert_eq!(net.seed, 0);
    assert_eq!(
        net.link,
        LinkSpec {
            latency: 0.0,
            jitter: 0.0,
            loss: 0.0
        }
    );
    assert!(net.overrides.is_empty());
    assert_eq!((net.position_noise, net.heading_noise), (0.0, 0.0));
    assert!(net.failures.is_empty());
    assert_eq!(net.failure_time(1), None);
    assert_eq!(net.link_spec(0, 1), net.link);
}

#[test]
fn every_key_is_read() {
    let s = ok(r#"
[network]
period = 0.02
latency = "1/20"
jitter = 0.01
loss = 0.2
seed = 7
timeout = 0.1
noise = { position = 0.01, heading = 0.002 }
failures = [{ robot = 3, at = 20.0 }, { robot = 0, at = "10*2.5" }]

[[network.link]]
from = 0
to = 1
latency = 0.1

[[network.link]]
from = 2
to = 3
jitter = 0.03
loss = 0.5
"#);
    let net = s.network.unwrap_or_else(|| panic!("no network"));
    assert_eq!(net.period, 0.02);
    assert_eq!(net.timeout, 0.1);
    assert_eq!(net.seed, 7);
    let defaults = LinkSpec {
        latency: 0.05,
        jitter: 0.01,
        loss: 0.2,
    };
    assert_eq!(net.link, defaults);
    assert_eq!((net.position_noise, net.heading_noise), (0.01, 0.002));
    assert_eq!(net.failures, vec![(3, 20.0), (0, 25.0)]);
    assert_eq!(net.failure_time(3), Some(20.0));
    assert_eq!(net.failure_time(0), Some(25.0));
    assert_eq!(net.failure_time(1), None);
    // Unset keys of an override keep the section's values.
    let first = LinkSpec {
        latency: 0.1,
        ..defaults
    };
    let second = LinkSpec {
        latency: 0.05,
        jitter: 0.03,
        loss: 0.5,
    };
    assert_eq!(net.overrides, vec![(0, 1, first), (2, 3, second)]);
    assert_eq!(net.link_spec(0, 1), first);
    assert_eq!(net.link_spec(2, 3), second);
    // Overrides are directed.
    assert_eq!(net.link_spec(3, 2), defaults);
    assert_eq!(net.link_spec(1, 2), defaults);
}

#[test]
fn links_between_robots_that_communicate_are_accepted() {
    let s = ok(r#"
[network]
period = 0.05
[[network.link]]
from = 1
to = 2
[[network.link]]
from = 2
to = 1
[[network.link]]
from = 3
to = 2
[[network.link]]
from = 2
to = 3
[[network.link]]
from = 0
to = 1
"#);
    let net = s.network.unwrap_or_else(|| panic!("no network"));
    assert_eq!(net.overrides.len(), 5);
}

#[test]
fn without_followers_a_network_is_fine() {
    let alone = leader_only();
    let text = with(
        &alone,
        "[network]\nperiod = 0.01\nfailures = [{ robot = 0, at = 3 }]",
    );
    let s = load(&text).unwrap_or_else(|e| panic!("{e}"));
    let net = s.network.unwrap_or_else(|| panic!("no network"));
    assert_eq!(net.failures, vec![(0, 3.0)]);
    rejects_in(
        &alone,
        "[network]\nperiod = 0.01\nfailures = [{ robot = 1, at = 3 }]",
        "network.failures[1].robot",
        "robot 1 does not exist (there are no followers",
        "failures",
    );
}

#[test]
fn period_must_be_positive() {
    rejects(
        "[network]\nperiod = 0",
        "network.period",
        "must be positive",
        "period",
    );
    rejects(
        "[network]\nperiod = \"-0.02\"",
        "network.period",
        "must be positive, found -0.02",
        "period",
    );
}

#[test]
fn period_must_be_a_whole_multiple_of_dt() {
    rejects(
        "[network]\nperiod = 0.0125",
        "network.period",
        "0.0125 is not a whole multiple of dt = 0.01",
        "period",
    );
    rejects(
        "[network]\nperiod = 0.0004",
        "network.period",
        "not a whole multiple of dt",
        "period",
    );
    // dt itself is a whole multiple.
    ok("[network]\nperiod = 0.01");
}

#[test]
fn period_is_required() {
    let e = err(&with(BASE, "[network]\nlatency = 0.1"));
    assert_eq!(e.problems.len(), 1, "{e}");
    assert_eq!(e.problems[0].key, "network.period");
    assert!(e.problems[0].reason.contains("missing"), "{e}");
}

#[test]
fn negative_latency_and_jitter_are_rejected() {
    rejects(
        "[network]\nperiod = 0.02\nlatency = -0.05",
        "network.latency",
        "must not be negative",
        "latency",
    );
    rejects(
        "[network]\nperiod = 0.02\njitter = -0.01",
        "network.jitter",
        "must not be negative",
        "jitter",
    );
    ok("[network]\nperiod = 0.02\nlatency = 0\njitter = 0");
}

#[test]
fn loss_must_be_in_zero_one() {
    for bad in ["1", "1.5", "-0.1"] {
        rejects(
            &format!("[network]\nperiod = 0.02\nloss = {bad}"),
            "network.loss",
            "must be at least 0 and less than 1",
            "loss",
        );
    }
    ok("[network]\nperiod = 0.02\nloss = 0.999");
    ok("[network]\nperiod = 0.02\nloss = 0");
}

#[test]
fn timeout_must_be_positive() {
    for bad in ["0", "-0.1"] {
        rejects(
            &format!("[network]\nperiod = 0.02\ntimeout = {bad}"),
            "network.timeout",
            "must be positive",
            "timeout",
        );
    }
}

#[test]
fn negative_noise_is_rejected() {
    rejects(
        "[network]\nperiod = 0.02\nnoise = { position = -0.01 }",
        "network.noise.position",
        "must not be negative",
        "noise",
    );
    rejects(
        "[network]\nperiod = 0.02\nnoise = { heading = -0.002 }",
        "network.noise.heading",
        "must not be negative",
        "noise",
    );
    let s = ok("[network]\nperiod = 0.02\nnoise = { heading = 0.5 }");
    let net = s.network.unwrap_or_else(|| panic!("no network"));
    assert_eq!((net.position_noise, net.heading_noise), (0.0, 0.5));
}

#[test]
fn seed_is_a_non_negative_integer() {
    rejects(
        "[network]\nperiod = 0.02\nseed = -1",
        "network.seed",
        "must not be negative, found -1",
        "seed",
    );
    for bad in ["1.0", "\"7\""] {
        let e = err(&with(
            BASE,
            &format!("[network]\nperiod = 0.02\nseed = {bad}"),
        ));
        assert!(e.problems.iter().any(|p| p.key == "network.seed"), "{e}");
    }
    let s = ok("[network]\nperiod = 0.02\nseed = 9223372036854775807");
    assert_eq!(s.network.map(|n| n.seed), Some(i64::MAX as u64));
}

#[test]
fn failures_of_robots_that_do_not_exist_are_rejected() {
    rejects(
        "[network]\nperiod = 0.02\nfailures = [{ robot = 4, at = 1 }]",
        "network.failures[1].robot",
        "robot 4 does not exist (robots are 0, the leader, and followers 1…3)",
        "failures",
    );
    rejects(
        "[network]\nperiod = 0.02\nfailures = [{ robot = 1, at = 1 }, { robot = -1, at = 1 }]",
        "network.failures[2].robot",
        "robot -1 does not exist",
        "failures",
    );
    let e = err(&with(
        BASE,
        "[network]\nperiod = 0.02\nfailures = [{ robot = 1.0, at = 1 }]",
    ));
    assert!(
        e.problems
            .iter()
            .any(|p| p.key == "network.failures[1].robot"),
        "{e}"
    );
}

#[test]
fn failure_times_must_not_be_negative() {
    rejects(
        "[network]\nperiod = 0.02\nfailures = [{ robot = 2, at = -1 }]",
        "network.failures[1].at",
        "must not be negative",
        "failures",
    );
    ok("[network]\nperiod = 0.02\nfailures = [{ robot = 2, at = 0 }]");
}

#[test]
fn a_robot_fails_once() {
    rejects(
        "[network]\nperiod = 0.02\nfailures = [\n  { robot = 2, at = 1 },\n  { robot = 3, at = 1 },\n  { robot = 2, at = 5 },\n]",
        "network.failures[3].robot",
        "robot 2 already fails in network.failures[1]",
        "at = 5",
    );
}

#[test]
fn links_name_existing_robots() {
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 1\nto = 4",
        "network.link[1].to",
        "robot 4 does not exist",
        "to = 4",
    );
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 0\nto = 1\n[[network.link]]\nfrom = -2\nto = 1",
        "network.link[2].from",
        "robot -2 does not exist",
        "from = -2",
    );
}

#[test]
fn a_link_from_a_robot_to_itself_is_rejected() {
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 0\nto = 1\n[[network.link]]\nfrom = 2\nto = 2",
        "network.link[2].to",
        "a link from robot 2 to itself",
        "to = 2",
    );
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 0\nto = 0",
        "network.link[1].to",
        "a link from robot 0 to itself",
        "to = 0",
    );
}

#[test]
fn links_between_robots_that_do_not_communicate_are_rejected() {
    // 1 and 3 are not an edge.
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 1\nto = 3",
        "network.link[1].to",
        "followers 1 and 3 do not communicate",
        "to = 3",
    );
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 3\nto = 1",
        "network.link[1].to",
        "followers 3 and 1 do not communicate",
        "to = 1",
    );
    // Follower 2 does not hear the leader.
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 0\nto = 2",
        "network.link[1].to",
        "follower 2 does not hear the leader",
        "to = 2",
    );
    // Followers never send to the leader, not even follower 1.
    for from in [1, 2] {
        rejects(
            &format!("[network]\nperiod = 0.02\n[[network.link]]\nfrom = {from}\nto = 0"),
            "network.link[1].to",
            "followers never send to the leader",
            "to = 0",
        );
    }
}

#[test]
fn the_same_link_twice_is_rejected() {
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 1\nto = 2\nloss = 0.1\n[[network.link]]\nfrom = 1 # again\nto = 2\nloss = 0.3",
        "network.link[2]",
        "the link 1→2 is already given in network.link[1]",
        "# again",
    );
}

#[test]
fn link_overrides_are_checked() {
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 1\nto = 2\nlatency = -1",
        "network.link[1].latency",
        "must not be negative",
        "latency = -1",
    );
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 1\nto = 2\njitter = -1",
        "network.link[1].jitter",
        "must not be negative",
        "jitter = -1",
    );
    rejects(
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 1\nto = 2\nloss = 1",
        "network.link[1].loss",
        "must be at least 0 and less than 1",
        "loss = 1",
    );
}

#[test]
fn a_link_must_name_both_ends() {
    let e = err(&with(
        BASE,
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 1\nlatency = 0.1",
    ));
    assert_eq!(e.problems.len(), 1, "{e}");
    assert_eq!(e.problems[0].key, "network.link[1].to");
    assert!(e.problems[0].reason.contains("missing"), "{e}");
}

#[test]
fn unknown_keys_are_rejected() {
    for (extra, key) in [
        ("[network]\nperiod = 0.02\nlatncy = 0.1", "network.latncy"),
        (
            "[network]\nperiod = 0.02\nnoise = { position = 0.1, speed = 1 }",
            "network.noise.speed",
        ),
        (
            "[network]\nperiod = 0.02\nfailures = [{ robot = 1, at = 1, until = 2 }]",
            "network.failures[1].until",
        ),
        (
            "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 0\nto = 1\ndelay = 0.1",
            "network.link[1].delay",
        ),
    ] {
        let e = err(&with(BASE, extra));
        assert_eq!(e.problems.len(), 1, "{e}");
        assert_eq!(e.problems[0].key, key, "{e}");
        assert!(e.problems[0].reason.contains("unknown field"), "{e}");
    }
}

#[test]
fn global_mode_has_no_network() {
    let base = BASE.replace("mode = \"distributed\"", "mode = \"global\"");
    assert_ne!(base, BASE);
    let e = rejects_in(
        &base,
        "[network]\nperiod = 0.02",
        "network",
        "the network carries the estimator's messages; global mode has none",
        "[network]",
    );
    assert_eq!(e.problems.len(), 1, "{e}");
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = with(
        BASE,
        r#"[network]
period = 0.0125
latency = -1
jitter = -1
loss = 2
seed = -3
timeout = 0
noise = { position = -1, heading = -1 }
failures = [{ robot = 7, at = -1 }, { robot = 1, at = 0 }, { robot = 1, at = 1 }]
[[network.link]]
from = 1
to = 3
[[network.link]]
from = 9
to = 0
"#,
    );
    let e = err(&text);
    let keys: Vec<&str> = e.problems.iter().map(|p| p.key.as_str()).collect();
    assert_eq!(
        keys,
        [
            "network.period",
            "network.latency",
            "network.jitter",
            "network.loss",
            "network.seed",
            "network.timeout",
            "network.noise.position",
            "network.noise.heading",
            "network.failures[1].robot",
            "network.failures[1].at",
            "network.failures[3].robot",
            "network.link[1].to",
            "network.link[2].from",
        ],
        "{e}"
    );
    assert!(e.problems.iter().all(|p| p.location.is_some()), "{e}");
}

#[test]
fn locations_are_exact() {
    let text = with(
        BASE,
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 1\nto   = 3",
    );
    let e = err(&text);
    let line = text.lines().count();
    assert_eq!(e.problems.len(), 1, "{e}");
    assert_eq!(e.problems[0].location, Some((line, 8)), "{e}");
    assert!(
        e.to_string().contains(&format!(
            "net.toml:{line}:8: `network.link[1].to`: followers 1 and 3"
        )),
        "{e}"
    );
}

#[test]
fn links_are_not_judged_against_an_invalid_topology() {
    // The topology itself is wrong (a follower that does not exist); the link's
    // robots exist, so the only problem is the topology's.
    let base = BASE.replace("edges = [[1, 2], [2, 3]]", "edges = [[1, 2], [2, 5]]");
    assert_ne!(base, BASE);
    let e = err(&with(
        &base,
        "[network]\nperiod = 0.02\n[[network.link]]\nfrom = 1\nto = 3",
    ));
    let keys: Vec<&str> = e.problems.iter().map(|p| p.key.as_str()).collect();
    assert_eq!(keys, ["topology.edges[2]"], "{e}");
}

#[test]
fn faults_silence_and_recovery_are_read_with_their_defaults() {
    use formation::transport::faults::{Outage, Partition};
    let plain = ok("[network]\nperiod = 0.02").network.unwrap();
    assert!(plain.faults.is_empty());
    assert_eq!((plain.silence, plain.catch_up), (1.0, None));
    let s = ok(r#"
[network]
period = 0.02
silence = 0.5
outages = [{ robots = [1, 0], from = 14.0, to = "14 + 4" }]
partitions = [{ groups = [[0], [1, 2, 3]], from = 20, to = 21.5 }]
recovery = {}
"#);
    let net = s.network.clone().unwrap();
    assert_eq!(
        net.faults.outages,
        vec![Outage {
            robots: vec![1, 0],
            from: 14.0,
            to: 18.0
        }]
    );
    assert_eq!(
        net.faults.partitions,
        vec![Partition {
            groups: vec![vec![0], vec![1, 2, 3]],
            from: 20.0,
            to: 21.5
        }]
    );
    assert_eq!((net.silence, net.catch_up), (0.5, Some(1.0)));
    let r = s.recovery().unwrap();
    assert_eq!((r.catch_up, r.hold), (1.0, 0.5));
    let given = ok("[network]\nperiod = 0.02\n[network.recovery]\ncatch_up = 0.25");
    assert_eq!(given.recovery().map(|r| r.catch_up), Some(0.25));
    assert!(ok("[network]\nperiod = 0.02").recovery().is_none());
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let bare = ok("[network]\nperiod = 0.02\noutages = [{ robots = [1], from = 1, to = 2 }]");
    assert!(
        bare.warnings
            .iter()
            .any(|w| w.contains("without network.recovery")),
        "{:?}",
        bare.warnings
    );
}

#[test]
fn bad_faults_are_named_by_their_key() {
    let cases = [
        (
            "outages = [{ robots = [4], from = 1, to = 2 }]",
            "network.outages[1].robots[1]",
            "robot 4 does not exist",
        ),
        (
            "outages = [{ robots = [], from = 1, to = 2 }]",
            "network.outages[1].robots",
            "lists no robot",
        ),
        (
            "outages = [{ robots = [2, 2], from = 1, to = 2 }]",
            "network.outages[1].robots[2]",
            "robot 2 is listed twice",
        ),
        (
            "outages = [{ robots = [1], from = 3, to = 3 }]",
            "network.outages[1].to",
            "a fault ends after it starts: to = 3 is not after from = 3",
        ),
        (
            "outages = [{ robots = [1], from = -1, to = 3 }]",
            "network.outages[1].from",
            "must not be negative",
        ),
        (
            "partitions = [{ groups = [[0, 1, 2, 3]], from = 1, to = 2 }]",
            "network.partitions[1].groups",
            "at least two groups, found 1",
        ),
        (
            "partitions = [{ groups = [[0, 1], [1, 2]], from = 1, to = 2 }]",
            "network.partitions[1].groups[2][1]",
            "robot 1 is already in network.partitions[1].groups[1]",
        ),
        (
            "partitions = [{ groups = [[0], []], from = 1, to = 2 }]",
            "network.partitions[1].groups[2]",
            "lists no robot",
        ),
        ("silence = 0", "network.silence", "must be positive"),
        (
            "recovery = { catch_up = -1 }",
            "network.recovery.catch_up",
            "must be positive",
        ),
    ];
    for (line, key, reason) in cases {
        let marker = line.split(" = ").next().unwrap();
        rejects(
            &format!("[network]\nperiod = 0.02\n{line}"),
            key,
            reason,
            marker,
        );
    }
    let e = err(&with(
        BASE,
        "[network]\nperiod = 0.02\nrecovery = { speed = 1 }",
    ));
    assert!(e.to_string().contains("speed"), "{e}");
}

#[test]
fn a_latency_past_the_timeout_is_warned_of() {
    // Read at the first tick after arrival: 0.05 s of latency at 0.02 s is
    // read 0.06 s old, within the default timeout of 5 periods (0.1 s).
    let fine = ok("[network]\nperiod = 0.02\nlatency = 0.05");
    assert!(fine.warnings.is_empty(), "{:?}", fine.warnings);
    // 0.09 + 0.02 s of jitter: read up to 0.12 s old.
    let late = ok("[network]\nperiod = 0.02\nlatency = 0.09\njitter = 0.02");
    assert_eq!(late.warnings.len(), 1, "{:?}", late.warnings);
    assert!(
        late.warnings[0].contains("0.12 s old")
            && late.warnings[0].contains("network.timeout = 0.1 s"),
        "{:?}",
        late.warnings
    );
    let longer = ok("[network]\nperiod = 0.02\nlatency = 0.09\njitter = 0.02\ntimeout = 0.2");
    assert!(longer.warnings.is_empty(), "{:?}", longer.warnings);
}
