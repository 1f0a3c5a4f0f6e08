//! Secured mode: a team whose processes authenticate each other with
//! certificates (mutual TLS, inside QUIC) and may only say and hear what their role allows
//! (Zenoh's access control).
//!
//! Without it, anyone who reaches a team's endpoints can publish a pose to a
//! robot or a command to the world. Secured mode closes that:
//!
//! - **Who**: every process — `world`, `launcher`, `robot-0` … `robot-<n>` —
//!   holds a key and a certificate signed by the team's own certificate
//!   authority, whose common name is the process's name. A peer that cannot
//!   show such a certificate gets no Zenoh session with the team at all: the TLS
//!   handshake fails (mutual TLS, and only `quic` links are allowed: Zenoh's
//!   TLS-over-TCP link, in 1.10.2, closes under concurrent reads and writes;
//!   docs/deployment.md, "Security").
//! - **What**: each process's Zenoh configuration carries an access-control
//!   policy, default deny, keyed on the remote certificate's common name. What a
//!   process accepts from a remote (ingress) is what that remote's role
//!   publishes, declares and subscribes to; what it sends (egress) is only its
//!   own role's. So `robot-2`, even with a valid certificate, cannot publish
//!   `pose/1`, `est/1`, `cmd/1` or `end`, nor subscribe to another robot's pose.
//!
//! | process | puts | liveliness tokens | subscribes to | liveliness subscriptions | queries | answers |
//! |---|---|---|---|---|---|---|
//! | `world` | `pose/*`, `surroundings/*`, `reference`, `end` | `world/*` | `cmd/*` | `ready/*` | – | `report/*` |
//! | `robot-0` | `leader`, `cmd/0` | `alive/0`, `ready/0` | `pose/0`, `surroundings/0`, `end`, `reference` | `alive/*`, `world/*` | `report/0` | – |
//! | `robot-k` | `est/k`, `cmd/k` | `alive/k`, `ready/k` | `pose/k`, `surroundings/k`, `end`, `leader`, `est/*` | `alive/*`, `world/*` | `report/k` | – |
//! | `launcher` | – | – | `reference` | `alive/*`, `ready/*`, `world/*` | – | – |
//!
//! ("Answers" is a queryable and its replies: an agent files its report as a
//! query, [`crate::report`].)
//!
//! (All keys under `formation/<team>/`, see [`crate::keys`].) Estimates are not
//! secret, so a follower may hear every `est/*`, not only its neighbours'.
//!
//! [`generate`] writes a team's directory once:
//!
//! ```text
//! <dir>/ca.pem            the team's CA certificate (public)
//! <dir>/ca.key            the CA's private key (0600): it signs new certificates; keep it offline
//! <dir>/<process>/cert.pem   the process's certificate, CN = <process>
//! <dir>/<process>/key.pem    its private key (0600)
//! <dir>/<process>/zenoh.json5  its Zenoh configuration, commented
//! ```
//!
//! and [`config`] loads one process's configuration for a session, after
//! checking its certificates ([`check_certificate`]) so that an expired
//! certificate or one from another team is named before Zenoh sees it.
//!
//! Out of scope here: the ROS 2 `cmd_vel` output of an agent (outside the
//! team's keys, so denied by the default-deny egress), revocation (re-generate
//! the team instead), and hardware-protected keys.

use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, anyhow, bail, ensure};
use rcgen::{
    BasicConstraints, CertificateParams, DistinguishedName, DnType, ExtendedKeyUsagePurpose, IsCa,
    Issuer, KeyPair, KeyUsagePurpose, PublicKeyData,
};
use rustls_pki_types::pem::PemObject;
use rustls_pki_types::{CertificateDer, UnixTime};
use x509_parser::certificate::X509Certificate;
use x509_parser::time::ASN1Time;

use crate::keys::{Stage, Team};

