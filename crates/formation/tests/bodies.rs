//! Robot bodies (docs/method.md §1.1–1.3): over random bodies and commands, and
//! over random teams run in every mode, no velocity a body moves at, no wheel
//! speed, no acceleration and no torque ever exceeds its limit (to rounding).

use formation::model::body::{Body, Saturation, Wheels};
use formation::model::drive::Drive;
use formation::model::unicycle::Twist;
use formation::scenario::Scenario;
use formation::scenario::presets;
use formation::sim::simulation::{Discard, Simulation};
use proptest::prelude::*;

/// Relative slack for rounding.
const ROUND: f64 = 1e-9;

fn within(value: f64, cap: Option<f64>) -> bool {
    cap.is_none_or(|c| value.abs() <= c * (1.0 + ROUND) + 1e-12)
}

fn option(x: impl Strategy<Value = f64>) -> impl Strategy<Value = Option<f64>> {
    prop_oneof![Just(None), x.prop_map(Some)]
}

/// A random body: a capped unicycle, or a differential drive with random caps,
/// policy and (physically consistent: [`Body::offset_torque`] within
/// `max_torque`) dynamics.
fn body() -> impl Strategy<Value = Body> {
    let caps = (
        option(0.05..2.0f64),
        option(0.3..6.0f64),
        option(0.3..5.0f64),
        option(1.0..20.0f64),
        prop_oneof![Just(Saturation::Scale), Just(Saturation::Clip)],
    );
    let wheels = option(0.02..0.1f64).prop_flat_map(|r| {
        (Just(r), 0.1..0.5f64, 3.0..20.0f64).prop_map(|(r, w, m)| {
            r.map(|radius| Wheels {
                radius,
                separation: w,
                max_speed: m,
            })
        })
    });
    let drive = option(0.5..5.0f64).prop_flat_map(|mass| {
        (
            Just(mass),
            0.001..0.1f64,
            -0.05..0.05f64,
            0.2..3.0f64,
            2.0..30.0f64,
        )
            .prop_map(|(m, inertia, d, max_torque, gain)| {
                m.map(|mass| Drive {
                    mass,
                    inertia,
                    com_offset: d,
                    max_torque,
                    gain,
                })
            })
    });
    (caps, wheels, drive).prop_map(|((vs, ws, a, aw, saturation), wheels, drive)| {
        let mut b = Body {
            wheels,
            max_speed: vs,
            max_turn_rate: ws,
            max_accel: a,
            max_turn_accel: aw,
            saturation,
            drive: drive.filter(|_| wheels.is_some()),
        };
        // A capped unicycle needs both caps to be meaningful for the checks.
        if b.wheels.is_none() {
            b.max_speed = b.max_speed.or(Some(1.0));
            b.max_turn_rate = b.max_turn_rate.or(Some(3.0));
        }
        if let (Some(need), Some(d)) = (b.offset_torque(), b.drive.as_mut())
            && need > d.max_torque
        {
            d.max_torque = 2.0 * need;
        }
        b
    })
}

