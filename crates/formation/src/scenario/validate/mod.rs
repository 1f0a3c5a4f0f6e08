//! The second stage of loading a scenario: every value checked against
//! docs/scenario-format.md §3–§5, one function per section, every problem
//! collected with its key and position. Problems are listed in the order the
//! sections are checked here, which is mostly the file's.

mod body;
mod checker;
mod estimator;
mod faults;
mod formation;
mod network;
mod reference;
mod robots;
mod safety;
mod swarm;
mod top_level;
mod topology;

use super::raw::{RawScenario, RawSwarm};
use super::{FollowerSpec, InputFile, Mode, Problem, Scenario};
use crate::estimation::graph::CommunicationGraph;
use crate::model::unicycle::Pose;
use body::TeamBody;
use checker::{Checker, item};
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;
use toml::Spanned;

/// Parses and validates `text`, reading the files it names relative to `base`;
/// `Err` holds every problem found.
pub(super) fn scenario(
    text: &str,
    default_name: &str,
    base: &Path,
) -> Result<Scenario, Vec<Problem>> {
    let mut c = Checker {
        text,
        problems: Vec::new(),
        warnings: Vec::new(),
    };
    let raw = match parse(text) {
        Ok(raw) => raw,
        Err((key, span, reason)) => {
            c.push(key, span, reason);
            return Err(c.problems);
        }
    };
    let scenario = convert(&mut c, raw, default_name, base);
    match scenario {
        Some(s) if c.problems.is_empty() => Ok(s),
        _ => {
            if c.problems.is_empty() {
                c.push("", None, "invalid scenario");
            }
            Err(c.problems)
        }
    }
}

/// Stage 1: TOML syntax, types, names, unknown and missing keys.
fn parse(text: &str) -> Result<RawScenario, (String, Option<Range<usize>>, String)> {
    let de = toml::Deserializer::parse(text)
        .map_err(|e| (String::new(), e.span(), e.message().to_owned()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let mut key = String::new();
        for segment in e.path().iter() {
            match segment {
                serde_path_to_error::Segment::Seq { index } => key = item(&key, *index),
                serde_path_to_error::Segment::Map { key: k }
                    if k.starts_with("$__serde_spanned") => {}
                serde_path_to_error::Segment::Map { key: k } => {
                    if !key.is_empty() {
                        key.push('.');
                    }
                    key.push_str(k);
                }
                serde_path_to_error::Segment::Enum { .. }
                | serde_path_to_error::Segment::Unknown => {}
            }
        }
        let inner = e.into_inner();
        let message = inner.message().to_owned();
        // "missing field `x`" names the key itself, not its table.
        if let Some(field) = message
            .strip_prefix("missing field `")
            .and_then(|m| m.strip_suffix('`'))
        {
            let full = if key.is_empty() {
                field.to_owned()
            } else {
                format!("{key}.{field}")
            };
            return (
                full,
                inner.span(),
                "missing: this key is required".to_owned(),
            );
        }
        (key, inner.span(), message)
    })
}

