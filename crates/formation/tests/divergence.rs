//! A run that diverges while every number stays finite stops with
//! [`RunError::Diverged`] (docs/method.md §8), naming the robot, the quantity
//! and the time, instead of summarizing states of 1e150 m.

use formation::scenario::Scenario;
use formation::sim::simulation::{Discard, Simulation};
use formation::sim::system::{
    HEADING_BOUND, POSITION_BOUND, RunError, SPEED_BOUND, TURN_RATE_BOUND,
};

/// One backstepping follower behind an open-loop leader, global information (no
/// estimator), integrated by explicit Euler at `dt = 0.05` s. The along-track
/// error obeys `x̃' ≈ −k1·x̃`, which Euler steps by `1 − k1·dt = −4`: it is
/// multiplied by about −4 every step, whatever the controllers' and estimators'
/// fine print, and passes 1e6 within a second. It stays finite: after the 200
/// steps of the run it is at 1e84 m, which a check for non-finite values alone
/// would summarize.
pub const EULER_DIVERGES: &str = r#"
name = "euler-diverges"
duration = 10.0
dt = 0.05
sample = 0.05
integrator = "euler"

[reference]
pose = [0.0, 0.0, 0.0]
v = "1.0"
omega = "0.0"

[leader]
pose = [0.0, 0.0, 0.0]
controller = "open_loop"

[shunting]
a = 1.0
b = 1.0
d = 1.0

[estimator]
mode = "global"

[[follower]]
pose = [-2.0, 0.5, 0.0]
offset = [-2.0, 0.0]
controller = "backstepping"
gains = [100.0, 3.0, 5.0]
"#;

fn run(text: &str) -> Result<formation::metrics::Summary, RunError> {
    let scenario = Scenario::from_toml(text, "test", "test").unwrap();
    Simulation::new(&scenario).unwrap().run(&mut Discard)
}

#[test]
fn a_finite_divergence_stops_the_run_naming_robot_quantity_and_time() {
    let error = run(EULER_DIVERGES).unwrap_err();
    let message = error.to_string();
    let RunError::Diverged {
        robot,
        quantity,
        value,
        bound,
        unit,
        t,
        step,
    } = error
    else {
        panic!("expected a finite divergence, got {message}");
    };
    assert_eq!(robot, "follower 1", "{message}");
    let bounds = [
        ("m", POSITION_BOUND),
        ("rad", HEADING_BOUND),
        ("m/s", SPEED_BOUND),
        ("rad/s", TURN_RATE_BOUND),
    ];
    assert!(bounds.contains(&(unit, bound)), "{message}");
    assert!(value.is_finite() && value.abs() > bound, "{message}");
    assert!(
        t > 0.0 && t < 5.0 && step == (t / 0.05).round() as usize,
        "{message}"
    );
    for part in [
        "the run diverged: ",
        &format!("{quantity} of follower 1 is "),
        &format!("at t = {t} s (step {step})"),
    ] {
        assert!(message.contains(part), "{message:?} lacks {part:?}");
    }
}

/// The same team with a step Euler can take (`k1·dt = 0.1`) runs to the end: the
/// bounds stop divergence, not the scenario.
#[test]
fn the_same_team_with_a_stable_step_runs_to_the_end() {
    let text = EULER_DIVERGES.replace("dt = 0.05", "dt = 0.001");
    let summary = run(&text).unwrap();
    assert!(summary.formation.unwrap().final_e < 0.1);
}
