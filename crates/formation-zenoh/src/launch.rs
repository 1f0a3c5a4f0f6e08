//! `formation launch`: the world and one agent process per robot on loopback,
//! supervised until the run ends.
//!
//! The launcher picks a free loopback port for the world to listen on (or
//! takes `--endpoint`), starts the world, waits for its token, then starts the
//! agents (each connecting to the world and listening on an ephemeral loopback
//! port of its own, so that they talk to each other directly), and follows the run's clock on the `reference` key. It kills a
//! robot's process (SIGKILL: no goodbye) when the run's time reaches the time
//! asked by `--kill`. When the world exits, the agents have been told the run
//! is over; any still running after a grace period is killed. Whatever happens
//! — an error, a panic, Ctrl-C — every child is killed and reaped before the
//! launcher returns: no orphans.
//!
//! Each agent's output goes to `<out>/agents/robot-<id>.log`; `<out>/launch.json`
//! lists every process and how it ended.

use crate::inbox::{Topic, subscribe, watch_worlds};
use crate::keys::Team;
use crate::secure::LAUNCHER;
use crate::session::{Network, Secure};
use anyhow::{Context, Result, anyhow, bail};
use formation::agent::message::Message;
use formation::io::output::write_file;
use serde::Serialize;
use std::ffi::OsString;
use std::fs::File;
use std::net::{Ipv4Addr, TcpListener, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};
use zenoh::Wait;

/// `ROBOT@T`: kill robot `ROBOT`'s process when the run reaches `T` s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kill {
    /// 0 the leader, 1… a follower.
    pub robot: usize,
    /// Run time, s.
    pub at: f64,
}

impl FromStr for Kill {
    type Err = String;

    /// ```
    /// use formation_zenoh::launch::Kill;
    /// assert_eq!("3@20".parse(), Ok(Kill { robot: 3, at: 20.0 }));
    /// assert!("3".parse::<Kill>().is_err());
    /// assert!("3@-1".parse::<Kill>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("{s:?} is not ROBOT@TIME (such as 3@20: robot 3 at t = 20 s)");
        let (robot, at) = s.split_once('@').ok_or_else(bad)?;
        let robot = robot.trim().parse().map_err(|_| bad())?;
        let at: f64 = at.trim().parse().map_err(|_| bad())?;
        if !(at.is_finite() && at >= 0.0) {
            return Err(bad());
        }
        Ok(Self { robot, at })
    }
}

/// What to launch.
#[derive(Debug, Clone)]
pub struct LaunchPlan {
    /// The `formation` program (with the deployment commands).
    pub program: PathBuf,
    /// The scenario, as the program takes it (a file or a preset name).
    pub scenario: String,
    /// Robots of the team, the leader included.
    pub robots: usize,
    /// The team (for the run's clock).
    pub team: Team,
    /// The run's output folder.
    pub out: PathBuf,
    /// Arguments for the world, after those of the launcher's making.
    pub world_args: Vec<OsString>,
    /// Arguments for every agent.
    pub agent_args: Vec<OsString>,
    /// Processes to kill during the run.
    pub kills: Vec<Kill>,
    /// Also publish every robot's commands for ROS 2 in this domain, robot `N`
    /// under the namespace `/robotN`.
    pub ros2_domain: Option<u32>,
    /// How long the agents may take to exit after the world.
    pub grace: Duration,
    /// Where the world listens and the agents connect ([`endpoint`]).
    pub endpoint: String,
    /// The team's keys ([`crate::secure`]): every process runs secured.
    pub secure: Option<PathBuf>,
}

