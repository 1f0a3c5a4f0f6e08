//! Opening a Zenoh session: loopback-only defaults, explicit endpoints, or a
//! Zenoh configuration file passed through.
//!
//! Without a file, a session is a **peer** that listens on an ephemeral
//! loopback port (`tcp/127.0.0.1:0`), connects to the endpoints it is given,
//! and has **multicast scouting off**: nothing it says leaves the machine
//! unless an endpoint says so. Peers learn of each other through the endpoint
//! they connect to (gossip), then talk directly. A file (`--zenoh-config`)
//! replaces these defaults — for a router, say — and so does a secured
//! process's own configuration (`--secure`, [`crate::secure`]: TLS with client
//! certificates and access control); the endpoints given on the command line
//! still override their own.

use anyhow::{Context, Result, anyhow, bail};
use std::path::PathBuf;
use std::time::{SystemTime, UNIX_EPOCH};
use zenoh::Wait;
use zenoh::bytes::ZBytes;

/// How a process joins the team's Zenoh network.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Network {
    /// Endpoints to connect to, such as `tcp/127.0.0.1:7447`.
    pub connect: Vec<String>,
    /// Endpoints to listen on; default `tcp/127.0.0.1:0` (without a file).
    pub listen: Vec<String>,
    /// A Zenoh configuration file (JSON5) that replaces the defaults.
    pub config_file: Option<PathBuf>,
    /// The team's keys: the process's own secured configuration
    /// ([`crate::secure::config`]) replaces the defaults.
    pub secure: Option<Secure>,
}

/// Which secured configuration a process runs with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Secure {
    /// The folder `formation keys` wrote.
    pub dir: PathBuf,
    /// The process: `world`, `launcher` or `robot-<k>`.
    pub process: String,
}

impl Network {
    /// The session configuration.
    pub fn config(&self) -> Result<zenoh::Config> {
        let mut config = match (&self.secure, &self.config_file) {
            (Some(_), Some(path)) => bail!(
                "--zenoh-config {}: a secured process takes its configuration from its keys (--secure)",
                path.display()
            ),
            (Some(s), None) => crate::secure::config(&s.dir, &s.process)?,
            (None, Some(path)) => zenoh::Config::from_file(path)
                .map_err(|e| anyhow!("{e}"))
                .with_context(|| format!("{}: not a usable Zenoh configuration", path.display()))?,
            (None, None) => {
                let mut c = zenoh::Config::default();
                insert(&mut c, "mode", "\"peer\"", "the default configuration")?;
                insert(
                    &mut c,
                    "scouting/multicast/enabled",
                    "false",
                    "the default configuration",
                )?;
                insert(
                    &mut c,
                    "listen/endpoints",
                    "[\"tcp/127.0.0.1:0\"]",
                    "the default configuration",
                )?;
                c
            }
        };
        for (key, flag, endpoints) in [
            ("connect/endpoints", "--connect", &self.connect),
            ("listen/endpoints", "--listen", &self.listen),
        ] {
            if !endpoints.is_empty() {
                let json = serde_json::to_string(endpoints)?;
                insert(&mut config, key, &json, flag)?;
            }
        }
        Ok(config)
    }

    /// Opens a session. With `RUST_LOG` set, Zenoh's own log goes to stderr
    /// (`RUST_LOG=zenoh=warn` shows links refused or closed).
    pub fn open(&self) -> Result<zenoh::Session> {
        zenoh::try_init_log_from_env();
        let config = self.config()?;
        zenoh::open(config)
            .wait()
            .map_err(|e| anyhow!("{e}"))
            .context(
                "cannot open the Zenoh session (is an endpoint already in use, or unreachable?)",
            )
    }
}

fn insert(config: &mut zenoh::Config, key: &str, json: &str, from: &str) -> Result<()> {
    config
        .insert_json5(key, json)
        .map_err(|e| anyhow!("{e}"))
        .with_context(|| format!("{from}: invalid {key} {json}"))
}

/// The 8-byte attachment every formation publication carries: the sender's
/// wall-clock time, ns since the UNIX epoch (little endian), from which a
/// receiver on the same clock measures the message's latency.
pub fn sent_now() -> [u8; 8] {
    unix_ns().to_le_bytes()
}

/// ns since the UNIX epoch.
pub fn unix_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}

/// Publish-to-receipt latency of a sample whose attachment starts with
/// [`sent_now`]'s bytes, s.
pub fn latency(attachment: Option<&ZBytes>) -> Option<f64> {
    let bytes: [u8; 8] = attachment?.to_bytes().get(..8)?.try_into().ok()?;
    let sent = u64::from_le_bytes(bytes);
    Some(unix_ns().saturating_sub(sent) as f64 * 1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_configuration_stays_on_loopback() {
        let c = Network::default().config().unwrap();
        let json = format!("{c}");
        assert!(json.contains("tcp/127.0.0.1:0"), "{json}");
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(v["mode"], "peer");
        assert_eq!(v["scouting"]["multicast"]["enabled"], false);
    }

    #[test]
    fn endpoints_override_and_bad_ones_are_named() {
        let n = Network {
            connect: vec!["tcp/127.0.0.1:7447".into()],
            ..Network::default()
        };
        let v: serde_json::Value =
            serde_json::from_str(&format!("{}", n.config().unwrap())).unwrap();
        assert_eq!(v["connect"]["endpoints"][0], "tcp/127.0.0.1:7447");
        let bad = Network {
            listen: vec!["nonsense".into()],
            ..Network::default()
        };
        let e = format!("{:#}", bad.config().unwrap_err());
        assert!(e.contains("--listen"), "{e}");
        let missing = Network {
            config_file: Some("/nonexistent/zenoh.json5".into()),
            ..Network::default()
        };
        let e = format!("{:#}", missing.config().unwrap_err());
        assert!(e.contains("/nonexistent/zenoh.json5"), "{e}");
    }

    #[test]
    fn latency_reads_the_attachment() {
        let sent = ZBytes::from((unix_ns() - 2_000_000).to_le_bytes().to_vec());
        let l = latency(Some(&sent)).unwrap();
        assert!((0.002..1.0).contains(&l), "{l}");
        assert_eq!(latency(Some(&ZBytes::from(vec![1u8, 2]))), None);
        // A world's attachment: the time, then its id.
        let mut world = (unix_ns() - 3_000_000).to_le_bytes().to_vec();
        world.extend_from_slice(&[7u8; 16]);
        let l = latency(Some(&ZBytes::from(world))).unwrap();
        assert!((0.003..1.0).contains(&l), "{l}");
        assert_eq!(latency(None), None);
    }
}
