//! A body's actuator (docs/method.md §1.3): the velocity `(v, ω)` a body
//! actually moves at, one integration step `dt` at a time, given the command it
//! is handed.
//!
//! 1. The command is brought within the static limits ([`Body::limit`]): the
//!    target `c = (v_c, ω_c)`.
//! 2. A body without a state of its own moves at `c`.
//! 3. A kinematic body with acceleration limits moves from its velocity `x`
//!    towards `c` by `Δ = s·(c − x)`, with the largest `s ≤ 1` that keeps
//!    `|Δv| ≤ max_accel·dt` and `|Δω| ≤ max_turn_accel·dt` (a rate limiter that
//!    keeps the direction of the change).
//! 4. A body with torque-level dynamics ([`Drive`](crate::model::drive::Drive)) asks for the accelerations
//!    `u = (c − x)·(1 − e^{−K·dt})/dt` of its inner velocity loop, scaled like
//!    `Δ` for the acceleration limits, and for the torques that give them (the
//!    computed torque). The torques are affine in a scale `s` of `u`; the largest
//!    `s ≤ 1` that keeps both within `±max_torque` is used, so the robot
//!    accelerates in the direction it was asked to. When no `s ≥ 0` does (the
//!    centre-of-mass offset's terms alone need more torque than the wheels
//!    have), each torque is clipped and the robot moves as those torques make it.
//!    Its velocity then advances by one Euler step of the model.
//!
//! In cases 3 and 4 with `s ≥ 0` the new velocity lies on the segment from `x`
//! to `c`, both within the (convex) static limits: the wheel speeds, `|v|` and
//! `|ω|` stay within theirs, and the accelerations within theirs.
//!
//! The velocity found is the one the body moves at over the step.

use crate::model::body::Body;
use crate::model::drive::Torques;
use crate::model::unicycle::Twist;

/// What a body did over one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Actuation {
    /// The command it was handed.
    pub command: Twist,
    /// The velocity `(v, ω)` it moved at.
    pub twist: Twist,
    /// `[ω_R, ω_L]` of that velocity, rad/s (0 for a unicycle).
    pub wheels: [f64; 2],
    /// `[τ_R, τ_L]`, N·m (0 without torque-level dynamics).
    pub torques: Torques,
    /// Whether a limit acted: the command was beyond a static limit, an
    /// acceleration limit cut the change, or the torques saturated.
    pub saturated: bool,
}

impl Body {
    /// One step of `dt` (s) from velocity `state` under `command`.
    ///
    /// ```
    /// use formation::model::body::Body;
    /// use formation::model::unicycle::Twist;
    /// // A rate limiter of 2 m/s²: in 10 ms the speed rises by 0.02 m/s at most.
    /// let body = Body { max_accel: Some(2.0), ..Body::UNICYCLE };
    /// let a = body.step(Twist::default(), Twist { v: 1.0, omega: 0.0 }, 0.01);
    /// assert!((a.twist.v - 0.02).abs() < 1e-15 && a.saturated);
    /// ```
    pub fn step(&self, state: Twist, command: Twist, dt: f64) -> Actuation {
        let target = self.limit(command);
        let mut saturated = target != command;
        let twist = if !self.has_state() {
            target
        } else {
            let change = Twist {
                v: target.v - state.v,
                omega: target.omega - state.omega,
            };
            let change = match self.drive {
                Some(d) => scaled(change, 1.0 - (-d.gain * dt).exp()),
                None => change,
            };
            let s = self.accel_scale(change, dt);
            saturated |= s < 1.0;
            let change = scaled(change, s);
            match (self.drive, self.wheels) {
                (Some(drive), Some(w)) => {
                    let desired = scaled(change, 1.0 / dt);
                    let (r, sep) = (w.radius, w.separation);
                    let free = drive.torques(state, Twist::default(), r, sep);
                    let full = drive.torques(state, desired, r, sep);
                    let m = drive.max_torque;
                    let torques = match torque_scale(free, full, m) {
                        Some(s) if s >= 1.0 => full,
                        Some(s) => {
                            saturated = true;
                            std::array::from_fn(|k| free[k] + s * (full[k] - free[k]))
                        }
                        None => {
                            saturated = true;
                            full.map(|t| t.clamp(-m, m))
                        }
                    };
                    let a = drive.acceleration(state, torques, r, sep);
                    let twist = Twist {
                        v: state.v + dt * a.v,
                        omega: state.omega + dt * a.omega,
                    };
                    return Actuation {
                        command,
                        twist,
                        wheels: w.speeds(twist),
                        torques,
                        saturated,
                    };
                }
                _ => Twist {
                    v: state.v + change.v,
                    omega: state.omega + change.omega,
                },
            }
        };
        Actuation {
            command,
            twist,
            wheels: self.wheel_speeds(twist).unwrap_or_default(),
            torques: [0.0; 2],
            saturated,
        }
    }

