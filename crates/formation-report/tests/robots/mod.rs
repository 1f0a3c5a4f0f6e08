//! Robots with bodies: a run of `paper-formation` slowed down to what a small
//! differential-drive robot can follow, its bodies set in Rust.

use formation::io::output::{Columns, Extras, RunOutput};
use formation::model::body::Body;
use formation::model::drive::Drive;
use formation::scenario::Scenario;
use formation::scenario::presets;
use formation::sim::simulation::Simulation;
use std::path::{Path, PathBuf};

/// A TurtleBot3 Burger-like body: differential drive (wheels of 6.67 rad/s at
/// most), speed, turn and acceleration caps, and with `dynamics` its
/// torque-level dynamics (1.4 N·m at most).
pub fn turtlebot(dynamics: bool) -> Body {
    Body {
        drive: dynamics.then_some(Drive::TURTLEBOT3_BURGER),
        ..Body::TURTLEBOT3_BURGER
    }
}

/// `paper-formation` slowed down (`v_r = 0.15` m/s), shortened to `duration`
/// seconds, its robots starting about 0.3 m from where they should be, and
/// given `bodies` (by team number; the others ideal), run into `dir/<name>`
/// with `columns` as `formation run` does;
/// returns that folder. The scenario file written is the preset's: the bodies
/// are only in the time series and the summary.
pub fn run(dir: &Path, name: &str, duration: f64, bodies: &[Body], columns: &Columns) -> PathBuf {
    let preset = presets::find("paper-formation").unwrap().toml;
    let duration_line = preset
        .lines()
        .find(|l| l.starts_with("duration = "))
        .unwrap();
    let toml = preset
        .replacen(duration_line, &format!("duration = {duration:?}"), 1)
        .replacen("v = \"3.25 - 0.25*cos(0.24*t)\"", "v = \"0.15\"", 1)
        .replacen("[2.0, 2.5, 0.6]", "[0.7, 1.1, 0.8]", 1)
        .replacen("[5.0, 2.0, 0.0]", "[-1.8, 1.2, 0.5]", 1)
        .replacen("[-3.0, 3.0, 0.5]", "[1.0, -1.5, 1.0]", 1)
        .replacen("[0.0, 0.0, -1.0]", "[-2.3, -1.6, 0.8]", 1);
    assert!(toml.contains("v = \"0.15\"") && toml.contains("[-2.3, -1.6, 0.8]"));
    let mut scenario = Scenario::from_toml(&toml, name, name).unwrap();
    for (k, &body) in bodies.iter().enumerate() {
        match k {
            0 => scenario.leader.body = body,
            k => scenario.followers[k - 1].body = body,
        }
    }
    let out = dir.join(name);
    let offsets: Vec<[f64; 2]> = scenario.followers.iter().map(|f| f.offset).collect();
    let mut output = RunOutput::create(&out, &offsets, columns, &Extras::of(&scenario)).unwrap();
    let summary = Simulation::of(&scenario, false)
        .unwrap()
        .run(output.recorder())
        .unwrap();
    output.finish(&summary, &toml).unwrap();
    out
}
