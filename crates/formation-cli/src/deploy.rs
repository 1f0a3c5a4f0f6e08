//! `formation agent`, `formation world` and `formation launch`: a team deployed
//! over Zenoh (the `zenoh` feature).

use crate::failure::{Failure, invalid};
use crate::input::load;
use crate::run::{self, Options};
use anyhow::Context;
use formation::io::output::Columns;
use formation::metrics::AgentReport;
use formation::sim::simulation::Simulation;
use formation::transport::network::DEFAULT_SILENCE;
use formation_zenoh::agent::{
    AgentSettings, PoseSource, Ros2Poses, Ros2Target, check_robot, run_agent,
};
use formation_zenoh::deployment::Deployment;
use formation_zenoh::hosting;
use formation_zenoh::launch::{
    Kill, LaunchPlan, endpoint as launch_endpoint, interrupted, launch as launch_team,
};
use formation_zenoh::robot::{DriverSettings, run_drivers};
use formation_zenoh::ros2;
use formation_zenoh::ros2::messages::PoseType;
use formation_zenoh::ros2_launch::{Ros2Plan, launch_ros2};
use formation_zenoh::secure::{self, WORLD, robot_process};
use formation_zenoh::session::{Network, Secure};
use formation_zenoh::world::{World, WorldSettings};
use formation_zenoh::zenoh::Wait;
use std::ffi::OsString;
use std::path::PathBuf;
use std::time::Duration;

/// What every process of a team agrees on.
#[derive(clap::Args, Clone)]
pub struct TeamArgs {
    /// The team: the `formation/<TEAM>/…` key prefix [default: the scenario's name].
    #[arg(long)]
    team: Option<String>,
    /// Control period of the agents, s [default: the scenario's network.period,
    /// else 0.1].
    #[arg(long)]
    period: Option<f64>,
    /// Seconds to wait for the other processes to come up before starting
    /// without them.
    #[arg(long, default_value_t = 30.0)]
    wait: f64,
}

/// How a process joins the Zenoh network.
#[derive(clap::Args, Clone)]
pub struct NetArgs {
    /// Endpoint to connect to, such as tcp/127.0.0.1:7447 (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    connect: Vec<String>,
    /// Endpoint to listen on [default: tcp/127.0.0.1:0, an ephemeral loopback
    /// port] (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// A Zenoh configuration file (JSON5) replacing the loopback-only defaults:
    /// routers, interfaces. --connect and --listen still apply.
    #[arg(long, value_name = "FILE", conflicts_with = "secure")]
    zenoh_config: Option<PathBuf>,
    /// Run secured with the team's keys from `formation keys`: mutual TLS, and
    /// only the right process may publish on each key. Endpoints are then
    /// quic/IP:PORT.
    #[arg(long, value_name = "DIR")]
    secure: Option<PathBuf>,
}

/// Publish the commands for a ROS 2 robot driver too.
#[derive(clap::Args, Clone)]
pub struct Ros2Args {
    /// Also publish each command as a geometry_msgs/msg/Twist on cmd_vel in
    /// this ROS_DOMAIN_ID, on the key rmw_zenoh uses, and appear in the ROS 2
    /// graph.
    #[arg(long, value_name = "N")]
    ros2_domain: Option<u32>,
    /// The robot's ROS 2 namespace, such as /robot3 [default: the root]; with
    /// several robots a pattern such as /robot{robot}.
    #[arg(long, value_name = "NS", requires = "ros2_domain", default_value = "")]
    ros2_namespace: String,
}

/// Which robots a process hosts.
#[derive(clap::Args, Clone)]
#[group(required = true, multiple = false)]
pub struct HostedArgs {
    /// The robot: 0 the leader, 1… the followers.
    #[arg(long)]
    robot: Option<usize>,
    /// Several robots in this one process, each on a thread of its own over
    /// one Zenoh session, such as 1-200 or 0,3,5-9.
    #[arg(long, value_name = "LIST")]
    robots: Option<String>,
}

