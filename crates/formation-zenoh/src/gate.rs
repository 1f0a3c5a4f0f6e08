//! What an agent process lets in (docs/method.md §16.1): the library's checks
//! ([`formation::agent::plausibility`]) applied to what comes over Zenoh,
//! before the agent sees it.
//!
//! - **From the world** — its pose, the reference, the end: only with the
//!   attachment of the team's world ([`WorldId`]), else
//!   [`Refusal::NotFromWorld`]. A pose must name the agent's robot
//!   ([`Refusal::WrongSender`]); poses and references must be stamped later
//!   than the last one taken ([`Refusal::Replayed`]) and within the run,
//!   `[0, duration]` ([`Refusal::Stale`] before it, [`Refusal::Future`]
//!   after); an end is honoured only when stamped at the run's duration or
//!   later ([`Refusal::EarlyEnd`]) — the world announces it then.
//! - **From other agents**: a leader message only on the `leader` key, a
//!   follower message only on `est/<k>` with `k` its own id
//!   ([`Refusal::WrongSender`]); stamped later than the last one let in from
//!   that sender ([`Refusal::Replayed`]: an agent's messages go out in the
//!   order of its ticks, and Zenoh keeps a publisher's order), and at most
//!   one period ahead of the agent's clock, the stamp of its last pose (0
//!   before any), else [`Refusal::Future`]. The agent's own checks at its
//!   tick (stale, not newer) follow
//!   ([`formation::agent::FollowerAgent::receive`]). A replay is so refused
//!   before the transport would count it as a late message.
//!
//! Bytes that do not decode are not the gate's: they are counted as
//! malformed, as before.

use crate::deployment::Deployment;
use crate::world_id::WorldId;
use formation::agent::message::{Message, PoseMessage, ReferenceMessage};
use formation::agent::plausibility::{Refusal, Refusals};
use std::collections::BTreeMap;

/// One agent's gate.
#[derive(Debug, Clone)]
pub struct Gate {
    robot: usize,
    duration: f64,
    period: f64,
    world: Option<WorldId>,
    clock: Option<f64>,
    last_reference: Option<f64>,
    /// The stamp of the last message let in from each agent, by robot number.
    last_peer: BTreeMap<usize, f64>,
    refused: Refusals,
}

impl Gate {
    /// The gate of robot `robot`'s agent, in a run of `duration` s deployed as
    /// `deployment`; it knows no world yet.
    pub fn new(robot: usize, duration: f64, deployment: &Deployment) -> Self {
        Self {
            robot,
            duration,
            period: deployment.period,
            world: None,
            clock: None,
            last_reference: None,
            last_peer: BTreeMap::new(),
            refused: Refusals::default(),
        }
    }

    /// The world whose token was seen: the first becomes the team's. Returns
    /// whether `id` is the team's world.
    pub fn world(&mut self, id: WorldId) -> bool {
        *self.world.get_or_insert(id) == id
    }

    /// The team's world, once seen.
    pub fn team_world(&self) -> Option<WorldId> {
        self.world
    }

    /// A pose received on the agent's pose key with the attachment's world
    /// `from`: taken (it becomes the agent's clock), or refused and counted.
    pub fn pose(&mut self, m: PoseMessage, from: Option<WorldId>) -> Result<PoseMessage, Refusal> {
        let checked = self.is_the_world(from).and_then(|()| {
            if usize::from(m.robot) != self.robot {
                return Err(Refusal::WrongSender);
            }
            if self.clock.is_some_and(|c| m.stamp <= c) {
                return Err(Refusal::Replayed);
            }
            self.within_run(m.stamp)
        });
        self.refused.note(checked)?;
        self.clock = Some(m.stamp);
        Ok(m)
    }

    /// The agent's own clock reads `now` (an agent ticking on its own clock,
    /// not on the world's poses): peers stamped more than a period after it
    /// are from the future.
    pub fn clock(&mut self, now: f64) {
        self.clock = Some(now);
    }

    /// A reference received with the attachment's world `from`.
    pub fn reference(
        &mut self,
        m: ReferenceMessage,
        from: Option<WorldId>,
    ) -> Result<ReferenceMessage, Refusal> {
        let checked = self.is_the_world(from).and_then(|()| {
            if self.last_reference.is_some_and(|r| m.stamp <= r) {
                return Err(Refusal::Replayed);
            }
            self.within_run(m.stamp)
        });
        self.refused.note(checked)?;
        self.last_reference = Some(m.stamp);
        Ok(m)
    }

