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

use crate::deployment::Deployment;
use crate::gate::Gate;
use crate::inbox::{Arrival, Topic, subscribe, watch_worlds};
use crate::keys::{Stage, robot_of};
use crate::ros2;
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
use formation::dynamics::safety::SafetyRecord;
use formation::estimation::estimator::LeaderEstimate;
use formation::metrics::{AgentReport, LatencySummary};
use formation::model::robot::Robot;
use formation::model::unicycle::{Pose, Twist};
use formation::scenario::Scenario;
use formation::sim::sampled::{follower_agent, leader_agent};
use std::collections::BTreeSet;
use std::io::Write;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::pubsub::Publisher;
use zenoh::sample::SampleKind;

/// Where to publish the commands for a ROS 2 robot driver.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ros2Target {
    /// `ROS_DOMAIN_ID`.
    pub domain: u32,
    /// The robot's namespace, such as `/robot3` (empty: the root).
    pub namespace: String,
}

/// One agent process's own settings.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentSettings {
    /// 0 the leader, 1…n a follower.
    pub robot: usize,
    /// Also publish the command as a ROS 2 `Twist`.
    pub ros2: Option<Ros2Target>,
    /// How long to wait for the robots it talks to before starting without them.
    pub wait: Duration,
    /// After this long without a pose, the agent says so on its log.
    pub quiet_warning: Duration,
}

enum Role {
    Leader(Box<LeaderAgent>),
    Follower(Box<FollowerAgent>),
}

