//! [`McapLog`]: a run's `run.mcap`, written as the run goes (zstd-compressed
//! chunks) under a temporary name, and renamed to `run.mcap` only once
//! [`finish`](McapLog::finish)ed, so that a failed run never leaves a
//! half-written log.

use crate::frames::{self, LEADER, REFERENCE, WORLD};
use crate::messages::{
    Command, FormationError, FrameTransform, Pose as FoxglovePose, PosesInFrame,
};
use crate::schemas::{self, Schema};
use crate::time::{Timestamp, nanoseconds};
use crate::topics::{self, CDR, JSON};
use formation::dynamics::closed_loop::Snapshot;
use formation::io::output::{Columns, PendingFile};
use formation::model::unicycle::{Heading, Pose, Twist};
use formation::sim::simulation::Recorder;
use mcap::records::MessageHeader;
use mcap::{McapError, WriteOptions, Writer};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};

/// The log's file name in a run's folder.
pub const FILE_NAME: &str = "run.mcap";

/// A run's MCAP log: a [`Recorder`] of its output rows, and of the ROS 2
/// commands a deployment sees ([`log_twist`](Self::log_twist)).
///
/// It logs the robots `timeseries.csv` has columns for: the reference robot,
/// the leader and the followers of the run's [`Columns`] (all of them, or
/// those of `--robots`). Each row at time `t` gives, at log (and publish) time
/// `t` in nanoseconds from the run's start:
///
/// - on `/tf`, a `foxglove.FrameTransform` from `world` to each robot's frame
///   (`reference`, `leader`, `follower_<i>`, i from 1): translation
///   `(x, y, 0)` m, rotation the yaw quaternion of the heading `θ`;
/// - on `/formation/commands`, each robot's `(v, ω)` (m/s, rad/s), the velocity
///   it moves at from that row's state (the `v`, `omega` columns), in the
///   order of `/tf`;
/// - with followers logged, on `/formation/points` a `foxglove.PosesInFrame`
///   in `world` of their formation points `p_0 + R(θ_0)·o_i` with the leader's
///   heading `θ_0`, and on `/formation/estimates` one of their estimates of
///   the leader `(x̂_i, ŷ_i)` with heading `θ̂_i`, followers in increasing
///   number;
/// - with followers in the team, on `/formation/error` the total formation
///   error `E` (the `E` column).
///
/// Dropped without [`finish`](Self::finish), it removes its temporary file.
pub struct McapLog {
    out: Out,
    pending: PendingFile,
    channels: Channels,
    /// The followers logged: index from 0, and frame name.
    followers: Vec<(usize, String)>,
    /// Each logged follower's formation offset `o_i`, m, in the leader's body frame.
    offsets: Vec<[f64; 2]>,
    /// The poses of one `PosesInFrame` message, reused.
    poses: Vec<FoxglovePose>,
    /// The `geometry_msgs/msg/Twist` schema, once a Twist has been logged.
    twist_schema: Option<u16>,
    /// Each robot's `cmd_vel` channel, by team number.
    cmd_vel: BTreeMap<usize, u16>,
}

/// The MCAP writer and what each message needs.
struct Out {
    writer: Writer<BufWriter<File>>,
    /// The next sequence number of each channel, by channel id.
    sequences: Vec<u32>,
    /// One message's JSON, reused.
    json: Vec<u8>,
}

/// The channels of the output rows.
struct Channels {
    tf: u16,
    commands: u16,
    points: Option<u16>,
    estimates: Option<u16>,
    error: Option<u16>,
}