    /// An end stamped `stamp` received with the attachment's world `from`:
    /// `Ok` if the run is over.
    pub fn end(&mut self, stamp: f64, from: Option<WorldId>) -> Result<(), Refusal> {
        let checked = self.is_the_world(from).and_then(|()| {
            if stamp < self.duration - self.tolerance() {
                Err(Refusal::EarlyEnd)
            } else {
                Ok(())
            }
        });
        self.refused.note(checked)
    }

    /// Another agent's message received on a key ending in `key_robot` (`None`
    /// for the `leader` key): `Ok` if the agent may hold it for its tick.
    pub fn peer(&mut self, m: &Message, key_robot: Option<usize>) -> Result<(), Refusal> {
        let sender = match (m, key_robot) {
            (Message::Leader(_), None) => Ok(0),
            (Message::Follower(f), Some(k)) if usize::from(f.id) == k => Ok(k),
            _ => Err(Refusal::WrongSender),
        };
        let stamp = m.stamp();
        let checked = sender.and_then(|sender| {
            if self
                .last_peer
                .get(&sender)
                .is_some_and(|&last| stamp <= last)
            {
                Err(Refusal::Replayed)
            } else if stamp > self.clock.unwrap_or(0.0) + self.period + self.tolerance() {
                Err(Refusal::Future)
            } else {
                Ok(sender)
            }
        });
        let sender = self.refused.note(checked)?;
        self.last_peer.insert(sender, stamp);
        Ok(())
    }

    /// What it refused so far.
    pub fn refused(&self) -> &Refusals {
        &self.refused
    }

    fn is_the_world(&self, from: Option<WorldId>) -> Result<(), Refusal> {
        match (self.world, from) {
            (Some(w), Some(f)) if w == f => Ok(()),
            _ => Err(Refusal::NotFromWorld),
        }
    }

    fn within_run(&self, stamp: f64) -> Result<(), Refusal> {
        if stamp < 0.0 {
            Err(Refusal::Stale)
        } else if stamp > self.duration + self.tolerance() {
            Err(Refusal::Future)
        } else {
            Ok(())
        }
    }

