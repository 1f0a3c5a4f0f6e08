//! The communication graph of a `[swarm]`: its links made (or read from the
//! edge table), who hears the leader, and every problem of the graph reported
//! on the `[swarm]` key that decides it (docs/scenario-format.md §3;
//! docs/method.md §5).

use super::super::checker::Checker;
use super::Values;
use super::keys::Section;
use super::tables::{EdgeTable, SHOWN, more_rows};
use crate::estimation::graph::{CommunicationGraph, GraphError, List, Topology};
use crate::model::robot::Robot;
use crate::scenario::raw::{HearsName, LinksName};
use crate::scenario::swarm::{self as generate, HearsLeader, LinkCount, Links};
use std::ops::Range;
use toml::Spanned;

/// A generated graph may have at most this many links per follower.
pub(super) const LINKS_PER_FOLLOWER: usize = 50;

/// Checks that a geometric graph of `radius` has at most
/// [`LINKS_PER_FOLLOWER`]`·n` links, before making them.
fn fits(
    c: &mut Checker,
    span: Option<Range<usize>>,
    offsets: &[[f64; 2]],
    radius: f64,
) -> Option<()> {
    let limit = LINKS_PER_FOLLOWER * offsets.len();
    let (count, about) = match generate::geometric_link_count(offsets, radius, limit) {
        LinkCount::Exact(k) if k <= limit => return Some(()),
        LinkCount::Exact(k) => (k, ""),
        LinkCount::About(k) => (k, "about "),
    };
    // Links grow about as the square of the radius on evenly spread offsets.
    let suggested = radius * (limit as f64 / count as f64).sqrt();
    let digits = (2 - suggested.log10().floor() as i32).max(0);
    let scale = 10f64.powi(digits);
    let suggested = (suggested * scale).floor() / scale;
    c.push(
        "swarm.radius",
        span,
        format!(
            "radius = {radius} links {about}{count} pairs of followers, more than \
             {LINKS_PER_FOLLOWER}·n = {limit}; use a smaller radius (about {suggested:.prec$} \
             or less: the number of links grows about as the square of the radius)",
            prec = digits as usize
        ),
    );
    None
}

/// The graph of the swarm at `offsets`: the links of `swarm.topology` (or of
/// the edge `table`) and the followers that hear the leader, checked against
/// Assumption 2. `None` without a topology, where anything it needs is invalid,
/// or with problems.
pub(super) fn graph(
    c: &mut Checker,
    at: &Section,
    edges_file: Option<&Spanned<String>>,
    v: &Values,
    offsets: Option<&[[f64; 2]]>,
    table: Option<EdgeTable>,
    n: usize,
) -> Option<CommunicationGraph> {
    let kind = at.links?;
    let offsets = offsets?;
    let weight = v.weight?;
    let made = |kind| (generate::links(kind, offsets, weight), Vec::new(), true);
    let (edges, lines, complete) = match kind {
        LinksName::Csv => {
            let t = table?;
            (t.edges, t.lines, t.complete)
        }
        LinksName::Ring if n < 3 => return None,
        LinksName::Path => made(Links::Path),
        LinksName::Ring => made(Links::Ring),
        LinksName::Star => made(Links::Star),
        LinksName::Grid => made(Links::Grid {
            columns: v.columns?,
        }),
        LinksName::Nearest => made(Links::Nearest { k: v.neighbours? }),
        LinksName::Geometric => {
            let radius = v.radius?;
            fits(c, at.raw.radius.as_ref().map(|r| r.span()), offsets, radius)?;
            made(Links::Geometric { radius })
        }
    };
    let rule = match at.hears {
        HearsName::First => HearsLeader::First(v.leaders?),
        HearsName::Nearest => HearsLeader::Nearest(v.leaders?),
        HearsName::All => HearsLeader::All,
    };
    let leader_weight = v.leader_weight?;
    let topology = Topology {
        followers: n,
        leader: generate::hears_leader(rule, offsets)
            .into_iter()
            .map(|i| (i, leader_weight))
            .collect(),
        edges,
    };
    checked(c, at, edges_file, &topology, &lines, complete)
}

/// Problems of the generated `topology` reported on the `[swarm]` keys; the
/// graph if there are none. `lines`: the CSV line of each edge of an edge table
/// (empty for generated links); `complete`: whether every row of that table was
/// usable, else the whole-graph checks (connectivity) are skipped.
fn checked(
    c: &mut Checker,
    at: &Section,
    edges_file: Option<&Spanned<String>>,
    topology: &Topology,
    lines: &[u64],
    complete: bool,
) -> Option<CommunicationGraph> {
    let problems = match CommunicationGraph::new(topology) {
        Ok(graph) => return complete.then_some(graph),
        Err(problems) => problems,
    };
    let s = at.raw;
    let header = at.span.clone();
    let span = |v: Option<Range<usize>>| Some(v.unwrap_or_else(|| header.clone()));
    let mut bad_rows = 0;
    for problem in problems {
        if problem.item().is_none() && !complete {
            continue;
        }
        let (key, span, reason) = match (problem.item(), edges_file) {
            (Some((List::Edges, p)), Some(file)) if !lines.is_empty() => {
                bad_rows += 1;
                if bad_rows > SHOWN {
                    continue;
                }
                let reason = match problem {
                    GraphError::DuplicateEdge { first, i, j, .. } => format!(
                        "duplicate edge {}–{} (already on line {}; edges are undirected)",
                        Robot::Follower(i).team_number(),
                        Robot::Follower(j).team_number(),
                        lines[first]
                    ),
                    other => other.to_string(),
                };
                let written = file.get_ref();
                (
                    "swarm.edges",
                    Some(file.span()),
                    format!("{written}:{}: {reason}", lines[p]),
                )
            }
            (None, file) if matches!(problem, GraphError::Disconnected { .. }) => {
                match (at.links, file) {
                    (Some(LinksName::Nearest), _) => (
                        "swarm.neighbours",
                        span(s.neighbours.as_ref().map(|v| v.span())),
                        format!("{problem}; more neighbours link more followers"),
                    ),
                    (Some(LinksName::Geometric), _) => (
                        "swarm.radius",
                        span(s.radius.as_ref().map(|v| v.span())),
                        format!("{problem}; a larger radius links more followers"),
                    ),
                    (Some(LinksName::Csv), Some(file)) => (
                        "swarm.edges",
                        Some(file.span()),
                        format!("{}: {problem}", file.get_ref()),
                    ),
                    _ => (
                        "swarm.topology",
                        span(s.topology.as_ref().map(|v| v.span())),
                        problem.to_string(),
                    ),
                }
            }
            _ => ("swarm", Some(header.clone()), problem.to_string()),
        };
        c.push(key, span, reason);
    }
    if let (Some(file), true) = (edges_file, bad_rows > SHOWN) {
        c.push(
            "swarm.edges",
            Some(file.span()),
            format!("{}: {}", file.get_ref(), more_rows(bad_rows - SHOWN)),
        );
    }
    None
}
