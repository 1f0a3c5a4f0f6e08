//! Trajectory-tracking controllers (docs/method.md §3; paper eqs. 10–13, 21–31).
//!
//! Each law is a pure function of one robot's local inputs: its tracking errors,
//! the reference velocities and its own filter states.

use crate::control::shunting::Shunting;
use crate::model::angle::{sinc_given_sin, wrap};
use crate::model::unicycle::{Heading, Pose, Twist};

/// Tracking errors of a robot against a reference pose, in the robot's own frame
/// (docs/method.md §3, eqs. 10–11, 21–22):
///
/// `x̃ = cos θ·e_x + sin θ·e_y`, `ỹ = −sin θ·e_x + cos θ·e_y`, `θ̃ = wrap(θ − θ*)`
/// with `e = p − p*`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingError {
    /// Along-track error x̃, m (positive: the robot is ahead).
    pub x: f64,
    /// Cross-track error ỹ, m (positive: the reference is to the robot's right).
    pub y: f64,
    /// Heading error θ̃, rad, in `[−π, π)`.
    pub theta: f64,
    /// `(cos θ̃, sin θ̃)`, which the control laws need.
    pub heading: Heading,
}

impl TrackingError {
    /// The errors of `robot` against `reference`.
    ///
    /// ```
    /// use formation::control::tracking::TrackingError;
    /// use formation::model::unicycle::Pose;
    /// // A robot facing north, 1 m east of its reference: the reference is to its right.
    /// let e = TrackingError::between(&Pose::new(1.0, 0.0, std::f64::consts::FRAC_PI_2), &Pose::new(0.0, 0.0, 0.0));
    /// assert!(e.x.abs() < 1e-15);
    /// assert!((e.y + 1.0).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn between(robot: &Pose, reference: &Pose) -> Self {
        Self::in_frame(
            robot,
            Heading::of(robot.theta),
            reference,
            Heading::of(reference.theta),
        )
    }

    /// [`between`](Self::between) when the heading vectors `h(θ)` of the robot and
    /// `h(θ*)` of the reference are already known: `cos θ̃` and `sin θ̃` then follow
    /// from them without a trigonometric call.
    #[inline]
    pub fn in_frame(
        robot: &Pose,
        heading: Heading,
        reference: &Pose,
        reference_heading: Heading,
    ) -> Self {
        let ex = robot.x - reference.x;
        let ey = robot.y - reference.y;
        let Heading { cos: c, sin: s } = heading;
        Self {
            x: c * ex + s * ey,
            y: -s * ex + c * ey,
            theta: wrap(robot.theta - reference.theta),
            heading: heading.relative_to(&reference_heading),
        }
    }

    /// Errors given directly (`heading` computed from `theta`).
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Self {
            x,
            y,
            theta,
            heading: Heading::of(theta),
        }
    }
}

/// Controller gains `(k1, k2, k3)`, all positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Along-track gain k1, 1/s.
    pub k1: f64,
    /// Heading gain k2, 1/s.
    pub k2: f64,
    /// Cross-track gain k3, 1/m².
    pub k3: f64,
}

/// The two shunting filter states of a bioinspired robot: `s_x` (the paper's `α_i`)
/// driven by `k1 x̃` and `s_θ` (the paper's `β_i`) driven by `k2 θ̃`. They start at
/// 0 and stay 0 for the other controllers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FilterState {
    /// `s_x`
    pub x: f64,
    /// `s_θ`
    pub theta: f64,
}

/// A robot's tracking controller (docs/method.md §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Controller {
    /// Kanayama-style backstepping (eqs. 13, 24):
    /// `v = v* cos θ̃ − k1 x̃`, `ω = ω* − k2 θ̃ − k3 v* ỹ sinc(θ̃)`.
    Backstepping(Gains),
    /// Backstepping whose `x̃`, `θ̃` feedback passes through shunting filters
    /// (eqs. 27–31): `v = v* cos θ̃ − k1 s_x`, `ω = ω* − k2 s_θ − k3 v* ỹ sinc(θ̃)`.
    Bioinspired(Gains),
    /// The leader drives the reference velocities blindly: `v = v*`, `ω = ω*`.
    OpenLoop,
}

/// What a controller returns for one evaluation: the command and the rates of its
/// filter states.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput {
    /// The command `(v, ω)`.
    pub twist: Twist,
    /// `(s_x', s_θ')`; zero unless the controller is bioinspired.
    pub filter_rate: FilterState,
}

impl Controller {
    /// The command and filter rates for tracking errors `error` against a reference
    /// moving at `reference` = `(v*, ω*)`, given the robot's filter state.
    ///
    /// ```
    /// use formation::control::tracking::{Controller, FilterState, Gains, TrackingError};
    /// use formation::control::shunting::Shunting;
    /// use formation::model::unicycle::Twist;
    /// let c = Controller::Backstepping(Gains { k1: 1.0, k2: 2.0, k3: 3.0 });
    /// let e = TrackingError::new(0.5, 0.0, 0.0);
    /// let out = c.control(&e, Twist { v: 1.0, omega: 0.25 }, FilterState::default(), &Shunting::default());
    /// assert_eq!(out.twist, Twist { v: 0.5, omega: 0.25 });
    /// ```
    #[inline]
    pub fn control(
        &self,
        error: &TrackingError,
        reference: Twist,
        filter: FilterState,
        shunting: &Shunting,
    ) -> ControlOutput {
        match *self {
            Controller::OpenLoop => ControlOutput {
                twist: reference,
                filter_rate: FilterState::default(),
            },
            Controller::Backstepping(g) => ControlOutput {
                twist: backstepping_law(&g, error, reference, error.x, error.theta),
                filter_rate: FilterState::default(),
            },
            Controller::Bioinspired(g) => {
                let u = filter_input(&g, error);
                ControlOutput {
                    twist: backstepping_law(&g, error, reference, filter.x, filter.theta),
                    filter_rate: FilterState {
                        x: shunting.rate(filter.x, u.x),
                        theta: shunting.rate(filter.theta, u.theta),
                    },
                }
            }
        }
    }