impl McapLog {
    /// Starts `dir/run.mcap` (creating `dir` and its parents) for a team whose
    /// followers have formation offsets `offsets` (one per follower, in the
    /// leader's body frame, m), logging the followers of `columns`. Fails if
    /// `columns` names a follower outside the team.
    pub fn create(dir: &Path, offsets: &[[f64; 2]], columns: &Columns) -> io::Result<Self> {
        let n = offsets.len();
        let followers: Vec<usize> = match columns {
            Columns::Full => (0..n).collect(),
            Columns::Aggregate { robots } => {
                if let Some(&bad) = robots.iter().find(|&&r| r == 0 || r > n) {
                    return Err(io::Error::other(format!(
                        "there is no follower {bad} in a team of {n} followers"
                    )));
                }
                robots.iter().map(|&r| r - 1).collect()
            }
        };
        std::fs::create_dir_all(dir)?;
        let (pending, file) = PendingFile::create(dir, FILE_NAME)?;
        let writer = WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .library(concat!("formation-mcap ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(to_io)?;
        let mut out = Out {
            writer,
            sequences: Vec::new(),
            json: Vec::new(),
        };
        let channels = Channels {
            tf: out.channel(&schemas::FRAME_TRANSFORM, topics::TF)?,
            commands: out.channel(&schemas::COMMAND, topics::COMMANDS)?,
            points: (!followers.is_empty())
                .then(|| out.channel(&schemas::POSES_IN_FRAME, topics::POINTS))
                .transpose()?,
            estimates: (!followers.is_empty())
                .then(|| out.channel(&schemas::POSES_IN_FRAME, topics::ESTIMATES))
                .transpose()?,
            error: (n > 0)
                .then(|| out.channel(&schemas::FORMATION_ERROR, topics::ERROR))
                .transpose()?,
        };
        Ok(Self {
            out,
            pending,
            channels,
            offsets: followers.iter().map(|&i| offsets[i]).collect(),
            poses: Vec::with_capacity(followers.len()),
            followers: followers
                .into_iter()
                .map(|i| (i, frames::follower(i + 1)))
                .collect(),
            twist_schema: None,
            cmd_vel: BTreeMap::new(),
        })
    }

    /// Logs `cdr`, a CDR-encoded `geometry_msgs/msg/Twist` (its 4-byte
    /// encapsulation header, then the linear and the angular vector, six
    /// `f64`), as robot `robot`'s command (0 the leader, followers from 1) on
    /// `/robot<N>/cmd_vel`, at `log_time_ns` (nanoseconds from the run's
    /// start, as the rows' log times). The bytes are written as given.
    pub fn log_twist(&mut self, robot: usize, log_time_ns: u64, cdr: &[u8]) -> io::Result<()> {
        let channel = match self.cmd_vel.get(&robot) {
            Some(&channel) => channel,
            None => {
                let schema = match self.twist_schema {
                    Some(id) => id,
                    None => {
                        let id = self.out.schema(&schemas::TWIST)?;
                        self.twist_schema = Some(id);
                        id
                    }
                };
                let channel = self
                    .out
                    .writer
                    .add_channel(schema, &topics::cmd_vel(robot), CDR, &BTreeMap::new())
                    .map_err(to_io)?;
                self.cmd_vel.insert(robot, channel);
                channel
            }
        };
        self.out.raw(channel, log_time_ns, cdr)
    }

    /// Writes the summary (statistics, indexes), flushes the file to disk and
    /// renames it `run.mcap`; returns its path.
    pub fn finish(self) -> io::Result<PathBuf> {
        let Self { out, pending, .. } = self;
        let mut writer = out.writer;
        writer.finish().map_err(to_io)?;
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| e.into_error())?;
        file.sync_all()?;
        pending.commit()
    }
}

/// One output row of a team, however it was observed: the poses are in the
/// world frame (m, m, rad), robots by team number (0 the leader).
pub struct Row<'a> {
    /// Run time, s from the run's start.
    pub t: f64,
    /// The reference robot's pose.
    pub reference: Pose,
    /// The reference robot's velocity.
    pub reference_twist: Twist,
    /// Every robot's pose, the leader's first.
    pub poses: &'a dyn Fn(usize) -> Pose,
    /// Every robot's command (the velocity it moves at), the leader's first.
    pub commands: &'a dyn Fn(usize) -> Twist,
    /// Follower `i`'s (from 0) estimate of the leader's pose.
    pub estimates: &'a dyn Fn(usize) -> Pose,
    /// The formation error `E`.
    pub formation_error: f64,
}

