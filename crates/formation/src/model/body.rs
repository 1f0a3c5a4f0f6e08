//! A robot's body (docs/method.md §1.1): its wheels and the limits it puts on
//! the command `(v, ω)` it is given.
//!
//! The ideal unicycle ([`Body::UNICYCLE`], the default) obeys any command. A
//! differential-drive body has two wheels of radius `r` a distance `W` apart
//! (between their contact points); a command `(v, ω)` turns them at
//!
//! `ω_R = (v + ω·W/2) / r`, `ω_L = (v − ω·W/2) / r` (rad/s),
//!
//! each at most `max_wheel_speed` in magnitude. Optional caps on `|v|` and `|ω|`
//! come on top; caps above what the wheels allow are replaced by the wheels'
//! (and named by `formation check`). The static limits act at once
//! ([`Body::limit`]); acceleration limits and torque-level dynamics give the body
//! a state, stepped by [`crate::model::actuator`].

use crate::model::drive::Drive;
use crate::model::unicycle::Twist;

/// How a command beyond the limits is brought within them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Saturation {
    /// Both wheels (and `v`, `ω`) scaled by one factor: the command keeps its
    /// curvature `ω/v`, so the robot drives the arc it was asked to, slower.
    #[default]
    Scale,
    /// Each wheel clipped on its own, then `v` and `ω` clipped to their caps:
    /// the robot keeps as much of each wheel as it can, and its arc changes.
    Clip,
}

/// Two driven wheels on one axle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheels {
    /// Wheel radius `r`, m.
    pub radius: f64,
    /// Distance `W` between the wheels' contact points, m.
    pub separation: f64,
    /// The largest wheel speed `|ω_R|, |ω_L|`, rad/s.
    pub max_speed: f64,
}

impl Wheels {
    /// `[ω_R, ω_L]` (rad/s) of the command `(v, ω)`.
    ///
    /// ```
    /// use formation::model::body::Wheels;
    /// use formation::model::unicycle::Twist;
    /// let w = Wheels { radius: 0.05, separation: 0.2, max_speed: 10.0 };
    /// // 0.1 m/s while turning at 1 rad/s: the right wheel's contact point moves
    /// // at 0.1 + 0.1 = 0.2 m/s, the left one's at 0 m/s.
    /// let [r, l] = w.speeds(Twist { v: 0.1, omega: 1.0 });
    /// assert!((r - 4.0).abs() < 1e-12 && l.abs() < 1e-12);
    /// ```
    #[inline]
    pub fn speeds(&self, twist: Twist) -> [f64; 2] {
        let half = 0.5 * self.separation * twist.omega;
        [
            (twist.v + half) / self.radius,
            (twist.v - half) / self.radius,
        ]
    }

    /// The command `(v, ω)` that turns the wheels at `[ω_R, ω_L]`.
    #[inline]
    pub fn twist(&self, [right, left]: [f64; 2]) -> Twist {
        Twist {
            v: 0.5 * self.radius * (right + left),
            omega: self.radius * (right - left) / self.separation,
        }
    }

    /// The largest `|v|` the wheels allow, `r·max_wheel_speed`, m/s.
    pub fn top_speed(&self) -> f64 {
        self.radius * self.max_speed
    }

    /// The largest `|ω|` the wheels allow, `2·r·max_wheel_speed / W`, rad/s.
    pub fn top_turn_rate(&self) -> f64 {
        2.0 * self.radius * self.max_speed / self.separation
    }
}

/// A robot's body: its wheels (none for the ideal unicycle), its caps, its
/// saturation policy and its dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// The wheels of a differential-drive robot; `None` for a unicycle.
    pub wheels: Option<Wheels>,
    /// The largest `|v|`, m/s, if capped.
    pub max_speed: Option<f64>,
    /// The largest `|ω|`, rad/s, if capped.
    pub max_turn_rate: Option<f64>,
    /// The largest `|v̇|`, m/s², if capped.
    pub max_accel: Option<f64>,
    /// The largest `|ω̇|`, rad/s², if capped.
    pub max_turn_accel: Option<f64>,
    /// How a command beyond the limits is brought within them.
    pub saturation: Saturation,
    /// Torque-level dynamics, if modelled.
    pub drive: Option<Drive>,
}

