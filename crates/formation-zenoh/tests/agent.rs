//! One agent process's loop, in a thread, against a test that plays the world
//! and its neighbours over a real loopback Zenoh session.

use formation::agent::message::{
    CommandMessage, FollowerMessage, Message, PoseMessage, ReferenceMessage, SurroundingsMessage,
};
use formation::estimation::estimator::LeaderEstimate;
use formation::model::unicycle::{Pose, PoseRate, Twist};
use formation::scenario::presets;
use formation_zenoh::agent::{AgentSettings, PoseSource, Ros2Target, run_agent};
use formation_zenoh::deployment::Deployment;
use formation_zenoh::keys::Stage;
use formation_zenoh::ros2;
use formation_zenoh::session::Network;
use formation_zenoh::world_id::WorldId;
use formation_zenoh::zenoh::Wait;
use formation_zenoh::zenoh::sample::SampleKind;
use std::net::{Ipv4Addr, TcpListener};
use std::sync::mpsc;
use std::time::Duration;

fn free_endpoint() -> String {
    let l = TcpListener::bind((Ipv4Addr::LOCALHOST, 0)).unwrap();
    format!("tcp/127.0.0.1:{}", l.local_addr().unwrap().port())
}

fn encode(m: Message) -> Vec<u8> {
    let mut out = Vec::new();
    m.encode(&mut out);
    out
}

/// The test's world session, what it hears of a robot (its `ready` token,
/// its commands), the subscribers to keep while listening, and the world's
/// token.
type Watching = (
    formation_zenoh::zenoh::Session,
    mpsc::Receiver<()>,
    mpsc::Receiver<Vec<u8>>,
    (
        [formation_zenoh::zenoh::pubsub::Subscriber<()>; 2],
        formation_zenoh::zenoh::liveliness::LivelinessToken,
    ),
);

/// Publishes as the world of `session` does: with its id attached.
fn put_as_world(session: &formation_zenoh::zenoh::Session, key: String, bytes: Vec<u8>) {
    session
        .put(key, bytes)
        .attachment(WorldId::of(session).attachment())
        .wait()
        .unwrap();
}

/// The test's world session listening on `endpoint`, watching robot `robot`.
fn world_watching(team: &formation_zenoh::keys::Team, endpoint: &str, robot: usize) -> Watching {
    let world = Network {
        listen: vec![endpoint.to_owned()],
        ..Network::default()
    }
    .open()
    .unwrap();
    let (ready_tx, ready_rx) = mpsc::channel();
    let ready = world
        .liveliness()
        .declare_subscriber(team.token(Stage::Ready, robot))
        .history(true)
        .callback(move |s| {
            if s.kind() == SampleKind::Put {
                let _ = ready_tx.send(());
            }
        })
        .wait()
        .unwrap();
    let (cmd_tx, cmd_rx) = mpsc::channel();
    let commands = world
        .declare_subscriber(team.command(robot))
        .callback(move |s| {
            let _ = cmd_tx.send(s.payload().to_bytes().into_owned());
        })
        .wait()
        .unwrap();
    let token = WorldId::of(&world).declare(&world, team).unwrap();
    (world, ready_rx, cmd_rx, ([ready, commands], token))
}

/// Robot 2's agent loop in a thread, connected to `endpoint`: its report and
/// its log.
fn spawn_agent(
    scenario: formation::scenario::Scenario,
    deployment: Deployment,
    endpoint: String,
    ros2: Option<Ros2Target>,
) -> std::thread::JoinHandle<(anyhow::Result<formation::metrics::AgentReport>, String)> {
    std::thread::spawn(move || {
        let session = Network {
            connect: vec![endpoint],
            ..Network::default()
        }
        .open()
        .unwrap();
        let settings = AgentSettings {
            robot: 2,
            ros2,
            poses: PoseSource::World,
            wait: Duration::from_millis(300),
            quiet_warning: Duration::from_secs(5),
        };
        let mut log = Vec::new();
        let report = run_agent(&scenario, &deployment, &session, &settings, &mut log);
        (report, String::from_utf8(log).unwrap())
    })
}