impl HostedArgs {
    fn list(&self, scenario: &formation::scenario::Scenario) -> Result<Vec<usize>, Failure> {
        let robots = match (&self.robots, self.robot) {
            (Some(list), _) => hosting::robots(list).map_err(invalid)?,
            (None, Some(robot)) => vec![robot],
            (None, None) => unreachable!("clap requires --robot or --robots"),
        };
        for &robot in &robots {
            check_robot(scenario, robot).map_err(invalid)?;
        }
        Ok(robots)
    }
}

/// The run's common clock, for processes on their own clocks.
#[derive(clap::Args, Clone)]
pub struct ClockArgs {
    /// The run's start, UNIX seconds (such as $(($(date +%s) + 20))): run
    /// time 0 on every machine [robot: default when it starts].
    #[arg(long, value_name = "UNIX_S")]
    start: Option<f64>,
    /// Run seconds per wall-clock second (faster than real time for tests).
    #[arg(long, default_value_t = 1.0)]
    rate: f64,
}

impl ClockArgs {
    /// The start, ns since the UNIX epoch; `now` if not given.
    fn start_ns(&self, now: bool) -> Result<i128, Failure> {
        if !(self.rate.is_finite() && self.rate > 0.0) {
            return Err(invalid(anyhow::anyhow!(
                "--rate {}: must be a positive number",
                self.rate
            )));
        }
        match self.start {
            Some(s) if s.is_finite() && s >= 0.0 => Ok((s * 1e9).round() as i128),
            Some(s) => Err(invalid(anyhow::anyhow!(
                "--start {s}: not a UNIX time in seconds"
            ))),
            None if now => Ok(formation_zenoh::session::unix_ns() as i128),
            None => Err(invalid(anyhow::anyhow!(
                "--pose-topic: agents on their own clocks need the run's common start, --start UNIX_SECONDS (such as $(($(date +%s) + 20)), the same for every process)"
            ))),
        }
    }
}

/// Poses from ROS 2 instead of the world.
#[derive(clap::Args, Clone)]
pub struct PoseArgs {
    /// Take the robot's pose from this ROS 2 topic (relative to its namespace,
    /// such as odom, or absolute) and tick on the agent's own clock, with no
    /// world; needs --ros2-domain and --start.
    #[arg(long, value_name = "TOPIC", requires = "ros2_domain")]
    pose_topic: Option<String>,
    /// The pose topic's type: odometry (nav_msgs/msg/Odometry) or pose_stamped
    /// (geometry_msgs/msg/PoseStamped, motion capture).
    #[arg(
        long,
        value_name = "TYPE",
        default_value = "odometry",
        requires = "pose_topic"
    )]
    pose_type: PoseType,
    /// A pose older than this stops the robot (a zero Twist), s of run time.
    #[arg(long, value_name = "S", default_value_t = 0.5, requires = "pose_topic")]
    pose_timeout: f64,
    #[command(flatten)]
    clock: ClockArgs,
}

/// A team on ROS 2 only.
#[derive(clap::Args, Clone)]
pub struct Ros2LaunchArgs {
    /// Drive the team over ROS 2 only: simulated robot drivers (formation
    /// robot) publishing odom, agents taking their poses from it on their own
    /// clocks; no world. The domain is --ros2-domain [default 0].
    #[arg(long)]
    ros2: bool,
    /// Robots per process (drivers and agents alike).
    #[arg(long, value_name = "N", default_value_t = 1, requires = "ros2")]
    per_process: usize,
    /// Odometry per second of run time, per robot.
    #[arg(long, value_name = "HZ", default_value_t = 50.0, requires = "ros2")]
    odom_rate: f64,
    /// The agents' pose timeout, s of run time.
    #[arg(long, value_name = "S", default_value_t = 0.5, requires = "ros2")]
    pose_timeout: f64,
    /// Kill robot ROBOT's driver when the run reaches T s (its odometry
    /// stops; its agent must stop it), such as 2@5 (repeatable).
    #[arg(long, value_name = "ROBOT@T", requires = "ros2")]
    kill_odometry: Vec<Kill>,
}

