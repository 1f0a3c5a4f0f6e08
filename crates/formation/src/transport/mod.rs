//! How an agent's messages reach other agents.
//!
//! The agent code only ever sees this trait: the simulator gives it a simulated
//! network ([`crate::transport::network::SimNetwork`]); a deployment gives it a middleware.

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
