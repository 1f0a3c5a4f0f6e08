//! The second stage of loading a scenario: every value checked against SPEC §11,
//! every problem collected with its key and position.

mod swarm;

use super::expr::Expr;
use super::raw::*;
use super::{EstimatorSpec, FollowerSpec, LeaderSpec, Mode, Problem, ReferenceSpec, Scenario};
use crate::control::formation_reference::HeadingRule;
use crate::control::shunting::Shunting;
use crate::control::tracking::{Controller, Gains};
use crate::dynamics::integrator::Method;
use crate::estimation::estimator::{LeaderEstimate, SpeedGains};
use crate::estimation::graph::{CommunicationGraph, GraphError, List, Topology};
use crate::model::unicycle::Pose;
use crate::transport::network::{LinkSpec, NetworkSpec};
use std::ops::Range;
use std::path::Path;

/// The most steps a run may take: far beyond any useful run, well inside `usize`.
const MAX_STEPS: f64 = 1e12;

/// What a number must satisfy.
#[derive(Clone, Copy)]
enum Rule {
    Finite,
    Positive,
    NonNegative,
    /// In `[0, 1)`.
    Probability,
}

/// Collects problems while converting raw values.
struct Checker<'a> {
    text: &'a str,
    problems: Vec<Problem>,
}

