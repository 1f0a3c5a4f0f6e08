//! Scenario files (docs/scenario-format.md): loading in two stages, a raw
//! serde form (the private `raw` module) and the validated [`Scenario`], with
//! every problem reported with its file, key, line and column.
//!
//! Each robot has a body (`[robot]`, overridden by a robot's own
//! `robot = { ... }`); [`Scenario::body_report`] describes them.
//!
//! A `[swarm]` section generates the followers and their graph with the pure
//! functions of [`swarm`]; the CSV tables it names are read relative to the
//! scenario file's directory and listed in [`Scenario::inputs`].

pub mod bodies;
pub mod expr;
pub mod listing;
pub mod overrides;
pub mod presets;
mod raw;
mod safety;
pub mod source;
pub mod swarm;
mod validate;

use crate::agent::Recovery;
use crate::control::formation_reference::HeadingRule;
use crate::control::safety::filter::{SafetyFilter, SafetySpec};
use crate::control::shunting::Shunting;
use crate::control::tracking::Controller;
use crate::dynamics::closed_loop::VelocityProfile;
use crate::dynamics::integrator::Method;
use crate::estimation::estimator::{LeaderEstimate, SpeedGains};
use crate::estimation::graph::CommunicationGraph;
use crate::model::body::Body;
use crate::model::unicycle::{Pose, Twist};
use crate::transport::network::NetworkSpec;
use expr::Expr;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The reference robot: its initial pose and velocity profiles.
#[derive(Debug, Clone)]
pub struct ReferenceSpec {
    /// `R_r(0)`.
    pub pose: Pose,
    /// `v_r(t)`, m/s.
    pub v: Expr,
    /// `ω_r(t)`, rad/s.
    pub omega: Expr,
}

impl VelocityProfile for ReferenceSpec {
    #[inline]
    fn at(&self, t: f64) -> Twist {
        Twist {
            v: self.v.eval(t),
            omega: self.omega.eval(t),
        }
    }
}

/// The leader robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeaderSpec {
    /// Initial pose.
    pub pose: Pose,
    /// Its tracking controller.
    pub controller: Controller,
    /// Its body (docs/method.md §1.1; the ideal unicycle unless `[robot]` says
    /// otherwise).
    pub body: Body,
}

/// One follower.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowerSpec {
    /// Initial pose.
    pub pose: Pose,
    /// `o_i` in the leader's body frame, m.
    pub offset: [f64; 2],
    /// Initial estimate of the leader (`ξ_i(0)`, `v̂_i(0)`).
    pub estimate: LeaderEstimate,
    /// Backstepping or bioinspired.
    pub controller: Controller,
    /// Its own `Ξ_i` diagonal, if it overrides the estimator's.
    pub xi: Option<[f64; 3]>,
    /// Its body (docs/method.md §1.1).
    pub body: Body,
}

/// How followers learn the leader's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// The distributed estimator.
    #[default]
    Distributed,
    /// Every follower knows the leader's true state (the baseline).
    Global,
}

/// The estimator parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorSpec {
    /// Distributed or global.
    pub mode: Mode,
    /// The default `Ξ` diagonal.
    pub xi: [f64; 3],
    /// The speed estimator.
    pub speed: SpeedGains,
}

/// A validated scenario: every value in range, the graph satisfying Assumption 2.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name (default: the file stem).
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// s, a whole multiple of `sample`.
    pub duration: f64,
    /// Integration step, s.
    pub dt: f64,
    /// Output period, s, a whole multiple of `dt`.
    pub sample: f64,
    /// RK4 or Euler.
    pub integrator: Method,
    /// The virtual reference robot.
    pub reference: ReferenceSpec,
    /// The leader.
    pub leader: LeaderSpec,
    /// The shunting filter parameters.
    pub shunting: Shunting,
    /// The estimator.
    pub estimator: EstimatorSpec,
    /// The followers' heading rule.
    pub heading: HeadingRule,
    /// Settling threshold for the convergence time, m.
    pub settle: f64,
    /// The followers, numbered 1, 2, … in this order.
    pub followers: Vec<FollowerSpec>,
    /// The communication graph, when given (checked against Assumption 2).
    pub graph: Option<Arc<CommunicationGraph>>,
    /// The `[network]` section: when given, the run uses sampled-data agents
    /// talking over this simulated network.
    pub network: Option<NetworkSpec>,
    /// The files the scenario reads besides itself (the CSV tables of
    /// `[swarm]`: `offsets`, `edges`, `poses`, in that order); empty for most
    /// scenarios.
    pub inputs: Vec<InputFile>,
    /// The `[safety]` section of the safety filter (docs/method.md §14), if given.
    pub safety: Option<SafetySpec>,
    /// What validation found worth saying of a valid scenario, one sentence
    /// each, such as a `max_turn_rate` above what the wheels allow
    /// (docs/scenario-format.md §5); `formation check` prints them.
    pub warnings: Vec<String>,
}

