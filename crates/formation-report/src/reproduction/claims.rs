//! The paper's claims, one function each: the paper's words, what the runs
//! measured, and a verdict computed from those numbers — never written by
//! hand. Each returns its section of the document and the charts it cites.

use super::experiments::{
    FAILURE_AT, LOSSES, MIXED_XI, Outcome, Outcomes, PATHS, PERIODS, ReproductionError, SHUNTING,
    path_name, path_scenario, shunting_name,
};
use super::trace::Trace;
use crate::document::{Block, Inline};
use crate::figures::{Chart, ChartPanel, Series};
use crate::numbers::format_value;
use formation::agent::stability::estimators::pose_radii;
use formation::control::tracking::Controller;
use formation::metrics::summary::FollowerSummary;
use formation::scenario::Scenario;

/// What the numbers say of a claim.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    /// The runs support it.
    Holds,
    /// The runs contradict it.
    DoesNotHold,
    /// It holds only under the condition given.
    HoldsOnly(String),
}

impl Verdict {
    /// In words, for the summary table: `holds`, `does not hold`, `holds only …`.
    pub fn words(&self) -> String {
        match self {
            Verdict::Holds => "holds".to_owned(),
            Verdict::DoesNotHold => "does not hold".to_owned(),
            Verdict::HoldsOnly(when) => format!("holds only {when}"),
        }
    }
}

/// One claim, measured.
#[derive(Debug, Clone)]
pub struct Claim {
    /// Its anchor.
    pub id: &'static str,
    /// A short title.
    pub title: &'static str,
    /// Where the paper says it.
    pub section: &'static str,
    /// The verdict.
    pub verdict: Verdict,
    /// Its section of the report, after the heading.
    pub blocks: Vec<Block>,
    /// The charts it cites.
    pub charts: Vec<Chart>,
}

/// What the paper says: the claim's anchor, title and section, and the words
/// quoted.
struct Said {
    id: &'static str,
    title: &'static str,
    section: &'static str,
    words: &'static str,
    quoted_from: &'static str,
}

/// The claim `said`, with what was `measured`, its chart and caption, and the
/// verdict with why.
fn claim(
    said: Said,
    measured: Vec<Block>,
    chart: Option<(Chart, &str)>,
    verdict: Verdict,
    why: String,
) -> Claim {
    let mut blocks = vec![quote(said.words, said.quoted_from)];
    blocks.extend(measured);
    let mut charts = Vec::new();
    if let Some((chart, caption)) = chart {
        blocks.push(Block::Figure {
            name: chart.name.to_owned(),
            caption: caption.to_owned(),
        });
        charts.push(chart);
    }
    blocks.push(verdict_block(&verdict, why));
    Claim {
        id: said.id,
        title: said.title,
        section: said.section,
        verdict,
        blocks,
        charts,
    }
}

/// A number as the report prints it (4 significant digits).
fn num(x: f64) -> String {
    format_value(x)
}

/// `s` as inline text, its `` `…` `` spans as code.
fn rich(s: &str) -> Vec<Inline> {
    s.split('`')
        .enumerate()
        .filter(|(_, part)| !part.is_empty())
        .map(|(k, part)| {
            if k % 2 == 1 {
                Inline::Code(part.to_owned())
            } else {
                Inline::Text(part.to_owned())
            }
        })
        .collect()
}

/// A paragraph of `parts`, each split by [`rich`].
fn para(parts: Vec<String>) -> Block {
    Block::Paragraph(parts.iter().flat_map(|p| rich(p)).collect())
}

fn text(s: impl Into<String>) -> String {
    s.into()
}

fn quote(words: &str, section: &str) -> Block {
    Block::Quote(vec![
        Inline::Emph(format!("“{words}”")),
        Inline::Text(format!(" — the paper, {section}")),
    ])
}

fn verdict_block(v: &Verdict, why: String) -> Block {
    let mut parts = vec![Inline::Strong(format!("Verdict: {}.", v.words()))];
    parts.extend(rich(&format!(" {why}")));
    Block::Paragraph(parts)
}

fn table(header: &[&str], rows: Vec<Vec<String>>) -> Block {
    Block::Table {
        header: header.iter().map(|h| (*h).to_owned()).collect(),
        right: (0..header.len()).map(|k| k > 0).collect(),
        rows,
    }
}

fn runs(names: &[&str]) -> String {
    text(format!(
        " (runs: {})",
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    ))
}

fn followers(o: &Outcome) -> Result<&[FollowerSummary], ReproductionError> {
    o.summary
        .per_follower
        .as_deref()
        .ok_or_else(|| ReproductionError {
            experiment: o.experiment.name.clone(),
            reason: "no per-follower summary".to_owned(),
        })
}

/// The largest of `f` over the followers.
fn worst(o: &Outcome, f: fn(&FollowerSummary) -> f64) -> Result<f64, ReproductionError> {
    Ok(followers(o)?.iter().map(f).fold(0.0, f64::max))
}

fn missing(o: &Outcome, what: &str) -> ReproductionError {
    ReproductionError {
        experiment: o.experiment.name.clone(),
        reason: format!("no {what}"),
    }
}

/// `series` of `trace` over `[0, until]` as chart points, `None` values
/// skipped.
fn points(trace: &Trace, series: &[f64], until: f64) -> Vec<(f64, f64)> {
    trace
        .t
        .iter()
        .zip(series)
        .filter(|(t, _)| **t <= until + 1e-9)
        .map(|(&t, &x)| (t, x))
        .collect()
}

fn series(label: &str, points: Vec<(f64, f64)>) -> Series {
    Series {
        label: label.to_owned(),
        points,
        dashed: false,
        markers: false,
    }
}

fn time_panel(y_desc: &str, log_y: bool, series: Vec<Series>) -> ChartPanel {
    ChartPanel {
        caption: None,
        x_desc: "t (s)".to_owned(),
        y_desc: y_desc.to_owned(),
        log_y,
        series,
        cells: Vec::new(),
    }
}

