//! End-to-end tests of a deployed team (`formation launch`, feature `zenoh`):
//! real processes talking over Zenoh on loopback.
#![cfg(feature = "zenoh")]

mod common;
#[path = "common/on_time.rs"]
mod on_time;

use common::{
    PRESET, crossing, formation, formation_process_alive, free_endpoint, json, run_ok, succeeded,
    temp_dir,
};
use on_time::on_time;
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::{Mutex, mpsc};
use std::time::{Duration, Instant};

/// The launches run one at a time: each is five processes on a small machine.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// `paper-formation` shortened to 30 s, with its agents' period given
/// explicitly so that `formation run` simulates the same sampled-data agents,
/// and differential-drive bodies with acceleration limits, so that the world
/// steps the same bodies as the simulation.
fn scenario(dir: &Path) -> PathBuf {
    let text = PRESET.replace("duration = 300.0", "duration = 30.0");
    assert_ne!(text, PRESET);
    let path = dir.join("paper-formation-30s.toml");
    let body = "[robot]\nmodel = \"differential_drive\"\nwheel_radius = 0.1\n\
        wheel_separation = 0.5\nmax_wheel_speed = 60.0\nmax_accel = 20.0\n\
        max_turn_accel = 50.0\n";
    fs::write(&path, format!("{text}\n{body}\n[network]\nperiod = 0.02\n")).unwrap();
    path
}

/// Launches the team of `scenario` at `rate` times real time (the period of
/// 0.02 s is then `20 / rate` ms of wall clock).
fn launch_file(dir: &Path, scenario: &Path, rate: &str, extra: &[&str]) -> (Value, Value) {
    let out = dir.join("launch");
    run_ok(
        formation()
            .arg("launch")
            .arg(scenario)
            .args(["--rate", rate, "--quiet", "--out"])
            .arg(&out)
            .args(extra),
    );
    (
        json(&out.join("summary.json")),
        json(&out.join("launch.json")),
    )
}

/// Launches the shortened `paper-formation` (see [`scenario`]).
fn launch(dir: &Path, rate: &str, extra: &[&str]) -> (Value, Value) {
    launch_file(dir, &scenario(dir), rate, extra)
}

/// Runs `scenario` with `formation run` into `dir/sim` and compares the
/// deployed run's `timeseries.csv` (in `dir/launch`, summarized by `summary`)
/// with it row by row, bit for bit, up to the first period a message missed —
/// a command, another agent's message, or a robot's surroundings. Returns the
/// simulation's summary, the rows compared, the rows, and the cutoff (s).
fn compare_with_simulation(
    dir: &Path,
    scenario: &Path,
    summary: &Value,
) -> (Value, usize, usize, f64) {
    let d = &summary["deployment"];
    let mut cutoff = d["first_missed_at"].as_f64().unwrap_or(f64::INFINITY);
    for r in d["robots"].as_array().unwrap() {
        let agent = &r["agent"];
        assert!(agent.is_object(), "robot {} sent its report", r["robot"]);
        assert_eq!(agent["malformed"], 0);
        for late in ["first_late_at", "first_stale_surroundings_at"] {
            if let Some(t) = agent[late].as_f64() {
                cutoff = cutoff.min(t);
            }
        }
    }
    run_ok(
        formation()
            .arg("run")
            .arg(scenario)
            .args(["--no-figures", "--quiet", "--out"])
            .arg(dir.join("sim")),
    );
    let deployed = fs::read_to_string(dir.join("launch/timeseries.csv")).unwrap();
    let simulated = fs::read_to_string(dir.join("sim/timeseries.csv")).unwrap();
    let (deployed, simulated): (Vec<&str>, Vec<&str>) =
        (deployed.lines().collect(), simulated.lines().collect());
    assert_eq!(deployed[0], simulated[0], "the header");
    assert_eq!(deployed.len(), simulated.len(), "the rows");
    let mut compared = 0;
    for (a, b) in deployed[1..].iter().zip(&simulated[1..]) {
        let t: f64 = a.split(',').next().unwrap().parse().unwrap();
        if t >= cutoff {
            break;
        }
        assert_eq!(a, b, "t = {t} s (first miss at {cutoff} s)");
        compared += 1;
    }
    let rows = simulated.len() - 1;
    println!("{compared} of {rows} rows bit for bit (cutoff {cutoff} s)");
    (json(&dir.join("sim/summary.json")), compared, rows, cutoff)
}