/// The team's CA certificate, at the top of a team directory.
pub const CA_CERTIFICATE: &str = "ca.pem";
/// The team CA's private key, at the top of a team directory (mode 0600).
pub const CA_KEY: &str = "ca.key";
/// A process's certificate, in its folder.
pub const CERTIFICATE: &str = "cert.pem";
/// A process's private key, in its folder (mode 0600).
pub const KEY: &str = "key.pem";
/// A process's Zenoh configuration, in its folder.
pub const CONFIG_FILE: &str = "zenoh.json5";
/// The world's process name (and certificate common name).
pub const WORLD: &str = "world";
/// The launcher's process name (and certificate common name).
pub const LAUNCHER: &str = "launcher";
/// The world's default listening endpoint, which the others connect to.
pub const WORLD_ENDPOINT: &str = "quic/127.0.0.1:7447";

/// How far back a new certificate's validity starts, for clocks that differ a
/// little between machines.
const CLOCK_SKEW: Duration = Duration::from_secs(5 * 60);

/// Robot `robot`'s process name (and certificate common name): `robot-<robot>`.
pub fn robot_process(robot: usize) -> String {
    format!("robot-{robot}")
}

/// Every process of a team of `robots` robots (the leader included): `world`,
/// `launcher`, `robot-0` … `robot-<robots-1>`.
pub fn processes(robots: usize) -> Vec<String> {
    let mut all = vec![WORLD.to_owned(), LAUNCHER.to_owned()];
    all.extend((0..robots).map(robot_process));
    all
}

/// A process of a team, parsed from its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Process {
    World,
    Launcher,
    Robot(usize),
}

