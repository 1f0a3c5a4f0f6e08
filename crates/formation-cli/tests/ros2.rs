//! End-to-end tests of a team driven over ROS 2 only (`formation launch
//! --ros2`, feature `zenoh`): simulated robot drivers publishing odometry and
//! obeying `cmd_vel`, agents on their own clocks, no world.
#![cfg(feature = "zenoh")]

mod common;

use common::{
    PRESET, crossing, formation, formation_process_alive, free_endpoint, json, run_ok, temp_dir,
};
use formation::model::unicycle::{Pose, Twist};
use formation_zenoh::ros2::messages::{Header, Odometry, PoseType, encode_odometry, topic_key};
use formation_zenoh::zenoh::Wait;
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The launches run one at a time: each is eight processes on a small machine.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// `paper-formation` shortened to 12 s, its agents at 50 Hz (the paper's
/// gains are not stable sampled at 10 Hz: docs/reproduction.md).
fn scenario(dir: &Path) -> PathBuf {
    let text = PRESET.replace("duration = 300.0", "duration = 12.0");
    assert_ne!(text, PRESET);
    let path = dir.join("paper-formation-12s.toml");
    fs::write(&path, format!("{text}\n[network]\nperiod = 0.02\n")).unwrap();
    path
}

/// The `(t, E)` rows of a CSV with those two columns first.
fn e_rows(path: &Path, e_column: usize) -> Vec<(f64, f64)> {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let cells: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            (cells[0], cells[e_column])
        })
        .collect()
}

/// Every process of the launch exited by itself with 0 and is gone.
fn every_process_ended(launch: &Value, killed: &[&str]) {
    for p in launch.as_array().unwrap() {
        let name = p["name"].as_str().unwrap();
        if killed.contains(&name) {
            assert!(p["killed_at"].is_number(), "{p}");
        } else {
            assert_eq!(p["exit_code"], 0, "{p}");
            assert_eq!(p["killed_at_end"], false, "{p}");
        }
        let pid = p["pid"].as_u64().unwrap();
        assert!(
            !formation_process_alive(pid),
            "{name} (pid {pid}) still runs"
        );
    }
}

