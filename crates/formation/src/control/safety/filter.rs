//! The per-robot safety filter (docs/method.md §14): a robot's nominal command
//! made safe from what it senses, by the quadratic program of [`super::qp`] over
//! the barriers of [`super::barrier`].
//!
//! Robot `i` at look-ahead point `p_i`, given the nominal command `(v̂, ω̂)`
//! (within its body's static limits), with the look-ahead points `p_j` of the
//! robots it senses, picks `z = (v, l·ω)` minimizing `‖z − ẑ‖²` (the change of
//! its point's velocity, `‖u − û‖²`) subject to
//!
//! - each sensed robot `j`: `−2(p_i − p_j)·u ≤ ½·α(‖p_i − p_j‖² − D²)` (its half
//!   of the pair's barrier);
//! - each obstacle (centre `c`, radius `r`): `−2(p_i − c)·u ≤ α(‖p_i − c‖² −
//!   (r + R)²)`;
//! - each wall of the arena, inset by `R`: `−n·u ≤ α(n·p_i − offset)`;
//! - its body's caps on `|v|`, `|ω|` and its wheels' `|v ± ω·W/2| ≤ r·ω_max`.
//!
//! `D = d + 2l + 4ε` and `R = d/2 + l + 2ε`, with `d` the guaranteed distance
//! between centres and `ε = ½T²·ω̄(v̄ + l·ω̄)` the farthest a look-ahead point
//! strays in one period `T` from the straight line of its velocity at the
//! sample (`v̄`, `ω̄` the team's largest caps): docs/method.md §14.2 proves the
//! centres then stay `d` apart and `d/2` off every obstacle and wall.
//!
//! Two rules break the symmetry of a deadlock (docs/method.md §14.5): a robot
//! approaching a robot within `3D` of it yields to the right (its nominal `û`
//! gains `w·max(0, −n·û)·r`, `n` the unit vector from the other robot to it,
//! `r` the right-hand normal of `−n`, `w` rising from 0 at `3D` to 1 at `D`),
//! and a robot held back at its last sample turns its target 60° to the right.
//!
//! The stop `z = 0` meets every constraint while every barrier holds (each
//! right-hand side is then ≥ 0), so the program is infeasible only once a
//! barrier is already broken; the robot then brakes to a stop.

use crate::control::safety::barrier::{LookAhead, disc, wall};
use crate::control::safety::qp::{HalfPlane, nearest};
use crate::model::body::Body;
use crate::model::unicycle::{Pose, Twist};

/// How far a robot held back at its last sample turns its target velocity to
/// the right, rad.
const SIDESTEP: f64 = std::f64::consts::FRAC_PI_3;

/// A robot yields to another within this many times `D` of it.
const YIELD_BAND: f64 = 3.0;

/// A circular obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre, m (world frame).
    pub center: [f64; 2],
    /// Radius, m.
    pub radius: f64,
}

/// The `[safety]` section: what the filter guarantees and how.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetySpec {
    /// `d`: robot centres never come closer than this, m.
    pub distance: f64,
    /// `γ` of the class-K function `α`.
    pub gamma: f64,
    /// `l`: how far ahead of each robot the filter acts, m.
    pub lookahead: f64,
    /// Robots and obstacles whose look-ahead point (or edge) is within this of a
    /// robot's look-ahead point are its constraints; `None`: all.
    pub sensing_radius: Option<f64>,
    /// The arena `[x_min, x_max, y_min, y_max]`, m.
    pub boundary: Option<[f64; 4]>,
    /// Circular obstacles.
    pub obstacles: Vec<Obstacle>,
}

/// A robot's filtered command and what the filter did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Filtered {
    /// The command to apply: the nominal one itself, bit for bit, when the
    /// filter leaves it (the body then limits it as it would without a filter).
    pub twist: Twist,
    /// Whether the filter changed it (beyond the body's limits).
    pub changed: bool,
    /// Whether the program had no solution (the robot brakes to a stop).
    pub infeasible: bool,
    /// Whether the filter held the robot back: changed, and its look-ahead point
    /// moves at less than a tenth of the nominal speed.
    pub blocked: bool,
}

