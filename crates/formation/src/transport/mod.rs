//! How an agent's messages reach other agents.
//!
//! An agent is fed bytes and hands back the bytes it publishes; a deployment
//! carries them over a middleware through this trait
//! ([`crate::agent::follower_tick`]). The simulator carries them over a
//! simulated network ([`crate::transport::network::SimNetwork`]), whose
//! per-robot mailboxes and outboxes let the agents tick in parallel.

pub mod faults;
pub mod network;

/// One agent's connection to its team.
pub trait Transport {
    /// Sends this agent's latest message (encoded bytes) to whoever listens.
    fn publish(&mut self, message: &[u8]);

    /// Appends the messages that arrived since the last call to `inbox`, oldest
    /// first.
    fn drain(&mut self, inbox: &mut Vec<Vec<u8>>);
}
