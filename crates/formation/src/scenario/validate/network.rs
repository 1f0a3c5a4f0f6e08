//! `[network]`: the simulated network of the sampled-data agents, its links'
//! defaults and overrides, sensing noise, robot failures, temporary faults
//! and the recovery from them (docs/scenario-format.md §3; docs/method.md §9,
//! §15).

use super::checker::{Checker, Rule, item};
use super::faults::faults;
use crate::estimation::graph::CommunicationGraph;
use crate::model::robot::Robot;
use crate::scenario::Mode;
use crate::scenario::raw::{RawFailure, RawLink, RawNetwork, SReal};
use crate::transport::network::{DEFAULT_SILENCE, LinkSpec, NetworkSpec};
use toml::Spanned;

/// A link's latency when `latency` is not given, s.
pub const DEFAULT_LATENCY: f64 = 0.0;
/// A link's jitter when `jitter` is not given, s.
pub const DEFAULT_JITTER: f64 = 0.0;
/// A link's probability of losing a message when `loss` is not given.
pub const DEFAULT_LOSS: f64 = 0.0;
/// The seed of the network's random numbers when `network.seed` is not given.
pub const DEFAULT_SEED: u64 = 0;
/// The timeout when `network.timeout` is not given, in periods: a neighbour
/// unheard for 5 periods is stale.
pub const DEFAULT_TIMEOUT_PERIODS: f64 = 5.0;
/// The standard deviation of the sensing noise when `network.noise.position`
/// (m) or `network.noise.heading` (rad) is not given.
pub const DEFAULT_NOISE: f64 = 0.0;
/// `network.recovery.catch_up` when not given, m/s.
pub const DEFAULT_CATCH_UP: f64 = 1.0;