/// The filter as every robot of a team runs it: the section, the period `T` a
/// command is held over, and the margins derived from them.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetyFilter {
    spec: SafetySpec,
    period: f64,
    /// `ε`, m.
    drift: f64,
    /// `D`, m.
    pair: f64,
    /// `R`, m.
    clearance: f64,
}

impl SafetyFilter {
    /// The filter of `spec` for commands held over `period` (s) by robots whose
    /// `|v|` and `|ω|` never exceed `caps` (m/s, rad/s).
    pub fn new(spec: SafetySpec, period: f64, caps: [f64; 2]) -> Self {
        let l = spec.lookahead;
        let [v, omega] = caps;
        let drift = 0.5 * period * period * omega * (v + l * omega);
        Self {
            pair: spec.distance + 2.0 * l + 4.0 * drift,
            clearance: 0.5 * spec.distance + l + 2.0 * drift,
            spec,
            period,
            drift,
        }
    }

    /// The section.
    pub fn spec(&self) -> &SafetySpec {
        &self.spec
    }

    /// `T`, the period a command is held over, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// `ε`, the drift of a look-ahead point off its line in one period, m.
    pub fn drift(&self) -> f64 {
        self.drift
    }

    /// `D`, the look-ahead points' barrier distance, m.
    pub fn pair_distance(&self) -> f64 {
        self.pair
    }

    /// `R`, the look-ahead point's clearance barrier off obstacles and walls, m.
    pub fn clearance(&self) -> f64 {
        self.clearance
    }

    /// The shortest sensing radius with which no robot outside it can breach
    /// `D` before the next sample: `D + 2T·(v̄ + l·ω̄)` for the caps `caps`.
    pub fn shortest_sensing_radius(&self, caps: [f64; 2]) -> f64 {
        self.pair + 2.0 * self.period * (caps[0] + self.spec.lookahead * caps[1])
    }

    /// The look-ahead point of `pose`.
    #[inline]
    pub fn point(&self, pose: &Pose) -> [f64; 2] {
        LookAhead::of(pose, self.spec.lookahead).point
    }

    /// Whether a look-ahead point at squared distance `d2` from a robot's is
    /// within its sensing radius.
    #[inline]
    pub fn senses(&self, d2: f64) -> bool {
        self.spec.sensing_radius.is_none_or(|r| d2 <= r * r)
    }

