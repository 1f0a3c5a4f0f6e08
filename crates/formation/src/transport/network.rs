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
//! - [`SimNetwork::route`] draws, for every robot that published since the
//!   last routing and has not failed, in order of robot number, and for each of
//!   its receivers in audience order, first the loss number `u₁ ∈ [0, 1)` (lost if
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
use crate::team::parallel::{Segments, for_each_chunk};
use crate::transport::faults::Faults;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering as AtomicOrdering};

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

/// A copy on its way: the payload robot `from` published at routing number
/// `routing` ([`Routed`] holds it until no copy refers to it).
#[derive(Debug, Clone, Copy)]
struct InFlight {
    arrival: f64,
    sequence: u64,
    from: usize,
    routing: u64,
}

impl InFlight {
    /// The order of delivery: earlier arrival first, ties in order sent.
    fn order(&self, other: &Self) -> std::cmp::Ordering {
        self.arrival
            .total_cmp(&other.arrival)
            .then(self.sequence.cmp(&other.sequence))
    }
}

/// What is on its way to one robot, and its counts: the copies in order of
/// arrival (ties: in order sent). A copy is a reference to its sender's
/// payload, which the network stores once for all its receivers
/// ([`Routed`]). A steady stream of messages allocates nothing once the queue
/// has grown to hold what is in flight.
#[derive(Debug, Default)]
pub struct Mailbox {
    queue: VecDeque<InFlight>,
    /// The sequence number of the next copy queued.
    sequence: u64,
    stats: LinkStats,
}

impl Mailbox {
    /// Queues a copy of what `from` published at routing `routing`, due at
    /// `arrival`: usually among the last to arrive, so it is moved forward
    /// from the back, past the few due later.
    fn push(&mut self, arrival: f64, from: usize, routing: u64) {
        let copy = InFlight {
            arrival,
            sequence: self.sequence,
            from,
            routing,
        };
        self.sequence += 1;
        self.queue.push_back(copy);
        let mut at = self.queue.len() - 1;
        while at > 0 && copy.order(&self.queue[at - 1]).is_lt() {
            self.queue.swap(at - 1, at);
            at -= 1;
        }
    }

    /// The oldest routing a copy in the queue refers to.
    fn oldest(&self) -> Option<u64> {
        self.queue.iter().map(|m| m.routing).min()
    }
}

/// The payloads of the routings some copy still refers to, oldest first:
/// each routing's payloads by sender (`None` for a robot that published
/// nothing), stored once however many receivers it has.
#[derive(Debug)]
pub struct Routed<P> {
    /// The number of `routings[0]`.
    first: u64,
    routings: VecDeque<Vec<Option<P>>>,
    /// Payload tables no routing uses any more, every entry `None`.
    spare: Vec<Vec<Option<P>>>,
}

impl<P> Routed<P> {
    /// What `from` published at routing `routing`.
    fn payload(&self, from: usize, routing: u64) -> Option<&P> {
        let at = usize::try_from(routing.checked_sub(self.first)?).ok()?;
        self.routings.get(at)?.get(from)?.as_ref()
    }

    /// A table of `robots` empty payloads, reused if one is spare.
    fn table(&mut self, robots: usize) -> Vec<Option<P>> {
        self.spare
            .pop()
            .unwrap_or_else(|| (0..robots).map(|_| None).collect())
    }

    /// Drops the routings older than `oldest`, keeping their tables (of
    /// `robots` payloads, emptied over chunks in parallel when `parallel`).
    fn release_before(&mut self, oldest: u64, robots: usize, parallel: bool)
    where
        P: Send,
    {
        while self.first < oldest {
            let Some(mut table) = self.routings.pop_front() else {
                break;
            };
            for_each_chunk(&mut table[..], robots, parallel, &|_,
                                                               t: &mut [Option<
                P,
            >]| {
                t.iter_mut().for_each(|p| *p = None);
            });
            self.spare.push(table);
            self.first += 1;
        }
    }
}