impl Process {
    /// The process named `name`, or an error: the name becomes a folder, so
    /// nothing but the names [`processes`] lists is accepted.
    fn parse(name: &str) -> Result<Self> {
        match name {
            WORLD => Ok(Self::World),
            LAUNCHER => Ok(Self::Launcher),
            _ => name
                .strip_prefix("robot-")
                .filter(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
                .filter(|n| n.len() == 1 || !n.starts_with('0'))
                .and_then(|n| n.parse().ok())
                .map(Self::Robot)
                .ok_or_else(|| {
                    anyhow!("process {name:?}: expected `world`, `launcher` or `robot-<number>`")
                }),
        }
    }
}

/// What one process says and hears: the keys of its puts, of its liveliness
/// tokens, of its subscriptions, of its liveliness subscriptions, and of the
/// queries it sends and answers (an agent files its report as a query that the
/// world answers, [`crate::report`]).
struct Role {
    puts: Vec<String>,
    tokens: Vec<String>,
    reads: Vec<String>,
    liveliness_reads: Vec<String>,
    queries: Vec<String>,
    answers: Vec<String>,
}

fn role(team: &Team, process: Process) -> Role {
    let every = |chunk: &str| format!("formation/{team}/{chunk}/*");
    match process {
        Process::World => Role {
            puts: vec![
                every("pose"),
                every("surroundings"),
                team.reference(),
                team.end(),
            ],
            tokens: vec![every("world")],
            reads: vec![team.every_command()],
            liveliness_reads: vec![team.every_token(Stage::Ready)],
            queries: vec![],
            answers: vec![team.every_report()],
        },
        Process::Launcher => Role {
            puts: vec![],
            tokens: vec![],
            reads: vec![team.reference()],
            liveliness_reads: vec![
                team.every_token(Stage::Alive),
                team.every_token(Stage::Ready),
                every("world"),
            ],
            queries: vec![],
            answers: vec![],
        },
        Process::Robot(k) => {
            let own = if k == 0 {
                team.leader()
            } else {
                team.estimate(k)
            };
            let mut reads = vec![team.pose(k), team.surroundings(k), team.end()];
            if k == 0 {
                reads.push(team.reference());
            } else {
                reads.extend([team.leader(), every("est")]);
            }
            Role {
                puts: vec![own, team.command(k)],
                tokens: vec![team.token(Stage::Alive, k), team.token(Stage::Ready, k)],
                reads,
                liveliness_reads: vec![team.every_token(Stage::Alive), every("world")],
                queries: vec![team.report(k)],
                answers: vec![],
            }
        }
    }
}

/// Writes a new team directory `out` for `team` with `robots` robots (robot
/// numbers `0..robots`, the leader included), certificates valid for
/// `valid_days` days from now, and returns the files written.
///
/// `out` must not exist or be empty: a team's certificates are never
/// overwritten (the processes already deployed would stop trusting the new
/// ones). Keys are written with mode 0600; `ca.key` is only needed to sign new
/// certificates and should be kept offline.
pub fn generate(team: &Team, robots: usize, out: &Path, valid_days: u32) -> Result<Vec<PathBuf>> {
    ensure!(
        robots >= 1,
        "a team has at least one robot (the leader), not {robots}"
    );
    ensure!(
        valid_days >= 1,
        "certificates must be valid for at least a day"
    );
    refuse_to_overwrite(out)?;
    fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;

    let now = ASN1Time::now().to_datetime();
    let not_before = now - CLOCK_SKEW;
    let not_after = now + Duration::from_secs(u64::from(valid_days) * 24 * 3600);
    let mut written = Vec::new();

    let ca_key = KeyPair::generate().context("cannot generate the CA's key")?;
    let mut ca_params = CertificateParams::default();
    ca_params.distinguished_name = name(&format!("formation {team} CA"), team);
    ca_params.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    ca_params.key_usages = vec![
        KeyUsagePurpose::KeyCertSign,
        KeyUsagePurpose::CrlSign,
        KeyUsagePurpose::DigitalSignature,
    ];
    ca_params.not_before = not_before;
    ca_params.not_after = not_after;
    let ca = ca_params
        .self_signed(&ca_key)
        .context("cannot sign the CA's certificate")?;
    written.push(write(&out.join(CA_CERTIFICATE), &ca.pem(), false)?);
    written.push(write(&out.join(CA_KEY), &ca_key.serialize_pem(), true)?);
    let issuer = Issuer::new(ca_params, &ca_key);

    for process in processes(robots) {
        let folder = out.join(&process);
        fs::create_dir(&folder).with_context(|| format!("{}: cannot create", folder.display()))?;
        let key =
            KeyPair::generate().with_context(|| format!("cannot generate {process}'s key"))?;
        let mut params = CertificateParams::new(vec![process.clone()])
            .with_context(|| format!("{process}: not a certificate name"))?;
        params.distinguished_name = name(&process, team);
        params.is_ca = IsCa::ExplicitNoCa;
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        // Peers are both: each listens (server) and connects (client).
        params.extended_key_usages = vec![
            ExtendedKeyUsagePurpose::ServerAuth,
            ExtendedKeyUsagePurpose::ClientAuth,
        ];
        params.use_authority_key_identifier_extension = true;
        params.not_before = not_before;
        params.not_after = not_after;
        let cert = params
            .signed_by(&key, &issuer)
            .with_context(|| format!("cannot sign {process}'s certificate"))?;
        written.push(write(&folder.join(CERTIFICATE), &cert.pem(), false)?);
        written.push(write(&folder.join(KEY), &key.serialize_pem(), true)?);
        let json5 = zenoh_json5(team, robots, Process::parse(&process)?);
        written.push(write(&folder.join(CONFIG_FILE), &json5, false)?);
    }
    Ok(written)
}

/// A distinguished name: common name `common_name`, organization the team.
fn name(common_name: &str, team: &Team) -> DistinguishedName {
    let mut name = DistinguishedName::new();
    name.push(DnType::CommonName, common_name);
    name.push(DnType::OrganizationName, format!("formation {team}"));
    name
}

fn refuse_to_overwrite(out: &Path) -> Result<()> {
    if !out.exists() {
        return Ok(());
    }
    ensure!(
        out.is_dir(),
        "{}: exists and is not a directory; refusing to overwrite it",
        out.display()
    );
    let mut entries =
        fs::read_dir(out).with_context(|| format!("{}: cannot read", out.display()))?;
    ensure!(
        entries.next().is_none(),
        "{}: already exists and is not empty; refusing to overwrite a team's certificates \
         (choose a new directory, or delete this one to start the team over)",
        out.display()
    );
    Ok(())
}

/// Writes a new file (never replacing one), mode 0600 if `secret`.
fn write(path: &Path, contents: &str, secret: bool) -> Result<PathBuf> {
    let mut options = fs::OpenOptions::new();
    options.write(true).create_new(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.mode(if secret { 0o600 } else { 0o644 });
    }
    #[cfg(not(unix))]
    let _ = secret;
    let mut file = options
        .open(path)
        .with_context(|| format!("{}: cannot create", path.display()))?;
    file.write_all(contents.as_bytes())
        .with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(path.to_owned())
}

/// A JSON string literal (also valid JSON5).
fn quote(s: &str) -> String {
    serde_json::Value::from(s).to_string()
}

fn list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| quote(s)).collect();
    format!("[{}]", quoted.join(", "))
}

