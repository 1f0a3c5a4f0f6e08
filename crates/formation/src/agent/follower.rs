//! A follower's sampled-data agent (docs/method.md §9; paper eqs. 15–18, 27–31):
//! [`FollowerAgent`], its configuration and its statistics, and the exact
//! shunting-filter step the leader's agent shares.

use super::message::{DecodeError, FollowerMessage, LeaderMessage, Message, NO_PATH};
use super::plausibility::{Refusal, Refusals, window};
use super::recovery::{Caps, Recovery};
use super::safety::SafetyStage;
use super::source::{Neighbour, Source};
use crate::control::formation_reference::{EstimatedLeader, HeadingRule};
use crate::control::law::Tracking;
use crate::control::rejoin::rejoin;
use crate::control::safety::filter::SafetyFilter;
use crate::control::shunting::Shunting;
use crate::control::tracking::{Controller, FilterState};
use crate::estimation::discrete::FrozenInput;
use crate::estimation::estimator::{
    LeaderEstimate, LeaderEstimateRate, SpeedGains, pose_disagreement, speed_disagreement,
};
use crate::model::arc::along_arc;
use crate::model::body::Body;
use crate::model::robot::Robot;
use crate::model::unicycle::{Heading, Pose, PoseRate, Twist, kinematics};

/// A follower agent's fixed parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct FollowerConfig {
    /// 0-based follower index `i`; its messages carry `id = i + 1`.
    pub id: usize,
    /// Team size `n`: a distance of `n` hops or more means no path.
    pub followers: usize,
    /// `o_i = (o_ix, o_iy)` in the leader's body frame, m (docs/method.md §7).
    pub offset: [f64; 2],
    /// Its tracking controller (docs/method.md §3).
    pub controller: Controller,
    /// The shunting filter parameters `A, B, D` (docs/method.md §4).
    pub shunting: Shunting,
    /// The diagonal of `Ξ_i`, all positive (docs/method.md §6, eq. 16).
    pub xi: [f64; 3],
    /// `α, β, ε` of the speed estimator (docs/method.md §6, eq. 18).
    pub speed: SpeedGains,
    /// How its reference heading and speed are chosen (docs/method.md §7).
    pub heading: HeadingRule,
    /// `(j, a_ij)`: 0-based neighbour index and link weight. Entries that are no
    /// link — `a_ij` not finite and positive (docs/method.md §5), `j = i`, or a repeated `j`
    /// — are ignored.
    pub neighbours: Vec<(usize, f64)>,
    /// `a_i0`: positive when it hears the leader, else 0.
    pub leader_weight: f64,
    /// Its body (docs/method.md §1.1): its command is expected to be held to its
    /// static limits.
    pub body: Body,
    /// Control period `P`, s, > 0.
    pub period: f64,
    /// A source unheard for longer than this is stale, s, > 0.
    pub timeout: f64,
    /// How it recovers from a cut (docs/method.md §15), if it does.
    pub recovery: Option<Recovery>,
}

/// What happened to a follower agent's inputs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AgentStats {
    /// Messages that decoded, whether kept or ignored.
    pub received: u64,
    /// Byte strings that did not decode, dropped.
    pub undecodable: u64,
    /// Fresh → stale transitions of its sources (neighbours and leader).
    pub stale_events: u64,
    /// Ticks at which it lost every path to the leader, s.
    pub path_lost_at: Vec<f64>,
    /// Ticks at which it found a path again, s.
    pub path_regained_at: Vec<f64>,
    /// Decoded messages it refused, by reason.
    pub refused: Refusals,
}

/// A follower's agent.
///
/// The agent owns only its local state: its estimate `(ξ_i, v̂_i)` of the leader,
/// its two shunting filter states, and the last message it heard from each
/// neighbour and (if it hears the leader) from the leader. Every control period
/// `P` it is handed its own sensed pose and computes, from what it heard:
///
/// 1. **Staleness.** A source (neighbour or leader) last heard more than
///    `timeout` ago, or never, is stale and drops out of every sum below until it
///    is heard again.
/// 2. **Extrapolation.** A fresh source's message of age `τ = now − stamp_j` is
///    brought to now along the arc of constant speed and turn rate its rate
///    describes: its pose moved by its rate turned half-way (`θ̇_j·τ/2`), its rate
///    turned by `θ̇_j·τ` (headings stay unwrapped; speeds are kept as sent).
/// 3. **Hops** to the leader: 0 if the leader is fresh, else `1 + min` over the
///    fresh neighbours' hops; `≥ n` (or none) means no path.
/// 4. **Estimator** (docs/method.md §6), over the fresh sources `F_i` only:
///    `e_i = Σ_{j∈F_i} a_ij (ξ_i − ξ_j) + a_i0 (ξ_i − ξ_0)` (eq. 15),
///    `ξ̇_i = (−Ξ_i e_i + Σ_{j∈F_i} a_ij ξ̇_j + a_i0 ξ̇_0) / (Σ_{j∈F_i} a_ij + a_i0)`
///    (eq. 16) with the rates the sources last sent — one Jacobi sweep of the
///    exact solve `(H ⊗ I₃)·ξ̇ = …` — and `v̂_i' = −α e_iv − β sgn_ε(e_iv)`
///    (eqs. 17–18). Without a path it predicts: `ξ̇_i = (v̂_i cos θ̂_i,
///    v̂_i sin θ̂_i, ω̂_i)` with the last `ω̂_i`, and `v̂_i' = 0`. With
///    recovery on (docs/method.md §15.3) it predicts for `hold` seconds after
///    its last tick with a path, then holds its estimate still with `v̂_i = 0`;
///    and with a path, its estimate moves at most the catch-up speed faster
///    than `|v̂_i|` (and turns at most `catch_up/‖o_i‖` faster than it hears).
/// 5. **Control** (docs/method.md §7, §3): its formation point from the estimate, its
///    tracking errors, and the command `(v, ω)` of its controller — all for the
///    middle of the period the command is held over (own pose, estimate and
///    filters predicted half a period ahead, the estimate by the exact step of
///    step 6) — with recovery on, through its rejoin point
///    ([`crate::control::rejoin`]). It returns its controller's command; its
///    body holds it to its limits (docs/method.md §1.1), and the command within
///    its static limits is what it predicts its own pose by.
/// 6. **Integration** over the period, exactly for the inputs frozen as last
///    heard (docs/method.md §9, [`FrozenInput::step`]): with a path,
///    `ξ_i(P) = along_arc(ξ_i, r̄_i, P) − (1 − e^{−Ξ_i P}) ⊙ (ξ_i − ξ̄_i)` and
///    `v̂_i − v̄_i` decaying by the closed-form solution of `ż = −α d_i z −
///    β sgn_ε(d_i z)` (`ξ̄_i`, `v̄_i`, `r̄_i` the weighted means of what it heard,
///    `d_i` their total weight); without one, `ξ_i` along the arc of its
///    predicted rate and `v̂_i` kept. Each shunting filter is stepped exactly for
///    its input held over the period: `s(P) = s∞ + (s − s∞)·exp(−(A + |u|)·P)`,
///    `s∞ = (B·max(u, 0) − D·max(−u, 0)) / (A + |u|)` (docs/method.md §4, eq. 26).
/// 7. **Publication** of `{id, seq, stamp, ξ_i, v̂_i, ξ̇_i, hops}` (the estimate
///    used at this tick, before the step).
///
/// No agent reads another's memory: everything it knows of the others arrives as
/// bytes through [`FollowerAgent::receive`].
#[derive(Debug, Clone, PartialEq)]
pub struct FollowerAgent {
    config: FollowerConfig,
    /// The `id` of its messages (`config.id + 1`; 0, which no agent accepts, if
    /// that does not fit a `u16`).
    wire_id: u16,
    /// `a_i0` if it hears the leader.
    leader_weight: Option<f64>,
    /// `(ξ_i, v̂_i)` for the next tick.
    estimate: LeaderEstimate,
    /// `(s_x, s_θ)` for the next tick.
    filter: FilterState,
    /// `(ξ_i, v̂_i)` and `(s_x, s_θ)` at the last tick (the ones it used).
    at_tick: (LeaderEstimate, FilterState),
    /// `ξ̇_i` of the last tick; its heading part is `ω̂_i`.
    rate: PoseRate,
    /// The command of the last tick within its body's static limits: the
    /// velocity it expects to have moved at since.
    command: Twist,
    seq: u32,
    neighbours: Vec<Neighbour>,
    leader: Source<LeaderMessage>,
    /// Its distance to the leader at the last tick.
    hops: u8,
    /// Its safety filter, if the team has one (boxed: an agent without one,
    /// streamed through at every tick, is the smaller for it).
    safety: Option<Box<SafetyStage>>,
    /// The flag of [`has_path`](Self::has_path).
    has_path: bool,
    /// Whether it has had a path since it started.
    acquired: bool,
    /// The time of its last tick with a path.
    last_path_at: Option<f64>,
    /// The time of its first tick.
    started_at: Option<f64>,
    stats: AgentStats,
}

