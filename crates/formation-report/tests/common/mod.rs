//! Shared test fixtures: run folders written the way `formation run` writes them.

use formation::io::output::{Columns, Extras, RunOutput};
use formation::scenario::Scenario;
use formation::scenario::presets;
use formation::sim::simulation::Simulation;
use std::path::PathBuf;

/// A fresh, empty folder under the system's temporary directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("formation-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `preset` shortened to `duration` seconds into `dir/<preset>` and returns
/// that folder.
pub fn run_folder(dir: &std::path::Path, preset: &str, duration: f64) -> PathBuf {
    let toml = presets::find(preset).unwrap().toml.replacen(
        &duration_line(preset),
        &format!("duration = {duration:?}"),
        1,
    );
    let scenario = Scenario::from_toml(&toml, preset, preset).unwrap();
    let out = dir.join(preset);
    let offsets: Vec<[f64; 2]> = scenario.followers.iter().map(|f| f.offset).collect();
    let mut output = RunOutput::create(&out, &offsets, &Columns::Full, &Extras::default()).unwrap();
    let summary = Simulation::new(&scenario)
        .unwrap()
        .run(output.recorder())
        .unwrap();
    output.finish(&summary, &toml).unwrap();
    out
}

fn duration_line(preset: &str) -> String {
    let toml = presets::find(preset).unwrap().toml;
    toml.lines()
        .find(|l| l.starts_with("duration = "))
        .unwrap()
        .to_owned()
}
