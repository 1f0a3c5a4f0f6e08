//! A simulated network for sampled-data agents: per-message latency, jitter and
//! loss, robots that fail, temporary outages and partitions
//! ([`faults`](super::faults)), and noisy pose sensing, all from one seed.
//!
//! Robots are addressed by their number ([`crate::model::robot::Robot::number`]):
//! `0` (the leader) and `1…n` (the followers). A message
//! published by a robot is copied to each robot of its audience; each copy is lost
//! with its link's probability or arrives `latency + U(0, jitter)` later. Every
//! random number comes from ChaCha8 generators seeded with
//! [`NetworkSpec::seed`], so that the same spec and the same sequence of calls
//! give the same deliveries, losses and noise, bit for bit.
//!
//! **Random draws.** Two independent ChaCha8 streams of the same seed (stream 0
//! for messages, stream 1 for sensing), so that the messages' fate does not
//! depend on the sensing noise nor on how often poses are sensed:
//!
//! - [`SimNetwork::send`] by a robot that has not failed draws, for each receiver
//!   in audience order, first the loss number `u₁ ∈ [0, 1)` (lost if
//!   `u₁ < loss`), then the jitter number `u₂ ∈ [0, 1)` (delay
//!   `latency + u₂·jitter`). Both are drawn for every receiver, whether the copy
//!   is lost or not, whether `jitter` is zero or not, whether the receiver has
//!   failed or not, and whether a fault cuts the link or not. A failed sender
//!   draws nothing. A copy is lost if a fault cuts its link when it is sent or
//!   when it is due.
//! - [`SimNetwork::sense`] draws standard normal numbers for `x`, then `y` (only
//!   if the position noise is positive), then the heading (only if the heading
//!   noise is positive). A zero noise draws nothing, so the sensing stream of a
//!   spec with zero position noise differs from that of a positive one; the
//!   message stream is unaffected either way.

use crate::model::unicycle::Pose;
use crate::transport::Transport;
use crate::transport::faults::Faults;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// How long a robot whose agent is silent keeps its last command before it is
/// held at zero speed, when `network.silence` is not given, s.
pub const DEFAULT_SILENCE: f64 = 1.0;

/// How messages travel on one directed link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkSpec {
    /// Fixed delay of every message, s, ≥ 0.
    pub latency: f64,
    /// Width of the uniform extra delay, s, ≥ 0: a message arrives
    /// `latency + U(0, jitter)` after it was sent.
    pub jitter: f64,
    /// Probability that a message is lost, in `[0, 1)`.
    pub loss: f64,
}

impl Default for LinkSpec {
    /// A perfect link: no delay, no loss.
    fn default() -> Self {
        Self {
            latency: 0.0,
            jitter: 0.0,
            loss: 0.0,
        }
    }
}

/// The scenario's `[network]` section, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkSpec {
    /// Control period of every agent, s, a whole multiple of the scenario's `dt`.
    pub period: f64,
    /// A neighbour unheard for this long is stale, s, > 0.
    pub timeout: f64,
    /// Seed of the network's random numbers.
    pub seed: u64,
    /// The links' defaults.
    pub link: LinkSpec,
    /// Per-link overrides `(from, to, spec)`, robots numbered 0 = leader, 1…n
    /// followers; the spec is complete (keys not overridden hold the defaults).
    pub overrides: Vec<(usize, usize, LinkSpec)>,
    /// Standard deviation of the Gaussian noise on each sensed `x` and `y`, m.
    pub position_noise: f64,
    /// Standard deviation of the Gaussian noise on each sensed heading, rad.
    pub heading_noise: f64,
    /// `(robot, at)`: from `t = at` on, the robot sends nothing and stops. At most
    /// one entry per robot.
    pub failures: Vec<(usize, f64)>,
    /// Temporary outages and partitions.
    pub faults: Faults,
    /// A robot whose agent has not ticked for this long is held at zero speed,
    /// s, > 0: its body's watchdog, as the deployment's world holds a robot
    /// that sent no command for that long.
    pub silence: f64,
    /// With `[network] recovery` (docs/method.md §15): its catch-up speed, m/s.
    pub catch_up: Option<f64>,
}

impl NetworkSpec {
    /// When `robot` fails, if it does.
    pub fn failure_time(&self, robot: usize) -> Option<f64> {
        self.failures
            .iter()
            .find(|&&(r, _)| r == robot)
            .map(|&(_, at)| at)
    }

