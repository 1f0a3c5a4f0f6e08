//! The runs the reproduction measures: the paper's presets, and the ablations
//! that explain the verdicts, each a preset (or a small generated scenario)
//! with a few keys overridden. Every run is deterministic; they run two at a
//! time.

use super::trace::Trace;
use formation::metrics::Summary;
use formation::scenario::Scenario;
use formation::scenario::overrides::{self, Override};
use formation::scenario::presets;
use formation::sim::simulation::Simulation;
use formation::sim::system::RunError;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use toml::Value;

/// What an experiment starts from.
#[derive(Debug, Clone, PartialEq)]
pub enum Base {
    /// A built-in preset, by name.
    Preset(&'static str),
    /// A scenario of the reproduction's own, as TOML text.
    Text(String),
}

/// One run: a base scenario, the keys it changes, and whether its
/// `[network]` section is ignored (the continuous-time loop).
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Its name, unique in the catalogue (also the scenario's).
    pub name: String,
    /// What it starts from.
    pub base: Base,
    /// The keys it changes.
    pub overrides: Vec<Override>,
    /// The continuous-time closed loop even with a `[network]` section.
    pub continuous: bool,
}

impl Experiment {
    fn preset(name: &str, preset: &'static str, overrides: Vec<Override>) -> Self {
        Self {
            name: name.to_owned(),
            base: Base::Preset(preset),
            overrides,
            continuous: false,
        }
    }

    /// How the report names what it starts from: the preset, or `a generated
    /// scenario`.
    pub fn base_name(&self) -> &str {
        match &self.base {
            Base::Preset(p) => p,
            Base::Text(_) => "a generated scenario",
        }
    }

    /// The scenario it runs, validated.
    pub fn scenario(&self) -> Result<(Scenario, String), ReproductionError> {
        let fail = |reason: String| ReproductionError {
            experiment: self.name.clone(),
            reason,
        };
        let base = match &self.base {
            Base::Preset(name) => presets::find(name)
                .map(|p| p.toml)
                .ok_or_else(|| fail(format!("no preset is called {name}")))?,
            Base::Text(text) => text.as_str(),
        };
        let mut all = vec![Override::new("name", self.name.as_str())];
        all.extend(self.overrides.iter().cloned());
        let text = overrides::apply(base, &all).map_err(|e| fail(e.to_string()))?;
        let scenario =
            Scenario::from_toml(&text, &self.name, &self.name).map_err(|e| fail(e.to_string()))?;
        Ok((scenario, text))
    }

    /// Runs it: its outcome, or when the run diverges, where. A scenario
    /// that does not load is an error.
    pub fn run(&self) -> Result<Result<Outcome, Divergence>, ReproductionError> {
        let (scenario, toml) = self.scenario()?;
        let mut trace = Trace::new(scenario.followers.iter().map(|f| f.offset).collect());
        let result = Simulation::of(&scenario, self.continuous).and_then(|s| s.run(&mut trace));
        Ok(match result {
            Ok(summary) => Ok(Outcome {
                experiment: self.clone(),
                scenario,
                toml,
                summary,
                trace,
            }),
            Err(e) => Err(Divergence {
                t: match &e {
                    RunError::NonFinite { t, .. } | RunError::Diverged { t, .. } => Some(*t),
                    _ => None,
                },
                reason: e.to_string(),
                trace,
            }),
        })
    }
}

/// Why the reproduction could not run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("experiment {experiment}: {reason}")]
pub struct ReproductionError {
    /// The experiment's name.
    pub experiment: String,
    /// What went wrong.
    pub reason: String,
}

/// A run that stopped early.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// When, s (`None` when it did not diverge but failed otherwise).
    pub t: Option<f64>,
    /// The run's message.
    pub reason: String,
    /// Its rows up to then.
    pub trace: Trace,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// What was run.
    pub experiment: Experiment,
    /// Its scenario, validated.
    pub scenario: Scenario,
    /// The scenario file as run.
    pub toml: String,
    /// Its summary (`summary.json`).
    pub summary: Summary,
    /// Its output rows as the claims measure them.
    pub trace: Trace,
}

/// Every run, by name, in catalogue order.
#[derive(Debug, Clone)]
pub struct Outcomes(pub Vec<(String, Result<Outcome, Divergence>)>);

