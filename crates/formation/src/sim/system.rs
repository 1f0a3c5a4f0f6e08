//! What the run loop steps, and why a run stops early (docs/method.md §8,
//! §9): the [`System`] trait, which the continuous closed loop and the
//! sampled-data agents with their plant both implement, [`RunError`], and the
//! bounds past which a run has diverged.

use crate::dynamics::closed_loop::{ClosedLoop, Commands};
use crate::metrics::Summary;
use crate::metrics::summary::{LimitsSummary, SafetySummary};
use std::fmt;

/// What the run loop steps: the state's rate, the commands of the last
/// evaluation, and what happens at the start of each step.
///
/// The continuous closed loop ([`ClosedLoop`]) and the sampled-data agents with
/// their plant ([`crate::sim::sampled::SampledLoop`]) both implement it, so both share
/// one run loop, one set of metrics and one output format.
pub trait System {
    /// Called at the start of step `step` (time `t`), before its first evaluation;
    /// may update the state (sampled-data agents tick here and mirror their
    /// internal states into it).
    fn begin_step(&mut self, step: usize, t: f64, state: &mut [f64]);

    /// The rate `dy = f(t, y)`; keeps the commands for [`commands`](Self::commands).
    fn evaluate(&mut self, t: f64, y: &[f64], dy: &mut [f64]);

    /// How much of a state of `len` slots moves: the rate of every slot from
    /// it on is zero, so [`evaluate`](Self::evaluate) may leave it unwritten,
    /// and the run loop integrates only the slots before it (a slot of zero
    /// rate stays as it is). All of it unless a system says otherwise.
    fn moving(&self, len: usize) -> usize {
        len
    }

    /// The commands of the last evaluation.
    fn commands(&self) -> &Commands;

    /// Whether followers use the leader's true state (agents never do).
    fn is_global(&self) -> bool {
        false
    }

    /// Adds what this system knows to the finished run's summary.
    fn annotate(&self, summary: &mut Summary);
}

impl System for ClosedLoop {
    fn begin_step(&mut self, _: usize, _: f64, _: &mut [f64]) {
        ClosedLoop::begin_step(self);
    }

    fn evaluate(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        ClosedLoop::evaluate(self, t, y, dy);
    }

    fn commands(&self) -> &Commands {
        ClosedLoop::commands(self)
    }

    fn is_global(&self) -> bool {
        ClosedLoop::is_global(self)
    }

    fn annotate(&self, summary: &mut Summary) {
        summary.limits = LimitsSummary::of(self.bodies());
        summary.safety = self.safety().map(SafetySummary::of);
    }
}

/// Largest magnitude of a position — any robot's `x`, `y` and any follower's
/// estimate `x̂`, `ŷ` of the leader's — in a run that has not diverged, m.
///
/// 1000 km: the paper's runs stay within about 1 km, a robot at 3 m/s needs
/// 90 hours of simulated time to get this far, and `f64` still resolves 1e-10 m
/// there. A larger magnitude stops the run with [`RunError::Diverged`]; the bound
/// itself does not.
pub const POSITION_BOUND: f64 = 1e6;

/// Largest magnitude of a heading — any robot's `θ` and any follower's estimate
/// `θ̂` — in a run that has not diverged, rad.
///
/// Headings are unwrapped (they grow by 2π a turn), so the bound is far above
/// [`POSITION_BOUND`]: 1.6e8 turns, 32 years of simulated time at 1 rad/s, while
/// `f64` still resolves 1e-7 rad there (so `wrap(θ)` still means something).
pub const HEADING_BOUND: f64 = 1e9;

/// Largest magnitude of a speed — any robot's command `v` (the reference
/// robot's `v_r(t)` included) and any follower's estimate `v̂` — in a run that
/// has not diverged, m/s.
pub const SPEED_BOUND: f64 = 1e6;

/// Largest magnitude of a turn rate — any robot's command `ω` (the reference
/// robot's `ω_r(t)` included) — in a run that has not diverged, rad/s. The
/// paper's gains ask for at most about 200 rad/s, right after a large initial
/// error.
pub const TURN_RATE_BOUND: f64 = 1e6;

/// Why a run stopped early.
#[derive(Debug)]
pub enum RunError {
    /// A state component or command became NaN or infinite: the run diverged
    /// (or, like `v = "ln(t)"` at `t = 0`, never had a finite value).
    NonFinite {
        /// "the reference robot", "the leader", "follower N" or "the followers' formation".
        robot: String,
        /// The quantity, such as `theta` or `command v`.
        quantity: String,
        /// `t_k` where it was found, s.
        t: f64,
        /// `k`.
        step: usize,
    },
    /// A state component or command is finite but beyond its bound
    /// ([`POSITION_BOUND`], [`HEADING_BOUND`], [`SPEED_BOUND`],
    /// [`TURN_RATE_BOUND`]): the run diverged.
    Diverged {
        /// "the reference robot", "the leader" or "follower N".
        robot: String,
        /// The quantity, such as `x` or `command omega`.
        quantity: String,
        /// Its value.
        value: f64,
        /// The bound its magnitude went beyond.
        bound: f64,
        /// The unit of both: `m`, `rad`, `m/s` or `rad/s`.
        unit: &'static str,
        /// `t_k` where it was found, s.
        t: f64,
        /// `k`.
        step: usize,
    },
    /// The recorder failed.
    Output(std::io::Error),
    /// A distributed scenario without a communication graph over all its
    /// followers (one built by hand rather than loaded).
    MissingGraph,
    /// A time grid that cannot be stepped: `dt`, `sample` or `duration` not
    /// positive and finite, or `sample` shorter than `dt` (a scenario built by
    /// hand rather than loaded).
    TimeGrid,
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::NonFinite {
                robot,
                quantity,
                t,
                step,
            } => write!(
                f,
                "the run diverged: {quantity} of {robot} is not finite at t = {t} s (step {step})"
            ),
            RunError::Diverged {
                robot,
                quantity,
                value,
                bound,
                unit,
                t,
                step,
            } => write!(
                f,
                "the run diverged: {quantity} of {robot} is {value:e} {unit} (beyond ±{bound:e} {unit}) at t = {t} s (step {step})"
            ),
            RunError::Output(e) => write!(f, "cannot write the output: {e}"),
            RunError::TimeGrid => write!(
                f,
                "the time grid needs positive finite dt, sample and duration, with dt <= sample"
            ),
            RunError::MissingGraph => write!(
                f,
                "distributed mode needs a communication graph over every follower"
            ),
        }
    }
}

impl std::error::Error for RunError {}