/// Sect. 5, part 1: the leader alone tracks the reference robot.
pub fn leader_tracking(all: &Outcomes) -> Result<Claim, ReproductionError> {
    let o = all.get("leader-tracking")?;
    let l = &o.summary.leader;
    let tr = &o.trace;
    let mut rows = Vec::new();
    for t in [10.0, 100.0, 200.0, o.summary.duration] {
        let e = tr
            .at(&tr.leader_error, t)
            .ok_or_else(|| missing(o, "rows"))?;
        rows.push(vec![num(t), num(e)]);
    }
    let verdict = if l.final_position_error < 1e-6 && l.final_heading_error < 1e-6 {
        Verdict::Holds
    } else {
        Verdict::DoesNotHold
    };
    let why = format!(
        "The leader's distance to the reference robot, at most {} m, falls to {} m and its \
         heading error to {} rad after {} s, still shrinking: slowly, at the paper's small \
         `k1 = {}`.",
        num(l.max_position_error),
        num(l.final_position_error),
        num(l.final_heading_error),
        num(o.summary.duration),
        match o.scenario.leader.controller {
            Controller::Backstepping(g) | Controller::Bioinspired(g) => num(g.k1),
            Controller::OpenLoop => "–".to_owned(),
        },
    );
    let chart = Chart {
        name: "reproduction_leader".to_owned(),
        title: "paper-leader-tracking: the leader's distance to the reference robot".to_owned(),
        panels: vec![time_panel(
            "‖p₀ − p_r‖ (m)",
            true,
            vec![series(
                "leader",
                points(tr, &tr.leader_error, o.summary.duration),
            )],
        )],
    };
    Ok(claim(
        Said {
            id: "leader-tracking",
            title: "The leader converges to the reference trajectory",
            section: "Sect. 5, Figs. 5–7",
            words: "the position of leader robot coincides with the virtual reference robot gradually",
            quoted_from: "Sect. 5, Fig. 5",
        },
        vec![
            para(vec![
                text("The leader's distance to the reference robot (m) in paper-leader-tracking"),
                runs(&["leader-tracking"]),
                text("."),
            ]),
            table(&["t (s)", "‖p₀ − p_r‖ (m)"], rows),
        ],
        Some((chart, "The leader's tracking error over 350 s, log scale.")),
        verdict,
        why,
    ))
}

/// Velocity jumps: the bioinspired followers against plain backstepping ones,
/// the same estimator, in `paper-formation` (and the comparison's scenario).
pub fn smooth_commands(all: &Outcomes) -> Result<Claim, ReproductionError> {
    let bio = all.get("formation")?;
    let back = all.get("formation-backstepping")?;
    let mut rows = Vec::new();
    for (b, k) in followers(bio)?.iter().zip(followers(back)?) {
        rows.push(vec![
            format!("follower {}", b.id),
            num(b.peak_linear_accel),
            num(k.peak_linear_accel),
            num(b.peak_angular_accel),
            num(k.peak_angular_accel),
        ]);
    }
    let linear = worst(bio, |f| f.peak_linear_accel)? / worst(back, |f| f.peak_linear_accel)?;
    let angular = worst(bio, |f| f.peak_angular_accel)? / worst(back, |f| f.peak_angular_accel)?;
    // A reduction counts when the worst peak falls by a fifth or more.
    let verdict = match (linear < 0.8, angular < 0.8) {
        (true, true) => Verdict::Holds,
        (true, false) => Verdict::HoldsOnly("for the speed, not for the turn rate".to_owned()),
        (false, true) => Verdict::HoldsOnly("for the turn rate, not for the speed".to_owned()),
        (false, false) => Verdict::DoesNotHold,
    };
    let why = format!(
        "The worst follower's peak linear acceleration is {}× that of plain backstepping, its peak \
         angular acceleration {}×. The shunting filters smooth the `x̃` and `θ̃` feedback, but the \
         turn rate's `k3·v*·ỹ·sinc θ̃` term is not filtered, and it jumps while the estimates are \
         still wrong in the first instants.",
        num(linear),
        num(angular)
    );
    let (t_bio, t_back) = (&bio.trace, &back.trace);
    let follower = 1; // follower 2, whose jumps are the largest
    let chart = Chart {
        name: "reproduction_commands".to_owned(),
        title: "Follower 2's commands in paper-formation: bioinspired vs backstepping".to_owned(),
        panels: vec![
            time_panel(
                "v₂ (m/s)",
                false,
                vec![
                    series("bioinspired", points(t_bio, &t_bio.v[follower], 3.0)),
                    series("backstepping", points(t_back, &t_back.v[follower], 3.0)),
                ],
            ),
            time_panel(
                "ω₂ (rad/s)",
                false,
                vec![
                    series("bioinspired", points(t_bio, &t_bio.omega[follower], 3.0)),
                    series("backstepping", points(t_back, &t_back.omega[follower], 3.0)),
                ],
            ),
        ],
    };
    Ok(claim(
        Said {
            id: "smooth-commands",
            title: "The bioinspired controller resolves velocity jumps",
            section: "Sect. 6",
            words: "a distributed control strategy was proposed using a bioinspired \
                 neurodynamics-based approach to resolve the impractical velocity jump problem",
            quoted_from: "Sect. 6",
        },
        vec![
            para(vec![
                text(
                    "Peak accelerations `max |v_k − v_(k−1)|/dt` (m/s²) and the same for `ω` \
                     (rad/s²) at dt = 1 ms, in paper-formation with the distributed estimator, \
                     bioinspired followers against the same followers on plain backstepping",
                ),
                runs(&["formation", "formation-backstepping"]),
                text("."),
            ]),
            table(
                &[
                    "",
                    "linear, bioinspired",
                    "linear, backstepping",
                    "angular, bioinspired",
                    "angular, backstepping",
                ],
                rows,
            ),
        ],
        Some((
            chart,
            "Follower 2's commanded speed and turn rate over the first 3 s.",
        )),
        verdict,
        why,
    ))
}

