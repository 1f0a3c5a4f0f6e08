//! `formation check`: the validation report, and for a scenario with a
//! `[network]` section the sampled-data agents' stability margins
//! (docs/method.md §9).

use formation::agent::stability::estimators::{
    POSE_DENSE_UP_TO, consensus_radius, euler_factor, exact_factor, pose_radii, speed_rates,
};
use formation::agent::stability::heading_loop::{HeadingLoop, MidPeriod, largest_speed};
use formation::control::tracking::Controller;
use formation::estimation::graph::DENSE_ANALYSIS_UP_TO;
use formation::model::robot::Robot;
use formation::scenario::{Mode, Scenario};
use std::fmt::Write as _;

/// The validation report: the time grid and the facts of the graph; with a
/// `[network]` section, the margins of the agents at its period.
pub fn check(s: &Scenario) -> String {
    let mut o = facts(s);
    if let Some(network) = &s.network {
        margins(s, network.period, &mut o);
    }
    o
}

/// The time grid and the facts of the graph.
fn facts(s: &Scenario) -> String {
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
    o.push_str(&s.safety_report());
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

/// The sampled-data agents' stability margins at `period` (docs/method.md
/// §9): the estimators', then each robot's heading loop, then a `warning:`
/// line for each that is not stable.
fn margins(s: &Scenario, period: f64, o: &mut String) {
    let mut warnings = Vec::new();
    let _ = writeln!(o, "  sampled-data agents every {period} s");
    if let (Some(g), false) = (&s.graph, s.followers.is_empty()) {
        let n = s.followers.len();
        let xi = s.xi();
        let alpha = s.estimator.speed.alpha;
        let _ = writeln!(
            o,
            "  estimators, per period (exact step; explicit Euler would give |1 - P alpha d_i|):"
        );
        let rates = speed_rates(g, alpha);
        let pose: Vec<[f64; 3]> = xi
            .iter()
            .map(|x| x.map(|x| exact_factor(x, period)))
            .collect();
        let speed: Vec<f64> = rates.iter().map(|&r| exact_factor(r, period)).collect();
        let euler: Vec<f64> = rates.iter().map(|&r| euler_factor(r, period)).collect();
        if n <= LISTED {
            for i in 0..n {
                let _ = writeln!(
                    o,
                    "    follower {}: pose e^(-xi P) = {}, speed e^(-alpha d P) = {:.6} (Euler {:.6})",
                    number(i),
                    components(pose[i]),
                    speed[i],
                    euler[i]
                );
            }
        } else {
            let all = pose.iter().flatten().copied();
            let _ = writeln!(
                o,
                "    followers 1-{n}: pose e^(-xi P) {}, speed e^(-alpha d P) {} (Euler {})",
                range(all),
                range(speed.iter().copied()),
                range(euler.iter().copied())
            );
        }
        for i in 0..n {
            if pose[i]
                .iter()
                .chain([&speed[i]])
                .any(|&f| f.is_nan() || f >= 1.0)
            {
                warnings.push(format!(
                    "follower {}: its estimator does not contract at P = {period} s",
                    number(i)
                ));
            }
        }
        match consensus_radius(g, &rates, period) {
            Some(r) => {
                let _ = writeln!(
                    o,
                    "    speed estimators, team iteration (I - G) + G D^-1 A: spectral radius {r:.6}"
                );
                if r.is_nan() || r >= 1.0 {
                    warnings.push(format!(
                        "the speed estimators' team iteration is unstable at P = {period} s (spectral radius {r:.6})"
                    ));
                }
            }
            None => {
                let _ = writeln!(
                    o,
                    "    speed estimators, team iteration: not computed above {DENSE_ANALYSIS_UP_TO} followers"
                );
            }
        }
        if let [Some(x), Some(y), Some(t)] = pose_radii(g, &xi, period) {
            let _ = writeln!(
                o,
                "    pose estimators with the published rates (messages a period old), team iteration: spectral radius {}",
                components([x, y, t])
            );
            let worst = x.max(y).max(t);
            if worst.is_nan() || worst >= 1.0 {
                warnings.push(format!(
                    "the pose estimators' team iteration is unstable at P = {period} s (spectral radius {worst:.6}): a shorter period or a smaller xi"
                ));
            }
        } else {
            let _ = writeln!(
                o,
                "    pose estimators, team iteration: not computed above {DENSE_ANALYSIS_UP_TO} followers ({POSE_DENSE_UP_TO} with per-follower xi)"
            );
        }
    }
    heading_loops(s, period, o, &mut warnings);
    for w in warnings {
        let _ = writeln!(o, "warning: {w}");
    }
}

/// A heading loop's spectral radius at the period and the longest period it
/// is stable at (`None` inside: at every period); `None` for the open loop.
type Margin = Option<(f64, Option<f64>)>;

/// Each robot's linearised sampled heading loop at `period`.
fn heading_loops(s: &Scenario, period: f64, o: &mut String, warnings: &mut Vec<String>) {
    let speed = largest_speed(&s.reference, s.duration, s.sample);
    let sh = &s.shunting;
    let bounds = if sh.b() == sh.d() {
        String::new()
    } else {
        format!(
            "; shunting filters linearised with max(B, D) = {}",
            sh.b().max(sh.d())
        )
    };
    let _ = writeln!(
        o,
        "  heading loops at v* = {speed:.6} m/s (the largest |v_r| over the run, sampled every {} s), linearised about zero error, held over the period, computed for its middle{bounds}:",
        s.sample
    );
    let robots = std::iter::once((Robot::Leader, s.leader.controller, MidPeriod::Euler)).chain(
        s.followers
            .iter()
            .enumerate()
            .map(|(i, f)| (Robot::Follower(i), f.controller, MidPeriod::AlongArc)),
    );
    // Robots with the same controller share a loop: computed once.
    let mut last: Option<(Controller, MidPeriod, Margin)> = None;
    let mut rows: Vec<(Robot, Margin)> = Vec::new();
    for (robot, controller, prediction) in robots {
        let margin = match last {
            Some((c, p, m)) if c == controller && p == prediction => m,
            _ => HeadingLoop::new(&controller, sh, speed, prediction)
                .map(|l| (l.radius(period), l.longest_stable_period())),
        };
        last = Some((controller, prediction, margin));
        rows.push((robot, margin));
    }
    let describe = |m: &Margin| match m {
        None => "open loop, no feedback".to_owned(),
        Some((r, Some(p))) => format!("spectral radius {r:.6}, stable for P < {p:.4} s"),
        Some((r, None)) => format!("spectral radius {r:.6}, stable at every period"),
    };
    let (leader, followers) = rows.split_first().expect("the leader");
    let _ = writeln!(o, "    leader: {}", describe(&leader.1));
    if followers.len() <= LISTED {
        for (robot, m) in followers {
            let _ = writeln!(o, "    {}: {}", label(*robot), describe(m));
        }
    } else {
        let radii = followers.iter().filter_map(|(_, m)| m.map(|m| m.0));
        let shortest = followers
            .iter()
            .filter_map(|(_, m)| m.and_then(|m| m.1))
            .fold(f64::INFINITY, f64::min);
        let _ = writeln!(
            o,
            "    followers 1-{}: spectral radius {}{}",
            followers.len(),
            range(radii),
            if shortest.is_finite() {
                format!(", all stable for P < {shortest:.4} s")
            } else {
                String::new()
            }
        );
    }
    let unstable: Vec<(Robot, f64, Option<f64>)> = rows
        .iter()
        .filter_map(|&(robot, m)| m.map(|(r, p)| (robot, r, p)))
        .filter(|&(_, r, _)| r.is_nan() || r >= 1.0)
        .collect();
    for &(robot, r, p) in unstable.iter().take(LISTED) {
        let limit = p.map_or(String::new(), |p| format!("; stable for P < {p:.4} s"));
        warnings.push(format!(
            "{}: the period {period} s is too long for its heading loop (spectral radius {r:.6} >= 1{limit})",
            label(robot)
        ));
    }
    if unstable.len() > LISTED {
        warnings.push(format!(
            "… and {} more robots whose heading loop is unstable at P = {period} s",
            unstable.len() - LISTED
        ));
    }
}

/// `leader` or `follower N`.
fn label(robot: Robot) -> String {
    match robot {
        Robot::Follower(i) => format!("follower {}", number(i)),
        _ => "leader".to_owned(),
    }
}

/// Three factors, or one if they are equal.
fn components(f: [f64; 3]) -> String {
    if f[0] == f[1] && f[1] == f[2] {
        format!("{:.6}", f[0])
    } else {
        format!("(x {:.6}, y {:.6}, heading {:.6})", f[0], f[1], f[2])
    }
}

/// `min … max` of `values`.
fn range(values: impl Iterator<Item = f64>) -> String {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    format!("{lo:.6} … {hi:.6}")
}
