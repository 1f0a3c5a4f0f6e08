//! One robot's agent as a process of its own (`formation agent`).
//!
//! The agent is the library's sampled-data agent ([`formation::agent`]), the
//! very code the simulator runs; this module only wires it to Zenoh:
//!
//! 1. It subscribes to its pose (`pose/<robot>`), to its sources — the leader's
//!    state if it hears the leader, its neighbours' estimates — or, for the
//!    leader, to the reference robot; with a `[safety]` section, to its
//!    surroundings (`surroundings/<robot>`, the poses of the robots around it);
//!    and to the end of the run.
//! 2. It declares its `alive` token, waits (at most `wait`) until it sees the
//!    world's token ([`crate::world_id`]) and the `alive` tokens of every robot
//!    it talks to, then declares `ready`; a peer that does not show up is
//!    named, and the agent runs without it.
//! 3. It **ticks on its pose**: at the first pose stamped at or after its next
//!    tick (one control period after the last), with the pose's stamp as the
//!    time — the leader also needs the reference of the same stamp. It takes
//!    everything already queued first, so that after a cut, when the network
//!    delivers the poses it held back at once, it ticks once, on the newest. At a tick
//!    it hands the agent the messages stamped before now, ticks, publishes its
//!    message and its command (and, with ROS 2 enabled, the command as a
//!    `Twist` on `cmd_vel`).
//! 4. With a `[safety]` section its agent filters its command against its
//!    surroundings of the tick: those stamped with the pose's stamp, which the
//!    world publishes just before the pose. If they are missing (lost, or
//!    late), it filters against the latest earlier ones it received — the
//!    robots around it were near there a period ago, where an empty list
//!    would let it steer into them — and counts the tick as stale
//!    (`stale_surroundings`, `first_stale_surroundings_at`); see
//!    [`crate::surroundings`]. Its command then carries what the filter did
//!    at the tick — the controller's command before it, and whether it changed
//!    it ([`SafetySample`], a *safe command* of the codec) — for the world's
//!    time series, and it counts what its filter did over the run
//!    (`safety_changed`, `safety_infeasible`, `safety_blocked`), for the
//!    world's summary.
//! 5. It keeps running whatever it hears: bytes that do not decode are dropped
//!    and counted (`malformed`); messages that could not be true — not from
//!    the team's world, under another robot's key, replayed, from the future,
//!    an end before the run's — are refused and counted by reason (`refused`,
//!    [`crate::gate`], docs/method.md §16), so are surroundings with an
//!    implausible stamp (`surroundings_refused`); silence is reported
//!    on its log (no pose for a while, a source gone stale, no path to the
//!    leader, surroundings gone missing).
//! 6. At the end of the run it sends its [`AgentReport`] and returns it.
//!
//! **With ROS 2 poses** ([`PoseSource::Ros2`], docs/method.md §18) there is
//! no world: the agent subscribes to its robot's pose topic
//! (`nav_msgs/msg/Odometry` or `geometry_msgs/msg/PoseStamped`,
//! [`crate::pose_topic`]) instead of `pose/<robot>`, and **ticks on its own
//! clock** ([`crate::clock`]) at `t_k = k·P` from the run's common start,
//! with the newest pose it has. A pose older than the timeout stops the robot
//! (a zero `Twist`) instead of a tick; a tick the process could not take in
//! time is skipped and counted (`missed_periods`), never caught up. The leader
//! integrates the reference robot itself from the scenario
//! ([`formation::sim::vehicle`]), as the world would. At the scenario's
//! duration it stops its robot and ends. Its peers' messages carry their
//! stamps of the same run time; one from more than a period ahead of its
//! clock is refused ([`crate::gate`]), one a little ahead is held until its
//! clock passes it ([`ZenohTransport`]).
//!
//! With a ROS 2 domain the agent also appears in the ROS 2 graph
//! ([`crate::ros2::graph`]): a node `formation_agent_<robot>` in the robot's
//! namespace, publishing `cmd_vel` (and subscribed to its pose topic).