    /// The spec of the link from `from` to `to`: its override if there is one
    /// (the last, were there several), else the defaults.
    pub fn link_spec(&self, from: usize, to: usize) -> LinkSpec {
        self.overrides
            .iter()
            .rev()
            .find(|&&(f, t, _)| f == from && t == to)
            .map_or(self.link, |&(_, _, spec)| spec)
    }
}

/// Message counts for one receiver.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct LinkStats {
    /// Copies addressed to the robot.
    pub sent: u64,
    /// Copies handed to the robot.
    pub delivered: u64,
    /// Copies lost on the way, or dropped because the robot had failed.
    pub lost: u64,
}

/// A message on its way: ordered by arrival time, then by the order sent.
#[derive(Debug)]
struct InFlight {
    arrival: f64,
    sequence: u64,
    from: usize,
    bytes: Vec<u8>,
}

impl InFlight {
    fn key_cmp(&self, other: &Self) -> Ordering {
        self.arrival
            .total_cmp(&other.arrival)
            .then(self.sequence.cmp(&other.sequence))
    }
}

impl PartialEq for InFlight {
    fn eq(&self, other: &Self) -> bool {
        self.key_cmp(other) == Ordering::Equal
    }
}

impl Eq for InFlight {}

impl PartialOrd for InFlight {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for InFlight {
    /// Reversed, so that [`BinaryHeap`] (a max-heap) pops the earliest first.
    fn cmp(&self, other: &Self) -> Ordering {
        other.key_cmp(self)
    }
}

/// One receiver of a robot's messages.
#[derive(Debug, Clone, Copy)]
struct Listener {
    to: usize,
    link: LinkSpec,
}

/// The simulated network: message queues, failures, statistics and sensing noise.
#[derive(Debug)]
pub struct SimNetwork {
    /// `listeners[r]`: robot `r`'s audience with each link's spec.
    listeners: Vec<Vec<Listener>>,
    /// Each robot's failure time, `+∞` if it never fails.
    fail_at: Vec<f64>,
    faults: Faults,
    /// `queues[r]`: the messages on their way to robot `r`.
    queues: Vec<BinaryHeap<InFlight>>,
    stats: Vec<LinkStats>,
    sequence: u64,
    /// Stream 0 of the seed: losses and jitter.
    messages: ChaCha8Rng,
    /// Stream 1 of the seed: sensing noise.
    sensing: ChaCha8Rng,
    position_noise: f64,
    heading_noise: f64,
}

impl SimNetwork {
    /// `audience[r]`: the robots that receive robot r's messages (r = 0 leader,
    /// 1…n followers), in the order their random numbers are drawn.
    pub fn new(spec: &NetworkSpec, audience: Vec<Vec<usize>>) -> Self {
        let robots = audience
            .iter()
            .flatten()
            .map(|&to| to + 1)
            .chain(spec.failures.iter().map(|&(r, _)| r + 1))
            .fold(audience.len(), usize::max);
        let listeners = audience
            .iter()
            .enumerate()
            .map(|(from, receivers)| {
                receivers
                    .iter()
                    .map(|&to| Listener {
                        to,
                        link: spec.link_spec(from, to),
                    })
                    .collect()
            })
            .collect();
        let mut fail_at = vec![f64::INFINITY; robots];
        for &(robot, at) in &spec.failures {
            fail_at[robot] = fail_at[robot].min(at);
        }
        let mut messages = ChaCha8Rng::seed_from_u64(spec.seed);
        messages.set_stream(0);
        let mut sensing = ChaCha8Rng::seed_from_u64(spec.seed);
        sensing.set_stream(1);
        Self {
            listeners,
            fail_at,
            faults: spec.faults.clone(),
            queues: (0..robots).map(|_| BinaryHeap::new()).collect(),
            stats: vec![LinkStats::default(); robots],
            sequence: 0,
            messages,
            sensing,
            position_noise: spec.position_noise,
            heading_noise: spec.heading_noise,
        }
    }

