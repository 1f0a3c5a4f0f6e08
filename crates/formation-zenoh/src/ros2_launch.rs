//! `formation launch --ros2`: a team that talks ROS 2 only — simulated robot
//! drivers ([`crate::robot`]) publishing `odom` and obeying `cmd_vel`, and
//! agents on their own clocks taking their poses from `odom` — with no
//! world: the path a deployment on real robots takes.
//!
//! The launcher picks the run's start (a UNIX time a few seconds ahead, for
//! every process to come up), listens on the endpoint every process connects
//! to, starts the drivers and the agents (`per_process` robots in each), and
//! observes the team as a ROS 2 node would ([`crate::observer`]). It kills a
//! robot's driver when the run reaches a `--kill-odometry` time (its odometry
//! stops; its agent must stop it) and an agent at a `--kill` time. Once every
//! agent has finished (at the scenario's duration) the drivers end by
//! themselves; any process still running after a grace period is killed.
//! Whatever happens, every child is killed and reaped before it returns.
//!
//! Outputs in `out`: `observed.csv`, `cmd_vel.csv`, `ros2.json` (what the
//! observer counted, and every agent's report), `launch.json`, and each
//! process's log under `agents/`.

use crate::clock::RunClock;
use crate::hosting::describe;
use crate::inbox::Arrival;
use crate::keys::Team;
use crate::launch::{Kill, ProcessRecord, Processes, interrupted, log_file};
use crate::observer::{Observed, Observer, RunLog, Watched};
use crate::report;
use crate::session::{Network, unix_ns};
use anyhow::{Context, Result, bail};
use formation::io::output::write_file;
use formation::metrics::AgentReport;
use formation::scenario::Scenario;
use serde::Serialize;
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::{Duration, Instant};
use zenoh::Wait;

/// The namespace pattern of a launched team's robots.
pub const NAMESPACES: &str = "/robot{robot}";

/// What to launch.
pub struct Ros2Plan {
    /// The `formation` program.
    pub program: PathBuf,
    /// The scenario, as the program takes it.
    pub scenario: String,
    /// The team's key prefix.
    pub team: Team,
    /// Control period, s.
    pub period: f64,
    /// `ROS_DOMAIN_ID`.
    pub domain: u32,
    /// Run seconds per wall second.
    pub rate: f64,
    /// Robots per driver process, and per agent process.
    pub per_process: usize,
    /// Odometry per second of run time.
    pub odom_rate: f64,
    /// The agents' pose timeout, s of run time.
    pub pose_timeout: f64,
    /// Agents to kill.
    pub kills: Vec<Kill>,
    /// Drivers to kill (their odometry stops).
    pub kill_odometry: Vec<Kill>,
    /// Where the launcher listens.
    pub endpoint: String,
    /// The run's folder.
    pub out: PathBuf,
    /// Arguments for every agent process (team, period, wait, quiet).
    pub agent_args: Vec<OsString>,
    /// Where the observer's poses and twists go besides its CSV files.
    pub log: Option<Box<dyn RunLog>>,
}

/// What `ros2.json` holds.
#[derive(Debug, Serialize)]
struct Record<'a> {
    start_unix_ns: i128,
    rate: f64,
    observed: &'a Observed,
    agents: &'a BTreeMap<usize, AgentReport>,
    /// Reports filed that were not an agent's report of a robot of the team.
    malformed_reports: u64,
}