use crate::clock::{RunClock, Schedule};
use crate::deployment::Deployment;
use crate::gate::Gate;
use crate::inbox::{Arrival, Topic, subscribe, subscribe_as, watch_robots, watch_worlds};
use crate::keys::Stage;
use crate::neighbours::Neighbours;
use crate::pose_topic::PoseTopic;
use crate::presence::{self, Entity};
use crate::report::{self, Filing};
use crate::ros2::{self, messages::PoseType};
use crate::session::unix_ns;
use crate::surroundings::Surroundings;
use crate::transport::{ZenohTransport, publisher, put};
use crate::world_id::WorldId;
use anyhow::{Context, Result, anyhow, bail};
use formation::agent::message::{
    CommandMessage, Message, PoseMessage, ReferenceMessage, SafetySample,
};
use formation::agent::{
    AgentStats, FollowerAgent, LeaderAgent, SafetyStage, follower_tick, leader_tick,
};
use formation::dynamics::closed_loop::VelocityProfile;
use formation::dynamics::safety::SafetyRecord;
use formation::estimation::estimator::LeaderEstimate;
use formation::metrics::summary::OwnClockReport;
use formation::metrics::{AgentReport, LatencySummary};
use formation::model::body::Body;
use formation::model::robot::Robot;
use formation::model::unicycle::{Pose, Twist};
use formation::scenario::Scenario;
use formation::sim::sampled::{follower_agent, leader_agent};
use formation::sim::vehicle::Vehicle;
use std::collections::BTreeSet;
use std::io::Write;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};

/// How long an agent waits for each acknowledgement of its report.
const REPORT_TIMEOUT: Duration = Duration::from_secs(1);

/// Where to publish the commands for a ROS 2 robot driver.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ros2Target {
    /// `ROS_DOMAIN_ID`.
    pub domain: u32,
    /// The robot's namespace, such as `/robot3` (empty: the root).
    pub namespace: String,
}

/// Where an agent's pose comes from, and so what it ticks on.
#[derive(Debug, Clone, PartialEq)]
pub enum PoseSource {
    /// The world's pose messages (`pose/<robot>`): it ticks on them, and their
    /// stamps are its clock.
    World,
    /// A ROS 2 topic of the robot (its odometry, or motion capture): it ticks
    /// on its own clock (docs/method.md §18).
    Ros2(Ros2Poses),
}

/// An agent on its own clock, with its pose from a ROS 2 topic.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros2Poses {
    /// The topic, relative to the robot's namespace (`odom`) or absolute.
    pub topic: String,
    /// Its message type.
    pub kind: PoseType,
    /// A pose older than this (s of run time) stops the robot.
    pub timeout: f64,
    /// The run's start, ns since the UNIX epoch: run time 0 on every machine.
    pub start_unix_ns: i128,
    /// Run seconds per wall second.
    pub rate: f64,
    /// With a `[safety]` section: the other robots' namespaces, a pattern
    /// with `{robot}` ([`crate::hosting`]); their poses are on the same topic.
    pub neighbours: Option<String>,
}

/// One agent's own settings.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentSettings {
    /// 0 the leader, 1…n a follower.
    pub robot: usize,
    /// Also publish the command as a ROS 2 `Twist`, and appear in the ROS 2
    /// graph.
    pub ros2: Option<Ros2Target>,
    /// Where its pose comes from.
    pub poses: PoseSource,
    /// How long to wait for the robots it talks to before starting without them.
    pub wait: Duration,
    /// After this long without a pose, the agent says so on its log.
    pub quiet_warning: Duration,
}

enum Role {
    Leader(Box<LeaderAgent>),
    Follower(Box<FollowerAgent>),
}

/// The ROS 2 side: a publisher on `cmd_vel`, its sequence number, and the
/// liveliness tokens that put the agent in the ROS 2 graph.
struct Ros2Output {
    publisher: Publisher<'static>,
    gid: [u8; 16],
    seq: i64,
    _graph: Vec<LivelinessToken>,
}

impl Ros2Output {
    fn publish(&mut self, twist: Twist) -> Result<()> {
        self.seq += 1;
        let stamp = i64::try_from(unix_ns()).unwrap_or(i64::MAX);
        self.publisher
            .put(ros2::encode_twist(twist).to_vec())
            .attachment(ros2::attachment(self.seq, stamp, self.gid).to_vec())
            .wait()
            .map_err(|e| anyhow!("cannot publish the ROS 2 command: {e}"))
    }
}

