//! What an agent senses around it: the surroundings messages of its key
//! (`surroundings/<robot>`), held until the tick they are for.
//!
//! With a `[safety]` section the world publishes, at each tick `t`, every
//! robot's surroundings stamped `t` — the poses of the robots it senses,
//! docs/method.md §14 — just before its pose of `t`, so they are normally in
//! when the pose makes the agent tick. [`Surroundings::at`] gives the agent's
//! filter, at a tick at `now`:
//!
//! - the surroundings stamped `now`, if they have arrived (*fresh*);
//! - else the latest earlier ones it has received — normally those of the
//!   previous tick — and the tick is counted as *stale*
//!   ([`SurroundingsStats::stale_ticks`], with the first such tick). The robots
//!   around it were near there a period ago, whereas an empty list would let
//!   the filter steer into them; a deployment is the simulation bit for bit
//!   only up to the first stale tick;
//! - an empty list before any has arrived (stale too).
//!
//! Surroundings stamped later than the tick wait for their own tick; at most
//! [`HELD`] wait, and when more arrive the farthest in the future is dropped
//! (so that bogus far-future stamps cannot crowd out the next tick's).
//! Received bytes are checked: those that do not decode, are of another kind
//! or name another robot are *malformed*; surroundings stamped before 0, or
//! not later than those a tick already used (a duplicate, or one overtaken by
//! later ones), are *refused*. Both are dropped and counted.

use formation::agent::message::{Message, SurroundingsMessage};
use formation::model::unicycle::Pose;
use std::collections::VecDeque;

/// The most surroundings waiting for their tick.
pub const HELD: usize = 8;

/// Why received bytes were dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dropped {
    /// They do not decode, are not surroundings, or name another robot.
    Malformed,
    /// Their stamp is negative, or not later than that of the surroundings a
    /// tick already used.
    Refused,
}

/// What the agent did with its surroundings over the run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SurroundingsStats {
    /// Surroundings accepted.
    pub received: u64,
    /// Byte strings dropped as [`Dropped::Malformed`].
    pub malformed: u64,
    /// Surroundings dropped as [`Dropped::Refused`].
    pub refused: u64,
    /// Ticks without surroundings stamped at the tick.
    pub stale_ticks: u64,
    /// The first such tick, s.
    pub first_stale_at: Option<f64>,
}

/// One robot's surroundings: those waiting for their tick, and those the last
/// tick used.
#[derive(Debug, Clone)]
pub struct Surroundings {
    robot: u16,
    /// By increasing stamp, all later than `used_stamp`.
    held: VecDeque<SurroundingsMessage>,
    used: Vec<Pose>,
    used_stamp: f64,
    stats: SurroundingsStats,
}

impl Surroundings {
    /// The surroundings of robot `robot` (team number), none heard yet.
    pub fn new(robot: usize) -> Self {
        Self {
            robot: u16::try_from(robot).unwrap_or(u16::MAX),
            held: VecDeque::with_capacity(HELD + 1),
            used: Vec::new(),
            used_stamp: f64::NEG_INFINITY,
            stats: SurroundingsStats::default(),
        }
    }

    /// Takes bytes received on the robot's surroundings key: kept for their
    /// tick, or dropped (and counted) for the reason returned.
    pub fn take(&mut self, bytes: &[u8]) -> Result<(), Dropped> {
        let m = match Message::decode(bytes) {
            Ok(Message::Surroundings(m)) if m.robot == self.robot => m,
            _ => {
                self.stats.malformed += 1;
                return Err(Dropped::Malformed);
            }
        };
        // Decoded stamps are finite.
        if m.stamp < 0.0 || m.stamp <= self.used_stamp {
            self.stats.refused += 1;
            return Err(Dropped::Refused);
        }
        self.stats.received += 1;
        let at = self.held.partition_point(|h| h.stamp < m.stamp);
        match self.held.get_mut(at) {
            // The same tick again: the later message wins.
            Some(h) if h.stamp == m.stamp => *h = m,
            _ => {
                self.held.insert(at, m);
                if self.held.len() > HELD {
                    self.held.pop_back();
                }
            }
        }
        Ok(())
    }

    /// The poses to filter against at a tick at `now` (see the module's
    /// documentation); counts the tick as stale unless they are stamped `now`.
    pub fn at(&mut self, now: f64) -> &[Pose] {
        let due = self.held.partition_point(|h| h.stamp <= now);
        // The latest due replaces those used; earlier ones are overtaken.
        if let Some(mut latest) = self.held.drain(..due).next_back() {
            std::mem::swap(&mut self.used, &mut latest.poses);
            self.used_stamp = latest.stamp;
        }
        if self.used_stamp != now {
            self.stats.stale_ticks += 1;
            self.stats.first_stale_at.get_or_insert(now);
        }
        &self.used
    }