/// The ROS 2 side: a publisher on `cmd_vel` and its sequence number.
struct Ros2Output {
    publisher: Publisher<'static>,
    gid: [u8; 16],
    seq: i64,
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

/// Runs robot `settings.robot`'s agent of `scenario` on `session` until the end
/// of the run; `log` gets what it has to say. Returns its report (also sent on
/// `report/<robot>`).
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
    let mut subscriptions = vec![
        subscribe(session, &team.pose(robot), Topic::Pose, &tx)?,
        subscribe(session, &team.end(), Topic::End, &tx)?,
        watch_worlds(session, team, &tx)?,
    ];
    let mut surroundings = None;
    if scenario.safety.is_some() {
        let key = team.surroundings(robot);
        subscriptions.push(subscribe(session, &key, Topic::Surroundings, &tx)?);
        surroundings = Some(Surroundings::new(robot));
    }
    let peers = peers(scenario, robot);
    let (mut role, own_key) = if robot == 0 {
        subscriptions.push(subscribe(
            session,
            &team.reference(),
            Topic::Reference,
            &tx,
        )?);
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
    let mut transport = ZenohTransport::new(session, &own_key, deployment.period)?;
    let command_publisher = publisher(session, &team.command(robot))?;
    let mut ros2 = match &settings.ros2 {
        Some(target) => Some(Ros2Output {
            publisher: publisher(
                session,
                &ros2::cmd_vel_key(target.domain, &target.namespace),
            )?,
            gid: session.zid().to_le_bytes(),
            seq: 0,
        }),
        None => None,
    };

    let alive = session
        .liveliness()
        .declare_token(team.token(Stage::Alive, robot))
        .wait()
        .map_err(|e| anyhow!("cannot declare the alive token: {e}"))?;
    let mut gate = Gate::new(robot, scenario.duration, deployment);
    if let Some(world) = wait_for_peers(session, deployment, robot, &peers, settings.wait, log)? {
        gate.world(world);
    }
    let ready = session
        .liveliness()
        .declare_token(team.token(Stage::Ready, robot))
        .wait()
        .map_err(|e| anyhow!("cannot declare the ready token: {e}"))?;
    let _ = writeln!(log, "robot {robot}: ready (team {team})");

    let mut report = AgentReport::default();
    let mut latencies = Vec::new();
    let mut pose: Option<PoseMessage> = None;
    let mut reference: Option<ReferenceMessage> = None;
    let mut next_tick = f64::NEG_INFINITY;
    let (mut inbox, mut out, mut command_bytes) = (Vec::new(), Vec::new(), Vec::new());
    let mut seq = 0u32;
    let mut last_heard = Instant::now();
    let mut quiet_said = false;
    let mut told = Told::default();
    let mut filtered = SafetyRecord::default();
    let mut stale_surroundings_said = false;
    let (mut second_world_said, mut refused_end_said) = (false, false);
    loop {
        let arrival = match rx.recv_timeout(settings.quiet_warning) {
            Ok(a) => a,
            Err(RecvTimeoutError::Timeout) => {
                if !quiet_said {
                    let _ = writeln!(
                        log,
                        "robot {robot}: no pose on {} for {:.1} s; still waiting",
                        team.pose(robot),
                        last_heard.elapsed().as_secs_f64()
                    );
                    quiet_said = true;
                }
                continue;
            }
            Err(RecvTimeoutError::Disconnected) => break,
        };
        // Everything already queued is taken before the tick, which runs once,
        // on the newest pose: after a cut, the poses the network held back
        // arrive at once, and the agent ticks on the latest, not through each.
        let mut ended = false;
        for arrival in std::iter::once(arrival).chain(rx.try_iter()) {
            latencies.extend(arrival.latency);
            let from = arrival.world;
            match (arrival.topic, Message::decode(&arrival.bytes)) {
                (Topic::World, _) => {
                    if let Some(id) = from
                        && !gate.world(id)
                        && !second_world_said
                    {
                        let _ = writeln!(
                            log,
                            "robot {robot}: another world ({}) on team {team}; ignoring it",
                            id.chunk()
                        );
                        second_world_said = true;
                    }
                }
                (Topic::Pose, Ok(Message::Pose(m))) => {
                    let Ok(m) = gate.pose(m, from) else { continue };
                    pose = Some(m);
                    last_heard = Instant::now();
                    if quiet_said {
                        let _ = writeln!(log, "robot {robot}: poses again at t = {:.3} s", m.stamp);
                        quiet_said = false;
                    }
                }
                (Topic::Reference, Ok(Message::Reference(m))) => {
                    if let Ok(m) = gate.reference(m, from) {
                        reference = Some(m);
                    }
                }
                (Topic::Surroundings, _) => {
                    // Dropped bytes are counted by `surroundings`.
                    if let Some(s) = &mut surroundings {
                        let _ = s.take(&arrival.bytes);
                    }
                }
                (Topic::Peer, Ok(m)) => {
                    if gate.peer(&m, arrival.robot).is_ok() {
                        transport.hold(arrival.bytes);
                    }
                }
                // The agent counts what does not decode.
                (Topic::Peer, Err(_)) => transport.hold(arrival.bytes),
                (Topic::End, Ok(Message::End { stamp })) => match gate.end(stamp, from) {
                    Ok(()) => {
                        ended = true;
                        break;
                    }
                    Err(why) => {
                        if !refused_end_said {
                            let _ = writeln!(
                                log,
                                "robot {robot}: refused an end stamped {stamp:.3} s ({why:?}); carrying on"
                            );
                            refused_end_said = true;
                        }
                    }
                },
                _ => report.malformed += 1,
            }
        }
        if ended {
            break;
        }
        let Some(p) = pose else { continue };
        if p.stamp < next_tick - 1e-6 * deployment.period {
            continue;
        }
        let now = p.stamp;
        let (command, filter, estimate, safety) = match &mut role {
            Role::Leader(agent) => {
                // The leader ticks once it has the reference of the same time.
                let Some(r) = reference.filter(|r| r.stamp == now) else {
                    continue;
                };
                let sensed = around(&mut surroundings, now);
                let command = leader_tick(
                    agent,
                    &mut transport,
                    now,
                    p.pose,
                    r.pose,
                    r.twist,
                    sensed,
                    &mut out,
                );
                let safe = sample(&mut filtered, agent.safety());
                let estimate = LeaderEstimate {
                    pose: p.pose,
                    speed: command.v,
                };
                (command, agent.filter(), estimate, safe)
            }
            Role::Follower(agent) => {
                transport.release_before(now);
                let sensed = around(&mut surroundings, now);
                let command = follower_tick(
                    agent,
                    &mut transport,
                    now,
                    p.pose,
                    sensed,
                    &mut inbox,
                    &mut out,
                );
                let safe = sample(&mut filtered, agent.safety());
                told.update(agent.stats(), robot, now, log);
                (command, agent.filter(), agent.estimate(), safe)
            }
        };
        if let Some(at) = surroundings.as_ref().and_then(|s| s.stats().first_stale_at)
            && !stale_surroundings_said
        {
            let _ = writeln!(
                log,
                "robot {robot}: t = {at:.3} s: no surroundings of the tick on {}; filtering against the latest earlier ones",
                team.surroundings(robot)
            );
            stale_surroundings_said = true;
        }
        next_tick = now + deployment.period;
        report.ticks += 1;
        seq = seq.wrapping_add(1);
        Message::Command(CommandMessage {
            robot: p.robot,
            seq,
            stamp: now,
            twist: command,
            filter,
            estimate,
            safety,
        })
        .encode(&mut command_bytes);
        let mut sent = put(&command_publisher, command_bytes.clone());
        if let Some(ros2) = &mut ros2 {
            sent = sent.and(ros2.publish(command));
        }
        if let Err(e) = sent {
            if report.publish_errors == 0 {
                let _ = writeln!(log, "robot {robot}: t = {now:.3} s: {e:#}; carrying on");
            }
            report.publish_errors += 1;
        }
    }
    if let Role::Follower(agent) = &role {
        let stats = agent.stats();
        report.messages_received = stats.received;
        report.malformed += stats.undecodable;
        report.stale_events = stats.stale_events;
        report.path_lost_at = stats.path_lost_at.clone();
        report.path_regained_at = stats.path_regained_at.clone();
        report.refused.add(&stats.refused);
    }
    report.refused.add(gate.refused());
    if let Some(s) = &surroundings {
        let stats = s.stats();
        report.malformed += stats.malformed;
        report.safety_changed = Some(filtered.changed);
        report.safety_infeasible = Some(filtered.infeasible);
        report.safety_blocked = Some(filtered.blocked);
        report.surroundings_received = Some(stats.received);
        report.surroundings_refused = Some(stats.refused);
        report.stale_surroundings = Some(stats.stale_ticks);
        report.first_stale_surroundings_at = stats.first_stale_at;
    }
    (report.late_messages, report.first_late_at) = transport.late();
    report.publish_errors += transport.publish_errors();
    report.latency = LatencySummary::of(&mut latencies);
    let json = serde_json::to_vec(&report)?;
    session
        .put(team.report(robot), json)
        .wait()
        .map_err(|e| anyhow!("cannot send the report: {e}"))?;
    drop((ready, alive, subscriptions));
    Ok(report)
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

/// The poses to filter against at a tick at `now`: none without a safety
/// filter.
fn around(surroundings: &mut Option<Surroundings>, now: f64) -> &[Pose] {
    match surroundings {
        Some(s) => s.at(now),
        None => &[],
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

/// Waits until the world's token and the `alive` tokens of every robot in
/// `peers` are seen, at most `wait`; names those that did not show up. Returns
/// the first world seen.
fn wait_for_peers(
    session: &zenoh::Session,
    deployment: &Deployment,
    robot: usize,
    peers: &BTreeSet<usize>,
    wait: Duration,
    log: &mut dyn Write,
) -> Result<Option<WorldId>> {
    let (tx, rx) = mpsc::channel();
    let watch = |key: String, of_world: bool| {
        let tx = tx.clone();
        session
            .liveliness()
            .declare_subscriber(key)
            .history(true)
            .callback(move |sample| {
                if sample.kind() == SampleKind::Put {
                    let key = sample.key_expr().as_str();
                    let _ = tx.send(if of_world {
                        Err(WorldId::from_key(key))
                    } else {
                        Ok(robot_of(key))
                    });
                }
            })
            .wait()
            .map_err(|e| anyhow!("cannot watch the team's tokens: {e}"))
            .context("waiting for the world and the robots it talks to")
    };
    let _robots = watch(deployment.team.every_token(Stage::Alive), false)?;
    let _worlds = watch(deployment.team.every_world(), true)?;
    let mut missing = peers.clone();
    let mut world = None;
    let deadline = Instant::now() + wait;
    while !missing.is_empty() || world.is_none() {
        let left = deadline.saturating_duration_since(Instant::now());
        match rx.recv_timeout(left) {
            Ok(Ok(Some(r))) => {
                missing.remove(&r);
            }
            Ok(Err(Some(w))) => {
                world.get_or_insert(w);
            }
            Ok(_) => {}
            Err(_) => break,
        }
    }
    let waited = wait.as_secs_f64();
    if world.is_none() {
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
