//! A process's presence in the ROS 2 graph: the liveliness tokens of a node
//! and its publishers and subscriptions ([`crate::ros2::graph`]), declared on
//! its Zenoh session, so that `ros2 node list` and `ros2 topic list` on the
//! same `rmw_zenoh` network show it. Dropping the tokens takes it out again.
//!
//! Node and entity ids must be unique within a session; they are drawn from
//! one counter per process (a process has one session), as `rmw_zenoh` draws
//! them from its context.

use crate::ros2::graph::{self, EntityKind, Qos};
use anyhow::{Result, anyhow};
use std::sync::atomic::{AtomicU64, Ordering};
use zenoh::Wait;
use zenoh::liveliness::LivelinessToken;

/// The next node or entity id of this process.
fn next_id() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

/// A publisher or subscription to declare, with the default QoS profile
/// (reliable, volatile, keep last 10).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entity {
    kind: EntityKind,
    topic: String,
    type_name: String,
    type_hash: String,
}

impl Entity {
    /// A publisher on `topic` (relative to the node's namespace, or absolute).
    pub fn publisher(topic: &str, type_name: &str, type_hash: &str) -> Self {
        Self::new(EntityKind::Publisher, topic, type_name, type_hash)
    }

    /// A subscription to `topic`.
    pub fn subscription(topic: &str, type_name: &str, type_hash: &str) -> Self {
        Self::new(EntityKind::Subscription, topic, type_name, type_hash)
    }

    fn new(kind: EntityKind, topic: &str, type_name: &str, type_hash: &str) -> Self {
        Self {
            kind,
            topic: topic.to_owned(),
            type_name: type_name.to_owned(),
            type_hash: type_hash.to_owned(),
        }
    }
}

/// Declares node `name` in `namespace` of ROS 2 domain `domain` on
/// `session`, with `entities`; the tokens live as long as the returned
/// vector.
pub fn declare(
    session: &zenoh::Session,
    domain: u32,
    namespace: &str,
    name: &str,
    entities: &[Entity],
) -> Result<Vec<LivelinessToken>> {
    let node = graph::Node {
        domain,
        zid: session.zid().to_string(),
        id: next_id(),
        enclave: String::new(),
        namespace: namespace.to_owned(),
        name: name.to_owned(),
    };
    let keys = std::iter::once(node.token()).chain(entities.iter().map(|e| {
        graph::Entity {
            kind: e.kind,
            id: next_id(),
            topic: e.topic.clone(),
            type_name: e.type_name.clone(),
            type_hash: e.type_hash.clone(),
            qos: Qos::default(),
        }
        .token(&node)
    }));
    keys.map(|key| {
        session
            .liveliness()
            .declare_token(key.clone())
            .wait()
            .map_err(|e| anyhow!("cannot declare the ROS 2 graph token {key}: {e}"))
    })
    .collect()
}