/// One receiver of a robot's messages.
#[derive(Debug, Clone, Copy)]
struct Listener {
    to: usize,
    link: LinkSpec,
}

/// One sender of a robot's messages: `from`, the receiver's place in its
/// audience (which of its draws decide the copy), the link.
#[derive(Debug, Clone, Copy)]
struct Speaker {
    from: usize,
    place: usize,
    link: LinkSpec,
}

/// What the network is, as opposed to what is on it: who hears whom over
/// which links, when robots fail, and the faults.
#[derive(Debug)]
pub struct Links {
    /// `listeners[r]`: robot `r`'s audience with each link's spec.
    listeners: Vec<Vec<Listener>>,
    /// `speakers[r]`: who robot `r` hears, in order of sender then place.
    speakers: Vec<Vec<Speaker>>,
    /// Each robot's failure time, `+∞` if it never fails.
    fail_at: Vec<f64>,
    faults: Faults,
}

impl Links {
    /// Whether `robot` has failed by `now`.
    pub fn failed(&self, robot: usize, now: f64) -> bool {
        self.fail_at.get(robot).is_some_and(|&at| now >= at)
    }

    /// Whether `robot` is off the network at `now` (an outage): its agent
    /// hears nothing, not even its own pose, and is heard by no one.
    pub fn offline(&self, robot: usize, now: f64) -> bool {
        self.faults.offline(robot, now)
    }

    /// Queues in `mailbox` (robot `to`'s) the copies of the payloads
    /// published at `now`, routing number `routing`: a speaker's copy is
    /// decided by its draws `[u₁, u₂]`, `draws[ends[from] + place]`, if it
    /// published (its draws `ends[from]..ends[from + 1]` are none if not).
    fn route_to(
        &self,
        mailbox: &mut Mailbox,
        to: usize,
        now: f64,
        routing: u64,
        ends: &[usize],
        draws: &[[f64; 2]],
    ) {
        for s in self.speakers.get(to).into_iter().flatten() {
            let first = ends[s.from];
            if first == ends[s.from + 1] {
                continue;
            }
            let [lose, spread] = draws[first + s.place];
            mailbox.stats.sent += 1;
            if lose < s.link.loss || now >= self.fail_at[to] || self.faults.cut(s.from, to, now) {
                mailbox.stats.lost += 1;
            } else {
                let arrival = now + s.link.latency + spread * s.link.jitter;
                mailbox.push(arrival, s.from, routing);
            }
        }
    }
}

/// ChaCha's 32-bit words a copy's two draws take.
const WORDS_PER_COPY: u128 = 4;

/// What robots read during a tick: the links, and the payloads of the copies
/// in flight.
#[derive(Debug, Clone, Copy)]
pub struct Post<'a, P> {
    /// Who hears whom, failures and faults.
    pub links: &'a Links,
    routed: &'a Routed<P>,
}

impl<P> Post<'_, P> {
    /// Hands `take` every payload in `mailbox` (robot `to`'s) due at or before
    /// `now`, in order of arrival time (ties: in order sent), and removes
    /// them. A failed receiver gets nothing (its copies are dropped as
    /// lost), nor does a receiver whose link from the sender a fault cut when
    /// the copy was due.
    pub fn deliver(&self, mailbox: &mut Mailbox, to: usize, now: f64, mut take: impl FnMut(&P)) {
        let failed = self.links.failed(to, now);
        while let Some(m) = mailbox.queue.front().copied().filter(|m| m.arrival <= now) {
            mailbox.queue.pop_front();
            let Some(payload) = self.routed.payload(m.from, m.routing) else {
                unreachable!("a payload is kept while a copy refers to it");
            };
            if failed || self.links.faults.cut(m.from, to, m.arrival) {
                mailbox.stats.lost += 1;
            } else {
                mailbox.stats.delivered += 1;
                take(payload);
            }
        }
    }
}