/// What a ROS 2 launch did.
pub struct Ros2Outcome {
    /// Every process and how it ended.
    pub processes: Vec<ProcessRecord>,
    /// What the observer saw.
    pub observed: Observed,
    /// Every agent's report, by robot.
    pub agents: BTreeMap<usize, AgentReport>,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// The agents' reports, and a count of what was filed that is not one.
#[derive(Default)]
struct Reports {
    kept: BTreeMap<usize, AgentReport>,
    malformed: u64,
}

impl Reports {
    /// Keeps `a` if it is the report of one of the team's `robots`.
    fn keep(&mut self, a: &Arrival, robots: usize) {
        match (a.robot, serde_json::from_slice::<AgentReport>(&a.bytes)) {
            (Some(robot), Ok(report)) if robot < robots => {
                self.kept.insert(robot, report);
            }
            _ => self.malformed += 1,
        }
    }
}

/// Runs `plan` for `scenario`.
pub fn launch_ros2(scenario: &Scenario, mut plan: Ros2Plan) -> Result<Ros2Outcome> {
    let interrupted = interrupted();
    let robots: Vec<usize> = (0..=scenario.followers.len()).collect();
    let groups: Vec<&[usize]> = robots.chunks(plan.per_process.max(1)).collect();
    let logs = plan.out.join("agents");
    std::fs::create_dir_all(&logs).with_context(|| format!("cannot create {}", logs.display()))?;
    // Time for every process to start and open its session, generously: on
    // two cores a process takes about 0.1 s.
    let margin = 2.0 + 0.15 * (2 * groups.len()) as f64;
    let start = i128::from(unix_ns()) + (margin * 1e9) as i128;
    let clock = RunClock::new(start, plan.rate);
    let session = Network {
        listen: vec![plan.endpoint.clone()],
        ..Network::default()
    }
    .open()?;
    let (tx, rx) = mpsc::channel();
    let _reports = report::collect(&session, &plan.team.every_report(), &tx)?;
    let mut observer = Observer::new(
        scenario,
        &session,
        Watched {
            team: &plan.team,
            domain: plan.domain,
            namespaces: NAMESPACES,
        },
        (clock, plan.period),
        &plan.out,
        plan.log.take(),
    )?;
    let common = |command: &mut Command, group: &[usize]| {
        command
            .arg(&plan.scenario)
            .args(["--robots", &describe(group)])
            .args(["--connect", &plan.endpoint])
            .args(["--ros2-domain", &plan.domain.to_string()])
            .args(["--ros2-namespace", NAMESPACES])
            .args(["--start", &format!("{:.9}", start as f64 * 1e-9)])
            .args(["--rate", &plan.rate.to_string()])
            .stdin(Stdio::null());
    };
    let mut processes = Processes {
        children: Vec::new(),
    };
    let until = scenario.duration + 2.0 * plan.period;
    let mut drivers = Vec::new();
    for group in &groups {
        let name = format!("driver-{}", describe(group));
        let (out, err) = log_file(&logs, &name)?;
        let mut command = Command::new(&plan.program);
        command.arg("robot");
        common(&mut command, group);
        command
            .args(["--odom-rate", &plan.odom_rate.to_string()])
            .args(["--until", &until.to_string()])
            .stdout(out)
            .stderr(err);
        drivers.push(processes.spawn(name, &mut command)?);
    }
    let mut agents = Vec::new();
    for group in &groups {
        let name = format!("agent-{}", describe(group));
        let (out, err) = log_file(&logs, &name)?;
        let mut command = Command::new(&plan.program);
        command.arg("agent");
        common(&mut command, group);
        command
            .args(["--pose-topic", "odom"])
            .args(["--pose-timeout", &plan.pose_timeout.to_string()])
            .args(&plan.agent_args)
            .stdout(out)
            .stderr(err);
        agents.push(processes.spawn(name, &mut command)?);
    }
    let process_of = |robot: usize| robot / plan.per_process.max(1);
    let mut kills: Vec<(Kill, usize)> = plan
        .kills
        .iter()
        .map(|k| (*k, agents[process_of(k.robot)]))
        .chain(
            plan.kill_odometry
                .iter()
                .map(|k| (*k, drivers[process_of(k.robot)])),
        )
        .collect();
    let mut reports = Reports::default();
    loop {
        if interrupted.load(Ordering::SeqCst) {
            bail!("interrupted: every process was stopped");
        }
        observer.pump()?;
        while let Ok(a) = rx.try_recv() {
            reports.keep(&a, robots.len());
        }
        let now = clock.now();
        for &(_, k) in kills.iter().filter(|(kill, _)| kill.at <= now) {
            if processes.running(k) {
                processes.kill(k);
                // When it was dead: what an agent's timeout counts from.
                processes.children[k].1.killed_at = Some(clock.now());
            }
        }
        kills.retain(|(kill, _)| kill.at > now);
        // Agents end at the scenario's duration (or fail, which is told below).
        if !agents.iter().any(|&k| processes.running(k)) {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    // The agents are done: the drivers end at `until`; wait for them a while.
    let grace = Instant::now() + Duration::from_secs(5);
    while drivers.iter().any(|&k| processes.running(k)) && Instant::now() < grace {
        observer.pump()?;
        std::thread::sleep(Duration::from_millis(10));
    }
    // Late reports.
    let settle = Instant::now() + Duration::from_secs(2);
    while reports.kept.len() < robots.len() && Instant::now() < settle {
        if let Ok(a) = rx.recv_timeout(Duration::from_millis(50)) {
            reports.keep(&a, robots.len());
        }
    }
    processes.stop();
    let (observed, mut files) = observer.finish()?;
    drop(_reports);
    std::thread::spawn(move || session.close().wait());
    let records: Vec<ProcessRecord> = processes.children.iter().map(|(_, r)| r.clone()).collect();
    let json = serde_json::to_vec_pretty(&records)?;
    files.push(write_file(&plan.out, "launch.json", &json)?);
    let record = Record {
        start_unix_ns: start,
        rate: plan.rate,
        observed: &observed,
        agents: &reports.kept,
        malformed_reports: reports.malformed,
    };
    files.push(write_file(
        &plan.out,
        "ros2.json",
        &serde_json::to_vec_pretty(&record)?,
    )?);
    let failed: Vec<&str> = agents
        .iter()
        .chain(&drivers)
        .map(|&k| &records[k])
        .filter(|r| r.killed_at.is_none() && r.exit_code != Some(0))
        .map(|r| r.name.as_str())
        .collect();
    if !failed.is_empty() {
        bail!(
            "{} did not finish the run; see their logs in {}",
            failed.join(", "),
            logs.display()
        );
    }
    Ok(Ros2Outcome {
        processes: records,
        observed,
        agents: reports.kept,
        files,
    })
}