    /// Rounding in stamps built as `k·P`, s.
    fn tolerance(&self) -> f64 {
        1e-6 * self.period
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::keys::Team;
    use formation::agent::message::{FollowerMessage, LeaderMessage};
    use formation::estimation::estimator::{LeaderEstimate, LeaderState};
    use formation::model::unicycle::{Pose, PoseRate};

    fn gate() -> (Gate, WorldId) {
        let d = Deployment {
            team: Team::new("t").unwrap(),
            period: 0.1,
            timeout: 0.5,
        };
        let mut g = Gate::new(2, 10.0, &d);
        let w = WorldId::from_key(&"01".repeat(16)).unwrap();
        assert!(g.world(w));
        (g, w)
    }

    fn pose(robot: u16, stamp: f64) -> PoseMessage {
        PoseMessage {
            robot,
            seq: 1,
            stamp,
            pose: Pose::new(1.0, 2.0, 0.0),
        }
    }

    #[test]
    fn poses_come_from_the_world_for_this_robot_forward_and_within_the_run() {
        let (mut g, w) = gate();
        let other = WorldId::from_key(&"02".repeat(16)).unwrap();
        assert!(!g.world(other), "a second world is not the team's");
        assert_eq!(
            g.pose(pose(2, 0.0), Some(other)),
            Err(Refusal::NotFromWorld)
        );
        assert_eq!(g.pose(pose(2, 0.0), None), Err(Refusal::NotFromWorld));
        assert_eq!(g.pose(pose(3, 0.0), Some(w)), Err(Refusal::WrongSender));
        assert_eq!(g.pose(pose(2, -0.1), Some(w)), Err(Refusal::Stale));
        assert_eq!(g.pose(pose(2, 10.5), Some(w)), Err(Refusal::Future));
        assert!(g.pose(pose(2, 0.0), Some(w)).is_ok());
        assert!(g.pose(pose(2, 0.1), Some(w)).is_ok());
        assert_eq!(g.pose(pose(2, 0.1), Some(w)), Err(Refusal::Replayed));
        assert_eq!(g.pose(pose(2, 0.05), Some(w)), Err(Refusal::Replayed));
        assert!(g.pose(pose(2, 10.0), Some(w)).is_ok());
        let r = g.refused();
        assert_eq!(
            (
                r.not_from_world,
                r.wrong_sender,
                r.stale,
                r.future,
                r.replayed
            ),
            (2, 1, 1, 1, 2)
        );
    }

    #[test]
    fn a_gate_that_knows_no_world_refuses_its_messages() {
        let d = Deployment {
            team: Team::new("t").unwrap(),
            period: 0.1,
            timeout: 0.5,
        };
        let mut g = Gate::new(0, 10.0, &d);
        let w = WorldId::from_key(&"01".repeat(16)).unwrap();
        assert_eq!(g.pose(pose(0, 0.0), Some(w)), Err(Refusal::NotFromWorld));
        assert_eq!(g.end(10.0, Some(w)), Err(Refusal::NotFromWorld));
        assert_eq!(g.team_world(), None);
    }

    #[test]
    fn an_end_counts_only_from_the_duration_on() {
        let (mut g, w) = gate();
        assert_eq!(g.end(1.0, Some(w)), Err(Refusal::EarlyEnd));
        assert_eq!(g.end(9.9, Some(w)), Err(Refusal::EarlyEnd));
        assert_eq!(g.end(10.0, None), Err(Refusal::NotFromWorld));
        // k·P rounding: 100 × 0.1 is not exactly 10.
        assert_eq!(g.end((0..100).map(|_| 0.1).sum(), Some(w)), Ok(()));
        assert_eq!(g.end(12.0, Some(w)), Ok(()));
        assert_eq!((g.refused().early_end, g.refused().total()), (2, 3));
    }

    #[test]
    fn references_move_forward() {
        let (mut g, w) = gate();
        let r = |stamp| ReferenceMessage {
            seq: 1,
            stamp,
            pose: Pose::default(),
            twist: Default::default(),
        };
        assert!(g.reference(r(0.5), Some(w)).is_ok());
        assert_eq!(g.reference(r(0.5), Some(w)), Err(Refusal::Replayed));
        assert_eq!(g.reference(r(0.6), None), Err(Refusal::NotFromWorld));
        assert_eq!(g.reference(r(11.0), Some(w)), Err(Refusal::Future));
    }

    #[test]
    fn peers_speak_on_their_own_keys_and_not_from_the_future() {
        let (mut g, w) = gate();
        let leader = |stamp| {
            Message::Leader(LeaderMessage {
                seq: 1,
                stamp,
                state: LeaderState::default(),
            })
        };
        let follower = |id, stamp| {
            Message::Follower(FollowerMessage {
                id,
                seq: 1,
                stamp,
                estimate: LeaderEstimate {
                    pose: Pose::default(),
                    speed: 0.0,
                },
                rate: PoseRate::default(),
                hops: 0,
            })
        };
        // Before any pose, the clock is 0: one period ahead is allowed.
        assert_eq!(g.peer(&leader(0.1), None), Ok(()));
        assert_eq!(g.peer(&leader(0.2), None), Err(Refusal::Future));
        assert_eq!(g.peer(&leader(0.0), Some(1)), Err(Refusal::WrongSender));
        assert_eq!(g.peer(&follower(1, 0.0), Some(1)), Ok(()));
        assert_eq!(
            g.peer(&follower(1, 0.0), Some(3)),
            Err(Refusal::WrongSender)
        );
        assert_eq!(g.peer(&follower(1, 0.0), None), Err(Refusal::WrongSender));
        g.pose(pose(2, 5.0), Some(w)).unwrap();
        assert_eq!(g.peer(&follower(3, 5.1), Some(3)), Ok(()));
        assert_eq!(g.peer(&follower(3, 5.3), Some(3)), Err(Refusal::Future));
        assert_eq!(
            g.peer(&Message::End { stamp: 0.0 }, None),
            Err(Refusal::WrongSender)
        );
        // Replays: not later than the last one let in from the same sender.
        assert_eq!(g.peer(&follower(3, 5.1), Some(3)), Err(Refusal::Replayed));
        assert_eq!(g.peer(&follower(3, 2.0), Some(3)), Err(Refusal::Replayed));
        assert_eq!(g.peer(&leader(0.1), None), Err(Refusal::Replayed));
        assert_eq!(g.peer(&follower(1, 5.0), Some(1)), Ok(()));
        let r = g.refused();
        assert_eq!((r.wrong_sender, r.future, r.replayed), (4, 2, 3));
    }
}
