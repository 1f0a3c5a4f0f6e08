//! What the deployment tests share.

use std::fs;
use std::path::{Path, PathBuf};

/// Two followers whose places are mirrored across the leader's path: each
/// starts on the side of the other's place, so they cross each other's path
/// head-on, with a `[safety]` section keeping every centre 0.5 m from the
/// others (unicycle bodies with speed and turn-rate caps, as the filter needs).
pub fn crossing(dir: &Path) -> PathBuf {
    let path = dir.join("safety-crossing.toml");
    let text = r#"name = "safety-crossing"
description = "Two followers cross the leader's path to reach their mirrored places; the safety filter keeps them apart"
duration = 4.0
dt = 0.001
sample = 0.02

[reference]
pose = [0.0, 0.0, 0.0]
v = 1.0
omega = 0.0

[leader]
pose = [0.0, 0.0, 0.0]
controller = "bioinspired"
gains = [0.5, 1.6, 2.0]

[shunting]
a = 1.0
b = 1.0
d = 1.0

[estimator]
mode = "distributed"
xi = [1.0, 1.0, 1.0]
alpha = 20.0
beta = 5.0
sign_width = 0.0

[robot]
model = "unicycle"
max_speed = 3.0
max_turn_rate = 4.0

[[follower]]
pose = [-2.0, -1.5, 0.0]
offset = [-2.0, 1.5]
estimate = [0.0, 0.0, 0.0]
controller = "bioinspired"
gains = [2.0, 3.0, 5.0]

[[follower]]
pose = [-2.0, 1.5, 0.0]
offset = [-2.0, -1.5]
estimate = [0.0, 0.0, 0.0]
controller = "bioinspired"
gains = [2.0, 3.0, 5.0]

[topology]
leader = [1, 2]
edges = [[1, 2]]

[network]
period = 0.02

[safety]
filter = "cbf"
distance = 0.5
"#;
    fs::write(&path, text).unwrap();
    path
}