impl McapLog {
    /// Logs one output row (the [`Recorder`] rows of a simulated or deployed
    /// run are these; a ROS 2 team's observer makes them from odometry).
    pub fn log_row(&mut self, row: &Row<'_>) -> io::Result<()> {
        let ns = nanoseconds(row.t);
        let stamp = Timestamp::of_nanoseconds(ns);
        let (reference, leader) = (row.reference, (row.poses)(0));
        let out = &mut self.out;
        let tf = self.channels.tf;
        let transform = |out: &mut Out, frame: &str, p: Pose| {
            let message = FrameTransform::planar(stamp, WORLD, frame, p.x, p.y, p.theta);
            out.json(tf, ns, &message)
        };
        transform(out, REFERENCE, reference)?;
        transform(out, LEADER, leader)?;
        for (i, frame) in &self.followers {
            transform(out, frame, (row.poses)(i + 1))?;
        }
        let commands = self.channels.commands;
        let command = |out: &mut Out, robot: &str, twist: Twist| {
            let message = Command {
                robot,
                v: twist.v,
                omega: twist.omega,
            };
            out.json(commands, ns, &message)
        };
        command(out, REFERENCE, row.reference_twist)?;
        command(out, LEADER, (row.commands)(0))?;
        for (i, frame) in &self.followers {
            command(out, frame, (row.commands)(i + 1))?;
        }
        if let Some(channel) = self.channels.points {
            let heading = Heading::of(leader.theta);
            self.poses.clear();
            self.poses.extend(self.offsets.iter().map(|&offset| {
                let [x, y] = leader.body_to_world_with(heading, offset);
                FoxglovePose::planar(x, y, leader.theta)
            }));
            out.poses(channel, ns, stamp, &self.poses)?;
        }
        if let Some(channel) = self.channels.estimates {
            self.poses.clear();
            self.poses.extend(self.followers.iter().map(|(i, _)| {
                let e = (row.estimates)(*i);
                FoxglovePose::planar(e.x, e.y, e.theta)
            }));
            out.poses(channel, ns, stamp, &self.poses)?;
        }
        if let Some(channel) = self.channels.error {
            out.json(
                channel,
                ns,
                &FormationError {
                    e: row.formation_error,
                },
            )?;
        }
        Ok(())
    }
}

impl Recorder for McapLog {
    fn record(&mut self, s: &Snapshot, formation_error: f64) -> io::Result<()> {
        let c = s.commands;
        let poses = |k: usize| match k {
            0 => s.leader_pose(),
            k => s.follower_pose(k - 1),
        };
        let commands = |k: usize| match k {
            0 => c.leader,
            k => c.followers[k - 1],
        };
        let estimates = |i: usize| s.estimate(i).pose;
        self.log_row(&Row {
            t: s.t,
            reference: s.reference_pose(),
            reference_twist: c.reference,
            poses: &poses,
            commands: &commands,
            estimates: &estimates,
            formation_error,
        })
    }
}

impl Out {
    fn schema(&mut self, schema: &Schema) -> io::Result<u16> {
        self.writer
            .add_schema(schema.name, schema.encoding, schema.data.as_bytes())
            .map_err(to_io)
    }

    /// A JSON channel on `topic` with `schema`.
    fn channel(&mut self, schema: &Schema, topic: &str) -> io::Result<u16> {
        let id = self.schema(schema)?;
        self.writer
            .add_channel(id, topic, JSON, &BTreeMap::new())
            .map_err(to_io)
    }

    fn json(&mut self, channel: u16, ns: u64, message: &impl Serialize) -> io::Result<()> {
        self.json.clear();
        serde_json::to_writer(&mut self.json, message).map_err(io::Error::other)?;
        let header = self.header(channel, ns);
        self.writer
            .write_to_known_channel(&header, &self.json)
            .map_err(to_io)
    }

    fn poses(
        &mut self,
        channel: u16,
        ns: u64,
        stamp: Timestamp,
        poses: &[FoxglovePose],
    ) -> io::Result<()> {
        let message = PosesInFrame {
            timestamp: stamp,
            frame_id: WORLD,
            poses,
        };
        self.json(channel, ns, &message)
    }

    fn raw(&mut self, channel: u16, ns: u64, data: &[u8]) -> io::Result<()> {
        let header = self.header(channel, ns);
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(to_io)
    }

