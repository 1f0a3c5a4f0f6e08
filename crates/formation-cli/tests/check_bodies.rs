//! `formation check` of scenarios with robot bodies (docs/scenario-format.md §3,
//! `[robot]`): the bodies and the warnings are printed, and nothing changes for
//! a scenario without them. (What the lines say is tested with the loader, in
//! crates/formation/tests/scenario_validation.rs.)

#[path = "../../formation/tests/common/mod.rs"]
mod common;

use common::{BASE, scratch};
use std::process::Command;

/// `formation check` of `text`, written as `name`: its exit status and stdout.
fn check(name: &str, text: &str) -> (Option<i32>, String) {
    let dir = scratch("check_bodies", name);
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_formation"))
        .arg("check")
        .arg(&file)
        .current_dir(&dir)
        .output()
        .expect("start the formation binary");
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stdout).into_owned(),
    )
}

#[test]
fn check_prints_the_bodies_and_their_warnings() {
    let text = format!(
        "{BASE}\n[robot]\nmodel = \"differential_drive\"\nwheel_radius = 0.033\nwheel_separation = 0.160\nmax_wheel_speed = 6.67\nmax_speed = 0.22\nmax_turn_rate = 2.84\n"
    );
    let (status, stdout) = check("burger", &text);
    assert_eq!(status, Some(0), "{stdout}");
    for line in [
        "  followers: 3\n  bodies: differential drive r = 0.033 m, W = 0.16 m, wheels ≤ 6.67 rad/s, |v| ≤ 0.22 m/s, |ω| ≤ 2.751 rad/s, scale\n",
        "  warning: robot.max_turn_rate = 2.84 rad/s is unreachable: the wheels allow 2.751 rad/s, which is the limit that acts\n",
        "  Assumption 2: holds",
    ] {
        assert!(stdout.contains(line), "no {line:?} in\n{stdout}");
    }
}

#[test]
fn check_of_ideal_unicycles_says_nothing_of_bodies() {
    let (status, stdout) = check("base", BASE);
    assert_eq!(status, Some(0), "{stdout}");
    assert!(stdout.contains("  followers: 3\n  mode: "), "{stdout}");
    assert!(
        !stdout.contains("bod") && !stdout.contains("warning"),
        "{stdout}"
    );
}