/// The robots `robot` talks to: its sources and its audience.
fn peers(scenario: &Scenario, robot: usize) -> BTreeSet<usize> {
    let Some(graph) = scenario.graph.as_deref() else {
        return BTreeSet::new();
    };
    let number = |i: usize| Robot::Follower(i).team_number();
    let Some(i) = Robot::numbered(robot).follower() else {
        return graph.hears_leader().iter().map(|&i| number(i)).collect();
    };
    let mut peers: BTreeSet<usize> = graph
        .neighbours(i)
        .iter()
        .map(|&(j, _)| number(j))
        .collect();
    if graph.leader_weight(i) > 0.0 {
        peers.insert(0);
    }
    peers
}

/// Checks that `scenario` has a robot `robot`.
pub fn check_robot(scenario: &Scenario, robot: usize) -> Result<()> {
    let n = scenario.followers.len();
    if robot > n {
        bail!(
            "--robot {robot}: {} has robots 0 (the leader) to {n}",
            scenario.name
        );
    }
    Ok(())
}

/// What the agent's log has said once, not to say it again.
#[derive(Debug, Default)]
struct Said {
    quiet: bool,
    stale_surroundings: bool,
    second_world: bool,
    refused_end: bool,
    stopped: bool,
}

/// One agent, wired: its library agent, its subscriptions' queue, its
/// publishers and what it counts.
struct Wired<'a> {
    robot: usize,
    deployment: &'a Deployment,
    role: Role,
    rx: Receiver<Arrival>,
    _subscriptions: Vec<Subscriber<()>>,
    transport: ZenohTransport,
    command_publisher: Publisher<'static>,
    ros2: Option<Ros2Output>,
    gate: Gate,
    surroundings: Option<Surroundings>,
    /// On ROS 2, with a safety filter: the other robots' pose topics.
    neighbours: Option<Neighbours>,
    /// The poses sensed at the tick being taken.
    sensed: Vec<Pose>,
    report: AgentReport,
    latencies: Vec<f64>,
    told: Told,
    filtered: SafetyRecord,
    said: Said,
    seq: u32,
    inbox: Vec<Vec<u8>>,
    out: Vec<u8>,
    command_bytes: Vec<u8>,
}