/// A robot number, `0` (the leader) or `1…n` (the followers); `None` (with a
/// problem) if out of range.
pub(super) fn robot(c: &mut Checker, key: &str, value: &Spanned<i64>, n: usize) -> Option<Robot> {
    let k = *value.get_ref();
    match usize::try_from(k) {
        Ok(number) if number <= n => Some(Robot::numbered(number)),
        _ => {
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

/// Why a link from `from` to `to` cannot carry messages, if it cannot: a robot
/// does not send to itself, followers never send to the leader, and, when the
/// graph is known, only robots linked in `[topology]` talk.
fn unused_link(from: Robot, to: Robot, graph: Option<&CommunicationGraph>) -> Option<String> {
    let (f, t) = (from.team_number(), to.team_number());
    if from == to {
        return Some(format!("a link from robot {f} to itself"));
    }
    if to == Robot::Leader {
        return Some(format!(
            "followers never send to the leader (a link from {from} to robot 0)"
        ));
    }
    match (from, to, graph?) {
        (Robot::Follower(i), Robot::Follower(j), graph) => {
            (!graph.neighbours(i).iter().any(|&(k, _)| k == j)).then(|| {
                format!(
                    "followers {f} and {t} do not communicate (no edge {f}–{t} in topology.edges)"
                )
            })
        }
        (_, Robot::Follower(j), graph) => (graph.leader_weight(j) <= 0.0)
            .then(|| format!("{to} does not hear the leader (it is not in topology.leader)")),
        _ => None,
    }
}

/// `network.failures`: `(robot number, at)` of each, if every entry is valid.
/// A robot fails once.
fn failures(c: &mut Checker, raw: &[RawFailure], n: usize) -> Option<Vec<(usize, f64)>> {
    let mut valid = true;
    let mut failures = Vec::new();
    // (robot, position in the list) of each valid robot number.
    let mut failing: Vec<(Robot, usize)> = Vec::new();
    for (p, f) in raw.iter().enumerate() {
        let key = item("network.failures", p);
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
                format!(
                    "robot {} already fails in {}",
                    r.team_number(),
                    item("network.failures", q)
                ),
            );
            valid = false;
            continue;
        }
        failing.push((r, p));
        match at {
            Some(at) => failures.push((r.team_number(), at)),
            None => valid = false,
        }
    }
    valid.then_some(failures)
}

/// The section's link values, the defaults of every `[[network.link]]`
/// (`None` where invalid).
#[derive(Clone, Copy)]
struct LinkDefaults {
    latency: Option<f64>,
    jitter: Option<f64>,
    loss: Option<f64>,
}

/// `[[network.link]]`: `(from, to, spec)` of each, robots by number, if every
/// entry is valid. A link is given once, between robots that talk.
fn overrides(
    c: &mut Checker,
    raw: &[RawLink],
    n: usize,
    defaults: LinkDefaults,
    graph: Option<&CommunicationGraph>,
) -> Option<Vec<(usize, usize, LinkSpec)>> {
    let mut valid = true;
    let mut overrides = Vec::new();
    // (from, to, position in the list) of each link between robots that talk.
    let mut linked: Vec<(Robot, Robot, usize)> = Vec::new();
    for (p, l) in raw.iter().enumerate() {
        let key = item("network.link", p);
        let from = robot(c, &format!("{key}.from"), &l.from, n);
        let to = robot(c, &format!("{key}.to"), &l.to, n);
        let spec = (
            override_or(
                c,
                &format!("{key}.latency"),
                l.latency.as_ref(),
                Rule::NonNegative,
                defaults.latency,
            ),
            override_or(
                c,
                &format!("{key}.jitter"),
                l.jitter.as_ref(),
                Rule::NonNegative,
                defaults.jitter,
            ),
            override_or(
                c,
                &format!("{key}.loss"),
                l.loss.as_ref(),
                Rule::Probability,
                defaults.loss,
            ),
        );
        let (Some(from), Some(to)) = (from, to) else {
            valid = false;
            continue;
        };
        if let Some(reason) = unused_link(from, to, graph) {
            c.push(format!("{key}.to"), Some(l.to.span()), reason);
            valid = false;
            continue;
        }
        if let Some(&(_, _, q)) = linked.iter().find(|&&(f, t, _)| f == from && t == to) {
            c.push(
                key,
                Some(l.from.span()),
                format!(
                    "the link {}→{} is already given in {}",
                    from.team_number(),
                    to.team_number(),
                    item("network.link", q)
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
            from.team_number(),
            to.team_number(),
            LinkSpec {
                latency,
                jitter,
                loss,
            },
        ));
    }
    valid.then_some(overrides)
}

/// The `[network]` section. Links are checked against the graph only when
/// `[topology]` is valid (`graph` given) or there are no followers.
pub(super) fn network(
    c: &mut Checker,
    t: &Spanned<RawNetwork>,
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
        DEFAULT_LATENCY,
    );
    let jitter = c.real_or(
        "network.jitter",
        raw.jitter.as_ref(),
        Rule::NonNegative,
        DEFAULT_JITTER,
    );
    let loss = c.real_or(
        "network.loss",
        raw.loss.as_ref(),
        Rule::Probability,
        DEFAULT_LOSS,
    );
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
        None => Some(DEFAULT_SEED),
    };
    let timeout = match &raw.timeout {
        Some(v) => c.real("network.timeout", v, Rule::Positive),
        None => period.map(|p| DEFAULT_TIMEOUT_PERIODS * p),
    };
    let noise = raw.noise.as_ref();
    let position_noise = c.real_or(
        "network.noise.position",
        noise.and_then(|x| x.position.as_ref()),
        Rule::NonNegative,
        DEFAULT_NOISE,
    );
    let heading_noise = c.real_or(
        "network.noise.heading",
        noise.and_then(|x| x.heading.as_ref()),
        Rule::NonNegative,
        DEFAULT_NOISE,
    );

    let failures = failures(c, &raw.failures, n);
    let faults = faults(c, &raw.outages, &raw.partitions, n);
    let silence = c.real_or(
        "network.silence",
        raw.silence.as_ref(),
        Rule::Positive,
        DEFAULT_SILENCE,
    );
    let catch_up = match &raw.recovery {
        Some(r) => c
            .real_or(
                "network.recovery.catch_up",
                r.catch_up.as_ref(),
                Rule::Positive,
                DEFAULT_CATCH_UP,
            )
            .map(Some),
        None => Some(None),
    };
    let defaults = LinkDefaults {
        latency,
        jitter,
        loss,
    };
    let overrides = overrides(c, &raw.link, n, defaults, graph);
    if catch_up == Some(None) && faults.as_ref().is_some_and(|f| !f.is_empty()) {
        c.warnings.push(
            "network.outages or network.partitions without network.recovery: a robot a cut leaves far behind may never catch up (docs/method.md §15); add `recovery = {}`".to_owned(),
        );
    }
    if let (Some(p), Some(t), Some(l), Some(j)) = (period, timeout, latency, jitter) {
        // A message is read at the first tick after it arrives.
        let oldest = ((l + j) / p).ceil() * p;
        if oldest > t {
            c.warnings.push(format!(
                "network.latency + network.jitter = {} s: a message can be {oldest} s old when its receiver reads it, more than network.timeout = {t} s, and is refused as stale (docs/method.md §16.1)",
                l + j
            ));
        }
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
        overrides: overrides?,
        position_noise: position_noise?,
        heading_noise: heading_noise?,
        failures: failures?,
        faults: faults?,
        silence: silence?,
        catch_up: catch_up?,
    })
}
