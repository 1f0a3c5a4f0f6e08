//! The team's bodies (docs/method.md §1.3, §8): every robot's [`Body`], the
//! velocity it moves at, and what its limits did over the run.
//!
//! The closed loop and the sampled-data plant (and so the deployed world) hand
//! each robot's command to [`Bodies::actuate`] and move the robot at the
//! velocity it returns. Bodies are stepped once per integration step, at its
//! first evaluation (after [`Bodies::begin_step`]), with that evaluation's
//! command; the velocity found is held over the step. The other evaluations of
//! the step (RK4's stages) move a body with a state at its held velocity and a
//! body without one at its limited command.
//!
//! Robots are indexed by their team number: 0 the leader, `i + 1` follower `i`.

use crate::model::actuator::Actuation;
use crate::model::body::Body;
use crate::model::unicycle::Twist;
use crate::team::parallel::Split;

/// What one robot's body did over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyRecord {
    /// Steps during which a limit acted.
    pub saturated_steps: u64,
    /// Largest `|ω_R|, |ω_L|`, rad/s.
    pub max_wheel_speed: f64,
    /// Largest `|τ_R|, |τ_L|`, N·m.
    pub max_torque: f64,
    /// Largest `|v|` it moved at, m/s.
    pub max_speed: f64,
    /// Largest `|ω|` it moved at, rad/s.
    pub max_turn_rate: f64,
}

/// Every robot's body, state and record.
#[derive(Debug, Clone)]
pub struct Bodies {
    bodies: Vec<Body>,
    /// The velocity each robot moves at (its body's state), starting at rest.
    states: Vec<Twist>,
    records: Vec<BodyRecord>,
    /// The integration step, s.
    dt: f64,
    /// Whether the next evaluation is the first of a step.
    first: bool,
    steps: u64,
    ideal: bool,
}

impl Bodies {
    /// The bodies of a team, by team number, stepped every `dt` (s).
    pub fn new(bodies: Vec<Body>, dt: f64) -> Self {
        let n = bodies.len();
        Self {
            ideal: bodies.iter().all(Body::is_ideal),
            bodies,
            states: vec![Twist::default(); n],
            records: vec![BodyRecord::default(); n],
            dt,
            first: false,
            steps: 0,
        }
    }

    /// Whether every robot is the ideal unicycle: then every robot moves at its
    /// command, and nothing needs to call [`actuate`](Self::actuate).
    pub fn is_ideal(&self) -> bool {
        self.ideal
    }

    /// The body of robot `k`.
    pub fn body(&self, k: usize) -> &Body {
        &self.bodies[k]
    }

    /// The next evaluation is the first of a step.
    pub fn begin_step(&mut self) {
        self.first = true;
        self.steps += 1;
    }

    /// The evaluation is over.
    pub fn end_evaluation(&mut self) {
        self.first = false;
    }

    /// The velocity robot `k` moves at under `command`; at the first evaluation
    /// of a step, its body steps and `out` receives what it did.
    #[inline]
    pub fn actuate(&mut self, k: usize, command: Twist, out: &mut Actuation) -> Twist {
        self.robots(0).actuate(k, command, out)
    }

    /// The bodies of robots `first…`, as a view that chunks of robots can
    /// split between them and actuate in parallel ([`TeamBodies::actuate`]).
    pub fn robots(&mut self, first: usize) -> TeamBodies<'_> {
        TeamBodies {
            bodies: &self.bodies[first..],
            states: &mut self.states[first..],
            records: &mut self.records[first..],
            dt: self.dt,
            first: self.first,
        }
    }

    /// Robot `k`'s record so far.
    pub fn record(&self, k: usize) -> &BodyRecord {
        &self.records[k]
    }

    /// The steps begun so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of robots.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// Whether there is no robot.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }
}

/// The bodies of a range of robots (indexed from the range's start), their
/// states and records, at one evaluation.
pub struct TeamBodies<'a> {
    bodies: &'a [Body],
    states: &'a mut [Twist],
    records: &'a mut [BodyRecord],
    dt: f64,
    first: bool,
}

impl TeamBodies<'_> {
    /// The velocity robot `k` of the range moves at under `command`; at the
    /// first evaluation of a step, its body steps and `out` receives what it
    /// did.
    #[inline]
    pub fn actuate(&mut self, k: usize, command: Twist, out: &mut Actuation) -> Twist {
        let body = &self.bodies[k];
        if self.first {
            let a = body.step(self.states[k], command, self.dt);
            self.states[k] = a.twist;
            let r = &mut self.records[k];
            r.saturated_steps += u64::from(a.saturated);
            r.max_wheel_speed = r
                .max_wheel_speed
                .max(a.wheels[0].abs().max(a.wheels[1].abs()));
            r.max_torque = r.max_torque.max(a.torques[0].abs().max(a.torques[1].abs()));
            r.max_speed = r.max_speed.max(a.twist.v.abs());
            r.max_turn_rate = r.max_turn_rate.max(a.twist.omega.abs());
            *out = a;
            a.twist
        } else if body.has_state() {
            self.states[k]
        } else {
            body.limit(command)
        }
    }
}

impl Split for TeamBodies<'_> {
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (bodies, other_bodies) = self.bodies.split_at(mid);
        let (states, other_states) = self.states.split_at_mut(mid);
        let (records, other_records) = self.records.split_at_mut(mid);
        (
            TeamBodies {
                bodies,
                states,
                records,
                dt: self.dt,
                first: self.first,
            },
            TeamBodies {
                bodies: other_bodies,
                states: other_states,
                records: other_records,
                dt: self.dt,
                first: self.first,
            },
        )
    }
}