    /// The robot's filter states `dt` later, their inputs held at those of
    /// `error` (eqs. 27–31): each stepped exactly by [`Shunting::step`]. The
    /// other controllers have no filters: their states stay as they are (0).
    ///
    /// This is how a sampled-data agent integrates its filters over a control
    /// period; the continuous loop integrates the rates of
    /// [`control`](Self::control) instead.
    pub fn advance_filters(
        &self,
        shunting: &Shunting,
        filter: FilterState,
        error: &TrackingError,
        dt: f64,
    ) -> FilterState {
        match self {
            Controller::Bioinspired(g) => {
                let u = filter_input(g, error);
                FilterState {
                    x: shunting.step(filter.x, u.x, dt),
                    theta: shunting.step(filter.theta, u.theta, dt),
                }
            }
            Controller::Backstepping(_) | Controller::OpenLoop => filter,
        }
    }
}

/// The inputs of a bioinspired robot's shunting filters (eqs. 27–31):
/// `u_x = k1·x̃` drives `s_x`, `u_θ = k2·θ̃` drives `s_θ`.
#[inline]
fn filter_input(g: &Gains, e: &TrackingError) -> FilterState {
    FilterState {
        x: g.k1 * e.x,
        theta: g.k2 * e.theta,
    }
}

/// The shared backstepping structure, with `x_feedback`, `theta_feedback` standing
/// for `x̃`, `θ̃` (backstepping) or `s_x`, `s_θ` (bioinspired); `cos θ̃`, `ỹ` and
/// `sinc θ̃` always use the raw errors.
#[inline]
fn backstepping_law(
    g: &Gains,
    e: &TrackingError,
    reference: Twist,
    x_feedback: f64,
    theta_feedback: f64,
) -> Twist {
    let Heading { cos, sin } = e.heading;
    Twist {
        v: reference.v * cos - g.k1 * x_feedback,
        omega: reference.omega
            - g.k2 * theta_feedback
            - g.k3 * reference.v * e.y * sinc_given_sin(e.theta, sin),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_6, PI};

    const G: Gains = Gains {
        k1: 0.5,
        k2: 1.6,
        k3: 2.0,
    };

    #[test]
    fn error_transform_matches_hand_values() {
        // Robot at (1, 2) heading π/6, reference at (0, 0) heading −π/6.
        let e = TrackingError::between(
            &Pose::new(1.0, 2.0, FRAC_PI_6),
            &Pose::new(0.0, 0.0, -FRAC_PI_6),
        );
        let (c, s) = (3f64.sqrt() / 2.0, 0.5);
        assert!((e.x - (c * 1.0 + s * 2.0)).abs() < 1e-15);
        assert!((e.y - (-s * 1.0 + c * 2.0)).abs() < 1e-15);
        assert!((e.theta - PI / 3.0).abs() < 1e-15);
        // Headings a full turn apart are the same heading.
        let w = TrackingError::between(
            &Pose::new(0.0, 0.0, 2.0 * PI + 0.1),
            &Pose::new(0.0, 0.0, 0.0),
        );
        assert!((w.theta - 0.1).abs() < 1e-12);
    }

    #[test]
    fn backstepping_matches_hand_values() {
        let e = TrackingError::new(0.2, -0.4, FRAC_PI_2);
        let r = Twist { v: 3.0, omega: 0.1 };
        let out = Controller::Backstepping(G).control(
            &e,
            r,
            FilterState::default(),
            &Shunting::default(),
        );
        // v = 3 cos(π/2) − 0.5·0.2 ; ω = 0.1 − 1.6·π/2 − 2·3·(−0.4)·(2/π)
        assert!((out.twist.v - (-0.1)).abs() < 1e-15);
        let omega = 0.1 - 1.6 * FRAC_PI_2 + 2.0 * 3.0 * 0.4 * 2.0 / PI;
        assert!((out.twist.omega - omega).abs() < 1e-14);
        assert_eq!(out.filter_rate, FilterState::default());
    }

    #[test]
    fn bioinspired_feeds_back_the_filter_states() {
        let e = TrackingError::new(0.2, -0.4, 0.3);
        let r = Twist { v: 3.0, omega: 0.1 };
        let f = FilterState {
            x: 0.05,
            theta: -0.1,
        };
        let sh = Shunting::default();
        let out = Controller::Bioinspired(G).control(&e, r, f, &sh);
        assert!((out.twist.v - (3.0 * 0.3f64.cos() - 0.5 * 0.05)).abs() < 1e-15);
        let omega = 0.1 + 1.6 * 0.1 + 2.0 * 3.0 * 0.4 * 0.3f64.sin() / 0.3;
        assert!((out.twist.omega - omega).abs() < 1e-14);
        // s_x' = −0.05 + (1 − 0.05)·(0.5·0.2); s_θ' = 0.1 + (1 + 0.1)·(1.6·0.3)
        assert!((out.filter_rate.x - (-0.05 + 0.95 * 0.1)).abs() < 1e-15);
        assert!((out.filter_rate.theta - (0.1 + 1.1 * 0.48)).abs() < 1e-15);
    }

    #[test]
    fn open_loop_passes_the_reference_through() {
        let r = Twist {
            v: 2.2,
            omega: -0.7,
        };
        let e = TrackingError::new(5.0, 5.0, 1.0);
        let out = Controller::OpenLoop.control(&e, r, FilterState::default(), &Shunting::default());
        assert_eq!(out.twist, r);
    }
}