    /// The header of `channel`'s next message at `ns`, logged and published
    /// then; sequence numbers count each channel's messages from 0.
    fn header(&mut self, channel: u16, ns: u64) -> MessageHeader {
        let c = usize::from(channel);
        if self.sequences.len() <= c {
            self.sequences.resize(c + 1, 0);
        }
        let sequence = self.sequences[c];
        self.sequences[c] = sequence.wrapping_add(1);
        MessageHeader {
            channel_id: channel,
            sequence,
            log_time: ns,
            publish_time: ns,
        }
    }
}

fn to_io(e: McapError) -> io::Error {
    match e {
        McapError::Io(e) => e,
        e => io::Error::other(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation::scenario::presets;
    use formation::sim::simulation::Simulation;
    use std::collections::BTreeMap;

    /// A scratch folder, removed when dropped.
    struct Scratch(PathBuf);

    impl Scratch {
        fn new(test: &str) -> Self {
            let dir =
                std::env::temp_dir().join(format!("formation-mcap-{}-{test}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            Self(dir)
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    /// The 52-byte CDR encoding of a Twist: little-endian encapsulation
    /// header, then linear (x, y, z) and angular (x, y, z).
    fn twist_cdr(v: f64, omega: f64) -> Vec<u8> {
        let mut cdr = vec![0x00, 0x01, 0x00, 0x00];
        for x in [v, 0.0, 0.0, 0.0, 0.0, omega] {
            cdr.extend_from_slice(&x.to_le_bytes());
        }
        cdr
    }

    /// Each topic's messages, in the file's order.
    fn messages(path: &Path) -> BTreeMap<String, Vec<(u64, Vec<u8>)>> {
        let bytes = std::fs::read(path).unwrap();
        let mut topics: BTreeMap<String, Vec<(u64, Vec<u8>)>> = BTreeMap::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            topics
                .entry(m.channel.topic.clone())
                .or_default()
                .push((m.log_time, m.data.into_owned()));
        }
        topics
    }

    #[test]
    fn a_short_run_reads_back_with_one_message_per_row_and_robot() {
        let scratch = Scratch::new("round-trip");
        let mut scenario = presets::find("paper-formation")
            .unwrap()
            .scenario()
            .unwrap();
        scenario.duration = 1.0;
        let offsets: Vec<[f64; 2]> = scenario.followers.iter().map(|f| f.offset).collect();
        let mut log = McapLog::create(&scratch.0, &offsets, &Columns::Full).unwrap();
        let summary = Simulation::new(&scenario).unwrap().run(&mut log).unwrap();
        let cdr = twist_cdr(0.5, -0.25);
        assert_eq!(cdr.len(), 52);
        log.log_twist(2, 1_000_000_000, &cdr).unwrap();
        log.log_twist(2, 1_050_000_000, &cdr).unwrap();
        log.log_twist(0, 1_000_000_000, &cdr).unwrap();
        assert!(!scratch.0.join(FILE_NAME).exists(), "not before finish");
        let path = log.finish().unwrap();
        assert_eq!(path, scratch.0.join(FILE_NAME));
        let names: Vec<_> = std::fs::read_dir(&scratch.0)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, [FILE_NAME], "the temporary file is renamed");

        let rows = (summary.steps / scenario.sample_every()) as usize + 1;
        assert_eq!(rows, 21);
        let n = offsets.len();
        let topics = messages(&path);
        let counts: BTreeMap<&str, usize> =
            topics.iter().map(|(t, m)| (t.as_str(), m.len())).collect();
        assert_eq!(
            counts,
            BTreeMap::from([
                ("/formation/commands", rows * (n + 2)),
                ("/formation/error", rows),
                ("/formation/estimates", rows),
                ("/formation/points", rows),
                ("/robot0/cmd_vel", 1),
                ("/robot2/cmd_vel", 2),
                ("/tf", rows * (n + 2)),
            ])
        );
        assert_eq!(topics["/robot2/cmd_vel"][1], (1_050_000_000, cdr.clone()));
        // Rows at 0, 0.05 s, …, 1 s; the robots of a row share its log time.
        let times: Vec<u64> = topics["/formation/error"].iter().map(|m| m.0).collect();
        assert_eq!(
            times,
            (0..rows as u64).map(|k| k * 50_000_000).collect::<Vec<_>>()
        );
        let tf = &topics["/tf"];
        assert!(
            tf.chunks(n + 2)
                .zip(&times)
                .all(|(c, &t)| c.iter().all(|m| m.0 == t))
        );
        let first: serde_json::Value = serde_json::from_slice(&tf[0].1).unwrap();
        assert_eq!(first["child_frame_id"], "reference");
        assert_eq!(first["parent_frame_id"], "world");
        let last: serde_json::Value = serde_json::from_slice(&tf[n + 1].1).unwrap();
        assert_eq!(last["child_frame_id"], "follower_3");
        // Follower 1 at t = 0 stands where the scenario puts it.
        let f1: serde_json::Value = serde_json::from_slice(&tf[2].1).unwrap();
        let pose = scenario.followers[0].pose;
        assert_eq!(f1["translation"]["x"], pose.x);
        assert_eq!(f1["translation"]["y"], pose.y);
        assert_eq!(f1["rotation"]["w"], (0.5 * pose.theta).cos());
        let points: serde_json::Value =
            serde_json::from_slice(&topics["/formation/points"][0].1).unwrap();
        assert_eq!(points["poses"].as_array().unwrap().len(), n);

        // The summary agrees, and the schemas and encodings are as documented.
        let bytes = std::fs::read(&path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let stats = summary.stats.unwrap();
        assert_eq!(stats.message_count, counts.values().sum::<usize>() as u64);
        assert_eq!(stats.message_end_time, 1_050_000_000);
        let mut channels: Vec<(String, String, String, String)> = summary
            .channels
            .values()
            .map(|c| {
                let s = c.schema.as_ref().unwrap();
                (
                    c.topic.clone(),
                    c.message_encoding.clone(),
                    s.name.clone(),
                    s.encoding.clone(),
                )
            })
            .collect();
        channels.sort();
        let expected = [
            (
                "/formation/commands",
                "json",
                "formation.Command",
                "jsonschema",
            ),
            (
                "/formation/error",
                "json",
                "formation.FormationError",
                "jsonschema",
            ),
            (
                "/formation/estimates",
                "json",
                "foxglove.PosesInFrame",
                "jsonschema",
            ),
            (
                "/formation/points",
                "json",
                "foxglove.PosesInFrame",
                "jsonschema",
            ),
            (
                "/robot0/cmd_vel",
                "cdr",
                "geometry_msgs/msg/Twist",
                "ros2msg",
            ),
            (
                "/robot2/cmd_vel",
                "cdr",
                "geometry_msgs/msg/Twist",
                "ros2msg",
            ),
            ("/tf", "json", "foxglove.FrameTransform", "jsonschema"),
        ]
        .map(|(a, b, c, d)| (a.to_owned(), b.to_owned(), c.to_owned(), d.to_owned()));
        assert_eq!(channels, expected);
        assert!(
            summary
                .chunk_indexes
                .iter()
                .all(|c| c.compression == "zstd")
        );
    }

    #[test]
    fn selected_followers_only_and_nothing_left_when_dropped() {
        let scratch = Scratch::new("selected");
        let offsets = [[-1.0, 0.0], [-2.0, 0.0], [-3.0, 0.0]];
        let two = Columns::Aggregate { robots: vec![2] };
        let log = McapLog::create(&scratch.0, &offsets, &two).unwrap();
        assert_eq!(log.followers, [(1, "follower_2".to_owned())]);
        assert_eq!(log.offsets, [[-2.0, 0.0]]);
        drop(log);
        assert_eq!(
            std::fs::read_dir(&scratch.0).unwrap().count(),
            0,
            "a dropped log leaves nothing"
        );
        let none = Columns::Aggregate { robots: vec![] };
        let log = McapLog::create(&scratch.0, &offsets, &none).unwrap();
        assert!(log.channels.points.is_none() && log.channels.error.is_some());
        let four = Columns::Aggregate { robots: vec![4] };
        let err = McapLog::create(&scratch.0, &offsets, &four).err().unwrap();
        assert!(err.to_string().contains("no follower 4"), "{err}");
    }
}