impl Outcomes {
    /// The run called `name`, finished or diverged.
    pub fn result(&self, name: &str) -> Result<&Result<Outcome, Divergence>, ReproductionError> {
        self.0
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, r)| r)
            .ok_or_else(|| ReproductionError {
                experiment: name.to_owned(),
                reason: "not in the catalogue".to_owned(),
            })
    }

    /// The run called `name`, which must have finished.
    pub fn get(&self, name: &str) -> Result<&Outcome, ReproductionError> {
        self.result(name)?.as_ref().map_err(|d| ReproductionError {
            experiment: name.to_owned(),
            reason: d.reason.clone(),
        })
    }
}

/// Runs `experiments` on `workers` threads; the outcomes in catalogue order,
/// or the first error.
pub fn run_all(experiments: &[Experiment], workers: usize) -> Result<Outcomes, ReproductionError> {
    let next = AtomicUsize::new(0);
    type Done = Result<Result<Outcome, Divergence>, ReproductionError>;
    let done: Mutex<Vec<Option<Done>>> = Mutex::new(vec![None; experiments.len()]);
    std::thread::scope(|scope| {
        for _ in 0..workers.clamp(1, experiments.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(e) = experiments.get(k) else { break };
                    let result = e.run();
                    if let Ok(mut d) = done.lock() {
                        d[k] = Some(result);
                    }
                }
            });
        }
    });
    let done = done.into_inner().unwrap_or_default();
    let mut out = Vec::with_capacity(experiments.len());
    for (e, r) in experiments.iter().zip(done) {
        let r = r.unwrap_or_else(|| {
            Err(ReproductionError {
                experiment: e.name.clone(),
                reason: "its worker stopped".to_owned(),
            })
        })?;
        out.push((e.name.clone(), r));
    }
    Ok(Outcomes(out))
}

fn floats(values: &[f64]) -> Value {
    Value::Array(values.iter().map(|&x| Value::Float(x)).collect())
}

fn links(edges: &[[i64; 2]]) -> Value {
    Value::Array(
        edges
            .iter()
            .map(|e| Value::Array(e.iter().map(|&i| Value::Integer(i)).collect()))
            .collect(),
    )
}

/// Every follower of a three-follower preset on `controller`.
fn controllers(controller: &str) -> Vec<Override> {
    (1..=3)
        .map(|i| Override::new(&format!("follower.{i}.controller"), controller))
        .collect()
}

/// The paper's triangle with one more link, 1–3: every follower still hears
/// the leader through follower 1 when follower 2 is gone.
fn with_link_1_3() -> Override {
    Override::new("topology.edges", links(&[[1, 2], [2, 3], [1, 3]]))
}

/// Per-follower `Ξ` gains (1/s) of the heterogeneous estimator.
pub const MIXED_XI: [f64; 3] = [0.2, 1.0, 5.0];

/// The shunting parameters `(A, B, D)` the controller ablation varies; the
/// first is the paper's default.
pub const SHUNTING: [(f64, f64, f64); 4] = [
    (1.0, 1.0, 1.0),
    (5.0, 1.0, 1.0),
    (1.0, 5.0, 5.0),
    (1.0, 0.2, 0.2),
];

/// The path lengths of the graph-cost ablation.
pub const PATHS: [usize; 3] = [3, 10, 30];

/// The agents' periods of the graph-cost ablation, s: 10 Hz, and 1 kHz.
pub const PERIODS: [f64; 2] = [0.1, 0.001];

/// The message loss rates of the graph-cost ablation.
pub const LOSSES: [f64; 2] = [0.0, 0.2];

/// When follower 2 fails in the fault-tolerance runs, s.
pub const FAILURE_AT: f64 = 30.0;

/// The name of a shunting run.
pub fn shunting_name((a, b, d): (f64, f64, f64)) -> String {
    format!("shunting-a{a}-b{b}-d{d}")
}

/// The name of a path run: `n` followers, agents every `period` (s) losing
/// `loss` of their messages, or the continuous-time loop (`period` `None`).
pub fn path_name(n: usize, period: Option<f64>, loss: f64) -> String {
    match period {
        None => format!("path-{n}-continuous"),
        Some(p) => format!("path-{n}-{}hz-loss{loss}", (1.0 / p).round()),
    }
}