/// A file a scenario reads besides itself, such as `offsets = "offsets.csv"` of
/// `[swarm]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputFile {
    /// The key that names it, such as `swarm.offsets`.
    pub key: String,
    /// Its path as written in the scenario.
    pub written: String,
    /// Its path resolved against the scenario file's directory.
    pub path: PathBuf,
}

impl Scenario {
    /// `N = round(duration/dt)`.
    pub fn steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }

    /// `m = round(sample/dt)`: output every `m` steps.
    pub fn sample_every(&self) -> usize {
        (self.sample / self.dt).round() as usize
    }

    /// The period a command is held over: the network's control period with
    /// sampled-data agents, else the integration step (s).
    pub fn command_period(&self) -> f64 {
        self.network.as_ref().map_or(self.dt, |n| n.period)
    }

    /// The team's largest caps `[v̄, ω̄]` on `|v|` and `|ω|` (m/s, rad/s);
    /// infinite where a body has none.
    pub fn speed_caps(&self) -> [f64; 2] {
        self.bodies().fold([0.0, 0.0], |[v, w], b| {
            [
                v.max(b.speed_cap().unwrap_or(f64::INFINITY)),
                w.max(b.turn_cap().unwrap_or(f64::INFINITY)),
            ]
        })
    }

    /// How the agents recover from a cut, with `[network] recovery`
    /// (docs/method.md §15): its catch-up speed, and the network's `silence`
    /// as the time a follower predicts a leader it no longer hears.
    pub fn recovery(&self) -> Option<Recovery> {
        let n = self.network.as_ref()?;
        n.catch_up.map(|catch_up| Recovery {
            catch_up,
            hold: n.silence,
        })
    }

    /// The safety filter every robot runs, if `[safety]` is given: for commands
    /// held over [`command_period`](Self::command_period) by robots within
    /// [`speed_caps`](Self::speed_caps).
    pub fn safety_filter(&self) -> Option<SafetyFilter> {
        self.safety
            .clone()
            .map(|spec| SafetyFilter::new(spec, self.command_period(), self.speed_caps()))
    }

    /// Each follower's `Ξ_i`: its own, else the estimator's.
    pub fn xi(&self) -> Vec<[f64; 3]> {
        self.followers
            .iter()
            .map(|f| f.xi.unwrap_or(self.estimator.xi))
            .collect()
    }

    /// Parses and validates scenario text. `source` names it in errors (a path);
    /// `default_name` is the name when the file gives none. Files it names (the
    /// CSV tables of `[swarm]`) are read relative to the current directory.
    pub fn from_toml(text: &str, source: &str, default_name: &str) -> Result<Self, ScenarioError> {
        Self::from_toml_in(text, source, default_name, Path::new(""))
    }

    /// [`from_toml`](Self::from_toml), reading the files the scenario names
    /// relative to `base` (the scenario file's directory).
    pub fn from_toml_in(
        text: &str,
        source: &str,
        default_name: &str,
        base: &Path,
    ) -> Result<Self, ScenarioError> {
        validate::scenario(text, default_name, base).map_err(|problems| ScenarioError {
            source: source.to_owned(),
            problems,
        })
    }

    /// Reads and validates a scenario file; its name defaults to the file stem,
    /// and the files it names are read relative to its directory.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        Self::load_with_text(path).map(|(scenario, _)| scenario)
    }

    /// [`load`](Self::load), also returning the file's text.
    pub fn load_with_text(path: &Path) -> Result<(Self, String), ScenarioError> {
        source::Source::file(path)?.load(&[])
    }
}

/// One problem in a scenario file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// The key path, such as `follower[2].gains` (followers and array elements
    /// count from 1); empty for a problem of the whole file.
    pub key: String,
    /// 1-based line and column, where known.
    pub location: Option<(usize, usize)>,
    /// Why the value is rejected.
    pub reason: String,
}

/// A scenario that cannot be used, with every problem found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ScenarioError {
    /// The file (or preset) the text came from.
    pub source: String,
    /// The problems, in file order where possible.
    pub problems: Vec<Problem>,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_problems(f, "scenario", &self.source, &self.problems)
    }
}

impl std::error::Error for ScenarioError {}

/// `invalid WHAT SOURCE: N problems`, then each problem on its own line:
/// `SOURCE[:line:column]: `key`: reason`.
pub(crate) fn write_problems(
    f: &mut fmt::Formatter<'_>,
    what: &str,
    source: &str,
    problems: &[Problem],
) -> fmt::Result {
    let count = problems.len();
    write!(
        f,
        "invalid {what} {source}: {count} problem{}",
        if count == 1 { "" } else { "s" }
    )?;
    for p in problems {
        write!(f, "\n  {source}")?;
        if let Some((line, column)) = p.location {
            write!(f, ":{line}:{column}")?;
        }
        if p.key.is_empty() {
            write!(f, ": {}", p.reason)?;
        } else {
            write!(f, ": `{}`: {}", p.key, p.reason)?;
        }
    }
    Ok(())
}
