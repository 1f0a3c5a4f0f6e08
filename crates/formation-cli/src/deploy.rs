//! `formation agent`, `formation world` and `formation launch`: a team deployed
//! over Zenoh (the `zenoh` feature).

use crate::failure::{Failure, invalid};
use crate::input::load;
use crate::run::{self, Options};
use anyhow::Context;
use formation::io::output::Columns;
use formation::sim::simulation::Simulation;
use formation::transport::network::DEFAULT_SILENCE;
use formation_zenoh::agent::{AgentSettings, Ros2Target, check_robot, run_agent};
use formation_zenoh::deployment::Deployment;
use formation_zenoh::launch::{
    Kill, LaunchPlan, endpoint as launch_endpoint, launch as launch_team,
};
use formation_zenoh::ros2;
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
    /// this ROS_DOMAIN_ID, on the key rmw_zenoh uses.
    #[arg(long, value_name = "N")]
    ros2_domain: Option<u32>,
    /// The robot's ROS 2 namespace, such as /robot3 [default: the root].
    #[arg(long, value_name = "NS", requires = "ros2_domain", default_value = "")]
    ros2_namespace: String,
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

/// `formation agent`.
pub fn agent(
    scenario: &str,
    robot: usize,
    team: &TeamArgs,
    net: &NetArgs,
    ros2_args: &Ros2Args,
) -> Result<String, Failure> {
    let (scenario, _) = load(scenario)?;
    let deployment = deployment(&scenario, team)?;
    check_robot(&scenario, robot).map_err(invalid)?;
    secured_without_ros2(net.secure.is_some(), ros2_args.ros2_domain)?;
    if !ros2::valid_namespace(&ros2_args.ros2_namespace) {
        return Err(invalid(anyhow::anyhow!(
            "--ros2-namespace {:?}: not a ROS 2 namespace (names of letters, digits and _, separated by /)",
            ros2_args.ros2_namespace
        )));
    }
    let settings = AgentSettings {
        robot,
        ros2: ros2_args.ros2_domain.map(|domain| Ros2Target {
            domain,
            namespace: ros2_args.ros2_namespace.clone(),
        }),
        wait: wait(team.wait, "--wait")?,
        quiet_warning: Duration::from_secs(2),
    };
    let session = net.network(robot_process(robot)).open().map_err(invalid)?;
    let mut log = std::io::stderr();
    let report = run_agent(&scenario, &deployment, &session, &settings, &mut log)
        .map_err(|e| Failure::Run(e.context(format!("robot {robot}'s agent"))))?;
    let _ = session.close().wait();
    Ok(format!(
        "robot {robot}: {} ticks, {} messages received, {} malformed, {} refused, {} stale events\n",
        report.ticks,
        report.messages_received,
        report.malformed,
        report.refused.total(),
        report.stale_events
    ))
}

/// `formation world`.
pub fn world(
    scenario_arg: &str,
    rate: f64,
    silence: Option<f64>,
    out: Option<PathBuf>,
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
    /// Also publish ROS 2 Twists in this domain.
    pub ros2_domain: Option<u32>,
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
        ros2_domain,
        endpoint,
        secure,
    } = args;
    let (scenario, _) = load(scenario_arg)?;
    let deployment = deployment(&scenario, team)?;
    secured_without_ros2(secure.is_some(), ros2_domain)?;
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
    let mut world_args = common.clone();
    world_args.extend(["--rate".into(), rate.to_string().into()]);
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
