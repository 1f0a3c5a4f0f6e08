//! What the deployment tests share.

use serde_json::Value;
use std::fmt::Debug;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `paper-formation` preset's file.
pub const PRESET: &str =
    include_str!("../../../formation/src/scenario/presets/paper-formation.toml");

/// The `formation` program under test.
pub fn formation() -> Command {
    Command::new(env!("CARGO_BIN_EXE_formation"))
}

/// A fresh folder of this test process for `label`.
pub fn temp_dir(label: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("formation-deploy-{label}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `command`, which must succeed; its output.
pub fn run_ok(command: &mut Command) -> Output {
    succeeded(command.output().unwrap(), &command)
}

/// `out`, the output of `what`, which must have succeeded.
pub fn succeeded(out: Output, what: &dyn Debug) -> Output {
    assert!(
        out.status.success(),
        "{what:?}\nstdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The JSON file at `path`.
pub fn json(path: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(path).unwrap()).unwrap()
}

/// Whether a process of this pid still runs the formation program.
pub fn formation_process_alive(pid: u64) -> bool {
    fs::read(format!("/proc/{pid}/cmdline"))
        .is_ok_and(|c| String::from_utf8_lossy(&c).contains("formation"))
}

/// A loopback endpoint nobody listens on now: `tcp/…`, or `quic/…` (UDP).
pub fn free_endpoint(scheme: &str) -> String {
    let port = if scheme == "quic" {
        let s = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
        s.local_addr().unwrap().port()
    } else {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    format!("{scheme}/127.0.0.1:{port}")
}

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
