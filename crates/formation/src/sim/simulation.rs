//! The simulation driver: integrates a scenario's closed loop step by step,
//! feeds the metrics and streams output rows to a [`Recorder`] (docs/method.md §8, §10).
//! Memory stays constant whatever the duration.

use crate::dynamics::bodies::Bodies;
use crate::dynamics::closed_loop::{ClosedLoop, Commands, FollowerParams, Information, Snapshot};
use crate::dynamics::integrator::{Integrator, Method};
use crate::dynamics::layout;
use crate::dynamics::safety::TeamSafety;
use crate::estimation::estimator::TeamEstimator;
use crate::metrics::recovery::Recoveries;
use crate::metrics::{Metrics, Summary};
use crate::model::robot::Robot;
use crate::model::unicycle::Twist;
use crate::scenario::{Mode, Scenario};
use crate::sim::sampled::SampledLoop;
use crate::sim::system::{
    HEADING_BOUND, POSITION_BOUND, RunError, SPEED_BOUND, System, TURN_RATE_BOUND,
};
use crate::team::parallel::{self, PerChunk, for_each_chunk};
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
    /// The network's faults, whose recoveries the metrics measure.
    faults: Vec<(f64, f64)>,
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
            Bodies::new(scenario.bodies().copied().collect(), scenario.dt),
            scenario.safety_filter().map(|f| TeamSafety::new(f, n + 1)),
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
                let mut run = Self::with_system(scenario, Box::new(system))?;
                run.faults = network.faults.intervals().collect();
                Ok(run)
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
            faults: Vec::new(),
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
        let moving = self.system.moving(len);
        let mut integrator = Integrator::new(self.method, moving);
        let mut k1 = vec![0.0; len];
        let mut divergence = Divergence::new(self.system.commands().followers.len());
        let offsets = std::mem::take(&mut self.offsets);
        let recoveries = Recoveries::new(std::mem::take(&mut self.faults));
        let mut metrics = Metrics::new(offsets, self.dt, self.settle).with_recoveries(recoveries);
        for k in 0..=self.steps {
            let t = k as f64 * self.dt;
            self.system.begin_step(k, t, &mut self.state);
            self.system.evaluate(t, &self.state, &mut k1);
            divergence.check(&self.state, self.system.commands(), t, k)?;
            let snapshot = Snapshot {
                step: k,
                t,
                state: &self.state,
                commands: self.system.commands(),
                global,
            };
            metrics.record(&snapshot);
            // Positions within their bound keep E finite; should it overflow
            // all the same, stop rather than summarize ∞.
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
                    &mut self.state[..moving],
                    &mut k1[..moving],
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
}

