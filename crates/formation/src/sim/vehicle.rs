//! One robot on its own (docs/method.md §18): its body and unicycle
//! kinematics integrated at the scenario's `dt` by the scenario's integrator
//! under a command of time — what the plant does for each robot of a team, for
//! a process that moves one robot alone: a simulated robot driver, and a
//! leader's agent that computes the reference robot on its own clock.
//!
//! The plant's integration of a team is elementwise per robot (each robot's
//! rate depends on its own pose and command only), so a robot integrated
//! alone from the same start, under the same commands, with the same method
//! and step, follows the same poses as in the team.
//!
//! As in [`Bodies`], a body with a state steps once per integration step, at
//! the step's first evaluation, and moves at that velocity over the step;
//! the other evaluations of a body without one move it at its limited command
//! of their own time.

use crate::dynamics::bodies::Bodies;
use crate::dynamics::integrator::{Integrator, Method};
use crate::model::actuator::Actuation;
use crate::model::body::Body;
use crate::model::unicycle::{Pose, Twist, kinematics};

/// A robot integrated on its own: pose (m, m, rad, world frame), body state
/// and its step count; time is `steps · dt` from its start.
#[derive(Debug, Clone)]
pub struct Vehicle {
    state: [f64; 3],
    k1: [f64; 3],
    integrator: Integrator,
    body: Bodies,
    velocity: Twist,
    dt: f64,
    steps: u64,
}

impl Vehicle {
    /// A robot at `pose` at time 0, at rest, with `body`, integrated by
    /// `method` every `dt` s.
    pub fn new(pose: Pose, body: Body, method: Method, dt: f64) -> Self {
        Self {
            state: [pose.x, pose.y, pose.theta],
            k1: [0.0; 3],
            integrator: Integrator::new(method, 3),
            body: Bodies::new(vec![body], dt),
            velocity: Twist::default(),
            dt,
            steps: 0,
        }
    }

    /// Its pose now.
    pub fn pose(&self) -> Pose {
        Pose::new(self.state[0], self.state[1], self.state[2])
    }

    /// Its time now, s: whole steps since its start.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// The velocity it moved at over its last step (its command, limited by
    /// its body, or its body's state).
    pub fn velocity(&self) -> Twist {
        self.velocity
    }

    /// Integrates whole steps while the next one ends at or before `until`
    /// (s), under `command(t)`: evaluated at each stage's time for a body
    /// without a state — the reference robot's `(v_r(t), ω_r(t))` — while a
    /// robot holding one command returns it whatever `t`.
    pub fn advance(&mut self, until: f64, mut command: impl FnMut(f64) -> Twist) {
        let dt = self.dt;
        while (self.steps + 1) as f64 * dt <= until + 1e-9 * dt {
            let t = self.time();
            let Self {
                state,
                k1,
                integrator,
                body,
                velocity,
                ..
            } = self;
            body.begin_step();
            let mut rate = |t: f64, y: &[f64], dy: &mut [f64]| {
                let wanted = command(t);
                let twist = if body.is_ideal() {
                    wanted
                } else {
                    body.actuate(0, wanted, &mut Actuation::default())
                };
                body.end_evaluation();
                let r = kinematics(&Pose::new(y[0], y[1], y[2]), twist);
                dy.copy_from_slice(&[r.x, r.y, r.theta]);
                twist
            };
            *velocity = rate(t, state, k1);
            integrator.complete_step(
                |t, y, dy| {
                    rate(t, y, dy);
                },
                t,
                dt,
                state,
                k1,
            );
            self.steps += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::closed_loop::{Snapshot, VelocityProfile};
    use crate::scenario::source::Source;
    use crate::sim::simulation::{Recorder, Simulation};

    #[test]
    fn a_straight_run_at_constant_speed_ends_where_the_hand_says() {
        let mut v = Vehicle::new(Pose::new(1.0, 2.0, 0.0), Body::default(), Method::Rk4, 0.01);
        v.advance(2.0, |_| Twist { v: 0.5, omega: 0.0 });
        assert_eq!(v.time(), 2.0);
        assert!((v.pose().x - 2.0).abs() < 1e-12 && v.pose().y == 2.0);
        // Not past `until`: a step that would end after it is not taken.
        v.advance(2.005, |_| Twist { v: 0.5, omega: 0.0 });
        assert_eq!(v.time(), 2.0);
    }

    #[test]
    fn a_circle_closes_within_rk4s_error() {
        // ω = 1 rad/s, v = 1 m/s: a unit circle, back at the start after 2π s.
        let mut v = Vehicle::new(Pose::new(0.0, 0.0, 0.0), Body::default(), Method::Rk4, 1e-3);
        let turn = Twist { v: 1.0, omega: 1.0 };
        let steps = (std::f64::consts::TAU / 1e-3).round();
        v.advance(steps * 1e-3, |_| turn);
        let p = v.pose();
        let end = steps * 1e-3;
        // The exact pose after `end` s on the unit circle.
        let (s, c) = end.sin_cos();
        assert!(
            (p.x - s).abs() < 1e-10 && (p.y - (1.0 - c)).abs() < 1e-10,
            "{p:?}"
        );
    }

    /// Keeps the reference robot's pose of the last output row.
    struct LastReference(Option<(f64, Pose)>);

    impl Recorder for LastReference {
        fn record(&mut self, s: &Snapshot, _: f64) -> std::io::Result<()> {
            self.0 = Some((s.t, s.reference_pose()));
            Ok(())
        }
    }

    #[test]
    fn the_reference_integrated_alone_is_the_teams_to_the_bit() {
        // The simulator's reference robot, integrated with the whole team,
        // against the same robot integrated here alone.
        let (mut scenario, _) = Source::preset("paper-formation")
            .unwrap()
            .load(&[])
            .unwrap();
        scenario.duration = 5.0;
        let mut last = LastReference(None);
        Simulation::new(&scenario).unwrap().run(&mut last).unwrap();
        let (t, reference) = last.0.expect("the run records rows");
        assert!(t > 4.0, "{t}");
        let r = &scenario.reference;
        let mut alone = Vehicle::new(r.pose, Body::default(), scenario.integrator, scenario.dt);
        alone.advance(t, |t| r.at(t));
        assert_eq!(alone.time(), t);
        assert_eq!(alone.pose(), reference);
    }
}
