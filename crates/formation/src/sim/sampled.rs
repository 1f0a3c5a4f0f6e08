//! Sampled-data agents: every robot runs its own agent at the network's control
//! period, and the agents talk only through a simulated network.
//!
//! At each control tick (`t_k` with `k` a multiple of `period/dt`), every robot's
//! standing and sensed pose are decided, one robot after another in team order
//! (so the sensing noise is drawn in that order); then every robot collects the
//! messages that have arrived for it and its agent ticks — the leader, then the
//! followers chunk by chunk ([`for_each_chunk`], in parallel for a large team) —
//! with its own sensed pose, encoding its message, which is decoded once for
//! all its receivers (what each would decode of the same bytes); last, the
//! network routes what was published ([`SimNetwork::route`]: its random numbers
//! drawn in team order, the copies queued receiver by receiver). A message
//! published at a tick reaches its receivers at a later tick at the earliest, so
//! no agent ever sees a message sent in the same instant (the Jacobi sweep of
//! docs/method.md §6 is one period behind). Each robot touches only its own
//! agent, mailbox and outgoing slot, and the random numbers are those of one
//! stream drawn in order (each chunk of senders draws its own from its place in
//! it), so a run gives the same bits on any number of threads. Between ticks the commands are
//! held (zero-order hold) and the plant — every robot's unicycle kinematics and
//! the virtual reference robot — is integrated at `dt` by the scenario's
//! integrator. A failed robot sends nothing and stops (its command is held at
//! zero). A robot off the network (an outage, docs/method.md §15.1) does not
//! tick — its agent hears nothing, not even its own pose — and keeps its last
//! command for the network's `silence`, then is held at zero until its agent
//! ticks again, as a deployed world holds a robot that sends no command. With
//! recovery on, the reference robot's clock stops while the leader is so held
//! (docs/method.md §15.4).
//!
//! The agents' internal states (filters, estimates) are mirrored into the state
//! vector at each tick, so the metrics and outputs are those of the continuous
//! mode.

use crate::agent::message::{DecodeError, Message};
use crate::agent::{FollowerAgent, FollowerConfig, LeaderAgent, SafetyStage};
use crate::dynamics::bodies::Bodies;
use crate::dynamics::closed_loop::{Commands, SafeCommand, VelocityProfile};
use crate::dynamics::layout::{self, mirror_into_columns, mirror_leader};
use crate::dynamics::safety::TeamSafety;
use crate::estimation::estimator::LeaderState;
use crate::estimation::graph::CommunicationGraph;
use crate::metrics::summary::{LimitsSummary, OutageSummary, PartitionSummary, SafetySummary};
use crate::metrics::{FailureSummary, FollowerNetworkSummary, NetworkSummary, Summary};
use crate::model::actuator::Actuation;
use crate::model::robot::Robot;
use crate::model::trig::sin_cos_of;
use crate::model::unicycle::{Heading, Pose, Twist, kinematics};
use crate::scenario::{ReferenceSpec, Scenario};
use crate::sim::system::{RunError, System};
use crate::team::parallel::{self, CHUNK, for_each_chunk};
use crate::transport::network::{Links, NetworkSpec, SimNetwork};

/// What a receiver makes of a published message's bytes.
type Heard = Result<Message, DecodeError>;

/// What sampled-data agents drive: every robot's body under the command it
/// holds (zero-order hold) and its unicycle kinematics at the velocity its body
/// moves at (docs/method.md §1.3), and the reference robot under its own
/// velocity `(v_r(t), ω_r(t))` (docs/method.md §1).
///
/// The agents' internal states do not change between ticks: their rate is 0.
pub struct Plant {
    reference: ReferenceSpec,
    clock: ReferenceClock,
    /// Each robot's command as held, by team number (0 the leader).
    held: Vec<Twist>,
    bodies: Bodies,
    safety: Option<TeamSafety>,
    commands: Commands,
}