/// Every limit of `body`, checked on one step from `before` to `a`.
fn assert_within(body: &Body, before: Twist, a: &formation::model::actuator::Actuation, dt: f64) {
    let t = a.twist;
    assert!(within(t.v, body.speed_cap()), "v {t:?} {body:?}");
    assert!(within(t.omega, body.turn_cap()), "ω {t:?} {body:?}");
    if let Some(w) = body.wheels {
        for s in w.speeds(t) {
            assert!(within(s, Some(w.max_speed)), "wheel {s} {body:?}");
        }
    }
    if body.has_state() {
        assert!(within((t.v - before.v) / dt, body.max_accel), "v̇ {body:?}");
        assert!(
            within((t.omega - before.omega) / dt, body.max_turn_accel),
            "ω̇ {body:?}"
        );
    }
    if let Some(d) = body.drive {
        for tau in a.torques {
            assert!(within(tau, Some(d.max_torque)), "τ {tau} {body:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// One body under a random sequence of commands, some far beyond every
    /// limit, some not finite-looking but huge.
    #[test]
    fn no_step_exceeds_a_limit(
        body in body(),
        commands in prop::collection::vec((-50.0..50.0f64, -200.0..200.0f64), 1..400),
        dt in prop_oneof![Just(1e-3), Just(0.01), Just(0.1)],
    ) {
        let mut state = Twist::default();
        for (v, omega) in commands {
            let a = body.step(state, Twist { v, omega }, dt);
            assert_within(&body, state, &a, dt);
            state = a.twist;
        }
    }
}

/// `paper-formation` slowed to what small robots can follow, shortened, with a
/// `[network]` section when `period` is given.
fn team(period: Option<f64>) -> Scenario {
    let base = presets::find("paper-formation")
        .map(|p| p.toml)
        .unwrap_or_default()
        .replacen("duration = 300.0", "duration = 6.0", 1)
        .replacen("v = \"3.25 - 0.25*cos(0.24*t)\"", "v = \"0.3\"", 1);
    let text = match period {
        Some(p) => format!("{base}\n[network]\nperiod = {p:?}\nlatency = 0.03\nloss = 0.1\n"),
        None => base,
    };
    Scenario::from_toml(&text, "bodies", "bodies").expect("the preset loads")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Random bodies on a team run continuously and as sampled-data agents (the
    /// deployed world steps the same plant): the summary's largest velocities,
    /// accelerations, wheel speeds and torques stay within every robot's limits.
    #[test]
    fn no_run_exceeds_a_limit(
        bodies in prop::collection::vec(body(), 4),
        period in prop_oneof![Just(None), Just(Some(0.02)), Just(Some(0.1))],
    ) {
        let mut scenario = team(period);
        scenario.leader.body = bodies[0];
        for (f, b) in scenario.followers.iter_mut().zip(&bodies[1..]) {
            f.body = *b;
        }
        let summary = match Simulation::of(&scenario, false).and_then(|s| s.run(&mut Discard)) {
            Ok(s) => s,
            // A divergence is a failure of the controller, not of the limits.
            Err(e) => return Err(TestCaseError::reject(e.to_string())),
        };
        let limits = summary.limits.clone().expect("bodies give a limits object");
        let listed = limits.per_robot.clone().unwrap_or_default();
        let mut robots = listed.iter();
        let mut check = |body: &Body, peak_v: f64, peak_w: f64, max_v: Option<(f64, f64)>| {
            if body.is_ideal() {
                return;
            }
            let line = robots.next().expect("a line per robot with limits");
            if body.has_state() {
                assert!(within(peak_v, body.max_accel), "{}: v̇ {peak_v} {body:?}", line.robot);
                assert!(within(peak_w, body.max_turn_accel), "{}: ω̇ {peak_w} {body:?}", line.robot);
            }
            assert!(within(line.max_speed, body.speed_cap()), "{}: {body:?}", line.robot);
            assert!(within(line.max_turn_rate, body.turn_cap()), "{}: {body:?}", line.robot);
            if let Some((v, w)) = max_v {
                assert!(v <= line.max_speed + 1e-12 && w <= line.max_turn_rate + 1e-12);
            }
            if let (Some(w), Some(limit)) = (line.max_wheel_speed, line.wheel_speed_limit) {
                assert!(within(w, Some(limit)), "{}: wheel {w}", line.robot);
            }
            if let (Some(t), Some(limit)) = (line.max_torque, line.torque_limit) {
                assert!(within(t, Some(limit)), "{}: torque {t}", line.robot);
            }
        };
        check(
            &bodies[0],
            summary.leader.peak_linear_accel,
            summary.leader.peak_angular_accel,
            None,
        );
        for (f, b) in summary.per_follower.iter().flatten().zip(&bodies[1..]) {
            check(b, f.peak_linear_accel, f.peak_angular_accel, Some((f.max_abs_v, f.max_abs_omega)));
        }
    }
}

/// Without bodies there is no `limits` object; with one, a robot that could not
/// follow its commands is counted as saturated.
#[test]
fn limits_object_only_with_bodies() {
    let plain = Simulation::of(&team(None), false)
        .and_then(|s| s.run(&mut Discard))
        .expect("runs");
    assert!(plain.limits.is_none());
    let mut scenario = team(None);
    scenario.followers[0].body = Body {
        max_speed: Some(0.1),
        ..Body::UNICYCLE
    };
    let s = Simulation::of(&scenario, false)
        .and_then(|s| s.run(&mut Discard))
        .expect("runs");
    let limits = s.limits.expect("a limits object");
    assert_eq!((limits.robots_with_limits, limits.robots_saturated), (1, 1));
    let line = &limits.per_robot.unwrap_or_default()[0];
    assert_eq!(line.robot, "follower 1");
    // Asked to drive at 0.3 m/s and more, it is held at 0.1 m/s all along.
    assert!((line.max_speed - 0.1).abs() < 1e-12, "{line:?}");
    assert!(line.saturated_fraction > 0.9, "{line:?}");
}