/// Zero initial velocities: the commands at `t = 0`.
pub fn start_without_jump(all: &Outcomes) -> Result<Claim, ReproductionError> {
    let bio = all.get("formation")?;
    let back = all.get("formation-backstepping")?;
    let v0 = |o| worst(o, |f| f.initial_v.abs());
    let w0 = |o| worst(o, |f| f.initial_omega.abs());
    let (bv, bw, kv, kw) = (v0(bio)?, w0(bio)?, v0(back)?, w0(back)?);
    let verdict = if bv.max(bw) < 1e-9 {
        Verdict::Holds
    } else {
        Verdict::DoesNotHold
    };
    let why = format!(
        "The robots start at rest, and the bioinspired followers' first commands are up to {} m/s \
         and {} rad/s (plain backstepping: {} m/s, {} rad/s). The shunting states start at zero, \
         but `v = v*·cos θ̃ − k1·s_x` and `ω = ω* − k2·s_θ − k3·v*·ỹ·sinc θ̃` keep their \
         unfiltered terms, which are not zero at t = 0. The filter removes the `k1·x̃` part of \
         the speed's jump, which is why the bioinspired first speed is smaller (the figure of the \
         claim above shows the first seconds).",
        num(bv),
        num(bw),
        num(kv),
        num(kw)
    );
    Ok(claim(
        Said {
            id: "zero-start",
            title: "Commands start from zero",
            section: "Sect. 2",
            words: "can generate continuous smooth control signals with zero initial velocities",
            quoted_from: "Sect. 2, of the bioinspired backstepping design it builds on",
        },
        vec![
            para(vec![
                text("The largest `|v_i(0)|` and `|ω_i(0)|` over the followers in paper-formation"),
                runs(&["formation", "formation-backstepping"]),
                text("."),
            ]),
            table(
                &["controller", "max |v(0)| (m/s)", "max |ω(0)| (rad/s)"],
                vec![
                    vec!["bioinspired".to_owned(), num(bv), num(bw)],
                    vec!["backstepping".to_owned(), num(kv), num(kw)],
                ],
            ),
        ],
        None,
        verdict,
        why,
    ))
}

/// Bounded commands, and what the shunting parameters `A, B, D` do.
pub fn bounded_commands(all: &Outcomes) -> Result<Claim, ReproductionError> {
    let mut rows = Vec::new();
    let mut chart_series = Vec::new();
    let mut peaks = Vec::new();
    let mut names = Vec::new();
    for (k, &abd) in SHUNTING.iter().enumerate() {
        let name = if k == 0 {
            "formation".to_owned()
        } else {
            shunting_name(abd)
        };
        let o = all.get(&name)?;
        let f = o
            .summary
            .formation
            .as_ref()
            .ok_or_else(|| missing(o, "formation"))?;
        let (v, w) = (worst(o, |f| f.max_abs_v)?, worst(o, |f| f.max_abs_omega)?);
        peaks.push((abd, v, w, f.convergence_time));
        rows.push(vec![
            format!("{}, {}, {}", abd.0, abd.1, abd.2),
            num(v),
            num(w),
            num(worst(o, |f| f.peak_linear_accel)?),
            f.convergence_time.map_or("never".to_owned(), num),
            num(f.final_position_rms),
        ]);
        let label = format!("A = {}, B = {}, D = {}", abd.0, abd.1, abd.2);
        chart_series.push(series(&label, points(&o.trace, &o.trace.e, 60.0)));
        names.push(name);
    }
    // What the bounds B, D do to the largest commands: from the smallest to
    // the largest bounds (a factor of 25).
    let small = peaks
        .iter()
        .find(|p| p.0.1 < 1.0)
        .ok_or_else(|| ReproductionError {
            experiment: "shunting".to_owned(),
            reason: "no run with small bounds".to_owned(),
        })?;
    let large = peaks
        .iter()
        .find(|p| p.0.1 > 1.0)
        .ok_or_else(|| ReproductionError {
            experiment: "shunting".to_owned(),
            reason: "no run with large bounds".to_owned(),
        })?;
    let turn_ratio = large.2 / small.2;
    let verdict = if turn_ratio > 2.0 {
        Verdict::Holds
    } else {
        Verdict::HoldsOnly("for the filter's states, not for the commands".to_owned())
    };
    let why = format!(
        "The filter's states stay within `[−D, B]` by construction (a property test checks it), \
         but the commands do not follow the bounds: with `B = D` {} times larger the largest turn \
         rate changes by a factor of {} ({} against {} rad/s), because the unfiltered terms set \
         it. What the bounds do set is the settling: with `B = D = {}` the followers stay within \
         0.1 m {}, with `B = D = {}` {}.",
        num(large.0.1 / small.0.1),
        num(turn_ratio),
        num(large.2),
        num(small.2),
        small.0.1,
        small
            .3
            .map_or("never".to_owned(), |t| format!("from {} s", num(t))),
        large.0.1,
        large
            .3
            .map_or("never".to_owned(), |t| format!("from {} s", num(t))),
    );
    let chart = Chart {
        name: "reproduction_shunting".to_owned(),
        title: "E(t) in paper-formation for four shunting filters".to_owned(),
        panels: vec![time_panel("E", true, chart_series)],
    };
    let cited: Vec<&str> = names.iter().map(String::as_str).collect();
    Ok(claim(
        Said {
            id: "bounded-commands",
            title: "Bounded commands, and what the shunting parameters cost",
            section: "Sect. 2",
            words: "the smooth bounded outputs are obtained by employing the bioinspired \
                 neurodynamics method",
            quoted_from: "Sect. 2",
        },
        vec![
            para(vec![
                text(
                    "paper-formation with the shunting filter's decay `A` and bounds `B`, `D` \
                     varied: the largest commands over the followers, the worst peak linear \
                     acceleration (m/s²), the time from which every follower stays within \
                     0.1 m of its point, and the final position RMS",
                ),
                runs(&cited),
                text("."),
            ]),
            table(
                &[
                    "A, B, D",
                    "max |v| (m/s)",
                    "max |ω| (rad/s)",
                    "peak accel. (m/s²)",
                    "settled from (s)",
                    "final RMS (m)",
                ],
                rows,
            ),
        ],
        Some((chart, "E(t) over the first 60 s, log scale.")),
        verdict,
        why,
    ))
}