/// Runs robot `settings.robot`'s agent of `scenario` on `session` until the end
/// of the run; `log` gets what it has to say. Returns its report (also filed
/// on `report/<robot>`, [`report::file`]).
pub fn run_agent(
    scenario: &Scenario,
    deployment: &Deployment,
    session: &zenoh::Session,
    settings: &AgentSettings,
    log: &mut dyn Write,
) -> Result<AgentReport> {
    let robot = settings.robot;
    check_robot(scenario, robot)?;
    let team = &deployment.team;
    let (tx, rx) = mpsc::channel::<Arrival>();
    let mut subscriptions = Vec::new();
    match &settings.poses {
        PoseSource::World => {
            subscriptions.push(subscribe(session, &team.pose(robot), Topic::Pose, &tx)?);
            subscriptions.push(subscribe(session, &team.end(), Topic::End, &tx)?);
            subscriptions.push(watch_worlds(session, team, &tx)?);
            if robot == 0 {
                let key = team.reference();
                subscriptions.push(subscribe(session, &key, Topic::Reference, &tx)?);
            }
        }
        PoseSource::Ros2(poses) => {
            let target = settings
                .ros2
                .as_ref()
                .context("ROS 2 poses need the robot's ROS 2 domain")?;
            let key = pose_key(target, poses);
            subscriptions.push(subscribe(session, &key, Topic::Ros2Pose, &tx)?);
        }
    }
    let (mut surroundings, mut neighbours) = (None, None);
    match (&settings.poses, deployment.safety_filter(scenario)) {
        (_, None) => {}
        (PoseSource::World, Some(_)) => {
            let key = team.surroundings(robot);
            subscriptions.push(subscribe(session, &key, Topic::Surroundings, &tx)?);
            surroundings = Some(Surroundings::new(robot));
        }
        (PoseSource::Ros2(poses), Some(filter)) => {
            let (Some(target), Some(pattern)) = (&settings.ros2, &poses.neighbours) else {
                bail!(
                    "its safety filter needs the other robots' poses: their namespaces, a pattern with {}",
                    crate::hosting::ROBOT
                );
            };
            let others: Vec<usize> = (0..=scenario.followers.len())
                .filter(|&r| r != robot)
                .collect();
            for &other in &others {
                let key = pose_key(
                    &Ros2Target {
                        domain: target.domain,
                        namespace: crate::hosting::namespace(pattern, other),
                    },
                    poses,
                );
                subscriptions.push(subscribe_as(
                    session,
                    &key,
                    Topic::Ros2Neighbour,
                    other,
                    &tx,
                )?);
            }
            neighbours = Some(Neighbours::new(filter, &others, poses.kind, poses.timeout));
        }
    }
    let peers = peers(scenario, robot);
    let (role, own_key) = if robot == 0 {
        // The filter of the deployment's period (the scenario's own, unless
        // `--period` overrides its `network.period`).
        let agent = leader_agent(scenario, deployment.period)
            .with_safety(deployment.safety_filter(scenario));
        (Role::Leader(Box::new(agent)), team.leader())
    } else {
        for &p in &peers {
            let key = if p == 0 {
                team.leader()
            } else {
                team.estimate(p)
            };
            subscriptions.push(subscribe(session, &key, Topic::Peer, &tx)?);
        }
        let i = robot - 1;
        let xi = scenario.xi()[i];
        let agent = follower_agent(
            scenario,
            scenario.graph.as_deref(),
            i,
            xi,
            deployment.period,
            deployment.timeout,
        )
        .with_safety(deployment.safety_filter(scenario));
        (Role::Follower(Box::new(agent)), team.estimate(robot))
    };
    let transport = ZenohTransport::new(session, &own_key, deployment.period)?;
    let command_publisher = publisher(session, &team.command(robot))?;
    let ros2 = match &settings.ros2 {
        Some(target) => Some(ros2_output(session, target, settings, robot)?),
        None => None,
    };

    let alive = session
        .liveliness()
        .declare_token(team.token(Stage::Alive, robot))
        .wait()
        .map_err(|e| anyhow!("cannot declare the alive token: {e}"))?;
    let mut gate = Gate::new(robot, scenario.duration, deployment);
    let world_wanted = settings.poses == PoseSource::World;
    let came = wait_for_peers(
        session,
        deployment,
        robot,
        &peers,
        world_wanted,
        settings.wait,
        log,
    )?;
    if let Some(world) = came {
        gate.world(world);
    }
    let ready = session
        .liveliness()
        .declare_token(team.token(Stage::Ready, robot))
        .wait()
        .map_err(|e| anyhow!("cannot declare the ready token: {e}"))?;
    let _ = writeln!(log, "robot {robot}: ready (team {team})");

    let mut wired = Wired {
        robot,
        deployment,
        role,
        rx,
        _subscriptions: subscriptions,
        transport,
        command_publisher,
        ros2,
        gate,
        surroundings,
        neighbours,
        sensed: Vec::new(),
        report: AgentReport::default(),
        latencies: Vec::new(),
        told: Told::default(),
        filtered: SafetyRecord::default(),
        said: Said::default(),
        seq: 0,
        inbox: Vec::new(),
        out: Vec::new(),
        command_bytes: Vec::new(),
    };
    match &settings.poses {
        PoseSource::World => wired.on_world_poses(settings, log),
        PoseSource::Ros2(poses) => wired.on_own_clock(scenario, poses, log)?,
    }
    let report = wired.finish();
    let json = serde_json::to_vec(&report)?;
    match report::file(session, &team.report(robot), &json, REPORT_TIMEOUT)? {
        Filing::Acknowledged(1) | Filing::Uncollected => {}
        Filing::Acknowledged(attempt) => {
            let _ = writeln!(
                log,
                "robot {robot}: its report was acknowledged at attempt {attempt}"
            );
        }
        Filing::Lost => {
            let _ = writeln!(
                log,
                "robot {robot}: no collector acknowledged its report in {} attempts of {} s",
                report::ATTEMPTS,
                REPORT_TIMEOUT.as_secs_f64()
            );
        }
    }
    drop((wired, ready, alive));
    Ok(report)
}

/// The key of `target`'s pose topic.
fn pose_key(target: &Ros2Target, poses: &Ros2Poses) -> String {
    ros2::messages::topic_key(
        target.domain,
        &target.namespace,
        &poses.topic,
        poses.kind.type_name(),
        poses.kind.type_hash(),
    )
}

