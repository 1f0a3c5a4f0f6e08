//! `formation check`: the validation report.

use formation::estimation::graph::DENSE_ANALYSIS_UP_TO;
use formation::model::robot::Robot;
use formation::scenario::{Mode, Scenario};
use std::fmt::Write as _;

/// The validation report: the time grid and the facts of the graph.
pub fn check(s: &Scenario) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}: valid", s.name);
    let _ = writeln!(
        o,
        "  {} s at dt = {} s ({} steps), output every {} s",
        s.duration,
        s.dt,
        s.steps(),
        s.sample
    );
    let n = s.followers.len();
    let _ = writeln!(o, "  followers: {n}");
    o.push_str(&s.body_report());
    if n == 0 {
        return o;
    }
    let mode = match s.estimator.mode {
        Mode::Distributed => "distributed estimator",
        Mode::Global => "global information (every follower knows the leader's state)",
    };
    let _ = writeln!(o, "  mode: {mode}");
    let Some(g) = &s.graph else {
        let _ = writeln!(o, "  no communication graph given");
        return o;
    };
    let links: Vec<String> = g
        .edges()
        .take(LISTED)
        .map(|(i, j, w)| weighted(format!("{}-{}", number(i), number(j)), w))
        .collect();
    let _ = writeln!(o, "  links: {} ({})", g.links(), listed(links, g.links()));
    let hearing = g.hears_leader();
    let hears: Vec<String> = hearing
        .iter()
        .take(LISTED)
        .map(|&i| weighted(number(i).to_string(), g.leader_weight(i)))
        .collect();
    let _ = writeln!(o, "  hears the leader: {}", listed(hears, hearing.len()));
    match g.eigenvalue_range() {
        Some((lo, hi)) => {
            let _ = writeln!(
                o,
                "  H = L + diag(a_i0): lambda_min = {lo:.6}, lambda_max = {hi:.6}"
            );
        }
        None => {
            let _ = writeln!(
                o,
                "  H = L + diag(a_i0): eigenvalues not computed above {DENSE_ANALYSIS_UP_TO} followers"
            );
        }
    }
    let f = g.factor();
    let _ = writeln!(
        o,
        "  Cholesky factor of H: {} stored entries ({:.1} per follower)",
        f.stored_entries(),
        f.stored_entries() as f64 / n as f64
    );
    let _ = writeln!(
        o,
        "  Assumption 2: holds (the follower graph is connected and a follower hears the leader)"
    );
    o
}

/// Links and leader links listed in full up to this many.
const LISTED: usize = 12;

/// `items`, the first [`LISTED`] of `total`, joined, with the count of the rest.
fn listed(items: Vec<String>, total: usize) -> String {
    let mut text = items.join(", ");
    if total > items.len() {
        text.push_str(&format!(", … {} more", total - items.len()));
    }
    text
}

fn weighted(label: String, w: f64) -> String {
    if w == 1.0 {
        label
    } else {
        format!("{label} (weight {w})")
    }
}

/// Follower `i`'s number, as scenario files write it.
fn number(i: usize) -> usize {
    Robot::Follower(i).team_number()
}