/// The simulated network: message queues, failures, statistics and sensing
/// noise, for payloads of type `P`.
///
/// Each robot has its [`Mailbox`] (what is on its way to it) and its slot of
/// the outgoing table (what it publishes at this tick);
/// [`posts`](Self::posts) hands them out, one of each per robot, with the
/// [`Post`], so that robots can collect and publish in parallel.
/// [`route`](Self::route) then sends what was published: the random numbers in
/// the order of the module's doc, one after another; the copies, receiver by
/// receiver, in parallel. A payload is stored once, whatever its audience,
/// until the last copy that refers to it is delivered or lost.
#[derive(Debug)]
pub struct SimNetwork<P> {
    links: Links,
    mailboxes: Vec<Mailbox>,
    /// By robot, what it publishes at this tick.
    outgoing: Vec<Option<P>>,
    routed: Routed<P>,
    /// Per robot, how many copies it sends at this routing.
    counts: Vec<usize>,
    /// Robot `r`'s copies' draws are `draws[ends[r]..ends[r + 1]]`.
    ends: Vec<usize>,
    /// `[u₁, u₂]` of every copy of this routing.
    draws: Vec<[f64; 2]>,
    /// Stream 0 of the seed: losses and jitter.
    messages: ChaCha8Rng,
    /// Stream 1 of the seed: sensing noise.
    sensing: ChaCha8Rng,
    position_noise: f64,
    heading_noise: f64,
}

impl<P: Send + Sync> SimNetwork<P> {
    /// `audience[r]`: the robots that receive robot r's messages (r = 0 leader,
    /// 1…n followers), in the order their random numbers are drawn.
    pub fn new(spec: &NetworkSpec, audience: Vec<Vec<usize>>) -> Self {
        let robots = audience
            .iter()
            .flatten()
            .map(|&to| to + 1)
            .chain(spec.failures.iter().map(|&(r, _)| r + 1))
            .fold(audience.len(), usize::max);
        let listeners: Vec<Vec<Listener>> = audience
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
        let mut speakers = vec![Vec::new(); robots];
        for (from, audience) in listeners.iter().enumerate() {
            for (place, l) in audience.iter().enumerate() {
                speakers[l.to].push(Speaker {
                    from,
                    place,
                    link: l.link,
                });
            }
        }
        let mut fail_at = vec![f64::INFINITY; robots];
        for &(robot, at) in &spec.failures {
            fail_at[robot] = fail_at[robot].min(at);
        }
        let mut messages = ChaCha8Rng::seed_from_u64(spec.seed);
        messages.set_stream(0);
        let mut sensing = ChaCha8Rng::seed_from_u64(spec.seed);
        sensing.set_stream(1);
        Self {
            links: Links {
                listeners,
                speakers,
                fail_at,
                faults: spec.faults.clone(),
            },
            mailboxes: (0..robots).map(|_| Mailbox::default()).collect(),
            outgoing: (0..robots).map(|_| None).collect(),
            routed: Routed {
                first: 0,
                routings: VecDeque::new(),
                spare: Vec::new(),
            },
            counts: vec![0; robots],
            ends: vec![0; robots + 1],
            draws: Vec::new(),
            messages,
            sensing,
            position_noise: spec.position_noise,
            heading_noise: spec.heading_noise,
        }
    }

    /// What robots read during a tick, every robot's mailbox, and every
    /// robot's outgoing slot (by robot number): a robot publishes `p` by
    /// setting its slot to `Some(p)`; the network sends it when it next
    /// routes.
    pub fn posts(&mut self) -> (Post<'_, P>, &mut [Mailbox], &mut [Option<P>]) {
        let post = Post {
            links: &self.links,
            routed: &self.routed,
        };
        (post, &mut self.mailboxes, &mut self.outgoing)
    }

    /// The links.
    pub fn links(&self) -> &Links {
        &self.links
    }