impl NetArgs {
    /// The network of `process` (`world` or `robot-<k>`, for its keys).
    fn network(&self, process: String) -> Network {
        Network {
            connect: self.connect.clone(),
            listen: self.listen.clone(),
            config_file: self.zenoh_config.clone(),
            secure: self.secure.clone().map(|dir| Secure { dir, process }),
        }
    }
}

/// A secured team's access control covers its own keys only: a ROS 2
/// `cmd_vel` would be dropped unseen, so the two are refused together.
fn secured_without_ros2(secured: bool, ros2_domain: Option<u32>) -> Result<(), Failure> {
    if secured && ros2_domain.is_some() {
        return Err(invalid(anyhow::anyhow!(
            "--ros2-domain with --secure: the secured mode allows only the team's formation/<TEAM>/ keys, so the ROS 2 commands would never leave the process (see docs/deployment.md, \"Security\")"
        )));
    }
    Ok(())
}

fn wait(seconds: f64, flag: &str) -> Result<Duration, Failure> {
    Duration::try_from_secs_f64(seconds)
        .map_err(|_| invalid(anyhow::anyhow!("{flag} {seconds}: not a number of seconds")))
}

fn deployment(
    scenario: &formation::scenario::Scenario,
    team: &TeamArgs,
) -> Result<Deployment, Failure> {
    Deployment::of(scenario, team.team.as_deref(), team.period).map_err(invalid)
}

fn namespace_pattern(ros2_args: &Ros2Args, robots: &[usize]) -> Result<(), Failure> {
    let pattern = &ros2_args.ros2_namespace;
    if ros2_args.ros2_domain.is_none() {
        return Ok(());
    }
    hosting::check_pattern(pattern, robots).map_err(invalid)?;
    if !ros2::valid_namespace(&hosting::namespace(pattern, 0)) {
        return Err(invalid(anyhow::anyhow!(
            "--ros2-namespace {pattern:?}: not a ROS 2 namespace (names of letters, digits and _, separated by /; {} for the robot's number)",
            hosting::ROBOT
        )));
    }
    Ok(())
}

/// With a `[safety]` section, agents on ROS 2 take the other robots' poses
/// from the same topic in their namespaces: the namespace must be a pattern.
fn neighbours(
    scenario: &formation::scenario::Scenario,
    pattern: &str,
) -> Result<Option<String>, Failure> {
    if scenario.safety.is_none() {
        return Ok(None);
    }
    if !pattern.contains(hosting::ROBOT) {
        return Err(invalid(anyhow::anyhow!(
            "--ros2-namespace {pattern:?}: {}'s safety filter needs the other robots' poses, on the same topic in their namespaces: give the namespaces as a pattern with {}, such as /robot{}",
            scenario.name,
            hosting::ROBOT,
            hosting::ROBOT
        )));
    }
    Ok(Some(pattern.to_owned()))
}