/// The deployed shortened `paper-formation` in `dir/launch` is its
/// simulation, bit for bit, for at least 100 rows (2 s) — up to the first
/// period a message missed, if one did.
fn like_the_simulation(dir: &Path, summary: &Value) -> Result<(), String> {
    let (_, compared, rows, cutoff) = compare_with_simulation(dir, &scenario(dir), summary);
    on_time_for(compared, 100, rows, cutoff)
}

/// `Err` (timing, not logic) if fewer than `least` of `rows` rows were
/// compared bit for bit before the first miss, at `cutoff` s.
fn on_time_for(compared: usize, least: usize, rows: usize, cutoff: f64) -> Result<(), String> {
    if compared < least {
        return Err(format!(
            "only {compared} of {rows} rows compared bit for bit: a message was late at {cutoff} s"
        ));
    }
    Ok(())
}

#[test]
fn a_launched_team_converges_like_the_simulator_and_leaves_no_process() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    on_time(converging_run);
}

/// One attempt of [`a_launched_team_converges_like_the_simulator_and_leaves_no_process`].
fn converging_run(attempt: u32) -> Result<(), String> {
    let dir = temp_dir(&format!("converge-{attempt}"));
    // At twice real time every period has 10 ms of wall clock for its
    // messages (a round trip takes about 0.2 ms), so that a few hundred
    // periods in a row keep their deadlines even on a busy machine.
    let (summary, processes) = launch(&dir, "2", &[]);
    let rms = summary["formation"]["final_position_rms"].as_f64().unwrap();
    assert!(rms < 0.2, "final position RMS {rms} m");

    // Every process exited by itself, and none is left.
    let processes = processes.as_array().unwrap();
    assert_eq!(processes.len(), 5, "the world and 4 agents");
    for p in processes {
        assert_eq!(p["exit_code"], 0, "{p}");
        assert_eq!(p["killed_at_end"], false, "{p}");
        assert!(!formation_process_alive(p["pid"].as_u64().unwrap()), "{p}");
    }

    // Until the first period a message missed, the deployed run is the
    // in-process simulation of the same agents, bit for bit.
    let header = fs::read_to_string(dir.join("launch/timeseries.csv")).unwrap();
    assert!(
        header.lines().next().unwrap().contains("r1_wheel_right"),
        "the bodies' columns"
    );
    assert!(summary.get("safety").is_none(), "no [safety] section");
    like_the_simulation(&dir, &summary)?;
    let _ = fs::remove_dir_all(&dir);
    Ok(())
}

#[test]
fn a_launched_team_runs_the_safety_filter_like_the_simulator() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    on_time(safety_run);
}

/// One attempt of [`a_launched_team_runs_the_safety_filter_like_the_simulator`].
fn safety_run(attempt: u32) -> Result<(), String> {
    let dir = temp_dir(&format!("safety-{attempt}"));
    let scenario = crossing(&dir);
    // At real time every period has 20 ms of wall clock for its messages.
    let (summary, processes) = launch_file(&dir, &scenario, "1", &[]);
    for p in processes.as_array().unwrap() {
        assert_eq!(p["exit_code"], 0, "{p}");
    }
    let (simulated, compared, rows, cutoff) = compare_with_simulation(&dir, &scenario, &summary);
    on_time_for(compared, 50, rows, cutoff)?;

    // Every agent filtered against fresh surroundings and reported its
    // filter's counts.
    for r in summary["deployment"]["robots"].as_array().unwrap() {
        let agent = &r["agent"];
        let ticks = agent["ticks"].as_u64().unwrap();
        assert!(ticks >= 190, "robot {}: {ticks} ticks", r["robot"]);
        let received = agent["surroundings_received"].as_u64().unwrap();
        assert!(received >= ticks, "robot {}: {agent}", r["robot"]);
        assert_eq!(agent["surroundings_refused"], 0, "{agent}");
        for count in ["safety_changed", "safety_infeasible", "safety_blocked"] {
            assert!(agent[count].is_u64(), "robot {}: {count}", r["robot"]);
        }
    }

    // The filter kept them apart, and had to: in both runs.
    let (deployed, simulated) = (&summary["safety"], &simulated["safety"]);
    for s in [deployed, simulated] {
        assert_eq!(s["violations"], 0, "{s}");
        assert!(s["changed"].as_u64().unwrap() > 0, "{s}");
        assert!(s["min_distance"].as_f64().unwrap() >= 0.5, "{s}");
    }
    // The separations are the world's, the filter's counts the agents': when
    // no message missed its period, they are the simulation's.
    if cutoff.is_infinite() {
        for key in [
            "changed",
            "infeasible",
            "blocked_time",
            "min_distance",
            "violations",
            "period",
            "drift",
        ] {
            assert_eq!(deployed[key], simulated[key], "safety.{key}");
        }
    } else {
        println!("a message missed its period at {cutoff} s: the safety summaries may differ");
    }
    let _ = fs::remove_dir_all(&dir);
    Ok(())
}

