//! The simulation driver: integrates a scenario's closed loop step by step,
//! feeds the metrics and streams output rows to a [`Recorder`] (docs/method.md §8, §10).
//! Memory stays constant whatever the duration.

use crate::dynamics::bodies::Bodies;
use crate::dynamics::closed_loop::{ClosedLoop, FollowerParams, Information, Snapshot};
use crate::dynamics::integrator::{Integrator, Method};
use crate::dynamics::layout;
use crate::estimation::estimator::TeamEstimator;
use crate::metrics::{Metrics, Summary};
use crate::model::robot::Robot;
use crate::scenario::{Mode, Scenario};
use crate::sim::sampled::SampledLoop;
use crate::sim::system::{RunError, System};
use std::time::Instant;

/// Receives the output rows `k = 0, m, 2m, …, N`.
pub trait Recorder {
    /// Records one output row: the step and its total formation error `E`
    /// (docs/method.md §10; 0 without followers).
    fn record(&mut self, snapshot: &Snapshot, formation_error: f64) -> std::io::Result<()>;
}

/// A recorder that keeps nothing.
pub struct Discard;

impl Recorder for Discard {
    fn record(&mut self, _: &Snapshot, _: f64) -> std::io::Result<()> {
        Ok(())
    }
}

/// A scenario ready to run: the closed loop and its initial state. The
/// integrator's and the metrics' buffers are allocated when the run starts (once:
/// a step allocates nothing), so that a caller can drop its scenario first.
pub struct Simulation {
    name: String,
    duration: f64,
    dt: f64,
    steps: usize,
    sample_every: usize,
    system: Box<dyn System>,
    method: Method,
    state: Vec<f64>,
    offsets: Vec<[f64; 2]>,
    settle: f64,
}

impl Simulation {
    /// The continuous-time closed loop of `scenario` (docs/method.md §8), even when it has a
    /// `[network]` section.
    pub fn new(scenario: &Scenario) -> Result<Self, RunError> {
        let n = scenario.followers.len();
        let information = match (scenario.estimator.mode, n) {
            (_, 0) | (Mode::Global, _) => Information::Global,
            (Mode::Distributed, _) => {
                let graph = scenario.graph.clone().ok_or(RunError::MissingGraph)?;
                if graph.followers() != n {
                    return Err(RunError::MissingGraph);
                }
                Information::Distributed(Box::new(TeamEstimator::new(
                    graph,
                    scenario.xi(),
                    scenario.estimator.speed,
                )))
            }
        };
        let params = scenario
            .followers
            .iter()
            .map(|f| FollowerParams {
                offset: f.offset,
                controller: f.controller,
            })
            .collect();
        let system = ClosedLoop::new(
            Box::new(scenario.reference.clone()),
            scenario.leader.controller,
            scenario.shunting,
            params,
            information,
            scenario.heading,
            Bodies::new(scenario.bodies(), scenario.dt),
        );
        Self::with_system(scenario, Box::new(system))
    }

    /// The run of `scenario` as it asks: sampled-data agents over its simulated
    /// network when it has a `[network]` section (unless `continuous`), the
    /// continuous-time closed loop otherwise.
    pub fn of(scenario: &Scenario, continuous: bool) -> Result<Self, RunError> {
        match &scenario.network {
            Some(network) if !continuous => {
                let system = SampledLoop::new(scenario, network)?;
                Self::with_system(scenario, Box::new(system))
            }
            _ => Self::new(scenario),
        }
    }

    /// A run of `scenario`'s time grid, metrics and initial state with any
    /// `system` — such as a deployment's world, whose agents run elsewhere.
    pub fn with_system(scenario: &Scenario, system: Box<dyn System>) -> Result<Self, RunError> {
        check_time_grid(scenario)?;
        Ok(Self {
            name: scenario.name.clone(),
            duration: scenario.duration,
            dt: scenario.dt,
            steps: scenario.steps(),
            sample_every: scenario.sample_every(),
            system,
            method: scenario.integrator,
            state: initial_state(scenario),
            offsets: scenario.followers.iter().map(|f| f.offset).collect(),
            settle: scenario.settle,
        })
    }

