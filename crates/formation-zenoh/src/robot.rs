//! A simulated ROS 2 robot driver (`formation robot`): what a TurtleBot3's
//! driver does on `rmw_zenoh`, for robots that are not there.
//!
//! Each hosted robot subscribes to `cmd_vel` (`geometry_msgs/msg/Twist`) under
//! its namespace, moves its body under the latest command it received
//! (the scenario's `[robot]` body of that robot — wheel limits, motor
//! dynamics — or the ideal unicycle; integrated at the scenario's `dt` by its
//! integrator, [`formation::sim::vehicle`]) and publishes
//! `nav_msgs/msg/Odometry` on `odom` (frame `odom`, child `base_footprint`,
//! the pose in the frame the scenario's poses are in, the velocity it moves
//! at) every `1/odom_rate` s of run time, stamped with its own system clock's
//! UNIX time, as a driver stamps with ROS time. It starts at the scenario's
//! initial pose, at rest.
//!
//! A command is taken when it arrives: the body is first moved to that
//! instant under the previous one. Bytes on `cmd_vel` that are not a Twist
//! with finite components are dropped and counted, and the robot keeps its
//! last command — as a driver does; stopping a robot whose agent went quiet
//! is the agent's job only as far as the agent is alive, which is why the
//! agent stops it when its odometry goes stale (docs/method.md §18).
//!
//! Run time is the run's clock ([`RunClock`]) from `start` (the team's start,
//! or the driver's own start): before it the robot stands still and still
//! publishes its odometry. The driver runs until `stop` is set (Ctrl-C,
//! SIGTERM) or, if given, until run time `until`.

use crate::clock::RunClock;
use crate::hosting::{describe, namespace};
use crate::presence::{self, Entity};
use crate::ros2::messages::{Header, Odometry, PoseType, decode_twist, encode_odometry, topic_key};
use crate::ros2::{self, TWIST_HASH, TWIST_TYPE};
use crate::transport::publisher;
use anyhow::{Result, anyhow};
use formation::model::robot::Robot;
use formation::model::unicycle::Twist;
use formation::scenario::Scenario;
use formation::sim::vehicle::Vehicle;
use serde::Serialize;
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::pubsub::Publisher;

/// What a driver process hosts and how it publishes.
#[derive(Debug, Clone, PartialEq)]
pub struct DriverSettings {
    /// The robots (team numbers) it drives.
    pub robots: Vec<usize>,
    /// `ROS_DOMAIN_ID`.
    pub domain: u32,
    /// Each robot's namespace, a pattern with `{robot}` ([`crate::hosting`]).
    pub namespace: String,
    /// Odometry messages per second of run time, per robot.
    pub odom_rate: f64,
    /// The run's start, ns since the UNIX epoch.
    pub start_unix_ns: i128,
    /// Run seconds per wall second.
    pub rate: f64,
    /// Stop at this run time, s (else only when told to).
    pub until: Option<f64>,
}

/// What one simulated robot did.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct DriverReport {
    /// Its team number.
    pub robot: usize,
    /// Odometry messages published.
    pub odometry: u64,
    /// Twists taken from `cmd_vel`.
    pub commands: u64,
    /// Samples on `cmd_vel` that were not a finite Twist.
    pub malformed: u64,
    /// Odometry messages that could not be published.
    pub publish_errors: u64,
}

/// One hosted robot.
struct Driven {
    report: DriverReport,
    vehicle: Vehicle,
    command: Twist,
    odom: Publisher<'static>,
    seq: i64,
}