impl Plant {
    /// The plant of a team tracking `reference`, with one body per robot (the
    /// leader's first), every robot holding a zero command; with `safety`, it
    /// tells each robot what it senses around it and records the separations.
    pub fn new(reference: ReferenceSpec, bodies: Bodies, safety: Option<TeamSafety>) -> Self {
        let robots = bodies.len();
        let safe = match safety {
            Some(_) => vec![SafeCommand::default(); robots],
            None => Vec::new(),
        };
        let actuation = if bodies.is_ideal() {
            Vec::new()
        } else {
            vec![Actuation::default(); robots]
        };
        Self {
            reference,
            clock: ReferenceClock::default(),
            held: vec![Twist::default(); robots],
            bodies,
            safety,
            commands: Commands {
                followers: vec![Twist::default(); robots.saturating_sub(1)],
                actuation,
                safety: safe,
                ..Commands::default()
            },
        }
    }

    /// The reference robot's velocity at run time `t`: `(v_r, ω_r)` at its own
    /// clock's time, zero while its clock is paused.
    pub fn reference_at(&self, t: f64) -> Twist {
        self.clock
            .time(t)
            .map_or_else(Twist::default, |own| self.reference.at(own))
    }

    /// From run time `t` on, the reference robot's clock is paused (it stands
    /// still) or runs (from where it was paused): docs/method.md §15.4.
    pub fn pause_reference(&mut self, t: f64, paused: bool) {
        self.clock.set(t, paused);
    }

    /// The command robot `k` (team number) holds.
    pub fn held(&self, k: usize) -> Twist {
        self.held.get(k).copied().unwrap_or_default()
    }

    /// The leader, at `pose`, holds `command` from now on.
    pub fn hold_leader(&mut self, pose: Pose, command: Twist) {
        self.held[0] = command;
        self.commands.leader = command;
        self.commands.leader_state = LeaderState::new(pose, command);
    }

    /// Follower `i` (0-based) holds `command` from now on.
    pub fn hold_follower(&mut self, i: usize, command: Twist) {
        self.held[i + 1] = command;
        self.commands.followers[i] = command;
    }

    /// The followers' held commands and the commands shown (by follower
    /// index), to hold new ones in both: what
    /// [`hold_follower`](Self::hold_follower) does, for all at once.
    fn follower_commands(&mut self) -> (&mut [Twist], &mut [Twist]) {
        (&mut self.held[1..], &mut self.commands.followers)
    }

    /// The commands held (the velocities the bodies move at, when they limit
    /// them), and the reference's velocity at the last evaluation.
    pub fn commands(&self) -> &Commands {
        &self.commands
    }

    /// The team's bodies.
    pub fn bodies(&self) -> &Bodies {
        &self.bodies
    }

    /// The next evaluation is the first of a step: the bodies step at it.
    pub fn begin_step(&mut self) {
        self.bodies.begin_step();
    }

    /// The team at `state` at the start of a step, before any agent ticks:
    /// with a safety filter, who senses whom and the separations
    /// (docs/method.md §14.4).
    pub fn observe(&mut self, state: &[f64]) {
        if let Some(s) = &mut self.safety {
            let n = self.commands.followers.len();
            s.observe(n + 1, |k| layout::robot_pose(state, n, Robot::numbered(k)));
        }
    }

    /// The safety filter, if any.
    pub fn safety(&self) -> Option<&TeamSafety> {
        self.safety.as_ref()
    }

    /// The poses robot `k` (team number) senses of the robots around it at the
    /// last [`observe`](Self::observe) of `state`, each through `sense` (the
    /// plant's sensing), into `out`; nothing without a safety filter.
    pub fn surroundings(
        &self,
        k: usize,
        state: &[f64],
        mut sense: impl FnMut(Pose) -> Pose,
        out: &mut Vec<Pose>,
    ) {
        out.clear();
        if let Some(s) = &self.safety {
            let n = self.commands.followers.len();
            s.sensed_by(
                k,
                |j| sense(layout::robot_pose(state, n, Robot::numbered(j))),
                out,
            );
        }
    }

    /// Robot `k`'s controller and filtered commands at its last sample, as the
    /// outputs show them (a deployed world has them from the robot's command
    /// message; nothing is counted).
    pub fn show_safe_command(&mut self, k: usize, command: SafeCommand) {
        if let Some(slot) = self.commands.safety.get_mut(k) {
            *slot = command;
        }
    }

    /// Robot `k`'s agent's safety stage after its tick: its controller's
    /// command and what the filter made of it, recorded.
    pub fn record_safety(&mut self, k: usize, stage: Option<&SafetyStage>) {
        if let (Some(s), Some(stage)) = (&mut self.safety, stage) {
            s.record(k, stage.nominal(), stage.last());
            self.commands.safety[k] = s.command(k);
        }
    }