/// Publishes, until told to stop, on robot 1's `odom` and robot 2's
/// `cmd_vel`: bytes that are no message, an odometry stamped half a second
/// before the newest real one (replayed), and one stamped a minute ahead (from
/// the future), each of the latter two far from where the robot is.
fn pester(endpoint: &str, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<u64> {
    let endpoint = endpoint.to_owned();
    std::thread::spawn(move || {
        let mut config = formation_zenoh::zenoh::Config::default();
        config
            .insert_json5("connect/endpoints", &format!("[\"{endpoint}\"]"))
            .unwrap();
        config.insert_json5("listen/endpoints", "[]").unwrap();
        config
            .insert_json5("scouting/multicast/enabled", "false")
            .unwrap();
        let session = formation_zenoh::zenoh::open(config).wait().unwrap();
        let odom = PoseType::Odometry;
        let odom_key = topic_key(0, "/robot1", "odom", odom.type_name(), odom.type_hash());
        let newest = Arc::new(Mutex::new(None::<i64>));
        let seen = newest.clone();
        let _real = session
            .declare_subscriber(odom_key.clone())
            .callback(move |s| {
                let bytes = s.payload().to_bytes();
                if let Ok(m) = formation_zenoh::ros2::messages::decode_odometry(&bytes) {
                    let mut n = seen.lock().unwrap();
                    *n = Some(n.map_or(m.header.unix_ns(), |n| n.max(m.header.unix_ns())));
                }
            })
            .wait()
            .unwrap();
        let cmd_vel = formation_zenoh::ros2::cmd_vel_key(0, "/robot2");
        let mut sent = 0;
        while !stop.load(Ordering::SeqCst) {
            std::thread::sleep(Duration::from_millis(50));
            let Some(latest) = *newest.lock().unwrap() else {
                continue;
            };
            let forged = |stamp: i64| {
                encode_odometry(&Odometry {
                    header: Header::at_unix_ns(stamp, "odom").unwrap(),
                    child_frame_id: "base_footprint".to_owned(),
                    pose: Pose::new(100.0, -100.0, 1.0),
                    twist: Twist::default(),
                })
                .unwrap()
            };
            for (key, bytes) in [
                (&odom_key, b"\x00\x01\x00\x00garbage".to_vec()),
                (&odom_key, forged(latest - 500_000_000)),
                (&odom_key, forged(latest + 60_000_000_000)),
                (&cmd_vel, vec![0xFF; 52]),
            ] {
                session.put(key.as_str(), bytes).wait().unwrap();
            }
            sent += 1;
        }
        let _ = session.close().wait();
        sent
    })
}

#[test]
fn a_ros2_team_converges_like_the_simulator_pestered_and_leaves_no_process() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("ros2-converges");
    let scenario = scenario(&dir);
    let endpoint = free_endpoint("tcp");
    let stop = Arc::new(AtomicBool::new(false));
    let pesterer = pester(&endpoint, stop.clone());
    let out = dir.join("launch");
    run_ok(
        formation()
            .arg("launch")
            .arg(&scenario)
            .args(["--ros2", "--odom-rate", "200", "--per-process", "2"])
            .args(["--quiet", "--endpoint", &endpoint])
            .arg("--out")
            .arg(&out),
    );
    stop.store(true, Ordering::SeqCst);
    let rounds = pesterer.join().unwrap();
    assert!(rounds > 50, "the pestering ran {rounds} rounds");
    every_process_ended(&json(&out.join("launch.json")), &[]);

    // The simulated sampled-data run of the same scenario. The transient is
    // violent (the leader's first commands are 4.6 m/s and 200 rad/s), so a
    // few milliseconds of the processes' timing move it by up to a metre, and
    // leave the residual of the turning formation (0.1–0.4) out of phase by
    // as much: from 6 s on, E is below 0.5 as the simulation's is, and within
    // 0.1 of it on average at the same times (0.02–0.05 seen; the largest
    // single difference, 0.04–0.25, is printed).
    run_ok(
        formation()
            .arg("run")
            .arg(&scenario)
            .args(["--no-figures", "--quiet", "--out"])
            .arg(dir.join("sim")),
    );
    let summary = json(&dir.join("sim/summary.json"));
    let header = fs::read_to_string(dir.join("sim/timeseries.csv")).unwrap();
    let e_column = header
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "E")
        .expect("an E column");
    let simulated = e_rows(&dir.join("sim/timeseries.csv"), e_column);
    let observed = e_rows(&out.join("observed.csv"), 1);
    assert!(observed.len() >= 550, "{} rows", observed.len());
    let (mut worst, mut total, mut compared): (f64, f64, usize) = (0.0, 0.0, 0);
    for &(t, e) in observed.iter().filter(|&&(t, _)| t >= 6.0) {
        assert!(e < 0.5, "E = {e} at {t} s");
        let k = simulated.partition_point(|&(ts, _)| ts < t - 1e-6);
        let Some(&(_, es)) = simulated.get(k).filter(|&&(ts, _)| (ts - t).abs() < 1e-6) else {
            continue;
        };
        assert!(es < 0.5, "the simulation's E = {es} at {t} s");
        worst = worst.max((e - es).abs());
        total += (e - es).abs();
        compared += 1;
    }
    assert!(compared >= 50, "{compared} rows compared");
    let mean = total / compared as f64;
    println!(
        "E within {mean:.4} of the simulation's on average (at most {worst:.4}) over {compared} rows"
    );
    assert!(
        mean < 0.1,
        "E differs from the simulation's by {mean} on average"
    );
    let final_sim = summary["formation"]["final_E"].as_f64().unwrap();
    let record = json(&out.join("ros2.json"));
    let final_e = record["observed"]["final_formation_error"]
        .as_f64()
        .unwrap();
    // The last row falls anywhere in the residual's oscillation: below the
    // bound the residual keeps from 6 s on, and near the simulation's.
    assert!(
        (final_e - final_sim).abs() < 0.15 && final_e < 0.5,
        "final E {final_e}, simulated {final_sim}"
    );

    // The garbage was counted and survived: by robot 1's agent (its pose
    // topic), robot 2's driver (its cmd_vel) and the observer.
    let agent = &record["agents"]["1"];
    assert!(
        agent["malformed"].as_u64().unwrap() >= rounds / 2,
        "{agent}"
    );
    let own = &agent["own_clock"];
    assert!(own["poses_refused"].as_u64().unwrap() >= rounds, "{own}");
    assert!(own["poses_received"].as_u64().unwrap() >= 2000, "{own}");
    assert!(
        record["observed"]["malformed"].as_u64().unwrap() >= rounds,
        "{record}"
    );
    // Nothing but the agents' reports was filed.
    assert_eq!(record["malformed_reports"], 0, "{record}");
    // Two robots per process: robots 2 and 3 in one driver, one agent.
    let launch = json(&out.join("launch.json"));
    let names: Vec<&str> = launch
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["driver-0-1", "driver-2-3", "agent-0-1", "agent-2-3"]
    );
    let driver = fs::read_to_string(out.join("agents/driver-2-3.log")).unwrap();
    let line = driver
        .lines()
        .find(|l| l.starts_with("robot 2:"))
        .unwrap_or_else(|| panic!("{driver}"));
    let malformed: u64 = line
        .split(" commands, ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("the driver's count: {line}"));
    assert!(malformed >= rounds / 2, "{line}");
    // Every tick of 0, 0.02, …, 12 s taken, or skipped and counted; none
    // stopped: the forged poses never reached a tick.
    for robot in ["0", "1", "2", "3"] {
        let a = &record["agents"][robot];
        let own = &a["own_clock"];
        assert_eq!(own["stopped_ticks"], 0, "robot {robot}: {a}");
        let ticks = a["ticks"].as_u64().unwrap() + own["missed_periods"].as_u64().unwrap();
        assert_eq!(ticks, 601, "robot {robot}: {a}");
    }
}

