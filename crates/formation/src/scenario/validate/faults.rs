//! `network.outages` and `network.partitions`: the simulated network's
//! temporary faults (docs/scenario-format.md §3; docs/method.md §15.1).

use super::checker::{Checker, Rule, item};
use super::network::robot;
use crate::scenario::raw::{RawOutage, RawPartition, SIndices, SReal};
use crate::transport::faults::{Faults, Outage, Partition};

/// A fault's `[from, to)`: both finite and not negative, `to` after `from`.
fn interval(c: &mut Checker, key: &str, from: &SReal, to: &SReal) -> Option<(f64, f64)> {
    let start = c.real(&format!("{key}.from"), from, Rule::NonNegative);
    let end = c.real(&format!("{key}.to"), to, Rule::NonNegative);
    let (start, end) = (start?, end?);
    if end <= start {
        c.push(
            format!("{key}.to"),
            Some(to.span()),
            format!("a fault ends after it starts: to = {end} is not after from = {start}"),
        );
        return None;
    }
    Some((start, end))
}

/// The robot numbers of `list` (`key`), none listed before in `seen` (the
/// robots of the fault so far, with the key of the list that has each).
fn robots(
    c: &mut Checker,
    key: &str,
    list: &SIndices,
    n: usize,
    seen: &mut Vec<(usize, String)>,
) -> Option<Vec<usize>> {
    if list.get_ref().is_empty() {
        c.push(key, Some(list.span()), "lists no robot");
        return None;
    }
    let mut valid = true;
    let mut robots = Vec::new();
    for (p, value) in list.get_ref().iter().enumerate() {
        let at = item(key, p);
        let Some(r) = robot(c, &at, value, n).map(|r| r.team_number()) else {
            valid = false;
            continue;
        };
        if let Some((_, other)) = seen.iter().find(|(s, _)| *s == r) {
            let reason = if other == key {
                format!("robot {r} is listed twice")
            } else {
                format!("robot {r} is already in {other}")
            };
            c.push(at, Some(value.span()), reason);
            valid = false;
            continue;
        }
        seen.push((r, key.to_owned()));
        robots.push(r);
    }
    valid.then_some(robots)
}

/// Both lists, if every entry is valid, for a team of `n` followers.
pub(super) fn faults(
    c: &mut Checker,
    outages: &[RawOutage],
    partitions: &[RawPartition],
    n: usize,
) -> Option<Faults> {
    let mut valid = true;
    let mut faults = Faults::default();
    for (p, o) in outages.iter().enumerate() {
        let key = item("network.outages", p);
        let robots = robots(c, &format!("{key}.robots"), &o.robots, n, &mut Vec::new());
        let interval = interval(c, &key, &o.from, &o.to);
        match (robots, interval) {
            (Some(robots), Some((from, to))) => faults.outages.push(Outage { robots, from, to }),
            _ => valid = false,
        }
    }
    for (p, raw) in partitions.iter().enumerate() {
        let key = item("network.partitions", p);
        let listed = raw.groups.get_ref();
        let mut groups = Some(Vec::new());
        if listed.len() < 2 {
            c.push(
                format!("{key}.groups"),
                Some(raw.groups.span()),
                format!(
                    "a partition splits the team into at least two groups, found {}",
                    listed.len()
                ),
            );
            groups = None;
        }
        let mut seen = Vec::new();
        for (g, list) in listed.iter().enumerate() {
            let group = robots(c, &item(&format!("{key}.groups"), g), list, n, &mut seen);
            match (group, &mut groups) {
                (Some(group), Some(groups)) => groups.push(group),
                _ => groups = None,
            }
        }
        let interval = interval(c, &key, &raw.from, &raw.to);
        match (groups, interval) {
            (Some(groups), Some((from, to))) => {
                faults.partitions.push(Partition { groups, from, to });
            }
            _ => valid = false,
        }
    }
    valid.then_some(faults)
}