    /// What it did so far.
    pub fn stats(&self) -> &SurroundingsStats {
        &self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bytes(robot: u16, stamp: f64, xs: &[f64]) -> Vec<u8> {
        let mut out = Vec::new();
        Message::Surroundings(SurroundingsMessage {
            robot,
            stamp,
            poses: xs.iter().map(|&x| Pose::new(x, 0.0, 0.0)).collect(),
        })
        .encode(&mut out);
        out
    }

    fn xs(poses: &[Pose]) -> Vec<f64> {
        poses.iter().map(|p| p.x).collect()
    }

    #[test]
    fn a_tick_uses_the_surroundings_of_its_stamp() {
        let mut s = Surroundings::new(2);
        assert_eq!(s.take(&bytes(2, 0.0, &[1.0, 2.0])), Ok(()));
        assert_eq!(xs(s.at(0.0)), [1.0, 2.0]);
        // The next tick's arrive, then one further ahead (a late tick).
        s.take(&bytes(2, 0.02, &[3.0])).unwrap();
        s.take(&bytes(2, 0.04, &[4.0])).unwrap();
        assert_eq!(xs(s.at(0.02)), [3.0]);
        assert_eq!(xs(s.at(0.04)), [4.0]);
        let stats = s.stats();
        assert_eq!((stats.received, stats.stale_ticks), (3, 0));
        assert_eq!(stats.first_stale_at, None);
    }

    #[test]
    fn without_fresh_surroundings_a_tick_uses_the_latest_and_is_counted() {
        let mut s = Surroundings::new(1);
        // None yet: nothing to filter against.
        assert!(s.at(0.0).is_empty());
        s.take(&bytes(1, 0.02, &[5.0])).unwrap();
        assert_eq!(xs(s.at(0.02)), [5.0]);
        // Those of 0.04 are lost.
        assert_eq!(xs(s.at(0.04)), [5.0]);
        // Those of 0.06 and 0.08 arrive before the tick at 0.08: the latest due.
        s.take(&bytes(1, 0.06, &[6.0])).unwrap();
        s.take(&bytes(1, 0.08, &[8.0])).unwrap();
        assert_eq!(xs(s.at(0.08)), [8.0]);
        let stats = s.stats();
        assert_eq!((stats.stale_ticks, stats.first_stale_at), (2, Some(0.0)));
        // Those of 0.06, overtaken, come again: refused.
        assert_eq!(s.take(&bytes(1, 0.06, &[6.0])), Err(Dropped::Refused));
        assert_eq!(s.take(&bytes(1, 0.08, &[8.0])), Err(Dropped::Refused));
    }

    #[test]
    fn wrong_robots_garbage_and_implausible_stamps_are_dropped() {
        let mut s = Surroundings::new(3);
        assert_eq!(s.take(&bytes(2, 0.0, &[1.0])), Err(Dropped::Malformed));
        assert_eq!(s.take(b"garbage"), Err(Dropped::Malformed));
        let mut nan = bytes(3, 0.0, &[1.0]);
        nan[16..24].copy_from_slice(&f64::NAN.to_le_bytes());
        assert_eq!(s.take(&nan), Err(Dropped::Malformed));
        let mut pose = Vec::new();
        Message::End { stamp: 0.0 }.encode(&mut pose);
        assert_eq!(s.take(&pose), Err(Dropped::Malformed));
        assert_eq!(s.take(&bytes(3, -0.02, &[1.0])), Err(Dropped::Refused));
        // Bogus far-future stamps wait, but do not crowd out the next tick's.
        for k in 0..2 * HELD {
            s.take(&bytes(3, 1e9 + k as f64, &[9.0])).unwrap();
        }
        s.take(&bytes(3, 0.0, &[1.0])).unwrap();
        assert_eq!(xs(s.at(0.0)), [1.0]);
        let stats = s.stats();
        assert_eq!(
            (stats.malformed, stats.refused, stats.stale_ticks),
            (4, 1, 0)
        );
    }

    #[test]
    fn the_same_stamp_again_replaces_the_first() {
        let mut s = Surroundings::new(0);
        s.take(&bytes(0, 0.5, &[1.0])).unwrap();
        s.take(&bytes(0, 0.5, &[2.0])).unwrap();
        assert_eq!(xs(s.at(0.5)), [2.0]);
    }
}
