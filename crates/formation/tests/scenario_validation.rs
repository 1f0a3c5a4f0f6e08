//! Scenario validation (docs/scenario-format.md §3–§5), through the loader:
//! every rejection named by its key, with its line and column, every problem
//! of a file at once, the valid variants, and garbage. (The `formation` binary's
//! own tests check that it prints these messages, exits with status 2 and
//! writes nothing.)
//!
//! Every scenario is derived from [`common::BASE`] by text substitution, so
//! each case differs from a known-valid file in exactly the way its label says.

mod common;

use common::{
    BASE, Invalid, edit, edit_in, in_follower, insert_after, invalid, leader_only, line_col,
    remove_section, scratch,
};
use formation::model::body::{Body, Saturation, Wheels};
use formation::model::drive::Drive;
use formation::scenario::{Scenario, ScenarioError};

/// Loads `text` as the file `source`.
fn load(text: &str, source: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml(text, source, "case")
}

/// Checks that the case, loaded as `case-NN.toml`, is rejected with a message
/// that names the file and every expected key. `Err` describes every way it
/// fell short.
fn rejected(number: usize, case: &Invalid) -> Result<(), String> {
    let source = format!("case-{number:02}.toml");
    let shown = match load(&case.text, &source) {
        Ok(_) => return Err(format!("case {number} ({}): accepted", case.label)),
        Err(e) => e.to_string(),
    };
    let mut wrong = Vec::new();
    if !shown.contains(&source) {
        wrong.push("the message does not name the file".to_owned());
    }
    for key in case.expect {
        if !shown.contains(key) {
            wrong.push(format!("the message lacks {key:?}"));
        }
    }
    if wrong.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "case {number} ({}): {}\n{shown}",
            case.label,
            wrong.join("; ")
        ))
    }
}

/// Asserts that every case is rejected as [`rejected`] checks.
fn assert_all_rejected(cases: &[Invalid]) {
    common::assert_all_rejected(cases, rejected);
}