impl FollowerAgent {
    /// An agent with its initial estimate `(ξ_i(0), v̂_i(0))` (docs/method.md §6); its
    /// filter states start at 0 (docs/method.md §4).
    pub fn new(config: FollowerConfig, estimate: LeaderEstimate) -> Self {
        let mut neighbours: Vec<Neighbour> = Vec::with_capacity(config.neighbours.len());
        for &(index, weight) in &config.neighbours {
            let link = weight.is_finite() && weight > 0.0 && index != config.id;
            if link && neighbours.iter().all(|n| n.index != index) {
                neighbours.push(Neighbour {
                    index,
                    weight,
                    source: Source::unheard(),
                });
            }
        }
        let a0 = config.leader_weight;
        Self {
            wire_id: Robot::Follower(config.id)
                .number()
                .and_then(|id| u16::try_from(id).ok())
                .unwrap_or(0),
            leader_weight: (a0.is_finite() && a0 > 0.0).then_some(a0),
            config,
            estimate,
            filter: FilterState::default(),
            at_tick: (estimate, FilterState::default()),
            rate: PoseRate::default(),
            command: Twist::default(),
            seq: 0,
            neighbours,
            leader: Source::unheard(),
            hops: NO_PATH,
            safety: None,
            has_path: true,
            acquired: false,
            last_path_at: None,
            started_at: None,
            stats: AgentStats::default(),
        }
    }

    /// The agent with the team's safety filter (docs/method.md §14) on its
    /// command: each tick then filters its controller's command against the
    /// robots it senses, and returns the filtered command.
    pub fn with_safety(mut self, filter: Option<SafetyFilter>) -> Self {
        self.safety = filter.map(|f| Box::new(SafetyStage::new(f)));
        self
    }

    /// Its safety stage, if it has one.
    pub fn safety(&self) -> Option<&SafetyStage> {
        self.safety.as_deref()
    }

    /// A received message: decoded, checked, and kept if it is the newest
    /// plausible one of its source (docs/method.md §16.1); undecodable bytes
    /// are counted (`undecodable`) and dropped.
    ///
    /// `now` is the local time of arrival, which staleness is measured from.
    /// A message is refused, and counted by its [`Refusal`] in `refused`, if
    /// it is not from one of the agent's sources — a follower message from a
    /// non-neighbour, a leader message when it does not hear the leader, or a
    /// kind of the plant interface ([`Refusal::WrongSender`]) — if its stamp
    /// is outside `[now − timeout, now]` ([`Refusal::Stale`],
    /// [`Refusal::Future`]), or if its `seq` is not newer than the last one
    /// kept of its source ([`Refusal::Replayed`]). Every decoded message is
    /// counted as received.
    pub fn receive(&mut self, bytes: &[u8], now: f64) {
        self.accept(&Message::decode(bytes), now);
    }

    /// [`receive`](Self::receive) of bytes already decoded: the simulated
    /// network decodes a published message once for all its receivers.
    pub fn accept(&mut self, decoded: &Result<Message, DecodeError>, now: f64) {
        let Ok(message) = decoded else {
            self.stats.undecodable += 1;
            return;
        };
        self.stats.received += 1;
        let taken = window(message.stamp(), now, self.config.timeout, 0.0).and_then(|()| {
            match *message {
                Message::Leader(m) if self.leader_weight.is_some() => self.leader.offer(m, now),
                Message::Follower(m) => {
                    let from = Robot::numbered(usize::from(m.id)).follower();
                    match self.neighbours.iter_mut().find(|n| Some(n.index) == from) {
                        Some(n) => n.source.offer(m, now),
                        None => Err(Refusal::WrongSender),
                    }
                }
                // The plant interface's kinds are not for agents to hear.
                _ => Err(Refusal::WrongSender),
            }
        });
        let _ = self.stats.refused.note(taken);
    }

    /// One control tick at `now` with its sensed pose; returns the command to
    /// hold until the next tick and writes its message into `out`.
    ///
    /// The steps, in order, are those listed on [`FollowerAgent`].
    /// Allocation-free in the steady state (only a path loss or regain records
    /// its time).
    ///
    /// At start-up, before anything has been heard, a follower predicts like one
    /// without a path, but it flags a loss only once it has had a path, or once
    /// `timeout` has passed since its first tick without one.
    pub fn tick(
        &mut self,
        now: f64,
        pose: Pose,
        surroundings: &[Pose],
        out: &mut Vec<u8>,
    ) -> Twist {
        let started_at = *self.started_at.get_or_insert(now);
        let timeout = self.config.timeout;

        // 1–2. Staleness and extrapolation.
        let mut stale_events = 0;
        for n in &mut self.neighbours {
            stale_events += u64::from(n.source.refresh(now, timeout));
        }
        if self.leader_weight.is_some() {
            stale_events += u64::from(self.leader.refresh(now, timeout));
        }
        self.stats.stale_events += stale_events;
        let leader = self.leader_weight.and_then(|a0| {
            self.leader
                .fresh_message()
                .map(|m| (a0, self.leader.pose, *m))
        });

        // 3. Hops and the path flag.
        let hops = self.hops_to_leader(leader.is_some());
        let path = hops != NO_PATH;
        let recovery = self.config.recovery;
        if path {
            self.last_path_at = Some(now);
        }
        self.acquired |= path;
        let has_path = path || (!self.acquired && now - started_at <= timeout);
        if has_path != self.has_path {
            let at = if has_path {
                &mut self.stats.path_regained_at
            } else {
                &mut self.stats.path_lost_at
            };
            at.push(now);
        }
        self.has_path = has_path;

        // 4. The estimator.
        let own = self.estimate;
        let held = recovery
            .zip(self.last_path_at)
            .is_some_and(|(r, at)| now - at >= r.hold);
        let motion = if path {
            let input = self.frozen_input(&own, leader);
            match recovery {
                Some(r) => Motion::Bounded(input, r.caps(self.config.offset)),
                None => Motion::Consensus(input),
            }
        } else if held {
            Motion::Hold
        } else {
            Motion::Prediction(kinematics(
                &own.pose,
                Twist {
                    v: own.speed,
                    omega: self.rate.theta,
                },
            ))
        };
        let rate = motion.rate(&own, &self.config);

        // 5. Reference (docs/method.md §7), errors and command (§3), for the middle of
        //    the period the command is held over: its own pose ahead by its last
        //    command, its estimate by its rate, half a period. This compensates
        //    the half-period lag of the zero-order hold, which otherwise
        //    destabilises the lightly damped heading loop at periods of 10 ms.
        let c = &self.config;
        let half = 0.5 * c.period;
        let pose_mid = along_arc(pose, kinematics(&pose, self.command), half);
        let estimate_mid = motion.advance(&own, c, half);
        let tracking = Tracking::follower(
            &pose_mid,
            Heading::of(pose_mid.theta),
            &EstimatedLeader::new(estimate_mid.pose, estimate_mid.speed, rate.pose.theta),
            c.offset,
            c.heading,
        );
        let tracking = match c.recovery {
            Some(_) => rejoin(tracking, &c.controller, c.period),
            None => tracking,
        };
        let filter_mid = tracking.advance_filters(&c.controller, &c.shunting, self.filter, half);
        let demand = tracking
            .command(&c.controller, filter_mid, &c.shunting)
            .twist;
        let demand = match &mut self.safety {
            Some(stage) => stage.apply(&pose, demand, &c.body, surroundings),
            None => demand,
        };
        let command = c.body.limit(demand);

        // 6. Its own states over one period.
        self.at_tick = (own, self.filter);
        let p = c.period;
        self.filter = tracking.advance_filters(&c.controller, &c.shunting, self.filter, p);
        self.estimate = motion.advance(&own, c, p);
        self.command = command;
        self.rate = rate.pose;
        self.hops = hops;

        // 7. Its message.
        self.seq = self.seq.wrapping_add(1);
        Message::Follower(FollowerMessage {
            id: self.wire_id,
            seq: self.seq,
            stamp: now,
            estimate: own,
            rate: rate.pose,
            hops,
        })
        .encode(out);
        demand
    }

