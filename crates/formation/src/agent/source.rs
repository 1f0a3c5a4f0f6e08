//! A follower agent's sources (docs/method.md §9): the neighbours and the
//! leader it hears, each with its newest message, whether it is fresh, and its
//! pose and rate brought from the message's stamp to the present along the arc
//! its rate describes.

use super::message::{FollowerMessage, LeaderMessage};
use super::plausibility::Refusal;
use crate::model::arc::{along_arc, turned};
use crate::model::unicycle::{Pose, PoseRate};

/// What the agent needs of a message: its sequence number, stamp, pose and rate.
pub(super) trait Broadcast: Copy {
    fn seq(&self) -> u32;
    fn stamp(&self) -> f64;
    fn pose(&self) -> Pose;
    fn rate(&self) -> PoseRate;
}

impl Broadcast for LeaderMessage {
    fn seq(&self) -> u32 {
        self.seq
    }
    fn stamp(&self) -> f64 {
        self.stamp
    }
    fn pose(&self) -> Pose {
        self.state.pose
    }
    fn rate(&self) -> PoseRate {
        self.state.rate
    }
}

impl Broadcast for FollowerMessage {
    fn seq(&self) -> u32 {
        self.seq
    }
    fn stamp(&self) -> f64 {
        self.stamp
    }
    fn pose(&self) -> Pose {
        self.estimate.pose
    }
    fn rate(&self) -> PoseRate {
        self.rate
    }
}

/// `seq` is newer than `last` in serial-number arithmetic (RFC 1982): less than
/// half the `u32` range ahead, so that the counter may wrap.
#[inline]
pub(super) fn is_newer(seq: u32, last: u32) -> bool {
    let ahead = seq.wrapping_sub(last);
    ahead != 0 && ahead < 1 << 31
}

/// What the agent keeps of one source: its newest message with the local time it
/// arrived, and, as of the last tick, whether it is fresh and its extrapolated
/// pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Source<M> {
    /// The newest message and the local time it arrived, s.
    pub(super) last: Option<(M, f64)>,
    /// Whether it was heard within the timeout at the last tick.
    pub(super) fresh: bool,
    /// Its pose brought to the last tick.
    pub(super) pose: Pose,
    /// Its rate brought to the last tick.
    pub(super) rate: PoseRate,
}

impl<M: Broadcast> Source<M> {
    pub(super) const fn unheard() -> Self {
        Self {
            last: None,
            fresh: false,
            pose: Pose::new(0.0, 0.0, 0.0),
            rate: PoseRate::new(0.0, 0.0, 0.0),
        }
    }

    /// Keeps `message` if it is newer (by `seq`) than the last one; refuses it
    /// as [`Refusal::Replayed`] otherwise.
    pub(super) fn offer(&mut self, message: M, now: f64) -> Result<(), Refusal> {
        if self
            .last
            .is_none_or(|(last, _)| is_newer(message.seq(), last.seq()))
        {
            self.last = Some((message, now));
            Ok(())
        } else {
            Err(Refusal::Replayed)
        }
    }

    /// Tick steps 1–2: freshness and the pose extrapolated to `now`. Returns
    /// whether the source went from fresh to stale.
    pub(super) fn refresh(&mut self, now: f64, timeout: f64) -> bool {
        let was_fresh = self.fresh;
        self.fresh = false;
        if let Some((m, heard_at)) = &self.last
            && now - heard_at <= timeout
        {
            self.fresh = true;
            let age = now - m.stamp();
            self.pose = along_arc(m.pose(), m.rate(), age);
            self.rate = turned(m.rate(), age);
        }
        was_fresh && !self.fresh
    }

    /// The last message, if the source is fresh.
    pub(super) fn fresh_message(&self) -> Option<&M> {
        self.last.as_ref().filter(|_| self.fresh).map(|(m, _)| m)
    }
}

/// One neighbour `j` with its weight `a_ij`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Neighbour {
    /// `j`, 0-based.
    pub(super) index: usize,
    /// `a_ij > 0`.
    pub(super) weight: f64,
    /// What it has heard of `j`.
    pub(super) source: Source<FollowerMessage>,
}