impl Default for Body {
    fn default() -> Self {
        Self::UNICYCLE
    }
}

impl Body {
    /// A TurtleBot3 Burger as its datasheet gives it: wheels of 33 mm radius
    /// 160 mm apart turning at up to 6.67 rad/s, `|v| ≤ 0.22` m/s,
    /// `|ω| ≤ 2.84` rad/s (above the 2.75 rad/s its wheels allow), `|v̇| ≤ 2.5`
    /// m/s², `|ω̇| ≤ 8` rad/s², scaled; kinematic (see [`Drive::TURTLEBOT3_BURGER`]
    /// for its dynamics).
    pub const TURTLEBOT3_BURGER: Body = Body {
        wheels: Some(Wheels {
            radius: 0.033,
            separation: 0.160,
            max_speed: 6.67,
        }),
        max_speed: Some(0.22),
        max_turn_rate: Some(2.84),
        max_accel: Some(2.5),
        max_turn_accel: Some(8.0),
        saturation: Saturation::Scale,
        drive: None,
    };

    /// The ideal unicycle: no limit, no dynamics.
    pub const UNICYCLE: Body = Body {
        wheels: None,
        max_speed: None,
        max_turn_rate: None,
        max_accel: None,
        max_turn_accel: None,
        saturation: Saturation::Scale,
        drive: None,
    };

    /// Whether it obeys every command at once (no limit and no dynamics).
    pub fn is_ideal(&self) -> bool {
        *self == Self::UNICYCLE
    }

    /// Whether it has a state of its own — its applied `(v, ω)` — because it
    /// limits accelerations or has torque-level dynamics.
    pub fn has_state(&self) -> bool {
        self.max_accel.is_some() || self.max_turn_accel.is_some() || self.drive.is_some()
    }

    /// The cap on `|v|` that acts: the declared one, or the wheels' top speed if
    /// lower (or alone), m/s.
    pub fn speed_cap(&self) -> Option<f64> {
        min_cap(self.max_speed, self.wheels.map(|w| w.top_speed()))
    }

    /// The cap on `|ω|` that acts, rad/s ([`speed_cap`](Self::speed_cap)'s
    /// rule).
    pub fn turn_cap(&self) -> Option<f64> {
        min_cap(self.max_turn_rate, self.wheels.map(|w| w.top_turn_rate()))
    }