#[test]
fn an_agent_fed_garbage_survives_counts_it_and_still_commands() {
    let scenario = presets::find("paper-formation")
        .unwrap()
        .scenario()
        .unwrap();
    let endpoint = free_endpoint();
    let deployment = Deployment::of(&scenario, Some("garbage-test"), Some(0.02)).unwrap();
    let team = deployment.team.clone();
    let (world, ready_rx, cmd_rx, _watching) = world_watching(&team, &endpoint, 2);
    // Robot 2 (follower index 1) listens to robots 1 and 3, who never come.
    let (ros_tx, ros_rx) = mpsc::channel();
    let _ros = world
        .declare_subscriber(ros2::cmd_vel_key(5, "/robot2"))
        .callback(move |s| {
            let attachment = s.attachment().map(|a| a.to_bytes().into_owned());
            let _ = ros_tx.send((s.payload().to_bytes().into_owned(), attachment));
        })
        .wait()
        .unwrap();

    let agent = spawn_agent(
        scenario,
        deployment.clone(),
        endpoint,
        Some(Ros2Target {
            domain: 5,
            namespace: "/robot2".into(),
        }),
    );
    ready_rx.recv_timeout(Duration::from_secs(20)).unwrap();

    let put = |key: String, bytes: Vec<u8>| put_as_world(&world, key, bytes);
    let pose = |robot: u16, stamp: f64| {
        encode(Message::Pose(PoseMessage {
            robot,
            seq: 1,
            stamp,
            pose: Pose::new(-3.0, 3.0, 0.5),
        }))
    };
    // Garbage on each of its keys: 6 byte strings that it must drop and count.
    put(team.pose(2), b"not a message".to_vec());
    put(
        team.pose(2),
        encode(Message::Reference(ReferenceMessage {
            seq: 1,
            stamp: 0.0,
            pose: Pose::new(0.0, 0.0, 0.0),
            twist: Twist::default(),
        })),
    );
    put(team.estimate(1), vec![0xFF; 75]);
    put(team.estimate(3), b"FM\x01\x01short".to_vec());
    put(team.end(), b"the end?".to_vec());
    let mut nan = pose(2, 0.0);
    nan[18..26].copy_from_slice(&f64::NAN.to_le_bytes());
    put(team.pose(2), nan);
    // Messages that decode but could not be true, refused and counted by
    // reason: a pose for another robot, one that is not the world's, an end
    // long before the run's, an estimate under another robot's key, one from
    // the future and one older than the staleness timeout.
    put(team.pose(2), pose(5, 0.0));
    world.put(team.pose(2), pose(2, 0.0)).wait().unwrap();
    put(team.end(), encode(Message::End { stamp: 0.06 }));
    let estimate = |id: u16, seq: u32, stamp: f64| {
        encode(Message::Follower(FollowerMessage {
            id,
            seq,
            stamp,
            estimate: LeaderEstimate {
                pose: Pose::new(2.0, 2.5, 0.6),
                speed: 3.0,
            },
            rate: PoseRate::new(2.5, 1.7, 0.1),
            hops: 0,
        }))
    };
    put(team.estimate(1), estimate(3, 1, 0.0));
    put(team.estimate(1), estimate(1, 1000, 50.0));
    put(team.estimate(1), estimate(1, 1, -1.0));
    // A good neighbour message, then three good poses (and one replayed):
    // three ticks.
    put(team.estimate(1), estimate(1, 2, 0.0));
    let mut commands = Vec::new();
    for k in 0..3 {
        if k == 2 {
            put(team.pose(2), pose(2, 0.0));
        }
        put(team.pose(2), pose(2, 0.02 * f64::from(k)));
        let bytes = cmd_rx.recv_timeout(Duration::from_secs(10)).unwrap();
        match Message::decode(&bytes) {
            Ok(Message::Command(c)) => commands.push(c),
            other => panic!("not a command: {other:?}"),
        }
    }
    put(team.end(), encode(Message::End { stamp: 300.0 }));
    let (report, log) = agent.join().unwrap();
    let report = report.unwrap();
    assert_eq!(report.malformed, 6, "{report:?}\n{log}");
    assert_eq!(report.ticks, 3);
    // The good estimate and the stale one reached the agent's tick.
    assert_eq!(report.messages_received, 2, "{report:?}");
    let r = report.refused;
    assert_eq!(
        (
            r.wrong_sender,
            r.not_from_world,
            r.early_end,
            r.future,
            r.stale,
            r.replayed
        ),
        (2, 1, 1, 1, 1, 1),
        "{report:?}"
    );
    assert!(log.contains("cannot reach robots 1, 3"), "{log}");
    assert!(
        log.contains("refused an end stamped 0.060 s (EarlyEnd)"),
        "{log}"
    );
    let stamps: Vec<f64> = commands.iter().map(|c: &CommandMessage| c.stamp).collect();
    assert_eq!(stamps, [0.0, 0.02, 0.04]);
    assert!(
        commands
            .iter()
            .all(|c| c.robot == 2 && c.twist.v.is_finite())
    );
    // Every command also went out as a ROS 2 Twist with an rmw_zenoh attachment.
    for (k, c) in commands.iter().enumerate() {
        let (twist, attachment) = ros_rx.recv_timeout(Duration::from_secs(5)).unwrap();
        assert_eq!(twist, ros2::encode_twist(c.twist).to_vec());
        let attachment = attachment.unwrap();
        assert_eq!(attachment.len(), ros2::ATTACHMENT_LEN);
        assert_eq!(attachment[..8], (k as i64 + 1).to_le_bytes());
    }
}

