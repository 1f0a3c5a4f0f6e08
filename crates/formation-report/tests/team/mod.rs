//! Large teams: a scenario of many followers written out, and its run folder
//! in either time-series format.

use formation::io::output::{Columns, Extras, RunOutput};
use formation::scenario::Scenario;
use formation::sim::simulation::Simulation;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A scenario `name` of `n` followers in a square grid behind the leader (1.5 m
/// apart), each starting a little off its formation point; 1 s at dt = 0.01 s, a row every
/// 0.05 s. Distributed over the path leader → 1, 1–2, …, (n−1)–n unless
/// `global`.
pub fn scenario(name: &str, n: usize, global: bool) -> String {
    let mode = if global { "global" } else { "distributed" };
    let mut toml = format!(
        "name = \"{name}\"\nduration = 1.0\ndt = 0.01\nsample = 0.05\n\n\
         [reference]\npose = [0.5, 1.0, 0.6]\nv = \"3 - 0.25*cos(0.24*t)\"\nomega = \"0.3*cos(0.2*t)\"\n\n\
         [leader]\npose = [0.6, 1.1, 0.6]\ncontroller = \"bioinspired\"\ngains = [0.5, 1.6, 2.0]\n\n\
         [estimator]\nmode = \"{mode}\"\nalpha = 20.0\nbeta = 5.0\n"
    );
    let (c, s) = (0.6f64.cos(), 0.6f64.sin());
    let width = (1..=n).find(|w| w * w >= n).unwrap_or(1);
    for i in 1..=n {
        let (row, column) = ((i - 1) / width, (i - 1) % width);
        let offset = [
            -1.5 * (row + 1) as f64,
            1.5 * (column as f64 - (width - 1) as f64 / 2.0),
        ];
        let jitter = 0.1 * (i % 5) as f64;
        let x = 0.6 + offset[0] * c - offset[1] * s + jitter;
        let y = 1.1 + offset[0] * s + offset[1] * c - 0.5 * jitter;
        let _ = write!(
            toml,
            "\n[[follower]]\npose = [{x:?}, {y:?}, {:?}]\noffset = [{:?}, {:?}]\n\
             estimate = [0.5, 1.0, 0.5]\ncontroller = \"bioinspired\"\ngains = [2.0, 3.0, 5.0]\n",
            0.6 - jitter,
            offset[0],
            offset[1]
        );
    }
    if !global && n > 0 {
        let edges: Vec<String> = (1..n).map(|i| format!("[{i}, {}]", i + 1)).collect();
        let _ = write!(
            toml,
            "\n[topology]\nleader = [1]\nedges = [{}]\n",
            edges.join(", ")
        );
    }
    toml
}

/// Runs `toml` into `dir/<folder>` with `columns`, as `formation run` does;
/// returns the folder.
pub fn run(dir: &Path, folder: &str, toml: &str, columns: &Columns) -> PathBuf {
    let scenario = Scenario::from_toml(toml, folder, folder).unwrap();
    let out = dir.join(folder);
    let offsets: Vec<[f64; 2]> = scenario.followers.iter().map(|f| f.offset).collect();
    let mut output = RunOutput::create(&out, &offsets, columns, &Extras::default()).unwrap();
    let summary = Simulation::new(&scenario)
        .unwrap()
        .run(output.recorder())
        .unwrap();
    output.finish(&summary, toml).unwrap();
    out
}
