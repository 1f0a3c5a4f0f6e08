//! What `formation check` says of the robots' bodies (docs/scenario-format.md
//! §3, `[robot]`): a line per distinct body, naming the robots that have it,
//! and the warnings of validation.

use super::Scenario;
use crate::model::body::{Body, Saturation};
use std::fmt::Write as _;

/// The most runs of robot numbers (such as `1–3` or `5`) listed for one body;
/// the rest are counted.
const LISTED: usize = 12;
/// Significant digits of the numbers [`number`] writes.
const DIGITS: i32 = 4;

impl Scenario {
    /// Every robot's body: the leader's, then the followers' in their order.
    pub fn bodies(&self) -> impl Iterator<Item = &Body> {
        std::iter::once(&self.leader.body).chain(self.followers.iter().map(|f| &f.body))
    }

    /// The lines `formation check` prints of the bodies, each ending in a
    /// newline: nothing when every robot is the ideal unicycle (so that the
    /// report of such a scenario is as it always was); else `  bodies: …` when
    /// every robot has the same body, or `  body of …: …` for each distinct
    /// body, naming its robots; then `  warning: …` for each of
    /// [`warnings`](Scenario::warnings).
    ///
    /// ```
    /// use formation::scenario::presets;
    /// let s = presets::find("paper-formation").unwrap().scenario().unwrap();
    /// assert_eq!(s.body_report(), "");
    /// ```
    pub fn body_report(&self) -> String {
        let mut o = String::new();
        if self.bodies().all(Body::is_ideal) {
            return o;
        }
        // Robot k: 0 the leader, k ≥ 1 follower k; each body's robots as runs
        // of consecutive numbers.
        let mut groups: Vec<(Body, Vec<(usize, usize)>)> = Vec::new();
        let mut last = 0;
        for (k, body) in self.bodies().enumerate() {
            let g = if groups.get(last).is_some_and(|(b, _)| b == body) {
                last
            } else if let Some(g) = groups.iter().position(|(b, _)| b == body) {
                g
            } else {
                groups.push((*body, Vec::new()));
                groups.len() - 1
            };
            last = g;
            let runs = &mut groups[g].1;
            match runs.last_mut() {
                Some((_, end)) if *end + 1 == k => *end = k,
                _ => runs.push((k, k)),
            }
        }
        if let [(body, _)] = groups.as_slice() {
            let _ = writeln!(o, "  bodies: {}", describe(body));
        } else {
            for (body, runs) in &groups {
                let _ = writeln!(o, "  body of {}: {}", robots(runs), describe(body));
            }
        }
        for w in &self.warnings {
            let _ = writeln!(o, "  warning: {w}");
        }
        o
    }
}

/// The robots of `runs` (robot 0 the leader, `k ≥ 1` follower `k`): `the
/// leader`, `follower 2`, `the leader and followers 1–3, 5`.
fn robots(runs: &[(usize, usize)]) -> String {
    let mut leader = false;
    let mut items = Vec::new();
    let mut followers = 0;
    for &(start, end) in runs {
        let start = if start == 0 {
            leader = true;
            if end == 0 {
                continue;
            }
            1
        } else {
            start
        };
        followers += end - start + 1;
        items.push(if start == end {
            start.to_string()
        } else {
            format!("{start}–{end}")
        });
    }
    let mut list = items[..items.len().min(LISTED)].join(", ");
    if items.len() > LISTED {
        let _ = write!(list, ", … ({} followers in all)", followers);
    }
    let followers = match followers {
        0 => None,
        1 => Some(format!("follower {list}")),
        _ => Some(format!("followers {list}")),
    };
    match (leader, followers) {
        (true, None) => "the leader".to_owned(),
        (true, Some(f)) => format!("the leader and {f}"),
        (false, Some(f)) => f,
        (false, None) => "no robot".to_owned(),
    }
}

/// A body in one line, with the static caps that act ([`Body::speed_cap`],
/// [`Body::turn_cap`]): `ideal unicycle`; `unicycle, |v| ≤ 1 m/s, clip`;
/// `differential drive r = 0.033 m, W = 0.16 m, wheels ≤ 6.67 rad/s,
/// |v| ≤ 0.22 m/s, |ω| ≤ 2.751 rad/s, |v̇| ≤ 2.5 m/s², |ω̇| ≤ 8 rad/s², scale;
/// torque dynamics m = 1 kg, I = 0.0035 kg·m², d = 0 m, τ ≤ 1.4 N·m,
/// K = 10 1/s`. Numbers have at most four significant digits ([`number`]).
pub fn describe(body: &Body) -> String {
    if body.is_ideal() {
        return "ideal unicycle".to_owned();
    }
    let n = number;
    let mut parts = vec![match body.wheels {
        Some(w) => format!(
            "differential drive r = {} m, W = {} m, wheels ≤ {} rad/s",
            n(w.radius),
            n(w.separation),
            n(w.max_speed)
        ),
        None => "unicycle".to_owned(),
    }];
    let caps = [
        ("|v|", body.speed_cap(), "m/s"),
        ("|ω|", body.turn_cap(), "rad/s"),
        ("|v̇|", body.max_accel, "m/s²"),
        ("|ω̇|", body.max_turn_accel, "rad/s²"),
    ];
    for (name, cap, unit) in caps {
        if let Some(cap) = cap {
            parts.push(format!("{name} ≤ {} {unit}", n(cap)));
        }
    }
    if body.speed_cap().is_some() || body.turn_cap().is_some() {
        parts.push(
            match body.saturation {
                Saturation::Scale => "scale",
                Saturation::Clip => "clip",
            }
            .to_owned(),
        );
    }
    let mut line = parts.join(", ");
    if let Some(d) = body.drive {
        let _ = write!(
            line,
            "; torque dynamics m = {} kg, I = {} kg·m², d = {} m, τ ≤ {} N·m, K = {} 1/s",
            n(d.mass),
            n(d.inertia),
            n(d.com_offset),
            n(d.max_torque),
            n(d.gain)
        );
    }
    line
}

/// `x` with at most four significant digits, without trailing zeros:
/// `2.751375` → `2.751`, `0.22011` → `0.2201`, `10.0` → `10`, `0.0035` →
/// `0.0035`, `12345.6` → `12346`.
pub fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{}", x + 0.0);
    }
    let magnitude = x.abs().log10().floor() as i32;
    let decimals = (DIGITS - 1 - magnitude).max(0) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_four_significant_digits() {
        for (x, text) in [
            (2.751375, "2.751"),
            (0.22011, "0.2201"),
            (10.0, "10"),
            (0.0035, "0.0035"),
            (6.67, "6.67"),
            (12345.6, "12346"),
            (-0.02, "-0.02"),
            (0.0, "0"),
            (-0.0, "0"),
            (1e-7, "0.0000001"),
        ] {
            assert_eq!(number(x), text, "{x}");
        }
    }

    #[test]
    fn robots_are_listed_in_runs() {
        assert_eq!(robots(&[(0, 0)]), "the leader");
        assert_eq!(robots(&[(0, 3), (5, 5)]), "the leader and followers 1–3, 5");
        assert_eq!(robots(&[(2, 2)]), "follower 2");
        let many: Vec<(usize, usize)> = (1..=20).map(|k| (2 * k, 2 * k)).collect();
        assert_eq!(
            robots(&many),
            "followers 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, … (20 followers in all)"
        );
    }
}