/// The message of a scenario that must be invalid.
fn message(text: &str, source: &str) -> String {
    match load(text, source) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

// ---------------------------------------------------------------------------
// 0. The base scenario itself
// ---------------------------------------------------------------------------

#[test]
fn base_scenario_is_valid() {
    let s = load(BASE, "base.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.name, "base");
}

#[test]
fn base_is_the_formation_preset_made_instant() {
    let preset = include_str!("../src/scenario/presets/paper-formation.toml");
    let (base, preset): (Vec<&str>, Vec<&str>) = (BASE.lines().collect(), preset.lines().collect());
    assert_eq!(base.len(), preset.len());
    assert_eq!(base[2..5], ["duration = 1.0", "dt = 0.01", "sample = 0.1"]);
    assert_eq!(base[5..], preset[5..]);
}

// ---------------------------------------------------------------------------
// 1. Every rejection of docs/scenario-format.md §5
// ---------------------------------------------------------------------------

#[test]
fn malformed_toml_is_rejected() {
    assert_all_rejected(&[
        invalid(
            "unclosed table header",
            edit(BASE, "[leader]\n", "[leader\n"),
            &[":12:"],
        ),
        invalid(
            "key without a value",
            edit(BASE, "dt = 0.01\n", "dt = \n"),
            &[":4:"],
        ),
        invalid(
            "duplicate key",
            edit(BASE, "dt = 0.01\n", "dt = 0.01\ndt = 0.02\n"),
            &[":5:"],
        ),
        invalid(
            "unterminated string",
            edit(
                BASE,
                "omega = \"0.1*cos(0.2*t)\"",
                "omega = \"0.1*cos(0.2*t)",
            ),
            &[":10:"],
        ),
        invalid(
            "unclosed array",
            edit(BASE, "edges = [[1, 2], [2, 3]]", "edges = [[1, 2], [2, 3]"),
            &[":52:"],
        ),
    ]);
}

#[test]
fn missing_required_keys_are_rejected() {
    assert_all_rejected(&[
        invalid(
            "duration",
            edit(BASE, "duration = 1.0\n", ""),
            &["`duration`"],
        ),
        invalid(
            "[leader] controller",
            edit_in(BASE, "[leader]", 1, "controller = \"bioinspired\"\n", ""),
            &["`leader.controller`"],
        ),
        invalid(
            "[leader] gains (bioinspired leader)",
            edit(BASE, "gains = [0.5, 1.6, 2.0]\n", ""),
            &["`leader.gains`"],
        ),
        invalid(
            "follower 2 gains",
            in_follower(BASE, 2, "gains = [2.0, 3.0, 5.0]\n", ""),
            &["`follower[2].gains`"],
        ),
        invalid(
            "follower 3 offset",
            in_follower(BASE, 3, "offset = [-4.0, 0.0]\n", ""),
            &["`follower[3].offset`"],
        ),
        invalid(
            "reference v",
            edit(BASE, "v = \"3.25 - 0.25*cos(0.24*t)\"\n", ""),
            &["`reference.v`"],
        ),
        invalid(
            "the [leader] table",
            remove_section(BASE, "[leader]", 1),
            &["`leader`"],
        ),
    ]);
}

#[test]
fn unknown_keys_are_rejected() {
    assert_all_rejected(&[
        invalid(
            "top level",
            insert_after(BASE, "sample = 0.1", "speed = 1.0"),
            &["`speed`"],
        ),
        invalid(
            "in [shunting]",
            insert_after(BASE, "d = 1.0", "c = 1.0"),
            &["`shunting.c`"],
        ),
        invalid(
            "misspelt key in a follower",
            in_follower(BASE, 2, "controller =", "controler ="),
            &["`follower[2].controler`"],
        ),
        invalid(
            "misspelt key in [estimator]",
            edit(BASE, "sign_width = 0.0", "sign_widht = 0.0"),
            &["`estimator.sign_widht`"],
        ),
        invalid(
            "in [topology]",
            insert_after(BASE, "leader = [1]", "edge = [[1, 3]]"),
            &["`topology.edge`"],
        ),
        invalid(
            "unknown table",
            format!("{BASE}\n[metric]\nsettle = 0.1\n"),
            &["`metric`"],
        ),
    ]);
}

#[test]
fn wrong_types_are_rejected() {
    assert_all_rejected(&[
        invalid("dt = true", edit(BASE, "dt = 0.01", "dt = true"), &["`dt`"]),
        invalid(
            "gains = \"fast\"",
            in_follower(BASE, 1, "gains = [2.0, 3.0, 5.0]", "gains = \"fast\""),
            &["`follower[1].gains`"],
        ),
        invalid(
            "controller = 1",
            edit_in(
                BASE,
                "[leader]",
                1,
                "controller = \"bioinspired\"",
                "controller = 1",
            ),
            &["`leader.controller`"],
        ),
        invalid(
            "a follower index as a float",
            edit(BASE, "leader = [1]", "leader = [1.0]"),
            &["`topology.leader[1]`"],
        ),
        invalid(
            "edges not a list of pairs",
            edit(BASE, "edges = [[1, 2], [2, 3]]", "edges = [1, 2]"),
            &["`topology.edges[1]`"],
        ),
    ]);
}

#[test]
fn unknown_names_are_rejected() {
    assert_all_rejected(&[
        invalid(
            "controller = \"pid\"",
            edit_in(BASE, "[leader]", 1, "\"bioinspired\"", "\"pid\""),
            &["`leader.controller`", "pid"],
        ),
        invalid(
            "integrator = \"rk5\"",
            insert_after(BASE, "sample = 0.1", "integrator = \"rk5\""),
            &["`integrator`", "rk5"],
        ),
        invalid(
            "mode = \"central\"",
            edit(BASE, "mode = \"distributed\"", "mode = \"central\""),
            &["`estimator.mode`", "central"],
        ),
        invalid(
            "heading = \"north\"",
            format!("{BASE}\n[formation]\nheading = \"north\"\n"),
            &["`formation.heading`", "north"],
        ),
        invalid(
            "a follower on open_loop",
            in_follower(BASE, 2, "\"bioinspired\"", "\"open_loop\""),
            &["`follower[2].controller`", "open_loop"],
        ),
    ]);
}

#[test]
fn non_finite_numbers_are_rejected() {
    assert_all_rejected(&[
        invalid("dt = inf", edit(BASE, "dt = 0.01", "dt = inf"), &["`dt`"]),
        invalid(
            "duration = nan",
            edit(BASE, "duration = 1.0", "duration = nan"),
            &["`duration`"],
        ),
        invalid(
            "b = \"1/0\"",
            edit(BASE, "b = 1.0", "b = \"1/0\""),
            &["`shunting.b`"],
        ),
        invalid(
            "a pose entry = \"sqrt(-1)\"",
            in_follower(
                BASE,
                1,
                "pose = [5.0, 2.0, 0.0]",
                "pose = [5.0, \"sqrt(-1)\", 0.0]",
            ),
            &["`follower[1].pose[2]`"],
        ),
        invalid(
            "a constant reference v = \"1/0\"",
            edit(BASE, "v = \"3.25 - 0.25*cos(0.24*t)\"", "v = \"1/0\""),
            &["`reference.v`"],
        ),
        invalid(
            "alpha = -inf",
            edit(BASE, "alpha = 20.0", "alpha = -inf"),
            &["`estimator.alpha`"],
        ),
    ]);
}

#[test]
fn values_that_must_be_positive_are_rejected() {
    assert_all_rejected(&[
        invalid(
            "duration = 0",
            edit(BASE, "duration = 1.0", "duration = 0"),
            &["`duration`"],
        ),
        invalid(
            "duration = -1",
            edit(BASE, "duration = 1.0", "duration = -1.0"),
            &["`duration`"],
        ),
        invalid("dt = 0", edit(BASE, "dt = 0.01", "dt = 0.0"), &["`dt`"]),
        invalid(
            "dt = -0.01",
            edit(BASE, "dt = 0.01", "dt = -0.01"),
            &["`dt`"],
        ),
        invalid(
            "sample = 0",
            edit(BASE, "sample = 0.1", "sample = 0"),
            &["`sample`"],
        ),
        invalid(
            "a leader gain = 0",
            edit(BASE, "gains = [0.5, 1.6, 2.0]", "gains = [0.5, 0.0, 2.0]"),
            &["`leader.gains[2]`"],
        ),
        invalid(
            "a follower gain < 0",
            in_follower(
                BASE,
                3,
                "gains = [2.0, 3.0, 5.0]",
                "gains = [-2.0, 3.0, 5.0]",
            ),
            &["`follower[3].gains[1]`"],
        ),
        invalid("b = 0", edit(BASE, "b = 1.0", "b = 0.0"), &["`shunting.b`"]),
        invalid(
            "d = -1",
            edit(BASE, "d = 1.0", "d = -1.0"),
            &["`shunting.d`"],
        ),
        invalid(
            "estimator xi entry = 0",
            edit(BASE, "xi = [1.0, 1.0, 1.0]", "xi = [1.0, 0.0, 1.0]"),
            &["`estimator.xi[2]`"],
        ),
        invalid(
            "follower xi entry < 0",
            insert_after(
                BASE,
                "estimate = [1.0, -1.0, \"pi/3\"]",
                "xi = [1.0, 1.0, -1.0]",
            ),
            &["`follower[2].xi[3]`"],
        ),
        invalid(
            "alpha = 0",
            edit(BASE, "alpha = 20.0", "alpha = 0"),
            &["`estimator.alpha`"],
        ),
        invalid(
            "beta = -5",
            edit(BASE, "beta = 5.0", "beta = -5.0"),
            &["`estimator.beta`"],
        ),
        invalid(
            "leader_weights = [0]",
            insert_after(BASE, "leader = [1]", "leader_weights = [0.0]"),
            &["`topology.leader_weights[1]`"],
        ),
        invalid(
            "an edge weight < 0",
            insert_after(
                BASE,
                "edges = [[1, 2], [2, 3]]",
                "edge_weights = [1.0, -1.0]",
            ),
            &["`topology.edge_weights[2]`"],
        ),
        invalid(
            "a = -1 (a may be 0, not negative)",
            edit(BASE, "a = 1.0", "a = -1.0"),
            &["`shunting.a`"],
        ),
        invalid(
            "sign_width = -0.01 (may be 0, not negative)",
            edit(BASE, "sign_width = 0.0", "sign_width = -0.01"),
            &["`estimator.sign_width`"],
        ),
    ]);
}

#[test]
fn time_steps_that_do_not_divide_are_rejected() {
    assert_all_rejected(&[
        invalid(
            "sample not a whole multiple of dt: 0.025 with dt = 0.01",
            edit(BASE, "sample = 0.1", "sample = 0.025"),
            &["`sample`"],
        ),
        invalid(
            "duration not a whole multiple of sample",
            edit(BASE, "duration = 1.0", "duration = 1.05"),
            &["`duration`"],
        ),
        invalid(
            "dt > sample",
            edit(BASE, "dt = 0.01", "dt = 0.2"),
            &["`dt`"],
        ),
    ]);
}

#[test]
fn wrong_length_arrays_are_rejected() {
    assert_all_rejected(&[
        invalid(
            "leader pose with 2 entries",
            edit(BASE, "pose = [2.0, 2.5, 0.6]", "pose = [2.0, 2.5]"),
            &["`leader.pose`"],
        ),
        invalid(
            "reference pose with 4 entries",
            edit(
                BASE,
                "pose = [0.5, 1.0, \"pi/4\"]",
                "pose = [0.5, 1.0, \"pi/4\", 0.0]",
            ),
            &["`reference.pose`"],
        ),
        invalid(
            "gains with 4 entries",
            in_follower(
                BASE,
                2,
                "gains = [2.0, 3.0, 5.0]",
                "gains = [2.0, 3.0, 5.0, 1.0]",
            ),
            &["`follower[2].gains`"],
        ),
        invalid(
            "estimate with 5 entries",
            in_follower(
                BASE,
                2,
                "estimate = [1.0, -1.0, \"pi/3\"]",
                "estimate = [1.0, -1.0, \"pi/3\", 0.0, 1.0]",
            ),
            &["`follower[2].estimate`"],
        ),
        invalid(
            "estimate with 2 entries",
            in_follower(
                BASE,
                1,
                "estimate = [1.0, -0.99, \"pi/3\"]",
                "estimate = [1.0, -0.99]",
            ),
            &["`follower[1].estimate`"],
        ),
        invalid(
            "offset with 3 entries",
            in_follower(BASE, 3, "offset = [-4.0, 0.0]", "offset = [-4.0, 0.0, 1.0]"),
            &["`follower[3].offset`"],
        ),
        invalid(
            "xi with 2 entries",
            edit(BASE, "xi = [1.0, 1.0, 1.0]", "xi = [1.0, 1.0]"),
            &["`estimator.xi`"],
        ),
        invalid(
            "leader_weights longer than leader",
            insert_after(BASE, "leader = [1]", "leader_weights = [1.0, 2.0]"),
            &["`topology.leader_weights`"],
        ),
        invalid(
            "edge_weights shorter than edges",
            insert_after(BASE, "edges = [[1, 2], [2, 3]]", "edge_weights = [1.0]"),
            &["`topology.edge_weights`"],
        ),
        invalid(
            "an edge of three followers",
            edit(
                BASE,
                "edges = [[1, 2], [2, 3]]",
                "edges = [[1, 2, 3], [2, 3]]",
            ),
            &["`topology.edges[1]`"],
        ),
    ]);
}

#[test]
fn bad_follower_indices_and_edges_are_rejected() {
    assert_all_rejected(&[
        invalid(
            "leader = [0]",
            edit(BASE, "leader = [1]", "leader = [0]"),
            &["`topology.leader[1]`"],
        ),
        invalid(
            "leader = [4] with 3 followers",
            edit(BASE, "leader = [1]", "leader = [4]"),
            &["`topology.leader[1]`"],
        ),
        invalid(
            "leader = [-1]",
            edit(BASE, "leader = [1]", "leader = [-1]"),
            &["`topology.leader[1]`"],
        ),
        invalid(
            "an edge to follower 4",
            edit(BASE, "edges = [[1, 2], [2, 3]]", "edges = [[1, 2], [2, 4]]"),
            &["`topology.edges[2]`"],
        ),
        invalid(
            "an edge from follower 0",
            edit(BASE, "edges = [[1, 2], [2, 3]]", "edges = [[0, 2], [2, 3]]"),
            &["`topology.edges[1]`"],
        ),
        invalid(
            "a follower listed twice in leader",
            edit(BASE, "leader = [1]", "leader = [1, 1]"),
            &["`topology.leader[2]`"],
        ),
        invalid(
            "a self edge [2, 2]",
            edit(
                BASE,
                "edges = [[1, 2], [2, 3]]",
                "edges = [[1, 2], [2, 2], [2, 3]]",
            ),
            &["`topology.edges[2]`"],
        ),
        invalid(
            "[2, 1] after [1, 2]",
            edit(
                BASE,
                "edges = [[1, 2], [2, 3]]",
                "edges = [[1, 2], [2, 3], [2, 1]]",
            ),
            &["`topology.edges[3]`"],
        ),
        invalid(
            "[1, 2] twice",
            edit(
                BASE,
                "edges = [[1, 2], [2, 3]]",
                "edges = [[1, 2], [1, 2], [2, 3]]",
            ),
            &["`topology.edges[2]`"],
        ),
    ]);
}

#[test]
fn graphs_that_violate_assumption_2_are_rejected() {
    let global = edit(BASE, "mode = \"distributed\"", "mode = \"global\"");
    assert_all_rejected(&[
        invalid(
            "disconnected: follower 3 cut off",
            edit(BASE, "edges = [[1, 2], [2, 3]]", "edges = [[1, 2]]"),
            &["`topology`", "{3}", "not connected"],
        ),
        invalid(
            "no follower hears the leader: leader = []",
            edit(BASE, "leader = [1]", "leader = []"),
            &["`topology`", "no follower hears the leader"],
        ),
        invalid(
            "no follower hears the leader: no leader key",
            edit(BASE, "leader = [1]\n", ""),
            &["`topology`", "no follower hears the leader"],
        ),
        invalid(
            "global mode: a given topology is still validated",
            edit(&global, "edges = [[1, 2], [2, 3]]", "edges = [[1, 2]]"),
            &["`topology`", "{3}"],
        ),
        invalid(
            "distributed with followers but no [topology]",
            remove_section(BASE, "[topology]", 1),
            &["`topology`"],
        ),
        invalid(
            "followers but no [estimator]",
            remove_section(BASE, "[estimator]", 1),
            &["`estimator`"],
        ),
    ]);
}

#[test]
fn bad_expressions_are_rejected() {
    assert_all_rejected(&[
        invalid(
            "v = \"3.25 - \" does not parse",
            edit(BASE, "v = \"3.25 - 0.25*cos(0.24*t)\"", "v = \"3.25 - \""),
            &["`reference.v`"],
        ),
        invalid(
            "v = \"3*q\": unknown symbol",
            edit(BASE, "v = \"3.25 - 0.25*cos(0.24*t)\"", "v = \"3*q\""),
            &["`reference.v`", "`q`"],
        ),
        invalid(
            "omega = \"sin(x)\": unknown symbol",
            edit(BASE, "omega = \"0.1*cos(0.2*t)\"", "omega = \"sin(x)\""),
            &["`reference.omega`", "`x`"],
        ),
        invalid(
            "dt = \"t/1000\": t in a constant",
            edit(BASE, "dt = 0.01", "dt = \"t/1000\""),
            &["`dt`", "`t`"],
        ),
        invalid(
            "t in the reference pose",
            edit(
                BASE,
                "pose = [0.5, 1.0, \"pi/4\"]",
                "pose = [0.5, 1.0, \"t\"]",
            ),
            &["`reference.pose[3]`", "`t`"],
        ),
        invalid(
            "unknown function in a gain",
            edit(
                BASE,
                "gains = [0.5, 1.6, 2.0]",
                "gains = [\"foo(1)\", 1.6, 2.0]",
            ),
            &["`leader.gains[1]`", "foo"],
        ),
    ]);
}

#[test]
fn names_that_cannot_be_a_folder_are_rejected() {
    assert_all_rejected(&[
        invalid(
            "name with a slash",
            edit(BASE, "name = \"base\"", "name = \"a/b\""),
            &["`name`"],
        ),
        invalid(
            "empty name",
            edit(BASE, "name = \"base\"", "name = \"\""),
            &["`name`"],
        ),
    ]);
}

// ---------------------------------------------------------------------------
// 2. Several problems in one file
// ---------------------------------------------------------------------------

#[test]
fn several_problems_are_all_reported() {
    let text = edit(BASE, "gains = [0.5, 1.6, 2.0]", "gains = [0.5, 0.0, 2.0]");
    let text = edit(&text, "alpha = 20.0", "alpha = -1.0");
    let text = in_follower(
        &text,
        2,
        "gains = [2.0, 3.0, 5.0]",
        "gains = [2.0, -3.0, 5.0]",
    );
    let text = in_follower(&text, 3, "offset = [-4.0, 0.0]", "offset = [-4.0]");
    let text = insert_after(
        &text,
        "edges = [[1, 2], [2, 3]]",
        "edge_weights = [1.0, -1.0]",
    );
    let shown = message(&text, "several.toml");
    assert!(shown.contains("5 problems"), "{shown}");
    for key in [
        "`leader.gains[2]`",
        "`estimator.alpha`",
        "`follower[2].gains[2]`",
        "`follower[3].offset`",
        "`topology.edge_weights[2]`",
    ] {
        assert!(shown.contains(key), "no {key}:\n{shown}");
    }
}

#[test]
fn a_shunting_problem_does_not_hide_later_problems() {
    let text = edit(BASE, "a = 1.0", "a = -1.0");
    let text = in_follower(
        &text,
        2,
        "gains = [2.0, 3.0, 5.0]",
        "gains = [2.0, -3.0, 5.0]",
    );
    let text = insert_after(
        &text,
        "edges = [[1, 2], [2, 3]]",
        "edge_weights = [1.0, -1.0]",
    );
    let shown = message(&text, "shunting.toml");
    assert!(shown.contains("3 problems"), "{shown}");
    for key in [
        "`shunting.a`",
        "`follower[2].gains[2]`",
        "`topology.edge_weights[2]`",
    ] {
        assert!(shown.contains(key), "no {key}:\n{shown}");
    }
}

// ---------------------------------------------------------------------------
// 3. Line and column
// ---------------------------------------------------------------------------

#[test]
fn locations_point_at_the_bad_value() {
    // Known by hand: `dt = inf` is line 4 and `inf` starts at column 6.
    let text = edit(BASE, "dt = 0.01", "dt = inf");
    assert_eq!(line_col(&text, "inf"), (4, 6));

    let cases: Vec<(String, &str, &str)> = vec![
        (text, "inf", "dt"),
        (
            in_follower(
                BASE,
                2,
                "gains = [2.0, 3.0, 5.0]",
                "gains = [2.0, -3.5, 5.0]",
            ),
            "-3.5",
            "follower[2].gains[2]",
        ),
        (
            insert_after(
                BASE,
                "edges = [[1, 2], [2, 3]]",
                "edge_weights = [1.0, -2.5]",
            ),
            "-2.5",
            "topology.edge_weights[2]",
        ),
        (
            in_follower(BASE, 2, "controller =", "controler ="),
            "controler",
            "follower[2].controler",
        ),
        (
            edit(BASE, "v = \"3.25 - 0.25*cos(0.24*t)\"", "v = \"3*q\""),
            "\"3*q\"",
            "reference.v",
        ),
        (
            edit(
                BASE,
                "edges = [[1, 2], [2, 3]]",
                "edges = [[1, 2], [2, 2], [2, 3]]",
            ),
            "[2, 2]",
            "topology.edges[2]",
        ),
        (
            edit(
                BASE,
                "gains = [0.5, 1.6, 2.0]",
                "gains = [0.5, 1.6, 2.0, 3.0]",
            ),
            "[0.5, 1.6, 2.0, 3.0]",
            "leader.gains",
        ),
    ];
    for (i, (text, needle, key)) in cases.iter().enumerate() {
        let source = format!("loc-{i}.toml");
        let (line, col) = line_col(text, needle);
        let expected = format!("{source}:{line}:{col}: `{key}`");
        let shown = message(text, &source);
        assert!(
            shown.contains(&expected),
            "no {expected:?}:
{shown}"
        );
    }
}

// ---------------------------------------------------------------------------
// 4. Valid variants
// ---------------------------------------------------------------------------

/// What a valid scenario holds, in the words of its expected facts: its name,
/// time grid, followers, mode, links and the followers that hear the leader
/// (followers numbered from 1, weights in parentheses).
fn facts(s: &Scenario) -> Vec<String> {
    let mut facts = vec![
        format!("{}: valid", s.name),
        format!("{} s at dt = {} s ({} steps)", s.duration, s.dt, s.steps()),
        format!("followers: {}", s.followers.len()),
        format!("mode: {:?}", s.estimator.mode),
    ];
    if let Some(g) = &s.graph {
        let links: Vec<String> = g
            .edges()
            .map(|(i, j, w)| format!("{}-{} ({w})", i + 1, j + 1))
            .collect();
        facts.push(format!("links: {}", links.join(", ")));
        let hearing: Vec<String> = g
            .hears_leader()
            .iter()
            .map(|&i| format!("{} ({})", i + 1, g.leader_weight(i)))
            .collect();
        facts.push(format!("hears the leader: {}", hearing.join(", ")));
    }
    facts
}

#[test]
fn valid_variants_are_accepted() {
    let global = edit(BASE, "mode = \"distributed\"", "mode = \"global\"");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("no followers at all", leader_only(), vec!["followers: 0"]),
        (
            "global mode without [topology]",
            remove_section(&global, "[topology]", 1),
            vec!["followers: 3", "mode: Global"],
        ),
        (
            "global mode with a valid [topology]",
            global.clone(),
            vec!["mode: Global", "links: 1-2 (1), 2-3 (1)"],
        ),
        ("a = 0", edit(BASE, "a = 1.0", "a = 0"), vec![]),
        (
            "sign_width = 0 (integer)",
            edit(BASE, "sign_width = 0.0", "sign_width = 0"),
            vec![],
        ),
        (
            "sign_width = 0.05",
            edit(BASE, "sign_width = 0.0", "sign_width = 0.05"),
            vec![],
        ),
        (
            "estimate with 4 entries",
            in_follower(
                BASE,
                2,
                "estimate = [1.0, -1.0, \"pi/3\"]",
                "estimate = [1.0, -1.0, \"pi/3\", 3.0]",
            ),
            vec![],
        ),
        (
            "no estimate",
            in_follower(BASE, 3, "estimate = [-1.0, -1.0, \"pi/3\"]\n", ""),
            vec![],
        ),
        (
            "per-follower xi",
            insert_after(
                BASE,
                "estimate = [1.0, -1.0, \"pi/3\"]",
                "xi = [2.0, 0.5, 3.0]",
            ),
            vec![],
        ),
        (
            "weights given",
            insert_after(
                &insert_after(BASE, "leader = [1]", "leader_weights = [2.0]"),
                "edges = [[1, 2], [2, 3]]",
                "edge_weights = [0.5, 3.0]",
            ),
            vec!["links: 1-2 (0.5), 2-3 (3)", "hears the leader: 1 (2)"],
        ),
        (
            "integrator = \"euler\"",
            insert_after(BASE, "sample = 0.1", "integrator = \"euler\""),
            vec![],
        ),
        (
            "expressions in numeric keys: -2^2 + 5 is 1, 1/100 is 0.01",
            edit(
                &edit(BASE, "duration = 1.0", "duration = \"-2^2 + 5\""),
                "dt = 0.01",
                "dt = \"1/100\"",
            ),
            vec!["1 s at dt = 0.01 s (100 steps)"],
        ),
        (
            "pi/4 in a pose, -2^2 + 5 in b",
            edit(
                &edit(
                    BASE,
                    "pose = [2.0, 2.5, 0.6]",
                    "pose = [2.0, 2.5, \"pi/4\"]",
                ),
                "b = 1.0",
                "b = \"-2^2 + 5\"",
            ),
            vec![],
        ),
        (
            "v = \"2 + 0.1*sin(t)\"",
            edit(
                BASE,
                "v = \"3.25 - 0.25*cos(0.24*t)\"",
                "v = \"2 + 0.1*sin(t)\"",
            ),
            vec![],
        ),
        (
            "integer numbers for reals",
            edit(BASE, "duration = 1.0", "duration = 1"),
            vec!["1 s at dt = 0.01 s (100 steps)"],
        ),
    ];
    let mut failures = Vec::new();
    for (i, (label, text, expect)) in cases.iter().enumerate() {
        let facts = match load(text, &format!("valid-{i:02}.toml")) {
            Ok(s) => facts(&s),
            Err(e) => {
                failures.push(format!("case {} ({label}): {e}", i + 1));
                continue;
            }
        };
        let missing: Vec<&&str> = std::iter::once(&"base: valid")
            .chain(expect.iter())
            .filter(|fact| !facts.iter().any(|f| f == *fact))
            .collect();
        if !missing.is_empty() {
            failures.push(format!(
                "case {} ({label}): no {missing:?} in {facts:?}",
                i + 1
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} valid variants were not accepted:\n\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n\n")
    );
}

// ---------------------------------------------------------------------------
// 5. Garbage
// ---------------------------------------------------------------------------

#[test]
fn garbage_is_rejected_without_a_panic() {
    let dir = scratch("scenario_validation", "garbage");
    // Deterministic pseudo-random bytes, with bytes that are never UTF-8.
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut binary: Vec<u8> = (0..4096)
        .map(|_| {
            x = x
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (x >> 56) as u8
        })
        .collect();
    binary.extend_from_slice(&[0xff, 0xfe, 0xc0, 0x80]);
    let v = "v = \"3.25 - 0.25*cos(0.24*t)\"";
    let deep = 10_000;
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("binary bytes", binary),
        ("NUL bytes", vec![0; 1000]),
        ("empty file", Vec::new()),
        (
            "10k nested parentheses in v",
            edit(
                BASE,
                v,
                &format!("v = \"{}t{}\"", "(".repeat(deep), ")".repeat(deep)),
            )
            .into_bytes(),
        ),
        (
            "10k nested arrays",
            edit(
                BASE,
                v,
                &format!("v = {}{}", "[".repeat(deep), "]".repeat(deep)),
            )
            .into_bytes(),
        ),
        (
            "10k nested inline tables",
            edit(
                BASE,
                v,
                &format!("v = {}1{}", "{a = ".repeat(deep), "}".repeat(deep)),
            )
            .into_bytes(),
        ),
        (
            "50k dotted key",
            format!("a{} = 1\n", ".a".repeat(50_000)).into_bytes(),
        ),
        ("a 1 MB line of x", "x".repeat(1 << 20).into_bytes()),
        (
            "a 1 MB expression",
            edit(BASE, v, &format!("v = \"{}1\"", "1+".repeat(1 << 19))).into_bytes(),
        ),
        (
            "a 1 MB unknown key",
            format!("{}{} = 1\n", BASE, "k".repeat(1 << 20)).into_bytes(),
        ),
        (
            "10k empty followers",
            "[[follower]]\n".repeat(deep).into_bytes(),
        ),
    ];
    let mut failures = Vec::new();
    for (i, (label, bytes)) in cases.iter().enumerate() {
        let file = dir.join(format!("garbage-{i:02}.toml"));
        std::fs::write(&file, bytes).unwrap();
        match Scenario::load(&file) {
            Ok(_) => failures.push(format!("case {} ({label}): accepted", i + 1)),
            Err(e) if !e.to_string().contains(&file.display().to_string()) => failures.push(
                format!("case {} ({label}): the file is not named: {e}", i + 1),
            ),
            Err(_) => {}
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

// ---------------------------------------------------------------------------
// Bugs found while writing these tests
// ---------------------------------------------------------------------------

#[test]
fn weights_that_overflow_h_are_rejected_before_the_run() {
    let text = insert_after(
        BASE,
        "edges = [[1, 2], [2, 3]]",
        "edge_weights = [1e308, 1e308]",
    );
    let shown = message(&text, "huge.toml");
    assert!(shown.contains("`topology"), "{shown}");
}

// ---------------------------------------------------------------------------
// 6. Robot bodies: `[robot]` and the `robot = { ... }` overrides
// ---------------------------------------------------------------------------

/// A TurtleBot3 Burger, every key of `[robot]` given: the wheels, the caps of
/// its spec sheet (whose 2.84 rad/s the wheels cannot reach), the acceleration
/// limits and made-up dynamics with values other than the defaults.
const BURGER: [(&str, &str); 14] = [
    ("model", "\"differential_drive\""),
    ("wheel_radius", "0.033"),
    ("wheel_separation", "0.160"),
    ("max_wheel_speed", "6.67"),
    ("max_speed", "0.22"),
    ("max_turn_rate", "2.84"),
    ("max_accel", "2.5"),
    ("max_turn_accel", "8.0"),
    ("saturation", "\"clip\""),
    ("mass", "1.0"),
    ("inertia", "0.0035"),
    ("com_offset", "0.01"),
    ("max_torque", "1.4"),
    ("dynamics_gain", "12.0"),
];

/// The Burger's body by hand.
fn burger() -> Body {
    Body {
        wheels: Some(Wheels {
            radius: 0.033,
            separation: 0.16,
            max_speed: 6.67,
        }),
        max_speed: Some(0.22),
        max_turn_rate: Some(2.84),
        max_accel: Some(2.5),
        max_turn_accel: Some(8.0),
        saturation: Saturation::Clip,
        drive: Some(Drive {
            mass: 1.0,
            inertia: 0.0035,
            com_offset: 0.01,
            max_torque: 1.4,
            gain: 12.0,
        }),
    }
}

/// The wheels alone: a differential drive with nothing else given.
const WHEELS: [(&str, &str); 4] = [
    ("model", "\"differential_drive\""),
    ("wheel_radius", "0.033"),
    ("wheel_separation", "0.160"),
    ("max_wheel_speed", "6.67"),
];

/// `keys` with `changes` applied: a key of `changes` replaces the value of the same key or
/// is added; a change to `""` removes the key.
fn keys_with(keys: &[(&str, &str)], changes: &[(&str, &str)]) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = keys
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    for (k, v) in changes {
        match out.iter().position(|(name, _)| name == k) {
            Some(i) => out[i].1 = v.to_string(),
            None => out.push((k.to_string(), v.to_string())),
        }
    }
    out.retain(|(_, v)| !v.is_empty());
    out
}

/// [`BASE`] with a `[robot]` table of `keys` with `changes` ([`keys_with`]).
fn with_robot(keys: &[(&str, &str)], changes: &[(&str, &str)]) -> String {
    let lines: Vec<String> = keys_with(keys, changes)
        .iter()
        .map(|(k, v)| format!("{k} = {v}\n"))
        .collect();
    format!("{BASE}\n[robot]\n{}", lines.concat())
}

/// `robot = { ... }` of `keys` with `changes` ([`keys_with`]).
fn inline(keys: &[(&str, &str)], changes: &[(&str, &str)]) -> String {
    let pairs: Vec<String> = keys_with(keys, changes)
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect();
    format!("robot = {{ {} }}", pairs.join(", "))
}

/// `text` with the leader given `robot`, a `robot = { ... }` line.
fn leader_robot(text: &str, robot: &str) -> String {
    edit_in(
        text,
        "[leader]",
        1,
        "gains = [0.5, 1.6, 2.0]\n",
        &format!("gains = [0.5, 1.6, 2.0]\n{robot}\n"),
    )
}

/// `text` with follower `i` given `robot`, a `robot = { ... }` line.
fn follower_robot(text: &str, i: usize, robot: &str) -> String {
    in_follower(
        text,
        i,
        "gains = [2.0, 3.0, 5.0]\n",
        &format!("gains = [2.0, 3.0, 5.0]\n{robot}\n"),
    )
}

/// A valid scenario's every body, the leader's first.
fn bodies(text: &str) -> Vec<Body> {
    let s = load(text, "bodies.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    s.bodies().copied().collect()
}

/// A valid scenario's warnings.
fn warnings(text: &str) -> Vec<String> {
    load(text, "warnings.toml")
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
        .warnings
}

#[test]
fn without_robot_keys_every_robot_is_the_ideal_unicycle() {
    let s = load(BASE, "base.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.bodies().count(), 4);
    assert!(s.bodies().all(|b| *b == Body::UNICYCLE));
    assert!(s.warnings.is_empty());
    assert_eq!(s.body_report(), "");
    // An empty [robot] is the default too.
    assert!(
        bodies(&format!("{BASE}\n[robot]\n"))
            .iter()
            .all(|b| *b == Body::UNICYCLE)
    );
}

#[test]
fn a_full_robot_table_maps_to_the_body() {
    let text = with_robot(&BURGER, &[]);
    assert_eq!(bodies(&text), vec![burger(); 4]);
    // Expressions and integers, as for every real.
    let text = with_robot(
        &BURGER,
        &[
            ("wheel_separation", "\"2*0.08\""),
            ("max_torque", "\"7/5\""),
        ],
    );
    assert_eq!(bodies(&text), vec![burger(); 4]);
}

#[test]
fn defaults_of_a_robot_table() {
    // The wheels alone: no cap of its own, scaled, no dynamics.
    let wheels = Body {
        wheels: Some(Wheels {
            radius: 0.033,
            separation: 0.16,
            max_speed: 6.67,
        }),
        ..Body::UNICYCLE
    };
    assert_eq!(bodies(&with_robot(&WHEELS, &[]))[0], wheels);
    // The dynamics without com_offset and dynamics_gain: 0 m and 10 1/s.
    let text = with_robot(
        &WHEELS,
        &[("mass", "2"), ("inertia", "0.01"), ("max_torque", "0.5")],
    );
    let expected = Body {
        drive: Some(Drive {
            mass: 2.0,
            inertia: 0.01,
            com_offset: 0.0,
            max_torque: 0.5,
            gain: 10.0,
        }),
        ..wheels
    };
    assert_eq!(bodies(&text)[0], expected);
    // A capped unicycle: the caps and the saturation without wheels, with and
    // without model = "unicycle".
    let capped = [
        ("max_speed", "1.5"),
        ("max_turn_rate", "2"),
        ("max_accel", "3"),
        ("max_turn_accel", "4"),
        ("saturation", "\"clip\""),
    ];
    let expected = Body {
        max_speed: Some(1.5),
        max_turn_rate: Some(2.0),
        max_accel: Some(3.0),
        max_turn_accel: Some(4.0),
        saturation: Saturation::Clip,
        ..Body::UNICYCLE
    };
    assert_eq!(bodies(&with_robot(&capped, &[])), vec![expected; 4]);
    let text = with_robot(&capped, &[("model", "\"unicycle\"")]);
    assert_eq!(bodies(&text), vec![expected; 4]);
}

#[test]
fn a_robot_table_overrides_the_team_key_by_key() {
    let team = with_robot(&BURGER, &[]);
    // The leader: faster wheels and scaling, the rest the team's.
    let text = leader_robot(
        &team,
        "robot = { max_wheel_speed = 10.0, saturation = \"scale\" }",
    );
    // Follower 2: heavier, with its centre of mass behind the axle.
    let text = follower_robot(&text, 2, "robot = { mass = 2.5, com_offset = -0.02 }");
    // Follower 3: a unicycle, which inherits no key of the team's (a model of
    // its own starts afresh).
    let text = follower_robot(
        &text,
        3,
        "robot = { model = \"unicycle\", max_speed = 1.0 }",
    );
    let team = burger();
    let leader = Body {
        wheels: team.wheels.map(|w| Wheels {
            max_speed: 10.0,
            ..w
        }),
        saturation: Saturation::Scale,
        ..team
    };
    let heavier = Body {
        drive: team.drive.map(|d| Drive {
            mass: 2.5,
            com_offset: -0.02,
            ..d
        }),
        ..team
    };
    let unicycle = Body {
        max_speed: Some(1.0),
        ..Body::UNICYCLE
    };
    assert_eq!(bodies(&text), vec![leader, team, heavier, unicycle]);
    // Giving the team's own model changes nothing.
    let same = follower_robot(
        &with_robot(&BURGER, &[]),
        1,
        "robot = { model = \"differential_drive\" }",
    );
    assert_eq!(bodies(&same), vec![burger(); 4]);
    // Over the default unicycle team, a robot can be a differential drive.
    let text = leader_robot(BASE, &inline(&WHEELS, &[("max_accel", "1")]));
    let wheels = Body {
        wheels: burger().wheels,
        max_accel: Some(1.0),
        ..Body::UNICYCLE
    };
    let all = bodies(&text);
    assert_eq!(all[0], wheels);
    assert!(all[1..].iter().all(|b| *b == Body::UNICYCLE), "{all:?}");
    // And over a capped unicycle team, an override that does not name a model
    // adds to the team's caps.
    let text = follower_robot(
        &with_robot(&[("max_speed", "2")], &[]),
        1,
        "robot = { max_turn_rate = 3 }",
    );
    assert_eq!(
        bodies(&text)[1],
        Body {
            max_speed: Some(2.0),
            max_turn_rate: Some(3.0),
            ..Body::UNICYCLE
        }
    );
}

#[test]
fn swarm_followers_take_the_team_body() {
    let swarm = format!(
        "{}\n[swarm]\nfollowers = 40\nshape = \"grid\"\ntopology = \"grid\"\ncontroller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\n",
        common::head()
    );
    let text = format!("{swarm}\n[robot]\n{}", {
        let lines: Vec<String> = keys_with(&BURGER, &[])
            .iter()
            .map(|(k, v)| format!("{k} = {v}\n"))
            .collect();
        lines.concat()
    });
    let all = bodies(&text);
    assert_eq!(all.len(), 41);
    assert!(all.iter().all(|b| *b == burger()));
    // The leader may still have its own.
    let text = leader_robot(&text, "robot = { model = \"unicycle\" }");
    let all = bodies(&text);
    assert_eq!(all[0], Body::UNICYCLE);
    assert!(all[1..].iter().all(|b| *b == burger()));
    let report = load(&text, "swarm.toml").unwrap().body_report();
    assert!(
        report.starts_with(
            "  body of the leader: ideal unicycle\n  body of followers 1–40: differential drive"
        ),
        "{report}"
    );
    // [swarm] has no robot key of its own.
    let shown = message(
        &edit(
            &swarm,
            "shape = \"grid\"\n",
            "shape = \"grid\"\nrobot = { mass = 1 }\n",
        ),
        "swarm.toml",
    );
    assert!(shown.contains("`swarm.robot`"), "{shown}");
}

/// The reason a bad value of a key is rejected with, by kind.
const NEGATIVE: (&str, &str) = ("-1.5", "must be positive, found -1.5");
const ZERO: (&str, &str) = ("0", "must be positive, found 0");
const NAN: (&str, &str) = ("nan", "NaN is not a finite number");
const NAN_EXPRESSION: (&str, &str) = ("\"sqrt(-1)\"", "NaN is not a finite number");
const INFINITE: (&str, &str) = ("\"1/0\"", "inf is not a finite number");
const UNKNOWN_SYMBOL: (&str, &str) = ("\"fast\"", "cannot read expression \"fast\"");
const WRONG_TYPE: (&str, &str) = (
    "true",
    "invalid type: boolean `true`, expected a number or an expression string",
);

#[test]
fn every_bad_value_of_a_robot_key_is_named_with_its_reason() {
    let positive = [
        "wheel_radius",
        "wheel_separation",
        "max_wheel_speed",
        "max_speed",
        "max_turn_rate",
        "max_accel",
        "max_turn_accel",
        "mass",
        "inertia",
        "max_torque",
        "dynamics_gain",
    ];
    let mut cases: Vec<(String, String, String)> = Vec::new();
    for key in positive {
        for (value, reason) in [
            NEGATIVE,
            ZERO,
            NAN,
            NAN_EXPRESSION,
            INFINITE,
            UNKNOWN_SYMBOL,
            WRONG_TYPE,
        ] {
            cases.push((
                with_robot(&BURGER, &[(key, value)]),
                format!("`robot.{key}`"),
                reason.to_owned(),
            ));
        }
    }
    // com_offset may be 0 or negative, but not more than the wheel separation
    // in magnitude.
    for (value, reason) in [NAN, NAN_EXPRESSION, INFINITE, UNKNOWN_SYMBOL, WRONG_TYPE] {
        cases.push((
            with_robot(&BURGER, &[("com_offset", value)]),
            "`robot.com_offset`".to_owned(),
            reason.to_owned(),
        ));
    }
    for value in ["0.16", "-0.2"] {
        cases.push((
            with_robot(&BURGER, &[("com_offset", value)]),
            "`robot.com_offset`".to_owned(),
            format!("must be less than wheel_separation = 0.16 m in magnitude, found {value}"),
        ));
    }
    // The names.
    for (key, value, reason) in [
        (
            "model",
            "\"tank\"",
            "unknown variant `tank`, expected `unicycle` or `differential_drive`",
        ),
        ("model", "1", "wanted string or table"),
        (
            "saturation",
            "\"wrap\"",
            "unknown variant `wrap`, expected `scale` or `clip`",
        ),
    ] {
        cases.push((
            with_robot(&BURGER, &[(key, value)]),
            format!("`robot.{key}`"),
            reason.to_owned(),
        ));
    }
    // The same in a robot's own table, named by its path.
    for (key, (value, reason)) in [
        ("max_wheel_speed", NEGATIVE),
        ("mass", ZERO),
        ("inertia", NAN),
        ("max_turn_rate", WRONG_TYPE),
    ] {
        let own = inline(&[(key, value)], &[]);
        cases.push((
            leader_robot(&with_robot(&BURGER, &[]), &own),
            format!("`leader.robot.{key}`"),
            reason.to_owned(),
        ));
        cases.push((
            follower_robot(&with_robot(&BURGER, &[]), 2, &own),
            format!("`follower[2].robot.{key}`"),
            reason.to_owned(),
        ));
    }
    cases.push((
        leader_robot(
            &with_robot(&BURGER, &[]),
            "robot = { saturation = \"wrap\" }",
        ),
        "`leader.robot.saturation`".to_owned(),
        "unknown variant `wrap`".to_owned(),
    ));
    let mut failures = Vec::new();
    for (i, (text, key, reason)) in cases.iter().enumerate() {
        let source = format!("robot-{i:02}.toml");
        let shown = match load(text, &source) {
            Ok(_) => {
                failures.push(format!("case {i} ({key} {reason}): accepted"));
                continue;
            }
            Err(e) => e.to_string(),
        };
        let line = format!("{key}: {reason}");
        if !shown.contains(&source) || !shown.contains(&line) {
            failures.push(format!("case {i}: no {line:?} in\n{shown}"));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases:\n\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n\n")
    );
}

#[test]
fn wheel_and_dynamics_keys_need_a_differential_drive() {
    let wheels = "needs model = \"differential_drive\": a unicycle has no wheels";
    let dynamics = "needs model = \"differential_drive\": the torque-level dynamics drive wheels";
    let cases = [
        (
            with_robot(&[("wheel_radius", "0.033")], &[]),
            format!("`robot.wheel_radius`: {wheels}"),
        ),
        (
            with_robot(&WHEELS, &[("model", "\"unicycle\"")]),
            format!("`robot.max_wheel_speed`: {wheels}"),
        ),
        (
            with_robot(&[("model", "\"unicycle\""), ("mass", "1")], &[]),
            format!("`robot.mass`: {dynamics}"),
        ),
        (
            with_robot(&[("dynamics_gain", "5")], &[]),
            format!("`robot.dynamics_gain`: {dynamics}"),
        ),
        (
            leader_robot(BASE, "robot = { wheel_separation = 0.2 }"),
            format!("`leader.robot.wheel_separation`: {wheels}"),
        ),
        (
            follower_robot(
                &with_robot(&BURGER, &[]),
                3,
                "robot = { model = \"unicycle\", inertia = 0.1 }",
            ),
            format!("`follower[3].robot.inertia`: {dynamics}"),
        ),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let shown = message(text, "unicycle.toml");
        assert!(
            shown.contains(expected),
            "case {i}: no {expected:?} in\n{shown}"
        );
    }
    // Every wheel key of a unicycle [robot] is named, each once.
    let shown = message(
        &with_robot(&WHEELS, &[("model", "\"unicycle\"")]),
        "unicycle.toml",
    );
    assert!(shown.contains(": 3 problems"), "{shown}");
}

#[test]
fn missing_and_partial_robot_keys_name_what_is_missing() {
    let dd = "missing: required with model = \"differential_drive\"";
    let partial =
        "missing: the torque-level dynamics need mass, inertia and max_torque together, found only";
    let cases: Vec<(String, Vec<String>, usize)> = vec![
        (
            with_robot(&WHEELS, &[("wheel_separation", "")]),
            vec![format!("`robot.wheel_separation`: {dd}")],
            1,
        ),
        (
            with_robot(&[("model", "\"differential_drive\"")], &[]),
            vec![
                format!("`robot.wheel_radius`: {dd}"),
                format!("`robot.wheel_separation`: {dd}"),
                format!("`robot.max_wheel_speed`: {dd}"),
            ],
            3,
        ),
        (
            with_robot(&WHEELS, &[("mass", "1.0"), ("max_torque", "1.4")]),
            vec![format!("`robot.inertia`: {partial} mass and max_torque")],
            1,
        ),
        (
            with_robot(&WHEELS, &[("mass", "1.0")]),
            vec![
                format!("`robot.inertia`: {partial} mass"),
                format!("`robot.max_torque`: {partial} mass"),
            ],
            2,
        ),
        (
            with_robot(&BURGER, &[("inertia", "")]),
            vec![format!("`robot.inertia`: {partial} mass and max_torque")],
            1,
        ),
        (
            with_robot(&WHEELS, &[("com_offset", "0.01")]),
            vec![
                "`robot.com_offset`: applies only with the torque-level dynamics (mass, inertia and max_torque)"
                    .to_owned(),
            ],
            1,
        ),
        (
            with_robot(&WHEELS, &[("dynamics_gain", "5")]),
            vec!["`robot.dynamics_gain`: applies only with the torque-level dynamics".to_owned()],
            1,
        ),
        // A robot's own table: what it lacks is named under its own path.
        (
            follower_robot(&with_robot(&WHEELS, &[]), 2, "robot = { mass = 2.0 }"),
            vec![
                format!("`follower[2].robot.inertia`: {partial} mass"),
                format!("`follower[2].robot.max_torque`: {partial} mass"),
            ],
            2,
        ),
        (
            leader_robot(BASE, "robot = { model = \"differential_drive\", wheel_radius = 0.05, max_wheel_speed = 4 }"),
            vec![format!("`leader.robot.wheel_separation`: {dd}")],
            1,
        ),
        // Switching the model starts afresh: the team's wheels are not inherited.
        (
            follower_robot(
                &with_robot(&[("max_speed", "1")], &[]),
                1,
                "robot = { model = \"differential_drive\", wheel_radius = 0.05 }",
            ),
            vec![
                format!("`follower[1].robot.wheel_separation`: {dd}"),
                format!("`follower[1].robot.max_wheel_speed`: {dd}"),
            ],
            2,
        ),
    ];
    for (i, (text, expected, count)) in cases.iter().enumerate() {
        let shown = message(text, "partial.toml");
        for line in expected {
            assert!(shown.contains(line), "case {i}: no {line:?} in\n{shown}");
        }
        let problems = format!(": {count} problem{}\n", if *count == 1 { "" } else { "s" });
        assert!(shown.contains(&problems), "case {i}: not {count}:\n{shown}");
    }
}

#[test]
fn a_problem_of_the_team_table_is_reported_once() {
    // Three followers and the leader inherit the bad value; one of them
    // overrides another key. The message lists the problem once.
    let text = with_robot(&BURGER, &[("mass", "-1.0")]);
    let text = follower_robot(&text, 2, "robot = { max_torque = 2.0 }");
    let shown = message(&text, "once.toml");
    assert!(shown.contains(": 1 problem\n"), "{shown}");
    assert!(
        shown.contains("`robot.mass`: must be positive, found -1"),
        "{shown}"
    );
    // A robot's override fixes nothing of the team's: [robot] must be valid
    // on its own.
    let text = with_robot(&WHEELS, &[("mass", "1.0")]);
    let text = leader_robot(&text, "robot = { inertia = 0.1, max_torque = 1 }");
    let shown = message(&text, "once.toml");
    assert!(shown.contains("`robot.inertia`: missing"), "{shown}");
    assert!(!shown.contains("`leader.robot"), "{shown}");
}

#[test]
fn unknown_robot_keys_are_rejected() {
    assert_all_rejected(&[
        invalid(
            "misspelt in [robot]",
            with_robot(&BURGER, &[("wheel_radus", "0.033")]),
            &["`robot.wheel_radus`", "unknown field `wheel_radus`"],
        ),
        invalid(
            "in the leader's table",
            leader_robot(BASE, "robot = { colour = \"red\" }"),
            &["`leader.robot.colour`", "unknown field `colour`"],
        ),
        invalid(
            "in a follower's table",
            follower_robot(BASE, 2, "robot = { masss = 1.0 }"),
            &["`follower[2].robot.masss`", "unknown field `masss`"],
        ),
        invalid(
            "robot as a table of tables",
            format!("{BASE}\n[[robot]]\nmass = 1.0\n"),
            &["`robot[1]`"],
        ),
    ]);
}

#[test]
fn robot_problems_point_at_the_bad_value() {
    let cases: Vec<(String, &str, &str)> = vec![
        (
            with_robot(&BURGER, &[("max_wheel_speed", "-6.5")]),
            "-6.5",
            "robot.max_wheel_speed",
        ),
        (
            follower_robot(&with_robot(&BURGER, &[]), 2, "robot = { mass = -2.5 }"),
            "-2.5",
            "follower[2].robot.mass",
        ),
        (
            leader_robot(BASE, "robot = { saturation = \"wrap\" }"),
            "\"wrap\"",
            "leader.robot.saturation",
        ),
        (
            with_robot(&[("wheel_radius", "0.0331")], &[]),
            "0.0331",
            "robot.wheel_radius",
        ),
        // A missing key is located at the key that requires it.
        (
            with_robot(&WHEELS, &[("wheel_radius", "")]),
            "\"differential_drive\"",
            "robot.wheel_radius",
        ),
        (
            with_robot(&WHEELS, &[("mass", "1.25")]),
            "1.25",
            "robot.inertia",
        ),
    ];
    for (i, (text, needle, key)) in cases.iter().enumerate() {
        let source = format!("robot-loc-{i}.toml");
        let (line, col) = line_col(text, needle);
        let expected = format!("{source}:{line}:{col}: `{key}`");
        let shown = message(text, &source);
        assert!(shown.contains(&expected), "no {expected:?}:\n{shown}");
    }
}

#[test]
fn caps_the_wheels_cannot_reach_are_named_as_warnings() {
    // The Burger's spec sheet: its wheels allow r·ω_max = 0.033·6.67 =
    // 0.22011 m/s, above the 0.22 m/s cap (no warning), and
    // 2·0.033·6.67/0.16 = 2.751375 rad/s, below the 2.84 rad/s cap.
    let burger = with_robot(&BURGER, &[]);
    assert_eq!(
        warnings(&burger),
        [
            "robot.max_turn_rate = 2.84 rad/s is unreachable: the wheels allow 2.751 rad/s, which is the limit that acts"
        ]
    );
    // It is a warning, not an error: the cap that acts is the wheels'.
    let turn_cap = load(&burger, "b.toml").unwrap().leader.body.turn_cap();
    assert_eq!(turn_cap, Some(2.0 * 0.033 * 6.67 / 0.16));
    // A max_speed above 0.22011 m/s.
    assert_eq!(
        warnings(&with_robot(
            &BURGER,
            &[("max_speed", "0.25"), ("max_turn_rate", "")]
        )),
        [
            "robot.max_speed = 0.25 m/s is unreachable: the wheels allow 0.2201 m/s, which is the limit that acts"
        ]
    );
    // Consistent numbers, and caps written as the wheels' own limits: none.
    for changes in [
        [("max_speed", "0.22"), ("max_turn_rate", "2.75")],
        [
            ("max_speed", "\"0.033*6.67\""),
            ("max_turn_rate", "\"2*0.033*6.67/0.160\""),
        ],
        [("max_speed", ""), ("max_turn_rate", "")],
    ] {
        let text = with_robot(&BURGER, &changes);
        assert_eq!(warnings(&text), Vec::<String>::new(), "{changes:?}");
    }
    // A unicycle's caps are its only limits: no warning.
    assert!(warnings(&with_robot(&[("max_turn_rate", "100")], &[])).is_empty());
    // The team's warning is given once, however many robots inherit it; a
    // robot whose own wheels make the team's cap unreachable is named.
    let consistent = with_robot(&BURGER, &[("max_turn_rate", "2.7")]);
    let text = follower_robot(&consistent, 2, "robot = { max_wheel_speed = 6.0 }");
    let text = follower_robot(&text, 3, "robot = { max_turn_rate = 3.0 }");
    assert_eq!(
        warnings(&text),
        [
            // 0.033·6 = 0.198 m/s, 2·0.198/0.16 = 2.475 rad/s.
            "robot.max_speed = 0.22 m/s is unreachable with the wheels of follower[2].robot: they allow 0.198 m/s, which is the limit that acts",
            "robot.max_turn_rate = 2.7 rad/s is unreachable with the wheels of follower[2].robot: they allow 2.475 rad/s, which is the limit that acts",
            "follower[3].robot.max_turn_rate = 3 rad/s is unreachable: the wheels allow 2.751 rad/s, which is the limit that acts",
        ]
    );
    assert_eq!(
        warnings(&follower_robot(&burger, 1, "robot = { mass = 2 }")).len(),
        1
    );
}

#[test]
fn the_body_report_names_each_distinct_body() {
    let burger = with_robot(&BURGER, &[]);
    let s = load(&burger, "b.toml").unwrap();
    assert_eq!(
        s.body_report(),
        "  bodies: differential drive r = 0.033 m, W = 0.16 m, wheels ≤ 6.67 rad/s, \
         |v| ≤ 0.22 m/s, |ω| ≤ 2.751 rad/s, |v̇| ≤ 2.5 m/s², |ω̇| ≤ 8 rad/s², clip; \
         torque dynamics m = 1 kg, I = 0.0035 kg·m², d = 0.01 m, τ ≤ 1.4 N·m, K = 12 1/s\n  \
         warning: robot.max_turn_rate = 2.84 rad/s is unreachable: the wheels allow 2.751 rad/s, \
         which is the limit that acts\n"
    );
    // Differing bodies: one line each, naming the robots.
    let text = leader_robot(BASE, &inline(&WHEELS, &[]));
    let text = follower_robot(&text, 2, "robot = { max_speed = 1, max_accel = 2 }");
    let s = load(&text, "mixed.toml").unwrap();
    assert_eq!(
        s.body_report(),
        "  body of the leader: differential drive r = 0.033 m, W = 0.16 m, wheels ≤ 6.67 rad/s, \
         |v| ≤ 0.2201 m/s, |ω| ≤ 2.751 rad/s, scale\n  \
         body of followers 1, 3: ideal unicycle\n  \
         body of follower 2: unicycle, |v| ≤ 1 m/s, |v̇| ≤ 2 m/s², scale\n"
    );
}

#[test]
fn a_torque_limit_that_cannot_hold_the_offset_is_named_as_a_warning() {
    // r/2·m·|d|·(ω̄² + 2·v̄·ω̄/W) with r = 0.033, m = 10, d = 0.1, v̄ = 0.22
    // (the cap), ω̄ = 2.751375 (the wheels'), W = 0.16:
    // 0.0165·(7.570064 + 7.566281) = 0.24975 N·m, above 0.2 N·m.
    let heavy = [
        ("mass", "10.0"),
        ("com_offset", "0.1"),
        ("max_torque", "0.2"),
    ];
    let w = warnings(&with_robot(&BURGER, &heavy));
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[1].starts_with("robot: max_torque = 0.2 N·m cannot hold the centre of mass's offset")
            && w[1].contains("needs up to 0.2497 N·m a wheel"),
        "{w:?}"
    );
    // 0.25 N·m holds it.
    let w = warnings(&with_robot(
        &BURGER,
        &[
            ("mass", "10.0"),
            ("com_offset", "0.1"),
            ("max_torque", "0.25"),
        ],
    ));
    assert_eq!(w.len(), 1, "{w:?}");
}