/// `paper-formation` with a safety filter: speed and turn-rate caps, as the
/// filter needs, and the agents' period.
fn with_safety() -> formation::scenario::Scenario {
    let text = format!(
        "{}\n[robot]\nmodel = \"unicycle\"\nmax_speed = 5.0\nmax_turn_rate = 5.0\n\n\
         [network]\nperiod = 0.02\n\n[safety]\nfilter = \"cbf\"\ndistance = 0.5\n",
        include_str!("../../formation/src/scenario/presets/paper-formation.toml")
    );
    formation::scenario::Scenario::from_toml(&text, "safety.toml", "safety").unwrap()
}

#[test]
fn an_agent_with_a_safety_filter_uses_its_surroundings_and_counts_what_is_wrong() {
    let scenario = with_safety();
    let endpoint = free_endpoint();
    let deployment = Deployment::of(&scenario, Some("surroundings-test"), None).unwrap();
    let team = deployment.team.clone();
    let (world, ready_rx, cmd_rx, _watching) = world_watching(&team, &endpoint, 2);
    let agent = spawn_agent(scenario, deployment.clone(), endpoint, None);
    ready_rx.recv_timeout(Duration::from_secs(20)).unwrap();

    let put = |key: String, bytes: Vec<u8>| put_as_world(&world, key, bytes);
    let pose = |stamp: f64| {
        encode(Message::Pose(PoseMessage {
            robot: 2,
            seq: 1,
            stamp,
            pose: Pose::new(-3.0, 3.0, 0.5),
        }))
    };
    let around = |robot: u16, stamp: f64| {
        encode(Message::Surroundings(SurroundingsMessage {
            robot,
            stamp,
            poses: vec![Pose::new(-2.4, 3.3, 0.0), Pose::new(5.0, 2.0, 0.0)],
        }))
    };
    // Three malformed surroundings and one with an implausible stamp.
    put(team.surroundings(2), b"not a message".to_vec());
    put(team.surroundings(2), around(1, 0.0));
    let mut nan = around(2, 0.0);
    nan[40..48].copy_from_slice(&f64::NAN.to_le_bytes());
    put(team.surroundings(2), nan);
    put(team.surroundings(2), around(2, -1.0));
    // Two ticks with their surroundings, then one without.
    let mut commands = Vec::new();
    for k in 0..3 {
        let t = 0.02 * f64::from(k);
        if k < 2 {
            put(team.surroundings(2), around(2, t));
        }
        put(team.pose(2), pose(t));
        let bytes = cmd_rx.recv_timeout(Duration::from_secs(10)).unwrap();
        assert_eq!(bytes[3], 7, "a safe command");
        match Message::decode(&bytes) {
            Ok(Message::Command(c)) => commands.push(c),
            other => panic!("not a command: {other:?}"),
        }
    }
    put(team.end(), encode(Message::End { stamp: 300.0 }));
    let (report, log) = agent.join().unwrap();
    let report = report.unwrap();
    assert_eq!(report.ticks, 3);
    assert_eq!(report.malformed, 3, "{report:?}\n{log}");
    assert_eq!(report.surroundings_refused, Some(1), "{report:?}");
    assert_eq!(report.surroundings_received, Some(2), "{report:?}");
    assert_eq!(report.stale_surroundings, Some(1), "{report:?}");
    assert_eq!(report.first_stale_surroundings_at, Some(0.04));
    assert!(log.contains("no surroundings of the tick"), "{log}");
    let changed = commands
        .iter()
        .filter(|c| c.safety.is_some_and(|s| s.changed))
        .count();
    assert_eq!(report.safety_changed, Some(changed as u64));
    for c in &commands {
        let s = c.safety.unwrap();
        assert!(s.nominal.v.is_finite() && c.twist.v.is_finite(), "{c:?}");
    }
}
