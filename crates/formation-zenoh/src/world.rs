//! The plant-simulator process (`formation world`): the robots' bodies, in
//! (scaled) real time.
//!
//! [`World`] is a [`System`] of the library's run loop, so a deployed run has
//! the same integrator, metrics and outputs as `formation run`. At each control
//! tick `t_k = k·P`:
//!
//! 1. it waits for the wall clock to reach `t_k / rate` (from the start of the
//!    run, which begins once every agent is `ready`, or after `wait`);
//! 2. it publishes the reference robot and every robot's pose, stamped `t_k`
//!    — with a `[safety]` section, each robot's surroundings first, just before
//!    its pose: the true poses of the robots it senses around it, as the
//!    world's poses are true (the sensing of the plant's
//!    [`surroundings`](Plant::surroundings), docs/method.md §14);
//! 3. it collects commands until each running robot's command for `t_k` has
//!    arrived, or until the wall clock reaches `t_{k+1} / rate`; a period at
//!    whose end a command is missing is a *missed period*, and that robot keeps
//!    its previous command (a command that arrives later is *late*);
//! 4. it holds the commands (zero-order hold) over `[t_k, t_{k+1})` — the
//!    commands computed from the poses of `t_k`, exactly as in a simulated
//!    sampled-data run — and mirrors each agent's filter state and estimate
//!    (sent with its command) into the state, for the outputs; with a safety
//!    filter, also what the filter did (its controller's command and whether
//!    it changed it, sent with the command too), for the time series' safety
//!    columns.
//!
//! With a `[safety]` section the plant also observes the team at the start of
//! every integration step, before the tick (exactly as `formation run` does):
//! who senses whom, and the separations of the summary's `safety` object. What
//! the filter did (`changed`, `infeasible`, blocked time) is counted by each
//! agent and carried in its report; the world adds it to its record before the
//! summary. Without a `[safety]` section nothing more is published.
//!
//! Before it waits for the agents, the world declares its token `world/<id>`,
//! and it attaches its session id to everything it publishes
//! ([`crate::world_id`]), so that agents believe only the team's world. A
//! command stamped after the world's current tick — which no agent can have
//! computed yet — is refused and counted (`refused_commands`): kept, it would
//! stay the robot's latest command for good.
//!
//! A robot whose commands stop for `silence` seconds of run time is held at
//! zero speed and reported (`silent_at`, `failures`); if its commands come
//! back it resumes. With `[network] recovery` the reference robot's clock
//! stops while the leader is so held, and runs on from where it stopped once
//! the leader commands again (docs/method.md §15.4), exactly as in a
//! simulated run. At the end the world announces `end` and collects the
//! agents' reports for the summary, acknowledging each ([`crate::report`]).

use crate::deployment::Deployment;
use crate::inbox::{Arrival, Topic, subscribe, watch_robots};
use crate::keys::Stage;
use crate::report;
use crate::transport::{publisher, put_with};
use crate::world_id::WorldId;
use anyhow::{Result, anyhow, bail};
use formation::agent::message::{
    CommandMessage, MAX_SURROUNDINGS, Message, PoseMessage, ReferenceMessage, SurroundingsMessage,
};
use formation::dynamics::bodies::Bodies;
use formation::dynamics::closed_loop::{Commands, SafeCommand};
use formation::dynamics::layout::{self, mirror_follower, mirror_leader};
use formation::dynamics::safety::{SafetyRecord, TeamSafety};
use formation::metrics::summary::{LimitsSummary, SafetySummary};
use formation::metrics::{
    AgentReport, DeploymentSummary, FailureSummary, LatencySummary, RobotDeployment, Summary,
};
use formation::model::robot::Robot;
use formation::model::unicycle::Twist;
use formation::scenario::Scenario;
use formation::sim::sampled::Plant;
use formation::sim::system::System;
use std::collections::BTreeSet;
use std::io::Write;
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};
use zenoh::Wait;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::query::Queryable;

/// The world's own settings.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldSettings {
    /// Simulated seconds per wall-clock second, > 0.
    pub rate: f64,
    /// How long to wait for every agent to be ready before starting anyway.
    pub wait: Duration,
    /// Run time without a command after which a robot is held at zero, s.
    pub silence: f64,
    /// How long to wait for the agents' reports at the end.
    pub report_wait: Duration,
}

/// What the world knows of one robot.
struct RobotView {
    latest: Option<CommandMessage>,
    silent: bool,
    record: RobotDeployment,
}