/// `formation agent`.
pub fn agent(
    scenario: &str,
    hosted: &HostedArgs,
    team: &TeamArgs,
    net: &NetArgs,
    ros2_args: &Ros2Args,
    pose_args: &PoseArgs,
) -> Result<String, Failure> {
    let (scenario, _) = load(scenario)?;
    let deployment = deployment(&scenario, team)?;
    let robots = hosted.list(&scenario)?;
    secured_without_ros2(net.secure.is_some(), ros2_args.ros2_domain)?;
    namespace_pattern(ros2_args, &robots)?;
    if net.secure.is_some() && robots.len() > 1 {
        return Err(invalid(anyhow::anyhow!(
            "--secure with --robots {}: a robot's certificate allows only its own keys, so a secured process hosts one robot (--robot N)",
            hosting::describe(&robots)
        )));
    }
    let poses = match &pose_args.pose_topic {
        None => PoseSource::World,
        Some(topic) => {
            if !(pose_args.pose_timeout.is_finite() && pose_args.pose_timeout > 0.0) {
                return Err(invalid(anyhow::anyhow!(
                    "--pose-timeout {}: must be a positive number of seconds",
                    pose_args.pose_timeout
                )));
            }
            PoseSource::Ros2(Ros2Poses {
                topic: topic.clone(),
                kind: pose_args.pose_type,
                timeout: pose_args.pose_timeout,
                start_unix_ns: pose_args.clock.start_ns(false)?,
                rate: pose_args.clock.rate,
                neighbours: neighbours(&scenario, &ros2_args.ros2_namespace)?,
            })
        }
    };
    let settings_of = |robot: usize| -> Result<AgentSettings, Failure> {
        Ok(AgentSettings {
            robot,
            ros2: ros2_args.ros2_domain.map(|domain| Ros2Target {
                domain,
                namespace: hosting::namespace(&ros2_args.ros2_namespace, robot),
            }),
            poses: poses.clone(),
            wait: wait(team.wait, "--wait")?,
            quiet_warning: Duration::from_secs(2),
        })
    };
    let settings: Vec<AgentSettings> = robots
        .iter()
        .map(|&r| settings_of(r))
        .collect::<Result<_, _>>()?;
    // One session for every hosted robot; a secured one is robot-<first>'s.
    let session = net
        .network(robot_process(robots[0]))
        .open()
        .map_err(invalid)?;
    let results: Vec<anyhow::Result<AgentReport>> = std::thread::scope(|scope| {
        let runs: Vec<_> = settings
            .iter()
            .map(|settings| {
                let (scenario, deployment, session) = (&scenario, &deployment, &session);
                scope.spawn(move || {
                    let mut log = std::io::stderr();
                    run_agent(scenario, deployment, session, settings, &mut log)
                })
            })
            .collect();
        runs.into_iter()
            .map(|run| {
                run.join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("its thread panicked")))
            })
            .collect()
    });
    let _ = session.close().wait();
    let mut out = String::new();
    for (robot, result) in robots.iter().zip(results) {
        let report =
            result.map_err(|e| Failure::Run(e.context(format!("robot {robot}'s agent"))))?;
        out.push_str(&format!(
            "robot {robot}: {} ticks, {} messages received, {} malformed, {} refused, {} stale events",
            report.ticks,
            report.messages_received,
            report.malformed,
            report.refused.total(),
            report.stale_events
        ));
        if let Some(own) = &report.own_clock {
            out.push_str(&format!(
                ", {} missed periods, {} stopped ticks",
                own.missed_periods, own.stopped_ticks
            ));
        }
        out.push('\n');
    }
    Ok(out)
}

/// `formation robot`.
pub fn robot(
    scenario: &str,
    hosted: &HostedArgs,
    net: &NetArgs,
    ros2_args: &Ros2Args,
    clock: &ClockArgs,
    odom_rate: f64,
    until: Option<f64>,
) -> Result<String, Failure> {
    let (scenario, _) = load(scenario)?;
    let robots = hosted.list(&scenario)?;
    let Some(domain) = ros2_args.ros2_domain else {
        return Err(invalid(anyhow::anyhow!(
            "formation robot needs --ros2-domain N: it is a ROS 2 robot driver"
        )));
    };
    secured_without_ros2(net.secure.is_some(), Some(domain))?;
    namespace_pattern(ros2_args, &robots)?;
    if !(odom_rate.is_finite() && odom_rate > 0.0) {
        return Err(invalid(anyhow::anyhow!(
            "--odom-rate {odom_rate}: must be a positive number of messages per second"
        )));
    }
    let settings = DriverSettings {
        robots: robots.clone(),
        domain,
        namespace: ros2_args.ros2_namespace.clone(),
        odom_rate,
        start_unix_ns: clock.start_ns(true)?,
        rate: clock.rate,
        until,
    };
    let session = net
        .network(format!("driver-{}", robots[0]))
        .open()
        .map_err(invalid)?;
    let stop = interrupted();
    let mut log = std::io::stderr();
    let reports = run_drivers(&scenario, &session, &settings, &stop, &mut log)
        .map_err(|e| Failure::Run(e.context("the robot driver")))?;
    let _ = session.close().wait();
    Ok(reports
        .iter()
        .map(|r| {
            format!(
                "robot {}: {} odometry messages, {} commands, {} malformed\n",
                r.robot, r.odometry, r.commands, r.malformed
            )
        })
        .collect())
}