/// Stage 2: every section in turn, then the scenario if nothing was invalid.
fn convert(c: &mut Checker, raw: RawScenario, default_name: &str, base: &Path) -> Option<Scenario> {
    let name = top_level::name(c, raw.name.as_ref(), default_name);
    let time = top_level::time_grid(c, &raw);
    let integrator = top_level::integrator(raw.integrator);
    let reference = reference::reference(c, &raw.reference);
    let bodies = body::team(c, raw.robot.as_ref());
    let (leader_pose, leader) = robots::leader(c, &raw.leader, &bodies);
    let shunting = robots::shunting(c, raw.shunting.as_ref());
    let estimator_table = raw.estimator.as_ref().map(|e| e.get_ref());
    let estimator = estimator::estimator(c, estimator_table);
    let mode = estimator::mode(estimator_table);
    let heading = formation::heading(raw.formation.as_ref());
    let settle = formation::settle(c, raw.metrics.as_ref());
    let team = team(c, &raw, base, leader_pose, mode, &bodies);
    let network = raw
        .network
        .as_ref()
        .map(|t| network::network(c, t, time.dt, team.n, mode, team.graph.as_ref()));
    let safety = raw
        .safety
        .as_ref()
        .map(|t| (safety::section(c, t), t.span()));

    let scenario = Scenario {
        name,
        description: raw.description,
        duration: time.duration?,
        dt: time.dt?,
        sample: time.sample?,
        integrator,
        reference: reference?,
        leader: leader?,
        shunting: shunting?,
        estimator: estimator?,
        heading,
        settle: settle?,
        followers: team.followers?,
        graph: team.graph.map(Arc::new),
        network: match network {
            Some(spec) => Some(spec?),
            None => None,
        },
        inputs: team.inputs,
        safety: match &safety {
            Some((spec, _)) => Some(spec.clone()?),
            None => None,
        },
        warnings: Vec::new(),
    };
    if let Some((_, span)) = safety {
        safety::team(c, &scenario, span);
    }
    Some(Scenario {
        warnings: std::mem::take(&mut c.warnings),
        ..scenario
    })
}

/// The followers and their graph, from either source.
struct Team {
    /// How many followers there are (as far as can be told).
    n: usize,
    /// The followers, if all are valid.
    followers: Option<Vec<FollowerSpec>>,
    /// The communication graph, if given and valid.
    graph: Option<CommunicationGraph>,
    /// The files read for them (the CSV tables of `[swarm]`).
    inputs: Vec<InputFile>,
}

/// The followers and their graph: the `[[follower]]` tables and `[topology]`,
/// or `[swarm]` alone (which cannot be combined with them). `[estimator]` is
/// required when there are followers, `[topology]` too in distributed mode.
/// `leader` is the leader's initial pose, if valid; `bodies` the team's body.
fn team(
    c: &mut Checker,
    raw: &RawScenario,
    base: &Path,
    leader: Option<Pose>,
    mode: Mode,
    bodies: &TeamBody,
) -> Team {
    let followers: Vec<Option<FollowerSpec>> = raw
        .follower
        .iter()
        .enumerate()
        .map(|(i, f)| robots::follower(c, &item("follower", i), f, bodies))
        .collect();
    let swarm = raw.swarm.as_ref().map(|section| {
        alone(c, raw, section, !followers.is_empty());
        swarm::swarm(c, section, base, leader, mode, bodies.body)
    });
    let n = swarm.as_ref().map_or(followers.len(), |s| s.followers);
    if n > 0 && raw.estimator.is_none() {
        c.push(
            "estimator",
            None,
            "missing: the [estimator] table is required when there are followers",
        );
    }
    if let Some(s) = swarm {
        return Team {
            n,
            followers: s.specs,
            graph: s.graph,
            inputs: s.inputs,
        };
    }
    let graph = match &raw.topology {
        Some(t) => topology::topology(c, t, n),
        None => {
            if n > 0 && mode == Mode::Distributed {
                c.push(
                    "topology",
                    None,
                    "missing: the [topology] table is required in distributed mode with followers",
                );
            }
            None
        }
    };
    Team {
        n,
        followers: followers.into_iter().collect(),
        graph,
        inputs: Vec::new(),
    }
}

/// Problems of a `[swarm]` given with `[[follower]]` tables (`with_followers`)
/// or `[topology]`, which it replaces.
fn alone(c: &mut Checker, raw: &RawScenario, section: &Spanned<RawSwarm>, with_followers: bool) {
    if with_followers {
        c.push(
            "swarm",
            Some(section.span()),
            "cannot be combined with [[follower]] tables: the swarm generates the followers",
        );
    }
    if let Some(t) = &raw.topology {
        c.push(
            "swarm",
            Some(section.span()),
            format!(
                "cannot be combined with [topology] (line {}): the swarm generates the communication graph (swarm.topology)",
                c.location(t.span().start).0
            ),
        );
    }
}