    /// How many of the state's slots move: those of every pose
    /// ([`layout::poses_len`]), the agents' states after them staying as the
    /// agents last left them.
    pub fn moving(&self) -> usize {
        layout::poses_len(self.commands.followers.len())
    }

    /// The state's rate `dy = f(t, y)` (layout of [`layout`]) for its
    /// [`moving`](Self::moving) slots, the poses (and the leader's filter
    /// states, of rate zero); `y` and `dy` may hold only those. The agents'
    /// states, every slot from there on, have rate zero and are not written.
    pub fn evaluate(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[..layout::FOLLOWERS].fill(0.0);
        self.commands.reference = self.reference_at(t);
        if !self.bodies.is_ideal() {
            let Commands {
                leader,
                followers,
                actuation,
                ..
            } = &mut self.commands;
            for (k, twist) in std::iter::once(leader).chain(followers).enumerate() {
                *twist = self.bodies.actuate(k, self.held[k], &mut actuation[k]);
            }
            self.bodies.end_evaluation();
        }
        for (at, twist) in [
            (layout::REFERENCE, self.commands.reference),
            (layout::LEADER, self.commands.leader),
        ] {
            let rate = kinematics(&layout::pose(y, at), twist);
            dy[at..at + 3].copy_from_slice(&[rate.x, rate.y, rate.theta]);
        }
        let n = self.commands.followers.len();
        let (poses, twists) = (layout::pose_columns(y, n), &self.commands.followers);
        for_each_chunk(
            layout::pose_columns_mut(dy, n),
            n,
            parallel::worth_it(n),
            &|range, rates: [&mut [f64]; 3]| {
                // The chunk's heading vectors in SIMD lanes (the same bits
                // as one at a time).
                let (mut sin, mut cos) = ([0.0; CHUNK], [0.0; CHUNK]);
                let (sin, cos) = (&mut sin[..range.len()], &mut cos[..range.len()]);
                sin_cos_of(&poses[layout::THETA][range.clone()], sin, cos);
                let [x, y, theta] = rates;
                for (at, i) in range.enumerate() {
                    let heading = Heading {
                        cos: cos[at],
                        sin: sin[at],
                    };
                    let rate = heading.velocity(twists[i]);
                    (x[at], y[at], theta[at]) = (rate.x, rate.y, rate.theta);
                }
            },
        );
    }
}

/// The reference robot's own clock: run time less the time it was paused.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct ReferenceClock {
    /// Time paused before the current pause, s.
    lag: f64,
    /// When the current pause began, if paused.
    paused_since: Option<f64>,
}

impl ReferenceClock {
    fn set(&mut self, t: f64, paused: bool) {
        match (self.paused_since, paused) {
            (None, true) => self.paused_since = Some(t),
            (Some(since), false) => {
                self.lag += t - since;
                self.paused_since = None;
            }
            _ => {}
        }
    }

    /// Its time at run time `t`; `None` while paused.
    fn time(&self, t: f64) -> Option<f64> {
        self.paused_since.is_none().then_some(t - self.lag)
    }
}

/// The leader's agent of `scenario`, ticking every `period`.
pub fn leader_agent(scenario: &Scenario, period: f64) -> LeaderAgent {
    LeaderAgent::new(
        scenario.leader.controller,
        scenario.shunting,
        scenario.leader.body,
        period,
    )
    .with_safety(scenario.safety_filter())
    .with_recovery(scenario.recovery())
}

/// Follower `i`'s (0-based) agent of `scenario` over `graph` (`None` only
/// without followers), with `Ξ_i = diag(xi)` (from [`Scenario::xi`]), ticking
/// every `period` and taking a source unheard for `timeout` as stale.
pub fn follower_agent(
    scenario: &Scenario,
    graph: Option<&CommunicationGraph>,
    i: usize,
    xi: [f64; 3],
    period: f64,
    timeout: f64,
) -> FollowerAgent {
    let f = &scenario.followers[i];
    let config = FollowerConfig {
        id: i,
        followers: scenario.followers.len(),
        offset: f.offset,
        controller: f.controller,
        shunting: scenario.shunting,
        xi,
        speed: scenario.estimator.speed,
        heading: scenario.heading,
        body: f.body,
        neighbours: graph.map_or_else(Vec::new, |g| g.neighbours(i).to_vec()),
        leader_weight: graph.map_or(0.0, |g| g.leader_weight(i)),
        period,
        timeout,
        recovery: scenario.recovery(),
    };
    FollowerAgent::new(config, f.estimate).with_safety(scenario.safety_filter())
}