/// The world: the plant, its publishers, and what it heard of every robot.
pub struct World {
    plant: Plant,
    deployment: Deployment,
    settings: WorldSettings,
    period_steps: usize,
    steps: usize,
    session: zenoh::Session,
    poses: Vec<Publisher<'static>>,
    /// Per robot, where its surroundings go (empty without a safety filter).
    surroundings: Vec<Publisher<'static>>,
    reference: Publisher<'static>,
    rx: Receiver<Arrival>,
    _commands: Subscriber<()>,
    /// The agents' final reports, acknowledged as they arrive.
    _reports: Queryable<()>,
    robots: Vec<RobotView>,
    start: Option<Instant>,
    seq: u32,
    latencies: Vec<f64>,
    periods: u64,
    missed: u64,
    first_missed: Option<f64>,
    stray: u64,
    failures: Vec<FailureSummary>,
    bytes: Vec<u8>,
    log: Box<dyn Write>,
    /// Whether the reference's clock stops while the leader is held.
    pause_reference: bool,
    /// Its session's id, on everything it publishes.
    id: WorldId,
    _token: LivelinessToken,
}

impl World {
    /// The world of `scenario` on `session`; `log` gets what it has to say.
    pub fn new(
        scenario: &Scenario,
        deployment: &Deployment,
        session: zenoh::Session,
        settings: WorldSettings,
        log: Box<dyn Write>,
    ) -> Result<Self> {
        if !(settings.rate.is_finite() && settings.rate > 0.0) {
            return Err(anyhow!(
                "--rate {}: the rate must be a positive number",
                settings.rate
            ));
        }
        let n = scenario.followers.len();
        if scenario.safety.is_some() && n > MAX_SURROUNDINGS {
            bail!(
                "{}: with a [safety] section a deployed team has at most {} robots (a robot's surroundings message holds {MAX_SURROUNDINGS} poses)",
                scenario.name,
                MAX_SURROUNDINGS + 1
            );
        }
        let team = &deployment.team;
        let (tx, rx) = mpsc::channel();
        let commands = subscribe(&session, &team.every_command(), Topic::Command, &tx)?;
        let reports = report::collect(&session, &team.every_report(), &tx)?;
        let poses = (0..=n)
            .map(|r| publisher(&session, &team.pose(r)))
            .collect::<Result<_>>()?;
        let filter = deployment.safety_filter(scenario);
        let mut warning = None;
        if let (Some(f), Some(r)) = (
            &filter,
            scenario.safety.as_ref().and_then(|s| s.sensing_radius),
        ) {
            let shortest = f.shortest_sensing_radius(scenario.speed_caps());
            if r < shortest {
                warning = Some(format!(
                    "safety.sensing_radius = {r} m is too short for a {} s period (at least {shortest:.4} m): the filter's guarantee does not hold",
                    deployment.period
                ));
            }
        }
        let safety = filter.map(|f| TeamSafety::new(f, n + 1));
        let surroundings = match safety {
            Some(_) => (0..=n)
                .map(|r| publisher(&session, &team.surroundings(r)))
                .collect::<Result<_>>()?,
            None => Vec::new(),
        };
        let robots = (0..=n)
            .map(|robot| RobotView {
                latest: None,
                silent: false,
                record: RobotDeployment {
                    robot,
                    commands_received: 0,
                    late_commands: 0,
                    malformed: 0,
                    refused_commands: 0,
                    silent_at: Vec::new(),
                    resumed_at: Vec::new(),
                    agent: None,
                },
            })
            .collect();
        let plant = Plant::new(
            scenario.reference.clone(),
            Bodies::new(scenario.bodies().copied().collect(), scenario.dt),
            safety,
        );
        let id = WorldId::of(&session);
        let token = id.declare(&session, team)?;
        let mut world = Self {
            id,
            _token: token,
            plant,
            period_steps: deployment.period_steps(scenario.dt),
            steps: scenario.steps(),
            deployment: deployment.clone(),
            settings,
            reference: publisher(&session, &team.reference())?,
            poses,
            surroundings,
            session,
            rx,
            _commands: commands,
            _reports: reports,
            robots,
            start: None,
            seq: 0,
            latencies: Vec::new(),
            periods: 0,
            missed: 0,
            first_missed: None,
            stray: 0,
            failures: Vec::new(),
            bytes: Vec::new(),
            log,
            pause_reference: scenario.recovery().is_some(),
        };
        if let Some(w) = warning {
            world.say(format_args!("{w}"));
        }
        Ok(world)
    }

    fn say(&mut self, what: std::fmt::Arguments<'_>) {
        let _ = writeln!(self.log, "world: {what}");
    }

