//! Sampled-data agents: every robot runs its own agent at the network's control
//! period, and the agents talk only through a simulated network.
//!
//! At each control tick (`t_k` with `k` a multiple of `period/dt`), every robot
//! first collects the messages that have arrived for it, then every agent ticks —
//! the leader, then the followers — with its own sensed pose, and publishes its
//! message. A message published at a tick reaches its receivers at a later tick at
//! the earliest, so no agent ever sees a message sent in the same instant (the
//! Jacobi sweep of docs/method.md §6 is one period behind). Between ticks the commands are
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

use crate::agent::{
    FollowerAgent, FollowerConfig, LeaderAgent, SafetyStage, follower_tick, leader_tick,
};
use crate::dynamics::bodies::Bodies;
use crate::dynamics::closed_loop::{Commands, SafeCommand, VelocityProfile};
use crate::dynamics::layout::{self, mirror_follower, mirror_leader};
use crate::dynamics::safety::TeamSafety;
use crate::estimation::estimator::LeaderState;
use crate::estimation::graph::CommunicationGraph;
use crate::metrics::summary::{LimitsSummary, OutageSummary, PartitionSummary, SafetySummary};
use crate::metrics::{FailureSummary, FollowerNetworkSummary, NetworkSummary, Summary};
use crate::model::actuator::Actuation;
use crate::model::robot::Robot;
use crate::model::unicycle::{Pose, Twist, kinematics};
use crate::scenario::{ReferenceSpec, Scenario};
use crate::sim::system::{RunError, System};
use crate::transport::network::{Endpoint, NetworkSpec, SimNetwork};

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

    /// The state's rate `dy = f(t, y)` (layout of [`layout`]).
    pub fn evaluate(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy.fill(0.0);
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
        for (i, &twist) in self.commands.followers.iter().enumerate() {
            let rate = kinematics(&layout::follower_pose(y, n, i), twist);
            for (c, value) in [
                (layout::X, rate.x),
                (layout::Y, rate.y),
                (layout::THETA, rate.theta),
            ] {
                dy[layout::at(n, c, i)] = value;
            }
        }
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
fn standing(
    network: &SimNetwork,
    last_tick: Option<f64>,
    silence: f64,
    k: usize,
    now: f64,
) -> Standing {
    if network.failed(k, now) {
        Standing::Stopped
    } else if !network.offline(k, now) {
        Standing::Ticks
    } else if last_tick.is_none_or(|at| now - at > silence) {
        Standing::Stopped
    } else {
        Standing::Coasts
    }
}

/// Every robot's agent, the network between them, and the plant they drive.
pub struct SampledLoop {
    period_steps: usize,
    leader: LeaderAgent,
    followers: Vec<FollowerAgent>,
    network: SimNetwork,
    spec: NetworkSpec,
    plant: Plant,
    /// Per robot (0 the leader), the messages collected at this tick.
    arrived: Vec<Vec<Vec<u8>>>,
    inbox: Vec<Vec<u8>>,
    out: Vec<u8>,
    /// The poses the robot ticking senses around it.
    surroundings: Vec<Pose>,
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
            plant: Plant::new(
                scenario.reference.clone(),
                Bodies::new(scenario.bodies().copied().collect(), scenario.dt),
                scenario.safety_filter().map(|f| TeamSafety::new(f, n + 1)),
            ),
            arrived: vec![Vec::new(); n + 1],
            inbox: Vec::new(),
            out: Vec::new(),
            surroundings: Vec::new(),
            last_tick: vec![None; n + 1],
            pause_reference: scenario.recovery().is_some(),
        })
    }

    /// One control tick at `now`: collect, tick every agent, mirror its states.
    fn tick(&mut self, now: f64, state: &mut [f64]) {
        for (robot, arrived) in self.arrived.iter_mut().enumerate() {
            arrived.clear();
            self.network.deliver(robot, now, arrived);
        }
        let (leader_pose, reference) = (layout::leader_pose(state), layout::reference_pose(state));
        let leader = Robot::Leader.team_number();
        let silence = self.spec.silence;
        let stands = standing(&self.network, self.last_tick[leader], silence, leader, now);
        if self.pause_reference {
            let held = stands == Standing::Stopped && self.network.offline(leader, now);
            self.plant.pause_reference(now, held);
        }
        let leader_command = match stands {
            Standing::Stopped => Twist::default(),
            Standing::Coasts => self.plant.held(leader),
            Standing::Ticks => {
                self.last_tick[leader] = Some(now);
                let sensed = self.network.sense(leader_pose);
                let network = &mut self.network;
                self.plant.surroundings(
                    leader,
                    state,
                    |p| network.sense(p),
                    &mut self.surroundings,
                );
                let reference_twist = self.plant.reference_at(now);
                let mut transport =
                    Endpoint::new(&mut self.network, &mut self.arrived[leader], leader, now);
                leader_tick(
                    &mut self.leader,
                    &mut transport,
                    now,
                    sensed,
                    reference,
                    reference_twist,
                    &self.surroundings,
                    &mut self.out,
                )
            }
        };
        self.plant.hold_leader(leader_pose, leader_command);
        if stands == Standing::Ticks {
            self.plant.record_safety(leader, self.leader.safety());
        }
        mirror_leader(state, self.leader.filter());
        let n = self.followers.len();
        for (i, agent) in self.followers.iter_mut().enumerate() {
            let robot = Robot::Follower(i).team_number();
            let stands = standing(&self.network, self.last_tick[robot], silence, robot, now);
            let command = match stands {
                Standing::Stopped => Twist::default(),
                Standing::Coasts => self.plant.held(robot),
                Standing::Ticks => {
                    self.last_tick[robot] = Some(now);
                    let sensed = self.network.sense(layout::follower_pose(state, n, i));
                    let network = &mut self.network;
                    self.plant.surroundings(
                        robot,
                        state,
                        |p| network.sense(p),
                        &mut self.surroundings,
                    );
                    let mut transport =
                        Endpoint::new(&mut self.network, &mut self.arrived[robot], robot, now);
                    follower_tick(
                        agent,
                        &mut transport,
                        now,
                        sensed,
                        &self.surroundings,
                        &mut self.inbox,
                        &mut self.out,
                    )
                }
            };
            self.plant.hold_follower(i, command);
            if stands == Standing::Ticks {
                self.plant.record_safety(robot, agent.safety());
            }
            mirror_follower(state, n, i, agent.filter(), agent.estimate());
        }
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