/// The agent's `cmd_vel` publisher, and its presence in the ROS 2 graph: a
/// node `formation_agent_<robot>` in the robot's namespace, publishing
/// `cmd_vel` and, with ROS 2 poses, subscribed to its pose topic.
fn ros2_output(
    session: &zenoh::Session,
    target: &Ros2Target,
    settings: &AgentSettings,
    robot: usize,
) -> Result<Ros2Output> {
    let key = ros2::cmd_vel_key(target.domain, &target.namespace);
    let publisher = publisher(session, &key)?;
    let gid = session.zid().to_le_bytes();
    let mut entities = vec![Entity::publisher(
        "cmd_vel",
        ros2::TWIST_TYPE,
        ros2::TWIST_HASH,
    )];
    if let PoseSource::Ros2(poses) = &settings.poses {
        entities.push(Entity::subscription(
            &poses.topic,
            poses.kind.type_name(),
            poses.kind.type_hash(),
        ));
    }
    let name = format!("formation_agent_{robot}");
    let tokens = presence::declare(session, target.domain, &target.namespace, &name, &entities)?;
    Ok(Ros2Output {
        publisher,
        gid,
        seq: 0,
        _graph: tokens,
    })
}

impl Wired<'_> {
    /// Ticks on the world's poses until the world's end (or the channel
    /// closes).
    fn on_world_poses(&mut self, settings: &AgentSettings, log: &mut dyn Write) {
        let (robot, period) = (self.robot, self.deployment.period);
        let mut pose: Option<PoseMessage> = None;
        let mut reference: Option<ReferenceMessage> = None;
        let mut next_tick = f64::NEG_INFINITY;
        let mut last_heard = Instant::now();
        loop {
            let arrival = match self.rx.recv_timeout(settings.quiet_warning) {
                Ok(a) => a,
                Err(RecvTimeoutError::Timeout) => {
                    if !self.said.quiet {
                        let _ = writeln!(
                            log,
                            "robot {robot}: no pose on {} for {:.1} s; still waiting",
                            self.deployment.team.pose(robot),
                            last_heard.elapsed().as_secs_f64()
                        );
                        self.said.quiet = true;
                    }
                    continue;
                }
                Err(RecvTimeoutError::Disconnected) => break,
            };
            // Everything already queued is taken before the tick, which runs
            // once, on the newest pose: after a cut, the poses the network
            // held back arrive at once, and the agent ticks on the latest,
            // not through each.
            let queued: Vec<Arrival> = std::iter::once(arrival).chain(self.rx.try_iter()).collect();
            for arrival in queued {
                match self.take(arrival, log) {
                    Taken::End => return,
                    Taken::Pose(m) => {
                        pose = Some(m);
                        last_heard = Instant::now();
                        if self.said.quiet {
                            let _ =
                                writeln!(log, "robot {robot}: poses again at t = {:.3} s", m.stamp);
                            self.said.quiet = false;
                        }
                    }
                    Taken::Reference(m) => reference = Some(m),
                    Taken::Other => {}
                }
            }
            let Some(p) = pose else { continue };
            if p.stamp < next_tick - 1e-6 * period {
                continue;
            }
            let now = p.stamp;
            // The leader ticks once it has the reference of the same time.
            let track = reference
                .filter(|r| r.stamp == now)
                .map(|r| (r.pose, r.twist));
            if robot == 0 && track.is_none() {
                continue;
            }
            self.sensed.clear();
            if let Some(s) = &mut self.surroundings {
                self.sensed.extend_from_slice(s.at(now));
            }
            self.tick(now, p.pose, track, log);
            next_tick = now + period;
        }
    }

    /// Ticks on its own clock at `t_k = k·P` from the run's start until the
    /// scenario's duration, with the newest pose of its topic; stops its
    /// robot when that pose is older than the timeout, and at the end.
    fn on_own_clock(
        &mut self,
        scenario: &Scenario,
        poses: &Ros2Poses,
        log: &mut dyn Write,
    ) -> Result<()> {
        let robot = self.robot;
        let clock = RunClock::new(poses.start_unix_ns, poses.rate);
        let mut schedule = Schedule::new(self.deployment.period);
        let mut topic = PoseTopic::new(poses.kind, poses.timeout);
        let spec = &scenario.reference;
        let mut reference =
            Vehicle::new(spec.pose, Body::default(), scenario.integrator, scenario.dt);
        let mut own = OwnClockReport::default();
        let end = scenario.duration + 1e-6 * self.deployment.period;
        if clock.now() > 0.0 {
            let _ = writeln!(
                log,
                "robot {robot}: up {:.3} s after the run's start; ticking from now",
                clock.now()
            );
        }
        while schedule.next_time() <= end {
            let due = clock.instant(schedule.next_time());
            loop {
                let left = due.saturating_duration_since(Instant::now());
                let arrival = if left.is_zero() {
                    match self.rx.try_recv() {
                        Ok(a) => a,
                        Err(_) => break,
                    }
                } else {
                    match self.rx.recv_timeout(left) {
                        Ok(a) => a,
                        Err(RecvTimeoutError::Timeout) => break,
                        Err(RecvTimeoutError::Disconnected) => bail!("its subscriptions closed"),
                    }
                };
                match (arrival.topic, &mut self.neighbours, arrival.robot) {
                    (Topic::Ros2Pose, _, _) => topic.take(&arrival.bytes, &clock, clock.now()),
                    (Topic::Ros2Neighbour, Some(n), Some(other)) => {
                        n.take(other, &arrival.bytes, &clock, clock.now());
                    }
                    _ => {
                        self.take(arrival, log);
                    }
                }
            }
            let lateness = Instant::now().saturating_duration_since(due).as_secs_f64();
            own.max_tick_lateness = own.max_tick_lateness.max(lateness);
            let now = schedule.take(clock.now().max(schedule.next_time()));
            if now > end {
                break;
            }
            self.gate.clock(now);
            let Some((pose, age)) = topic.fresh(&clock, now) else {
                own.stopped_ticks += 1;
                own.first_stopped_at.get_or_insert(now);
                if !self.said.stopped {
                    let _ = writeln!(
                        log,
                        "robot {robot}: t = {now:.3} s: no pose newer than {} s on its pose topic; stopping the robot",
                        poses.timeout
                    );
                    self.said.stopped = true;
                }
                self.stop(log);
                continue;
            };
            if self.said.stopped {
                let _ = writeln!(log, "robot {robot}: t = {now:.3} s: poses again");
                self.said.stopped = false;
            }
            own.max_pose_age = own.max_pose_age.max(age);
            reference.advance(now, |t| spec.at(t));
            let track = (robot == 0).then(|| (reference.pose(), spec.at(now)));
            self.sensed.clear();
            if let Some(n) = &mut self.neighbours {
                self.sensed.extend_from_slice(n.at(&pose, &clock, now));
            }
            self.tick(now, pose, track, log);
        }
        // The run is over: the robot stands still.
        self.stop(log);
        own.missed_periods = schedule.missed();
        own.poses_received = topic.received;
        own.poses_refused = topic.refused;
        self.report.malformed += topic.malformed;
        self.report.own_clock = Some(own);
        Ok(())
    }

    /// Takes one arrival.
    fn take(&mut self, arrival: Arrival, log: &mut dyn Write) -> Taken {
        let robot = self.robot;
        let team = &self.deployment.team;
        self.latencies.extend(arrival.latency);
        let from = arrival.world;
        match (arrival.topic, Message::decode(&arrival.bytes)) {
            (Topic::World, _) => {
                if let Some(id) = from
                    && !self.gate.world(id)
                    && !self.said.second_world
                {
                    let _ = writeln!(
                        log,
                        "robot {robot}: another world ({}) on team {team}; ignoring it",
                        id.chunk()
                    );
                    self.said.second_world = true;
                }
            }
            (Topic::Pose, Ok(Message::Pose(m))) => {
                if let Ok(m) = self.gate.pose(m, from) {
                    return Taken::Pose(m);
                }
            }
            (Topic::Reference, Ok(Message::Reference(m))) => {
                if let Ok(m) = self.gate.reference(m, from) {
                    return Taken::Reference(m);
                }
            }
            (Topic::Surroundings, _) => {
                // Dropped bytes are counted by `surroundings`.
                if let Some(s) = &mut self.surroundings {
                    let _ = s.take(&arrival.bytes);
                }
            }
            (Topic::Peer, Ok(m)) => {
                if self.gate.peer(&m, arrival.robot).is_ok() {
                    self.transport.hold(arrival.bytes);
                }
            }
            // The agent counts what does not decode.
            (Topic::Peer, Err(_)) => self.transport.hold(arrival.bytes),
            (Topic::End, Ok(Message::End { stamp })) => match self.gate.end(stamp, from) {
                Ok(()) => return Taken::End,
                Err(why) => {
                    if !self.said.refused_end {
                        let _ = writeln!(
                            log,
                            "robot {robot}: refused an end stamped {stamp:.3} s ({why:?}); carrying on"
                        );
                        self.said.refused_end = true;
                    }
                }
            },
            _ => self.report.malformed += 1,
        }
        Taken::Other
    }

    /// One tick at `now` from `pose` (and, for the leader, the reference
    /// robot's pose and velocity): the agent's message and its command.
    fn tick(
        &mut self,
        now: f64,
        pose: Pose,
        reference: Option<(Pose, Twist)>,
        log: &mut dyn Write,
    ) {
        let robot = self.robot;
        let (command, filter, estimate, safety) = match &mut self.role {
            Role::Leader(agent) => {
                let (r_pose, r_twist) = reference.unwrap_or_default();
                let sensed = &self.sensed;
                let command = leader_tick(
                    agent,
                    &mut self.transport,
                    now,
                    pose,
                    r_pose,
                    r_twist,
                    sensed,
                    &mut self.out,
                );
                let safe = sample(&mut self.filtered, agent.safety());
                let estimate = LeaderEstimate {
                    pose,
                    speed: command.v,
                };
                (command, agent.filter(), estimate, safe)
            }
            Role::Follower(agent) => {
                self.transport.release_before(now);
                let sensed = &self.sensed;
                let command = follower_tick(
                    agent,
                    &mut self.transport,
                    now,
                    pose,
                    sensed,
                    &mut self.inbox,
                    &mut self.out,
                );
                let safe = sample(&mut self.filtered, agent.safety());
                self.told.update(agent.stats(), robot, now, log);
                (command, agent.filter(), agent.estimate(), safe)
            }
        };
        if let Some(at) = self
            .surroundings
            .as_ref()
            .and_then(|s| s.stats().first_stale_at)
            && !self.said.stale_surroundings
        {
            let _ = writeln!(
                log,
                "robot {robot}: t = {at:.3} s: no surroundings of the tick on {}; filtering against the latest earlier ones",
                self.deployment.team.surroundings(robot)
            );
            self.said.stale_surroundings = true;
        }
        self.report.ticks += 1;
        self.seq = self.seq.wrapping_add(1);
        Message::Command(CommandMessage {
            robot: u16::try_from(robot).unwrap_or(u16::MAX),
            seq: self.seq,
            stamp: now,
            twist: command,
            filter,
            estimate,
            safety,
        })
        .encode(&mut self.command_bytes);
        let mut sent = put(&self.command_publisher, self.command_bytes.clone());
        if let Some(ros2) = &mut self.ros2 {
            sent = sent.and(ros2.publish(command));
        }
        self.published(sent, now, log);
    }

    /// Stops the robot: a zero `Twist` on `cmd_vel`.
    fn stop(&mut self, log: &mut dyn Write) {
        if let Some(ros2) = &mut self.ros2 {
            let sent = ros2.publish(Twist::default());
            self.published(sent, f64::NAN, log);
        }
    }

    fn published(&mut self, sent: Result<()>, now: f64, log: &mut dyn Write) {
        if let Err(e) = sent {
            if self.report.publish_errors == 0 {
                let _ = writeln!(
                    log,
                    "robot {}: t = {now:.3} s: {e:#}; carrying on",
                    self.robot
                );
            }
            self.report.publish_errors += 1;
        }
    }

    /// Its report, once the run is over.
    fn finish(&mut self) -> AgentReport {
        let mut report = std::mem::take(&mut self.report);
        if let Role::Follower(agent) = &self.role {
            let stats = agent.stats();
            report.messages_received = stats.received;
            report.malformed += stats.undecodable;
            report.stale_events = stats.stale_events;
            report.path_lost_at = stats.path_lost_at.clone();
            report.path_regained_at = stats.path_regained_at.clone();
            report.refused.add(&stats.refused);
        }
        report.refused.add(self.gate.refused());
        if let Some(s) = &self.surroundings {
            let stats = s.stats();
            report.malformed += stats.malformed;
            report.safety_changed = Some(self.filtered.changed);
            report.safety_infeasible = Some(self.filtered.infeasible);
            report.safety_blocked = Some(self.filtered.blocked);
            report.surroundings_received = Some(stats.received);
            report.surroundings_refused = Some(stats.refused);
            report.stale_surroundings = Some(stats.stale_ticks);
            report.first_stale_surroundings_at = stats.first_stale_at;
        }
        if let Some(n) = &self.neighbours {
            let [received, refused, malformed] = n.counts();
            report.malformed += malformed;
            report.safety_changed = Some(self.filtered.changed);
            report.safety_infeasible = Some(self.filtered.infeasible);
            report.safety_blocked = Some(self.filtered.blocked);
            report.surroundings_received = Some(received);
            report.surroundings_refused = Some(refused);
            report.stale_surroundings = Some(n.stale_ticks);
            report.first_stale_surroundings_at = n.first_stale_at;
        }
        (report.late_messages, report.first_late_at) = self.transport.late();
        report.publish_errors += self.transport.publish_errors();
        report.latency = LatencySummary::of(&mut self.latencies);
        report
    }
}