    /// The command of the robot at `pose` with body `body`, given its
    /// controller's `nominal` command and the look-ahead points `neighbours` of
    /// the robots it senses (itself excluded). `scratch` holds the program's
    /// constraints.
    pub fn filter(
        &self,
        pose: &Pose,
        nominal: Twist,
        body: &Body,
        neighbours: &[[f64; 2]],
        held_back: bool,
        scratch: &mut Vec<HalfPlane>,
    ) -> Filtered {
        let l = self.spec.lookahead;
        let (gamma, period) = (self.spec.gamma, self.period);
        let robot = LookAhead::of(pose, l);
        let limited = body.limit(nominal);
        let z_nominal = [limited.v, l * limited.omega];
        let u_nominal = robot.velocity(z_nominal);

        scratch.clear();
        let mut u_target = u_nominal;
        let band = YIELD_BAND * self.pair;
        for &q in neighbours {
            let d = [robot.point[0] - q[0], robot.point[1] - q[1]];
            let norm = d[0].hypot(d[1]);
            if norm < band && norm > 0.0 {
                let n = [d[0] / norm, d[1] / norm];
                let approach = (-(n[0] * u_nominal[0] + n[1] * u_nominal[1])).max(0.0);
                let w = ((band - norm) / (band - self.pair)).min(1.0);
                u_target[0] -= w * approach * n[1];
                u_target[1] += w * approach * n[0];
            }
            scratch.extend(disc(&robot, q, self.pair, 0.5, gamma, period));
        }
        for o in &self.spec.obstacles {
            let d2 =
                (robot.point[0] - o.center[0]).powi(2) + (robot.point[1] - o.center[1]).powi(2);
            let edge = (d2.sqrt() - o.radius).max(0.0);
            if self.senses(edge * edge) {
                scratch.extend(disc(
                    &robot,
                    o.center,
                    o.radius + self.clearance,
                    1.0,
                    gamma,
                    period,
                ));
            }
        }
        if let Some([x0, x1, y0, y1]) = self.spec.boundary {
            let r = self.clearance;
            for (normal, offset) in [
                ([1.0, 0.0], x0 + r),
                ([-1.0, 0.0], -(x1 - r)),
                ([0.0, 1.0], y0 + r),
                ([0.0, -1.0], -(y1 - r)),
            ] {
                scratch.extend(wall(&robot, normal, offset, gamma, period));
            }
        }
        limits(body, l, scratch);

        if held_back {
            // Held back at its last sample: step aside to the right.
            let [x, y] = u_target;
            let (sin, cos) = SIDESTEP.sin_cos();
            u_target = [cos * x + sin * y, -sin * x + cos * y];
        }
        // Unbiased, the nominal z itself, so that a command no constraint binds
        // comes back bit for bit.
        let biased = u_target != u_nominal;
        let target = if biased {
            robot.command(u_target)
        } else {
            z_nominal
        };
        let (z, infeasible) = match nearest(target, scratch) {
            Some(z) => (z, false),
            None => ([0.0, 0.0], true),
        };
        // Within the limits but for rounding in `ω = z₂/l`, which the body's
        // own limit removes: a scaling towards the stop, which every barrier
        // constraint keeps (they hold at 0 and at z, so on the segment).
        let twist = if z == z_nominal {
            nominal
        } else {
            body.limit(Twist {
                v: z[0],
                omega: z[1] / l,
            })
        };
        let changed = z != z_nominal;
        let speed = |z: [f64; 2]| z[0].hypot(z[1]);
        Filtered {
            twist,
            changed,
            infeasible,
            blocked: changed && speed(z) < 0.1 * speed(z_nominal),
        }
    }
}