/// The access-control rules of one role: one rule per kind of message it has
/// keys for, named `<prefix>-<kind>`. Returns the rules' ids.
fn rules(out: &mut String, prefix: &str, flow: &str, role: &Role) -> Vec<String> {
    let kinds: [(&str, &str, &[String]); 7] = [
        ("put", "put", &role.puts),
        ("token", "liveliness_token", &role.tokens),
        ("sub", "declare_subscriber", &role.reads),
        (
            "liveliness-sub",
            "declare_liveliness_subscriber",
            &role.liveliness_reads,
        ),
        ("query", "query", &role.queries),
        ("queryable", "declare_queryable", &role.answers),
        ("reply", "reply", &role.answers),
    ];
    let mut ids = Vec::new();
    for (suffix, message, keys) in kinds {
        if keys.is_empty() {
            continue;
        }
        let id = format!("{prefix}-{suffix}");
        let _ = writeln!(
            out,
            "      {{ id: {}, flows: [{}], permission: \"allow\", messages: [{}],\n        key_exprs: {} }},",
            quote(&id),
            quote(flow),
            quote(message),
            list(keys),
        );
        ids.push(id);
    }
    ids
}

/// The commented Zenoh configuration of `process` in a team of `robots`.
fn zenoh_json5(team: &Team, robots: usize, process: Process) -> String {
    let all = processes(robots);
    let me = match process {
        Process::World => WORLD.to_owned(),
        Process::Launcher => LAUNCHER.to_owned(),
        Process::Robot(k) => robot_process(k),
    };
    let (listen, connect) = match process {
        Process::World => (WORLD_ENDPOINT, vec![]),
        _ => ("quic/127.0.0.1:0", vec![WORLD_ENDPOINT.to_owned()]),
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// Zenoh configuration of `{me}` in team `{team}`'s secured mode, written by\n\
         // `formation_zenoh::secure::generate`. Load it with `secure::config`, which checks\n\
         // the certificates first and makes the file names below absolute.\n\
         //\n\
         // Identity: a process is who its certificate says — signed by this team's CA\n\
         // (../ca.pem), with the process's name as common name. The access control\n\
         // below grants rights to those common names."
    );
    s.push_str("{\n  mode: \"peer\",\n");
    let _ = writeln!(
        s,
        "  // Defaults for loopback; the command line's endpoints override them.\n  \
         listen: {{ endpoints: [{}] }},\n  connect: {{ endpoints: {} }},",
        quote(listen),
        list(&connect)
    );
    s.push_str(
        "  scouting: {\n    \
         // No multicast: peers learn of each other through the endpoint they connect to\n    \
         // (gossip), and never announce the team on the local network.\n    \
         multicast: { enabled: false },\n  },\n",
    );
    s.push_str(
        "  transport: {\n    link: {\n      \
         // QUIC only (TLS 1.3 inside): a tcp endpoint is refused rather than silently unauthenticated.\n      \
         protocols: [\"quic\"],\n      \
         // QUIC takes its certificates from the `tls` section.\n      \
         tls: {\n        \
         // Relative to this file's folder (secure::config makes them absolute).\n        \
         root_ca_certificate: \"../ca.pem\",\n        \
         listen_private_key: \"key.pem\",\n        \
         listen_certificate: \"cert.pem\",\n        \
         // Mutual TLS: whoever connects must show a certificate signed by the team's CA.\n        \
         enable_mtls: true,\n        \
         connect_private_key: \"key.pem\",\n        \
         connect_certificate: \"cert.pem\",\n        \
         // Identity is the CA plus the certificate's common name (checked by the access\n        \
         // control below), not the host name: endpoints are loopback or LAN addresses\n        \
         // that no certificate names.\n        \
         verify_name_on_connect: false,\n        \
         // A link whose remote certificate expires is closed, not kept.\n        \
         close_link_on_expiration: true,\n      \
         },\n    },\n  },\n",
    );
    s.push_str(
        "  // Access control: nothing is allowed unless a policy below says so. Subjects are the\n  \
         // remote's certificate common name. Ingress is what this process accepts from a\n  \
         // remote: each subject may publish, declare liveliness tokens, subscribe, query and\n  \
         // answer only on its role's keys. Egress is what this process sends: only its own role's.\n  \
         access_control: {\n    enabled: true,\n    default_permission: \"deny\",\n    rules: [\n",
    );
    let mut policies = Vec::new();
    for name in &all {
        let p = Process::parse(name).expect("processes() lists valid names");
        let _ = writeln!(s, "      // What this process accepts from `{name}`.");
        let ids = rules(&mut s, &format!("from-{name}"), "ingress", &role(team, p));
        policies.push((format!("from-{name}"), ids, vec![name.clone()]));
    }
    let _ = writeln!(
        s,
        "      // What this process (`{me}`) may send to any member of the team."
    );
    let ids = rules(&mut s, "to-team", "egress", &role(team, process));
    policies.push(("to-team".to_owned(), ids, all.clone()));
    s.push_str("    ],\n    subjects: [\n");
    for name in &all {
        let _ = writeln!(
            s,
            "      {{ id: {}, cert_common_names: [{}] }},",
            quote(name),
            quote(name)
        );
    }
    s.push_str("    ],\n    policies: [\n");
    for (id, rules, subjects) in policies {
        if rules.is_empty() {
            let _ = writeln!(s, "      // `{}`: nothing to allow.", &id);
            continue;
        }
        let _ = writeln!(
            s,
            "      {{ id: {}, rules: {}, subjects: {} }},",
            quote(&id),
            list(&rules),
            list(&subjects)
        );
    }
    s.push_str("    ],\n  },\n}\n");
    s
}

