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
mod pieces;
mod reference;
mod robots;
mod safety;
mod swarm;
mod top_level;
mod topology;

use super::raw::{RawFollower, RawScenario, RawSwarm};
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
///
/// A file with `[[follower]]` tables is read in pieces ([`pieces`]): the rest
/// of the file, then each follower's table as it is checked. Should any piece
/// have a problem, the whole file is read and checked again as one document, so
/// that its problems are reported exactly as for any file: the first problem
/// of structure in the order the whole file's parser meets it, every position
/// in the whole file.
pub(super) fn scenario(
    text: &str,
    default_name: &str,
    base: &Path,
) -> Result<Scenario, Vec<Problem>> {
    match pieces::split(text).and_then(|p| in_pieces(&p, default_name, base)) {
        Some(scenario) => Ok(scenario),
        None => whole(text, default_name, base),
    }
}

/// [`scenario`] of `text` read as one document.
fn whole(text: &str, default_name: &str, base: &Path) -> Result<Scenario, Vec<Problem>> {
    let mut c = Checker::new(text);
    let raw = match parse(text) {
        Ok(raw) => raw,
        Err((key, span, reason)) => {
            c.push(key, span, reason);
            return Err(c.problems);
        }
    };
    let listing = Listing::Parsed(&raw.follower);
    let scenario = convert(&mut c, &raw, listing, default_name, base);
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

/// The scenario of a file cut into `pieces`, if every piece is valid.
fn in_pieces(pieces: &pieces::Pieces, default_name: &str, base: &Path) -> Option<Scenario> {
    let mut raw = parse(&pieces.rest).ok()?;
    pieces::fill(&mut raw.topology, &pieces.arrays)?;
    if !raw.follower.is_empty() {
        // `follower = [...]` besides `[[follower]]` tables: the whole file's parser judges.
        return None;
    }
    // Positions would be of the rest, not of the file: no problem found here is
    // reported, the file is checked again whole.
    let mut c = Checker::new(&pieces.rest);
    let listing = Listing::Pieces(&pieces.followers);
    let scenario = convert(&mut c, &raw, listing, default_name, base)?;
    c.problems.is_empty().then_some(scenario)
}

/// The `[[follower]]` tables of a file.
#[derive(Clone, Copy)]
enum Listing<'a> {
    /// Deserialized with the rest of the file.
    Parsed(&'a [RawFollower]),
    /// Each table's text, deserialized as the table is checked.
    Pieces(&'a [&'a str]),
}

impl Listing<'_> {
    /// How many followers the tables list.
    fn len(self) -> usize {
        match self {
            Listing::Parsed(followers) => followers.len(),
            Listing::Pieces(pieces) => pieces.len(),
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
fn convert(
    c: &mut Checker,
    raw: &RawScenario,
    listing: Listing,
    default_name: &str,
    base: &Path,
) -> Option<Scenario> {
    let name = top_level::name(c, raw.name.as_ref(), default_name);
    let time = top_level::time_grid(c, raw);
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
    let team = team(c, raw, listing, base, leader_pose, mode, &bodies);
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
        description: raw.description.clone(),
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

/// The followers and their graph: the `[[follower]]` tables of `listing` and
/// `[topology]`, or `[swarm]` alone (which cannot be combined with them).
/// `[estimator]` is required when there are followers, `[topology]` too in
/// distributed mode. `leader` is the leader's initial pose, if valid; `bodies`
/// the team's body.
fn team(
    c: &mut Checker,
    raw: &RawScenario,
    listing: Listing,
    base: &Path,
    leader: Option<Pose>,
    mode: Mode,
    bodies: &TeamBody,
) -> Team {
    let listed = listing.len();
    let mut specs = Vec::with_capacity(listed);
    let mut valid = true;
    let mut check = |c: &mut Checker, i: usize, f: Option<&RawFollower>| {
        let key = item("follower", i);
        let spec = match f {
            Some(f) => robots::follower(c, &key, f, bodies),
            None => {
                // A piece only, whose problems are not reported (see `scenario`).
                c.push(key, None, "cannot be read on its own");
                None
            }
        };
        match spec {
            Some(spec) => specs.push(spec),
            None => valid = false,
        }
    };
    match listing {
        Listing::Parsed(followers) => {
            for (i, f) in followers.iter().enumerate() {
                check(c, i, Some(f));
            }
        }
        Listing::Pieces(texts) => {
            for (b, block) in texts.chunks(pieces::BLOCK).enumerate() {
                for (j, f) in pieces::followers(block).iter().enumerate() {
                    check(c, b * pieces::BLOCK + j, f.as_ref());
                }
            }
        }
    }
    let followers = valid.then_some(specs);
    let swarm = raw.swarm.as_ref().map(|section| {
        alone(c, raw, section, listed > 0);
        swarm::swarm(c, section, base, leader, mode, bodies.body)
    });
    let n = swarm.as_ref().map_or(listed, |s| s.followers);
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
        followers,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::listing;

    #[test]
    fn a_listing_read_in_pieces_is_the_listing_read_whole() {
        let text = listing::explicit(2100);
        let split = pieces::split(&text).expect("the listing has follower tables");
        assert_eq!(split.followers.len(), 2100);
        let in_pieces = in_pieces(&split, "x", Path::new("")).expect("valid");
        let whole = whole(&text, "x", Path::new("")).expect("valid");
        assert_eq!(in_pieces.followers.len(), 2100);
        assert_eq!(in_pieces.followers, whole.followers);
        assert_eq!(in_pieces.leader, whole.leader);
        assert_eq!(in_pieces.estimator, whole.estimator);
        assert_eq!(in_pieces.warnings, whole.warnings);
        let h = |s: &Scenario| s.graph.as_ref().map(|g| g.h_lower().collect::<Vec<_>>());
        assert_eq!(h(&in_pieces), h(&whole));
    }
}