/// The body's static limits on `z = (v, l·ω)`: `|v| ≤ v̄`, `|l·ω| ≤ l·ω̄`, and
/// each wheel `|v ± (W/2l)·(l·ω)| ≤ r·ω_max`.
fn limits(body: &Body, l: f64, out: &mut Vec<HalfPlane>) {
    for (a, b) in [
        ([1.0, 0.0], body.max_speed),
        ([0.0, 1.0], body.max_turn_rate.map(|w| l * w)),
    ] {
        if let Some(b) = b {
            out.extend(HalfPlane::new(a, b));
            out.extend(HalfPlane::new([-a[0], -a[1]], b));
        }
    }
    if let Some(w) = body.wheels {
        let k = 0.5 * w.separation / l;
        let top = w.top_speed();
        for a in [[1.0, k], [1.0, -k], [-1.0, k], [-1.0, -k]] {
            out.extend(HalfPlane::new(a, top));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> SafetySpec {
        SafetySpec {
            distance: 0.3,
            gamma: 100.0,
            lookahead: 0.05,
            sensing_radius: None,
            boundary: None,
            obstacles: Vec::new(),
        }
    }

    /// Nothing near: the command is the nominal one, bit for bit.
    #[test]
    fn nothing_near_leaves_the_command() {
        let f = SafetyFilter::new(spec(), 0.01, [1.0, 2.0]);
        let nominal = Twist {
            v: 0.7,
            omega: -0.3,
        };
        let out = f.filter(
            &Pose::new(0.0, 0.0, 0.4),
            nominal,
            &Body::UNICYCLE,
            &[[10.0, 10.0]],
            false,
            &mut Vec::new(),
        );
        assert_eq!(out.twist, nominal);
        assert!(!out.changed && !out.infeasible && !out.blocked);
    }

    /// The margins by hand: ε = ½·0.1²·2·(1 + 0.05·2) = 0.011 m.
    #[test]
    fn margins_by_hand() {
        let f = SafetyFilter::new(spec(), 0.1, [1.0, 2.0]);
        assert!((f.drift() - 0.011).abs() < 1e-15);
        assert!((f.pair_distance() - (0.3 + 0.1 + 0.044)).abs() < 1e-15);
        assert!((f.clearance() - (0.15 + 0.05 + 0.022)).abs() < 1e-15);
    }

    /// A spec with a small gain and a one-second period, so that the cubic
    /// binds, and caps `(1, 0)`: no turning, so `ε = 0`.
    fn slow(extra: impl FnOnce(&mut SafetySpec)) -> SafetyFilter {
        let mut s = SafetySpec {
            gamma: 0.01,
            ..spec()
        };
        extra(&mut s);
        SafetyFilter::new(s, 1.0, [1.0, 0.0])
    }

    /// Driving at 1 m/s towards a robot 1.5 m ahead (beyond the yield band
    /// `3D = 1.2 m`): with `D = 0.3 + 2·0.05 = 0.4`, `h = 1.5² − 0.4² = 2.09`,
    /// `α(h) = min(0.01·h³, h/1)`, and its half of the pair's budget,
    /// `−2(p_i − p_j)·u = 3·v ≤ α/2`: `v = 0.01·2.09³/6`, `ω` untouched.
    #[test]
    fn pair_barrier_by_hand() {
        let f = slow(|_| {});
        assert_eq!(f.pair_distance(), 0.4);
        let me = Pose::new(0.0, 0.0, 0.0);
        let ahead = f.point(&Pose::new(1.5, 0.0, 0.0));
        let out = f.filter(
            &me,
            Twist { v: 1.0, omega: 0.0 },
            &Body::UNICYCLE,
            &[ahead],
            false,
            &mut Vec::new(),
        );
        let v = 0.01 * 2.09f64.powi(3) / 6.0;
        assert!((out.twist.v - v).abs() < 1e-15, "{out:?} against {v}");
        assert_eq!(out.twist.omega, 0.0);
        // Under a tenth of its nominal speed: held back.
        assert!(out.changed && !out.infeasible && out.blocked);
    }

    /// An obstacle of radius 0.5 m centred 2 m ahead of the robot's centre:
    /// the point is 1.95 m from its centre, the barrier radius `0.5 + 0.15 +
    /// 0.05 = 0.7`, `h = 1.95² − 0.7² = 3.3125`, the whole budget: `3.9·v ≤
    /// 0.01·h³`.
    #[test]
    fn obstacle_barrier_by_hand() {
        let f = slow(|s| {
            s.obstacles = vec![Obstacle {
                center: [2.0, 0.0],
                radius: 0.5,
            }]
        });
        let out = f.filter(
            &Pose::new(0.0, 0.0, 0.0),
            Twist { v: 1.0, omega: 0.0 },
            &Body::UNICYCLE,
            &[],
            false,
            &mut Vec::new(),
        );
        let v = 0.01 * 3.3125f64.powi(3) / 3.9;
        assert!((out.twist.v - v).abs() < 1e-15, "{out:?} against {v}");
        assert_eq!(out.twist.omega, 0.0);
    }

    /// The arena's east wall 1 m ahead: inset by `0.15 + 0.05 = 0.2`, the
    /// point is `h = 0.8 − 0.05 = 0.75` m inside it, and `u_x = v ≤ 0.01·h³`.
    /// Driving away from it (west) is not held back at all.
    #[test]
    fn wall_barrier_by_hand() {
        let f = slow(|s| s.boundary = Some([-5.0, 1.0, -5.0, 5.0]));
        let east = Twist { v: 1.0, omega: 0.0 };
        let out = f.filter(
            &Pose::new(0.0, 0.0, 0.0),
            east,
            &Body::UNICYCLE,
            &[],
            false,
            &mut Vec::new(),
        );
        let v = 0.01 * 0.75f64.powi(3);
        assert!((out.twist.v - v).abs() < 1e-15, "{out:?} against {v}");
        let back = f.filter(
            &Pose::new(0.0, 0.0, 0.0),
            Twist {
                v: -1.0,
                omega: 0.0,
            },
            &Body::UNICYCLE,
            &[],
            false,
            &mut Vec::new(),
        );
        assert_eq!(
            back.twist,
            Twist {
                v: -1.0,
                omega: 0.0
            }
        );
        assert!(!back.changed);
    }

    /// Head-on within the yield band, both robots turn to their right, and
    /// the pair constraint keeps each from closing more than its half.
    #[test]
    fn head_on_robots_both_turn_right() {
        let f = SafetyFilter::new(spec(), 0.01, [1.0, 2.0]);
        let (a, b) = (
            Pose::new(-0.4, 0.0, 0.0),
            Pose::new(0.4, 0.0, std::f64::consts::PI),
        );
        let nominal = Twist { v: 1.0, omega: 0.0 };
        let ta = f.filter(
            &a,
            nominal,
            &Body::UNICYCLE,
            &[f.point(&b)],
            false,
            &mut Vec::new(),
        );
        let tb = f.filter(
            &b,
            nominal,
            &Body::UNICYCLE,
            &[f.point(&a)],
            false,
            &mut Vec::new(),
        );
        // Right of east is south (ω < 0 for a facing east), right of west is
        // north (ω < 0 for b facing west too): mirror images.
        assert!(
            ta.twist.omega < 0.0 && tb.twist.omega < 0.0,
            "{ta:?} {tb:?}"
        );
        assert!(
            (ta.twist.v - tb.twist.v).abs() < 1e-12
                && (ta.twist.omega - tb.twist.omega).abs() < 1e-12
        );
    }

    /// A robot held back at its last sample turns its target to the right.
    #[test]
    fn held_back_robots_step_aside() {
        let f = SafetyFilter::new(spec(), 0.01, [1.0, 2.0]);
        let me = Pose::new(0.0, 0.0, 0.0);
        let out = f.filter(
            &me,
            Twist { v: 0.5, omega: 0.0 },
            &Body::UNICYCLE,
            &[],
            true,
            &mut Vec::new(),
        );
        // û = (0.5, 0) turned by −60°: z = (0.25, −0.433), so ω = −0.433/0.05.
        assert!((out.twist.v - 0.25).abs() < 1e-12, "{out:?}");
        assert!(
            (out.twist.omega + 0.5 * 3f64.sqrt() / 2.0 / 0.05).abs() < 1e-9,
            "{out:?}"
        );
    }

    /// The wheels bound the command: a unicycle asked to spin beyond what its
    /// wheels allow near a wall is brought within them.
    #[test]
    fn wheels_are_constraints() {
        let body = Body {
            wheels: Some(crate::model::body::Wheels {
                radius: 0.05,
                separation: 0.2,
                max_speed: 10.0,
            }),
            ..Body::UNICYCLE
        };
        let f = SafetyFilter::new(spec(), 0.01, [0.5, 5.0]);
        let out = f.filter(
            &Pose::new(0.0, 0.0, 0.0),
            Twist { v: 0.1, omega: 0.0 },
            &body,
            &[],
            true,
            &mut Vec::new(),
        );
        let [r, l] = body.wheel_speeds(out.twist).unwrap();
        assert!(r.abs() <= 10.0 + 1e-9 && l.abs() <= 10.0 + 1e-9, "{out:?}");
    }
}
