//! What an agent believes (docs/method.md §16.1): a message is taken only if
//! it could be true, whatever the network.
//!
//! A decoded message (the codec already refuses bytes of the wrong length,
//! unknown kinds and flags, and non-finite numbers) is refused, and counted
//! by its [`Refusal`], when
//!
//! - it names another sender than the key it came on ([`Refusal::WrongSender`]);
//! - its stamp `s` is outside the agent's window at its clock `t`:
//!   `s < t − timeout` is [`Refusal::Stale`] — a source last heard that long
//!   ago would be stale anyway — and `s > t + ahead` is [`Refusal::Future`],
//!   with `ahead` = 0 at a tick (everything handed to a tick was sent before
//!   it) and one control period between ticks (a neighbour that ticked on
//!   the next pose before this agent has);
//! - its sequence number (for poses and references: its stamp) does not move
//!   forward from the last taken of that sender ([`Refusal::Replayed`]);
//! - it is a pose, a reference or an end that does not come from the world
//!   the team started with ([`Refusal::NotFromWorld`]);
//! - it is an end stamped before the run's duration ([`Refusal::EarlyEnd`]).
//!
//! In a simulated run on a sound network nothing is refused but messages
//! overtaken by later ones (a jittered latency reorders them), which were
//! ignored before as they are now.

use serde::{Deserialize, Serialize};

/// Why a decoded message was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// Its payload names another robot, or a kind that is not sent on its key.
    WrongSender,
    /// Stamped more than the staleness timeout before the agent's clock.
    Stale,
    /// Stamped ahead of the agent's clock by more than it allows.
    Future,
    /// Its sequence number (or stamp) is not newer than the last one taken from
    /// its sender.
    Replayed,
    /// A pose, reference or end from another session than the world's.
    NotFromWorld,
    /// An end stamped before the run's duration.
    EarlyEnd,
}

/// Refused messages, counted by reason.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Refusals {
    /// [`Refusal::WrongSender`]
    pub wrong_sender: u64,
    /// [`Refusal::Stale`]
    pub stale: u64,
    /// [`Refusal::Future`]
    pub future: u64,
    /// [`Refusal::Replayed`]
    pub replayed: u64,
    /// [`Refusal::NotFromWorld`]
    pub not_from_world: u64,
    /// [`Refusal::EarlyEnd`]
    pub early_end: u64,
}

impl Refusals {
    /// Counts one refusal.
    pub fn count(&mut self, why: Refusal) {
        let n = match why {
            Refusal::WrongSender => &mut self.wrong_sender,
            Refusal::Stale => &mut self.stale,
            Refusal::Future => &mut self.future,
            Refusal::Replayed => &mut self.replayed,
            Refusal::NotFromWorld => &mut self.not_from_world,
            Refusal::EarlyEnd => &mut self.early_end,
        };
        *n += 1;
    }

    /// Counts `result`'s refusal, if it is one, and passes it on.
    pub fn note<T>(&mut self, result: Result<T, Refusal>) -> Result<T, Refusal> {
        if let Err(why) = result {
            self.count(why);
        }
        result
    }

    /// Every refusal counted.
    pub fn total(&self) -> u64 {
        self.wrong_sender
            + self.stale
            + self.future
            + self.replayed
            + self.not_from_world
            + self.early_end
    }

    /// Both counts added.
    pub fn add(&mut self, other: &Refusals) {
        self.wrong_sender += other.wrong_sender;
        self.stale += other.stale;
        self.future += other.future;
        self.replayed += other.replayed;
        self.not_from_world += other.not_from_world;
        self.early_end += other.early_end;
    }
}

/// The stamps an agent takes at its clock `now`: from `now − timeout` to
/// `now + ahead`.
///
/// ```
/// use formation::agent::plausibility::{Refusal, window};
/// assert_eq!(window(0.9, 1.0, 0.1, 0.0), Ok(()));
/// assert_eq!(window(0.85, 1.0, 0.1, 0.0), Err(Refusal::Stale));
/// assert_eq!(window(1.01, 1.0, 0.1, 0.0), Err(Refusal::Future));
/// assert_eq!(window(1.01, 1.0, 0.1, 0.02), Ok(()));
/// ```
pub fn window(stamp: f64, now: f64, timeout: f64, ahead: f64) -> Result<(), Refusal> {
    if stamp.is_nan() || stamp > now + ahead {
        Err(Refusal::Future)
    } else if stamp < now - timeout {
        Err(Refusal::Stale)
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_reason_has_its_own_count() {
        let mut r = Refusals::default();
        for (k, why) in [
            Refusal::WrongSender,
            Refusal::Stale,
            Refusal::Future,
            Refusal::Replayed,
            Refusal::NotFromWorld,
            Refusal::EarlyEnd,
        ]
        .into_iter()
        .enumerate()
        {
            for _ in 0..=k {
                r.count(why);
            }
        }
        let counts = [
            r.wrong_sender,
            r.stale,
            r.future,
            r.replayed,
            r.not_from_world,
            r.early_end,
        ];
        assert_eq!(counts, [1, 2, 3, 4, 5, 6]);
        assert_eq!(r.total(), 21);
        let mut twice = r;
        twice.add(&r);
        assert_eq!(twice.total(), 42);
        assert_eq!(r.note(Ok::<_, Refusal>(3)), Ok(3));
        assert_eq!(r.note::<()>(Err(Refusal::Stale)), Err(Refusal::Stale));
        assert_eq!((r.stale, r.total()), (3, 22));
    }

    #[test]
    fn the_window_is_closed_at_both_ends_and_refuses_nan() {
        assert_eq!(window(0.9, 1.0, 0.1, 0.0), Ok(()));
        assert_eq!(window(1.0, 1.0, 0.1, 0.0), Ok(()));
        assert_eq!(window(f64::NAN, 1.0, 0.1, 0.0), Err(Refusal::Future));
        assert_eq!(window(-1e300, 1.0, 0.1, 0.0), Err(Refusal::Stale));
        assert_eq!(window(1e300, 1.0, 0.1, 1.0), Err(Refusal::Future));
    }
}