/// Theorem 1: the estimates converge exponentially.
pub fn estimator_convergence(all: &Outcomes) -> Result<Claim, ReproductionError> {
    let o = all.get("formation")?;
    let e = o
        .summary
        .estimation
        .as_ref()
        .ok_or_else(|| missing(o, "estimation"))?;
    let tr = &o.trace;
    // The slowest rate of Ξ is 1/s: the worst error must be below e(0)·e^(−t).
    let worst_at = |t: f64| {
        tr.row_at(t)
            .map(|k| tr.estimate.iter().map(|s| s[k]).fold(0.0, f64::max))
    };
    let start = worst_at(0.0).ok_or_else(|| missing(o, "rows"))?;
    let mut rows = Vec::new();
    let mut within = true;
    for t in [1.0, 5.0, 10.0] {
        let at = worst_at(t).ok_or_else(|| missing(o, "rows"))?;
        let bound = start * (-t).exp();
        within &= at <= bound * (1.0 + 1e-9);
        rows.push(vec![format!("{t}"), num(at), num(bound)]);
    }
    let verdict = if within && e.final_max_position_error < 1e-9 {
        Verdict::Holds
    } else {
        Verdict::DoesNotHold
    };
    let mut curves: Vec<Series> = (0..tr.estimate.len())
        .map(|i| {
            series(
                &format!("follower {}", i + 1),
                points(tr, &tr.estimate[i], 20.0),
            )
        })
        .collect();
    curves.push(Series {
        dashed: true,
        ..series(
            "worst e(0)·e^(−t)",
            points(tr, &tr.t, 20.0)
                .into_iter()
                .map(|(t, _)| (t, start * (-t).exp()))
                .collect(),
        )
    });
    let chart = Chart {
        name: "reproduction_estimator_convergence".to_owned(),
        title: "paper-formation: each follower's position estimation error".to_owned(),
        panels: vec![time_panel("‖(x̂_i, ŷ_i) − p₀‖ (m)", true, curves)],
    };
    let why = format!(
        "The worst pose estimate stays within `e(0)·e^(−t)` (the slowest rate of `Ξ = I`), and \
         ends {} m and {} rad from the leader: rounding. The speed estimate converges to a band: \
         its sign term chatters around `v_0` by {} m/s at the end, of the order of `β·dt`.",
        num(e.final_max_position_error),
        num(e.final_max_heading_error),
        num(e.final_max_speed_error),
    );
    Ok(claim(
        Said {
            id: "estimator",
            title: "The distributed estimator converges exponentially",
            section: "Sect. 4.3, Theorem 1",
            words: "If Assumption 2 holds, then κ_ir exponentially converges to κ_i for all i",
            quoted_from: "Sect. 4.3, Theorem 1",
        },
        vec![
            para(vec![
                text(
                    "The worst follower's position estimation error `‖(x̂_i, ŷ_i) − p_0‖` (m) in \
                     paper-formation against the bound of Theorem 1 with `Ξ = I`",
                ),
                runs(&["formation"]),
                text("."),
            ]),
            table(&["t (s)", "worst error (m)", "e(0)·e^(−t) (m)"], rows),
        ],
        Some((
            chart,
            "The followers' position estimation errors over 20 s, log scale; dashed: the bound.",
        )),
        verdict,
        why,
    ))
}

/// Formation convergence (Sect. 4.7): to zero, or to a residual.
pub fn formation_convergence(all: &Outcomes) -> Result<Claim, ReproductionError> {
    let leader = all.get("formation")?;
    let path = all.get("formation-path-heading")?;
    let f = |o: &Outcome| {
        o.summary
            .formation
            .clone()
            .ok_or_else(|| missing(o, "formation"))
    };
    let (fl, fp) = (f(leader)?, f(path)?);
    let row = |rule: &str, s: &formation::metrics::FormationSummary| {
        vec![
            rule.to_owned(),
            num(s.final_position_rms),
            num(s.final_e),
            s.convergence_time.map_or("never".to_owned(), num),
        ]
    };
    let verdict = if fl.final_position_rms < 1e-3 {
        Verdict::Holds
    } else if fp.final_position_rms < fl.final_position_rms / 10.0 {
        Verdict::HoldsOnly("up to a residual while the leader turns".to_owned())
    } else {
        Verdict::DoesNotHold
    };
    let rms = |o: &Outcome, label: &str| {
        let tr = &o.trace;
        let n = tr.position.len().max(1) as f64;
        let values: Vec<f64> = (0..tr.t.len())
            .map(|k| (tr.position.iter().map(|p| p[k] * p[k]).sum::<f64>() / n).sqrt())
            .collect();
        series(label, points(tr, &values, 300.0))
    };
    let chart = Chart {
        name: "reproduction_formation".to_owned(),
        title: "paper-formation: the followers' RMS distance to their points".to_owned(),
        panels: vec![time_panel(
            "RMS of ρ_i (m)",
            true,
            vec![
                rms(leader, "leader heading (the paper's)"),
                rms(path, "path heading"),
            ],
        )],
    };
    let why = format!(
        "With the paper's rule the followers hold the leader's heading, and a unicycle held at the \
         leader's heading cannot follow a formation point that also moves sideways while the \
         leader turns: {} m RMS remains after 300 s. Heading along the point's path (`[formation] \
         heading = \"path\"`) brings it to {} m. `E` itself keeps the heading differences of \
         that rule ({} at the end).",
        num(fl.final_position_rms),
        num(fp.final_position_rms),
        num(fp.final_e),
    );
    Ok(claim(
        Said {
            id: "formation",
            title: "The followers converge to the formation",
            section: "Sect. 4.7",
            words: "the tracking controller (31) can guarantee the closed-loop dynamics system (32) \
                 to be globally asymptotically stable",
            quoted_from: "Sect. 4.7",
        },
        vec![
            para(vec![
                text(
                    "paper-formation after 300 s: the followers' distances to their formation \
                     points (RMS, m), `E`, and the time from which all stay within 0.1 m",
                ),
                runs(&["formation", "formation-path-heading"]),
                text("."),
            ]),
            table(
                &[
                    "heading rule",
                    "final RMS (m)",
                    "final E",
                    "within 0.1 m from (s)",
                ],
                vec![row("leader (the paper's)", &fl), row("path", &fp)],
            ),
        ],
        Some((
            chart,
            "The RMS distance to the formation points over 300 s, log scale.",
        )),
        verdict,
        why,
    ))
}