/// Where a launched team's world listens: `given`, which must be
/// `tcp/IP:PORT` — `quic/IP:PORT` for a `secured` team —, else a free
/// loopback port.
///
/// ```
/// use formation_zenoh::launch::endpoint;
/// assert!(endpoint(false, None).unwrap().starts_with("tcp/127.0.0.1:"));
/// assert!(endpoint(true, None).unwrap().starts_with("quic/127.0.0.1:"));
/// assert!(endpoint(true, Some("tcp/10.0.0.1:7447")).is_err());
/// assert_eq!(endpoint(false, Some("tcp/10.0.0.1:7447")).unwrap(), "tcp/10.0.0.1:7447");
/// ```
pub fn endpoint(secured: bool, given: Option<&str>) -> Result<String> {
    let scheme = if secured { "quic" } else { "tcp" };
    let Some(given) = given else {
        return Ok(format!("{scheme}/127.0.0.1:{}", free_port(scheme)?));
    };
    if !given.starts_with(&format!("{scheme}/")) {
        bail!(
            "--endpoint {given}: the team is {}, so its endpoint is {scheme}/IP:PORT",
            if secured { "secured" } else { "not secured" }
        );
    }
    Ok(given.to_owned())
}

/// How one process ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProcessRecord {
    /// `world`, or `robot N`.
    pub name: String,
    /// The process id it had.
    pub pid: u32,
    /// Its exit code, if it exited by itself.
    pub exit_code: Option<i32>,
    /// Run time at which the launcher killed it as asked (`--kill`), s.
    pub killed_at: Option<f64>,
    /// Whether the launcher had to kill it at the end (it did not exit).
    pub killed_at_end: bool,
}

/// The processes of a launch; dropping it kills and reaps those still running.
pub(crate) struct Processes {
    pub(crate) children: Vec<(Child, ProcessRecord)>,
}

impl Processes {
    pub(crate) fn spawn(&mut self, name: String, command: &mut Command) -> Result<usize> {
        let child = command
            .spawn()
            .with_context(|| format!("cannot start {name} ({:?})", command.get_program()))?;
        let record = ProcessRecord {
            name,
            pid: child.id(),
            exit_code: None,
            killed_at: None,
            killed_at_end: false,
        };
        self.children.push((child, record));
        Ok(self.children.len() - 1)
    }

    /// Whether process `k` is still running (reaping it if not).
    pub(crate) fn running(&mut self, k: usize) -> bool {
        let (child, record) = &mut self.children[k];
        match child.try_wait() {
            Ok(Some(status)) => {
                record.exit_code = status.code();
                false
            }
            Ok(None) => true,
            Err(_) => false,
        }
    }

    pub(crate) fn kill(&mut self, k: usize) -> Option<ExitStatus> {
        let (child, _) = &mut self.children[k];
        let _ = child.kill();
        child.wait().ok()
    }

    /// Kills and reaps every process still running, recording that it had to.
    pub(crate) fn stop(&mut self) {
        for k in 0..self.children.len() {
            if self.running(k) {
                self.children[k].1.killed_at_end = true;
                self.kill(k);
            }
        }
    }
}

impl Drop for Processes {
    fn drop(&mut self) {
        self.stop();
    }
}

/// A flag that Ctrl-C (or SIGTERM) sets: the process's one handler,
/// installed at the first call.
pub fn interrupted() -> Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let set = flag.clone();
        // If another handler is already installed, the flag stays unset.
        let _ = ctrlc::set_handler(move || set.store(true, Ordering::SeqCst));
        flag
    })
    .clone()
}

/// A loopback port nobody listens on now.
fn free_port(scheme: &str) -> Result<u16> {
    let local = (Ipv4Addr::LOCALHOST, 0);
    let bound = if scheme == "quic" {
        UdpSocket::bind(local).and_then(|s| s.local_addr())
    } else {
        TcpListener::bind(local).and_then(|l| l.local_addr())
    };
    Ok(bound.context("cannot find a free loopback port")?.port())
}

pub(crate) fn log_file(dir: &Path, name: &str) -> Result<(File, File)> {
    let path = dir.join(format!("{name}.log"));
    let file = File::create(&path).with_context(|| format!("cannot create {}", path.display()))?;
    Ok((file.try_clone()?, file))
}

