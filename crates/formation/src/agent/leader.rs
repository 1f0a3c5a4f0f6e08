//! The leader's sampled-data agent (docs/method.md §9; paper eqs. 13, 27–31).
//!
//! Every control period `P` the leader is handed its own sensed pose `ξ_0` and
//! the reference robot's pose and velocities `(v_r, ω_r)`; it computes its
//! tracking errors against the reference (docs/method.md §3), its command `(v_0, ω_0)` by
//! its controller (docs/method.md §3), steps its shunting filters exactly over the period
//! for the inputs held over it, and broadcasts `(ξ_0, ξ̇_0, v_0)` with
//! `ξ̇_0 = (v_0 cos θ_0, v_0 sin θ_0, ω_0)` (docs/method.md §6) for the command within its
//! body's limits (docs/method.md §1.1), the velocity it expects to move at. It
//! receives nothing.

use super::message::{LeaderMessage, Message};
use super::recovery::Recovery;
use super::safety::SafetyStage;
use crate::control::law::Tracking;
use crate::control::rejoin::rejoin;
use crate::control::safety::filter::SafetyFilter;
use crate::control::shunting::Shunting;
use crate::control::tracking::{Controller, FilterState};
use crate::estimation::estimator::LeaderState;
use crate::model::arc::advanced;
use crate::model::body::Body;
use crate::model::unicycle::{Heading, Pose, Twist, kinematics};

/// The leader's agent: its controller, its filter states and its message
/// counter.
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderAgent {
    controller: Controller,
    shunting: Shunting,
    /// Its body, whose static limits it expects its command to be held to.
    body: Body,
    /// Control period `P`, s.
    period: f64,
    /// `(s_x, s_θ)` at the last tick (the ones its command used).
    filter: FilterState,
    /// `(s_x, s_θ)` for the next tick, starting at 0 (docs/method.md §4).
    next_filter: FilterState,
    /// The command of the last tick within its body's limits: the velocity it
    /// has moved at since.
    command: Twist,
    seq: u32,
    /// Its safety filter, if the team has one.
    safety: Option<SafetyStage>,
    /// The team's recovery from cuts, if on: the leader tracks the reference
    /// through its rejoin point.
    recovery: Option<Recovery>,
}

impl LeaderAgent {
    /// A leader with its controller (docs/method.md §3), the shunting parameters
    /// (docs/method.md §4), its body (docs/method.md §1.1) and its control period
    /// `P` (s, > 0).
    pub fn new(controller: Controller, shunting: Shunting, body: Body, period: f64) -> Self {
        Self {
            controller,
            shunting,
            body,
            period,
            filter: FilterState::default(),
            next_filter: FilterState::default(),
            command: Twist::default(),
            seq: 0,
            safety: None,
            recovery: None,
        }
    }

    /// The agent with the team's recovery from cuts (docs/method.md §15): it
    /// then tracks the reference through its rejoin point
    /// ([`crate::control::rejoin`]), so that it closes a gap a cut left at a
    /// speed the period allows.
    pub fn with_recovery(mut self, recovery: Option<Recovery>) -> Self {
        self.recovery = recovery;
        self
    }

    /// The agent with the team's safety filter (docs/method.md §14) on its
    /// command (see [`FollowerAgent::with_safety`](super::FollowerAgent::with_safety)).
    pub fn with_safety(mut self, filter: Option<SafetyFilter>) -> Self {
        self.safety = filter.map(SafetyStage::new);
        self
    }

    /// Its safety stage, if it has one.
    pub fn safety(&self) -> Option<&SafetyStage> {
        self.safety.as_ref()
    }

    /// One control tick at `now` with its sensed pose and the reference robot's
    /// pose and `(v_r, ω_r)`: returns its controller's command `(v_0, ω_0)` to
    /// hold until the next tick, steps the filters over the period, and writes
    /// its broadcast `LeaderState::new(pose, command within its limits)` into
    /// `out`.
    pub fn tick(
        &mut self,
        now: f64,
        pose: Pose,
        reference: Pose,
        reference_twist: Twist,
        surroundings: &[Pose],
        out: &mut Vec<u8>,
    ) -> Twist {
        // Errors and command for the middle of the period the command is held
        // over (see the follower's tick): its pose ahead by its last command, the
        // reference's by its velocities, half a period.
        let half = 0.5 * self.period;
        let ahead = |p: Pose, twist: Twist| advanced(p, kinematics(&p, twist), half);
        let (pose_mid, reference_mid) =
            (ahead(pose, self.command), ahead(reference, reference_twist));
        let tracking = Tracking::leader(
            &pose_mid,
            Heading::of(pose_mid.theta),
            &reference_mid,
            Heading::of(reference_mid.theta),
            reference_twist,
        );
        let tracking = match self.recovery {
            Some(_) => rejoin(tracking, &self.controller, self.period),
            None => tracking,
        };
        let filter_mid =
            tracking.advance_filters(&self.controller, &self.shunting, self.next_filter, half);
        let demand = tracking
            .command(&self.controller, filter_mid, &self.shunting)
            .twist;
        let demand = match &mut self.safety {
            Some(stage) => stage.apply(&pose, demand, &self.body, surroundings),
            None => demand,
        };
        let command = self.body.limit(demand);
        self.command = command;
        self.filter = self.next_filter;
        self.next_filter =
            tracking.advance_filters(&self.controller, &self.shunting, self.filter, self.period);
        self.seq = self.seq.wrapping_add(1);
        Message::Leader(LeaderMessage {
            seq: self.seq,
            stamp: now,
            state: LeaderState::new(pose, command),
        })
        .encode(out);
        demand
    }