/// The four combinations of the comparison, in the report's order: name,
/// information, controller.
const COMBINATIONS: [(&str, &str, &str); 4] = [
    (
        "comparison-global-backstepping",
        "global",
        "backstepping ([56])",
    ),
    ("comparison-global-bioinspired", "global", "bioinspired"),
    (
        "comparison-distributed-backstepping",
        "distributed",
        "backstepping",
    ),
    (
        "comparison-distributed-bioinspired",
        "distributed",
        "bioinspired (proposed)",
    ),
];

/// Figs. 15–18: the proposed method against \[56\], by both definitions of `E`.
pub fn comparison(all: &Outcomes) -> Result<Claim, ReproductionError> {
    let mut rows = Vec::new();
    let mut e_series = Vec::new();
    let mut paper_series = Vec::new();
    let mut early = Vec::new();
    for (name, info, controller) in COMBINATIONS {
        let o = all.get(name)?;
        let tr = &o.trace;
        let at = |s: &[f64], t| tr.at(s, t).ok_or_else(|| missing(o, "rows"));
        let f = o
            .summary
            .formation
            .as_ref()
            .ok_or_else(|| missing(o, "formation"))?;
        let mut row = vec![format!("{info}, {controller}")];
        for t in [1.0, 3.0, 5.0] {
            row.push(num(at(&tr.e, t)?));
        }
        let integral = tr.integral(&tr.e, 0.0, 5.0);
        let literal = tr.integral(&tr.e_paper, 0.0, 5.0);
        row.extend([
            num(integral),
            num(literal),
            num(f.iae_e),
            num(worst(o, |f| f.peak_linear_accel)?),
            num(worst(o, |f| f.max_abs_v)?),
        ]);
        rows.push(row);
        early.push((integral, literal, worst(o, |f| f.peak_linear_accel)?));
        e_series.push(series(
            &format!("{info}, {controller}"),
            points(tr, &tr.e, 10.0),
        ));
        paper_series.push(series(
            &format!("{info}, {controller}"),
            points(tr, &tr.e_paper, 10.0),
        ));
    }
    let (baseline, proposed) = (early[0], early[3]);
    // In formation each follower is `‖o_i‖` from the leader.
    let floor = all
        .get(COMBINATIONS[0].0)?
        .scenario
        .followers
        .iter()
        .map(|f| f.offset[0].powi(2) + f.offset[1].powi(2))
        .sum::<f64>()
        .sqrt();
    let by_e = proposed.0 < baseline.0;
    let by_literal = proposed.1 < baseline.1;
    let smoother = proposed.2 < baseline.2;
    let verdict = match (by_e, by_literal) {
        (true, true) => Verdict::Holds,
        (false, false) => Verdict::DoesNotHold,
        (true, false) => Verdict::HoldsOnly("with E measured to the formation points".to_owned()),
        (false, true) => Verdict::HoldsOnly("with the paper's literal E".to_owned()),
    };
    let why = format!(
        "Over the first 5 s the proposed method's `∫E dt` is {} against {} for [56], and {} \
         against {} by the paper's literal `E`. The controller explains most of it: with global \
         information, bioinspired followers already reach {}. The proposed method is {} smoother: \
         its worst peak acceleration is {} m/s² against {}.",
        num(proposed.0),
        num(baseline.0),
        num(proposed.1),
        num(baseline.1),
        num(early[1].0),
        if smoother { "much" } else { "not" },
        num(proposed.2),
        num(baseline.2),
    );
    let chart = Chart {
        name: "reproduction_comparison".to_owned(),
        title: "The comparison's E(t) over 10 s: information × controller".to_owned(),
        panels: vec![
            ChartPanel {
                caption: Some("E to the formation points (ours)".to_owned()),
                ..time_panel("E", false, e_series)
            },
            ChartPanel {
                caption: Some("the paper's literal E (distances to the leader)".to_owned()),
                ..time_panel("E (literal)", false, paper_series)
            },
        ],
    };
    let names: Vec<&str> = COMBINATIONS.iter().map(|c| c.0).collect();
    Ok(claim(
        Said {
            id: "comparison",
            title: "The proposed controller beats [56] in the first seconds",
            section: "Sect. 5, Figs. 15–18",
            words: "the formation error is quite larger for the first few seconds than that with \
                 our proposed controller",
            quoted_from: "Sect. 5, of [56] (Fig. 16)",
        },
        vec![
            para(vec![
                format!(
                    "The comparison's scenario (open-loop leader, 60 s) with each kind of \
                     information and each controller: `E` at 1, 3 and 5 s, `∫E dt` over 0–5 s by \
                     both definitions of `E` (to the formation points, and the paper's literal \
                     one, to the leader, which never falls below √(Σ‖o_i‖²) = {} in \
                     formation), `∫E dt` over 60 s, the worst peak linear acceleration (m/s²) \
                     and the largest speed (m/s)",
                    num(floor)
                ),
                runs(&names),
                text("."),
            ]),
            table(
                &[
                    "information, controller",
                    "E(1 s)",
                    "E(3 s)",
                    "E(5 s)",
                    "∫E 0–5 s",
                    "∫E literal 0–5 s",
                    "∫E 0–60 s",
                    "peak accel.",
                    "max |v|",
                ],
                rows,
            ),
        ],
        Some((chart, "E(t) by both definitions, first 10 s.")),
        verdict,
        why,
    ))
}

