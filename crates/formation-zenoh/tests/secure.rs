//! Secured mode on loopback: generated certificates let the team talk, the
//! access control keeps a robot to its own keys, and peers without the team's
//! certificate get nothing through. Multicast scouting stays off throughout.

use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use formation_zenoh::keys::{Stage, Team};
use formation_zenoh::report::{self, Filing};
use formation_zenoh::secure;
use formation_zenoh::zenoh::handlers::FifoChannelHandler;
use formation_zenoh::zenoh::pubsub::Subscriber;
use formation_zenoh::zenoh::sample::{Sample, SampleKind};
use formation_zenoh::zenoh::{self, Session, Wait};

/// How long a put that must not arrive is given to arrive anyway.
const NEVER_WINDOW: Duration = Duration::from_millis(1500);
/// How long a put that must arrive may take (sessions connect, declarations
/// propagate).
const DEADLINE: Duration = Duration::from_secs(10);
const FORGED: &[u8] = b"forged";

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("formation-secure-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A loopback UDP port (QUIC's) that was free a moment ago.
fn free_port() -> u16 {
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    socket.local_addr().unwrap().port()
}

fn team() -> Team {
    Team::new("sec").unwrap()
}

fn set(config: &mut zenoh::Config, key: &str, json: &str) {
    config
        .insert_json5(key, json)
        .unwrap_or_else(|e| panic!("{key} = {json}: {e}"));
}

/// `process`'s secured configuration, listening on `port` (the world) or
/// connecting to it (everyone else).
fn secured(dir: &Path, process: &str, port: u16) -> zenoh::Config {
    let mut config = secure::config(dir, process).unwrap();
    let endpoint = format!("[\"quic/127.0.0.1:{port}\"]");
    if process == secure::WORLD {
        set(&mut config, "listen/endpoints", &endpoint);
        set(&mut config, "connect/endpoints", "[]");
    } else {
        set(&mut config, "connect/endpoints", &endpoint);
    }
    config
}

fn open(config: zenoh::Config) -> Session {
    zenoh::open(config).wait().unwrap()
}

type Sub = Subscriber<FifoChannelHandler<Sample>>;

fn subscribe(session: &Session, key: &str) -> Sub {
    session.declare_subscriber(key.to_owned()).wait().unwrap()
}

fn liveliness(session: &Session, key: &str) -> Sub {
    session
        .liveliness()
        .declare_subscriber(key.to_owned())
        .history(true)
        .wait()
        .unwrap()
}

/// Puts `payload` on `key` every 50 ms until `sub` receives a sample on `key`
/// (samples on other keys are dropped), within [`DEADLINE`].
fn put_until_heard(from: &Session, key: &str, payload: &[u8], sub: &Sub) {
    let deadline = Instant::now() + DEADLINE;
    while Instant::now() < deadline {
        from.put(key, payload.to_vec()).wait().unwrap();
        while let Ok(Some(s)) = sub.recv_timeout(Duration::from_millis(50)) {
            if s.key_expr().as_str() == key && s.payload().to_bytes().as_ref() == payload {
                return;
            }
        }
    }
    panic!("{key} never arrived within {DEADLINE:?}");
}

/// Waits for a liveliness token `key` to appear on `sub`, within [`DEADLINE`].
fn token_seen(sub: &Sub, key: &str) -> bool {
    let deadline = Instant::now() + DEADLINE;
    while let Some(left) = deadline.checked_duration_since(Instant::now()) {
        match sub.recv_timeout(left) {
            Ok(Some(s)) if s.key_expr().as_str() == key && s.kind() == SampleKind::Put => {
                return true;
            }
            Ok(Some(_)) => {}
            _ => return false,
        }
    }
    false
}

/// Everything `sub` received within [`NEVER_WINDOW`]: key, payload, kind.
fn received_within_window(subs: &[&Sub]) -> Vec<(String, Vec<u8>, SampleKind)> {
    let deadline = Instant::now() + NEVER_WINDOW;
    let mut got = Vec::new();
    while Instant::now() < deadline {
        for sub in subs {
            while let Ok(Some(s)) = sub.try_recv() {
                got.push((
                    s.key_expr().as_str().to_owned(),
                    s.payload().to_bytes().to_vec(),
                    s.kind(),
                ));
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    got
}

/// Files `payload` on `key` from `from` until a collector's verdict is not
/// [`Filing::Uncollected`] (the world's queryable takes a moment to be known)
/// or [`DEADLINE`] passes.
fn file_until_known(from: &Session, key: &str, payload: &[u8]) -> Filing {
    let deadline = Instant::now() + DEADLINE;
    loop {
        let f = report::file(from, key, payload, Duration::from_secs(1)).unwrap();
        if f != Filing::Uncollected || Instant::now() > deadline {
            return f;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn drain(subs: &[&Sub]) {
    for sub in subs {
        while let Ok(Some(_)) = sub.try_recv() {}
    }
}

#[test]
fn the_team_talks_and_a_robot_is_held_to_its_own_keys() {
    let dir = scratch("team");
    let t = team();
    secure::generate(&t, 3, &dir, 30).unwrap();
    let port = free_port();

    let world = open(secured(&dir, "world", port));
    let world_cmd = subscribe(&world, &t.every_command());
    let (reports_tx, world_reports) = mpsc::channel();
    let _collect = report::collect(&world, &t.every_report(), &reports_tx).unwrap();
    let world_ready = liveliness(&world, &t.every_token(Stage::Ready));
    let world_key = format!("formation/{t}/world/{}", world.zid());
    let _world_token = world.liveliness().declare_token(&world_key).wait().unwrap();

    let robot1 = open(secured(&dir, "robot-1", port));
    let r1_pose = subscribe(&robot1, &t.pose(1));
    let r1_end = subscribe(&robot1, &t.end());
    let r1_est = subscribe(&robot1, &format!("formation/{t}/est/*"));
    let r1_world = liveliness(&robot1, &format!("formation/{t}/world/*"));
    let _r1_ready = robot1
        .liveliness()
        .declare_token(t.token(Stage::Ready, 1))
        .wait()
        .unwrap();

    // The legitimate traffic, both ways, and both kinds of liveliness.
    put_until_heard(&world, &t.pose(1), b"pose", &r1_pose);
    put_until_heard(&robot1, &t.command(1), b"cmd", &world_cmd);
    assert!(token_seen(&world_ready, &t.token(Stage::Ready, 1)));
    assert!(token_seen(&r1_world, &world_key));
    // A report is filed and acknowledged through the access control.
    assert_eq!(
        file_until_known(&robot1, &t.report(1), b"report 1"),
        Filing::Acknowledged(1)
    );
    let filed = world_reports.try_recv().unwrap();
    assert_eq!((filed.robot, filed.bytes), (Some(1), b"report 1".to_vec()));

    // robot-2's certificate, without its own egress policy: a robot that
    // tries everything its certificate lets it connect with.
    let mut rogue = secured(&dir, "robot-2", port);
    set(&mut rogue, "access_control/enabled", "false");
    let rogue = open(rogue);
    let rogue_pose1 = subscribe(&rogue, &t.pose(1));
    let rogue_pose2 = subscribe(&rogue, &t.pose(2));
    // Positive controls: what robot-2 may do does arrive, so the silence
    // below is the access control's, not a missing link.
    put_until_heard(&rogue, &t.estimate(2), b"est", &r1_est);
    put_until_heard(&rogue, &t.command(2), b"cmd", &world_cmd);
    put_until_heard(&world, &t.pose(2), b"pose", &rogue_pose2);
    assert_eq!(
        file_until_known(&rogue, &t.report(2), b"report 2"),
        Filing::Acknowledged(1)
    );
    assert_eq!(world_reports.try_recv().unwrap().robot, Some(2));
    let _ready2 = rogue
        .liveliness()
        .declare_token(t.token(Stage::Ready, 2))
        .wait()
        .unwrap();
    assert!(token_seen(&world_ready, &t.token(Stage::Ready, 2)));

    // What robot-2 may not do.
    drain(&[
        &r1_pose,
        &r1_end,
        &r1_est,
        &world_cmd,
        &world_ready,
        &rogue_pose1,
    ]);
    let _forged_ready = rogue
        .liveliness()
        .declare_token(t.token(Stage::Ready, 0))
        .wait()
        .unwrap();
    let _forged_world = rogue
        .liveliness()
        .declare_token(format!("formation/{t}/world/forged"))
        .wait()
        .unwrap();
    for key in [t.estimate(1), t.pose(1), t.end(), t.command(1)] {
        rogue.put(&key, FORGED.to_vec()).wait().unwrap();
    }
    world
        .put(t.pose(1), b"for robot 1 only".to_vec())
        .wait()
        .unwrap();
    // Robot 1's report, filed by robot-2: never kept, never acknowledged.
    let forged_report = report::file(&rogue, &t.report(1), FORGED, Duration::from_millis(300));
    assert_ne!(forged_report.unwrap(), Filing::Acknowledged(1));
    let got = received_within_window(&[&r1_pose, &r1_end, &r1_est, &world_cmd]);
    assert!(
        world_reports.try_recv().is_err(),
        "a forged report was kept"
    );
    assert!(
        got.iter().all(|(_, payload, _)| payload != FORGED),
        "a forged put arrived: {got:?}"
    );
    assert!(
        got.iter().any(|(key, _, _)| *key == t.pose(1)),
        "robot-1 kept hearing its pose: {got:?}"
    );
    let tokens = received_within_window(&[&world_ready, &r1_world]);
    assert!(tokens.is_empty(), "a forged token arrived: {tokens:?}");
    // (The rogue's own forged pose/1 is delivered to it locally; the world's
    // must not be.)
    let overheard: Vec<Vec<u8>> = std::iter::from_fn(|| rogue_pose1.try_recv().ok().flatten())
        .map(|s| s.payload().to_bytes().to_vec())
        .filter(|p| p != FORGED)
        .collect();
    assert!(
        overheard.is_empty(),
        "robot-2 heard robot-1's pose: {overheard:?}"
    );

    for s in [rogue, robot1, world] {
        s.close().wait().unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Opens `config` in a thread and reports what `zenoh::open` did, or `None`
/// if it had not returned within 10 s.
fn open_with_deadline(config: zenoh::Config) -> Option<Result<Session, String>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(zenoh::open(config).wait().map_err(|e| e.to_string()));
    });
    rx.recv_timeout(Duration::from_secs(10)).ok()
}

#[test]
fn a_peer_without_the_teams_certificate_gets_nothing_through() {
    let dir = scratch("rogue");
    let t = team();
    secure::generate(&t, 2, &dir, 30).unwrap();
    let port = free_port();
    let world = open(secured(&dir, "world", port));
    let world_cmd = subscribe(&world, &t.every_command());
    // Positive control: a robot with its certificate is heard.
    let robot1 = open(secured(&dir, "robot-1", port));
    put_until_heard(&robot1, &t.command(1), b"cmd", &world_cmd);

    let endpoint = format!("[\"quic/127.0.0.1:{port}\"]");
    // 1. A plain peer: no CA, no certificate.
    let mut plain = zenoh::Config::default();
    set(&mut plain, "scouting/multicast/enabled", "false");
    set(&mut plain, "connect/endpoints", &endpoint);
    // 2. A TLS peer that trusts the team's CA but shows no certificate.
    let mut anonymous = zenoh::Config::default();
    set(&mut anonymous, "scouting/multicast/enabled", "false");
    set(&mut anonymous, "connect/endpoints", &endpoint);
    let ca = dir.join(secure::CA_CERTIFICATE);
    set(
        &mut anonymous,
        "transport/link/tls/root_ca_certificate",
        &format!("{:?}", ca.to_str().unwrap()),
    );
    set(
        &mut anonymous,
        "transport/link/tls/verify_name_on_connect",
        "false",
    );
    // 3. The same as a client, which gives up at once if it cannot connect.
    let mut client = anonymous.clone();
    set(&mut client, "mode", "\"client\"");

    let mut peers = Vec::new();
    for (what, config) in [("plain", plain), ("anonymous", anonymous)] {
        match open_with_deadline(config) {
            // A peer's session opens and keeps retrying in the background.
            Some(Ok(session)) => peers.push((what, session)),
            Some(Err(e)) => println!("{what}: zenoh::open failed: {e}"),
            None => println!("{what}: zenoh::open had not returned after 10 s"),
        }
    }
    let client = open_with_deadline(client).expect("a client's open returns");
    assert!(
        client.is_err(),
        "a client without a certificate opened a session"
    );
    println!("client: zenoh::open failed: {}", client.err().unwrap());

    drain(&[&world_cmd]);
    for (what, session) in &peers {
        println!(
            "{what}: zenoh::open returned a session ({} peers connected)",
            session.info().peers_zid().wait().count()
        );
        assert_eq!(session.info().peers_zid().wait().count(), 0, "{what}");
        session.put(t.command(1), FORGED.to_vec()).wait().unwrap();
    }
    let deadline = Instant::now() + NEVER_WINDOW;
    while Instant::now() < deadline {
        for (_, session) in &peers {
            session.put(t.command(1), FORGED.to_vec()).wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let got = received_within_window(&[&world_cmd]);
    assert!(
        got.is_empty(),
        "a peer without a certificate got through: {got:?}"
    );
    // And the world never counted them as peers: only robot-1.
    assert_eq!(
        world.info().peers_zid().wait().collect::<Vec<_>>(),
        vec![robot1.zid()]
    );

    for (_, s) in peers {
        s.close().wait().unwrap();
    }
    robot1.close().wait().unwrap();
    world.close().wait().unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

fn config_error(dir: &Path, process: &str) -> String {
    match secure::config(dir, process) {
        Ok(_) => panic!("{process}: config() accepted it"),
        Err(e) => format!("{e:#}"),
    }
}

#[test]
fn certificates_from_another_ca_expired_or_mismatched_are_refused_by_name() {
    let dir = scratch("bad-certs");
    let other = scratch("other-team");
    let t = team();
    secure::generate(&t, 3, &dir, 30).unwrap();
    secure::generate(&t, 3, &other, 30).unwrap();
    // Control: the generated ones load.
    for p in secure::processes(3) {
        secure::config(&dir, &p).unwrap_or_else(|e| panic!("{p}: {e:#}"));
    }

    // Another CA's robot-1 (same team name, same common name).
    for file in [secure::CERTIFICATE, secure::KEY] {
        std::fs::copy(
            other.join("robot-1").join(file),
            dir.join("robot-1").join(file),
        )
        .unwrap();
    }
    let e = config_error(&dir, "robot-1");
    assert!(e.contains("robot-1/cert.pem"), "{e}");
    assert!(e.contains("ca.pem"), "{e}");
    assert!(e.contains("not signed by the team's CA"), "{e}");

    // An expired certificate, signed by the team's own CA.
    let ca_pem = std::fs::read_to_string(dir.join(secure::CA_CERTIFICATE)).unwrap();
    let ca_key =
        rcgen::KeyPair::from_pem(&std::fs::read_to_string(dir.join(secure::CA_KEY)).unwrap())
            .unwrap();
    let issuer = rcgen::Issuer::from_ca_cert_pem(&ca_pem, &ca_key).unwrap();
    let key = rcgen::KeyPair::generate().unwrap();
    let mut params = rcgen::CertificateParams::new(vec!["robot-2".to_owned()]).unwrap();
    params
        .distinguished_name
        .push(rcgen::DnType::CommonName, "robot-2");
    params.extended_key_usages = vec![
        rcgen::ExtendedKeyUsagePurpose::ServerAuth,
        rcgen::ExtendedKeyUsagePurpose::ClientAuth,
    ];
    params.not_before = rcgen::date_time_ymd(2020, 1, 1);
    params.not_after = rcgen::date_time_ymd(2021, 6, 30);
    let cert = params.signed_by(&key, &issuer).unwrap();
    let r2 = dir.join("robot-2");
    std::fs::write(r2.join(secure::CERTIFICATE), cert.pem()).unwrap();
    std::fs::write(r2.join(secure::KEY), key.serialize_pem()).unwrap();
    let e = config_error(&dir, "robot-2");
    assert!(e.contains("robot-2/cert.pem"), "{e}");
    assert!(e.contains("certificate expired on 2021-06-30"), "{e}");

    // Robot-0's certificate and key in world's folder: the wrong common name.
    for file in [secure::CERTIFICATE, secure::KEY] {
        std::fs::copy(dir.join("robot-0").join(file), dir.join("world").join(file)).unwrap();
    }
    let e = config_error(&dir, "world");
    assert!(e.contains("world/cert.pem"), "{e}");
    assert!(
        e.contains("common name [\"robot-0\"], expected \"world\""),
        "{e}"
    );

    // The launcher's certificate with robot-0's key.
    std::fs::copy(
        dir.join("robot-0").join(secure::KEY),
        dir.join("launcher").join(secure::KEY),
    )
    .unwrap();
    let e = config_error(&dir, "launcher");
    assert!(e.contains("launcher/key.pem"), "{e}");
    assert!(e.contains("not the private key of"), "{e}");

    // No such process, and a name that is not a process.
    let e = config_error(&dir, "robot-7");
    assert!(e.contains("robot-7/zenoh.json5: cannot read"), "{e}");
    let e = config_error(&dir, "../other");
    assert!(
        e.contains("expected `world`, `launcher` or `robot-<number>`"),
        "{e}"
    );

    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&other).unwrap();
}

#[test]
fn generate_writes_the_layout_and_never_overwrites() {
    let dir = scratch("layout");
    let t = team();
    let files = secure::generate(&t, 2, &dir, 1).unwrap();
    let mut expected = vec![dir.join("ca.pem"), dir.join("ca.key")];
    for p in ["world", "launcher", "robot-0", "robot-1"] {
        for f in ["cert.pem", "key.pem", "zenoh.json5"] {
            expected.push(dir.join(p).join(f));
        }
    }
    assert_eq!(files, expected);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        for f in &files {
            let mode = std::fs::metadata(f).unwrap().permissions().mode() & 0o777;
            let secret = f.ends_with("ca.key") || f.ends_with("key.pem");
            assert_eq!(mode == 0o600, secret, "{}: mode {mode:o}", f.display());
        }
    }
    let json5 = std::fs::read_to_string(dir.join("robot-1/zenoh.json5")).unwrap();
    assert!(
        json5.contains("root_ca_certificate: \"../ca.pem\""),
        "{json5}"
    );

    // Again into the same directory: refused, naming it, nothing touched.
    let before = std::fs::read(dir.join("ca.key")).unwrap();
    let e = format!("{:#}", secure::generate(&t, 2, &dir, 1).unwrap_err());
    assert!(e.contains(&dir.display().to_string()), "{e}");
    assert!(e.contains("refusing to overwrite"), "{e}");
    assert_eq!(std::fs::read(dir.join("ca.key")).unwrap(), before);

    // A directory with anything in it is refused too; an empty one is fine.
    let stray = scratch("stray");
    std::fs::create_dir_all(&stray).unwrap();
    std::fs::write(stray.join("notes.txt"), "x").unwrap();
    let e = format!("{:#}", secure::generate(&t, 2, &stray, 1).unwrap_err());
    assert!(e.contains(&stray.display().to_string()), "{e}");
    std::fs::remove_file(stray.join("notes.txt")).unwrap();
    secure::generate(&t, 1, &stray, 1).unwrap();
    assert!(secure::generate(&t, 0, &scratch("none"), 1).is_err());

    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&stray).unwrap();
}