    /// Number of steps `N`.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Runs all `N` steps, streaming output rows to `recorder`; returns the summary.
    pub fn run(mut self, recorder: &mut dyn Recorder) -> Result<Summary, RunError> {
        let started = Instant::now();
        let global = self.system.is_global();
        let len = self.state.len();
        let mut integrator = Integrator::new(self.method, len);
        let mut k1 = vec![0.0; len];
        let offsets = std::mem::take(&mut self.offsets);
        let mut metrics = Metrics::new(offsets, self.dt, self.settle);
        for k in 0..=self.steps {
            let t = k as f64 * self.dt;
            self.system.begin_step(k, t, &mut self.state);
            self.system.evaluate(t, &self.state, &mut k1);
            self.check_finite(k, t)?;
            let snapshot = Snapshot {
                step: k,
                t,
                state: &self.state,
                commands: self.system.commands(),
                global,
            };
            metrics.record(&snapshot);
            // Every state can be finite while the formation error overflows (a
            // team that diverged to 1e154 m): stop rather than summarize ∞.
            if !metrics.formation_error().is_finite() {
                return Err(RunError::NonFinite {
                    robot: "the followers' formation".to_owned(),
                    quantity: "E".to_owned(),
                    t,
                    step: k,
                });
            }
            if k % self.sample_every == 0 {
                metrics.record_sample(&snapshot);
                recorder
                    .record(&snapshot, metrics.formation_error())
                    .map_err(RunError::Output)?;
            }
            if k < self.steps {
                let system = &mut self.system;
                integrator.complete_step(
                    |t, y, dy| system.evaluate(t, y, dy),
                    t,
                    self.dt,
                    &mut self.state,
                    &mut k1,
                );
            }
        }
        let wall = started.elapsed().as_secs_f64();
        let last = Snapshot {
            step: self.steps,
            t: self.steps as f64 * self.dt,
            state: &self.state,
            commands: self.system.commands(),
            global,
        };
        let mut summary = metrics.summary(&last, &self.name, self.duration, global, wall);
        self.system.annotate(&mut summary);
        Ok(summary)
    }

    fn check_finite(&self, step: usize, t: f64) -> Result<(), RunError> {
        let fail = |robot: Robot, quantity: &str| RunError::NonFinite {
            robot: robot.to_string(),
            quantity: quantity.to_owned(),
            t,
            step,
        };
        let c = self.system.commands();
        let twists = [(Robot::Reference, c.reference), (Robot::Leader, c.leader)]
            .into_iter()
            .chain(
                c.followers
                    .iter()
                    .enumerate()
                    .map(|(i, &tw)| (Robot::Follower(i), tw)),
            );
        for (robot, twist) in twists {
            if !twist.v.is_finite() {
                return Err(fail(robot, "command v"));
            }
            if !twist.omega.is_finite() {
                return Err(fail(robot, "command omega"));
            }
        }
        if let Some(index) = self.state.iter().position(|x| !x.is_finite()) {
            let (robot, quantity) = layout::describe(index, c.followers.len());
            return Err(fail(robot, quantity));
        }
        Ok(())
    }
}

/// Rejects a time grid that cannot be stepped (a scenario built by hand rather
/// than loaded).
fn check_time_grid(scenario: &Scenario) -> Result<(), RunError> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    let ok = positive(scenario.dt)
        && positive(scenario.sample)
        && positive(scenario.duration)
        && scenario.sample_every() >= 1;
    if ok { Ok(()) } else { Err(RunError::TimeGrid) }
}

/// The state at `t = 0` (layout of [`layout`]): initial poses and estimates,
/// filter states 0.
pub(crate) fn initial_state(scenario: &Scenario) -> Vec<f64> {
    use crate::dynamics::layout::*;
    let n = scenario.followers.len();
    let mut state = vec![0.0; len(n)];
    let r = scenario.reference.pose;
    let l = scenario.leader.pose;
    state[REFERENCE..REFERENCE + 3].copy_from_slice(&[r.x, r.y, r.theta]);
    state[LEADER..LEADER + 3].copy_from_slice(&[l.x, l.y, l.theta]);
    for (i, f) in scenario.followers.iter().enumerate() {
        let e = f.estimate;
        for (c, value) in [
            (X, f.pose.x),
            (Y, f.pose.y),
            (THETA, f.pose.theta),
            (ESTIMATE, e.pose.x),
            (YHAT, e.pose.y),
            (THETAHAT, e.pose.theta),
            (VHAT, e.speed),
        ] {
            state[at(n, c, i)] = value;
        }
    }
    state
}