/// What a robot does at a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Standing {
    /// Its agent ticks.
    Ticks,
    /// Off the network, silent for at most `silence`: it keeps its last command.
    Coasts,
    /// Failed, or off the network and silent for longer than `silence`: held
    /// at zero speed.
    Stopped,
}

/// What robot `k` (team number), whose agent last ticked at `last_tick`, does
/// at a tick at `now`.
fn standing(links: &Links, last_tick: Option<f64>, silence: f64, k: usize, now: f64) -> Standing {
    if links.failed(k, now) {
        Standing::Stopped
    } else if !links.offline(k, now) {
        Standing::Ticks
    } else if last_tick.is_none_or(|at| now - at > silence) {
        Standing::Stopped
    } else {
        Standing::Coasts
    }
}

/// What a chunk of robots' sensing writes: their standings, own sensed
/// poses and times of last tick.
type SenseParts<'a> = (&'a mut [Standing], (&'a mut [Pose], &'a mut [Option<f64>]));

/// What every robot does at this tick and what it senses, by team number:
/// decided one robot after another, before any agent ticks, so that the
/// sensing noise is drawn in team order however the agents are then spread
/// over threads.
#[derive(Default)]
struct Senses {
    standing: Vec<Standing>,
    /// The pose each robot that ticks senses of itself.
    own: Vec<Pose>,
    /// The poses the robots sense around them, one robot after another:
    /// robot `k`'s are `around[ends[k]..ends[k + 1]]`.
    around: Vec<Pose>,
    ends: Vec<usize>,
    /// The poses one robot senses around it.
    scratch: Vec<Pose>,
}

impl Senses {
    /// Robot `k`'s standing, own sensed pose and surroundings.
    fn of(&self, k: usize) -> (Standing, Pose, &[Pose]) {
        (
            self.standing[k],
            self.own[k],
            &self.around[self.ends[k]..self.ends[k + 1]],
        )
    }
}

/// Every robot's agent, the network between them, and the plant they drive.
pub struct SampledLoop {
    period_steps: usize,
    leader: LeaderAgent,
    followers: Vec<FollowerAgent>,
    network: SimNetwork<Heard>,
    spec: NetworkSpec,
    /// The leader's encoded message, reused from tick to tick.
    leader_bytes: Vec<u8>,
    plant: Plant,
    senses: Senses,
    /// Per robot (0 the leader), the time of its agent's last tick.
    last_tick: Vec<Option<f64>>,
    /// Whether the reference's clock pauses while the leader is held.
    pause_reference: bool,
}

impl SampledLoop {
    /// The agents of `scenario` over the network `spec`.
    pub fn new(scenario: &Scenario, spec: &NetworkSpec) -> Result<Self, RunError> {
        let n = scenario.followers.len();
        let period_steps = (spec.period / scenario.dt).round() as usize;
        if period_steps == 0 {
            return Err(RunError::TimeGrid);
        }
        let graph = match (&scenario.graph, n) {
            (_, 0) => None,
            (Some(g), _) if g.followers() == n => Some(&**g),
            _ => return Err(RunError::MissingGraph),
        };
        let xi = scenario.xi();
        let followers = (0..n)
            .map(|i| follower_agent(scenario, graph, i, xi[i], spec.period, spec.timeout))
            .collect();
        // Who hears whom: the leader reaches the followers that hear it; each
        // follower reaches its neighbours.
        let mut audience = vec![Vec::new(); n + 1];
        if let Some(g) = graph {
            let number = |i: usize| Robot::Follower(i).team_number();
            audience[Robot::Leader.team_number()] =
                g.hears_leader().iter().map(|&i| number(i)).collect();
            for i in 0..n {
                audience[number(i)] = g.neighbours(i).iter().map(|&(j, _)| number(j)).collect();
            }
        }
        Ok(Self {
            period_steps,
            leader: leader_agent(scenario, spec.period),
            followers,
            network: SimNetwork::new(spec, audience),
            spec: spec.clone(),
            leader_bytes: Vec::new(),
            plant: Plant::new(
                scenario.reference.clone(),
                Bodies::new(scenario.bodies().copied().collect(), scenario.dt),
                scenario.safety_filter().map(|f| TeamSafety::new(f, n + 1)),
            ),
            senses: Senses::default(),
            last_tick: vec![None; n + 1],
            pause_reference: scenario.recovery().is_some(),
        })
    }

