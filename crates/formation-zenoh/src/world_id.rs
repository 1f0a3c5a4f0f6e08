//! The world's session, named (docs/method.md §16.2): which poses, references
//! and ends an agent believes.
//!
//! The world declares the liveliness token `world/<id>`, where `<id>` is its
//! Zenoh session id in 32 hex digits, before it waits for the agents, and
//! every pose, surroundings, reference and end it publishes carries the
//! attachment `[sent: u64 LE ns since the UNIX epoch][id: 16 bytes]` (other
//! processes attach only the 8-byte send time). An agent takes the first
//! world it sees as the team's, and refuses poses, references and ends
//! without its id ([`Refusal::NotFromWorld`](formation::agent::plausibility::Refusal)).
//!
//! This binds a run to the world it started with: a stranger's naive
//! message, or a second world under the same team name, is refused. It is not
//! authentication: the id travels in the clear, and a peer that reads the
//! network can copy it. Only the secured mode ([`crate::secure`]) authenticates.

use crate::keys::Team;
use crate::session::sent_now;
use anyhow::{Result, anyhow};
use std::fmt::Write;
use zenoh::Wait;
use zenoh::bytes::ZBytes;
use zenoh::liveliness::LivelinessToken;

/// A world's session id.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WorldId([u8; 16]);

impl WorldId {
    /// The id of the world on `session`.
    pub fn of(session: &zenoh::Session) -> Self {
        Self(session.zid().to_le_bytes())
    }

    /// Its 32 hex digits, the last chunk of its token's key.
    pub fn chunk(&self) -> String {
        self.0.iter().fold(String::with_capacity(32), |mut s, b| {
            let _ = write!(s, "{b:02x}");
            s
        })
    }

    /// The id the last chunk of `key` (a world token's) names, if it is one.
    ///
    /// ```
    /// use formation_zenoh::world_id::WorldId;
    /// let key = format!("formation/t/world/{}", "0a".repeat(16));
    /// assert_eq!(WorldId::from_key(&key).unwrap().chunk(), "0a".repeat(16));
    /// assert_eq!(WorldId::from_key("formation/t/world/0a"), None);
    /// assert_eq!(WorldId::from_key(&format!("formation/t/world/{}", "zz".repeat(16))), None);
    /// ```
    pub fn from_key(key: &str) -> Option<Self> {
        let chunk = key.rsplit('/').next()?.as_bytes();
        if chunk.len() != 32 {
            return None;
        }
        let mut id = [0u8; 16];
        for (b, pair) in id.iter_mut().zip(chunk.chunks(2)) {
            *b = u8::from_str_radix(std::str::from_utf8(pair).ok()?, 16).ok()?;
        }
        Some(Self(id))
    }

    /// The attachment of the world's publications: the send time, then the id.
    pub fn attachment(&self) -> Vec<u8> {
        let mut a = Vec::with_capacity(24);
        a.extend_from_slice(&sent_now());
        a.extend_from_slice(&self.0);
        a
    }

    /// The id an attachment carries, if it is a world's.
    pub fn in_attachment(attachment: Option<&ZBytes>) -> Option<Self> {
        let bytes = attachment?.to_bytes();
        let id: [u8; 16] = bytes.get(8..)?.try_into().ok()?;
        Some(Self(id))
    }

    /// Declares its token on `session`, for `team`.
    pub fn declare(&self, session: &zenoh::Session, team: &Team) -> Result<LivelinessToken> {
        session
            .liveliness()
            .declare_token(team.world(&self.chunk()))
            .wait()
            .map_err(|e| anyhow!("cannot declare the world's token: {e}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_id_goes_through_the_key_and_the_attachment() {
        let id = WorldId(core::array::from_fn(|k| (k * 17) as u8));
        let team = Team::new("t").unwrap();
        assert_eq!(WorldId::from_key(&team.world(&id.chunk())), Some(id));
        let a = ZBytes::from(id.attachment());
        assert_eq!(WorldId::in_attachment(Some(&a)), Some(id));
        // Another process's attachment (the send time only) names no world.
        assert_eq!(
            WorldId::in_attachment(Some(&ZBytes::from(sent_now().to_vec()))),
            None
        );
        assert_eq!(WorldId::in_attachment(None), None);
        assert_eq!(
            WorldId::in_attachment(Some(&ZBytes::from(vec![0u8; 25]))),
            None
        );
    }
}