/// The TLS keys that name files, which [`config`] makes absolute.
const TLS_FILE_KEYS: [&str; 5] = [
    "root_ca_certificate",
    "listen_private_key",
    "listen_certificate",
    "connect_private_key",
    "connect_certificate",
];

/// Loads `dir/<process>/zenoh.json5` (written by [`generate`]), checks the
/// certificates it names ([`check_certificate`]), and returns it with its TLS
/// file names made absolute, ready for `zenoh::open` (after any endpoint
/// overrides).
///
/// Errors name the file and the reason: an unreadable or invalid
/// configuration, an expired certificate, one signed by another CA, one whose
/// common name is not `process`, or a key that does not match it.
pub fn config(dir: &Path, process: &str) -> Result<zenoh::Config> {
    Process::parse(process)?;
    let folder = dir.join(process);
    let file = folder.join(CONFIG_FILE);
    let text =
        fs::read_to_string(&file).with_context(|| format!("{}: cannot read", file.display()))?;
    let mut config = zenoh::Config::from_json5(&text)
        .map_err(|e| anyhow!("{}: not a Zenoh configuration: {e}", file.display()))?;

    let mut paths = Vec::new();
    for key in TLS_FILE_KEYS {
        let full = format!("transport/link/tls/{key}");
        let json = config
            .get_json(&full)
            .map_err(|e| anyhow!("{}: {full}: {e}", file.display()))?;
        let value: Option<String> = serde_json::from_str(&json)
            .with_context(|| format!("{}: {full}: not a file name", file.display()))?;
        let value = value.ok_or_else(|| {
            anyhow!(
                "{}: {full} is not set (secured mode needs it)",
                file.display()
            )
        })?;
        let path = folder.join(value);
        let path = std::path::absolute(&path)
            .with_context(|| format!("{}: {full}: {}", file.display(), path.display()))?;
        paths.push(path);
    }
    let [ca, listen_key, listen_cert, connect_key, connect_cert] =
        <[PathBuf; 5]>::try_from(paths).expect("five keys");
    ensure!(
        listen_cert == connect_cert && listen_key == connect_key,
        "{}: the listen and connect certificate and key differ; a process has one identity",
        file.display()
    );
    check_certificate(&ca, &listen_cert, &listen_key, process)?;
    for (key, path) in
        TLS_FILE_KEYS
            .iter()
            .zip([&ca, &listen_key, &listen_cert, &connect_key, &connect_cert])
    {
        let full = format!("transport/link/tls/{key}");
        let json = quote(path.to_str().ok_or_else(|| {
            anyhow!(
                "{}: {full}: {} is not UTF-8",
                file.display(),
                path.display()
            )
        })?);
        config
            .insert_json5(&full, &json)
            .map_err(|e| anyhow!("{}: cannot set {full}: {e}", file.display()))?;
    }
    Ok(config)
}

