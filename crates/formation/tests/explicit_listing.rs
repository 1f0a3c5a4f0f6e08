//! Long explicit listings of followers: a scenario whose `[[follower]]` tables
//! are read one at a time is the team that the same followers written as one
//! array give, a problem deep in a listing is reported at its key, line and
//! column in the whole file, and what the whole file's parser rejects (a
//! `follower` array beside the tables) is still rejected.

use formation::scenario::{Problem, Scenario};

/// How many followers the listings of these tests have.
const N: usize = 120;

/// The keys of follower `k` (1-based), without the table around them: every
/// key a follower has, the optional ones on some followers only, so that the
/// followers differ.
fn keys(k: usize) -> Vec<String> {
    let x = -0.5 * k as f64;
    let mut keys = vec![
        format!("pose = [{x}, {}, 0.{k}]", 0.01 * k as f64),
        format!("offset = [{x}, 0.25]"),
        format!(
            "controller = \"{}\"",
            ["bioinspired", "backstepping"][k % 2]
        ),
        format!("gains = [2.0, 3.0, 5.0] # follower {k}"),
    ];
    if k.is_multiple_of(3) {
        keys.push(format!("estimate = [1.0, -1.0, \"pi/{k}\", 0.5]"));
    }
    if k.is_multiple_of(5) {
        keys.push("xi = [1.0, 2.0, 3.0]".to_owned());
    }
    if k.is_multiple_of(7) {
        keys.push("robot = { max_speed = 0.2, max_turn_rate = 3.5 }".to_owned());
    }
    keys
}

/// The sections of the team but the followers: differential-drive robots
/// (whose turn-rate overrides above the wheels' limit are warnings), a path
/// graph `1–2–…–N` with follower 1 hearing the leader, one edge a line.
fn frame() -> (String, String) {
    let head = "name = \"listing\"\nduration = 0.2\ndt = 0.01\nsample = 0.1\n\n\
        [reference]\npose = [0.0, 0.0, 0.0]\nv = 1.0\nomega = 0.0\n\n\
        [leader]\npose = [0.0, 0.0, 0.0]\ncontroller = \"bioinspired\"\ngains = [0.5, 1.6, 2.0]\n\n\
        [robot]\nmodel = \"differential_drive\"\nwheel_radius = 0.033\n\
        wheel_separation = 0.16\nmax_wheel_speed = 6.67\n\n\
        [estimator]\nxi = [1.0, 1.0, 1.0]\nalpha = 20.0\nbeta = 5.0\n"
        .to_owned();
    let mut topology = "\n[topology]\nleader = [1]\nedges = [\n".to_owned();
    for k in 1..N {
        topology.push_str(&format!("  [{k}, {}],\n", k + 1));
    }
    topology.push_str("]\n");
    (head, topology)
}

/// The team as `[[follower]]` tables between the other sections, after
/// `[estimator]`.
fn tables() -> String {
    let (head, topology) = frame();
    let mut text = head;
    for k in 1..=N {
        text.push_str("\n[[follower]]\n");
        for key in keys(k) {
            text.push_str(&key);
            text.push('\n');
        }
    }
    text + &topology
}

/// The same team with the followers as one array of inline tables, a line each,
/// at the top of the file.
fn array() -> String {
    let (head, topology) = frame();
    let mut text = "follower = [\n".to_owned();
    for k in 1..=N {
        let keys: Vec<String> = keys(k)
            .iter()
            .map(|key| key.split(" #").next().unwrap_or(key).to_owned())
            .collect();
        text.push_str(&format!("  {{ {} }},\n", keys.join(", ")));
    }
    text + "]\n" + &head + &topology
}

fn load(text: &str) -> Result<Scenario, String> {
    Scenario::from_toml(text, "listing.toml", "listing").map_err(|e| e.to_string())
}

/// The problems of `text`, which must be invalid.
fn problems(text: &str) -> Vec<Problem> {
    match Scenario::from_toml(text, "listing.toml", "listing") {
        Ok(_) => panic!("the listing was accepted"),
        Err(e) => e.problems,
    }
}