/// Runs `plan`: returns how every process ended (also written to
/// `<out>/launch.json`). Fails if the world does not finish its run.
pub fn launch(plan: &LaunchPlan) -> Result<Vec<ProcessRecord>> {
    let interrupted = interrupted();

    let endpoint = plan.endpoint.clone();
    let secure: Vec<OsString> = match &plan.secure {
        Some(dir) => vec!["--secure".into(), dir.clone().into()],
        None => Vec::new(),
    };
    let agents_dir = plan.out.join("agents");
    std::fs::create_dir_all(&agents_dir)
        .with_context(|| format!("cannot create {}", agents_dir.display()))?;
    let mut processes = Processes {
        children: Vec::new(),
    };
    let world = processes.spawn(
        "world".to_owned(),
        Command::new(&plan.program)
            .arg("world")
            .arg(&plan.scenario)
            .args(["--listen", &endpoint, "--out"])
            .arg(&plan.out)
            .args(&plan.world_args)
            .args(&secure)
            .stdin(Stdio::null()),
    )?;
    // The run's clock (for the kills), and the world's token: the agents
    // start once the world is up.
    let clock = Network {
        connect: vec![endpoint.clone()],
        secure: plan.secure.as_ref().map(|dir| Secure {
            dir: dir.clone(),
            process: LAUNCHER.to_owned(),
        }),
        ..Network::default()
    }
    .open()?;
    let (tx, rx) = mpsc::channel();
    let _worlds = watch_worlds(&clock, &plan.team, &tx)?;
    let listening = Instant::now() + Duration::from_secs(30);
    while rx.try_recv().is_err() {
        if interrupted.load(Ordering::SeqCst) {
            bail!("interrupted: every process was stopped");
        }
        if !processes.running(world) {
            bail!("the world exited before it came up on {endpoint}");
        }
        if Instant::now() > listening {
            bail!("the world is not up on {endpoint} after 30 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let mut agents = Vec::with_capacity(plan.robots);
    for robot in 0..plan.robots {
        let (out, err) = log_file(&agents_dir, &format!("robot-{robot}"))?;
        let mut command = Command::new(&plan.program);
        command
            .arg("agent")
            .arg(&plan.scenario)
            .args(["--robot", &robot.to_string(), "--connect", &endpoint])
            .args(&plan.agent_args)
            .args(&secure)
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err);
        if let Some(domain) = plan.ros2_domain {
            command.args([
                "--ros2-domain".to_owned(),
                domain.to_string(),
                "--ros2-namespace".to_owned(),
                format!("/robot{robot}"),
            ]);
        }
        agents.push(processes.spawn(format!("robot {robot}"), &mut command)?);
    }

    let (tx, rx) = mpsc::channel();
    let _reference = subscribe(&clock, &plan.team.reference(), Topic::Reference, &tx)?;
    let mut pending: Vec<Kill> = plan.kills.clone();
    while processes.running(world) {
        if interrupted.load(Ordering::SeqCst) {
            bail!("interrupted: every process was stopped");
        }
        while let Ok(a) = rx.try_recv() {
            let Ok(now) = Message::decode(&a.bytes).map(|m| m.stamp()) else {
                continue;
            };
            for kill in pending.iter().filter(|k| k.at <= now) {
                if let Some(&k) = agents.get(kill.robot) {
                    processes.kill(k);
                    processes.children[k].1.killed_at = Some(now);
                }
            }
            pending.retain(|k| k.at > now);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    // Closing waits out the links to processes that are gone (10 s over
    // QUIC, whose peers do not answer a close once they have exited): the
    // clock is closed on a thread of its own, not waited for.
    drop((_reference, _worlds));
    std::thread::spawn(move || clock.close().wait());
    let grace = Instant::now() + plan.grace;
    while agents.iter().any(|&k| processes.running(k)) && Instant::now() < grace {
        std::thread::sleep(Duration::from_millis(20));
    }
    // The world has exited: only agents can still be running.
    processes.stop();
    let records: Vec<ProcessRecord> = processes.children.iter().map(|(_, r)| r.clone()).collect();
    let json = serde_json::to_vec_pretty(&records)?;
    write_file(&plan.out, "launch.json", &json)
        .with_context(|| format!("cannot write to {}", plan.out.display()))?;
    let world_record = &records[world];
    if world_record.exit_code != Some(0) {
        return Err(anyhow!(
            "the world failed (exit code {:?}); see its messages above",
            world_record.exit_code
        ));
    }
    Ok(records)
}
