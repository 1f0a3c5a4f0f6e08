//! What the launcher of a ROS 2 team sees (`formation launch --ros2`): every
//! robot's `odom` and `cmd_vel`, as any ROS 2 node would, sampled on the run's
//! clock — the team's record when there is no world to keep one.
//!
//! At every sample time `t_k = k·every` it takes each robot's newest odometry
//! pose and computes the formation error `E = √(Σ_i ρ_i² + wrap(θ_i − θ_0)²)`
//! of docs/method.md §10 from them. Odometry is untrusted as an agent
//! takes it ([`PoseTopic`]): garbage is counted, a replayed or far-future
//! stamp refused. It writes `observed.csv` (`t`, `E`, and
//! every robot's `x, y, θ`) and `cmd_vel.csv` (every Twist seen: run time of
//! arrival, robot, `v`, `ω`); bytes that do not decode are counted. It also
//! feeds a [`RunLog`] (an MCAP file) when given one, with the agents'
//! estimates (from their command messages) and the reference robot.

use crate::clock::RunClock;
use crate::hosting::namespace;
use crate::keys::{Team, robot_of};
use crate::pose_topic::PoseTopic;
use crate::ros2::messages::{PoseType, decode_twist, topic_key};
use crate::ros2::{self};
use anyhow::{Context, Result, anyhow};
use formation::agent::message::Message;
use formation::dynamics::closed_loop::VelocityProfile;
use formation::io::output::PendingFile;
use formation::metrics::formation_error::formation_error;
use formation::model::body::Body;
use formation::model::unicycle::{Heading, Pose, Twist};
use formation::scenario::{ReferenceSpec, Scenario};
use formation::sim::vehicle::Vehicle;
use serde::Serialize;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver};
use zenoh::Wait;
use zenoh::pubsub::Subscriber;

/// Which of a robot's topics a sample came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Channel {
    Odometry,
    CmdVel,
    /// An agent's command message (for its estimate).
    Agent,
}

/// One row of what the observer sees: every robot's newest odometry pose,
/// the command it was last sent, each follower's estimate of the leader, and
/// the reference robot where the scenario puts it.
pub struct ObservedRow<'a> {
    /// Run time, s.
    pub t: f64,
    /// The reference robot's pose and velocity at `t`.
    pub reference: (Pose, Twist),
    /// Every robot's pose, the leader's first.
    pub poses: &'a [Pose],
    /// The last Twist each robot was sent on `cmd_vel`.
    pub commands: &'a [Twist],
    /// Follower `i`'s (from 0) last estimate of the leader's pose, from its
    /// agent's command messages.
    pub estimates: &'a [Pose],
    /// `E`.
    pub formation_error: f64,
}

/// A sink for what the observer sees, such as an MCAP log.
pub trait RunLog {
    /// One row.
    fn row(&mut self, row: &ObservedRow<'_>) -> Result<()>;
    /// A `cmd_vel` sample of `robot`, as received (CDR), at run time `t`.
    fn twist(&mut self, t: f64, robot: usize, cdr: &[u8]) -> Result<()>;
    /// Writes it under its final name.
    fn finish(self: Box<Self>) -> Result<PathBuf>;
}

/// What the observer counted.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Observed {
    /// Sample rows written.
    pub rows: u64,
    /// `E` at the last row.
    pub final_formation_error: Option<f64>,
    /// Largest `E` over the last 10 % of the rows.
    pub late_max_formation_error: Option<f64>,
    /// Odometry messages per robot.
    pub odometry: Vec<u64>,
    /// Twists per robot.
    pub twists: Vec<u64>,
    /// Samples that did not decode.
    pub malformed: u64,
    /// Odometry refused: replayed, or stamped ahead by more than a second.
    pub refused: u64,
}

/// How far ahead of the launcher's clock an odometry stamp may be, s: the
/// machines' clocks may disagree a little, not more.
const STAMPS_AHEAD: f64 = 1.0;