    /// Sends every payload published since the last routing, as if each robot
    /// `from` had sent it at `now` in the order of robot numbers: nothing from
    /// a robot that has failed by `now`; otherwise one copy per receiver, lost
    /// with the link's probability, else delivered at
    /// `now + latency + U(0, jitter)`. A copy for a receiver that has already
    /// failed, or over a link a fault cuts at `now`, counts as lost at once.
    /// The copies are queued receiver by receiver, in parallel when
    /// `parallel` (the same queues either way).
    ///
    /// The draws are those of one stream drawn sender after sender: each
    /// chunk of senders draws its own from a copy of the generator set to
    /// its place in the stream (ChaCha's word position, two 32-bit words per
    /// number), so that they are the same numbers on any number of threads.
    pub fn route(&mut self, now: f64, parallel: bool) {
        let robots = self.mailboxes.len();
        // Who sends how many copies; what a failed robot published is dropped.
        let published = AtomicBool::new(false);
        let links = &self.links;
        for_each_chunk(
            (&mut self.counts[..], &mut self.outgoing[..]),
            robots,
            parallel,
            &|range, (counts, outgoing): (&mut [usize], &mut [Option<P>])| {
                let mut any = false;
                for ((from, count), out) in range.zip(counts).zip(outgoing) {
                    *count = 0;
                    if out.is_none() {
                        continue;
                    }
                    match links.listeners.get(from) {
                        Some(l) if !links.failed(from, now) => {
                            *count = l.len();
                            any = true;
                        }
                        _ => *out = None,
                    }
                }
                if any {
                    published.store(true, AtomicOrdering::Relaxed);
                }
            },
        );
        if !published.into_inner() {
            return;
        }
        for from in 0..robots {
            self.ends[from + 1] = self.ends[from] + self.counts[from];
        }
        let total = self.ends[robots];
        self.draws.resize(total, [0.0; 2]);
        let (stream, start) = (&self.messages, self.messages.get_word_pos());
        for_each_chunk(
            Segments {
                values: &mut self.draws[..],
                ends: &self.ends,
            },
            robots,
            parallel,
            &|_, s: Segments<[f64; 2]>| {
                if s.values.is_empty() {
                    return;
                }
                let mut rng = stream.clone();
                rng.set_word_pos(start + WORDS_PER_COPY * s.ends[0] as u128);
                for draw in s.values.iter_mut() {
                    let lose: f64 = rng.random();
                    let spread: f64 = rng.random();
                    *draw = [lose, spread];
                }
            },
        );
        self.messages
            .set_word_pos(start + WORDS_PER_COPY * total as u128);
        let routing = self.routed.first + self.routed.routings.len() as u64;
        let table = self.routed.table(robots);
        let published = std::mem::replace(&mut self.outgoing, table);
        self.routed.routings.push_back(published);
        // The oldest routing a copy still refers to, found on the way.
        let oldest = AtomicU64::new(routing);
        let (ends, draws) = (&self.ends, &self.draws);
        for_each_chunk(
            &mut self.mailboxes[..],
            robots,
            parallel,
            &|range, mailboxes: &mut [Mailbox]| {
                let mut chunk_oldest = routing;
                for (to, mailbox) in range.zip(mailboxes) {
                    chunk_oldest = mailbox
                        .oldest()
                        .map_or(chunk_oldest, |o| o.min(chunk_oldest));
                    links.route_to(mailbox, to, now, routing, ends, draws);
                }
                oldest.fetch_min(chunk_oldest, AtomicOrdering::Relaxed);
            },
        );
        self.routed
            .release_before(oldest.into_inner(), robots, parallel);
    }

    /// Messages sent to / delivered to / lost on the way to `robot`. The copies
    /// still in flight are `sent − delivered − lost`.
    pub fn received_stats(&self, robot: usize) -> LinkStats {
        self.mailboxes
            .get(robot)
            .map(|m| m.stats)
            .unwrap_or_default()
    }