/// Checks, before Zenoh sees them, that `ca` is a CA certificate, that `cert`
/// is currently valid, signed by `ca`, for TLS server and client use, with
/// common name `common_name`, and that `key` is its private key.
///
/// Zenoh's own failures for these cases are a handshake that fails on the
/// *remote* side, or nothing at all; this names the file and the reason.
pub fn check_certificate(ca: &Path, cert: &Path, key: &Path, common_name: &str) -> Result<()> {
    let now = ASN1Time::now();
    let ca_der = read_certificate(ca)?;
    let ca_x509 = parse_x509(ca, &ca_der)?;
    ensure!(
        ca_x509.is_ca(),
        "{}: not a CA certificate (no basic constraint CA:true)",
        ca.display()
    );
    check_validity(ca, &ca_x509, now)?;

    let der = read_certificate(cert)?;
    let x509 = parse_x509(cert, &der)?;
    check_validity(cert, &x509, now)?;
    let names: Vec<&str> = x509
        .subject()
        .iter_common_name()
        .filter_map(|n| n.as_str().ok())
        .collect();
    ensure!(
        names == [common_name],
        "{}: common name {names:?}, expected {common_name:?} (is it another process's certificate?)",
        cert.display()
    );

    let anchor = webpki::anchor_from_trusted_cert(&ca_der)
        .map_err(|e| anyhow!("{}: not usable as a trust anchor: {e}", ca.display()))?;
    let end_entity = webpki::EndEntityCert::try_from(&der)
        .map_err(|e| anyhow!("{}: not usable as a TLS certificate: {e}", cert.display()))?;
    for (usage, what) in [
        (webpki::KeyUsage::server_auth(), "listening (server)"),
        (webpki::KeyUsage::client_auth(), "connecting (client)"),
    ] {
        end_entity
            .verify_for_usage(
                webpki::ALL_VERIFICATION_ALGS,
                std::slice::from_ref(&anchor),
                &[],
                UnixTime::now(),
                usage,
                None,
                None,
            )
            .map_err(|e| match e {
                webpki::Error::UnknownIssuer | webpki::Error::InvalidSignatureForPublicKey => {
                    anyhow!(
                        "{}: not signed by the team's CA {} (is it from another team's directory?)",
                        cert.display(),
                        ca.display()
                    )
                }
                e => anyhow!(
                    "{}: not valid for {what} TLS under the CA {}: {e}",
                    cert.display(),
                    ca.display()
                ),
            })?;
    }

    let pem = fs::read_to_string(key).with_context(|| format!("{}: cannot read", key.display()))?;
    let pair = KeyPair::from_pem(&pem)
        .map_err(|e| anyhow!("{}: not a private key: {e}", key.display()))?;
    ensure!(
        pair.subject_public_key_info() == x509.public_key().raw,
        "{}: not the private key of {} (their public keys differ)",
        key.display(),
        cert.display()
    );
    Ok(())
}

fn read_certificate(path: &Path) -> Result<CertificateDer<'static>> {
    let bytes = fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    CertificateDer::from_pem_slice(&bytes)
        .map_err(|e| anyhow!("{}: not a PEM certificate: {e}", path.display()))
}

fn parse_x509<'a>(path: &Path, der: &'a CertificateDer<'_>) -> Result<X509Certificate<'a>> {
    let (_, x509) = x509_parser::parse_x509_certificate(der.as_ref())
        .map_err(|e| anyhow!("{}: not an X.509 certificate: {e}", path.display()))?;
    Ok(x509)
}