/// A quantity's bound on its magnitude, and its unit.
type Bound = (f64, &'static str);

const POSITION: Bound = (POSITION_BOUND, "m");
const HEADING: Bound = (HEADING_BOUND, "rad");
const SPEED: Bound = (SPEED_BOUND, "m/s");
const TURN_RATE: Bound = (TURN_RATE_BOUND, "rad/s");
/// Filter states need no bound but finiteness: the shunting model keeps them
/// within `[−D, B]`, and one that an integrator blew up drives the command it
/// feeds (`k1·s_x`, `k2·s_θ`) past [`SPEED`] or [`TURN_RATE`].
const FILTER: Bound = (f64::MAX, "");

/// The bounds of a robot's slot (the reference robot's: the first three).
const ROBOT_BOUNDS: [Bound; 5] = [POSITION, POSITION, HEADING, FILTER, FILTER];

/// The bounds of a follower's columns, in the order of [`layout`].
const FOLLOWER_BOUNDS: [Bound; layout::COMPONENTS] = [
    POSITION, POSITION, HEADING, FILTER, FILTER, POSITION, POSITION, HEADING, SPEED,
];

/// Whether `x` is within `bound`: finite, and `|x| ≤ bound`. One comparison,
/// false for NaN and ±∞ as for a finite `x` beyond the bound, so the scan for
/// divergence costs what a scan for non-finite values did.
#[inline]
fn within(x: f64, bound: f64) -> bool {
    x.abs() <= bound
}

/// Per chunk of followers: the first of them whose command is beyond its
/// bounds, and, per column of the state, the first whose component is.
#[derive(Debug, Clone, Copy, Default)]
struct FirstOut {
    command: Option<usize>,
    columns: [Option<usize>; layout::COMPONENTS],
}

/// The divergence check with its scratch, one [`FirstOut`] per chunk of
/// followers (allocated once).
struct Divergence {
    partials: Vec<FirstOut>,
}

impl Divergence {
    /// The check of a team of `n` followers.
    fn new(n: usize) -> Self {
        Self {
            partials: vec![FirstOut::default(); parallel::chunks(n)],
        }
    }

    /// Stops a run that diverged (docs/method.md §8): the first command,
    /// then the first state component, that is not finite
    /// ([`RunError::NonFinite`]) or beyond its bound ([`RunError::Diverged`]).
    /// One pass over the commands and the state, the followers' over chunks
    /// in parallel for a large team; the first in order is reported however
    /// the chunks ran.
    fn check(
        &mut self,
        state: &[f64],
        commands: &Commands,
        t: f64,
        step: usize,
    ) -> Result<(), RunError> {
        let fail = |robot: Robot, quantity: &str, value: f64, (bound, unit): Bound| {
            let (robot, quantity) = (robot.to_string(), quantity.to_owned());
            if value.is_finite() {
                RunError::Diverged {
                    robot,
                    quantity,
                    value,
                    bound,
                    unit,
                    t,
                    step,
                }
            } else {
                RunError::NonFinite {
                    robot,
                    quantity,
                    t,
                    step,
                }
            }
        };
        let command = |robot: Robot, twist: Twist| {
            if !within(twist.v, SPEED_BOUND) {
                return Err(fail(robot, "command v", twist.v, SPEED));
            }
            if !within(twist.omega, TURN_RATE_BOUND) {
                return Err(fail(robot, "command omega", twist.omega, TURN_RATE));
            }
            Ok(())
        };
        command(Robot::Reference, commands.reference)?;
        command(Robot::Leader, commands.leader)?;
        let n = commands.followers.len();
        let (twists, columns) = (&commands.followers, layout::columns(state, n));
        for_each_chunk(
            PerChunk(&mut self.partials),
            n,
            parallel::worth_it(n),
            &|robots, out: PerChunk<FirstOut>| {
                let beyond =
                    |tw: &Twist| !(within(tw.v, SPEED_BOUND) && within(tw.omega, TURN_RATE_BOUND));
                out.0[0] = FirstOut {
                    command: twists[robots.clone()]
                        .iter()
                        .position(beyond)
                        .map(|k| robots.start + k),
                    columns: std::array::from_fn(|c| {
                        let bound = FOLLOWER_BOUNDS[c].0;
                        columns[c][robots.clone()]
                            .iter()
                            .position(|&x| !within(x, bound))
                            .map(|k| robots.start + k)
                    }),
                };
            },
        );
        if let Some(i) = self.partials.iter().find_map(|p| p.command) {
            return command(Robot::Follower(i), twists[i]);
        }
        let at_index = |index: usize, bound: Bound| {
            let (robot, quantity) = layout::describe(index, n);
            fail(robot, quantity, state[index], bound)
        };
        let robots = [
            (layout::REFERENCE, &ROBOT_BOUNDS[..3]),
            (layout::LEADER, &ROBOT_BOUNDS[..]),
        ];
        for (first, bounds) in robots {
            for (c, &bound) in bounds.iter().enumerate() {
                if !within(state[first + c], bound.0) {
                    return Err(at_index(first + c, bound));
                }
            }
        }
        for (c, &bound) in FOLLOWER_BOUNDS.iter().enumerate() {
            if let Some(i) = self.partials.iter().find_map(|p| p.columns[c]) {
                return Err(at_index(layout::at(n, c, i), bound));
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::unicycle::Twist;

    /// A team of 2 at rest at the origin.
    fn at_rest() -> (Vec<f64>, Commands) {
        let commands = Commands {
            followers: vec![Twist::default(); 2],
            ..Commands::default()
        };
        (vec![0.0; layout::len(2)], commands)
    }

    /// The check of [`at_rest`] with `value` in state slot `index`.
    fn check_slot(index: usize, value: f64) -> Result<(), RunError> {
        let (mut state, commands) = at_rest();
        state[index] = value;
        Divergence::new(commands.followers.len()).check(&state, &commands, 1.5, 1500)
    }

    /// A Diverged error's robot, quantity, value, bound and unit.
    fn diverged(r: Result<(), RunError>) -> (String, String, f64, f64, &'static str) {
        match r {
            Err(RunError::Diverged {
                robot,
                quantity,
                value,
                bound,
                unit,
                t,
                step,
            }) => {
                assert_eq!((t, step), (1.5, 1500));
                (robot, quantity, value, bound, unit)
            }
            other => panic!("expected Diverged, got {other:?}"),
        }
    }

    #[test]
    fn a_value_at_its_bound_passes_and_the_next_float_above_diverges() {
        use layout::*;
        let n = 2;
        let cases = [
            (at(n, X, 1), "follower 2", "x", POSITION_BOUND, "m"),
            (
                at(n, YHAT, 0),
                "follower 1",
                "estimate y_hat",
                POSITION_BOUND,
                "m",
            ),
            (LEADER + 2, "the leader", "theta", HEADING_BOUND, "rad"),
            (
                REFERENCE + 1,
                "the reference robot",
                "y",
                POSITION_BOUND,
                "m",
            ),
            (
                at(n, THETAHAT, 1),
                "follower 2",
                "estimate theta_hat",
                HEADING_BOUND,
                "rad",
            ),
            (
                at(n, VHAT, 0),
                "follower 1",
                "estimate v_hat",
                SPEED_BOUND,
                "m/s",
            ),
        ];
        for (index, robot, quantity, bound, unit) in cases {
            for sign in [1.0, -1.0] {
                assert!(
                    check_slot(index, sign * bound).is_ok(),
                    "{quantity} at {bound}"
                );
                let above = sign * bound.next_up();
                assert_eq!(
                    diverged(check_slot(index, above)),
                    (robot.to_owned(), quantity.to_owned(), above, bound, unit)
                );
            }
        }
    }

    #[test]
    fn a_command_at_its_bound_passes_and_the_next_float_above_diverges() {
        let check = |robot: usize, v: f64, omega: f64| {
            let (state, mut commands) = at_rest();
            commands.followers[robot] = Twist { v, omega };
            Divergence::new(commands.followers.len()).check(&state, &commands, 1.5, 1500)
        };
        assert!(check(1, SPEED_BOUND, -TURN_RATE_BOUND).is_ok());
        let v = -SPEED_BOUND.next_up();
        assert_eq!(
            diverged(check(1, v, 0.0)),
            (
                "follower 2".to_owned(),
                "command v".to_owned(),
                v,
                SPEED_BOUND,
                "m/s"
            )
        );
        let omega = TURN_RATE_BOUND.next_up();
        assert_eq!(
            diverged(check(0, 0.0, omega)),
            (
                "follower 1".to_owned(),
                "command omega".to_owned(),
                omega,
                TURN_RATE_BOUND,
                "rad/s"
            )
        );
    }

    /// A team of many chunks: the first out of bounds in the check's order
    /// (commands before the state, the state column by column) is the one
    /// reported, whichever chunk holds it.
    #[test]
    fn the_first_in_order_is_reported_across_chunks() {
        use layout::*;
        let n = 5 * parallel::CHUNK + 3;
        let commands = || Commands {
            followers: vec![Twist::default(); n],
            ..Commands::default()
        };
        let mut state = vec![0.0; len(n)];
        // θ̂ out early, x out late: x's column comes first.
        state[at(n, THETAHAT, 3)] = f64::NAN;
        state[at(n, X, 4 * parallel::CHUNK + 1)] = 2.0 * POSITION_BOUND;
        state[at(n, X, 4 * parallel::CHUNK + 2)] = f64::NAN;
        let mut check = Divergence::new(n);
        let (robot, quantity, ..) = diverged(check.check(&state, &commands(), 1.5, 1500));
        assert_eq!((robot.as_str(), quantity.as_str()), ("follower 4098", "x"));
        // A command out of bounds in a later chunk comes before any state.
        let mut c = commands();
        c.followers[3 * parallel::CHUNK] = Twist {
            v: 0.0,
            omega: f64::INFINITY,
        };
        c.followers[3 * parallel::CHUNK + 5].v = 2.0 * SPEED_BOUND;
        let Err(RunError::NonFinite {
            robot, quantity, ..
        }) = check.check(&state, &c, 1.5, 1500)
        else {
            panic!("expected NonFinite");
        };
        assert_eq!(
            (robot.as_str(), quantity.as_str()),
            ("follower 3073", "command omega")
        );
        // Within bounds everywhere: no error, with the same scratch.
        assert!(
            check
                .check(&vec![0.0; len(n)], &commands(), 1.5, 1500)
                .is_ok()
        );
    }

    /// Filter states are only checked for finiteness; anything not finite is
    /// `NonFinite`, which also says the run diverged.
    #[test]
    fn filters_need_only_be_finite_and_non_finite_values_diverge_too() {
        let (state, commands) = at_rest();
        assert!(
            Divergence::new(commands.followers.len())
                .check(&state, &commands, 1.5, 1500)
                .is_ok()
        );
        let filter = layout::at(2, layout::SX, 1);
        assert!(check_slot(filter, 1e300).is_ok());
        assert!(check_slot(layout::LEADER + 4, -f64::MAX).is_ok());
        for (index, value, quantity) in [
            (filter, f64::INFINITY, "filter s_x"),
            (layout::at(2, layout::X, 0), f64::NAN, "x"),
            (
                layout::at(2, layout::VHAT, 1),
                f64::NEG_INFINITY,
                "estimate v_hat",
            ),
        ] {
            let e = check_slot(index, value).unwrap_err();
            assert!(
                matches!(&e, RunError::NonFinite { quantity: q, .. } if q == quantity),
                "{e:?}"
            );
            let message = e.to_string();
            assert!(message.starts_with("the run diverged: "), "{message}");
            assert!(
                message.contains("is not finite at t = 1.5 s (step 1500)"),
                "{message}"
            );
        }
    }

    #[test]
    fn the_message_names_the_robot_the_quantity_the_value_the_bound_and_the_time() {
        let e = check_slot(layout::at(2, layout::X, 1), 1.2e6).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the run diverged: x of follower 2 is 1.2e6 m (beyond ±1e6 m) at t = 1.5 s (step 1500)"
        );
    }
}
