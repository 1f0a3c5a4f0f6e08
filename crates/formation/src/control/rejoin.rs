//! Rejoining from afar at a control period (docs/method.md §15.2): the point a
//! sampled-data robot tracks is never farther than the period allows.
//!
//! Both feedback laws turn a robot at `ω ∋ −k3·v*·ỹ·sinc θ̃` (docs/method.md
//! §3). Held over a period `P`, that term turns the bearing `φ` of the point
//! tracked, at distance `d` (`ỹ = d sin φ`), by
//!
//! `φ_{k+1} = φ_k − g·sinc θ̃·sin φ_k`, with `g = P·k3·|v*|·d`,
//!
//! a map that overshoots for `g > 1` and flips `φ` every period (a period-2
//! oscillation: the command's turn rate alternates in sign) for `g > 2`, where
//! the continuous-time law converges for any `d`. A robot that a cut left
//! metres behind its point is in that regime at once. So, with recovery on
//! (docs/method.md §15), a sampled-data robot tracks its point through a
//! *rejoin point* on the segment towards it, at most
//!
//! `ρ = 1 / (P·k3·|v*|)` away,
//!
//! where `g ≤ 1`: the bearing then converges monotonically (`|φ − g sin φ| <
//! |φ|` for `0 < |φ| < π`). In the errors this is `(x̃, ỹ)` scaled by
//! `min(1, ρ/‖(x̃, ỹ)‖)`, `θ̃` kept. Within `ρ` nothing changes.

use crate::control::law::Tracking;
use crate::control::tracking::Controller;

/// `ρ = 1/(P·k3·|v*|)` (m) for a robot with `controller` tracking a point
/// moving at `v*` (m/s), commands held over `period` (s); `+∞` where the term
/// it bounds vanishes (the open-loop law, `v* = 0`, `P = 0`).
///
/// ```
/// use formation::control::rejoin::rejoin_radius;
/// use formation::control::tracking::{Controller, Gains};
/// let c = Controller::Bioinspired(Gains { k1: 2.0, k2: 3.0, k3: 5.0 });
/// // 1 / (0.02 · 5 · 2.5) = 4 m.
/// assert!((rejoin_radius(&c, 2.5, 0.02) - 4.0).abs() < 1e-12);
/// assert_eq!(rejoin_radius(&Controller::OpenLoop, 2.5, 0.02), f64::INFINITY);
/// ```
pub fn rejoin_radius(controller: &Controller, reference_speed: f64, period: f64) -> f64 {
    let k3 = match controller {
        Controller::Backstepping(g) | Controller::Bioinspired(g) => g.k3,
        Controller::OpenLoop => 0.0,
    };
    let gain = period * k3 * reference_speed.abs();
    if gain > 0.0 {
        1.0 / gain
    } else {
        f64::INFINITY
    }
}

/// `tracking` with its point brought within `radius` (m) of the robot along
/// the segment towards it: `(x̃, ỹ)` scaled by `min(1, radius/‖(x̃, ỹ)‖)`,
/// `θ̃` and the reference's velocities unchanged.
///
/// ```
/// use formation::control::law::Tracking;
/// use formation::control::rejoin::within;
/// use formation::control::tracking::TrackingError;
/// use formation::model::unicycle::Twist;
/// let far = Tracking { error: TrackingError::new(-6.0, 8.0, 0.5), reference: Twist { v: 1.0, omega: 0.0 } };
/// let near = within(far, 5.0);
/// assert_eq!((near.error.x, near.error.y, near.error.theta), (-3.0, 4.0, 0.5));
/// assert_eq!(within(near, 5.0), near);
/// ```
pub fn within(tracking: Tracking, radius: f64) -> Tracking {
    let e = tracking.error;
    let distance = e.x.hypot(e.y);
    if distance <= radius {
        return tracking;
    }
    let scale = radius / distance;
    let mut near = tracking;
    near.error.x = scale * e.x;
    near.error.y = scale * e.y;
    near
}

/// `tracking` through its rejoin point for a robot with `controller` holding
/// its commands over `period` (s): [`within`] the [`rejoin_radius`] of the
/// point's speed.
#[inline]
pub fn rejoin(tracking: Tracking, controller: &Controller, period: f64) -> Tracking {
    within(
        tracking,
        rejoin_radius(controller, tracking.reference.v, period),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::shunting::Shunting;
    use crate::control::tracking::{FilterState, Gains, TrackingError};
    use crate::model::unicycle::Twist;

    const G: Gains = Gains {
        k1: 2.0,
        k2: 3.0,
        k3: 5.0,
    };

    /// A robot far from its point, facing across the segment to it: the
    /// heading gain of the term the radius bounds is `P·k3·v*·ρ·sinc θ̃ ≤ 1`
    /// per period, by hand, where without the rejoin point it is `g > 2`.
    #[test]
    fn the_rejoin_point_keeps_the_heading_gain_per_period_at_most_one() {
        let (period, v) = (0.02, 3.25);
        let rho = rejoin_radius(&Controller::Backstepping(G), v, period);
        assert!((rho - 1.0 / (0.02 * 5.0 * 3.25)).abs() < 1e-12);
        let far = Tracking {
            error: TrackingError::new(0.0, 10.0, 0.0),
            reference: Twist { v, omega: 0.0 },
        };
        let near = within(far, rho);
        assert!((near.error.y - rho).abs() < 1e-12 && near.error.x == 0.0);
        let c = Controller::Backstepping(G);
        let turn = |t: &Tracking| {
            t.command(&c, FilterState::default(), &Shunting::default())
                .twist
                .omega
        };
        // ω = ω* − k2 θ̃ − k3 v* ỹ sinc θ̃ with θ̃ = 0: the bearing turns by P·|ω|.
        assert!((period * turn(&near).abs() - 1.0).abs() < 1e-12);
        assert!(period * turn(&far).abs() > 2.0);
    }

    #[test]
    fn within_leaves_near_points_and_every_velocity_alone() {
        let t = Tracking {
            error: TrackingError::new(0.3, -0.4, -1.0),
            reference: Twist { v: 2.0, omega: 0.5 },
        };
        assert_eq!(within(t, 0.5), t, "on the circle");
        assert_eq!(within(t, f64::INFINITY), t);
        let n = within(t, 0.25);
        assert!((n.error.x.hypot(n.error.y) - 0.25).abs() < 1e-15);
        assert!(
            (n.error.x / n.error.y - 0.3 / -0.4).abs() < 1e-12,
            "same direction"
        );
        assert_eq!(
            (n.error.theta, n.error.heading, n.reference),
            (t.error.theta, t.error.heading, t.reference)
        );
        assert_eq!(
            rejoin_radius(&Controller::Bioinspired(G), 0.0, 0.1),
            f64::INFINITY
        );
        assert_eq!(
            rejoin_radius(&Controller::Bioinspired(G), 1.0, 0.0),
            f64::INFINITY
        );
        // Reversing counts as moving.
        assert_eq!(
            rejoin_radius(&Controller::Bioinspired(G), -2.0, 0.1),
            rejoin_radius(&Controller::Bioinspired(G), 2.0, 0.1)
        );
    }
}