/// The launcher's view of a ROS 2 team.
pub struct Observer {
    clock: RunClock,
    offsets: Vec<[f64; 2]>,
    rx: Receiver<(Channel, usize, Vec<u8>)>,
    _subscriptions: Vec<Subscriber<()>>,
    poses: Vec<PoseTopic>,
    commands: Vec<Twist>,
    estimates: Vec<Pose>,
    /// The reference robot, integrated as the leader's agent does.
    reference: Vehicle,
    spec: ReferenceSpec,
    every: f64,
    next: u64,
    errors: Vec<f64>,
    observed: Observed,
    rows: BufWriter<std::fs::File>,
    rows_file: PendingFile,
    twists: BufWriter<std::fs::File>,
    twists_file: PendingFile,
    log: Option<Box<dyn RunLog>>,
}

/// Where a team is seen.
#[derive(Debug, Clone, Copy)]
pub struct Watched<'a> {
    /// Its key prefix (for its agents' command messages).
    pub team: &'a Team,
    /// `ROS_DOMAIN_ID`.
    pub domain: u32,
    /// Its robots' namespaces, a pattern with `{robot}`.
    pub namespaces: &'a str,
}

impl Observer {
    /// Observes `scenario`'s team where `watched` says, sampling every `every`
    /// s of `clock`; its files go to `dir`.
    pub fn new(
        scenario: &Scenario,
        session: &zenoh::Session,
        watched: Watched<'_>,
        (clock, every): (RunClock, f64),
        dir: &Path,
        log: Option<Box<dyn RunLog>>,
    ) -> Result<Self> {
        let Watched {
            team,
            domain,
            namespaces: pattern,
        } = watched;
        let robots = scenario.followers.len() + 1;
        let (tx, rx) = mpsc::channel();
        let mut subscriptions = Vec::new();
        let odometry = PoseType::Odometry;
        for robot in 0..robots {
            let ns = namespace(pattern, robot);
            for (channel, key) in [
                (
                    Channel::Odometry,
                    topic_key(
                        domain,
                        &ns,
                        "odom",
                        odometry.type_name(),
                        odometry.type_hash(),
                    ),
                ),
                (Channel::CmdVel, ros2::cmd_vel_key(domain, &ns)),
            ] {
                let tx = tx.clone();
                let subscriber = session
                    .declare_subscriber(key.clone())
                    .callback(move |s| {
                        let _ = tx.send((channel, robot, s.payload().to_bytes().into_owned()));
                    })
                    .wait()
                    .map_err(|e| anyhow!("cannot subscribe to {key}: {e}"))?;
                subscriptions.push(subscriber);
            }
        }
        let agents = session
            .declare_subscriber(team.every_command())
            .callback(move |s| {
                let robot = robot_of(s.key_expr().as_str()).unwrap_or(usize::MAX);
                let _ = tx.send((Channel::Agent, robot, s.payload().to_bytes().into_owned()));
            })
            .wait()
            .map_err(|e| anyhow!("cannot subscribe to the agents' commands: {e}"))?;
        subscriptions.push(agents);
        let created = |name: &str| -> Result<(PendingFile, BufWriter<std::fs::File>)> {
            let (pending, file) = PendingFile::create(dir, name)
                .with_context(|| format!("cannot create {}", dir.join(name).display()))?;
            Ok((pending, BufWriter::new(file)))
        };
        let (rows_file, mut rows) = created("observed.csv")?;
        let (twists_file, mut twists) = created("cmd_vel.csv")?;
        let mut header = vec!["t".to_owned(), "E".to_owned()];
        for robot in 0..robots {
            header.extend(["x", "y", "theta"].map(|c| format!("{c}_{robot}")));
        }
        writeln!(rows, "{}", header.join(","))?;
        writeln!(twists, "t,robot,v,omega")?;
        Ok(Self {
            clock,
            offsets: scenario.followers.iter().map(|f| f.offset).collect(),
            rx,
            _subscriptions: subscriptions,
            poses: vec![PoseTopic::new(PoseType::Odometry, STAMPS_AHEAD); robots],
            commands: vec![Twist::default(); robots],
            estimates: scenario.followers.iter().map(|f| f.estimate.pose).collect(),
            reference: Vehicle::new(
                scenario.reference.pose,
                Body::default(),
                scenario.integrator,
                scenario.dt,
            ),
            spec: scenario.reference.clone(),
            every,
            next: 0,
            errors: Vec::new(),
            observed: Observed {
                odometry: vec![0; robots],
                twists: vec![0; robots],
                ..Observed::default()
            },
            rows,
            rows_file,
            twists,
            twists_file,
            log,
        })
    }

