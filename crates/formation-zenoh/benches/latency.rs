//! Loopback message latency, publish to receipt, between two Zenoh sessions
//! configured as a deployment's processes are (`session::Network` defaults,
//! `transport::publisher`): 2000 follower-sized messages, one every
//! millisecond. Prints the median, the 99th percentile and the maximum.
//!
//! `cargo bench -p formation-zenoh --bench latency`. In a deployed run the
//! world measures the same for every command (`summary.json`,
//! `deployment.command_latency`), under the load of the whole team.

use formation::agent::message::FOLLOWER_LEN;
use formation::metrics::LatencySummary;
use formation_zenoh::session::{Network, latency};
use formation_zenoh::transport::{publisher, put};
use formation_zenoh::zenoh::Wait;
use std::net::{Ipv4Addr, TcpListener};
use std::sync::mpsc;
use std::time::Duration;

const MESSAGES: usize = 2000;

fn main() {
    let port = TcpListener::bind((Ipv4Addr::LOCALHOST, 0))
        .and_then(|l| l.local_addr())
        .expect("a free loopback port")
        .port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let sender = Network {
        listen: vec![endpoint.clone()],
        ..Network::default()
    }
    .open()
    .expect("the sender's session");
    let receiver = Network {
        connect: vec![endpoint],
        ..Network::default()
    }
    .open()
    .expect("the receiver's session");
    let (tx, rx) = mpsc::channel();
    let _subscriber = receiver
        .declare_subscriber("formation/bench/est/1")
        .callback(move |sample| {
            let _ = tx.send(latency(sample.attachment()));
        })
        .wait()
        .expect("a subscriber");
    let publisher = publisher(&sender, "formation/bench/est/1").expect("a publisher");
    // Let the subscription reach the sender.
    std::thread::sleep(Duration::from_millis(500));
    let mut latencies = Vec::with_capacity(MESSAGES);
    for _ in 0..MESSAGES {
        put(&publisher, vec![0u8; FOLLOWER_LEN]).expect("a publication");
        if let Ok(Some(l)) = rx.recv_timeout(Duration::from_secs(1)) {
            latencies.push(l);
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let s = LatencySummary::of(&mut latencies).expect("messages arrived");
    println!(
        "loopback latency, {} of {MESSAGES} messages of {FOLLOWER_LEN} bytes: median {:.3} ms, p99 {:.3} ms, max {:.3} ms",
        s.samples, s.median_ms, s.p99_ms, s.max_ms
    );
}