    /// `(s_x, s_θ)` at the last tick: the filter states its command used (0
    /// before the first tick). The states advanced to the next tick stay
    /// internal.
    pub fn filter(&self) -> FilterState {
        self.filter
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::tracking::{Gains, TrackingError};

    const G: Gains = Gains {
        k1: 0.5,
        k2: 1.6,
        k3: 2.0,
    };

    /// The command is the controller's for the errors in the middle of the
    /// period it is held over (its pose ahead by the command held since the last
    /// tick, the reference by its velocities, half a period, by Euler), with the
    /// filters advanced half a period by those errors; the filters then advance
    /// a whole period with the same errors; the broadcast carries the sensed
    /// pose and the command within the body's turn-rate cap, which is also what
    /// the next tick predicts its pose by.
    #[test]
    fn command_filters_and_broadcast_are_the_controllers() {
        // The last asks for more than the ±25 rad/s the body may turn at.
        let fast = Controller::Backstepping(Gains { k2: 100.0, ..G });
        for controller in [
            Controller::Bioinspired(G),
            Controller::Backstepping(G),
            Controller::OpenLoop,
            fast,
        ] {
            let shunting = Shunting::new(1.0, 2.0, 0.5).unwrap_or_default();
            let period = 0.02;
            let half = 0.5 * period;
            let ahead = |p: Pose, twist: Twist| {
                let r = kinematics(&p, twist);
                Pose::new(p.x + half * r.x, p.y + half * r.y, p.theta + half * r.theta)
            };
            let step = |f: FilterState, e: &TrackingError, dt: f64| match controller {
                Controller::Bioinspired(g) => FilterState {
                    x: shunting.step(f.x, g.k1 * e.x, dt),
                    theta: shunting.step(f.theta, g.k2 * e.theta, dt),
                },
                _ => f,
            };
            let limit = 25.0;
            let body = Body {
                max_turn_rate: Some(limit),
                ..Body::UNICYCLE
            };
            let mut leader = LeaderAgent::new(controller, shunting, body, period);
            let mut out = Vec::new();
            let mut previous: Option<(FilterState, TrackingError)> = None;
            // The command held since the last tick (none before the first).
            let mut last = Twist::default();
            let mut clamped = 0;
            for k in 0..50u32 {
                let t = f64::from(k) * period;
                let pose = Pose::new(2.0 - t, 2.5 + 0.5 * t, 0.6 - t);
                let reference = Pose::new(0.5 + 3.0 * t, 1.0, 0.8);
                let twist = Twist {
                    v: 3.0,
                    omega: 0.1 * t,
                };
                let command = leader.tick(t, pose, reference, twist, &[], &mut out);
                let filter = leader.filter();
                let error = TrackingError::between(&ahead(pose, last), &ahead(reference, twist));
                let direct = controller
                    .control(&error, twist, step(filter, &error, half), &shunting)
                    .twist;
                assert_eq!(command, direct, "t = {t}");
                // A unicycle capped in ω alone: the command scaled to the cap
                // is (v·25/|ω|, ±25).
                let within = if direct.omega.abs() > limit {
                    let s = limit / direct.omega.abs();
                    Twist {
                        v: s * direct.v,
                        omega: s * direct.omega,
                    }
                } else {
                    direct
                };
                assert!((within.omega.abs() - direct.omega.abs().min(limit)).abs() < 1e-12);
                clamped += usize::from(direct.omega.abs() > limit);
                // The filters advanced exactly over the last period for the
                // mid-period errors of the last tick.
                match (controller, previous) {
                    (Controller::Bioinspired(_), Some((f, e))) => {
                        assert_eq!(filter, step(f, &e, period));
                        assert!(filter.x != 0.0 && filter.theta != 0.0);
                    }
                    _ => assert_eq!(filter, FilterState::default()),
                }
                previous = Some((filter, error));
                last = within;
                if controller == Controller::OpenLoop {
                    assert_eq!(command, twist);
                }
                let expected = Message::Leader(LeaderMessage {
                    seq: k + 1,
                    stamp: t,
                    state: LeaderState::new(pose, within),
                });
                assert_eq!(Message::decode(&out), Ok(expected));
            }
            assert_eq!(clamped > 0, controller == fast, "{controller:?}: {clamped}");
        }
    }
}