/// The largest `|a_k − b_k|` over the rows both have up to `until`.
fn largest_difference(a: &Trace, sa: &[f64], b: &Trace, sb: &[f64], until: f64) -> f64 {
    a.t.iter()
        .zip(sa.iter().zip(sb))
        .take_while(|(t, _)| **t <= until + 1e-9)
        .map(|(_, (x, y))| (x - y).abs())
        .fold(0.0, f64::max)
        .max(if a.t.len() == b.t.len() {
            0.0
        } else {
            f64::INFINITY
        })
}

/// The largest `|e(t) − e(0)·e^(−ξ t)|` of follower `i` up to `until`: its
/// distance from evolving as if it heard the leader itself.
fn identity_gap(tr: &Trace, i: usize, xi: f64, until: f64) -> f64 {
    let e = &tr.estimate[i];
    let e0 = e[0];
    tr.t.iter()
        .zip(e)
        .take_while(|(t, _)| **t <= until + 1e-9)
        .map(|(t, x)| (x - e0 * (-xi * t).exp()).abs())
        .fold(0.0, f64::max)
}

/// The estimator alone: does the leader's estimated state improve anything,
/// and what does the graph change in continuous time.
pub fn estimated_state(all: &Outcomes) -> Result<Claim, ReproductionError> {
    let global = all.get("comparison-global-bioinspired")?;
    let path = all.get("comparison-distributed-bioinspired")?;
    let linked = all.get("comparison-distributed-link-1-3")?;
    let mixed = all.get("comparison-mixed-xi")?;
    let mixed_linked = all.get("comparison-mixed-xi-link-1-3")?;
    let until = 20.0;
    let last = 2;
    let uniform_gap = (0..3)
        .map(|i| identity_gap(&path.trace, i, 1.0, until))
        .fold(0.0, f64::max);
    let uniform_graphs = largest_difference(
        &path.trace,
        &path.trace.estimate[last],
        &linked.trace,
        &linked.trace.estimate[last],
        until,
    );
    let mixed_gap = identity_gap(&mixed.trace, last, MIXED_XI[last], until);
    let mixed_graphs = largest_difference(
        &mixed.trace,
        &mixed.trace.estimate[last],
        &mixed_linked.trace,
        &mixed_linked.trace.estimate[last],
        until,
    );
    let (ig, ip) = (
        global.trace.integral(&global.trace.e, 0.0, 5.0),
        path.trace.integral(&path.trace.e, 0.0, 5.0),
    );
    let identity = uniform_gap < 1e-6 && uniform_graphs < 1e-6;
    let verdict = if ip < ig {
        Verdict::Holds
    } else {
        Verdict::DoesNotHold
    };
    let why = format!(
        "An estimate can only lag the true state: with the same bioinspired followers, global \
         information gives `∫E dt` = {} over the first 5 s, the estimator {}. With a uniform `Ξ` \
         the exact estimator makes each follower's estimate evolve as if it heard the leader \
         itself ({}): each error follows `e(0)·e^(−t)` to {} m and adding the link 1–3 changes \
         follower 3's by {} m. With `Ξ_i` = {}, {}, {} the identity fails: follower 3's error \
         strays {} m from `e(0)·e^(−5t)` and the link changes it by {} m. In continuous time the \
         comparison measures the controllers, not the graph.",
        num(ig),
        num(ip),
        if identity {
            "shown to rounding"
        } else {
            "not shown"
        },
        num(uniform_gap),
        num(uniform_graphs),
        MIXED_XI[0],
        MIXED_XI[1],
        MIXED_XI[2],
        num(mixed_gap),
        num(mixed_graphs),
    );
    // Drawn down to 1e-9 m, where the errors of the runs end.
    let prediction = |o: &Outcome, xi: f64| -> Vec<(f64, f64)> {
        let e0 = o.trace.estimate[last][0];
        points(&o.trace, &o.trace.t, until)
            .into_iter()
            .map(|(t, _)| (t, e0 * (-xi * t).exp()))
            .filter(|(_, e)| *e >= 1e-9)
            .collect()
    };
    let est =
        |o: &Outcome, label: &str| series(label, points(&o.trace, &o.trace.estimate[last], until));
    let chart = Chart {
        name: "reproduction_estimator".to_owned(),
        title: "Follower 3's estimation error: uniform and mixed Ξ, path and path + link 1–3"
            .to_owned(),
        panels: vec![time_panel(
            "‖(x̂₃, ŷ₃) − p₀‖ (m)",
            true,
            vec![
                est(path, "Ξ = I, path"),
                est(linked, "Ξ = I, path + 1–3"),
                Series {
                    dashed: true,
                    ..series("e(0)·e^(−t)", prediction(path, 1.0))
                },
                est(mixed, "mixed Ξ, path"),
                est(mixed_linked, "mixed Ξ, path + 1–3"),
                Series {
                    dashed: true,
                    ..series("e(0)·e^(−5t)", prediction(mixed, MIXED_XI[last]))
                },
            ],
        )],
    };
    Ok(claim(
        Said {
            id: "estimated-state",
            title: "Using the estimated state gives better performance",
            section: "Sect. 5",
            words: "the proposed control method uses the estimated state of the leader which \
                 results in better performance",
            quoted_from: "Sect. 5",
        },
        vec![
            para(vec![
                text(
                    "The comparison's scenario with bioinspired followers, global information \
                     against the exact distributed estimator, and the estimator on the paper's \
                     path and with one more link (1–3), with the paper's uniform `Ξ = I` and with \
                     a different `Ξ_i` per follower",
                ),
                runs(&[
                    "comparison-global-bioinspired",
                    "comparison-distributed-bioinspired",
                    "comparison-distributed-link-1-3",
                    "comparison-mixed-xi",
                    "comparison-mixed-xi-link-1-3",
                ]),
                text("."),
            ]),
            table(
                &["measure (first 20 s)", "uniform Ξ = I", "mixed Ξ"],
                vec![
                    vec![
                        "largest distance of an error from its own-rate decay (m)".to_owned(),
                        num(uniform_gap),
                        num(mixed_gap),
                    ],
                    vec![
                        "largest change of follower 3's error by the link 1–3 (m)".to_owned(),
                        num(uniform_graphs),
                        num(mixed_graphs),
                    ],
                ],
            ),
        ],
        Some((
            chart,
            "Follower 3's position estimation error (log scale), dashed: decay at its own rate.",
        )),
        verdict,
        why,
    ))
}

