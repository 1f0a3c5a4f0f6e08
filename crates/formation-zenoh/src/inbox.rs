//! What a process hears: every subscription pushes into one channel, so that a
//! process waits on one queue and never blocks a publisher (the channel is
//! unbounded; a Zenoh callback only moves the bytes).

use crate::keys::{Team, robot_of};
use crate::session::latency;
use crate::world_id::WorldId;
use anyhow::{Result, anyhow};
use std::sync::mpsc::Sender;
use zenoh::Wait;
use zenoh::pubsub::Subscriber;
use zenoh::sample::SampleKind;

/// Which subscription a message came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topic {
    /// The agent's own pose.
    Pose,
    /// The agent's own pose from a ROS 2 topic (CDR).
    Ros2Pose,
    /// Another robot's pose from its ROS 2 topic, for the safety filter.
    Ros2Neighbour,
    /// The poses the agent senses around it (with a `[safety]` section).
    Surroundings,
    /// The reference robot.
    Reference,
    /// Another agent's message (the leader's or a neighbour's).
    Peer,
    /// The end of the run.
    End,
    /// A robot's command.
    Command,
    /// An agent's final report.
    Report,
    /// A world's liveliness token ([`Arrival::world`] names it).
    World,
    /// A robot's liveliness token, `alive` or `ready` ([`Arrival::robot`]
    /// names the robot).
    Token,
}

/// One received sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Arrival {
    /// The subscription it came through.
    pub topic: Topic,
    /// The robot number ending its key, if any.
    pub robot: Option<usize>,
    /// Its payload.
    pub bytes: Vec<u8>,
    /// Publish-to-receipt latency, s, when the sender stamped it.
    pub latency: Option<f64>,
    /// The world its attachment (or, for [`Topic::World`], its key) names.
    pub world: Option<WorldId>,
}

/// Subscribes to `key`; its samples arrive on `to` as `topic`, with the robot
/// number that ends their key.
pub fn subscribe(
    session: &zenoh::Session,
    key: &str,
    topic: Topic,
    to: &Sender<Arrival>,
) -> Result<Subscriber<()>> {
    subscribe_from(session, key, topic, None, to)
}

/// Subscribes to `key`, a topic of robot `robot`; its samples arrive on `to`
/// as `topic` with that robot (a ROS 2 key ends in a type hash, not a robot).
pub fn subscribe_as(
    session: &zenoh::Session,
    key: &str,
    topic: Topic,
    robot: usize,
    to: &Sender<Arrival>,
) -> Result<Subscriber<()>> {
    subscribe_from(session, key, topic, Some(robot), to)
}

fn subscribe_from(
    session: &zenoh::Session,
    key: &str,
    topic: Topic,
    robot: Option<usize>,
    to: &Sender<Arrival>,
) -> Result<Subscriber<()>> {
    let to = to.clone();
    session
        .declare_subscriber(key.to_owned())
        .callback(move |sample| {
            let arrival = Arrival {
                topic,
                robot: robot.or_else(|| robot_of(sample.key_expr().as_str())),
                bytes: sample.payload().to_bytes().into_owned(),
                latency: latency(sample.attachment()),
                world: WorldId::in_attachment(sample.attachment()),
            };
            // A closed channel means the process is shutting down.
            let _ = to.send(arrival);
        })
        .wait()
        .map_err(|e| anyhow!("cannot subscribe to {key}: {e}"))
}

/// Watches `team`'s world tokens: each world that comes up arrives on `to` as
/// [`Topic::World`], those already up first.
pub fn watch_worlds(
    session: &zenoh::Session,
    team: &Team,
    to: &Sender<Arrival>,
) -> Result<Subscriber<()>> {
    watch_tokens(session, &team.every_world(), Topic::World, to)
        .map_err(|e| e.context("cannot watch the team's world tokens"))
}

/// Watches the robots' liveliness tokens on `key` (`alive/*` or `ready/*`):
/// each robot's that comes up arrives on `to` as [`Topic::Token`], those
/// already up first.
pub fn watch_robots(
    session: &zenoh::Session,
    key: &str,
    to: &Sender<Arrival>,
) -> Result<Subscriber<()>> {
    watch_tokens(session, key, Topic::Token, to)
        .map_err(|e| e.context(format!("cannot watch the robots' tokens {key}")))
}

/// Each token on `key` that comes up, on `to` as `topic`: a world's names the
/// world, any other the robot that ends its key.
fn watch_tokens(
    session: &zenoh::Session,
    key: &str,
    topic: Topic,
    to: &Sender<Arrival>,
) -> Result<Subscriber<()>> {
    let to = to.clone();
    session
        .liveliness()
        .declare_subscriber(key.to_owned())
        .history(true)
        .callback(move |sample| {
            if sample.kind() != SampleKind::Put {
                return;
            }
            let key = sample.key_expr().as_str();
            let (robot, world) = match topic {
                Topic::World => (None, WorldId::from_key(key)),
                _ => (robot_of(key), None),
            };
            let arrival = Arrival {
                topic,
                robot,
                bytes: Vec::new(),
                latency: None,
                world,
            };
            let _ = to.send(arrival);
        })
        .wait()
        .map_err(|e| anyhow!("{e}"))
}