#[test]
fn a_killed_follower_is_noticed_and_the_others_keep_formation() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("kill");
    let (summary, processes) = launch(&dir, "10", &["--kill", "3@10"]);

    let robot3 = processes
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "robot 3")
        .unwrap();
    let killed_at = robot3["killed_at"].as_f64().unwrap();
    assert!((10.0..10.5).contains(&killed_at), "{robot3}");

    let d = &summary["deployment"];
    let failures = d["failures"].as_array().unwrap();
    assert_eq!(failures.len(), 1, "{failures:?}");
    assert_eq!(failures[0]["robot"], 3);
    let silent = failures[0]["at"].as_f64().unwrap();
    assert!((10.0..12.5).contains(&silent), "silent from {silent} s");
    let r3 = &d["robots"][3];
    assert!(r3["agent"].is_null(), "a killed agent sends no report");
    assert!(r3["resumed_at"].as_array().unwrap().is_empty());

    let per = summary["per_follower"].as_array().unwrap();
    for f in &per[..2] {
        let e = f["final_position_error"].as_f64().unwrap();
        assert!(e < 0.2, "follower {} ends {e} m from its place", f["id"]);
    }
    let stopped = per[2]["final_position_error"].as_f64().unwrap();
    assert!(stopped > 10.0, "follower 3 stood still: {stopped} m behind");
    // Follower 2 heard follower 3 go stale, and kept its path through follower 1.
    let r2 = &d["robots"][2]["agent"];
    assert!(r2["stale_events"].as_u64().unwrap() >= 1, "{r2}");
    assert!(r2["path_lost_at"].as_array().unwrap().is_empty(), "{r2}");
    let _ = fs::remove_dir_all(&dir);
}

/// The processes whose parent is `parent`.
fn children_of(parent: u32) -> Vec<u64> {
    let mut pids = Vec::new();
    for entry in fs::read_dir("/proc").unwrap().flatten() {
        let Ok(stat) = fs::read_to_string(entry.path().join("stat")) else {
            continue;
        };
        // `pid (comm) state ppid …`; comm may hold spaces and parentheses.
        let Some((head, rest)) = stat.rsplit_once(')') else {
            continue;
        };
        let ppid = rest
            .split_whitespace()
            .nth(1)
            .and_then(|p| p.parse::<u32>().ok());
        if ppid == Some(parent)
            && let Some(pid) = head.split_whitespace().next().and_then(|p| p.parse().ok())
        {
            pids.push(pid);
        }
    }
    pids
}