/// `formation world`.
#[allow(clippy::too_many_arguments)]
pub fn world(
    scenario_arg: &str,
    rate: f64,
    silence: Option<f64>,
    out: Option<PathBuf>,
    mcap: bool,
    team: &TeamArgs,
    net: &NetArgs,
    quiet: bool,
) -> Result<String, Failure> {
    let (scenario, text) = load(scenario_arg)?;
    let deployment = deployment(&scenario, team)?;
    let silence = silence.unwrap_or_else(|| {
        scenario
            .network
            .as_ref()
            .map_or(DEFAULT_SILENCE, |n| n.silence)
    });
    if !(silence.is_finite() && silence > 0.0) {
        return Err(invalid(anyhow::anyhow!(
            "--silence {silence}: must be a positive number of seconds"
        )));
    }
    let settings = WorldSettings {
        rate,
        wait: wait(team.wait, "--wait")?,
        silence,
        report_wait: Duration::from_secs(3),
    };
    let session = net.network(WORLD.to_owned()).open().map_err(invalid)?;
    let world = World::new(
        &scenario,
        &deployment,
        session,
        settings,
        Box::new(std::io::stderr()),
    )
    .map_err(invalid)?;
    let simulation = Simulation::with_system(&scenario, Box::new(world)).map_err(invalid)?;
    let options = Options {
        figures: false,
        formats: Vec::new(),
        quiet,
        continuous: false,
        robots: None,
        mcap,
    };
    let columns = Columns::for_team(scenario.followers.len(), None).map_err(invalid)?;
    let dir = run::out_dir(&scenario, out);
    run::run_simulation(simulation, &scenario, &text, &dir, &columns, &options)
}

/// How `formation launch` runs its team.
pub struct LaunchArgs {
    /// Simulated seconds per wall-clock second.
    pub rate: f64,
    /// Processes to kill during the run.
    pub kills: Vec<Kill>,
    /// The run's output folder.
    pub out: Option<PathBuf>,
    /// Also write `run.mcap`.
    pub mcap: bool,
    /// Also publish ROS 2 Twists in this domain.
    pub ros2_domain: Option<u32>,
    /// Drive the team over ROS 2 only.
    pub ros2_team: Ros2LaunchArgs,
    /// Where the world listens.
    pub endpoint: Option<String>,
    /// The team's keys.
    pub secure: Option<PathBuf>,
}