    /// Robot `from` publishes `bytes` at time `now`: nothing if it has failed by
    /// `now`; otherwise one copy per receiver, lost with the link's probability,
    /// else delivered at `now + latency + U(0, jitter)`. A copy for a receiver
    /// that has already failed, or over a link a fault cuts at `now`, counts as
    /// lost at once. An unknown `from` sends nothing.
    pub fn send(&mut self, from: usize, now: f64, bytes: &[u8]) {
        if self.failed(from, now) {
            return;
        }
        let Some(listeners) = self.listeners.get(from) else {
            return;
        };
        for listener in listeners {
            let lose: f64 = self.messages.random();
            let spread: f64 = self.messages.random();
            let to = listener.to;
            let stats = &mut self.stats[to];
            stats.sent += 1;
            if lose < listener.link.loss
                || now >= self.fail_at[to]
                || self.faults.cut(from, to, now)
            {
                stats.lost += 1;
                continue;
            }
            self.queues[to].push(InFlight {
                arrival: now + listener.link.latency + spread * listener.link.jitter,
                sequence: self.sequence,
                from,
                bytes: bytes.to_vec(),
            });
            self.sequence += 1;
        }
    }

    /// Appends to `inbox` every message for `to` due at or before `now`, in order
    /// of arrival time (ties: in order sent), and removes them. A failed receiver
    /// gets nothing (its messages are dropped as lost), nor does a receiver
    /// whose link from the sender a fault cut when the message was due.
    pub fn deliver(&mut self, to: usize, now: f64, inbox: &mut Vec<Vec<u8>>) {
        let failed = self.failed(to, now);
        let (Some(queue), Some(stats)) = (self.queues.get_mut(to), self.stats.get_mut(to)) else {
            return;
        };
        while queue.peek().is_some_and(|m| m.arrival <= now) {
            let Some(message) = queue.pop() else { break };
            if failed || self.faults.cut(message.from, to, message.arrival) {
                stats.lost += 1;
            } else {
                stats.delivered += 1;
                inbox.push(message.bytes);
            }
        }
    }

    /// Whether `robot` has failed by `now`.
    pub fn failed(&self, robot: usize, now: f64) -> bool {
        self.fail_at.get(robot).is_some_and(|&at| now >= at)
    }

    /// Whether `robot` is off the network at `now` (an outage): its agent
    /// hears nothing, not even its own pose, and is heard by no one.
    pub fn offline(&self, robot: usize, now: f64) -> bool {
        self.faults.offline(robot, now)
    }

    /// Messages sent to / delivered to / lost on the way to `robot`. The copies
    /// still in flight are `sent − delivered − lost`.
    pub fn received_stats(&self, robot: usize) -> LinkStats {
        self.stats.get(robot).copied().unwrap_or_default()
    }

    /// A sensed pose: `pose` plus Gaussian noise (position on x and y
    /// independently, heading), from the network's seeded generator. A zero
    /// standard deviation leaves its components bit-identical and draws nothing.
    pub fn sense(&mut self, pose: Pose) -> Pose {
        let mut sensed = pose;
        if self.position_noise > 0.0 {
            let dx: f64 = self.sensing.sample(StandardNormal);
            let dy: f64 = self.sensing.sample(StandardNormal);
            sensed.x += self.position_noise * dx;
            sensed.y += self.position_noise * dy;
        }
        if self.heading_noise > 0.0 {
            let dtheta: f64 = self.sensing.sample(StandardNormal);
            sensed.theta += self.heading_noise * dtheta;
        }
        sensed
    }
}

/// One robot's connection to a [`SimNetwork`] for one tick: the messages
/// gathered for it at the start of the tick (by [`SimNetwork::deliver`]) are
/// what it drains, and what it publishes is sent at `now`. Gathering every
/// robot's messages before any robot publishes keeps a message sent at a tick
/// from reaching anyone in that same tick.
#[derive(Debug)]
pub struct Endpoint<'a> {
    network: &'a mut SimNetwork,
    inbox: &'a mut Vec<Vec<u8>>,
    robot: usize,
    now: f64,
}

impl<'a> Endpoint<'a> {
    /// Robot number `robot`'s endpoint at `now`, with the messages gathered for
    /// it in `inbox`.
    pub fn new(
        network: &'a mut SimNetwork,
        inbox: &'a mut Vec<Vec<u8>>,
        robot: usize,
        now: f64,
    ) -> Self {
        Self {
            network,
            inbox,
            robot,
            now,
        }
    }
}