#[test]
fn ctrl_c_stops_every_process() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("interrupt");
    let out = dir.join("launch");
    let mut launcher = formation()
        .arg("launch")
        .arg(scenario(&dir))
        .args(["--rate", "1", "--quiet", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until every agent is running its loop.
    let started = Instant::now();
    let ready = |robot: usize| {
        fs::read_to_string(out.join(format!("agents/robot-{robot}.log")))
            .is_ok_and(|log| log.contains("ready"))
    };
    while !(0..4).all(ready) {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the agents never got ready"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let children = children_of(launcher.id());
    assert_eq!(children.len(), 5, "the world and 4 agents: {children:?}");
    let sent = Command::new("kill")
        .args(["-INT", &launcher.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let status = loop {
        if let Some(status) = launcher.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > Duration::from_secs(90) {
            let _ = launcher.kill();
            panic!("the launcher did not stop on SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut launcher.stderr.take().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    for pid in children {
        assert!(
            !formation_process_alive(pid),
            "process {pid} outlived the launcher"
        );
    }
    let _ = fs::remove_dir_all(&dir);
}

fn fails_with(args: &[&str], expected: &str) {
    let out = formation().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.contains(expected), "{args:?}: {stderr}");
}

#[test]
fn bad_deployment_arguments_are_named() {
    fails_with(
        &["launch", "paper-formation", "--kill", "9@1"],
        "--kill 9@1: paper-formation has robots 0 to 3",
    );
    fails_with(&["launch", "paper-formation", "--kill", "3"], "ROBOT@TIME");
    fails_with(
        &["world", "paper-formation", "--rate", "0"],
        "--rate 0: the rate must be a positive number",
    );
    fails_with(
        &["world", "paper-formation", "--period", "0.0015"],
        "--period 0.0015: the control period must be a positive whole multiple",
    );
    fails_with(
        &["agent", "paper-formation", "--robot", "9"],
        "--robot 9: paper-formation has robots 0 (the leader) to 3",
    );
    fails_with(
        &["agent", "paper-formation", "--robot", "1", "--team", "a/b"],
        "team name \"a/b\"",
    );
    fails_with(
        &[
            "agent",
            "paper-formation",
            "--robot",
            "1",
            "--ros2-domain",
            "0",
            "--ros2-namespace",
            "/3x",
        ],
        "--ros2-namespace \"/3x\"",
    );
    fails_with(
        &[
            "agent",
            "paper-formation",
            "--robot",
            "1",
            "--listen",
            "nonsense",
        ],
        "--listen",
    );
}

/// Runs `formation launch` of the shortened `paper-formation` at `rate` in
/// the background, its world listening on `endpoint`.
fn launch_in_background(
    dir: &Path,
    rate: &str,
    endpoint: &str,
    extra: &[&str],
) -> std::process::Child {
    formation()
        .arg("launch")
        .arg(scenario(dir))
        .args(["--rate", rate, "--quiet", "--endpoint", endpoint, "--out"])
        .arg(dir.join("launch"))
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until something listens on `endpoint` (a `tcp/…` one).
fn until_listening(endpoint: &str) {
    let address = endpoint.strip_prefix("tcp/").unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    while std::net::TcpStream::connect(address).is_err() {
        assert!(Instant::now() < deadline, "nothing listens on {endpoint}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The run time the `reference` messages on `session` tell, as they arrive.
fn run_clock(
    session: &formation_zenoh::zenoh::Session,
    team: &formation_zenoh::keys::Team,
) -> (
    mpsc::Receiver<f64>,
    formation_zenoh::zenoh::pubsub::Subscriber<()>,
) {
    use formation::agent::message::Message;
    use formation_zenoh::zenoh::Wait;
    let (tx, rx) = mpsc::channel();
    let subscriber = session
        .declare_subscriber(team.reference())
        .callback(move |s| {
            if let Ok(m) = Message::decode(&s.payload().to_bytes()) {
                let _ = tx.send(m.stamp());
            }
        })
        .wait()
        .unwrap();
    (rx, subscriber)
}

#[test]
fn forged_messages_are_refused_and_the_team_runs_as_without_them() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    on_time(forged_run);
}

/// One attempt of [`forged_messages_are_refused_and_the_team_runs_as_without_them`].
fn forged_run(attempt: u32) -> Result<(), String> {
    use formation::agent::message::{CommandMessage, FollowerMessage, Message, PoseMessage};
    use formation::model::unicycle::{Pose, Twist};
    use formation_zenoh::keys::Team;
    use formation_zenoh::session::{Network, sent_now};
    use formation_zenoh::world_id::WorldId;
    use formation_zenoh::zenoh::Wait;

    let dir = temp_dir(&format!("forged-{attempt}"));
    let endpoint = free_endpoint("tcp");
    let launch = launch_in_background(&dir, "2", &endpoint, &[]);
    until_listening(&endpoint);

    // A stranger on the team's network: it reads what anyone can read — the
    // world's id in its token, robot 1's estimates, the run's clock — and
    // forges messages from them.
    let rogue = Network {
        connect: vec![endpoint.clone()],
        ..Network::default()
    }
    .open()
    .unwrap();
    let team = Team::new("paper-formation").unwrap();
    let world = loop {
        let replies = rogue.liveliness().get(team.every_world()).wait().unwrap();
        if let Some(id) = replies
            .recv_timeout(Duration::from_secs(1))
            .ok()
            .flatten()
            .and_then(|r| r.into_result().ok())
            .and_then(|s| WorldId::from_key(s.key_expr().as_str()))
        {
            break id;
        }
    };
    let (estimates_tx, estimates) = mpsc::channel();
    let _captured = rogue
        .declare_subscriber(team.estimate(1))
        .callback(move |s| {
            let _ = estimates_tx.send(s.payload().to_bytes().into_owned());
        })
        .wait()
        .unwrap();
    let (clock, _reference) = run_clock(&rogue, &team);
    let put = |key: String, m: Message, as_world: bool| {
        let mut bytes = Vec::new();
        m.encode(&mut bytes);
        let attachment = if as_world {
            world.attachment()
        } else {
            sent_now().to_vec()
        };
        rogue.put(key, bytes).attachment(attachment).wait().unwrap();
    };
    let mut old: Option<Vec<u8>> = None;
    let rounds = [2.0, 4.0, 6.0];
    for at in rounds {
        let now = loop {
            let t = clock.recv_timeout(Duration::from_secs(30)).unwrap();
            if t >= at {
                break t;
            }
        };
        let heard: Vec<Vec<u8>> = estimates.try_iter().collect();
        let latest = match heard.last().map(|b| Message::decode(b)) {
            Some(Ok(Message::Follower(f))) => f,
            other => panic!("robot 1's estimate: {other:?}"),
        };
        // The end of the run, unsigned, then signed with the copied id.
        put(team.end(), Message::End { stamp: 1.0 }, false);
        put(team.end(), Message::End { stamp: now }, true);
        // Robot 3's pose on robot 1's key; robot 1's pose, unsigned.
        let pose = |robot| {
            Message::Pose(PoseMessage {
                robot,
                seq: 1,
                stamp: now + 0.01,
                pose: Pose::new(50.0, 50.0, 0.0),
            })
        };
        put(team.pose(1), pose(3), true);
        put(team.pose(1), pose(1), false);
        // Robot 1's estimate under robot 2's id, then from 5 s ahead.
        let forged = FollowerMessage {
            id: 2,
            seq: latest.seq.wrapping_add(1000),
            ..latest
        };
        put(team.estimate(1), Message::Follower(forged), false);
        let ahead = FollowerMessage {
            stamp: latest.stamp + 5.0,
            ..forged
        };
        put(
            team.estimate(1),
            Message::Follower(FollowerMessage { id: 1, ..ahead }),
            false,
        );
        // A command for robot 1 from 100 s ahead, which would hold it for good.
        put(
            team.command(1),
            Message::Command(CommandMessage {
                robot: 1,
                seq: 1,
                stamp: now + 100.0,
                twist: Twist { v: 9.0, omega: 9.0 },
                filter: Default::default(),
                estimate: Default::default(),
                safety: None,
            }),
            false,
        );
        // Replayed: the estimate heard two seconds ago.
        if let Some(bytes) = old.take() {
            rogue
                .put(team.estimate(1), bytes)
                .attachment(sent_now().to_vec())
                .wait()
                .unwrap();
        }
        old = heard.last().cloned();
    }
    succeeded(launch.wait_with_output().unwrap(), &"the launch");

    let summary = json(&dir.join("launch/summary.json"));
    let d = &summary["deployment"];
    let robots = d["robots"].as_array().unwrap();
    let refused =
        |robot: usize, why: &str| robots[robot]["agent"]["refused"][why].as_u64().unwrap();
    let n = rounds.len() as u64;
    assert_eq!(robots.len(), 4);
    for robot in 0..4 {
        assert_eq!(refused(robot, "early_end"), n, "robot {robot}");
        let unsigned = if robot == 1 { 2 * n } else { n };
        assert_eq!(refused(robot, "not_from_world"), unsigned, "robot {robot}");
    }
    // Robot 1 refused robot 3's pose; robot 2, which hears robot 1, the
    // estimate under another id, the one from the future and the replays.
    assert_eq!(refused(1, "wrong_sender"), n);
    assert_eq!(refused(2, "wrong_sender"), n);
    // Every forged one from the future; a stall under load can add a genuine
    // message a period ahead (one seen in CI), counted the same way.
    assert!(refused(2, "future") >= n, "{}", refused(2, "future"));
    assert_eq!(refused(2, "replayed"), n - 1);
    assert_eq!(robots[1]["refused_commands"], n);

    // And the team ran as if the stranger were not there: bit for bit the
    // simulation, until a message missed its period.
    let rms = summary["formation"]["final_position_rms"].as_f64().unwrap();
    assert!(rms < 0.2, "final position RMS {rms} m");
    like_the_simulation(&dir, &summary)?;
    let _ = fs::remove_dir_all(&dir);
    Ok(())
}

/// A peer holding robot 2's certificate, with its own access control off, so
/// that only the team's stops it.
fn robot_2_impostor(keys: &Path, endpoint: &str) -> formation_zenoh::zenoh::Session {
    use formation_zenoh::zenoh::Wait;
    let mut config = formation_zenoh::secure::config(keys, "robot-2").unwrap();
    for (key, value) in [
        ("access_control/enabled", "false".to_owned()),
        ("connect/endpoints", format!("[\"{endpoint}\"]")),
        ("listen/endpoints", "[\"quic/127.0.0.1:0\"]".to_owned()),
    ] {
        config.insert_json5(key, &value).unwrap();
    }
    formation_zenoh::zenoh::open(config).wait().unwrap()
}

/// A secured run is real time over QUIC, whose stalls (15 ms and more were
/// seen under load) can make a period miss its deadline: see [`on_time`].
#[test]
fn a_secured_team_ignores_a_robot_that_speaks_for_others() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    on_time(secured_run_with_an_impostor);
}

/// One secured run with robot 2's impostor; `Err` if timing disturbed it.
fn secured_run_with_an_impostor(attempt: u32) -> Result<(), String> {
    use formation::agent::message::{FollowerMessage, Message, PoseMessage};
    use formation::model::unicycle::Pose;
    use formation_zenoh::keys::Team;
    use formation_zenoh::world_id::WorldId;
    use formation_zenoh::zenoh::Wait;

    let dir = temp_dir(&format!("secured-{attempt}"));
    let keys = dir.join("keys");
    run_ok(
        formation()
            .arg("keys")
            .arg(scenario(&dir))
            .arg("--out")
            .arg(&keys),
    );
    let endpoint = free_endpoint("quic");
    let keys_arg = keys.to_str().unwrap();
    // At real time: QUIC's stalls of 15 ms were seen under CI's load, more
    // than the 10 ms a period has at twice real time.
    let launch = launch_in_background(&dir, "1", &endpoint, &["--secure", keys_arg]);

    // Robot 2's certificate lets it hear its own pose (the run's clock here)
    // and robot 1's estimates; it copies them, and the world's id, into
    // messages every agent would believe: robot 1's estimate one period on,
    // a pose of robot 1 and the end of the run, stamped with the world's id.
    let impostor = robot_2_impostor(&keys, &endpoint);
    let team = Team::new("paper-formation").unwrap();
    let (clock_tx, clock) = mpsc::channel();
    let _pose = impostor
        .declare_subscriber(team.pose(2))
        .callback(move |s| {
            if let Ok(m) = Message::decode(&s.payload().to_bytes()) {
                let _ = clock_tx.send((m.stamp(), WorldId::in_attachment(s.attachment())));
            }
        })
        .wait()
        .unwrap();
    let (estimates_tx, estimates) = mpsc::channel();
    let _estimates = impostor
        .declare_subscriber(team.estimate(1))
        .callback(move |s| {
            if let Ok(Message::Follower(f)) = Message::decode(&s.payload().to_bytes()) {
                let _ = estimates_tx.send(f);
            }
        })
        .wait()
        .unwrap();
    let put = |key: String, m: Message, world: WorldId| {
        let mut bytes = Vec::new();
        m.encode(&mut bytes);
        impostor
            .put(key, bytes)
            .attachment(world.attachment())
            .wait()
            .unwrap();
    };
    let mut rounds = 0;
    for at in [2.0, 4.0, 6.0] {
        let (now, world) = loop {
            let (t, world) = clock.recv_timeout(Duration::from_secs(30)).unwrap();
            if t >= at {
                break (t, world.expect("the world's id on its poses"));
            }
        };
        let latest = estimates.try_iter().last().expect("robot 1's estimates");
        let forged = FollowerMessage {
            seq: latest.seq.wrapping_add(1),
            stamp: latest.stamp + 0.02,
            estimate: formation::estimation::estimator::LeaderEstimate {
                pose: Pose::new(50.0, 50.0, 0.0),
                speed: 9.0,
            },
            ..latest
        };
        put(team.estimate(1), Message::Follower(forged), world);
        let pose = Message::Pose(PoseMessage {
            robot: 1,
            seq: 1,
            stamp: now + 0.01,
            pose: Pose::new(50.0, 50.0, 0.0),
        });
        put(team.pose(1), pose, world);
        put(team.end(), Message::End { stamp: 30.0 }, world);
        rounds += 1;
    }
    assert_eq!(rounds, 3);
    // Closed while the team still runs (a session waits out links to
    // processes that are gone).
    drop((_pose, _estimates));
    impostor.close().wait().unwrap();
    succeeded(launch.wait_with_output().unwrap(), &"the launch");

    // None of it reached anyone. Had the forged end been taken, every agent
    // would have stopped at about 2 s (some 100 ticks of 1501); had the
    // forged pose or estimate, robot 1 would have steered for (50, 50); had
    // any been refused, it would be counted as what an impostor's message is
    // refused as. QUIC's stalls under load can still refuse a genuine message
    // a period ahead (`future`), make a source stale, lose a tick's
    // reference, or end the bit-for-bit prefix early: those are printed, not
    // failed. Every report is in: a filed report is acknowledged.
    let summary = json(&dir.join("launch/summary.json"));
    for r in summary["deployment"]["robots"].as_array().unwrap() {
        let robot = &r["robot"];
        let refused = r["agent"]["refused"]
            .as_object()
            .unwrap_or_else(|| panic!("robot {robot}'s report did not reach the world"));
        for (why, count) in refused {
            if why == "future" || why == "stale" {
                if count != 0 {
                    println!("robot {robot} refused {count} genuine messages as {why} (timing)");
                }
                continue;
            }
            assert_eq!(count, 0, "robot {robot}: refused {why}");
        }
        let ticks = r["agent"]["ticks"].as_u64().unwrap();
        assert!(ticks >= 1450, "robot {robot} ticked {ticks} times of 1501");
    }
    let rms = summary["formation"]["final_position_rms"].as_f64().unwrap();
    assert!(rms < 0.2, "final position RMS {rms} m");
    // Bit for bit the simulation until the first period a message missed.
    compare_with_simulation(&dir, &scenario(&dir), &summary);
    let _ = fs::remove_dir_all(&dir);
    Ok(())
}

#[test]
fn bad_keys_and_secured_flags_are_named() {
    let dir = temp_dir("bad-keys");
    let (keys, other) = (dir.join("keys"), dir.join("other"));
    for out in [&keys, &other] {
        run_ok(
            formation()
                .args(["keys", "paper-formation", "--out"])
                .arg(out),
        );
    }
    let keys_arg = keys.to_str().unwrap();
    // Never over a team's keys.
    fails_with(&["keys", "paper-formation", "--out", keys_arg], keys_arg);
    // A certificate of another team's CA, under robot 1's name.
    fs::copy(
        other.join("robot-1/cert.pem"),
        keys.join("robot-1/cert.pem"),
    )
    .unwrap();
    fs::copy(other.join("robot-1/key.pem"), keys.join("robot-1/key.pem")).unwrap();
    let cert = keys.join("robot-1/cert.pem");
    fails_with(
        &[
            "agent",
            "paper-formation",
            "--robot",
            "1",
            "--secure",
            keys_arg,
        ],
        &format!("{}: not signed by the team's CA", cert.display()),
    );
    fails_with(
        &[
            "agent",
            "paper-formation",
            "--robot",
            "9",
            "--secure",
            keys_arg,
        ],
        "--robot 9",
    );
    fails_with(
        &[
            "agent",
            "paper-formation",
            "--robot",
            "2",
            "--secure",
            keys_arg,
            "--ros2-domain",
            "0",
        ],
        "--ros2-domain with --secure",
    );
    fails_with(
        &[
            "launch",
            "paper-formation",
            "--secure",
            keys_arg,
            "--endpoint",
            "tcp/127.0.0.1:7447",
        ],
        "its endpoint is quic/IP:PORT",
    );
    fails_with(
        &[
            "world",
            "paper-formation",
            "--secure",
            keys_arg,
            "--zenoh-config",
            "z.json5",
        ],
        "cannot be used with",
    );
    let _ = fs::remove_dir_all(&dir);
}