    /// `command` within the static limits (wheel speeds, `|v|`, `|ω|`), by the
    /// saturation policy; bit for bit the command when it is within them.
    ///
    /// - [`Saturation::Scale`]: `s·(v, ω)` with the largest `s ≤ 1` that meets
    ///   every limit (each is linear in `s`).
    /// - [`Saturation::Clip`]: each wheel clipped to `±max_wheel_speed`, then `v`
    ///   and `ω` clipped to their caps. Since the caps that act never exceed the
    ///   wheels' ([`speed_cap`](Self::speed_cap)), the second clip keeps the wheels
    ///   within their limit: if `v` and `ω·W/2` have the same sign, shrinking
    ///   either shrinks both wheels; if not, each wheel is at most
    ///   `max(|v|, |ω|·W/2)/r ≤ max_wheel_speed`.
    ///
    /// ```
    /// use formation::model::body::{Body, Saturation, Wheels};
    /// use formation::model::unicycle::Twist;
    /// let body = Body {
    ///     wheels: Some(Wheels { radius: 0.05, separation: 0.2, max_speed: 10.0 }),
    ///     ..Body::UNICYCLE
    /// };
    /// // (1, 5) needs wheels ((1 ± 0.5)/0.05) = (30, 10) rad/s: scaled by 10/30.
    /// let t = body.limit(Twist { v: 1.0, omega: 5.0 });
    /// assert!((t.v - 1.0 / 3.0).abs() < 1e-12 && (t.omega - 5.0 / 3.0).abs() < 1e-12);
    /// // Clipped: wheels (10, 10): straight ahead at 0.5 m/s.
    /// let clip = Body { saturation: Saturation::Clip, ..body };
    /// let t = clip.limit(Twist { v: 1.0, omega: 5.0 });
    /// assert!((t.v - 0.5).abs() < 1e-12 && t.omega.abs() < 1e-12);
    /// ```
    #[inline]
    pub fn limit(&self, command: Twist) -> Twist {
        if self.wheels.is_none() && self.max_speed.is_none() && self.max_turn_rate.is_none() {
            return command;
        }
        match self.saturation {
            Saturation::Scale => {
                let mut s: f64 = 1.0;
                let mut bound = |value: f64, cap: Option<f64>| {
                    if let Some(cap) = cap
                        && value.abs() > cap
                    {
                        s = s.min(cap / value.abs());
                    }
                };
                bound(command.v, self.max_speed);
                bound(command.omega, self.max_turn_rate);
                if let Some(w) = self.wheels {
                    for wheel in w.speeds(command) {
                        bound(wheel, Some(w.max_speed));
                    }
                }
                if s < 1.0 {
                    Twist {
                        v: s * command.v,
                        omega: s * command.omega,
                    }
                } else {
                    command
                }
            }
            Saturation::Clip => {
                let mut twist = command;
                if let Some(w) = self.wheels {
                    let speeds = w.speeds(command);
                    let m = w.max_speed;
                    if speeds.iter().any(|s| s.abs() > m) {
                        twist = w.twist(speeds.map(|s| s.clamp(-m, m)));
                    }
                }
                let clip = |value: f64, cap: Option<f64>| match cap {
                    Some(cap) if value.abs() > cap => cap.copysign(value),
                    _ => value,
                };
                Twist {
                    v: clip(twist.v, self.speed_cap()),
                    omega: clip(twist.omega, self.turn_cap()),
                }
            }
        }
    }

    /// With torque-level dynamics, the largest wheel torque (N·m) the centre of
    /// mass's offset `d` needs to hold a velocity anywhere within the static
    /// limits (the computed torque of zero acceleration):
    /// `r/2·m·|d|·(ω̄² + 2·v̄·ω̄/W)` with `v̄, ω̄` the caps that act. At most
    /// `max_torque`, the actuator can always accelerate as asked or slower
    /// (docs/method.md §1.3); above it, `formation check` warns.
    pub fn offset_torque(&self) -> Option<f64> {
        let (d, w) = (self.drive?, self.wheels?);
        let (v, omega) = (self.speed_cap()?, self.turn_cap()?);
        Some(
            0.5 * w.radius
                * d.mass
                * d.com_offset.abs()
                * (omega * omega + 2.0 * v * omega / w.separation),
        )
    }

    /// `[ω_R, ω_L]` of `twist` for a differential-drive body, rad/s.
    pub fn wheel_speeds(&self, twist: Twist) -> Option<[f64; 2]> {
        self.wheels.map(|w| w.speeds(twist))
    }
}