/// `text` with its only `from` replaced by `to`, and the 1-based line and
/// column of `to`'s first character in the result.
fn edit(text: &str, from: &str, to: &str) -> (String, (usize, usize)) {
    assert_eq!(text.matches(from).count(), 1, "{from:?}");
    let at = text.find(from).expect("counted");
    let line = text[..at].matches('\n').count() + 1;
    let column = at - text[..at].rfind('\n').map_or(0, |p| p + 1) + 1;
    (text.replacen(from, to, 1), (line, column))
}

#[test]
fn a_listing_of_tables_is_the_team_the_array_gives() {
    let tables = load(&tables()).expect("the tables are valid");
    let array = load(&array()).expect("the array is valid");
    assert_eq!(tables.followers.len(), N);
    assert_eq!(tables.followers, array.followers);
    assert_eq!(tables.warnings, array.warnings);
    assert_eq!(tables.warnings.len(), N / 7, "{:?}", tables.warnings);
    assert_eq!(tables.leader, array.leader);
    assert_eq!(tables.estimator, array.estimator);
    let h = |s: &Scenario| s.graph.as_ref().map(|g| g.h_lower().collect::<Vec<_>>());
    assert_eq!(h(&tables), h(&array));
    // The listing as written: follower 10's own `xi`, follower 9's estimate.
    assert_eq!(tables.followers[9].xi, Some([1.0, 2.0, 3.0]));
    assert_eq!(tables.followers[8].estimate.speed, 0.5);
    assert_eq!(tables.followers[7].estimate.speed, 0.0);
}

#[test]
fn a_bad_value_in_follower_73_is_reported_at_its_key_and_position() {
    let (text, at) = edit(
        &tables(),
        "gains = [2.0, 3.0, 5.0] # follower 73\n",
        "gains = [2.0, -3.0, 5.0] # follower 73\n",
    );
    let column = at.1 + "gains = [2.0, ".len();
    assert_eq!(
        problems(&text),
        [Problem {
            key: "follower[73].gains[2]".to_owned(),
            location: Some((at.0, column)),
            reason: "must be positive, found -3".to_owned(),
        }]
    );
}

#[test]
fn an_unknown_key_in_follower_73_is_reported_at_its_key_and_position() {
    let (text, at) = edit(
        &tables(),
        "gains = [2.0, 3.0, 5.0] # follower 73\n",
        "gains = [2.0, 3.0, 5.0] # follower 73\nspeed = 1.0\n",
    );
    let problems = problems(&text);
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert_eq!(problems[0].key, "follower[73].speed");
    assert_eq!(problems[0].location, Some((at.0 + 1, 1)));
    assert!(
        problems[0].reason.starts_with("unknown field `speed`"),
        "{problems:?}"
    );
}

#[test]
fn problems_of_followers_and_topology_are_all_reported_in_the_whole_file() {
    let (text, gains) = edit(
        &tables(),
        "gains = [2.0, 3.0, 5.0] # follower 73\n",
        "gains = [0.0, 3.0, 5.0] # follower 73\n",
    );
    let (text, edge) = edit(&text, "  [100, 101],\n", "  [100, 101],\n  [101, 100],\n");
    let edge = (edge.0 + 1, edge.1 + 2);
    let found = problems(&text);
    let at: Vec<(&str, Option<(usize, usize)>)> =
        found.iter().map(|p| (p.key.as_str(), p.location)).collect();
    assert_eq!(
        at,
        [
            (
                "follower[73].gains[1]",
                Some((gains.0, gains.1 + "gains = [".len()))
            ),
            ("topology.edges[101]", Some(edge)),
        ],
        "{found:?}"
    );
}

#[test]
fn a_follower_table_that_is_not_toml_is_a_syntax_error_of_the_file() {
    let (text, at) = edit(
        &tables(),
        "gains = [2.0, 3.0, 5.0] # follower 73\n",
        "gains = [2.0, 3.0 5.0] # follower 73\n",
    );
    let problems = problems(&text);
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert_eq!(problems[0].key, "");
    assert_eq!(problems[0].location.map(|(line, _)| line), Some(at.0));
}

#[test]
fn a_follower_array_beside_the_tables_is_rejected() {
    for root in ["follower = []", "follower = [{ pose = [0, 0, 0] }]"] {
        let text = format!("{root}\n{}", tables());
        let problems = problems(&text);
        assert_eq!(problems.len(), 1, "{root}: {problems:?}");
        assert_eq!(problems[0].key, "", "{root}: a syntax error");
    }
}