/// A path of `n` followers in a column 1 m apart behind a leader driving
/// straight at 1 m/s, as agents every `period` (s); every follower starts at
/// its formation point with the same wrong estimate, 2√2 m off, and the
/// paper's `Ξ = I`. Gentle gains keep the held commands tame at 10 Hz
/// (docs/method.md §9): the estimate, which does not depend on the followers'
/// motion, is what is measured.
pub fn path_scenario(n: usize, period: f64, loss: f64) -> String {
    let dt = period.min(0.01);
    format!(
        r#"duration = 30.0
dt = {dt:?}
sample = 0.1

[reference]
pose = [0.0, 0.0, 0.0]
v = "1.0"
omega = "0.0"

[leader]
pose = [0.0, 0.0, 0.0]
controller = "bioinspired"
gains = [0.5, 1.6, 2.0]

[estimator]
mode = "distributed"

[swarm]
followers = {n}
shape = "line"
spacing = 1.0
topology = "path"
estimate = [-2.0, 2.0, 0.0]
controller = "bioinspired"
gains = [1.0, 1.0, 1.0]

[network]
period = {period:?}
loss = {loss:?}
seed = 1
"#
    )
}

/// The catalogue: every run the report cites, in the order it cites them.
pub fn catalogue() -> Vec<Experiment> {
    let mut all = vec![
        Experiment::preset("leader-tracking", "paper-leader-tracking", vec![]),
        Experiment::preset("formation", "paper-formation", vec![]),
        Experiment::preset(
            "formation-backstepping",
            "paper-formation",
            controllers("backstepping"),
        ),
        Experiment::preset(
            "formation-path-heading",
            "paper-formation",
            vec![Override::new("formation.heading", "path")],
        ),
    ];
    for abd in SHUNTING.into_iter().skip(1) {
        all.push(Experiment::preset(
            &shunting_name(abd),
            "paper-formation",
            vec![
                Override::new("shunting.a", abd.0),
                Override::new("shunting.b", abd.1),
                Override::new("shunting.d", abd.2),
            ],
        ));
    }
    let global = "paper-comparison-global";
    let distributed = "paper-comparison-distributed";
    all.extend([
        Experiment::preset("comparison-global-backstepping", global, vec![]),
        Experiment::preset("comparison-distributed-bioinspired", distributed, vec![]),
        Experiment::preset(
            "comparison-global-bioinspired",
            distributed,
            vec![Override::new("estimator.mode", "global")],
        ),
        Experiment::preset(
            "comparison-distributed-backstepping",
            global,
            vec![Override::new("estimator.mode", "distributed")],
        ),
        Experiment::preset(
            "comparison-distributed-link-1-3",
            distributed,
            vec![with_link_1_3()],
        ),
    ]);
    let mixed: Vec<Override> = MIXED_XI
        .iter()
        .enumerate()
        .map(|(i, &x)| Override::new(&format!("follower.{}.xi", i + 1), floats(&[x; 3])))
        .collect();
    all.push(Experiment::preset(
        "comparison-mixed-xi",
        distributed,
        mixed.clone(),
    ));
    let mut mixed_link = mixed;
    mixed_link.push(with_link_1_3());
    all.push(Experiment::preset(
        "comparison-mixed-xi-link-1-3",
        distributed,
        mixed_link,
    ));
    for period in PERIODS {
        for n in PATHS {
            for loss in LOSSES {
                all.push(Experiment {
                    name: path_name(n, Some(period), loss),
                    base: Base::Text(path_scenario(n, period, loss)),
                    overrides: vec![],
                    continuous: false,
                });
            }
        }
    }
    let longest = PATHS[PATHS.len() - 1];
    all.push(Experiment {
        name: path_name(longest, None, 0.0),
        base: Base::Text(path_scenario(longest, PERIODS[0], 0.0)),
        overrides: vec![],
        continuous: true,
    });
    let failure = Value::Array(vec![Value::Table(
        [
            ("robot".to_owned(), Value::Integer(2)),
            ("at".to_owned(), Value::Float(FAILURE_AT)),
        ]
        .into_iter()
        .collect(),
    )]);
    let fails = || {
        vec![
            Override::new("duration", 120.0),
            Override::new("network.failures", failure.clone()),
        ]
    };
    all.push(Experiment::preset(
        "failure-path",
        "paper-formation-10hz",
        fails(),
    ));
    let mut linked = fails();
    linked.push(with_link_1_3());
    all.push(Experiment::preset(
        "failure-link-1-3",
        "paper-formation-10hz",
        linked,
    ));
    all
}
