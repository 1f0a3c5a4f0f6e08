//! What the robots' limits did over a run (docs/method.md §1.3, §10): the
//! [`LimitsSummary`] of a team's bodies, the `limits` object of `summary.json`,
//! present only when some robot's body is not the ideal unicycle.

use crate::dynamics::bodies::Bodies;
use crate::metrics::summary::{LimitsSummary, PER_FOLLOWER_LIST_UP_TO, RobotLimits};
use crate::model::robot::Robot;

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