fn check_validity(path: &Path, x509: &X509Certificate<'_>, now: ASN1Time) -> Result<()> {
    let validity = x509.validity();
    let day = |t: ASN1Time| t.to_datetime().date();
    if now < validity.not_before {
        bail!(
            "{}: certificate not valid before {} (today is {}; is the clock right?)",
            path.display(),
            day(validity.not_before),
            day(now)
        );
    }
    if now > validity.not_after {
        bail!(
            "{}: certificate expired on {} (today is {}); generate the team's certificates again",
            path.display(),
            day(validity.not_after),
            day(now)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn process_names_are_the_listed_ones_only() {
        assert_eq!(Process::parse("world").unwrap(), Process::World);
        assert_eq!(Process::parse("launcher").unwrap(), Process::Launcher);
        assert_eq!(Process::parse("robot-0").unwrap(), Process::Robot(0));
        assert_eq!(Process::parse("robot-12").unwrap(), Process::Robot(12));
        for bad in [
            "", "robot-", "robot-01", "robot--1", "robot-x", "../ca", "World",
        ] {
            assert!(Process::parse(bad).is_err(), "{bad:?}");
        }
        assert_eq!(
            processes(2),
            ["world", "launcher", "robot-0", "robot-1"].map(String::from)
        );
    }

    #[test]
    fn every_generated_configuration_is_valid_zenoh_json5() {
        let team = Team::new("t").unwrap();
        for p in [
            Process::World,
            Process::Launcher,
            Process::Robot(0),
            Process::Robot(2),
        ] {
            let text = zenoh_json5(&team, 3, p);
            let config = zenoh::Config::from_json5(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
            let acl: serde_json::Value =
                serde_json::from_str(&config.get_json("access_control").unwrap()).unwrap();
            assert_eq!(acl["enabled"], true);
            assert_eq!(acl["default_permission"], "deny");
            let tls: serde_json::Value =
                serde_json::from_str(&config.get_json("transport/link/tls").unwrap()).unwrap();
            assert_eq!(tls["root_ca_certificate"], "../ca.pem");
            assert_eq!(tls["enable_mtls"], true);
            assert_eq!(tls["verify_name_on_connect"], false);
        }
    }

    #[test]
    fn a_robot_may_only_put_its_own_keys() {
        let team = Team::new("t").unwrap();
        let text = zenoh_json5(&team, 3, Process::World);
        let config = zenoh::Config::from_json5(&text).unwrap();
        let acl: serde_json::Value =
            serde_json::from_str(&config.get_json("access_control").unwrap()).unwrap();
        let rule = |id: &str| {
            acl["rules"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["id"] == id)
                .unwrap_or_else(|| panic!("no rule {id}"))
                .clone()
        };
        // Whether none of the rules is one of `ids`.
        let none = |ids: &[&str]| {
            acl["rules"]
                .as_array()
                .unwrap()
                .iter()
                .all(|r| ids.iter().all(|id| r["id"] != *id))
        };
        let puts = rule("from-robot-2-put");
        assert_eq!(puts["flows"], serde_json::json!(["ingress"]));
        assert_eq!(
            puts["key_exprs"],
            serde_json::json!(["formation/t/est/2", "formation/t/cmd/2"])
        );
        // Its report is a query on its own key, which only the world answers.
        let query = rule("from-robot-2-query");
        assert_eq!(query["messages"], serde_json::json!(["query"]));
        assert_eq!(
            query["key_exprs"],
            serde_json::json!(["formation/t/report/2"])
        );
        assert!(none(&["from-robot-2-queryable", "from-robot-2-reply"]));
        let reads = rule("from-robot-2-sub");
        assert!(!reads["key_exprs"].to_string().contains("pose/1"));
        assert!(!reads["key_exprs"].to_string().contains("cmd"));
        assert_eq!(
            rule("from-robot-0-put")["key_exprs"][0],
            "formation/t/leader"
        );
        // The launcher says nothing, so nothing is allowed from it but reads.
        assert!(none(&["from-launcher-put", "from-launcher-token"]));
        assert_eq!(rule("to-team-put")["flows"], serde_json::json!(["egress"]));
    }
}