    /// Waits until every robot's agent is ready (at most `wait`).
    fn wait_for_agents(&mut self) -> Result<()> {
        let (tx, rx) = mpsc::channel();
        let ready = self.deployment.team.every_token(Stage::Ready);
        let _watch = watch_robots(&self.session, &ready, &tx)?;
        let mut missing: BTreeSet<usize> = (0..self.robots.len()).collect();
        let deadline = Instant::now() + self.settings.wait;
        while !missing.is_empty() {
            match rx.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
                Ok(a) => {
                    if let Some(r) = a.robot {
                        missing.remove(&r);
                    }
                }
                Err(_) => break,
            }
        }
        if missing.is_empty() {
            self.say(format_args!("every agent is ready; the run starts"));
        } else {
            let names: Vec<String> = missing.iter().map(usize::to_string).collect();
            self.say(format_args!(
                "robots {} are not ready after {:.0} s; the run starts without them",
                names.join(", "),
                self.settings.wait.as_secs_f64()
            ));
        }
        Ok(())
    }

    /// The wall-clock instant of run time `t`.
    fn wall(&self, t: f64) -> Instant {
        let start = self.start.expect("the run has started");
        start + Duration::from_secs_f64(t / self.settings.rate)
    }

    fn publish_poses(&mut self, t: f64, state: &[f64]) {
        let n = self.robots.len() - 1;
        let reference = layout::reference_pose(state);
        self.seq = self.seq.wrapping_add(1);
        Message::Reference(ReferenceMessage {
            seq: self.seq,
            stamp: t,
            pose: reference,
            twist: self.plant.reference_at(t),
        })
        .encode(&mut self.bytes);
        let mut failed =
            put_with(&self.reference, self.bytes.clone(), self.id.attachment()).is_err();
        for robot in 0..=n {
            if let Some(to) = self.surroundings.get(robot) {
                // The true poses, as the poses below.
                let mut poses = Vec::new();
                self.plant.surroundings(robot, state, |p| p, &mut poses);
                Message::Surroundings(SurroundingsMessage {
                    robot: u16::try_from(robot).unwrap_or(u16::MAX),
                    stamp: t,
                    poses,
                })
                .encode(&mut self.bytes);
                failed |= put_with(to, self.bytes.clone(), self.id.attachment()).is_err();
            }
            let pose = layout::robot_pose(state, n, Robot::numbered(robot));
            Message::Pose(PoseMessage {
                robot: u16::try_from(robot).unwrap_or(u16::MAX),
                seq: self.seq,
                stamp: t,
                pose,
            })
            .encode(&mut self.bytes);
            failed |=
                put_with(&self.poses[robot], self.bytes.clone(), self.id.attachment()).is_err();
        }
        if failed {
            self.say(format_args!("t = {t:.3} s: a pose could not be published"));
        }
    }

    /// Takes one arrival: a command (or a report) is checked and kept.
    fn take(&mut self, a: Arrival, t: f64) {
        let robot = a.robot.filter(|&r| r < self.robots.len());
        let Some(robot) = robot else {
            self.stray += 1;
            return;
        };
        match (a.topic, Message::decode(&a.bytes)) {
            // A command is for a pose already published: one stamped later
            // would hold the robot's latest command for good.
            (Topic::Command, Ok(Message::Command(m)))
                if usize::from(m.robot) == robot && m.stamp > t + 1e-6 * self.deployment.period =>
            {
                self.robots[robot].record.refused_commands += 1;
            }
            (Topic::Command, Ok(Message::Command(m))) if usize::from(m.robot) == robot => {
                self.latencies.extend(a.latency);
                let view = &mut self.robots[robot];
                view.record.commands_received += 1;
                if m.stamp < t - 1e-9 {
                    view.record.late_commands += 1;
                }
                if view.latest.is_none_or(|l| m.stamp > l.stamp) {
                    view.latest = Some(m);
                }
            }
            (Topic::Report, _) => match serde_json::from_slice::<AgentReport>(&a.bytes) {
                Ok(report) => self.robots[robot].record.agent = Some(report),
                Err(_) => self.robots[robot].record.malformed += 1,
            },
            _ => self.robots[robot].record.malformed += 1,
        }
    }

    /// Whether every running robot's command for `t` is in.
    fn all_in(&self, t: f64) -> bool {
        self.robots
            .iter()
            .all(|r| r.silent || r.latest.is_some_and(|m| m.stamp >= t - 1e-9))
    }

    /// Collects until `done` or `deadline`.
    fn collect(&mut self, t: f64, deadline: Instant, done: impl Fn(&Self) -> bool) {
        while !done(self) {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.rx.recv_timeout(left) {
                Ok(a) => self.take(a, t),
                Err(_) => break,
            }
        }
        // What is already queued is taken too, without waiting.
        while let Ok(a) = self.rx.try_recv() {
            self.take(a, t);
        }
    }

    /// Silence and resumption, then the commands to hold from `t`, and the
    /// agents' states into `state`.
    fn hold(&mut self, t: f64, state: &mut [f64]) {
        let n = self.robots.len() - 1;
        let silence = self.settings.silence;
        for robot in 0..=n {
            let view = &mut self.robots[robot];
            let last = view.latest.map_or(0.0, |m| m.stamp);
            let quiet = t - last > silence;
            if quiet && !view.silent {
                view.silent = true;
                view.record.silent_at.push(t);
                if view.record.silent_at.len() == 1 {
                    self.failures.push(FailureSummary { robot, at: t });
                }
                self.say(format_args!(
                    "t = {t:.3} s: robot {robot} sent no command for {silence} s; held at zero speed"
                ));
            } else if !quiet && view.silent {
                view.silent = false;
                view.record.resumed_at.push(t);
                self.say(format_args!("t = {t:.3} s: robot {robot} commands again"));
            }
        }
        if self.pause_reference {
            self.plant.pause_reference(t, self.robots[0].silent);
        }
        let command = |view: &RobotView| match view.latest {
            Some(m) if !view.silent => m.twist,
            _ => Twist::default(),
        };
        let leader_pose = layout::leader_pose(state);
        self.plant
            .hold_leader(leader_pose, command(&self.robots[0]));
        if let Some(m) = self.robots[0].latest {
            mirror_leader(state, m.filter);
        }
        for i in 0..n {
            let view = &self.robots[Robot::Follower(i).team_number()];
            self.plant.hold_follower(i, command(view));
            if let Some(m) = view.latest {
                mirror_follower(state, n, i, m.filter, m.estimate);
            }
        }
        // What each filter did at its robot's last command (kept while it is
        // silent, as its filter state and estimate are).
        for (k, view) in self.robots.iter().enumerate() {
            if let Some(m) = view.latest
                && let Some(s) = m.safety
            {
                self.plant.show_safe_command(
                    k,
                    SafeCommand {
                        nominal: s.nominal,
                        filtered: m.twist,
                        changed: s.changed,
                    },
                );
            }
        }
    }

    /// One control tick at `t`.
    fn tick(&mut self, t: f64, state: &mut [f64]) {
        if self.start.is_none() {
            if let Err(e) = self.wait_for_agents() {
                self.say(format_args!("{e:#}"));
            }
            self.start = Some(Instant::now());
        }
        std::thread::sleep(self.wall(t).saturating_duration_since(Instant::now()));
        self.publish_poses(t, state);
        let deadline = self.wall(t + self.deployment.period);
        self.collect(t, deadline, |w| w.all_in(t));
        self.periods += 1;
        if !self.all_in(t) {
            self.missed += 1;
            self.first_missed.get_or_insert(t);
        }
        self.hold(t, state);
    }

    /// The end: announce it, then collect the running agents' reports.
    fn finish(&mut self, t: f64) {
        Message::End { stamp: t }.encode(&mut self.bytes);
        if let Err(e) = self
            .session
            .put(self.deployment.team.end(), self.bytes.clone())
            .attachment(self.id.attachment())
            .wait()
        {
            self.say(format_args!("cannot announce the end: {e}"));
        }
        let deadline = Instant::now() + self.settings.report_wait;
        self.collect(t, deadline, |w| {
            w.robots
                .iter()
                .all(|r| r.silent || r.record.agent.is_some())
        });
    }
}