    /// Takes what arrived, and writes the rows due by now.
    pub fn pump(&mut self) -> Result<()> {
        while let Ok((channel, robot, bytes)) = self.rx.try_recv() {
            let now = self.clock.now();
            match channel {
                Channel::Odometry => self.poses[robot].take(&bytes, &self.clock, now),
                Channel::Agent => match Message::decode(&bytes) {
                    // A follower's message under its own key.
                    Ok(Message::Command(m)) if usize::from(m.robot) == robot && robot >= 1 => {
                        if let Some(e) = self.estimates.get_mut(robot - 1) {
                            *e = m.estimate.pose;
                        }
                    }
                    Ok(Message::Command(_)) => {}
                    _ => self.observed.malformed += 1,
                },
                Channel::CmdVel => match decode_twist(&bytes) {
                    Ok(twist @ Twist { v, omega }) => {
                        self.commands[robot] = twist;
                        self.observed.twists[robot] += 1;
                        writeln!(self.twists, "{now},{robot},{v},{omega}")?;
                        if let Some(log) = &mut self.log {
                            log.twist(now, robot, &bytes)?;
                        }
                    }
                    Err(_) => self.observed.malformed += 1,
                },
            }
        }
        let now = self.clock.now();
        while self.next as f64 * self.every <= now {
            let t = self.next as f64 * self.every;
            self.next += 1;
            self.row(t)?;
        }
        Ok(())
    }

    /// One row at `t`, once every robot has been heard.
    fn row(&mut self, t: f64) -> Result<()> {
        if t < 0.0 {
            return Ok(());
        }
        let Some(poses) = self
            .poses
            .iter()
            .map(PoseTopic::latest)
            .collect::<Option<Vec<Pose>>>()
        else {
            return Ok(());
        };
        let leader = poses[0];
        let heading = Heading::of(leader.theta);
        let sum: f64 = poses[1..]
            .iter()
            .zip(&self.offsets)
            .map(|(p, &o)| {
                let (rho, theta) = formation_error(p, &leader, heading, o);
                rho * rho + theta * theta
            })
            .sum();
        let e = sum.sqrt();
        self.errors.push(e);
        let mut line = format!("{t},{e}");
        for p in &poses {
            line.push_str(&format!(",{},{},{}", p.x, p.y, p.theta));
        }
        writeln!(self.rows, "{line}")?;
        if let Some(log) = &mut self.log {
            let spec = &self.spec;
            self.reference.advance(t, |t| spec.at(t));
            log.row(&ObservedRow {
                t,
                reference: (self.reference.pose(), spec.at(t)),
                poses: &poses,
                commands: &self.commands,
                estimates: &self.estimates,
                formation_error: e,
            })?;
        }
        self.observed.rows += 1;
        Ok(())
    }

    /// Writes its files under their final names; returns what it counted
    /// and the files.
    pub fn finish(mut self) -> Result<(Observed, Vec<PathBuf>)> {
        self.pump()?;
        for (k, p) in self.poses.iter().enumerate() {
            self.observed.odometry[k] = p.received;
            self.observed.refused += p.refused;
            self.observed.malformed += p.malformed;
        }
        let tail = (self.errors.len() / 10).max(1).min(self.errors.len());
        self.observed.final_formation_error = self.errors.last().copied();
        self.observed.late_max_formation_error = self.errors[self.errors.len() - tail..]
            .iter()
            .copied()
            .reduce(f64::max);
        self.rows.flush()?;
        self.twists.flush()?;
        let mut files = vec![self.rows_file.commit()?, self.twists_file.commit()?];
        if let Some(log) = self.log {
            files.push(log.finish()?);
        }
        Ok((self.observed, files))
    }
}