    /// The largest `s ≤ 1` that keeps `s·change` within the acceleration limits
    /// over `dt`.
    fn accel_scale(&self, change: Twist, dt: f64) -> f64 {
        let mut s: f64 = 1.0;
        for (delta, cap) in [
            (change.v, self.max_accel),
            (change.omega, self.max_turn_accel),
        ] {
            if let Some(cap) = cap
                && delta.abs() > cap * dt
            {
                s = s.min(cap * dt / delta.abs());
            }
        }
        s
    }
}

/// `(x·s, …)`.
fn scaled(t: Twist, s: f64) -> Twist {
    Twist {
        v: s * t.v,
        omega: s * t.omega,
    }
}

/// The largest `s ∈ [0, 1]` with `|free_k + s·(full_k − free_k)| ≤ max` for both
/// wheels; `None` if even `s = 0` is beyond.
fn torque_scale(free: Torques, full: Torques, max: f64) -> Option<f64> {
    let mut s: f64 = 1.0;
    for k in 0..2 {
        let (c, j) = (free[k], full[k] - free[k]);
        if c.abs() > max {
            return None;
        }
        if j > 0.0 {
            s = s.min((max - c) / j);
        } else if j < 0.0 {
            s = s.min((max + c) / -j);
        }
    }
    Some(s.max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::drive::Drive;

    fn burger() -> Body {
        Body::TURTLEBOT3_BURGER
    }

    fn drive(d: f64) -> Drive {
        Drive {
            com_offset: d,
            ..Drive::TURTLEBOT3_BURGER
        }
    }

    /// A stateless body moves at the limited command.
    #[test]
    fn stateless_bodies_move_at_the_limited_command() {
        let body = Body {
            max_accel: None,
            max_turn_accel: None,
            ..burger()
        };
        let cmd = Twist { v: 1.0, omega: 0.0 };
        let a = body.step(Twist::default(), cmd, 1e-3);
        assert_eq!(a.twist, body.limit(cmd));
        assert!(a.saturated && (a.twist.v - 0.22).abs() < 1e-15);
        assert!((a.wheels[0] - 0.22 / 0.033).abs() < 1e-12);
        let ok = Twist { v: 0.1, omega: 0.2 };
        assert!(!body.step(Twist::default(), ok, 1e-3).saturated);
    }

    /// The rate limiter reaches the target in `|Δ|/(a·dt)` steps, by hand,
    /// keeping the direction of the change.
    #[test]
    fn rate_limiter_by_hand() {
        let body = Body {
            max_accel: Some(2.5),
            max_turn_accel: Some(8.0),
            ..Body::UNICYCLE
        };
        let dt = 0.125;
        // From rest to (1, 5): Δv needs 1/(2.5·0.125) = 3.2 steps, Δω
        // 5/(8·0.125) = 5 steps: ω binds, s = 1/5 of the change a step.
        let target = Twist { v: 1.0, omega: 5.0 };
        let mut x = Twist::default();
        for k in 1..=5 {
            let a = body.step(x, target, dt);
            assert_eq!(a.twist.omega, f64::from(k), "{k}");
            assert!((a.twist.v - 0.2 * f64::from(k)).abs() < 1e-15, "{k}");
            assert_eq!(a.saturated, k < 5, "{k}");
            x = a.twist;
        }
        assert!((x.v - 1.0).abs() < 1e-15);
        assert!(!body.step(target, target, dt).saturated);
    }

    /// With dynamics and no offset, a command within every limit is approached
    /// as a first-order loop: `c − x` shrinks by `e^{−K·dt}` a step.
    #[test]
    fn inner_loop_is_first_order_without_saturation() {
        let body = Body {
            max_accel: None,
            max_turn_accel: None,
            drive: Some(drive(0.0)),
            ..burger()
        };
        let dt = 1e-3;
        let target = Twist {
            v: 0.01,
            omega: 0.02,
        };
        let mut x = Twist::default();
        for _ in 0..100 {
            let a = body.step(x, target, dt);
            assert!(!a.saturated);
            x = a.twist;
        }
        let left = (-10.0 * dt * 100.0_f64).exp();
        assert!((x.v - 0.01 * (1.0 - left)).abs() < 1e-12);
        assert!((x.omega - 0.02 * (1.0 - left)).abs() < 1e-12);
    }

    /// Torques saturate at max_torque when the loop asks for more: a large
    /// step on a heavy robot.
    #[test]
    fn torques_saturate_at_their_limit() {
        let heavy = Drive {
            mass: 50.0,
            ..drive(0.02)
        };
        let body = Body {
            max_accel: None,
            max_turn_accel: None,
            drive: Some(heavy),
            ..burger()
        };
        let dt = 1e-3;
        let a = body.step(
            Twist::default(),
            Twist {
                v: 0.22,
                omega: 0.0,
            },
            dt,
        );
        assert!(a.saturated);
        let biggest = a.torques[0].abs().max(a.torques[1].abs());
        assert!((biggest - 1.4).abs() < 1e-12, "{:?}", a.torques);
        // The force 2·1.4/0.033 N on 50 kg, for 1 ms.
        assert!((a.twist.v - dt * 2.8 / 0.033 / 50.0).abs() < 1e-12);
    }
}