    /// Whether [`sense`](Self::sense) draws random numbers (some noise is
    /// positive); if not, it returns every pose as it is.
    pub fn noisy(&self) -> bool {
        self.position_noise > 0.0 || self.heading_noise > 0.0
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A network of byte messages.
    type Net = SimNetwork<Vec<u8>>;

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

    /// Appends to `inbox` what the network delivers to `to` at `now`.
    fn deliver(net: &mut Net, to: usize, now: f64, inbox: &mut Vec<Vec<u8>>) {
        let (post, mailboxes, _) = net.posts();
        if let Some(mailbox) = mailboxes.get_mut(to) {
            post.deliver(mailbox, to, now, |bytes| inbox.push(bytes.clone()));
        }
    }

    fn drain(net: &mut Net, to: usize, now: f64) -> Vec<Vec<u8>> {
        let mut inbox = Vec::new();
        deliver(net, to, now, &mut inbox);
        inbox
    }

    /// Robot `from` publishes `bytes` at `now`, which the network routes at once.
    fn send(net: &mut Net, from: usize, now: f64, bytes: &[u8]) {
        if let Some(slot) = net.outgoing.get_mut(from) {
            *slot = Some(bytes.to_vec());
        }
        net.route(now, false);
    }

    #[test]
    fn latency_delays_delivery_exactly() {
        let mut net = Net::new(&spec(link(0.05, 0.0, 0.0)), audience());
        send(&mut net, 0, 1.0, b"hello");
        assert!(drain(&mut net, 1, 1.0).is_empty());
        assert!(drain(&mut net, 1, 1.0499999).is_empty());
        assert_eq!(drain(&mut net, 1, 1.05), vec![b"hello".to_vec()]);
        assert!(drain(&mut net, 1, 2.0).is_empty(), "delivered once only");
        // After the due time, it arrives too.
        assert_eq!(drain(&mut net, 2, 3.0), vec![b"hello".to_vec()]);
    }

    #[test]
    fn zero_latency_arrives_at_once() {
        let mut net = Net::new(&spec(LinkSpec::default()), audience());
        send(&mut net, 1, 0.5, &[1, 2, 3]);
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
        let mut net = Net::new(&spec(link(latency, jitter, 0.0)), vec![vec![1], vec![]]);
        let (mut shortest, mut longest) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..2000 {
            let sent = k as f64;
            send(&mut net, 0, sent, &[]);
            let Some(arrival) = net.mailboxes[1].queue.front().map(|m| m.arrival) else {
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
        let mut net = Net::new(&spec(link(0.0, 0.0, loss)), vec![vec![1], vec![]]);
        let count = 20_000;
        for k in 0..count {
            send(&mut net, 0, k as f64, &[0]);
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
        let mut net = Net::new(&s, audience());
        (0..count)
            .map(|k| {
                let sent = k as f64;
                send(&mut net, 0, sent, &(k as u32).to_le_bytes());
                let arrival = net.mailboxes[1].queue.front().map(|m| m.arrival);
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
        let mut quiet = Net::new(&spec(link(0.0, 0.01, 0.5)), vec![vec![1]]);
        let mut noisy_spec = spec(link(0.0, 0.01, 0.5));
        noisy_spec.position_noise = 0.1;
        let mut noisy = Net::new(&noisy_spec, vec![vec![1]]);
        for k in 0..200 {
            let t = k as f64;
            noisy.sense(Pose::new(1.0, 2.0, 3.0));
            send(&mut quiet, 0, t, &[k as u8]);
            send(&mut noisy, 0, t, &[k as u8]);
            assert_eq!(drain(&mut quiet, 1, t + 1.0), drain(&mut noisy, 1, t + 1.0));
        }
        assert_eq!(quiet.received_stats(1), noisy.received_stats(1));
    }

    #[test]
    fn failures_stop_sending_and_receiving_from_at_on() {
        let mut s = spec(link(0.1, 0.0, 0.0));
        s.failures = vec![(1, 2.0)];
        let mut net = Net::new(&s, audience());
        assert!(
            !net.links().failed(1, 1.999)
                && net.links().failed(1, 2.0)
                && net.links().failed(1, 5.0)
        );
        assert!(!net.links().failed(0, 100.0) && !net.links().failed(2, 100.0));
        send(&mut net, 1, 1.9, b"before");
        send(&mut net, 1, 2.0, b"at");
        send(&mut net, 1, 3.0, b"after");
        assert_eq!(drain(&mut net, 2, 10.0), vec![b"before".to_vec()]);
        assert_eq!(
            net.received_stats(2).sent,
            1,
            "a failed robot sends nothing"
        );
        // Follower 1 as a receiver: a message sent before it fails but due after
        // is dropped, and so is one sent after it failed.
        send(&mut net, 0, 1.95, b"late");
        send(&mut net, 0, 2.5, b"never");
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
        let mut net = Net::new(&s, audience());
        assert!(
            net.links().offline(1, 2.5)
                && !net.links().offline(1, 3.0)
                && !net.links().offline(2, 2.5)
        );
        // Sent before the outage, due inside it (2.25): lost. Sent inside it: lost.
        send(&mut net, 0, 1.75, b"due inside");
        send(&mut net, 2, 2.5, b"sent inside");
        // Sent inside it by another pair: delivered.
        send(&mut net, 0, 2.5, b"others");
        // Sent inside it, due after it (to robot 1, from the leader at 2.75 →
        // 3.25): lost when sent.
        send(&mut net, 0, 2.75, b"late");
        send(&mut net, 0, 3.0, b"after");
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
        send(&mut net, 0, 5.5, b"cut");
        send(&mut net, 1, 5.5, b"kept");
        assert!(drain(&mut net, 1, 10.0).is_empty());
        assert_eq!(drain(&mut net, 2, 10.0), vec![b"kept".to_vec()]);
        // The random numbers are drawn whatever the faults: a lossy, jittery
        // network delivers the same copies, at the same times, to a receiver no
        // fault touches.
        let lossy = |faults: Faults| {
            let mut s = spec(link(0.01, 0.02, 0.3));
            s.faults = faults;
            let mut net = Net::new(&s, audience());
            (0..400)
                .map(|k| {
                    let t = 0.01 * k as f64;
                    send(&mut net, 0, t, &[k as u8]);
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
        let mut net = Net::new(&spec(link(0.5, 0.3, 0.25)), audience());
        let mut inbox = Vec::new();
        for k in 0..1000 {
            let t = 0.01 * k as f64;
            send(&mut net, 0, t, &[1]);
            send(&mut net, 1, t, &[2]);
            send(&mut net, 2, t, &[3]);
            if k % 7 == 0 {
                for r in 0..3 {
                    deliver(&mut net, r, t, &mut inbox);
                }
            }
        }
        let mut in_flight_total = 0;
        for r in 0..3 {
            let stats = net.received_stats(r);
            let in_flight = net.mailboxes[r].queue.len() as u64;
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
        let mut net = Net::new(&s, audience());
        send(&mut net, 0, 0.0, b"a"); // due 0.5
        send(&mut net, 2, 0.125, b"b"); // due 0.375
        send(&mut net, 2, 0.25, b"c"); // due 0.5, a tie with a, sent later
        send(&mut net, 2, 0.0, b"d"); // due 0.25
        send(&mut net, 0, 0.0, b"e"); // due 0.5, a tie with a and c, sent last
        assert_eq!(drain(&mut net, 1, 0.3), vec![b"d".to_vec()]);
        let rest: Vec<Vec<u8>> = ["b", "a", "c", "e"].map(|m| m.as_bytes().to_vec()).into();
        assert_eq!(drain(&mut net, 1, 1.0), rest);
        // The override applies to its own direction only.
        assert_eq!(s.link_spec(1, 2), s.link);
        assert_eq!(s.link_spec(0, 1).latency, 0.5);
    }

    /// More senders than a chunk: each chunk draws its senders' numbers from
    /// its place in the stream, and they are the numbers one generator gives
    /// drawn sender after sender, routing after routing.
    #[test]
    fn chunked_draws_are_the_one_stream_drawn_in_order() {
        use crate::team::parallel::CHUNK;
        let n = 3 * CHUNK + 100;
        let audience: Vec<Vec<usize>> = (0..n).map(|r| vec![(r + 1) % n, (r + 7) % n]).collect();
        let s = spec(link(0.0, 1.0, 0.5));
        let mut net = Net::new(&s, audience.clone());
        let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
        rng.set_stream(0);
        for round in 0..3 {
            // Every robot but every fifth (shifted each round) publishes.
            let sends = |r: usize| !(r + round).is_multiple_of(5);
            for r in (0..n).filter(|&r| sends(r)) {
                net.outgoing[r] = Some(vec![round as u8]);
            }
            let now = round as f64 * 10.0;
            net.route(now, true);
            let mut want = vec![Vec::new(); n];
            for r in (0..n).filter(|&r| sends(r)) {
                for &to in &audience[r] {
                    let lose: f64 = rng.random();
                    let spread: f64 = rng.random();
                    if lose >= 0.5 {
                        want[to].push(((now + spread).to_bits(), r));
                    }
                }
            }
            for (to, want) in want.iter_mut().enumerate() {
                let mut got: Vec<(u64, usize)> = net.mailboxes[to]
                    .queue
                    .iter()
                    .map(|m| (m.arrival.to_bits(), m.from))
                    .collect();
                got.sort_unstable();
                want.sort_unstable();
                assert_eq!(&got, want, "round {round}, robot {to}");
                drain(&mut net, to, now + 5.0);
            }
        }
    }

    /// Robot 1 hears the leader 1 s late, robot 2 at once: each payload is
    /// stored once and kept while robot 1's copy refers to it, and no longer.
    #[test]
    fn a_payload_is_kept_until_its_last_copy_is_delivered_and_no_longer() {
        let mut s = spec(LinkSpec::default());
        s.overrides = vec![(0, 1, link(1.0, 0.0, 0.0))];
        let mut net = Net::new(&s, audience());
        for k in 0..40u8 {
            let t = 0.125 * f64::from(k);
            send(&mut net, 0, t, &[k]);
            // Robot 1's copies of routings k − 7 … k are in flight, and the
            // one of k − 8 was delivered at the last tick: 9 stored.
            assert_eq!(net.routed.routings.len(), usize::from(k.min(8)) + 1);
            assert_eq!(drain(&mut net, 2, t), vec![vec![k]]);
            let due: Vec<Vec<u8>> = k.checked_sub(8).map(|old| vec![old]).into_iter().collect();
            assert_eq!(drain(&mut net, 1, t), due, "at {t}");
        }
        assert_eq!(drain(&mut net, 1, 100.0).len(), 8);
        send(&mut net, 0, 100.0, b"last");
        assert_eq!(
            net.routed.routings.len(),
            1,
            "the delivered ones are dropped"
        );
        // Their tables are kept for reuse, every slot empty.
        assert!(!net.routed.spare.is_empty());
        assert!(net.routed.spare.iter().flatten().all(Option::is_none));
    }

    #[test]
    fn zero_noise_is_bit_identical() {
        let mut net = Net::new(&spec(LinkSpec::default()), audience());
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
        let mut net = Net::new(&s, audience());
        let sensed = net.sense(poses[0]);
        assert_eq!(sensed.theta.to_bits(), poses[0].theta.to_bits());
        assert_ne!(sensed.x, poses[0].x);
    }

    #[test]
    fn noise_has_the_given_standard_deviation() {
        let mut s = spec(LinkSpec::default());
        s.position_noise = 0.01;
        s.heading_noise = 0.002;
        let mut net = Net::new(&s, audience());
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
        let mut a = Net::new(&s, audience());
        let mut b = Net::new(&s, audience());
        s.seed += 1;
        let mut c = Net::new(&s, audience());
        let pose = Pose::new(1.0, 1.0, 1.0);
        let (pa, pb, pc) = (a.sense(pose), b.sense(pose), c.sense(pose));
        assert_eq!(pa, pb);
        assert_ne!(pa, pc);
    }

    #[test]
    fn unknown_robots_are_ignored() {
        let mut net = Net::new(&spec(LinkSpec::default()), audience());
        send(&mut net, 42, 0.0, b"x");
        assert!(drain(&mut net, 42, 1.0).is_empty());
        assert!(!net.links().failed(42, 1.0));
    }
}
