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