/// Runs the robots of `settings` on `session` until `stop` (or `until`);
/// `log` gets what they have to say. Returns what each did.
pub fn run_drivers(
    scenario: &Scenario,
    session: &zenoh::Session,
    settings: &DriverSettings,
    stop: &AtomicBool,
    log: &mut dyn Write,
) -> Result<Vec<DriverReport>> {
    let clock = RunClock::new(settings.start_unix_ns, settings.rate);
    let (tx, rx) = mpsc::channel::<(usize, Vec<u8>)>();
    let mut subscriptions = Vec::new();
    let mut driven = Vec::new();
    let mut presence = Vec::new();
    let gid = session.zid().to_le_bytes();
    for (slot, &robot) in settings.robots.iter().enumerate() {
        let (pose, body) = match Robot::numbered(robot).follower() {
            None => (scenario.leader.pose, scenario.leader.body),
            Some(i) => {
                let f = scenario.followers.get(i).ok_or_else(|| {
                    anyhow!(
                        "--robot {robot}: {} has robots 0 to {}",
                        scenario.name,
                        scenario.followers.len()
                    )
                })?;
                (f.pose, f.body)
            }
        };
        let ns = namespace(&settings.namespace, robot);
        let cmd_vel = ros2::cmd_vel_key(settings.domain, &ns);
        let tx = tx.clone();
        subscriptions.push(
            session
                .declare_subscriber(cmd_vel.clone())
                .callback(move |sample| {
                    let _ = tx.send((slot, sample.payload().to_bytes().into_owned()));
                })
                .wait()
                .map_err(|e| anyhow!("cannot subscribe to {cmd_vel}: {e}"))?,
        );
        let odometry = PoseType::Odometry;
        let odom_key = topic_key(
            settings.domain,
            &ns,
            "odom",
            odometry.type_name(),
            odometry.type_hash(),
        );
        presence.push(presence::declare(
            session,
            settings.domain,
            &ns,
            &format!("formation_robot_{robot}"),
            &[
                Entity::publisher("odom", odometry.type_name(), odometry.type_hash()),
                Entity::subscription("cmd_vel", TWIST_TYPE, TWIST_HASH),
            ],
        )?);
        driven.push(Driven {
            report: DriverReport {
                robot,
                ..DriverReport::default()
            },
            vehicle: Vehicle::new(pose, body, scenario.integrator, scenario.dt),
            command: Twist::default(),
            odom: publisher(session, &odom_key)?,
            seq: 0,
        });
    }
    drop(tx);
    let _ = writeln!(
        log,
        "robots {}: driving (domain {}, odometry at {} Hz)",
        describe(&settings.robots),
        settings.domain,
        settings.odom_rate
    );
    let every = 1.0 / settings.odom_rate;
    let mut next = (clock.now() / every).ceil() * every;
    loop {
        if stop.load(Ordering::SeqCst) || settings.until.is_some_and(|u| next > u) {
            break;
        }
        let due = clock.instant(next);
        loop {
            let left = due.saturating_duration_since(Instant::now());
            match rx.recv_timeout(left.min(Duration::from_millis(200))) {
                Ok((slot, bytes)) => {
                    let d = &mut driven[slot];
                    match decode_twist(&bytes) {
                        Ok(twist) => {
                            let now = clock.now();
                            let held = d.command;
                            d.vehicle.advance(now, |_| held);
                            d.command = twist;
                            d.report.commands += 1;
                        }
                        Err(_) => d.report.malformed += 1,
                    }
                }
                Err(RecvTimeoutError::Timeout) if Instant::now() < due => {
                    if stop.load(Ordering::SeqCst) {
                        break;
                    }
                }
                Err(_) => break,
            }
        }
        let stamp_ns = i64::try_from(clock.unix_ns(next)).unwrap_or(i64::MAX);
        for d in &mut driven {
            let held = d.command;
            d.vehicle.advance(next, |_| held);
            let odometry = Odometry {
                header: Header::at_unix_ns(stamp_ns, "odom").unwrap_or_default(),
                child_frame_id: "base_footprint".to_owned(),
                pose: d.vehicle.pose(),
                twist: d.vehicle.velocity(),
            };
            let Ok(bytes) = encode_odometry(&odometry) else {
                d.report.publish_errors += 1;
                continue;
            };
            d.seq += 1;
            let sent = d
                .odom
                .put(bytes)
                .attachment(ros2::attachment(d.seq, stamp_ns, gid).to_vec())
                .wait();
            match sent {
                Ok(()) => d.report.odometry += 1,
                Err(_) => d.report.publish_errors += 1,
            }
        }
        next += every;
    }
    drop((subscriptions, presence));
    Ok(driven.into_iter().map(|d| d.report).collect())
}