/// What an arrival was, for the loop that ticks.
enum Taken {
    End,
    Pose(PoseMessage),
    Reference(ReferenceMessage),
    Other,
}

/// What a follower's log has said of its sources so far.
#[derive(Debug, Default)]
struct Told {
    stale: u64,
    lost: usize,
    regained: usize,
}

impl Told {
    /// Says on `log` what `stats` counts that it has not said yet: a source
    /// gone stale, a path to the leader lost, or found again.
    fn update(&mut self, stats: &AgentStats, robot: usize, now: f64, log: &mut dyn Write) {
        let news = [
            (stats.stale_events > self.stale)
                .then(|| format!("a source went stale ({} so far)", stats.stale_events)),
            (stats.path_lost_at.len() > self.lost)
                .then(|| "no path to the leader; dead-reckoning its estimate".to_owned()),
            (stats.path_regained_at.len() > self.regained)
                .then(|| "a path to the leader again; correcting its estimate".to_owned()),
        ];
        for line in news.into_iter().flatten() {
            let _ = writeln!(log, "robot {robot}: t = {now:.3} s: {line}");
        }
        self.stale = stats.stale_events;
        self.lost = stats.path_lost_at.len();
        self.regained = stats.path_regained_at.len();
    }
}

/// What the safety filter did at the tick just run, counted into `record`.
fn sample(record: &mut SafetyRecord, stage: Option<&SafetyStage>) -> Option<SafetySample> {
    let stage = stage?;
    let last = stage.last();
    record.count(last);
    Some(SafetySample {
        nominal: stage.nominal(),
        changed: last.changed,
        infeasible: last.infeasible,
        blocked: last.blocked,
    })
}