    /// Decides every robot's standing at `now` and senses for those that
    /// tick, in team order (the leader first). When sensing draws no random
    /// numbers and senses no one around (no noise, no safety filter), every
    /// robot's pose is its own, so robots are decided in parallel chunks.
    fn sense(&mut self, now: f64, state: &[f64]) {
        let n = self.followers.len();
        let silence = self.spec.silence;
        if !self.network.noisy() && self.plant.safety().is_none() {
            let s = &mut self.senses;
            s.standing.resize(n + 1, Standing::Stopped);
            s.own.resize(n + 1, Pose::default());
            s.around.clear();
            s.ends.clear();
            s.ends.resize(n + 2, 0);
            let links = self.network.links();
            for_each_chunk(
                (
                    &mut s.standing[..],
                    (&mut s.own[..], &mut self.last_tick[..]),
                ),
                n + 1,
                parallel::worth_it(n + 1),
                &|robots, (standings, (own, last_tick)): SenseParts| {
                    for (at, k) in robots.enumerate() {
                        let stands = standing(links, last_tick[at], silence, k, now);
                        own[at] = Pose::default();
                        if stands == Standing::Ticks {
                            last_tick[at] = Some(now);
                            own[at] = layout::robot_pose(state, n, Robot::numbered(k));
                        }
                        standings[at] = stands;
                    }
                },
            );
            return;
        }
        let s = &mut self.senses;
        s.standing.clear();
        s.own.clear();
        s.around.clear();
        s.ends.clear();
        s.ends.push(0);
        for k in 0..=n {
            let stands = standing(self.network.links(), self.last_tick[k], silence, k, now);
            let mut own = Pose::default();
            if stands == Standing::Ticks {
                self.last_tick[k] = Some(now);
                own = self
                    .network
                    .sense(layout::robot_pose(state, n, Robot::numbered(k)));
                let network = &mut self.network;
                self.plant
                    .surroundings(k, state, |p| network.sense(p), &mut s.scratch);
                s.around.extend_from_slice(&s.scratch);
            }
            s.standing.push(stands);
            s.own.push(own);
            s.ends.push(s.around.len());
        }
    }