impl Transport for Endpoint<'_> {
    fn publish(&mut self, message: &[u8]) {
        self.network.send(self.robot, self.now, message);
    }

    fn drain(&mut self, inbox: &mut Vec<Vec<u8>>) {
        inbox.append(self.inbox);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(link: LinkSpec) -> NetworkSpec {
        NetworkSpec {
            period: 0.02,
            timeout: 0.1,
            seed: 7,
            link,
            overrides: Vec::new(),
            position_noise: 0.0,
            heading_noise: 0.0,
            failures: Vec::new(),
            faults: Faults::default(),
            silence: 1.0,
            catch_up: None,
        }
    }

    fn link(latency: f64, jitter: f64, loss: f64) -> LinkSpec {
        LinkSpec {
            latency,
            jitter,
            loss,
        }
    }

    /// Leader → followers 1, 2; 1 ↔ 2.
    fn audience() -> Vec<Vec<usize>> {
        vec![vec![1, 2], vec![2], vec![1]]
    }

    fn drain(net: &mut SimNetwork, to: usize, now: f64) -> Vec<Vec<u8>> {
        let mut inbox = Vec::new();
        net.deliver(to, now, &mut inbox);
        inbox
    }

    #[test]
    fn latency_delays_delivery_exactly() {
        let mut net = SimNetwork::new(&spec(link(0.05, 0.0, 0.0)), audience());
        net.send(0, 1.0, b"hello");
        assert!(drain(&mut net, 1, 1.0).is_empty());
        assert!(drain(&mut net, 1, 1.0499999).is_empty());
        assert_eq!(drain(&mut net, 1, 1.05), vec![b"hello".to_vec()]);
        assert!(drain(&mut net, 1, 2.0).is_empty(), "delivered once only");
        // After the due time, it arrives too.
        assert_eq!(drain(&mut net, 2, 3.0), vec![b"hello".to_vec()]);
    }

    #[test]
    fn zero_latency_arrives_at_once() {
        let mut net = SimNetwork::new(&spec(LinkSpec::default()), audience());
        net.send(1, 0.5, &[1, 2, 3]);
        assert_eq!(drain(&mut net, 2, 0.5), vec![vec![1, 2, 3]]);
        assert!(drain(&mut net, 1, 0.5).is_empty(), "no loopback");
        assert!(
            drain(&mut net, 0, 0.5).is_empty(),
            "followers do not reach the leader"
        );
    }

    #[test]
    fn jitter_stays_within_latency_plus_jitter() {
        let (latency, jitter) = (0.05, 0.01);
        let mut net = SimNetwork::new(&spec(link(latency, jitter, 0.0)), vec![vec![1], vec![]]);
        let (mut shortest, mut longest) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..2000 {
            let sent = k as f64;
            net.send(0, sent, &[]);
            let Some(arrival) = net.queues[1].peek().map(|m| m.arrival) else {
                panic!("message {k} not in flight");
            };
            let delay = arrival - sent;
            shortest = shortest.min(delay);
            longest = longest.max(delay);
            assert!(
                (latency - 1e-12..=latency + jitter + 1e-12).contains(&delay),
                "delay {delay}"
            );
            // Not before its arrival time; at it, it arrives.
            assert!(drain(&mut net, 1, arrival - 1e-9).is_empty());
            assert_eq!(drain(&mut net, 1, arrival).len(), 1);
        }
        // The jitter is really used: the delays spread over the whole interval.
        assert!(shortest < latency + 0.01 * jitter, "{shortest}");
        assert!(longest > latency + 0.99 * jitter, "{longest}");
    }

    #[test]
    fn loss_fraction_matches_the_probability() {
        let loss = 0.2;
        let mut net = SimNetwork::new(&spec(link(0.0, 0.0, loss)), vec![vec![1], vec![]]);
        let count = 20_000;
        for k in 0..count {
            net.send(0, k as f64, &[0]);
        }
        let delivered = drain(&mut net, 1, count as f64).len();
        let stats = net.received_stats(1);
        assert_eq!(stats.delivered, delivered as u64);
        assert_eq!(stats.sent, count);
        assert_eq!(stats.sent, stats.delivered + stats.lost);
        let n = count as f64;
        let sigma = (n * loss * (1.0 - loss)).sqrt();
        assert!(
            (stats.lost as f64 - n * loss).abs() < 3.0 * sigma,
            "lost {} of {count}",
            stats.lost
        );
    }

    /// Which of `count` messages from the leader reach follower 1, and when.
    fn pattern(seed: u64, count: usize) -> Vec<Option<f64>> {
        let mut s = spec(link(0.01, 0.02, 0.3));
        s.seed = seed;
        let mut net = SimNetwork::new(&s, audience());
        (0..count)
            .map(|k| {
                let sent = k as f64;
                net.send(0, sent, &(k as u32).to_le_bytes());
                let arrival = net.queues[1].peek().map(|m| m.arrival);
                let got = drain(&mut net, 1, sent + 1.0);
                drain(&mut net, 2, sent + 1.0);
                assert_eq!(got.is_empty(), arrival.is_none());
                arrival
            })
            .collect()
    }

    #[test]
    fn same_seed_same_sequence_different_seed_different() {
        let a = pattern(7, 500);
        let b = pattern(7, 500);
        let bits = |p: &[Option<f64>]| -> Vec<Option<u64>> {
            p.iter().map(|x| x.map(f64::to_bits)).collect()
        };
        assert_eq!(bits(&a), bits(&b));
        let c = pattern(8, 500);
        assert_ne!(bits(&a), bits(&c));
        let losses = |p: &[Option<f64>]| -> Vec<bool> { p.iter().map(Option::is_none).collect() };
        assert_ne!(losses(&a), losses(&c), "the losses differ too");
    }

    #[test]
    fn noise_does_not_change_the_message_stream() {
        let mut quiet = SimNetwork::new(&spec(link(0.0, 0.01, 0.5)), vec![vec![1]]);
        let mut noisy_spec = spec(link(0.0, 0.01, 0.5));
        noisy_spec.position_noise = 0.1;
        let mut noisy = SimNetwork::new(&noisy_spec, vec![vec![1]]);
        for k in 0..200 {
            let t = k as f64;
            noisy.sense(Pose::new(1.0, 2.0, 3.0));
            quiet.send(0, t, &[k as u8]);
            noisy.send(0, t, &[k as u8]);
            assert_eq!(drain(&mut quiet, 1, t + 1.0), drain(&mut noisy, 1, t + 1.0));
        }
        assert_eq!(quiet.received_stats(1), noisy.received_stats(1));
    }

    #[test]
    fn failures_stop_sending_and_receiving_from_at_on() {
        let mut s = spec(link(0.1, 0.0, 0.0));
        s.failures = vec![(1, 2.0)];
        let mut net = SimNetwork::new(&s, audience());
        assert!(!net.failed(1, 1.999) && net.failed(1, 2.0) && net.failed(1, 5.0));
        assert!(!net.failed(0, 100.0) && !net.failed(2, 100.0));
        net.send(1, 1.9, b"before");
        net.send(1, 2.0, b"at");
        net.send(1, 3.0, b"after");
        assert_eq!(drain(&mut net, 2, 10.0), vec![b"before".to_vec()]);
        assert_eq!(
            net.received_stats(2).sent,
            1,
            "a failed robot sends nothing"
        );
        // Follower 1 as a receiver: a message sent before it fails but due after
        // is dropped, and so is one sent after it failed.
        net.send(0, 1.95, b"late");
        net.send(0, 2.5, b"never");
        assert!(drain(&mut net, 1, 10.0).is_empty());
        let stats = net.received_stats(1);
        assert_eq!((stats.sent, stats.delivered, stats.lost), (2, 0, 2));
        assert_eq!(
            drain(&mut net, 2, 10.0),
            vec![b"late".to_vec(), b"never".to_vec()]
        );
        assert_eq!(s.failure_time(1), Some(2.0));
        assert_eq!(s.failure_time(2), None);
    }

    #[test]
    fn faults_lose_what_they_cut_when_sent_or_due_and_leave_the_draws_alone() {
        use crate::transport::faults::{Outage, Partition};
        let mut s = spec(link(0.5, 0.0, 0.0));
        s.faults = Faults {
            outages: vec![Outage {
                robots: vec![1],
                from: 2.0,
                to: 3.0,
            }],
            partitions: vec![Partition {
                groups: vec![vec![0], vec![1, 2]],
                from: 5.0,
                to: 6.0,
            }],
        };
        let mut net = SimNetwork::new(&s, audience());
        assert!(net.offline(1, 2.5) && !net.offline(1, 3.0) && !net.offline(2, 2.5));
        // Sent before the outage, due inside it (2.25): lost. Sent inside it: lost.
        net.send(0, 1.75, b"due inside");
        net.send(2, 2.5, b"sent inside");
        // Sent inside it by another pair: delivered.
        net.send(0, 2.5, b"others");
        // Sent inside it, due after it (to robot 1, from the leader at 2.75 →
        // 3.25): lost when sent.
        net.send(0, 2.75, b"late");
        net.send(0, 3.0, b"after");
        assert_eq!(drain(&mut net, 1, 10.0), vec![b"after".to_vec()]);
        assert_eq!(
            drain(&mut net, 2, 10.0),
            vec![
                b"due inside".to_vec(),
                b"others".to_vec(),
                b"late".to_vec(),
                b"after".to_vec()
            ]
        );
        let stats = net.received_stats(1);
        assert_eq!((stats.sent, stats.delivered, stats.lost), (5, 1, 4));
        // The partition: the leader's group is cut from {1, 2}; 1 ↔ 2 keep theirs.
        net.send(0, 5.5, b"cut");
        net.send(1, 5.5, b"kept");
        assert!(drain(&mut net, 1, 10.0).is_empty());
        assert_eq!(drain(&mut net, 2, 10.0), vec![b"kept".to_vec()]);
        // The random numbers are drawn whatever the faults: a lossy, jittery
        // network delivers the same copies, at the same times, to a receiver no
        // fault touches.
        let lossy = |faults: Faults| {
            let mut s = spec(link(0.01, 0.02, 0.3));
            s.faults = faults;
            let mut net = SimNetwork::new(&s, audience());
            (0..400)
                .map(|k| {
                    let t = 0.01 * k as f64;
                    net.send(0, t, &[k as u8]);
                    drain(&mut net, 2, t + 0.05)
                })
                .collect::<Vec<_>>()
        };
        let cut = Faults {
            outages: vec![Outage {
                robots: vec![1],
                from: 1.0,
                to: 2.0,
            }],
            partitions: Vec::new(),
        };
        let (free, faulty) = (lossy(Faults::default()), lossy(cut));
        assert_eq!(free, faulty);
        assert!(
            free.iter().filter(|got| got.is_empty()).count() > 50,
            "lossy"
        );
    }

    #[test]
    fn stats_add_up_with_messages_in_flight() {
        let mut net = SimNetwork::new(&spec(link(0.5, 0.3, 0.25)), audience());
        let mut inbox = Vec::new();
        for k in 0..1000 {
            let t = 0.01 * k as f64;
            net.send(0, t, &[1]);
            net.send(1, t, &[2]);
            net.send(2, t, &[3]);
            if k % 7 == 0 {
                for r in 0..3 {
                    net.deliver(r, t, &mut inbox);
                }
            }
        }
        let mut in_flight_total = 0;
        for r in 0..3 {
            let stats = net.received_stats(r);
            let in_flight = net.queues[r].len() as u64;
            assert_eq!(
                stats.sent,
                stats.delivered + stats.lost + in_flight,
                "robot {r}"
            );
            in_flight_total += in_flight;
        }
        assert!(in_flight_total > 0, "the test needs messages in flight");
        assert_eq!(net.received_stats(0).sent, 0, "nobody sends to the leader");
        assert_eq!(net.received_stats(1).sent, 2000);
        assert_eq!(net.received_stats(99), LinkStats::default());
        let delivered: u64 = (0..3).map(|r| net.received_stats(r).delivered).sum();
        assert_eq!(inbox.len() as u64, delivered);
    }

    #[test]
    fn messages_arrive_in_order_of_arrival_then_of_sending() {
        let mut s = spec(link(0.0, 0.0, 0.0));
        // A slow leader → 1 link and a fast 2 → 1 link; all times exact in binary.
        s.overrides = vec![(0, 1, link(0.5, 0.0, 0.0)), (2, 1, link(0.25, 0.0, 0.0))];
        let mut net = SimNetwork::new(&s, audience());
        net.send(0, 0.0, b"a"); // due 0.5
        net.send(2, 0.125, b"b"); // due 0.375
        net.send(2, 0.25, b"c"); // due 0.5, a tie with a, sent later
        net.send(2, 0.0, b"d"); // due 0.25
        net.send(0, 0.0, b"e"); // due 0.5, a tie with a and c, sent last
        assert_eq!(drain(&mut net, 1, 0.3), vec![b"d".to_vec()]);
        let rest: Vec<Vec<u8>> = ["b", "a", "c", "e"].map(|m| m.as_bytes().to_vec()).into();
        assert_eq!(drain(&mut net, 1, 1.0), rest);
        // The override applies to its own direction only.
        assert_eq!(s.link_spec(1, 2), s.link);
        assert_eq!(s.link_spec(0, 1).latency, 0.5);
    }

    #[test]
    fn endpoint_is_a_transport() {
        let mut net = SimNetwork::new(&spec(link(0.1, 0.0, 0.0)), audience());
        let mut gathered = Vec::new();
        Endpoint::new(&mut net, &mut gathered, 0, 0.0).publish(b"x");
        let mut inbox = Vec::new();
        net.deliver(1, 0.05, &mut gathered);
        Endpoint::new(&mut net, &mut gathered, 1, 0.05).drain(&mut inbox);
        assert!(inbox.is_empty());
        net.deliver(1, 0.1, &mut gathered);
        Endpoint::new(&mut net, &mut gathered, 1, 0.1).drain(&mut inbox);
        assert_eq!(inbox, vec![b"x".to_vec()]);
        assert!(gathered.is_empty(), "drained messages are handed over once");
    }

    #[test]
    fn zero_noise_is_bit_identical() {
        let mut net = SimNetwork::new(&spec(LinkSpec::default()), audience());
        let poses = [
            Pose::new(0.1, -2.5, 3.0),
            Pose::new(-0.0, f64::MIN_POSITIVE, -7.25),
            Pose::new(1e300, -1e-300, 0.0),
        ];
        // −0 + 0·sample would be +0 about half the time: many −0 catch it.
        let negative_zeros = [Pose::new(-0.0, -0.0, -0.0); 16];
        for pose in poses.into_iter().chain(negative_zeros) {
            let sensed = net.sense(pose);
            assert_eq!(sensed.x.to_bits(), pose.x.to_bits());
            assert_eq!(sensed.y.to_bits(), pose.y.to_bits());
            assert_eq!(sensed.theta.to_bits(), pose.theta.to_bits());
        }
        // Position noise only: the heading stays exact.
        let mut s = spec(LinkSpec::default());
        s.position_noise = 0.5;
        let mut net = SimNetwork::new(&s, audience());
        let sensed = net.sense(poses[0]);
        assert_eq!(sensed.theta.to_bits(), poses[0].theta.to_bits());
        assert_ne!(sensed.x, poses[0].x);
    }

    #[test]
    fn noise_has_the_given_standard_deviation() {
        let mut s = spec(LinkSpec::default());
        s.position_noise = 0.01;
        s.heading_noise = 0.002;
        let mut net = SimNetwork::new(&s, audience());
        let pose = Pose::new(3.0, -4.0, 0.5);
        let count = 20_000;
        let mut sums = [[0.0; 2]; 3];
        for _ in 0..count {
            let p = net.sense(pose);
            for (sum, d) in sums
                .iter_mut()
                .zip([p.x - pose.x, p.y - pose.y, p.theta - pose.theta])
            {
                sum[0] += d;
                sum[1] += d * d;
            }
        }
        let n = count as f64;
        for (sum, want) in sums.iter().zip([0.01, 0.01, 0.002]) {
            let mean = sum[0] / n;
            let std = (sum[1] / n - mean * mean).sqrt();
            assert!((std / want - 1.0).abs() < 0.05, "std {std}, want {want}");
            assert!(mean.abs() < 4.0 * want / n.sqrt(), "mean {mean}");
        }
        // x and y are independent draws.
        let p = net.sense(pose);
        assert_ne!(p.x - pose.x, p.y - pose.y);
    }

    #[test]
    fn same_seed_same_noise() {
        let mut s = spec(LinkSpec::default());
        s.position_noise = 0.1;
        s.heading_noise = 0.1;
        let mut a = SimNetwork::new(&s, audience());
        let mut b = SimNetwork::new(&s, audience());
        s.seed += 1;
        let mut c = SimNetwork::new(&s, audience());
        let pose = Pose::new(1.0, 1.0, 1.0);
        let (pa, pb, pc) = (a.sense(pose), b.sense(pose), c.sense(pose));
        assert_eq!(pa, pb);
        assert_ne!(pa, pc);
    }

    #[test]
    fn unknown_robots_are_ignored() {
        let mut net = SimNetwork::new(&spec(LinkSpec::default()), audience());
        net.send(42, 0.0, b"x");
        assert!(drain(&mut net, 42, 1.0).is_empty());
        assert!(!net.failed(42, 1.0));
    }
}