    /// Tick step 3: 0 if it hears the leader freshly, else one more than the
    /// nearest fresh neighbour; [`NO_PATH`] if none has a path or the distance
    /// reaches the team size (a path in a team of `n` has at most `n − 1` links
    /// between a follower and the one that hears the leader, so a larger count
    /// is a stale loop).
    fn hops_to_leader(&self, hears_leader: bool) -> u8 {
        let hops = if hears_leader {
            0
        } else {
            self.neighbours
                .iter()
                .filter_map(|n| n.source.fresh_message())
                .map(|m| m.hops)
                .min()
                .map_or(NO_PATH, |h| h.saturating_add(1))
        };
        if usize::from(hops) >= self.config.followers.max(1) {
            NO_PATH
        } else {
            hops
        }
    }

    /// Tick step 4 with a path: the sums of eqs. 15–17 over the fresh sources,
    /// with the rates they last sent. `leader` is `(a_i0, ξ_0(now), message)`
    /// when the leader is fresh. With a path at least one source is fresh, so
    /// the total weight is positive.
    fn frozen_input(
        &self,
        own: &LeaderEstimate,
        leader: Option<(f64, Pose, LeaderMessage)>,
    ) -> FrozenInput {
        let fresh = || {
            self.neighbours.iter().filter_map(|n| {
                n.source
                    .fresh_message()
                    .map(|m| (n.weight, n.source.pose, n.source.rate, m))
            })
        };
        let e = pose_disagreement(
            &own.pose,
            fresh().map(|(w, p, _, _)| (w, p)),
            leader.map(|(w, p, _)| (w, p)),
        );
        let mut heard = PoseRate::default();
        let mut total = 0.0;
        let rates = fresh()
            .map(|(w, _, r, _)| (w, r))
            .chain(leader.map(|(w, _, _)| (w, self.leader.rate)));
        for (w, r) in rates {
            heard.x += w * r.x;
            heard.y += w * r.y;
            heard.theta += w * r.theta;
            total += w;
        }
        let ev = speed_disagreement(
            own.speed,
            fresh().map(|(w, _, _, m)| (w, m.estimate.speed)),
            leader.map(|(w, _, m)| (w, m.state.speed)),
        );
        FrozenInput {
            pose_disagreement: e,
            heard_rates: heard,
            speed_disagreement: ev,
            weight: total,
        }
    }

    /// `(ξ_i, v̂_i)` at the last tick: the estimate it used and published then
    /// (the initial estimate before the first tick). The state it has advanced
    /// to the next tick stays internal.
    pub fn estimate(&self) -> LeaderEstimate {
        self.at_tick.0
    }

    /// `(s_x, s_θ)` at the last tick: the filter states its command used (0
    /// before the first tick).
    pub fn filter(&self) -> FilterState {
        self.at_tick.1
    }

    /// What happened to its inputs so far.
    pub fn stats(&self) -> &AgentStats {
        &self.stats
    }

    /// False while it has lost every path to the leader (and predicts from its
    /// last estimate); true from the start until then.
    pub fn has_path(&self) -> bool {
        self.has_path
    }
}

/// How a follower's estimate moves over a period (tick steps 4 and 6).
#[derive(Debug, Clone, Copy)]
enum Motion {
    /// With a path: the exact step of the estimator, its inputs frozen.
    Consensus(FrozenInput),
    /// With a path and recovery on: the exact step, the estimate's motion
    /// bounded by the caps (docs/method.md §15.3).
    Bounded(FrozenInput, Caps),
    /// Without one: along the arc of this predicted rate
    /// `(v̂_i cos θ̂_i, v̂_i sin θ̂_i, ω̂_i)`, `v̂_i` kept.
    Prediction(PoseRate),
    /// Without one for longer than recovery's `hold`: the leader taken as
    /// stopped, the estimate still with `v̂_i = 0`.
    Hold,
}

impl Motion {
    /// `(ξ̇_i, v̂_i')` at the tick, from its estimate `own`: what it publishes
    /// (eqs. 16, 18), or the prediction with `v̂_i' = 0`.
    fn rate(&self, own: &LeaderEstimate, c: &FollowerConfig) -> LeaderEstimateRate {
        match self {
            Motion::Consensus(input) => input.rate(c.xi, &c.speed),
            Motion::Bounded(input, caps) => {
                let exact = input.rate(c.xi, &c.speed);
                LeaderEstimateRate {
                    pose: caps.bound(exact.pose, own.speed, input.mean_rate().theta, 1.0),
                    speed: exact.speed,
                }
            }
            Motion::Prediction(pose) => LeaderEstimateRate {
                pose: *pose,
                speed: 0.0,
            },
            Motion::Hold => LeaderEstimateRate::default(),
        }
    }

