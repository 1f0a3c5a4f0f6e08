//! What the robots' limits did over a run (docs/method.md §1.3, §10): the
//! `limits` object of `summary.json`, present only when some robot's body is not
//! the ideal unicycle.

use crate::dynamics::bodies::Bodies;
use crate::metrics::summary::PER_FOLLOWER_LIST_UP_TO;
use crate::model::robot::Robot;
use serde::{Deserialize, Serialize};

/// The team-level `limits` object of `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitsSummary {
    /// Robots whose body is not the ideal unicycle.
    pub robots_with_limits: usize,
    /// Of those, the robots a limit acted on at least once.
    pub robots_saturated: usize,
    /// The largest fraction of the steps during which a robot's limits acted.
    pub max_saturated_fraction: f64,
    /// The largest wheel speed of any robot, rad/s (0 without wheels).
    pub max_wheel_speed: f64,
    /// The largest wheel torque of any robot, N·m (0 without dynamics).
    pub max_torque: f64,
    /// Each robot with limits, leader first (when there are at most
    /// [`PER_FOLLOWER_LIST_UP_TO`] of them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub per_robot: Option<Vec<RobotLimits>>,
}

/// One robot's line of [`LimitsSummary`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotLimits {
    /// "leader" or "follower N".
    pub robot: String,
    /// Fraction of the steps during which a limit acted.
    pub saturated_fraction: f64,
    /// Largest `|ω_R|, |ω_L|`, rad/s (differential drive only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_wheel_speed: Option<f64>,
    /// Its `max_wheel_speed`, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_speed_limit: Option<f64>,
    /// Largest `|τ_R|, |τ_L|`, N·m (with dynamics only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_torque: Option<f64>,
    /// Its `max_torque`, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<f64>,
    /// Largest `|v|` it moved at, m/s.
    pub max_speed: f64,
    /// Largest `|ω|` it moved at, rad/s.
    pub max_turn_rate: f64,
}

impl LimitsSummary {
    /// The summary of `bodies` (by team number); `None` when all are ideal.
    pub fn of(bodies: &Bodies) -> Option<Self> {
        if bodies.is_ideal() {
            return None;
        }
        let steps = bodies.steps().max(1) as f64;
        let limited: Vec<usize> = (0..bodies.len())
            .filter(|&k| !bodies.body(k).is_ideal())
            .collect();
        let fold = |f: &dyn Fn(usize) -> f64| limited.iter().map(|&k| f(k)).fold(0.0, f64::max);
        let robot = |k: usize| {
            let (r, b) = (bodies.record(k), bodies.body(k));
            RobotLimits {
                robot: Robot::numbered(k)
                    .to_string()
                    .trim_start_matches("the ")
                    .to_owned(),
                saturated_fraction: r.saturated_steps as f64 / steps,
                max_wheel_speed: b.wheels.map(|_| r.max_wheel_speed),
                wheel_speed_limit: b.wheels.map(|w| w.max_speed),
                max_torque: b.drive.map(|_| r.max_torque),
                torque_limit: b.drive.map(|d| d.max_torque),
                max_speed: r.max_speed,
                max_turn_rate: r.max_turn_rate,
            }
        };
        Some(Self {
            robots_with_limits: limited.len(),
            robots_saturated: limited
                .iter()
                .filter(|&&k| bodies.record(k).saturated_steps > 0)
                .count(),
            max_saturated_fraction: fold(&|k| bodies.record(k).saturated_steps as f64) / steps,
            max_wheel_speed: fold(&|k| bodies.record(k).max_wheel_speed),
            max_torque: fold(&|k| bodies.record(k).max_torque),
            per_robot: (limited.len() <= PER_FOLLOWER_LIST_UP_TO)
                .then(|| limited.iter().map(|&k| robot(k)).collect()),
        })
    }
}