#[test]
fn an_agent_stops_its_robot_within_the_timeout_when_the_odometry_stops() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("ros2-odometry-killed");
    let out = dir.join("launch");
    let started = Instant::now();
    run_ok(
        formation()
            .arg("launch")
            .arg(scenario(&dir))
            .args(["--ros2", "--kill-odometry", "2@5", "--pose-timeout", "0.3"])
            .args(["--rate", "2", "--quiet", "--out"])
            .arg(&out)
            .stdout(Stdio::null()),
    );
    assert!(started.elapsed() < Duration::from_secs(30));
    every_process_ended(&json(&out.join("launch.json")), &["driver-2"]);
    let record = json(&out.join("ros2.json"));
    let own = &record["agents"]["2"]["own_clock"];
    // Its last pose is at most one odometry period (0.02 s) before the kill:
    // the first tick after that pose's age passes 0.3 s stops the robot.
    // The driver was killed at `killed` (at or a little after 5 s); its last
    // odometry is from at most one odometry period (0.02 s) before 5 s. The
    // agent ticks every 0.02 s: the first tick at which that pose is older
    // than 0.3 s stops the robot.
    let killed = json(&out.join("launch.json"))
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "driver-2")
        .and_then(|p| p["killed_at"].as_f64())
        .unwrap();
    let stopped = own["first_stopped_at"].as_f64().unwrap();
    assert!(
        stopped > 5.0 - 0.02 + 0.3 - 1e-9 && stopped <= killed + 0.3 + 0.02 + 0.02 + 1e-9,
        "stopped at {stopped}, killed at {killed}: {own}"
    );
    // From then on every command it sent is zero; before, it was moving.
    let twists = fs::read_to_string(out.join("cmd_vel.csv")).unwrap();
    let robot_2: Vec<(f64, f64, f64)> = twists
        .lines()
        .skip(1)
        .filter_map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[1] == "2").then(|| {
                (
                    c[0].parse().unwrap(),
                    c[2].parse().unwrap(),
                    c[3].parse().unwrap(),
                )
            })
        })
        .collect();
    let after: Vec<_> = robot_2
        .iter()
        .filter(|&&(t, _, _)| t > stopped + 0.05)
        .collect();
    assert!(after.len() > 100, "{} twists after the stop", after.len());
    assert!(after.iter().all(|&&(_, v, w)| v == 0.0 && w == 0.0));
    assert!(robot_2.iter().any(|&(t, v, _)| t < 5.0 && v != 0.0));
    // The others kept running.
    for robot in ["0", "1", "3"] {
        assert_eq!(record["agents"][robot]["own_clock"]["stopped_ticks"], 0);
    }
}

