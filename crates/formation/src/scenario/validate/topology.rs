//! `[topology]`: the communication graph of the `[[follower]]` tables, checked
//! against Assumption 2 (docs/scenario-format.md §3; docs/method.md §5).

use super::checker::{Checker, Rule, item};
use crate::estimation::graph::{CommunicationGraph, GraphError, List, Topology};
use crate::model::robot::Robot;
use crate::scenario::raw::{RawTopology, SReals};
use toml::Spanned;

/// The weight of a link whose weight is not given (`a_i0` of a follower that
/// hears the leader, `a_ij` of an edge).
pub const DEFAULT_WEIGHT: f64 = 1.0;

/// The weights of a list of `count` links: each positive, as many as the links;
/// all [`DEFAULT_WEIGHT`] if not given.
fn weights(c: &mut Checker, key: &str, given: Option<&SReals>, count: usize) -> Option<Vec<f64>> {
    match given {
        None => Some(vec![DEFAULT_WEIGHT; count]),
        Some(w) => c.reals(key, w, Rule::Positive, &[count]),
    }
}

/// The 0-based index of the follower numbered `number` of `n`, if it exists.
pub(super) fn follower_index(number: impl TryInto<usize>, n: usize) -> Option<usize> {
    let number = number.try_into().ok().filter(|&k| k <= n)?;
    Robot::numbered(number).follower()
}

/// Why the follower numbered `number` does not exist, of `n`.
pub(super) fn no_such_follower(number: impl std::fmt::Display, n: usize) -> String {
    format!(
        "follower {number} does not exist (there {} {n}, numbered from 1)",
        if n == 1 { "is" } else { "are" }
    )
}

/// A follower number `1…n` as its 0-based index; `None` (with a problem) if out
/// of range.
fn index(c: &mut Checker, key: &str, value: &Spanned<i64>, n: usize) -> Option<usize> {
    let k = *value.get_ref();
    let follower = follower_index(k, n);
    if follower.is_none() {
        c.push(key, Some(value.span()), no_such_follower(k, n));
    }
    follower
}

/// `[topology]` for `n` followers: the graph if every entry is valid and the
/// graph satisfies Assumption 2; `None` (with the problems) otherwise, and
/// also without followers, which need no graph.
pub(super) fn topology(
    c: &mut Checker,
    t: &Spanned<RawTopology>,
    n: usize,
) -> Option<CommunicationGraph> {
    let raw = t.get_ref();
    let empty_list = Spanned::new(0..0, Vec::new());
    let leader_list = raw.leader.as_ref().unwrap_or(&empty_list);
    let leader_w = weights(
        c,
        "topology.leader_weights",
        raw.leader_weights.as_ref(),
        leader_list.get_ref().len(),
    );
    let weight = |w: &Option<Vec<f64>>, p: usize| w.as_ref().map_or(DEFAULT_WEIGHT, |w| w[p]);
    let mut topology = Topology {
        followers: n,
        ..Topology::default()
    };
    // The position in the file of each entry kept in `topology`.
    let (mut leader_at, mut edge_at) = (Vec::new(), Vec::new());
    for (p, k) in leader_list.get_ref().iter().enumerate() {
        if let Some(i) = index(c, &item("topology.leader", p), k, n) {
            topology.leader.push((i, weight(&leader_w, p)));
            leader_at.push(p);
        }
    }
    let empty_edges = Spanned::new(0..0, Vec::new());
    let edge_list = raw.edges.as_ref().unwrap_or(&empty_edges);
    let edge_w = weights(
        c,
        "topology.edge_weights",
        raw.edge_weights.as_ref(),
        edge_list.get_ref().len(),
    );
    for (p, e) in edge_list.get_ref().iter().enumerate() {
        let key = item("topology.edges", p);
        let [a, b] = e.get_ref().as_slice() else {
            let found = e.get_ref().len();
            c.push(
                &key,
                Some(e.span()),
                format!("an edge is two follower numbers, found {found}"),
            );
            continue;
        };
        if let (Some(i), Some(j)) = (index(c, &key, a, n), index(c, &key, b, n)) {
            topology.edges.push((i, j, weight(&edge_w, p)));
            edge_at.push(p);
        }
    }
    let all_valid = leader_at.len() == leader_list.get_ref().len()
        && edge_at.len() == edge_list.get_ref().len();
    if n == 0 {
        // Nothing to connect: a scenario without followers needs no graph.
        return None;
    }
    let problems = match CommunicationGraph::new(&topology) {
        Ok(graph) => return all_valid.then_some(graph),
        Err(problems) => problems,
    };
    for problem in problems {
        // Connectivity cannot be judged once an entry was dropped as invalid.
        let whole_graph = problem.item().is_none();
        if whole_graph && !all_valid {
            continue;
        }
        let (key, span) = match problem.item() {
            Some((List::Leader, p)) => {
                let p = leader_at[p];
                (item("topology.leader", p), leader_list.get_ref()[p].span())
            }
            Some((List::Edges, p)) => {
                let p = edge_at[p];
                (item("topology.edges", p), edge_list.get_ref()[p].span())
            }
            None => ("topology".to_owned(), t.span()),
        };
        let reason = match problem {
            GraphError::DuplicateLeaderLink { follower, .. } => {
                format!("{} is listed twice", Robot::Follower(follower))
            }
            GraphError::DuplicateEdge { i, j, .. } => format!(
                "duplicate edge {}–{} (edges are undirected)",
                Robot::Follower(i).team_number(),
                Robot::Follower(j).team_number()
            ),
            other => other.to_string(),
        };
        c.push(key, Some(span), reason);
    }
    None
}