/// The settling time of each hop's estimate (`None`: it never settles), and
/// the error of the last hop at the end or at the divergence.
struct PathResult {
    settle: Vec<Option<f64>>,
    last_error: f64,
    diverged_at: Option<f64>,
}

/// The estimate's tolerance for settling, m.
const SETTLED: f64 = 0.01;

fn path_result(all: &Outcomes, name: &str) -> Result<PathResult, ReproductionError> {
    let (trace, diverged_at) = match all.result(name)? {
        Ok(o) => (&o.trace, None),
        Err(d) => (&d.trace, Some(d.t.unwrap_or(f64::NAN))),
    };
    let settle = match diverged_at {
        Some(_) => vec![None; trace.estimate.len()],
        None => trace
            .estimate
            .iter()
            .map(|e| trace.settles(e, SETTLED))
            .collect(),
    };
    let last_error = trace
        .estimate
        .last()
        .and_then(|e| e.last().copied())
        .unwrap_or(f64::NAN);
    Ok(PathResult {
        settle,
        last_error,
        diverged_at,
    })
}

fn path_outcome(r: &PathResult) -> String {
    match (r.diverged_at, r.settle.last().copied().flatten()) {
        (Some(t), _) => format!("diverged at {} s", num(t)),
        (None, Some(t)) => format!("{} s", num(t)),
        (None, None) => format!("not settled ({} m at 30 s)", num(r.last_error)),
    }
}

/// The spectral radii of the pose estimators' team iteration of a path of
/// `n` at each of `periods` (docs/method.md §9), from one reading of its
/// scenario (its graph and gains do not depend on the period).
fn path_radii<const K: usize>(n: usize, periods: [f64; K]) -> Result<[f64; K], ReproductionError> {
    let fail = |reason: String| ReproductionError {
        experiment: format!("path of {n}"),
        reason,
    };
    let scenario = Scenario::from_toml(&path_scenario(n, periods[0], 0.0), "path", "path")
        .map_err(|e| fail(e.to_string()))?;
    let graph = scenario
        .graph
        .as_ref()
        .ok_or_else(|| fail("no graph".to_owned()))?;
    let xi = scenario.xi();
    let mut radii = [0.0; K];
    for (radius, period) in radii.iter_mut().zip(periods) {
        *radius = pose_radii(graph, &xi, period)[0]
            .ok_or_else(|| fail("too large to analyse".to_owned()))?;
    }
    Ok(radii)
}

/// Scalability: what a path of followers costs the estimate, sampled.
pub fn scalability(all: &Outcomes) -> Result<Claim, ReproductionError> {
    let mut rows = Vec::new();
    let mut names = Vec::new();
    let mut most_messages = 0.0f64;
    for n in PATHS {
        let mut row = vec![n.to_string()];
        let fast = all.get(&path_name(n, Some(PERIODS[1]), 0.0))?;
        let network = fast
            .summary
            .network
            .as_ref()
            .ok_or_else(|| missing(fast, "network"))?;
        let ticks = (fast.summary.duration / network.period).round() + 1.0;
        let messages = network.messages_sent as f64 / ((n + 1) as f64 * ticks);
        most_messages = most_messages.max(messages);
        row.push(num(messages));
        row.extend(path_radii(n, PERIODS)?.map(num));
        for period in PERIODS {
            for loss in LOSSES {
                let name = path_name(n, Some(period), loss);
                row.push(path_outcome(&path_result(all, &name)?));
                names.push(name);
            }
        }
        rows.push(row);
    }
    // The longest path the paper's gains keep stable at 10 Hz.
    let mut longest = 0;
    for n in 1..=PATHS[PATHS.len() - 1] {
        if path_radii(n, [PERIODS[0]])?[0] < 1.0 {
            longest = n;
        } else {
            break;
        }
    }
    let longest_path = PATHS[PATHS.len() - 1];
    let fast = path_result(all, &path_name(longest_path, Some(PERIODS[1]), 0.0))?;
    let lossy = path_result(all, &path_name(longest_path, Some(PERIODS[1]), LOSSES[1]))?;
    let continuous_name = path_name(longest_path, None, 0.0);
    let continuous = path_result(all, &continuous_name)?;
    names.push(continuous_name);
    let hops = |r: &PathResult, label: &str, dashed: bool| Series {
        dashed,
        markers: true,
        ..series(
            label,
            r.settle
                .iter()
                .enumerate()
                .filter_map(|(h, t)| t.map(|t| ((h + 1) as f64, t)))
                .collect(),
        )
    };
    let chart = Chart {
        name: "reproduction_hops".to_owned(),
        title: format!("Settling time of each estimate along a path of {longest_path} followers"),
        panels: vec![ChartPanel {
            caption: None,
            x_desc: "hops from the leader".to_owned(),
            y_desc: format!("estimate within {SETTLED} m from (s)"),
            log_y: false,
            series: vec![
                hops(&fast, "agents at 1 kHz", false),
                hops(&lossy, "agents at 1 kHz, 20 % loss", false),
                hops(&continuous, "continuous time", true),
            ],
            cells: Vec::new(),
        }],
    };
    let first = |r: &PathResult| r.settle.first().copied().flatten().unwrap_or(f64::NAN);
    let last = |r: &PathResult| r.settle.last().copied().flatten().unwrap_or(f64::NAN);
    let verdict = if longest >= longest_path {
        Verdict::Holds
    } else {
        Verdict::HoldsOnly("with a control period short enough for the graph".to_owned())
    };
    let why = format!(
        "A robot's work and messages grow with its own neighbours, not with the team: on a path \
         it sends at most {} messages a period whatever its length. But the \
         sampled estimator, which adds the rates its neighbours last sent, is unstable at 10 Hz \
         with the paper's `Ξ = I` on any path longer than {longest} followers (spectral radius \
         above 1, and the runs diverge), and even where it is stable the far end waits for the \
         near one: at 1 kHz on {longest_path} followers the first hop settles in {} s and the \
         last in {} s ({} s with 20 % loss), where the continuous-time estimator settles every \
         hop in {} s.",
        num(most_messages),
        num(first(&fast)),
        num(last(&fast)),
        num(last(&lossy)),
        num(last(&continuous)),
    );
    let cited: Vec<&str> = names.iter().map(String::as_str).collect();
    Ok(claim(
        Said {
            id: "scalability",
            title: "Distributed control scales",
            section: "Sect. 5",
            words: "the distributed systems have many advantages over centralized systems, \
                 including enhanced scalability and fault tolerance competence",
            quoted_from: "Sect. 5",
        },
        vec![
            para(vec![
                text(format!(
                    "Paths of followers 1 m apart behind a leader driving straight, each follower \
                     starting 2.83 m wrong about the leader, `Ξ = I`, as sampled-data agents: the \
                     messages each robot sends per period (at 1 kHz, no loss), the \
                     spectral radius of the pose estimators' team iteration (docs/method.md §9; \
                     above 1 is unstable) at 10 Hz and 1 kHz, and when the last follower's \
                     estimate is within {SETTLED} m for good, with and without 20 % message loss"
                )),
                runs(&cited),
                text("."),
            ]),
            table(
                &[
                    "followers",
                    "messages per robot per period",
                    "radius, 10 Hz",
                    "radius, 1 kHz",
                    "10 Hz",
                    "10 Hz, 20 % loss",
                    "1 kHz",
                    "1 kHz, 20 % loss",
                ],
                rows,
            ),
        ],
        Some((
            chart,
            "Each follower's settling time against its hops from the leader.",
        )),
        verdict,
        why,
    ))
}