/// `formation launch`.
pub fn launch(
    scenario_arg: &str,
    args: LaunchArgs,
    team: &TeamArgs,
    quiet: bool,
) -> Result<String, Failure> {
    let LaunchArgs {
        rate,
        kills,
        out,
        mcap,
        ros2_domain,
        ros2_team,
        endpoint,
        secure,
    } = args;
    let (scenario, _) = load(scenario_arg)?;
    let deployment = deployment(&scenario, team)?;
    secured_without_ros2(
        secure.is_some(),
        ros2_domain.or(ros2_team.ros2.then_some(0)),
    )?;
    run::check_mcap(mcap)?;
    let endpoint = launch_endpoint(secure.is_some(), endpoint.as_deref()).map_err(invalid)?;
    let robots = scenario.followers.len() + 1;
    if let Some(k) = kills.iter().find(|k| k.robot >= robots) {
        return Err(invalid(anyhow::anyhow!(
            "--kill {}@{}: {} has robots 0 to {}",
            k.robot,
            k.at,
            scenario.name,
            robots - 1
        )));
    }
    let program = std::env::current_exe()
        .context("cannot find the formation program to start")
        .map_err(Failure::Run)?;
    let mut common: Vec<OsString> = vec![
        "--team".into(),
        deployment.team.to_string().into(),
        "--period".into(),
        deployment.period.to_string().into(),
        "--wait".into(),
        team.wait.to_string().into(),
    ];
    if quiet {
        common.push("--quiet".into());
    }
    if ros2_team.ros2 {
        let out = run::out_dir(&scenario, out);
        #[cfg(feature = "mcap")]
        let log = match mcap {
            true => Some(crate::ros2_mcap::log(&scenario, &out)?),
            false => None,
        };
        #[cfg(not(feature = "mcap"))]
        let log = None;
        let plan = Ros2Plan {
            program,
            scenario: scenario_arg.to_owned(),
            team: deployment.team.clone(),
            period: deployment.period,
            domain: ros2_domain.unwrap_or(0),
            rate,
            per_process: ros2_team.per_process.max(1),
            odom_rate: ros2_team.odom_rate,
            pose_timeout: ros2_team.pose_timeout,
            kills,
            kill_odometry: ros2_team.kill_odometry,
            endpoint,
            out: out.clone(),
            agent_args: common,
            log,
        };
        if let Some(k) = plan.kill_odometry.iter().find(|k| k.robot >= robots) {
            return Err(invalid(anyhow::anyhow!(
                "--kill-odometry {}@{}: {} has robots 0 to {}",
                k.robot,
                k.at,
                scenario.name,
                robots - 1
            )));
        }
        let outcome = launch_ros2(&scenario, plan).map_err(Failure::Run)?;
        let o = &outcome.observed;
        let e = |x: Option<f64>| x.map_or("–".to_owned(), |e| format!("{e:.4}"));
        return Ok(format!(
            "launch --ros2: {} processes ended; {} rows observed, final E = {}, largest E over the last 10 % = {}; outputs in {}\n",
            outcome.processes.len(),
            o.rows,
            e(o.final_formation_error),
            e(o.late_max_formation_error),
            out.display()
        ));
    }
    let mut world_args = common.clone();
    world_args.extend(["--rate".into(), rate.to_string().into()]);
    if mcap {
        world_args.push("--mcap".into());
    }
    let agent_args = common;
    let out = run::out_dir(&scenario, out);
    let plan = LaunchPlan {
        program,
        scenario: scenario_arg.to_owned(),
        robots,
        team: deployment.team.clone(),
        out: out.clone(),
        world_args,
        agent_args,
        kills,
        ros2_domain,
        grace: Duration::from_secs(5),
        endpoint,
        secure,
    };
    let records = launch_team(&plan).map_err(Failure::Run)?;
    let killed: Vec<String> = records
        .iter()
        .filter_map(|r| Some(format!("{} at t = {} s", r.name, r.killed_at?)))
        .collect();
    let mut report = format!(
        "launch: {} processes ended; agents' logs in {}\n",
        records.len(),
        out.join("agents").display()
    );
    if !killed.is_empty() {
        report.push_str(&format!("launch: killed {}\n", killed.join(", ")));
    }
    Ok(report)
}

/// `formation keys`: the team's CA, and a certificate, key and secured Zenoh
/// configuration for each of its processes.
pub fn keys(
    scenario_arg: &str,
    out: &std::path::Path,
    team: Option<&str>,
    days: u32,
) -> Result<String, Failure> {
    let (scenario, _) = load(scenario_arg)?;
    let deployment = Deployment::of(&scenario, team, None).map_err(invalid)?;
    let robots = scenario.followers.len() + 1;
    let written = secure::generate(&deployment.team, robots, out, days).map_err(invalid)?;
    Ok(format!(
        "keys: team {} ({robots} robots, the world and the launcher), {} files in {}, valid for {days} days; keep {} offline\n",
        deployment.team,
        written.len(),
        out.display(),
        out.join(secure::CA_KEY).display()
    ))
}