impl Checker<'_> {
    /// 1-based line and column of a byte offset.
    fn location(&self, offset: usize) -> (usize, usize) {
        let before = &self.text[..offset.min(self.text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        (line, column)
    }

    fn push(
        &mut self,
        key: impl Into<String>,
        span: Option<Range<usize>>,
        reason: impl Into<String>,
    ) {
        let location = span.map(|s| self.location(s.start));
        self.problems.push(Problem {
            key: key.into(),
            location,
            reason: reason.into(),
        });
    }

    /// Parses an expression; `t` only where `allow_t`. A constant must be finite.
    fn expression(&mut self, key: &str, value: &SReal, allow_t: bool) -> Option<Expr> {
        let expr = match value.get_ref() {
            Real::Number(x) => Expr::number(*x),
            Real::Expression(source) => match Expr::parse(source, allow_t) {
                Ok(e) => e,
                Err(e) => {
                    self.push(
                        key,
                        Some(value.span()),
                        format!("cannot read expression {source:?}: {e}"),
                    );
                    return None;
                }
            },
        };
        match expr.constant() {
            Some(x) if !x.is_finite() => {
                self.push(
                    key,
                    Some(value.span()),
                    format!("{x} is not a finite number"),
                );
                None
            }
            _ => Some(expr),
        }
    }

    /// A constant real number that satisfies `rule`.
    fn real(&mut self, key: &str, value: &SReal, rule: Rule) -> Option<f64> {
        let x = self.expression(key, value, false)?.constant()?;
        let reason = match rule {
            Rule::Finite => None,
            Rule::Positive => (x <= 0.0).then(|| format!("must be positive, found {x}")),
            Rule::NonNegative => (x < 0.0).then(|| format!("must not be negative, found {x}")),
            Rule::Probability => (!(0.0..1.0).contains(&x))
                .then(|| format!("must be at least 0 and less than 1, found {x}")),
        };
        match reason {
            Some(reason) => {
                self.push(key, Some(value.span()), reason);
                None
            }
            None => Some(x),
        }
    }

    /// An optional real with a default.
    fn real_or(
        &mut self,
        key: &str,
        value: Option<&SReal>,
        rule: Rule,
        default: f64,
    ) -> Option<f64> {
        value.map_or(Some(default), |v| self.real(key, v, rule))
    }

    /// An array of reals whose length is one of `lengths`.
    fn reals(
        &mut self,
        key: &str,
        value: &SReals,
        rule: Rule,
        lengths: &[usize],
    ) -> Option<Vec<f64>> {
        let items = value.get_ref();
        if !lengths.contains(&items.len()) {
            let wanted: Vec<String> = lengths.iter().map(|n| n.to_string()).collect();
            self.push(
                key,
                Some(value.span()),
                format!(
                    "expected {} numbers, found {}",
                    wanted.join(" or "),
                    items.len()
                ),
            );
            return None;
        }
        let values: Vec<Option<f64>> = items
            .iter()
            .enumerate()
            .map(|(i, v)| self.real(&format!("{key}[{}]", i + 1), v, rule))
            .collect();
        values.into_iter().collect()
    }

    fn array<const N: usize>(&mut self, key: &str, value: &SReals, rule: Rule) -> Option<[f64; N]> {
        self.reals(key, value, rule, &[N])?.try_into().ok()
    }

    fn pose(&mut self, key: &str, value: &SReals) -> Option<Pose> {
        self.array::<3>(key, value, Rule::Finite)
            .map(|[x, y, th]| Pose::new(x, y, th))
    }

    fn gains(&mut self, key: &str, value: &SReals) -> Option<Gains> {
        self.array::<3>(key, value, Rule::Positive)
            .map(|[k1, k2, k3]| Gains { k1, k2, k3 })
    }

    /// Checks that `x` is a whole multiple of `y`: with `m = round(x/y)`, `m ≥ 1`
    /// and `|x − m·y| ≤ 1e−9·x`.
    fn multiple(&mut self, key: &str, span: Range<usize>, x: f64, y: f64, of: &str) {
        let m = (x / y).round();
        if !(m >= 1.0 && (x - m * y).abs() <= 1e-9 * x) {
            self.push(
                key,
                Some(span),
                format!("{x} is not a whole multiple of {of} = {y}"),
            );
        }
    }
}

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
                serde_path_to_error::Segment::Seq { index } => {
                    key.push_str(&format!("[{}]", index + 1))
                }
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

/// Stage 2: values, ranges and the graph.
fn convert(c: &mut Checker, raw: RawScenario, default_name: &str, base: &Path) -> Option<Scenario> {
    let name = match &raw.name {
        Some(n) => {
            let s = n.get_ref();
            let bad = s.is_empty()
                || s == "."
                || s == ".."
                || s.contains(['/', '\\'])
                || s.chars().any(char::is_control);
            if bad {
                c.push(
                    "name",
                    Some(n.span()),
                    format!("{s:?} cannot name an output folder (no slashes, not empty)"),
                );
            }
            s.clone()
        }
        None => default_name.to_owned(),
    };

    let duration = c.real("duration", &raw.duration, Rule::Positive);
    let dt = c.real_or("dt", raw.dt.as_ref(), Rule::Positive, 0.001);
    let sample = c.real_or("sample", raw.sample.as_ref(), Rule::Positive, 0.05);
    if let (Some(dt), Some(sample)) = (dt, sample) {
        let span = raw
            .sample
            .as_ref()
            .or(raw.dt.as_ref())
            .map_or(0..0, |s| s.span());
        if dt > sample {
            c.push(
                "dt",
                raw.dt.as_ref().map(|s| s.span()),
                format!("{dt} exceeds sample = {sample}"),
            );
        } else {
            c.multiple("sample", span, sample, dt, "dt");
        }
        if let Some(duration) = duration {
            c.multiple("duration", raw.duration.span(), duration, sample, "sample");
            if duration / dt > MAX_STEPS {
                c.push(
                    "duration",
                    Some(raw.duration.span()),
                    format!("{duration} s at dt = {dt} s is more than {MAX_STEPS:e} steps"),
                );
            }
        }
    }
    let integrator = match raw.integrator {
        Some(IntegratorName::Euler) => Method::Euler,
        Some(IntegratorName::Rk4) | None => Method::Rk4,
    };

    let reference_pose = c.pose("reference.pose", &raw.reference.pose);
    let v = c.expression("reference.v", &raw.reference.v, true);
    let omega = c.expression("reference.omega", &raw.reference.omega, true);

    let leader_pose = c.pose("leader.pose", &raw.leader.pose);
    let leader_controller = match (raw.leader.controller, &raw.leader.gains) {
        (LeaderControllerName::OpenLoop, gains) => {
            // Unused, but a wrong value is still a mistake worth reporting.
            if let Some(g) = gains {
                c.gains("leader.gains", g);
            }
            Some(Controller::OpenLoop)
        }
        (name, Some(g)) => c.gains("leader.gains", g).map(|g| match name {
            LeaderControllerName::Backstepping => Controller::Backstepping(g),
            _ => Controller::Bioinspired(g),
        }),
        (_, None) => {
            c.push(
                "leader.gains",
                None,
                "missing: required unless the controller is open_loop",
            );
            None
        }
    };

    let sh = raw.shunting.as_ref();
    let a = c.real_or(
        "shunting.a",
        sh.and_then(|s| s.a.as_ref()),
        Rule::NonNegative,
        1.0,
    );
    let b = c.real_or(
        "shunting.b",
        sh.and_then(|s| s.b.as_ref()),
        Rule::Positive,
        1.0,
    );
    let d = c.real_or(
        "shunting.d",
        sh.and_then(|s| s.d.as_ref()),
        Rule::Positive,
        1.0,
    );
    let shunting = match (a, b, d) {
        (Some(a), Some(b), Some(d)) => Shunting::new(a, b, d),
        _ => None,
    };

    let est = raw.estimator.as_ref().map(|e| e.get_ref());
    let xi = match est.and_then(|e| e.xi.as_ref()) {
        Some(x) => c.array::<3>("estimator.xi", x, Rule::Positive),
        None => Some([1.0; 3]),
    };
    let alpha = c.real_or(
        "estimator.alpha",
        est.and_then(|e| e.alpha.as_ref()),
        Rule::Positive,
        20.0,
    );
    let beta = c.real_or(
        "estimator.beta",
        est.and_then(|e| e.beta.as_ref()),
        Rule::Positive,
        5.0,
    );
    let sign_width = c.real_or(
        "estimator.sign_width",
        est.and_then(|e| e.sign_width.as_ref()),
        Rule::NonNegative,
        0.0,
    );
    let mode = match est.and_then(|e| e.mode) {
        Some(ModeName::Global) => Mode::Global,
        Some(ModeName::Distributed) | None => Mode::Distributed,
    };
    let heading = match raw.formation.as_ref().and_then(|f| f.heading) {
        Some(HeadingName::Path) => HeadingRule::Path,
        Some(HeadingName::Leader) | None => HeadingRule::Leader,
    };
    let settle = c.real_or(
        "metrics.settle",
        raw.metrics.as_ref().and_then(|m| m.settle.as_ref()),
        Rule::Positive,
        0.1,
    );

    let followers: Vec<Option<FollowerSpec>> = raw
        .follower
        .iter()
        .enumerate()
        .map(|(i, f)| follower(c, &format!("follower[{}]", i + 1), f))
        .collect();
    let swarm = raw.swarm.as_ref().map(|section| {
        if !followers.is_empty() {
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
        swarm::swarm(c, section, base, leader_pose, mode)
    });
    let n = swarm.as_ref().map_or(followers.len(), |s| s.followers);
    if n > 0 && raw.estimator.is_none() {
        c.push(
            "estimator",
            None,
            "missing: the [estimator] table is required when there are followers",
        );
    }
    let (swarm_specs, swarm_graph, inputs) = match swarm {
        Some(s) => (Some(s.specs), s.graph, s.inputs),
        None => (None, None, Vec::new()),
    };
    let graph = match (&raw.topology, swarm_specs.is_some()) {
        (_, true) => swarm_graph,
        (Some(t), false) => topology(c, t, n),
        (None, false) => {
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
    let network = raw
        .network
        .as_ref()
        .map(|t| network(c, t, dt, n, mode, graph.as_ref()));

    Some(Scenario {
        name,
        description: raw.description,
        duration: duration?,
        dt: dt?,
        sample: sample?,
        integrator,
        reference: ReferenceSpec {
            pose: reference_pose?,
            v: v?,
            omega: omega?,
        },
        leader: LeaderSpec {
            pose: leader_pose?,
            controller: leader_controller?,
        },
        shunting: shunting?,
        estimator: EstimatorSpec {
            mode,
            xi: xi?,
            speed: SpeedGains {
                alpha: alpha?,
                beta: beta?,
                sign_width: sign_width?,
            },
        },
        heading,
        settle: settle?,
        followers: match swarm_specs {
            Some(specs) => specs?,
            None => followers.into_iter().collect::<Option<Vec<_>>>()?,
        },
        graph: graph.map(std::sync::Arc::new),
        network: match network {
            Some(spec) => Some(spec?),
            None => None,
        },
        inputs,
    })
}

fn follower(c: &mut Checker, key: &str, f: &RawFollower) -> Option<FollowerSpec> {
    let pose = c.pose(&format!("{key}.pose"), &f.pose);
    let offset = c.array::<2>(&format!("{key}.offset"), &f.offset, Rule::Finite);
    let estimate = match &f.estimate {
        Some(e) => c
            .reals(&format!("{key}.estimate"), e, Rule::Finite, &[3, 4])
            .map(|v| LeaderEstimate {
                pose: Pose::new(v[0], v[1], v[2]),
                speed: v.get(3).copied().unwrap_or(0.0),
            }),
        None => Some(LeaderEstimate::default()),
    };
    let gains = c.gains(&format!("{key}.gains"), &f.gains);
    let xi = match &f.xi {
        Some(x) => Some(c.array::<3>(&format!("{key}.xi"), x, Rule::Positive)?),
        None => None,
    };
    let gains = gains?;
    Some(FollowerSpec {
        pose: pose?,
        offset: offset?,
        estimate: estimate?,
        controller: match f.controller {
            FollowerControllerName::Bioinspired => Controller::Bioinspired(gains),
            FollowerControllerName::Backstepping => Controller::Backstepping(gains),
        },
        xi,
    })
}

fn weights(c: &mut Checker, key: &str, given: Option<&SReals>, count: usize) -> Option<Vec<f64>> {
    match given {
        None => Some(vec![1.0; count]),
        Some(w) => c.reals(key, w, Rule::Positive, &[count]),
    }
}

/// Follower numbers `1…n` to 0-based indices; `None` (with a problem) if out of range.
fn index(c: &mut Checker, key: &str, value: &toml::Spanned<i64>, n: usize) -> Option<usize> {
    let k = *value.get_ref();
    if k >= 1 && (k as u64) <= n as u64 {
        Some(k as usize - 1)
    } else {
        c.push(
            key,
            Some(value.span()),
            format!(
                "follower {k} does not exist (there {} {n}, numbered from 1)",
                if n == 1 { "is" } else { "are" }
            ),
        );
        None
    }
}

fn topology(
    c: &mut Checker,
    t: &toml::Spanned<RawTopology>,
    n: usize,
) -> Option<CommunicationGraph> {
    let raw = t.get_ref();
    let empty_list = toml::Spanned::new(0..0, Vec::new());
    let leader_list = raw.leader.as_ref().unwrap_or(&empty_list);
    let leader_w = weights(
        c,
        "topology.leader_weights",
        raw.leader_weights.as_ref(),
        leader_list.get_ref().len(),
    );
    let weight = |w: &Option<Vec<f64>>, p: usize| w.as_ref().map_or(1.0, |w| w[p]);
    let mut topology = Topology {
        followers: n,
        ..Topology::default()
    };
    // The position in the file of each entry kept in `topology`.
    let (mut leader_at, mut edge_at) = (Vec::new(), Vec::new());
    for (p, k) in leader_list.get_ref().iter().enumerate() {
        if let Some(i) = index(c, &format!("topology.leader[{}]", p + 1), k, n) {
            topology.leader.push((i, weight(&leader_w, p)));
            leader_at.push(p);
        }
    }
    let empty_edges = toml::Spanned::new(0..0, Vec::new());
    let edge_list = raw.edges.as_ref().unwrap_or(&empty_edges);
    let edge_w = weights(
        c,
        "topology.edge_weights",
        raw.edge_weights.as_ref(),
        edge_list.get_ref().len(),
    );
    for (p, e) in edge_list.get_ref().iter().enumerate() {
        let key = format!("topology.edges[{}]", p + 1);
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
                (
                    format!("topology.leader[{}]", p + 1),
                    leader_list.get_ref()[p].span(),
                )
            }
            Some((List::Edges, p)) => {
                let p = edge_at[p];
                (
                    format!("topology.edges[{}]", p + 1),
                    edge_list.get_ref()[p].span(),
                )
            }
            None => ("topology".to_owned(), t.span()),
        };
        let reason = match problem {
            GraphError::DuplicateLeaderLink { follower, .. } => {
                format!("follower {} is listed twice", follower + 1)
            }
            GraphError::DuplicateEdge { i, j, .. } => {
                format!("duplicate edge {}–{} (edges are undirected)", i + 1, j + 1)
            }
            other => other.to_string(),
        };
        c.push(key, Some(span), reason);
    }
    None
}

/// Robot numbers `0` (the leader) and `1…n` (the followers); `None` (with a
/// problem) if out of range.
fn robot(c: &mut Checker, key: &str, value: &toml::Spanned<i64>, n: usize) -> Option<usize> {
    let k = *value.get_ref();
    if k >= 0 && (k as u64) <= n as u64 {
        Some(k as usize)
    } else {
        let robots = match n {
            0 => "there are no followers: the leader is robot 0".to_owned(),
            1 => "robots are 0, the leader, and 1, the follower".to_owned(),
            n => format!("robots are 0, the leader, and followers 1…{n}"),
        };
        c.push(
            key,
            Some(value.span()),
            format!("robot {k} does not exist ({robots})"),
        );
        None
    }
}

/// A link's own value if given, else the section's (`None` if that was invalid).
fn override_or(
    c: &mut Checker,
    key: &str,
    value: Option<&SReal>,
    rule: Rule,
    default: Option<f64>,
) -> Option<f64> {
    match value {
        Some(v) => c.real(key, v, rule),
        None => default,
    }
}

/// The `[network]` section. Links are checked against the graph only when
/// `[topology]` is valid (`graph` given) or there are no followers.
fn network(
    c: &mut Checker,
    t: &toml::Spanned<RawNetwork>,
    dt: Option<f64>,
    n: usize,
    mode: Mode,
    graph: Option<&CommunicationGraph>,
) -> Option<NetworkSpec> {
    let raw = t.get_ref();
    if mode == Mode::Global {
        c.push(
            "network",
            Some(t.span()),
            "the network carries the estimator's messages; global mode has none",
        );
    }
    let period = c.real("network.period", &raw.period, Rule::Positive);
    if let (Some(period), Some(dt)) = (period, dt) {
        c.multiple("network.period", raw.period.span(), period, dt, "dt");
    }
    let latency = c.real_or(
        "network.latency",
        raw.latency.as_ref(),
        Rule::NonNegative,
        0.0,
    );
    let jitter = c.real_or(
        "network.jitter",
        raw.jitter.as_ref(),
        Rule::NonNegative,
        0.0,
    );
    let loss = c.real_or("network.loss", raw.loss.as_ref(), Rule::Probability, 0.0);
    let seed = match &raw.seed {
        Some(s) if *s.get_ref() < 0 => {
            let k = *s.get_ref();
            c.push(
                "network.seed",
                Some(s.span()),
                format!("must not be negative, found {k}"),
            );
            None
        }
        Some(s) => Some(*s.get_ref() as u64),
        None => Some(0),
    };
    let timeout = match &raw.timeout {
        Some(v) => c.real("network.timeout", v, Rule::Positive),
        None => period.map(|p| 5.0 * p),
    };
    let noise = raw.noise.as_ref();
    let position_noise = c.real_or(
        "network.noise.position",
        noise.and_then(|x| x.position.as_ref()),
        Rule::NonNegative,
        0.0,
    );
    let heading_noise = c.real_or(
        "network.noise.heading",
        noise.and_then(|x| x.heading.as_ref()),
        Rule::NonNegative,
        0.0,
    );

    let mut valid = true;
    let mut failures = Vec::new();
    // (robot, position in the list) of each valid robot number.
    let mut failing: Vec<(usize, usize)> = Vec::new();
    for (p, f) in raw.failures.iter().enumerate() {
        let key = format!("network.failures[{}]", p + 1);
        let r = robot(c, &format!("{key}.robot"), &f.robot, n);
        let at = c.real(&format!("{key}.at"), &f.at, Rule::NonNegative);
        let Some(r) = r else {
            valid = false;
            continue;
        };
        if let Some(&(_, q)) = failing.iter().find(|&&(s, _)| s == r) {
            c.push(
                format!("{key}.robot"),
                Some(f.robot.span()),
                format!("robot {r} already fails in network.failures[{}]", q + 1),
            );
            valid = false;
            continue;
        }
        failing.push((r, p));
        match at {
            Some(at) => failures.push((r, at)),
            None => valid = false,
        }
    }

    let mut overrides = Vec::new();
    // (from, to, position in the list) of each link between robots that talk.
    let mut linked: Vec<(usize, usize, usize)> = Vec::new();
    for (p, l) in raw.link.iter().enumerate() {
        let key = format!("network.link[{}]", p + 1);
        let from = robot(c, &format!("{key}.from"), &l.from, n);
        let to = robot(c, &format!("{key}.to"), &l.to, n);
        let spec = (
            override_or(
                c,
                &format!("{key}.latency"),
                l.latency.as_ref(),
                Rule::NonNegative,
                latency,
            ),
            override_or(
                c,
                &format!("{key}.jitter"),
                l.jitter.as_ref(),
                Rule::NonNegative,
                jitter,
            ),
            override_or(
                c,
                &format!("{key}.loss"),
                l.loss.as_ref(),
                Rule::Probability,
                loss,
            ),
        );
        let (Some(from), Some(to)) = (from, to) else {
            valid = false;
            continue;
        };
        let to_key = format!("{key}.to");
        let reason = if from == to {
            Some(format!("a link from robot {from} to itself"))
        } else if to == 0 {
            Some(format!(
                "followers never send to the leader (a link from follower {from} to robot 0)"
            ))
        } else if let Some(graph) = graph {
            if from == 0 {
                (graph.leader_weight(to - 1) <= 0.0).then(|| {
                    format!("follower {to} does not hear the leader (it is not in topology.leader)")
                })
            } else {
                (!graph.neighbours(from - 1).iter().any(|&(j, _)| j == to - 1)).then(|| {
                    format!(
                        "followers {from} and {to} do not communicate (no edge {from}–{to} in topology.edges)"
                    )
                })
            }
        } else {
            None
        };
        if let Some(reason) = reason {
            c.push(to_key, Some(l.to.span()), reason);
            valid = false;
            continue;
        }
        if let Some(&(_, _, q)) = linked.iter().find(|&&(f, t, _)| f == from && t == to) {
            c.push(
                key,
                Some(l.from.span()),
                format!(
                    "the link {from}→{to} is already given in network.link[{}]",
                    q + 1
                ),
            );
            valid = false;
            continue;
        }
        linked.push((from, to, p));
        let (Some(latency), Some(jitter), Some(loss)) = spec else {
            valid = false;
            continue;
        };
        overrides.push((
            from,
            to,
            LinkSpec {
                latency,
                jitter,
                loss,
            },
        ));
    }

    if !valid {
        return None;
    }
    Some(NetworkSpec {
        period: period?,
        timeout: timeout?,
        seed: seed?,
        link: LinkSpec {
            latency: latency?,
            jitter: jitter?,
            loss: loss?,
        },
        overrides,
        position_noise: position_noise?,
        heading_noise: heading_noise?,
        failures,
    })
}