/// Fault tolerance: a follower fails in the middle of the path.
pub fn fault_tolerance(all: &Outcomes) -> Result<Claim, ReproductionError> {
    let path = all.get("failure-path")?;
    let linked = all.get("failure-link-1-3")?;
    let third = |o: &Outcome| -> Result<(f64, f64), ReproductionError> {
        let f = followers(o)?
            .get(2)
            .ok_or_else(|| missing(o, "follower 3"))?;
        Ok((f.final_position_error, f.final_estimation_error))
    };
    let (p, l) = (third(path)?, third(linked)?);
    let verdict = if p.0 < 0.1 {
        Verdict::Holds
    } else if l.0 < 0.1 {
        Verdict::HoldsOnly(
            "if the graph without the failed robot still meets Assumption 2".to_owned(),
        )
    } else {
        Verdict::DoesNotHold
    };
    let why = format!(
        "On the paper's path, follower 3 hears the leader only through follower 2: when it fails, \
         follower 3 predicts a leader it no longer hears and ends {} m from its point. With one \
         more link it keeps its estimate ({} m off) and its place ({} m). Distribution removes the \
         single point of failure only where the graph has another path to the leader.",
        num(p.0),
        num(l.1),
        num(l.0),
    );
    let rho =
        |o: &Outcome, label: &str| series(label, points(&o.trace, &o.trace.position[2], 120.0));
    let chart = Chart {
        name: "reproduction_failure".to_owned(),
        title: format!("Follower 3's distance to its point, follower 2 failing at {FAILURE_AT} s"),
        panels: vec![time_panel(
            "ρ₃ (m)",
            true,
            vec![rho(path, "path 1–2–3"), rho(linked, "path + link 1–3")],
        )],
    };
    Ok(claim(
        Said {
            id: "fault-tolerance",
            title: "Distributed control tolerates faults",
            section: "Sect. 5",
            words: "the distributed systems have many advantages over centralized systems, \
                 including enhanced scalability and fault tolerance competence",
            quoted_from: "Sect. 5",
        },
        vec![
            para(vec![
                text(format!(
                    "paper-formation as agents at 10 Hz for 120 s, follower 2 failing at \
                     {FAILURE_AT} s (it stops, and sends and hears nothing): follower 3 at the \
                     end, on the paper's path and with one more link, 1–3"
                )),
                runs(&["failure-path", "failure-link-1-3"]),
                text("."),
            ]),
            table(
                &[
                    "graph",
                    "follower 3's distance to its point (m)",
                    "its estimation error (m)",
                ],
                vec![
                    vec!["path 1–2–3".to_owned(), num(p.0), num(p.1)],
                    vec!["path + link 1–3".to_owned(), num(l.0), num(l.1)],
                ],
            ),
        ],
        Some((
            chart,
            "Follower 3's distance to its formation point, log scale.",
        )),
        verdict,
        why,
    ))
}

/// How a claim is measured from the runs.
type Measure = fn(&Outcomes) -> Result<Claim, ReproductionError>;

/// Every claim, in the report's order.
pub fn all(outcomes: &Outcomes) -> Result<Vec<Claim>, ReproductionError> {
    let claims: [Measure; 10] = [
        leader_tracking,
        smooth_commands,
        start_without_jump,
        bounded_commands,
        estimator_convergence,
        formation_convergence,
        comparison,
        estimated_state,
        scalability,
        fault_tolerance,
    ];
    claims.iter().map(|c| c(outcomes)).collect()
}