    /// The estimate `dt` after the tick, from `own`.
    fn advance(&self, own: &LeaderEstimate, c: &FollowerConfig, dt: f64) -> LeaderEstimate {
        match self {
            Motion::Consensus(input) => input.step(own, c.xi, &c.speed, dt),
            Motion::Bounded(input, caps) => {
                let exact = input.step(own, c.xi, &c.speed, dt);
                let (from, to) = (own.pose, exact.pose);
                let moved = PoseRate::new(to.x - from.x, to.y - from.y, to.theta - from.theta);
                let heard = input.mean_rate().theta;
                let moved = caps.bound(moved, own.speed, heard, dt);
                LeaderEstimate {
                    pose: Pose::new(from.x + moved.x, from.y + moved.y, from.theta + moved.theta),
                    speed: exact.speed,
                }
            }
            Motion::Prediction(rate) => LeaderEstimate {
                pose: along_arc(own.pose, *rate, dt),
                speed: own.speed,
            },
            Motion::Hold => LeaderEstimate {
                pose: own.pose,
                speed: 0.0,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::message::tests::bad_inputs;
    use super::super::source::is_newer;
    use super::*;
    use crate::control::formation_reference::follower_reference;
    use crate::control::tracking::Gains;
    use crate::control::tracking::TrackingError;
    use crate::estimation::estimator::LeaderState;
    use crate::model::arc::advanced;

    const P: f64 = 0.01;
    const XI: [f64; 3] = [1.0, 2.0, 0.5];

    fn config(id: usize, neighbours: Vec<(usize, f64)>, leader_weight: f64) -> FollowerConfig {
        FollowerConfig {
            id,
            followers: 3,
            offset: [-2.0, 2.0],
            controller: Controller::Bioinspired(Gains {
                k1: 2.0,
                k2: 3.0,
                k3: 5.0,
            }),
            shunting: Shunting::default(),
            xi: XI,
            speed: SpeedGains {
                alpha: 2.0,
                beta: 1.0,
                sign_width: 0.5,
            },
            heading: HeadingRule::Leader,
            neighbours,
            leader_weight,
            body: Body::UNICYCLE,
            period: P,
            timeout: 0.05,
            recovery: None,
        }
    }

    fn estimate(x: f64, y: f64, theta: f64, speed: f64) -> LeaderEstimate {
        LeaderEstimate {
            pose: Pose::new(x, y, theta),
            speed,
        }
    }

    fn bytes(m: Message) -> Vec<u8> {
        let mut out = Vec::new();
        m.encode(&mut out);
        out
    }

    fn leader_bytes(seq: u32, stamp: f64, state: LeaderState) -> Vec<u8> {
        bytes(Message::Leader(LeaderMessage { seq, stamp, state }))
    }

    /// A message of neighbour `index` (0-based) with a static estimate.
    fn neighbour_bytes(index: u16, seq: u32, stamp: f64, est: LeaderEstimate, hops: u8) -> Vec<u8> {
        bytes(Message::Follower(FollowerMessage {
            id: index + 1,
            seq,
            stamp,
            estimate: est,
            rate: PoseRate::default(),
            hops,
        }))
    }

    fn decode_follower(out: &[u8]) -> FollowerMessage {
        match Message::decode(out) {
            Ok(Message::Follower(m)) => m,
            other => panic!("{other:?}"),
        }
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    /// `r` with its velocity `(ẋ, ẏ)` rotated by `angle` (its turn rate kept).
    fn rotated(r: PoseRate, angle: f64) -> PoseRate {
        let (s, c) = angle.sin_cos();
        PoseRate::new(c * r.x - s * r.y, s * r.x + c * r.y, r.theta)
    }

    /// The arc step, written out: the position advanced by `dt` times the
    /// velocity rotated by half the turn over `dt`, `dt·θ̇/2`, the heading by
    /// `dt·θ̇`. The same operations in the same order as the agent's, so equal
    /// bit for bit when it is right.
    fn arc_step(p: Pose, r: PoseRate, dt: f64) -> Pose {
        let chord = rotated(r, r.theta * (0.5 * dt));
        Pose::new(
            p.x + dt * chord.x,
            p.y + dt * chord.y,
            p.theta + dt * r.theta,
        )
    }

    /// `held`, written out: the turn rate clamped to `±0.5 / period`.
    fn held_by_hand(t: Twist, period: f64) -> Twist {
        let limit = 0.5 / period;
        Twist {
            v: t.v,
            omega: t.omega.clamp(-limit, limit),
        }
    }

    /// An agent that has heard a leader and a neighbour and ticked a few times.
    fn busy_agent() -> FollowerAgent {
        let mut a =
            FollowerAgent::new(config(1, vec![(0, 1.0)], 1.0), estimate(1.0, 2.0, 0.3, 0.5));
        let state = LeaderState::new(Pose::new(0.0, 0.0, 0.1), Twist { v: 1.0, omega: 0.2 });
        let mut out = Vec::new();
        for k in 0..5u32 {
            let t = f64::from(k) * P;
            a.receive(&leader_bytes(k + 1, t, state), t);
            a.receive(
                &neighbour_bytes(0, k + 1, t, estimate(3.0, 1.0, 0.0, 1.0), 0),
                t,
            );
            a.tick(t, Pose::new(-1.0, 1.0, 0.0), &[], &mut out);
        }
        a
    }

    #[test]
    fn undecodable_bytes_are_counted_and_change_nothing() {
        let mut agent = busy_agent();
        let reference = agent.clone();
        let cases = bad_inputs();
        for (k, (b, _)) in cases.iter().enumerate() {
            let mut expected = agent.clone();
            expected.stats.undecodable += 1;
            agent.receive(b, 0.05 + 1e-3 * k as f64);
            assert_eq!(agent, expected, "case {k}: {b:?}");
        }
        assert_eq!(agent.stats().undecodable, cases.len() as u64);
        assert_eq!(agent.stats().received, reference.stats().received);
        // Its next tick is the one it would have had without the garbage.
        let mut clean = reference;
        let (mut out_a, mut out_b) = (Vec::new(), Vec::new());
        let pose = Pose::new(-1.0, 1.0, 0.0);
        assert_eq!(
            agent.tick(0.05, pose, &[], &mut out_a),
            clean.tick(0.05, pose, &[], &mut out_b)
        );
        assert_eq!(out_a, out_b);
    }

    #[test]
    fn plant_interface_messages_are_received_and_refused() {
        use super::super::message::tests::{command_message, pose_message};
        let mut agent = busy_agent();
        let mut expected = agent.clone();
        let mut bytes = Vec::new();
        for (k, m) in [
            Message::Pose(pose_message()),
            Message::Command(command_message()),
            Message::End { stamp: 0.01 },
        ]
        .into_iter()
        .enumerate()
        {
            m.encode(&mut bytes);
            agent.receive(&bytes, 0.04 + 1e-3 * k as f64);
        }
        expected.stats.received += 3;
        // The pose (stamped 0.3 s) and the command (10 s) are ahead of the
        // agent's clock; the end is not a kind agents send.
        expected.stats.refused.future = 2;
        expected.stats.refused.wrong_sender = 1;
        assert_eq!(agent, expected);
    }

    #[test]
    fn messages_from_strangers_and_old_messages_are_ignored() {
        // Follower 2 (index 1) with neighbour index 0; it does not hear the leader.
        let mut agent =
            FollowerAgent::new(config(1, vec![(0, 1.0)], 0.0), estimate(0.0, 0.0, 0.0, 0.0));
        let est = estimate(1.0, 1.0, 0.0, 0.0);
        agent.receive(&neighbour_bytes(0, 10, 0.0, est, 0), 0.0);
        let kept = agent.neighbours[0].source.last;
        assert!(kept.is_some());
        let ignored = [
            (neighbour_bytes(2, 11, 0.0, est, 0), Refusal::WrongSender), // follower 3: not a neighbour
            (neighbour_bytes(1, 11, 0.0, est, 0), Refusal::WrongSender), // itself
            (neighbour_bytes(0, 10, 0.0, est, 1), Refusal::Replayed),    // same seq
            (neighbour_bytes(0, 9, 0.0, est, 1), Refusal::Replayed),     // older
            (
                leader_bytes(1, 0.0, LeaderState::default()),
                Refusal::WrongSender,
            ), // it does not hear the leader
            (neighbour_bytes(0, 12, 0.02, est, 1), Refusal::Future),     // after its clock
            (neighbour_bytes(0, 12, -0.05, est, 1), Refusal::Stale), // older than the timeout, 0.05 s
        ];
        for (k, (b, why)) in ignored.iter().enumerate() {
            let mut expected = agent.clone();
            expected.stats.received += 1;
            expected.stats.refused.count(*why);
            agent.receive(b, 0.01);
            assert_eq!(agent, expected, "message {k}");
        }
        // A newer one is kept, and so is one past a wrap of the counter.
        agent.receive(&neighbour_bytes(0, 11, 0.0, est, 2), 0.02);
        assert_eq!(
            agent.neighbours[0].source.last.map(|(m, at)| (m.seq, at)),
            Some((11, 0.02))
        );
        assert!(is_newer(3, u32::MAX - 2) && !is_newer(u32::MAX - 2, 3));
    }

    /// With only a static leader: `e = a_i0 (ξ − ξ_0)`, `ξ̇ = −Ξ (ξ − ξ_0)`, and
    /// the leader's rate is 0, so the exact step closes each component of the
    /// gap by `e^{−ξ_c P}` a period, `d_k = e^{−ξ_c P k} d_0`, whatever its
    /// heading (no spiral). Explicit Euler, `(1 − ξ_c P)^k`, is visibly off.
    #[test]
    fn a_static_leader_is_approached_exponentially() {
        let leader = LeaderState::new(Pose::new(1.0, -2.0, 0.5), Twist::default());
        assert_eq!(leader.rate, PoseRate::default());
        for start in [estimate(4.0, 3.0, 0.5, 1.0), estimate(4.0, 3.0, 2.0, 1.0)] {
            let mut cfg = config(0, vec![], 0.7);
            cfg.followers = 1;
            let mut agent = FollowerAgent::new(cfg, start);
            let d0 = start.pose.difference(&leader.pose);
            let turning = d0.theta != 0.0;
            let mut off_euler = 0;
            let mut out = Vec::new();
            for k in 0..2000u32 {
                let t = f64::from(k) * P;
                agent.receive(&leader_bytes(k + 1, t, leader), t);
                agent.tick(t, Pose::new(0.0, 0.0, 0.0), &[], &mut out);
                let m = decode_follower(&out);
                assert_eq!((m.hops, m.estimate), (0, agent.estimate()));
                let d = agent.estimate().pose.difference(&leader.pose);
                let n = f64::from(k);
                let exact = [d0.x, d0.y, d0.theta]
                    .into_iter()
                    .zip(XI)
                    .map(|(d0, xi)| (-xi * P * n).exp() * d0)
                    .collect::<Vec<_>>();
                let euler = [d0.x, d0.y, d0.theta]
                    .into_iter()
                    .zip(XI)
                    .map(|(d0, xi)| (1.0 - xi * P).powf(n) * d0)
                    .collect::<Vec<_>>();
                assert!(
                    close(d.x, exact[0], 1e-12)
                        && close(d.y, exact[1], 1e-12)
                        && close(d.theta, exact[2], 1e-12),
                    "tick {k}: {d:?} vs {exact:?}"
                );
                off_euler += usize::from((d.x - euler[0]).abs() > 1e-6);
                // The rate it published is the law's at the estimate it used.
                let r = PoseRate::new(-XI[0] * d.x, -XI[1] * d.y, -XI[2] * d.theta);
                assert!(
                    close(m.rate.x, r.x, 1e-12)
                        && close(m.rate.y, r.y, 1e-12)
                        && close(m.rate.theta, r.theta, 1e-12),
                    "tick {k}: {:?} vs {r:?}",
                    m.rate
                );
                if !turning {
                    assert_eq!((d.theta, m.rate.theta), (0.0, 0.0), "tick {k}");
                }
            }
            assert!(off_euler > 100, "{off_euler}");
            let d = agent.estimate().pose.difference(&leader.pose);
            assert!(
                d.x.abs() < 1e-8 && d.y.abs() < 1e-12 && d.theta.abs() < 1e-4,
                "{d:?}"
            );
            assert!(agent.has_path() && agent.stats().path_lost_at.is_empty());
        }
    }

    /// A leader on a straight line at constant speed.
    fn straight_leader(t: f64) -> LeaderState {
        let (v, th): (f64, f64) = (1.5, 0.4);
        let pose = Pose::new(2.0 + v * t * th.cos(), -1.0 + v * t * th.sin(), th);
        LeaderState::new(pose, Twist { v, omega: 0.0 })
    }

    #[test]
    fn the_second_follower_of_a_path_learns_the_leader_from_the_first() {
        let mut f1 = FollowerAgent::new(
            config(0, vec![(1, 1.0)], 1.0),
            estimate(1.0, -0.99, 1.0, 0.0),
        );
        let mut f2 = FollowerAgent::new(
            config(1, vec![(0, 1.0)], 0.0),
            estimate(-4.0, 3.0, -1.0, 3.0),
        );
        let (mut out1, mut out2) = (Vec::new(), Vec::new());
        let pose = Pose::new(0.0, 0.0, 0.0);
        let ticks = 4000u32;
        for k in 0..ticks {
            let t = f64::from(k) * P;
            // What each heard since the last tick: the leader's broadcast (f1
            // only) and the other's message of the previous tick.
            f1.receive(&leader_bytes(k + 1, t, straight_leader(t)), t);
            if k > 0 {
                f1.receive(&out2, t);
                f2.receive(&out1, t);
            }
            f1.tick(t, pose, &[], &mut out1);
            f2.tick(t, pose, &[], &mut out2);
            if k > 2 {
                assert_eq!(
                    (decode_follower(&out1).hops, decode_follower(&out2).hops),
                    (0, 1)
                );
            }
        }
        let truth = straight_leader(f64::from(ticks - 1) * P);
        for f in [&f1, &f2] {
            let e = f.estimate();
            let d = e.pose.difference(&truth.pose);
            assert!(
                d.x.abs() < 1e-6 && d.y.abs() < 1e-6 && d.theta.abs() < 1e-6,
                "{d:?}"
            );
            assert!(close(e.speed, truth.speed, 1e-6), "{}", e.speed);
            assert!(f.has_path() && f.stats().stale_events == 0);
        }
        // Follower 2 started far off: it did learn.
        assert!(f2.stats().received == u64::from(ticks - 1));
    }

    /// Follower index 1 hears a static leader and a neighbour with a static
    /// estimate elsewhere; while the neighbour is fresh the step is the two-source
    /// law, while it is stale the leader-only law.
    #[test]
    fn a_silent_neighbour_goes_stale_once_and_drops_out_until_heard_again() {
        let start = estimate(5.0, -3.0, 1.0, 0.0);
        let mut agent = FollowerAgent::new(config(1, vec![(0, 1.0)], 1.0), start);
        let leader = LeaderState::new(Pose::new(0.0, 0.0, 0.0), Twist::default());
        let far = estimate(10.0, 10.0, 0.5, 0.0);
        let mut out = Vec::new();
        // Neighbour heard in [0, 1) and [2, 3), silent in [1, 2) and from 3 on.
        let speaks = |t: f64| t < 1.0 - 1e-9 || (t > 2.0 - 1e-9 && t < 3.0 - 1e-9);
        let (mut two_source_steps, mut leader_only_steps) = (0, 0);
        // The last tick's message, and whether the neighbour was fresh then.
        let mut previous: Option<(FollowerMessage, bool)> = None;
        let mut off_euler = 0;
        for k in 0..400u32 {
            let t = f64::from(k) * P;
            agent.receive(&leader_bytes(k + 1, t, leader), t);
            if speaks(t) {
                agent.receive(&neighbour_bytes(0, k + 1, t, far, 0), t);
            }
            agent.tick(t, Pose::new(0.0, 0.0, 0.0), &[], &mut out);
            let m = decode_follower(&out);
            let fresh = agent.neighbours[0].source.fresh;
            // The rate each law gives at the estimate it used.
            let own = m.estimate.pose;
            let (dl, dn) = (own.difference(&leader.pose), own.difference(&far.pose));
            let two = [dl.x + dn.x, dl.y + dn.y, dl.theta + dn.theta];
            let one = [dl.x, dl.y, dl.theta];
            let rate = [m.rate.x, m.rate.y, m.rate.theta];
            let law =
                |e: [f64; 3], w: f64| (0..3).all(|c| close(rate[c], -XI[c] * e[c] / w, 1e-12));
            // And the estimate moved by the exact step from the last tick's:
            // every source is static (rate 0), so each component of the gap to
            // their mean, `e_c/d`, closed by `1 − e^{−ξ_c P}` — not the Euler step
            // along the last rate.
            if let Some((p, was_fresh)) = previous.replace((m, fresh)) {
                let before = p.estimate.pose;
                let (dl, dn) = (
                    before.difference(&leader.pose),
                    before.difference(&far.pose),
                );
                let (e, d) = if was_fresh {
                    ([dl.x + dn.x, dl.y + dn.y, dl.theta + dn.theta], 2.0)
                } else {
                    ([dl.x, dl.y, dl.theta], 1.0)
                };
                let want: Vec<f64> = [before.x, before.y, before.theta]
                    .into_iter()
                    .enumerate()
                    .map(|(c, b)| b - (1.0 - (-XI[c] * P).exp()) * e[c] / d)
                    .collect();
                assert!(
                    close(own.x, want[0], 1e-12)
                        && close(own.y, want[1], 1e-12)
                        && close(own.theta, want[2], 1e-12),
                    "t = {t}: {own:?} vs {want:?}"
                );
                let euler = advanced(before, p.rate, P);
                off_euler += usize::from(own.distance(&euler) > 1e-9);
            }
            if fresh {
                assert!(
                    law(two, 2.0) && !law(one, 1.0),
                    "t = {t}: not the two-source law"
                );
                two_source_steps += 1;
            } else {
                assert!(
                    law(one, 1.0) && !law(two, 2.0),
                    "t = {t}: not the leader-only law"
                );
                leader_only_steps += 1;
            }
            // Stale after `timeout` (0.05) of silence, fresh as soon as heard.
            let silent_for = |since: f64| t - since;
            let expect_stale = (t > 1.0 && silent_for(0.99) > 0.05 + 1e-9 && t < 2.0 - 1e-9)
                || (t > 3.0 && silent_for(2.99) > 0.05 + 1e-9);
            let expect_fresh = speaks(t)
                || (t > 1.0 - 1e-9 && silent_for(0.99) < 0.05 - 1e-9 && t < 2.0)
                || (t > 3.0 - 1e-9 && silent_for(2.99) < 0.05 - 1e-9);
            if expect_stale || expect_fresh {
                assert_eq!(fresh, expect_fresh, "t = {t}");
            }
            let events = agent.stats().stale_events;
            let expect_events = if t < 1.03 {
                0
            } else if t < 1.07 {
                events
            } else if t < 3.03 {
                1
            } else if t < 3.07 {
                events
            } else {
                2
            };
            assert_eq!(events, expect_events, "t = {t}");
            assert!(agent.has_path());
        }
        assert_eq!(agent.stats().stale_events, 2);
        assert!(two_source_steps > 190 && leader_only_steps > 190);
        assert!(off_euler > 390, "{off_euler}");
    }

    /// A leader turning on a circle, as a neighbour's converged estimate.
    fn circling(t: f64) -> (LeaderEstimate, PoseRate) {
        let (v, w, th0): (f64, f64, f64) = (2.0, 0.2, 0.3);
        let th = th0 + w * t;
        let pose = Pose::new(
            v / w * (th.sin() - th0.sin()),
            -v / w * (th.cos() - th0.cos()),
            th,
        );
        (
            LeaderEstimate { pose, speed: v },
            kinematics(&pose, Twist { v, omega: w }),
        )
    }

    /// Cut off at 10 s for 2 s: while the silent neighbour is still fresh its
    /// pose is extrapolated along its arc and its velocity turned by its turn
    /// rate times the age; once it is stale the follower flags itself and dead
    /// reckons at the last `v̂`, `ω̂`. Each arc step of constant `v̂`, `ω̂` is a
    /// chord of length `v̂P` and central angle `ω̂P`, so the dead-reckoned
    /// estimates lie exactly on the circle of radius `v̂P / (2 sin(ω̂P/2))`
    /// (the true `v̂/ω̂` to a relative `(ω̂P)²/24`).
    #[test]
    fn cut_off_it_flags_itself_dead_reckons_and_recovers() {
        let mut cfg = config(1, vec![(0, 1.0)], 0.0);
        cfg.followers = 2;
        let mut agent = FollowerAgent::new(cfg, estimate(1.0, 1.0, 0.3, 0.0));
        let mut out = Vec::new();
        let pose = Pose::new(0.0, 0.0, 0.0);
        let send = |agent: &mut FollowerAgent, k: u32, t: f64| {
            let (estimate, rate) = circling(t);
            let m = FollowerMessage {
                id: 1,
                seq: k + 1,
                stamp: t,
                estimate,
                rate,
                hops: 0,
            };
            agent.receive(&bytes(Message::Follower(m)), t);
        };
        let mut lost_ticks = 0;
        let mut extrapolated_ticks = 0;
        let mut previous: Option<FollowerMessage> = None;
        // With a path at the last tick, the neighbour's pose and rate then.
        let mut source_then: Option<(Pose, PoseRate)> = None;
        // The first dead-reckoned message and the number of ticks since.
        let mut reckoning: Option<(FollowerMessage, u32)> = None;
        for k in 0..1400u32 {
            let t = f64::from(k) * P;
            let heard = !(10.0 - 1e-9..=12.0 - 1e-9).contains(&t);
            if heard {
                send(&mut agent, k, t);
            }
            agent.tick(t, pose, &[], &mut out);
            let m = decode_follower(&out);
            assert_eq!(m.estimate, agent.estimate());
            // Every tick moves the estimate by the exact step from the last: with
            // a path, along the arc of the neighbour's extrapolated rate (its
            // only source, of weight 1) with each component of the gap to it
            // closed by `1 − e^{−ξ_c P}`; without one, one arc step of the
            // predicted rate.
            if let Some(p) = &previous {
                let before = p.estimate.pose;
                let moved = match source_then {
                    Some((pose, rate)) => {
                        let z = before.difference(&pose);
                        let a = arc_step(before, rate, P);
                        let closed = |c: usize, z: f64| (1.0 - (-XI[c] * P).exp()) * z;
                        Pose::new(
                            a.x - closed(0, z.x),
                            a.y - closed(1, z.y),
                            a.theta - closed(2, z.theta),
                        )
                    }
                    None => arc_step(before, p.rate, P),
                };
                let e = m.estimate.pose;
                assert!(
                    close(e.x, moved.x, 1e-12) && close(e.y, moved.y, 1e-12),
                    "t = {t}: {e:?} vs {moved:?}"
                );
                assert!(close(e.theta, moved.theta, 1e-12));
            }
            // What it makes of the silent neighbour while it is fresh: its last
            // message moved along the arc and its velocity turned, for the age
            // of the message; on the circle the rate is exact and the pose within
            // `v·age·(ω·age)²/24` (< 5e-7 for an age up to 0.05 s).
            let source = &agent.neighbours[0].source;
            if !heard && source.fresh {
                let (sent, _) = source.last.unwrap();
                let age = t - sent.stamp;
                assert!(age > 0.0 && age < 0.05 + 1e-9, "t = {t}: age {age}");
                let want = arc_step(sent.estimate.pose, sent.rate, age);
                let (p, r) = (source.pose, source.rate);
                assert!(
                    close(p.x, want.x, 1e-12)
                        && close(p.y, want.y, 1e-12)
                        && close(p.theta, want.theta, 1e-12),
                    "t = {t}: {p:?} vs {want:?}"
                );
                let turned = rotated(sent.rate, sent.rate.theta * age);
                assert!(
                    close(r.x, turned.x, 1e-12)
                        && close(r.y, turned.y, 1e-12)
                        && r.theta == sent.rate.theta,
                    "t = {t}: {r:?} vs {turned:?}"
                );
                let (truth, truth_rate) = circling(t);
                assert!(p.distance(&truth.pose) < 5e-7 && close(p.theta, truth.pose.theta, 1e-12));
                assert!(
                    close(r.x, truth_rate.x, 1e-12) && close(r.y, truth_rate.y, 1e-12),
                    "t = {t}: {r:?} vs {truth_rate:?}"
                );
                extrapolated_ticks += 1;
            }
            if t < 10.0 - 1e-9 {
                assert!(agent.has_path() && m.hops == 1, "t = {t}");
            } else if t > 10.0 + 0.05 + 1e-9 && t < 12.0 - 1e-9 {
                assert!(!agent.has_path() && m.hops == NO_PATH, "t = {t}");
                // Dead reckoning: v̂ along θ̂, turning at the last ω̂, v̂ fixed.
                let p = previous.unwrap_or(m);
                let want = kinematics(
                    &m.estimate.pose,
                    Twist {
                        v: m.estimate.speed,
                        omega: p.rate.theta,
                    },
                );
                assert_eq!(m.rate, want);
                if p.hops == NO_PATH {
                    assert_eq!(m.estimate.speed, p.estimate.speed);
                }
                lost_ticks += 1;
            }
            if t > 12.0 - 1e-9 {
                assert!(agent.has_path() && m.hops == 1, "t = {t}");
            }
            // From its first dead-reckoned tick on, the estimate is on the circle
            // of the chords.
            if m.hops == NO_PATH {
                let (a, j) = reckoning.get_or_insert((m, 0));
                let (v, w) = (a.estimate.speed, a.rate.theta);
                let theta = a.estimate.pose.theta + f64::from(*j) * (w * P);
                let radius = v * P / (2.0 * (0.5 * w * P).sin());
                let start = a.estimate.pose;
                let on_chords = Pose::new(
                    start.x + radius * (theta.sin() - start.theta.sin()),
                    start.y - radius * (theta.cos() - start.theta.cos()),
                    theta,
                );
                let e = m.estimate.pose;
                assert!(
                    close(e.x, on_chords.x, 1e-10)
                        && close(e.y, on_chords.y, 1e-10)
                        && close(e.theta, theta, 1e-10),
                    "t = {t}: {e:?} vs {on_chords:?}"
                );
                assert_eq!(m.estimate.speed, v);
                // Within `j·vP·(ωP)²/24` of the exact circle of radius v/ω.
                let exact = Pose::new(
                    start.x + v / w * (theta.sin() - start.theta.sin()),
                    start.y - v / w * (theta.cos() - start.theta.cos()),
                    theta,
                );
                let bound = f64::from(*j) * v * P * (w * P).powi(2) / 24.0;
                assert!(e.distance(&exact) <= 1.001 * bound + 1e-10, "t = {t}");
                *j += 1;
            } else {
                assert!(reckoning.is_none() || t > 12.0 - 1e-9, "t = {t}");
            }
            let source = &agent.neighbours[0].source;
            source_then = (m.hops != NO_PATH).then_some((source.pose, source.rate));
            previous = Some(m);
        }
        assert!(lost_ticks > 190);
        assert!(
            (4..=5).contains(&extrapolated_ticks),
            "{extrapolated_ticks}"
        );
        let (a, j) = reckoning.unwrap();
        assert!(j > 190 && close(a.estimate.speed, 2.0, 1e-3) && close(a.rate.theta, 0.2, 1e-3));
        let s = agent.stats();
        assert_eq!(s.path_lost_at.len(), 1, "{s:?}");
        let lost = s.path_lost_at[0];
        assert!(lost > 10.04 - 1e-9 && lost < 10.05 + 1e-9, "lost at {lost}");
        assert_eq!(s.path_regained_at.len(), 1);
        assert!(close(s.path_regained_at[0], 12.0, 1e-9));
        assert_eq!(s.stale_events, 1);
        // Before the loss it had learnt the circling leader: the prediction moves
        // at v = 2 turning at ω = 0.2.
        assert!(close(agent.rate.theta, 0.2, 1e-3) && close(agent.estimate().speed, 2.0, 1e-3));
    }

    #[test]
    fn it_does_not_flag_a_loss_while_starting_up() {
        let mut agent =
            FollowerAgent::new(config(2, vec![(1, 1.0)], 0.0), estimate(0.0, 0.0, 0.0, 1.0));
        let mut out = Vec::new();
        let pose = Pose::new(0.0, 0.0, 0.0);
        // Nothing heard for the first 0.05 s (= timeout): predicting, not flagged.
        for k in 0..=5u32 {
            agent.tick(f64::from(k) * P, pose, &[], &mut out);
            assert!(agent.has_path());
            assert_eq!(decode_follower(&out).hops, NO_PATH);
        }
        // Still nothing: flagged.
        agent.tick(0.06, pose, &[], &mut out);
        assert!(!agent.has_path());
        assert_eq!(agent.stats().path_lost_at, vec![0.06]);
        assert_eq!(agent.stats().stale_events, 0);
    }

    /// The command is the controller's for the errors in the middle of the
    /// period it is held over (its own pose ahead by the command held since the
    /// last tick, the estimate by its rate, half a period), with the filters
    /// advanced half a period by those errors, its turn rate limited by `held`;
    /// the filters then advance a whole period with the same errors.
    #[test]
    fn the_command_is_the_controllers_for_the_same_errors() {
        for (controller, heading) in [
            (
                Controller::Bioinspired(Gains {
                    k1: 2.0,
                    k2: 3.0,
                    k3: 5.0,
                }),
                HeadingRule::Path,
            ),
            (
                Controller::Backstepping(Gains {
                    k1: 0.5,
                    k2: 1.6,
                    k3: 2.0,
                }),
                HeadingRule::Leader,
            ),
        ] {
            let mut cfg = config(0, vec![(1, 1.0)], 1.0);
            cfg.controller = controller;
            cfg.heading = heading;
            let shunting = cfg.shunting;
            let offset = cfg.offset;
            let gains = cfg.speed;
            // Its speed estimate starts within the sign's boundary layer of the
            // mean of the speeds it hears, 2.45 (`|v̂ − 2.45| ≤ ε/d = 0.25`), and
            // stays there.
            let mut agent = FollowerAgent::new(cfg, estimate(1.0, -0.99, 1.0, 2.4));
            let mut out = Vec::new();
            let mut previous: Option<(FilterState, TrackingError)> = None;
            // The command held since the last tick (none before the first).
            let mut last = Twist::default();
            let half = 0.5 * P;
            // The filters a half or whole period on, by hand.
            let step = |f: FilterState, e: &TrackingError, dt: f64| match controller {
                Controller::Bioinspired(g) => FilterState {
                    x: shunting.step(f.x, g.k1 * e.x, dt),
                    theta: shunting.step(f.theta, g.k2 * e.theta, dt),
                },
                _ => f,
            };
            for k in 0..300u32 {
                let t = f64::from(k) * P;
                let state = LeaderState::new(
                    Pose::new(2.0 + t, 2.5, 0.6 + 0.3 * t),
                    Twist { v: 2.9, omega: 0.3 },
                );
                agent.receive(&leader_bytes(k + 1, t, state), t);
                agent.receive(
                    &neighbour_bytes(1, k + 1, t, estimate(3.0, 2.0, 0.5, 2.0), 1),
                    t,
                );
                let pose = Pose::new(0.5 * t, -0.2 * t, 0.1 + 0.2 * t);
                let twist = agent.tick(t, pose, &[], &mut out);
                let filter = agent.filter();
                // The direct computation, from what it published, its sources
                // (the neighbour's static estimate and the leader's broadcast of
                // this instant, both of weight 1: d = 2) and the exact step of
                // docs/method.md §9 over half a period, written out in the
                // agent's order of operations. The pose: along the arc of the
                // mean rate heard (the leader's over 2) with each component of
                // the gap to the mean pose, e/2, closed by 1 − e^{−ξ_c P/2}.
                let m = decode_follower(&out);
                let neighbour = estimate(3.0, 2.0, 0.5, 2.0).pose;
                let (dn, dl) = (
                    m.estimate.pose.difference(&neighbour),
                    m.estimate.pose.difference(&state.pose),
                );
                let e = [dn.x + dl.x, dn.y + dl.y, dn.theta + dl.theta];
                let mean_rate = PoseRate::new(
                    state.rate.x / 2.0,
                    state.rate.y / 2.0,
                    state.rate.theta / 2.0,
                );
                let moved = arc_step(m.estimate.pose, mean_rate, half);
                let closed = |c: usize| -(-XI[c] * half).exp_m1() * (e[c] / 2.0);
                let estimate_mid = Pose::new(
                    moved.x - closed(0),
                    moved.y - closed(1),
                    moved.theta - closed(2),
                );
                // The speed (eqs. 17–18) against the neighbour's 2.0 and the
                // leader's 2.9: z = e_v/d inside the layer decays at
                // α d + β d/ε = 4 + 4 = 8 per second.
                let ev = (m.estimate.speed - 2.0) + (m.estimate.speed - 2.9);
                let z = ev / 2.0;
                let layer_rate = gains.alpha * 2.0 + gains.beta / (gains.sign_width / 2.0);
                assert_eq!(layer_rate, 8.0);
                assert!(z.abs() <= gains.sign_width / 2.0, "t = {t}: {z}");
                let speed_mid =
                    m.estimate.speed + (z.signum() * z.abs() * (-layer_rate * half).exp() - z);
                let pose_mid = arc_step(pose, kinematics(&pose, last), half);
                let r = follower_reference(
                    &EstimatedLeader::new(estimate_mid, speed_mid, m.rate.theta),
                    offset,
                    heading,
                );
                let error = TrackingError::between(&pose_mid, &r.pose);
                let direct = held_by_hand(
                    controller
                        .control(&error, r.twist, step(filter, &error, half), &shunting)
                        .twist,
                    P,
                );
                assert!(
                    close(twist.v, direct.v, 1e-12) && close(twist.omega, direct.omega, 1e-12),
                    "t = {t}: {twist:?} vs {direct:?}"
                );
                // Bit for bit with the heading vector the reference carries, as
                // the continuous-time closed loop computes it.
                let same = TrackingError::in_frame(
                    &pose_mid,
                    Heading::of(pose_mid.theta),
                    &r.pose,
                    r.heading,
                );
                let mid = step(filter, &same, half);
                assert_eq!(
                    twist,
                    held_by_hand(controller.control(&same, r.twist, mid, &shunting).twist, P),
                    "t = {t}"
                );
                // The filters advanced exactly over the last period for the
                // mid-period errors of the last tick.
                match (controller, previous) {
                    (Controller::Bioinspired(_), Some((f, e))) => {
                        assert_eq!(filter, step(f, &e, P), "t = {t}");
                    }
                    _ => assert_eq!(filter, FilterState::default()),
                }
                previous = Some((filter, same));
                last = twist;
            }
            if let (Controller::Bioinspired(_), Some((f, _))) = (controller, previous) {
                assert!(f.x != 0.0 && f.theta != 0.0);
            }
        }
    }

    /// No hidden clamp: a heading error of ±1 rad with `k2 = 10⁴` asks for
    /// about ∓10⁴ rad/s (the cross-track term adds at most `k3·v*·|ỹ| ≈ 3`), and
    /// the tick returns it, whatever the body: the body holds it to its limits.
    #[test]
    fn a_tick_returns_its_controllers_command() {
        let mut cfg = config(0, vec![], 1.0);
        cfg.followers = 1;
        cfg.controller = Controller::Backstepping(Gains {
            k1: 1.0,
            k2: 1e4,
            k3: 1.0,
        });
        let capped = FollowerConfig {
            body: Body {
                max_turn_rate: Some(50.0),
                ..Body::UNICYCLE
            },
            ..cfg.clone()
        };
        let leader = LeaderState::new(Pose::new(0.0, 0.0, 0.0), Twist { v: 1.0, omega: 0.0 });
        for (theta, want) in [(1.0, -1e4), (-1.0, 1e4)] {
            let tick = |cfg: &FollowerConfig| {
                let mut agent = FollowerAgent::new(cfg.clone(), estimate(0.0, 0.0, 0.0, 1.0));
                let mut out = Vec::new();
                agent.receive(&leader_bytes(1, 0.0, leader), 0.0);
                agent.tick(0.0, Pose::new(-2.0, 2.0, theta), &[], &mut out)
            };
            let twist = tick(&cfg);
            assert!(close(twist.omega, want, 5.0), "θ = {theta}: {twist:?}");
            assert_eq!(tick(&capped), twist);
        }
    }

    #[test]
    fn ignores_links_that_are_not_links() {
        let agent = FollowerAgent::new(
            config(
                1,
                vec![
                    (0, 1.0),
                    (1, 1.0),
                    (2, 0.0),
                    (0, 2.0),
                    (2, f64::NAN),
                    (2, 0.5),
                ],
                0.0,
            ),
            LeaderEstimate::default(),
        );
        let links: Vec<(usize, f64)> = agent
            .neighbours
            .iter()
            .map(|n| (n.index, n.weight))
            .collect();
        assert_eq!(links, vec![(0, 1.0), (2, 0.5)]);
        assert_eq!(agent.wire_id, 2);
        assert!(agent.leader_weight.is_none());
    }

    /// With recovery on (docs/method.md §15.3): a follower that hears the
    /// leader and then nothing predicts it for `hold` after its last tick with
    /// a path, then holds its estimate still with `v̂ = 0`; hearing the leader
    /// again 5 m away, its estimate moves at most `(|v̂| + catch_up)·P` per
    /// tick, where the exact step (without recovery) jumps by metres.
    #[test]
    fn with_recovery_a_follower_holds_then_catches_up_at_a_bounded_speed() {
        let recovery = Recovery {
            catch_up: 0.5,
            hold: 0.1,
        };
        let mut cfg = config(0, vec![], 1.0);
        cfg.followers = 1;
        cfg.xi = [50.0, 50.0, 50.0];
        let plain = cfg.clone();
        cfg.recovery = Some(recovery);
        let leader =
            |x: f64| LeaderState::new(Pose::new(x, 0.0, 0.0), Twist { v: 1.0, omega: 0.0 });
        let mut out = Vec::new();
        let mut agent = FollowerAgent::new(cfg, estimate(0.0, 0.0, 0.0, 1.0));
        let pose = Pose::new(-2.0, 2.0, 0.0);
        agent.receive(&leader_bytes(1, 0.0, leader(0.0)), 0.0);
        let mut seen = Vec::new();
        for k in 0..40 {
            let t = f64::from(k) * P;
            agent.tick(t, pose, &[], &mut out);
            seen.push((t, agent.estimate()));
        }
        // Fresh until about 0.05 (the timeout), so its last tick with a path
        // is at about 0.05, and it holds from about 0.15 on: the estimates it
        // publishes from the tick after are all the same, at v̂ = 0, and it
        // moved until then.
        let first = seen.iter().position(|(_, e)| e.speed == 0.0).unwrap();
        assert!((15..=17).contains(&first), "held from tick {first}");
        assert!(seen[first - 1].1.pose.x > seen[first - 2].1.pose.x);
        let held = seen[first].1;
        assert!(seen[first..].iter().all(|&(_, e)| e == held));
        // The leader again, 5 m ahead of the held estimate.
        let far = held.pose.x + 5.0;
        let mut exact = FollowerAgent::new(plain, held);
        let mut last = (agent.estimate(), exact.estimate());
        let mut jump = 0.0f64;
        for k in 0..200u32 {
            let t = 0.4 + f64::from(k) * P;
            let bytes = leader_bytes(2 + k, t, leader(far + (t - 0.4)));
            agent.receive(&bytes, t);
            exact.receive(&bytes, t);
            agent.tick(t, pose, &[], &mut out);
            exact.tick(t, pose, &[], &mut out);
            let (now, free) = (agent.estimate(), exact.estimate());
            let step = (now.pose.x - last.0.pose.x).hypot(now.pose.y - last.0.pose.y);
            if k > 0 {
                assert!(
                    step <= (last.0.speed.abs() + 0.5) * P + 1e-12,
                    "tick {k}: moved {step} m at v̂ = {}",
                    last.0.speed
                );
                jump = jump.max((free.pose.x - last.1.pose.x).abs());
            }
            last = (now, free);
        }
        assert!(jump > 1.0, "the exact step jumps by {jump} m");
        // In 2 s it has closed part of the gap, at most 0.5 m/s · 2 s of it
        // (less while v̂ climbs back from 0 to the leader's 1 m/s).
        let gap = far + 2.0 - P - last.0.pose.x;
        assert!((4.0..4.5).contains(&gap), "{gap}");
    }
}