#[test]
fn a_ros2_team_keeps_its_distance_with_the_poses_of_each_others_odometry() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp_dir("ros2-safety");
    let out = dir.join("launch");
    run_ok(
        formation()
            .arg("launch")
            .arg(crossing(&dir))
            .args(["--ros2", "--odom-rate", "200", "--quiet", "--out"])
            .arg(&out),
    );
    every_process_ended(&json(&out.join("launch.json")), &[]);
    // The closest two robots came, by the observer's rows (every 0.02 s).
    let rows = fs::read_to_string(out.join("observed.csv")).unwrap();
    let mut closest = f64::INFINITY;
    for line in rows.lines().skip(1) {
        let c: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let xy = |k: usize| (c[2 + 3 * k], c[3 + 3 * k]);
        for a in 0..3 {
            for b in a + 1..3 {
                let ((xa, ya), (xb, yb)) = (xy(a), xy(b));
                closest = closest.min((xa - xb).hypot(ya - yb));
            }
        }
    }
    // The simulation of the same agents comes as close (its exact minimum,
    // where the rows above sample every 0.02 s); without the filter, the
    // two followers collide.
    let scenario = crossing(&dir);
    let simulate = |path: &Path, to: &str| {
        run_ok(
            formation()
                .arg("run")
                .arg(path)
                .args(["--no-figures", "--quiet", "--out"])
                .arg(dir.join(to)),
        );
        json(&dir.join(to).join("summary.json"))
    };
    let simulated = simulate(&scenario, "sim")["safety"]["min_distance"]
        .as_f64()
        .unwrap();
    let text = fs::read_to_string(&scenario).unwrap();
    let unfiltered = dir.join("unfiltered.toml");
    fs::write(&unfiltered, &text[..text.find("[safety]").unwrap()]).unwrap();
    let collide = simulate(&unfiltered, "unfiltered")["min_separation"]
        .as_f64()
        .unwrap();
    println!(
        "closest approach {closest:.4} m; simulated {simulated:.4} m, {collide:.4} m unfiltered"
    );
    assert!(collide < 0.1, "{collide}");
    assert!(closest >= 0.5, "the robots came {closest} m apart");
    assert!(
        (closest - simulated).abs() < 0.05,
        "{closest} against {simulated}"
    );
    let record = json(&out.join("ros2.json"));
    let mut changed = 0;
    for robot in ["0", "1", "2"] {
        let a = &record["agents"][robot];
        assert!(a["surroundings_received"].as_u64().unwrap() >= 700, "{a}");
        assert_eq!(a["stale_surroundings"], 0, "{a}");
        changed += a["safety_changed"].as_u64().unwrap();
    }
    // And it had to: the filter changed commands.
    assert!(changed > 0, "{record}");
}