    /// One control tick at `now`: every robot senses and collects what has
    /// arrived for it; the leader ticks, then the followers, chunk by chunk
    /// ([`for_each_chunk`]: in parallel for a large team), each publishing
    /// its message; then the network routes what was published, so that no
    /// message reaches anyone in the tick it was sent at. Each agent's states
    /// are mirrored into `state`.
    fn tick(&mut self, now: f64, state: &mut [f64]) {
        self.sense(now, state);
        let n = self.followers.len();
        let leader = Robot::Leader.team_number();
        let (stands, sensed, around) = self.senses.of(leader);
        if self.pause_reference {
            let held = stands == Standing::Stopped && self.network.links().offline(leader, now);
            self.plant.pause_reference(now, held);
        }
        let reference_twist = self.plant.reference_at(now);
        let (post, mailboxes, outgoing) = self.network.posts();
        // The leader hears nothing: what reaches it is counted and dropped.
        post.deliver(&mut mailboxes[leader], leader, now, |_| {});
        let leader_command = match stands {
            Standing::Stopped => Twist::default(),
            Standing::Coasts => self.plant.held(leader),
            Standing::Ticks => {
                let bytes = &mut self.leader_bytes;
                let command = self.leader.tick(
                    now,
                    sensed,
                    layout::reference_pose(state),
                    reference_twist,
                    around,
                    bytes,
                );
                outgoing[leader] = Some(Message::decode(bytes));
                command
            }
        };
        self.plant
            .hold_leader(layout::leader_pose(state), leader_command);
        mirror_leader(state, self.leader.filter());
        let senses = &self.senses;
        let (held, shown) = self.plant.follower_commands();
        let columns = layout::columns_mut(state, n);
        for_each_chunk(
            (
                (
                    &mut self.followers[..],
                    (&mut mailboxes[1..], &mut outgoing[1..]),
                ),
                ((held, shown), columns),
            ),
            n,
            parallel::worth_it(n),
            &|range, ((agents, (mailboxes, outgoing)), ((held, shown), mut columns))| {
                let first = range.start;
                let mut bytes = Vec::new();
                for i in range {
                    let at = i - first;
                    let robot = Robot::Follower(i).team_number();
                    let (stands, sensed, around) = senses.of(robot);
                    let agent = &mut agents[at];
                    let ticks = stands == Standing::Ticks;
                    post.deliver(&mut mailboxes[at], robot, now, |heard| {
                        if ticks {
                            agent.accept(heard, now);
                        }
                    });
                    match stands {
                        Standing::Stopped => held[at] = Twist::default(),
                        Standing::Coasts => {}
                        Standing::Ticks => {
                            held[at] = agent.tick(now, sensed, around, &mut bytes);
                            outgoing[at] = Some(Message::decode(&bytes));
                        }
                    }
                    shown[at] = held[at];
                    mirror_into_columns(&mut columns, at, agent.filter(), agent.estimate());
                }
            },
        );
        // Each robot's safety stage after its tick, recorded (nothing
        // without a filter).
        let ticked = self.plant.safety().is_some();
        for k in (0..=n).filter(|&k| ticked && self.senses.standing[k] == Standing::Ticks) {
            let stage = match Robot::numbered(k).follower() {
                Some(i) => self.followers[i].safety(),
                None => self.leader.safety(),
            };
            self.plant.record_safety(k, stage);
        }
        self.network.route(now, parallel::worth_it(n + 1));
    }
}

impl System for SampledLoop {
    fn begin_step(&mut self, step: usize, t: f64, state: &mut [f64]) {
        self.plant.observe(state);
        if step.is_multiple_of(self.period_steps) {
            self.tick(t, state);
        }
        self.plant.begin_step();
    }

    fn evaluate(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        self.plant.evaluate(t, y, dy);
    }

    fn moving(&self, _: usize) -> usize {
        self.plant.moving()
    }

    fn commands(&self) -> &Commands {
        self.plant.commands()
    }

    fn annotate(&self, summary: &mut Summary) {
        summary.limits = LimitsSummary::of(self.plant.bodies());
        summary.safety = self.plant.safety().map(SafetySummary::of);
        let (mut sent, mut delivered, mut lost) = (0, 0, 0);
        for robot in 0..=self.followers.len() {
            let s = self.network.received_stats(robot);
            sent += s.sent;
            delivered += s.delivered;
            lost += s.lost;
        }
        summary.network = Some(NetworkSummary {
            period: self.spec.period,
            messages_sent: sent,
            messages_delivered: delivered,
            messages_lost: lost,
            failures: self
                .spec
                .failures
                .iter()
                .map(|&(robot, at)| FailureSummary { robot, at })
                .collect(),
            outages: self
                .spec
                .faults
                .outages
                .iter()
                .map(|o| OutageSummary {
                    robots: o.robots.clone(),
                    from: o.from,
                    to: o.to,
                })
                .collect(),
            partitions: self
                .spec
                .faults
                .partitions
                .iter()
                .map(|p| PartitionSummary {
                    groups: p.groups.clone(),
                    from: p.from,
                    to: p.to,
                })
                .collect(),
        });
        if let Some(per) = &mut summary.per_follower {
            for (f, (i, agent)) in per.iter_mut().zip(self.followers.iter().enumerate()) {
                let robot = Robot::Follower(i).team_number();
                let received = self.network.received_stats(robot);
                let stats = agent.stats();
                f.network = Some(FollowerNetworkSummary {
                    messages_received: received.delivered,
                    messages_lost: received.lost,
                    undecodable: stats.undecodable,
                    stale_events: stats.stale_events,
                    path_lost_at: stats.path_lost_at.clone(),
                    path_regained_at: stats.path_regained_at.clone(),
                    failed_at: self.spec.failure_time(robot),
                });
            }
        }
    }
}
