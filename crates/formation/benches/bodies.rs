//! The cost of a robot's body (docs/method.md §1.3) per robot-step: one
//! actuator step for each kind of body, and a team of four robots run with and
//! without bodies, continuously and as sampled-data agents at 10 Hz (the
//! difference of the two, divided by 4 robots × 30 000 steps, is the body's
//! share of a robot-step in a run).

use criterion::{Criterion, criterion_group, criterion_main};
use formation::model::body::Body;
use formation::model::drive::Drive;
use formation::model::unicycle::Twist;
use formation::scenario::Scenario;
use formation::scenario::presets;
use formation::sim::simulation::{Discard, Simulation};
use std::hint::black_box;

/// A Burger's wheels and caps, without its acceleration limits.
const BURGER: Body = Body {
    max_accel: None,
    max_turn_accel: None,
    ..Body::TURTLEBOT3_BURGER
};

fn bodies() -> [(&'static str, Body); 4] {
    let limited = Body {
        max_accel: Some(2.5),
        max_turn_accel: Some(8.0),
        ..BURGER
    };
    let dynamic = Body {
        drive: Some(Drive {
            com_offset: 0.01,
            ..Drive::TURTLEBOT3_BURGER
        }),
        ..limited
    };
    [
        ("unicycle", Body::UNICYCLE),
        ("wheels", BURGER),
        ("rate-limited", limited),
        ("torque", dynamic),
    ]
}

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("body-step");
    // Commands that saturate about half of the time.
    let commands: Vec<Twist> = (0..1024)
        .map(|k| {
            let x = f64::from(k) * 0.37;
            Twist {
                v: 0.3 * x.sin(),
                omega: 4.0 * (1.3 * x).cos(),
            }
        })
        .collect();
    for (name, body) in bodies() {
        group.bench_function(name, |b| {
            let mut state = Twist::default();
            let mut k = 0;
            b.iter(|| {
                let a = body.step(state, commands[k & 1023], 1e-3);
                state = a.twist;
                k += 1;
                black_box(a)
            })
        });
    }
    group.finish();
}

fn team(c: &mut Criterion) {
    let preset = presets::find("paper-formation").map_or("", |p| p.toml);
    let slow = preset
        .replacen("duration = 300.0", "duration = 30.0", 1)
        .replacen("v = \"3.25 - 0.25*cos(0.24*t)\"", "v = \"0.15\"", 1);
    let mut group = c.benchmark_group("team-30s");
    group.sample_size(10);
    for (mode, text) in [
        ("continuous", slow.clone()),
        ("sampled-10hz", format!("{slow}\n[network]\nperiod = 0.1\n")),
    ] {
        for (name, body) in bodies() {
            let mut scenario =
                Scenario::from_toml(&text, "bench", "bench").expect("the bench scenario is valid");
            scenario.leader.body = body;
            for f in &mut scenario.followers {
                f.body = body;
            }
            group.bench_function(format!("{mode}/{name}"), |b| {
                b.iter(|| {
                    let s = Simulation::of(&scenario, false).and_then(|s| s.run(&mut Discard));
                    black_box(s.unwrap_or_else(|e| panic!("{mode}/{name} failed: {e}")))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, step, team);
criterion_main!(benches);