/// The smaller of two optional caps.
fn min_cap(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// TurtleBot3 Burger: r = 0.033 m, W = 0.160 m, 6.67 rad/s a wheel.
    fn burger() -> Body {
        Body::TURTLEBOT3_BURGER
    }

    /// Wheel speeds of given commands, by hand.
    #[test]
    fn wheel_speeds_by_hand() {
        let w = burger().wheels.unwrap_or(Wheels {
            radius: 1.0,
            separation: 1.0,
            max_speed: 1.0,
        });
        // Straight at 0.165 m/s: both wheels at 0.165/0.033 = 5 rad/s.
        let [r, l] = w.speeds(Twist {
            v: 0.165,
            omega: 0.0,
        });
        assert!((r - 5.0).abs() < 1e-12 && (l - 5.0).abs() < 1e-12);
        // Turning on the spot at 1 rad/s: contact points at ±0.08 m/s, wheels at
        // ±0.08/0.033 = ±2.4242… rad/s.
        let [r, l] = w.speeds(Twist { v: 0.0, omega: 1.0 });
        assert!((r - 0.08 / 0.033).abs() < 1e-12 && (l + 0.08 / 0.033).abs() < 1e-12);
        // And back.
        let t = w.twist([3.0, 1.0]);
        assert!((t.v - 0.066).abs() < 1e-15 && (t.omega - 0.4125).abs() < 1e-12);
        // The wheels' top speed 0.033·6.67 = 0.22011 m/s and turn rate
        // 2·0.22011/0.16 = 2.7514 rad/s: the declared 2.84 rad/s is unreachable.
        assert!((w.top_speed() - 0.22011).abs() < 1e-12);
        assert!((w.top_turn_rate() - 2.751375).abs() < 1e-12);
        assert_eq!(burger().speed_cap(), Some(0.22));
        assert_eq!(
            burger().turn_cap(),
            Some(2.751375_f64.min(w.top_turn_rate()))
        );
    }

    /// Within the limits a command passes bit for bit, under both policies; the
    /// ideal unicycle passes everything.
    #[test]
    fn commands_within_the_limits_pass_unchanged() {
        for saturation in [Saturation::Scale, Saturation::Clip] {
            let body = Body {
                saturation,
                ..burger()
            };
            for t in [
                Twist { v: 0.1, omega: 0.5 },
                Twist {
                    v: -0.15,
                    omega: -0.5,
                },
                Twist::default(),
            ] {
                assert_eq!(body.limit(t), t);
            }
        }
        let huge = Twist {
            v: 1e300,
            omega: -f64::MAX,
        };
        assert_eq!(Body::UNICYCLE.limit(huge), huge);
        assert!(Body::UNICYCLE.is_ideal() && !burger().is_ideal());
    }

    /// Scaling keeps the curvature and meets the tightest limit exactly.
    #[test]
    fn scaling_keeps_the_curvature() {
        let body = burger();
        // (0.44, 1.0): |v| twice the cap; wheels (0.52/0.033, 0.36/0.033) =
        // (15.76, 10.91) rad/s, 15.76/6.67 = 2.363… times the limit: s = 6.67/15.76.
        let cmd = Twist {
            v: 0.44,
            omega: 1.0,
        };
        let t = body.limit(cmd);
        let s = 6.67 / (0.52 / 0.033);
        assert!((t.v - s * 0.44).abs() < 1e-15 && (t.omega - s).abs() < 1e-15);
        assert!((t.omega / t.v - cmd.omega / cmd.v).abs() < 1e-12);
        let [r, _] = body.wheel_speeds(t).unwrap_or_default();
        assert!((r - 6.67).abs() < 1e-12);
    }

    /// Clipping keeps each wheel as far as it can: a spin asked at 10 rad/s
    /// while driving at 0.1 m/s.
    #[test]
    fn clipping_by_hand() {
        let body = Body {
            saturation: Saturation::Clip,
            ..burger()
        };
        // Wheels (0.1 ± 0.8)/0.033 = (27.27, −21.21): clipped to ±6.67, a pure
        // spin at 2·0.033·6.67/0.16 = 2.7514 rad/s, the wheels' top turn rate.
        let t = body.limit(Twist {
            v: 0.1,
            omega: 10.0,
        });
        assert!(t.v.abs() < 1e-15);
        assert!((t.omega - 2.751375).abs() < 1e-12);
    }
}
