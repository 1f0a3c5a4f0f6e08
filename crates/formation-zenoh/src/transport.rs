//! [`ZenohTransport`]: an agent's [`Transport`] over Zenoh.

use crate::session::sent_now;
use anyhow::{Result, anyhow};
use formation::agent::message::Message;
use formation::transport::Transport;
use zenoh::Wait;
use zenoh::pubsub::Publisher;
use zenoh::qos::CongestionControl;

/// An agent's connection to its team over Zenoh: it publishes on its own key,
/// and hands the agent what its subscriptions brought.
///
/// Messages are held until the tick after the one they were sent at: at a tick
/// at time `t`, [`drain`](Transport::drain) gives only the messages stamped
/// before `t` (and the bytes that do not decode, for the agent to count), so
/// that, as in the simulated network, no agent reads a message sent at the same
/// instant — whatever the order the processes tick in.
pub struct ZenohTransport {
    publisher: Publisher<'static>,
    period: f64,
    held: Vec<Vec<u8>>,
    before: f64,
    publish_errors: u64,
    late: u64,
    first_late: Option<f64>,
}

impl ZenohTransport {
    /// A transport publishing on `key`, for an agent ticking every `period`.
    pub fn new(session: &zenoh::Session, key: &str, period: f64) -> Result<Self> {
        Ok(Self {
            publisher: publisher(session, key)?,
            period,
            held: Vec::new(),
            before: f64::NEG_INFINITY,
            publish_errors: 0,
            late: 0,
            first_late: None,
        })
    }

    /// Keeps a received message for a later [`drain`](Transport::drain).
    pub fn hold(&mut self, bytes: Vec<u8>) {
        self.held.push(bytes);
    }

    /// The next drain gives the messages stamped before `now`.
    pub fn release_before(&mut self, now: f64) {
        self.before = now;
    }

    /// Publications that failed (a session being closed).
    pub fn publish_errors(&self) -> u64 {
        self.publish_errors
    }

    /// Messages that arrived too late for the tick after the one they were sent
    /// at (the one a simulated network with no latency delivers them at), and
    /// the earliest such tick, s.
    pub fn late(&self) -> (u64, Option<f64>) {
        (self.late, self.first_late)
    }
}

impl Transport for ZenohTransport {
    fn publish(&mut self, message: &[u8]) {
        if put(&self.publisher, message.to_vec()).is_err() {
            self.publish_errors += 1;
        }
    }

    fn drain(&mut self, inbox: &mut Vec<Vec<u8>>) {
        let (before, period) = (self.before, self.period);
        let mut kept = Vec::new();
        for bytes in self.held.drain(..) {
            let Ok(stamp) = Message::decode(&bytes).map(|m| m.stamp()) else {
                inbox.push(bytes);
                continue;
            };
            if stamp >= before {
                kept.push(bytes);
                continue;
            }
            // Due at the first tick after `stamp`.
            let due = stamp + period;
            if before > due + 1e-6 * period {
                self.late += 1;
                self.first_late = Some(self.first_late.map_or(due, |f| f.min(due)));
            }
            inbox.push(bytes);
        }
        self.held = kept;
    }
}

/// A publisher on `key` that sends each message at once (no batching) and never
/// blocks: a slow receiver loses messages rather than stalling a control loop.
pub fn publisher(session: &zenoh::Session, key: &str) -> Result<Publisher<'static>> {
    session
        .declare_publisher(key.to_owned())
        .express(true)
        .congestion_control(CongestionControl::Drop)
        .wait()
        .map_err(|e| anyhow!("cannot publish on {key}: {e}"))
}

/// Publishes `payload` with the [`sent_now`] attachment.
pub fn put(publisher: &Publisher<'_>, payload: Vec<u8>) -> Result<()> {
    put_with(publisher, payload, sent_now().to_vec())
}

/// Publishes `payload` with `attachment` (one that starts with [`sent_now`]'s
/// bytes, such as a world's [`crate::world_id::WorldId::attachment`]).
pub fn put_with(publisher: &Publisher<'_>, payload: Vec<u8>, attachment: Vec<u8>) -> Result<()> {
    publisher
        .put(payload)
        .attachment(attachment)
        .wait()
        .map_err(|e| anyhow!("cannot publish on {}: {e}", publisher.key_expr()))
}