impl System for World {
    fn begin_step(&mut self, step: usize, t: f64, state: &mut [f64]) {
        self.plant.observe(state);
        if step.is_multiple_of(self.period_steps) {
            self.tick(t, state);
        }
        if step == self.steps {
            self.finish(t);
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
        summary.safety = self.plant.safety().map(|safety| {
            // The separations are the world's; what each filter did, its
            // agent's (nothing for an agent that sent no report).
            let mut safety = safety.clone();
            for r in &self.robots {
                if let Some(a) = &r.record.agent {
                    let record = SafetyRecord {
                        changed: a.safety_changed.unwrap_or(0),
                        infeasible: a.safety_infeasible.unwrap_or(0),
                        blocked: a.safety_blocked.unwrap_or(0),
                    };
                    safety.add(r.record.robot, record);
                }
            }
            SafetySummary::of(&safety)
        });
        let mut latencies = self.latencies.clone();
        summary.deployment = Some(DeploymentSummary {
            rate: self.settings.rate,
            period: self.deployment.period,
            periods: self.periods,
            missed_periods: self.missed,
            first_missed_at: self.first_missed,
            command_latency: LatencySummary::of(&mut latencies),
            failures: self.failures.clone(),
            stray_messages: self.stray,
            robots: self.robots.iter().map(|r| r.record.clone()).collect(),
        });
    }
}
