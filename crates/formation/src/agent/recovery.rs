//! What an agent does about a cut (docs/method.md §15.3): the policy of
//! `[network] recovery`, and the bounded correction of a follower's estimate
//! once it hears the team again.
//!
//! With recovery on:
//!
//! - every agent tracks through its rejoin point
//!   ([`crate::control::rejoin`]), so that a robot left far behind by a cut
//!   closes the gap without the sampled-data oscillation of a far point;
//! - a follower that lost its path to the leader predicts the leader for
//!   [`hold`](Recovery::hold) seconds after its last tick with a path — as
//!   long as a cut-off leader keeps its last command before its body stops it —
//!   then takes the leader as stopped: its estimate stands still with `v̂ = 0`;
//! - a follower's estimate of the leader moves at most
//!   [`catch_up`](Recovery::catch_up) m/s faster than the speed it estimates
//!   the leader at, `‖(x̂̇_i, ŷ̇_i)‖ ≤ |v̂_i| + catch_up`, and turns at most
//!   `catch_up/‖o_i‖` rad/s faster than the mean rate it hears (so that the
//!   offset `o_i` swings its formation point at most `catch_up` m/s): after a
//!   cut, a follower that dead-reckoned — or stood still — closes the gap at a
//!   bounded speed, and a neighbour it pulls is pulled at a bounded speed too.
//!   Each follower bounds its own motion, and publishes it as it is, so the
//!   bounds do not add up along the graph. Near consensus the estimate moves at
//!   the leader's speed and the bounds are inactive.

use crate::model::unicycle::PoseRate;

/// `[network] recovery`: how agents recover from a cut.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recovery {
    /// The largest speed at which a follower's estimate is corrected towards
    /// what it hears, beyond the mean rate it hears, m/s, > 0.
    pub catch_up: f64,
    /// How long a follower without a path predicts the leader before it takes
    /// it as stopped, s, > 0: the robots' silence, after which a robot cut off
    /// from the network is held at zero speed.
    pub hold: f64,
}

/// The bounds on the motion of a follower's estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Caps {
    /// How much faster than `|v̂_i|` its position may move, m/s.
    margin: f64,
    /// How much faster than the mean rate heard its heading may turn, rad/s:
    /// `catch_up/‖o_i‖`, `+∞` for a zero offset.
    heading: f64,
}

impl Recovery {
    /// The caps of a follower with formation offset `offset` (m).
    pub(super) fn caps(&self, offset: [f64; 2]) -> Caps {
        let reach = offset[0].hypot(offset[1]);
        Caps {
            margin: self.catch_up,
            heading: if reach > 0.0 {
                self.catch_up / reach
            } else {
                f64::INFINITY
            },
        }
    }
}

impl Caps {
    /// A motion of the estimate over `dt` s (`dt = 1` for a rate) within the
    /// caps: `moved`, its position part scaled to at most `(|speed| +
    /// margin)·dt`, its heading part to within `heard·dt ± heading·dt`, where
    /// `speed` is `v̂_i` and `heard` the mean turn rate heard.
    pub(super) fn bound(&self, moved: PoseRate, speed: f64, heard: f64, dt: f64) -> PoseRate {
        let most = (speed.abs() + self.margin) * dt;
        let length = moved.x.hypot(moved.y);
        let scale = if length > most { most / length } else { 1.0 };
        let (low, high) = (
            heard * dt - self.heading * dt,
            heard * dt + self.heading * dt,
        );
        PoseRate::new(
            scale * moved.x,
            scale * moved.y,
            moved.theta.clamp(low, high),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motions_are_bounded_by_hand() {
        let r = Recovery {
            catch_up: 1.0,
            hold: 1.0,
        };
        // Offset 2 m: the heading turns at most 0.5 rad/s beyond what is heard.
        let caps = r.caps([0.0, -2.0]);
        // At v̂ = −2 m/s, over 0.1 s: at most (2 + 1)·0.1 = 0.3 m, 3-4-5.
        let c = caps.bound(PoseRate::new(3.0, 4.0, -0.2), -2.0, 0.1, 0.1);
        assert!((c.x - 0.18).abs() < 1e-15 && (c.y - 0.24).abs() < 1e-15);
        // Heard 0.1 rad/s: the turn within 0.01 ± 0.05 rad.
        assert!((c.theta + 0.04).abs() < 1e-15);
        let small = PoseRate::new(0.03, -0.04, 0.02);
        assert_eq!(caps.bound(small, 0.0, 0.1, 0.1), small);
        // A zero offset leaves the heading free.
        let free = r.caps([0.0, 0.0]);
        assert_eq!(
            free.bound(PoseRate::new(0.0, 0.0, 9.0), 0.0, 0.0, 0.1)
                .theta,
            9.0
        );
    }
}