/// Waits until the world's token (if `world_wanted`) and the `alive` tokens of
/// every robot in `peers` are seen, at most `wait`; names those that did not
/// show up. Returns the first world seen.
fn wait_for_peers(
    session: &zenoh::Session,
    deployment: &Deployment,
    robot: usize,
    peers: &BTreeSet<usize>,
    world_wanted: bool,
    wait: Duration,
    log: &mut dyn Write,
) -> Result<Option<WorldId>> {
    let (tx, rx) = mpsc::channel();
    let waiting = "waiting for the world and the robots it talks to";
    let team = &deployment.team;
    let _robots = watch_robots(session, &team.every_token(Stage::Alive), &tx).context(waiting)?;
    let _worlds = watch_worlds(session, team, &tx).context(waiting)?;
    let mut missing = peers.clone();
    let mut world = None;
    let deadline = Instant::now() + wait;
    while !missing.is_empty() || (world_wanted && world.is_none()) {
        let left = deadline.saturating_duration_since(Instant::now());
        match rx.recv_timeout(left) {
            Ok(a) => {
                if let Some(r) = a.robot {
                    missing.remove(&r);
                }
                if let Some(w) = a.world {
                    world.get_or_insert(w);
                }
            }
            Err(_) => break,
        }
    }
    let waited = wait.as_secs_f64();
    if world_wanted && world.is_none() {
        let _ = writeln!(
            log,
            "robot {robot}: no world on team {} after {waited:.0} s; waiting for one while it starts",
            deployment.team
        );
    }
    if !missing.is_empty() {
        let names: Vec<String> = missing.iter().map(usize::to_string).collect();
        let _ = writeln!(
            log,
            "robot {robot}: cannot reach robots {} after {waited:.0} s; starting without them",
            names.join(", ")
        );
    }
    Ok(world)
}
