//! The agents' wire format: one versioned binary codec (little endian).
//!
//! Every message starts with a 4-byte header — the magic `b"FM"`, the
//! [`VERSION`] byte and a kind byte — followed by the fields of its kind, in
//! this order:
//!
//! | kind | fields | bytes |
//! |---|---|---|
//! | leader (0) | `seq: u32`, `stamp: f64`, `ξ_0: 3×f64`, `ξ̇_0: 3×f64`, `v_0: f64` | [`LEADER_LEN`] = 72 |
//! | follower (1) | `id: u16`, `seq: u32`, `stamp: f64`, `ξ_i: 3×f64`, `v̂_i: f64`, `ξ̇_i: 3×f64`, `hops: u8` | [`FOLLOWER_LEN`] = 75 |
//! | pose (2) | `robot: u16`, `seq: u32`, `stamp: f64`, `(x, y, θ): 3×f64` | [`POSE_LEN`] = 42 |
//! | reference (3) | `seq: u32`, `stamp: f64`, `(x_r, y_r, θ_r): 3×f64`, `v_r: f64`, `ω_r: f64` | [`REFERENCE_LEN`] = 56 |
//! | command (4) | `robot: u16`, `seq: u32`, `stamp: f64`, `(v, ω): 2×f64`, `(s_x, s_θ): 2×f64`, `(ξ, v̂): 4×f64` | [`COMMAND_LEN`] = 82 |
//! | end (5) | `stamp: f64` | [`END_LEN`] = 12 |
//! | surroundings (6) | `robot: u16`, `stamp: f64`, `count: u16`, then `count` × `(x, y, θ): 3×f64` | [`SURROUNDINGS_FIXED_LEN`] + 24·`count` = 16 + 24·`count` |
//! | safe command (7) | the fields of a command (4), then `(v̂, ω̂): 2×f64`, `flags: u8` | [`SAFE_COMMAND_LEN`] = 99 |
//!
//! Kinds 0 and 1 are what agents say to each other: the leader's broadcast
//! `(ξ_0, ξ̇_0, v_0)` and a follower's estimate `(ξ_i, v̂_i)` with its rate
//! `ξ̇_i` (docs/method.md §6, eqs. 15–18). Kinds 2–7 are the plant interface of a
//! deployment: a robot's sensed pose (robots numbered 0 the leader, 1…n the
//! followers), the reference robot's pose and velocity for the leader, the
//! command an agent computed — with its filter state and estimate, so that a
//! logger sees the whole agent — the end of a run, and, with a safety filter
//! (docs/method.md §14), the poses a robot senses of the robots around it and
//! the command of an agent that filters it: a command that also carries its
//! controller's command `(v̂, ω̂)` before the filter and what the filter did
//! (`flags`: bit 0 it changed the command, bit 1 its program was infeasible,
//! bit 2 it held the robot back; the other bits are 0). Both are a
//! [`CommandMessage`]: kind 4 without [`CommandMessage::safety`], kind 7 with.
//! Poses are in the world frame (m, rad, headings unwrapped), rates in m/s and
//! rad/s, stamps in s.
//!
//! Surroundings are the only kind of variable length: their fixed fields end
//! with the number of poses that follow, at most [`MAX_SURROUNDINGS`]. Kinds 6
//! and 7 were added without changing the [`VERSION`]: every message of
//! version 1 keeps its meaning, and an older reader refuses them as unknown
//! kinds.
//!
//! Decoding is strict: a message has exactly the length of its kind — for
//! surroundings, of its count of poses — (trailing bytes are an error), no
//! unknown flag is set, and every `f64` must be finite. Anything else is a
//! [`DecodeError`], never a panic; an agent drops and counts such bytes.

use crate::control::tracking::FilterState;
use crate::estimation::estimator::{LeaderEstimate, LeaderState};
use crate::model::unicycle::{Pose, PoseRate, Twist};

/// The first two bytes of every message.
pub const MAGIC: [u8; 2] = *b"FM";
/// The codec version this module writes and reads.
pub const VERSION: u8 = 1;
/// Length of the header: magic, version, kind.
pub const HEADER_LEN: usize = 4;
/// Length of a whole leader message, header included.
pub const LEADER_LEN: usize = HEADER_LEN + 4 + 8 + 3 * 8 + 3 * 8 + 8;
/// Length of a whole follower message, header included.
pub const FOLLOWER_LEN: usize = HEADER_LEN + 2 + 4 + 8 + 3 * 8 + 8 + 3 * 8 + 1;
/// Length of a whole pose message, header included.
pub const POSE_LEN: usize = HEADER_LEN + 2 + 4 + 8 + 3 * 8;
/// Length of a whole reference message, header included.
pub const REFERENCE_LEN: usize = HEADER_LEN + 4 + 8 + 3 * 8 + 2 * 8;
/// Length of a whole command message, header included.
pub const COMMAND_LEN: usize = HEADER_LEN + 2 + 4 + 8 + 2 * 8 + 2 * 8 + 4 * 8;
/// Length of a whole end message, header included.
pub const END_LEN: usize = HEADER_LEN + 8;
/// Length of a whole safe-command message, header included: a command's,
/// then the controller's command and the flags.
pub const SAFE_COMMAND_LEN: usize = COMMAND_LEN + 2 * 8 + 1;
/// Length of a surroundings message without its poses, header included:
/// `robot`, `stamp` and `count`.
pub const SURROUNDINGS_FIXED_LEN: usize = HEADER_LEN + 2 + 8 + 2;
/// Length of each pose of a surroundings message.
pub const SURROUNDINGS_POSE_LEN: usize = 3 * 8;
/// The most poses a surroundings message carries (a message of 98 320 bytes):
/// a count above it is a [`DecodeError::TooManyPoses`].
pub const MAX_SURROUNDINGS: usize = 4096;
/// The `hops` of a follower that has no path to the leader.
pub const NO_PATH: u8 = u8::MAX;

/// Kind byte of a [`LeaderMessage`].
const KIND_LEADER: u8 = 0;
/// Kind byte of a [`FollowerMessage`].
const KIND_FOLLOWER: u8 = 1;
/// Kind byte of a [`PoseMessage`].
const KIND_POSE: u8 = 2;
/// Kind byte of a [`ReferenceMessage`].
const KIND_REFERENCE: u8 = 3;
/// Kind byte of a [`CommandMessage`].
const KIND_COMMAND: u8 = 4;
/// Kind byte of [`Message::End`].
const KIND_END: u8 = 5;
/// Kind byte of a [`SurroundingsMessage`].
const KIND_SURROUNDINGS: u8 = 6;
/// Kind byte of a [`CommandMessage`] with its [`SafetySample`].
const KIND_SAFE_COMMAND: u8 = 7;
/// The flags of a [`SafetySample`].
const FLAG_CHANGED: u8 = 1;
const FLAG_INFEASIBLE: u8 = 2;
const FLAG_BLOCKED: u8 = 4;

/// Length of a whole surroundings message of `count` poses, header included.
///
/// ```
/// use formation::agent::message::surroundings_len;
/// assert_eq!(surroundings_len(0), 16);
/// assert_eq!(surroundings_len(2), 64);
/// ```
pub const fn surroundings_len(count: usize) -> usize {
    SURROUNDINGS_FIXED_LEN + SURROUNDINGS_POSE_LEN * count
}

/// One decoded message.
#[derive(Debug, Clone, PartialEq)]
pub enum Message {
    /// The leader's broadcast.
    Leader(LeaderMessage),
    /// A follower's estimate and rate.
    Follower(FollowerMessage),
    /// A robot's sensed pose.
    Pose(PoseMessage),
    /// The reference robot's pose and velocity.
    Reference(ReferenceMessage),
    /// An agent's command, with its filter state and estimate.
    Command(CommandMessage),
    /// The run is over at `stamp`, s.
    End {
        /// The sender's time, s.
        stamp: f64,
    },
    /// The poses a robot senses of the robots around it.
    Surroundings(SurroundingsMessage),
}

/// The leader's broadcast at `stamp`: its pose `ξ_0`, rate
/// `ξ̇_0 = (v_0 cos θ_0, v_0 sin θ_0, ω_0)` and speed `v_0` (docs/method.md §6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeaderMessage {
    /// Sequence number, incremented by the sender at every message (wrapping).
    pub seq: u32,
    /// Sender's time when the state was valid, s.
    pub stamp: f64,
    /// `(ξ_0, ξ̇_0, v_0)`.
    pub state: LeaderState,
}

/// A follower's message at `stamp`: its estimate `(ξ_i, v̂_i)` of the leader, the
/// rate `ξ̇_i` it computed from it (docs/method.md §6, eq. 16), and its distance to the
/// leader.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowerMessage {
    /// Follower number, from 1 (follower index + 1).
    pub id: u16,
    /// Sequence number, incremented by the sender at every message (wrapping).
    pub seq: u32,
    /// Sender's time when the estimate was valid, s.
    pub stamp: f64,
    /// `(ξ_i, v̂_i)` at `stamp`.
    pub estimate: LeaderEstimate,
    /// `ξ̇_i` at `stamp`.
    pub rate: PoseRate,
    /// Links between the sender and the leader: 0 = it hears the leader directly
    /// and freshly; [`NO_PATH`] (`u8::MAX`) = it has no path.
    pub hops: u8,
}

/// A robot's pose at `stamp`, as its localization (or a simulated world) senses it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseMessage {
    /// 0 the leader, 1…n the followers.
    pub robot: u16,
    /// Sequence number, incremented by the sender at every message (wrapping).
    pub seq: u32,
    /// Time of the measurement, s.
    pub stamp: f64,
    /// `(x, y, θ)` in the world frame.
    pub pose: Pose,
}

/// The reference robot (docs/method.md §1) at `stamp`: what the leader tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceMessage {
    /// Sequence number, incremented by the sender at every message (wrapping).
    pub seq: u32,
    /// s
    pub stamp: f64,
    /// `(x_r, y_r, θ_r)`.
    pub pose: Pose,
    /// `(v_r, ω_r)`.
    pub twist: Twist,
}

/// The command a robot's agent computed at `stamp`, to hold until its next one,
/// with the agent's state after that tick (for logging).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandMessage {
    /// 0 the leader, 1…n the followers.
    pub robot: u16,
    /// Sequence number, incremented by the sender at every message (wrapping).
    pub seq: u32,
    /// The tick the command was computed at, s.
    pub stamp: f64,
    /// `(v, ω)`.
    pub twist: Twist,
    /// `(s_x, s_θ)`, the agent's shunting-filter state.
    pub filter: FilterState,
    /// A follower's estimate `(ξ_i, v̂_i)` of the leader; the leader's own pose
    /// and speed for the leader.
    pub estimate: LeaderEstimate,
    /// With a safety filter, what it did at this tick: `twist` is then the
    /// filtered command. Encoded as kind 7 when present, else kind 4.
    pub safety: Option<SafetySample>,
}

/// What an agent's safety filter (docs/method.md §14) did at a tick, sent
/// with the command it filtered.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SafetySample {
    /// The controller's command `(v̂, ω̂)`, before the filter.
    pub nominal: Twist,
    /// The filter changed it.
    pub changed: bool,
    /// Its program had no solution (the robot brakes to a stop).
    pub infeasible: bool,
    /// It held the robot back.
    pub blocked: bool,
}

impl SafetySample {
    fn flags(&self) -> u8 {
        let flag = |set: bool, flag: u8| if set { flag } else { 0 };
        flag(self.changed, FLAG_CHANGED)
            | flag(self.infeasible, FLAG_INFEASIBLE)
            | flag(self.blocked, FLAG_BLOCKED)
    }
}

/// The poses that robot `robot` senses, at the tick `stamp`, of the robots
/// around it — those its safety filter takes into account (docs/method.md
/// §14), itself excluded — as a simulated world (or the robot's perception)
/// senses them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SurroundingsMessage {
    /// 0 the leader, 1…n the followers.
    pub robot: u16,
    /// The tick they were sensed at, s.
    pub stamp: f64,
    /// `(x, y, θ)` of each robot sensed, in the world frame; at most
    /// [`MAX_SURROUNDINGS`] are encoded.
    pub poses: Vec<Pose>,
}

/// Why bytes are not a message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// Fewer bytes than the header.
    #[error("{found} bytes: shorter than the {HEADER_LEN}-byte header")]
    TooShort {
        /// Bytes received.
        found: usize,
    },
    /// Not exactly the length of a message of its kind (truncated, or trailing
    /// bytes).
    #[error("a message of kind {kind} has {expected} bytes, got {found}")]
    WrongLength {
        /// The kind byte.
        kind: u8,
        /// The length of that kind.
        expected: usize,
        /// Bytes received.
        found: usize,
    },
    /// The first two bytes are not `b"FM"`.
    #[error("bad magic: not a formation message")]
    BadMagic,
    /// A version this codec does not read.
    #[error("unsupported codec version {0} (this codec reads version {VERSION})")]
    UnsupportedVersion(u8),
    /// A kind byte that names no message.
    #[error("unknown message kind {0}")]
    UnknownKind(u8),
    /// A NaN or infinite number in a field.
    #[error("a field is not a finite number")]
    NonFinite,
    /// A safe command with flags this codec does not know.
    #[error("unknown flags {0:#010b} in a safe command")]
    UnknownFlags(u8),
    /// A surroundings message announcing more poses than [`MAX_SURROUNDINGS`].
    #[error("a surroundings message of {count} poses (at most {MAX_SURROUNDINGS})")]
    TooManyPoses {
        /// The count it announced.
        count: usize,
    },
}

impl Message {
    /// Writes this message into `out`, which is cleared first (its capacity is
    /// reused: no allocation once it has held a message as long).
    ///
    /// Of a surroundings message, only the first [`MAX_SURROUNDINGS`] poses
    /// are written (with that count): a sender with more must split them.
    ///
    /// ```
    /// use formation::agent::message::{LeaderMessage, Message, LEADER_LEN};
    /// use formation::estimation::estimator::LeaderState;
    /// let m = Message::Leader(LeaderMessage { seq: 7, stamp: 0.5, state: LeaderState::default() });
    /// let mut out = vec![0xAA; 3];
    /// m.encode(&mut out);
    /// assert_eq!(out.len(), LEADER_LEN);
    /// assert_eq!(Message::decode(&out), Ok(m));
    /// ```
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.clear();
        out.extend_from_slice(&MAGIC);
        out.push(VERSION);
        match self {
            Message::Leader(m) => {
                out.push(KIND_LEADER);
                out.extend_from_slice(&m.seq.to_le_bytes());
                put_f64(out, m.stamp);
                put_pose(out, &m.state.pose);
                put_rate(out, &m.state.rate);
                put_f64(out, m.state.speed);
            }
            Message::Follower(m) => {
                out.push(KIND_FOLLOWER);
                out.extend_from_slice(&m.id.to_le_bytes());
                out.extend_from_slice(&m.seq.to_le_bytes());
                put_f64(out, m.stamp);
                put_pose(out, &m.estimate.pose);
                put_f64(out, m.estimate.speed);
                put_rate(out, &m.rate);
                out.push(m.hops);
            }
            Message::Pose(m) => {
                out.push(KIND_POSE);
                out.extend_from_slice(&m.robot.to_le_bytes());
                out.extend_from_slice(&m.seq.to_le_bytes());
                put_f64(out, m.stamp);
                put_pose(out, &m.pose);
            }
            Message::Reference(m) => {
                out.push(KIND_REFERENCE);
                out.extend_from_slice(&m.seq.to_le_bytes());
                put_f64(out, m.stamp);
                put_pose(out, &m.pose);
                put_f64(out, m.twist.v);
                put_f64(out, m.twist.omega);
            }
            Message::Command(m) => {
                out.push(match m.safety {
                    Some(_) => KIND_SAFE_COMMAND,
                    None => KIND_COMMAND,
                });
                out.extend_from_slice(&m.robot.to_le_bytes());
                out.extend_from_slice(&m.seq.to_le_bytes());
                put_f64(out, m.stamp);
                put_f64(out, m.twist.v);
                put_f64(out, m.twist.omega);
                put_f64(out, m.filter.x);
                put_f64(out, m.filter.theta);
                put_pose(out, &m.estimate.pose);
                put_f64(out, m.estimate.speed);
                if let Some(s) = &m.safety {
                    put_f64(out, s.nominal.v);
                    put_f64(out, s.nominal.omega);
                    out.push(s.flags());
                }
            }
            Message::End { stamp } => {
                out.push(KIND_END);
                put_f64(out, *stamp);
            }
            Message::Surroundings(m) => {
                let poses = &m.poses[..m.poses.len().min(MAX_SURROUNDINGS)];
                out.reserve(surroundings_len(poses.len()) - HEADER_LEN + 1);
                out.push(KIND_SURROUNDINGS);
                out.extend_from_slice(&m.robot.to_le_bytes());
                put_f64(out, m.stamp);
                // At most MAX_SURROUNDINGS < u16::MAX.
                out.extend_from_slice(&(poses.len() as u16).to_le_bytes());
                for p in poses {
                    put_pose(out, p);
                }
            }
        }
    }

    /// The sender's time of the message, s.
    pub fn stamp(&self) -> f64 {
        match self {
            Message::Leader(m) => m.stamp,
            Message::Follower(m) => m.stamp,
            Message::Pose(m) => m.stamp,
            Message::Reference(m) => m.stamp,
            Message::Command(m) => m.stamp,
            Message::End { stamp } => *stamp,
            Message::Surroundings(m) => m.stamp,
        }
    }

    /// Reads one message. Checked in this order: the header is complete
    /// ([`DecodeError::TooShort`]), the magic, the version, the kind, the exact
    /// length of that kind, then (of a safe command) that no unknown flag is
    /// set ([`DecodeError::UnknownFlags`]), then that every number is finite.
    /// The length of a
    /// surroundings message is checked in three steps: its fixed fields are
    /// complete ([`DecodeError::WrongLength`] with `expected` =
    /// [`SURROUNDINGS_FIXED_LEN`]), its count is at most [`MAX_SURROUNDINGS`]
    /// ([`DecodeError::TooManyPoses`]), and it has exactly
    /// [`surroundings_len`]`(count)` bytes.
    pub fn decode(bytes: &[u8]) -> Result<Message, DecodeError> {
        let Some((header, body)) = bytes.split_first_chunk::<HEADER_LEN>() else {
            return Err(DecodeError::TooShort { found: bytes.len() });
        };
        let [m0, m1, version, kind] = *header;
        if [m0, m1] != MAGIC {
            return Err(DecodeError::BadMagic);
        }
        if version != VERSION {
            return Err(DecodeError::UnsupportedVersion(version));
        }
        let expected = match kind {
            KIND_LEADER => LEADER_LEN,
            KIND_FOLLOWER => FOLLOWER_LEN,
            KIND_POSE => POSE_LEN,
            KIND_REFERENCE => REFERENCE_LEN,
            KIND_COMMAND => COMMAND_LEN,
            KIND_SAFE_COMMAND => SAFE_COMMAND_LEN,
            KIND_END => END_LEN,
            KIND_SURROUNDINGS => surroundings_expected(bytes)?,
            other => return Err(DecodeError::UnknownKind(other)),
        };
        let wrong_length = DecodeError::WrongLength {
            kind,
            expected,
            found: bytes.len(),
        };
        if bytes.len() != expected {
            return Err(wrong_length);
        }
        if kind == KIND_SAFE_COMMAND {
            let flags = bytes[SAFE_COMMAND_LEN - 1];
            if flags & !(FLAG_CHANGED | FLAG_INFEASIBLE | FLAG_BLOCKED) != 0 {
                return Err(DecodeError::UnknownFlags(flags));
            }
        }
        let mut r = Reader { rest: body };
        let message = match kind {
            KIND_LEADER => r.leader(),
            KIND_FOLLOWER => r.follower(),
            KIND_POSE => r.pose_message(),
            KIND_REFERENCE => r.reference(),
            KIND_COMMAND => r.command(false),
            KIND_SAFE_COMMAND => r.command(true),
            KIND_SURROUNDINGS => r.surroundings(),
            _ => r.f64().map(|stamp| Message::End { stamp }),
        };
        // The length was checked, so the reader cannot run out; `None` would
        // still be a length error, never a panic.
        let message = message.ok_or(wrong_length)?;
        if message.is_finite() {
            Ok(message)
        } else {
            Err(DecodeError::NonFinite)
        }
    }

    /// Whether every number of the message is finite.
    fn is_finite(&self) -> bool {
        let pose = |p: &Pose| p.x.is_finite() && p.y.is_finite() && p.theta.is_finite();
        let rate = |r: &PoseRate| r.x.is_finite() && r.y.is_finite() && r.theta.is_finite();
        match self {
            Message::Leader(m) => {
                m.stamp.is_finite()
                    && pose(&m.state.pose)
                    && rate(&m.state.rate)
                    && m.state.speed.is_finite()
            }
            Message::Follower(m) => {
                m.stamp.is_finite()
                    && pose(&m.estimate.pose)
                    && m.estimate.speed.is_finite()
                    && rate(&m.rate)
            }
            Message::Pose(m) => m.stamp.is_finite() && pose(&m.pose),
            Message::Reference(m) => {
                m.stamp.is_finite()
                    && pose(&m.pose)
                    && m.twist.v.is_finite()
                    && m.twist.omega.is_finite()
            }
            Message::Command(m) => {
                [
                    m.stamp,
                    m.twist.v,
                    m.twist.omega,
                    m.filter.x,
                    m.filter.theta,
                ]
                .iter()
                .all(|x| x.is_finite())
                    && pose(&m.estimate.pose)
                    && m.estimate.speed.is_finite()
                    && m.safety
                        .is_none_or(|s| s.nominal.v.is_finite() && s.nominal.omega.is_finite())
            }
            Message::End { stamp } => stamp.is_finite(),
            Message::Surroundings(m) => m.stamp.is_finite() && m.poses.iter().all(pose),
        }
    }
}

/// The length a surroundings message must have, from its count (`bytes` is at
/// least a header of that kind).
fn surroundings_expected(bytes: &[u8]) -> Result<usize, DecodeError> {
    let Some(&[lo, hi]) = bytes.get(SURROUNDINGS_FIXED_LEN - 2..SURROUNDINGS_FIXED_LEN) else {
        return Err(DecodeError::WrongLength {
            kind: KIND_SURROUNDINGS,
            expected: SURROUNDINGS_FIXED_LEN,
            found: bytes.len(),
        });
    };
    let count = usize::from(u16::from_le_bytes([lo, hi]));
    if count > MAX_SURROUNDINGS {
        return Err(DecodeError::TooManyPoses { count });
    }
    Ok(surroundings_len(count))
}

#[inline]
fn put_f64(out: &mut Vec<u8>, x: f64) {
    out.extend_from_slice(&x.to_le_bytes());
}

#[inline]
fn put_pose(out: &mut Vec<u8>, p: &Pose) {
    put_f64(out, p.x);
    put_f64(out, p.y);
    put_f64(out, p.theta);
}

#[inline]
fn put_rate(out: &mut Vec<u8>, r: &PoseRate) {
    put_f64(out, r.x);
    put_f64(out, r.y);
    put_f64(out, r.theta);
}

/// Reads little-endian fields off the front of a byte slice.
struct Reader<'a> {
    rest: &'a [u8],
}

impl Reader<'_> {
    fn bytes<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (head, rest) = self.rest.split_first_chunk::<N>()?;
        self.rest = rest;
        Some(*head)
    }

    fn u8(&mut self) -> Option<u8> {
        self.bytes::<1>().map(|[b]| b)
    }

    fn u16(&mut self) -> Option<u16> {
        self.bytes().map(u16::from_le_bytes)
    }

    fn u32(&mut self) -> Option<u32> {
        self.bytes().map(u32::from_le_bytes)
    }

    fn f64(&mut self) -> Option<f64> {
        self.bytes().map(f64::from_le_bytes)
    }

    fn pose(&mut self) -> Option<Pose> {
        Some(Pose::new(self.f64()?, self.f64()?, self.f64()?))
    }

    fn rate(&mut self) -> Option<PoseRate> {
        Some(PoseRate::new(self.f64()?, self.f64()?, self.f64()?))
    }

    fn leader(&mut self) -> Option<Message> {
        let seq = self.u32()?;
        let stamp = self.f64()?;
        let state = LeaderState {
            pose: self.pose()?,
            rate: self.rate()?,
            speed: self.f64()?,
        };
        Some(Message::Leader(LeaderMessage { seq, stamp, state }))
    }

    fn follower(&mut self) -> Option<Message> {
        let id = self.u16()?;
        let seq = self.u32()?;
        let stamp = self.f64()?;
        let estimate = LeaderEstimate {
            pose: self.pose()?,
            speed: self.f64()?,
        };
        let rate = self.rate()?;
        let hops = self.u8()?;
        Some(Message::Follower(FollowerMessage {
            id,
            seq,
            stamp,
            estimate,
            rate,
            hops,
        }))
    }

    fn pose_message(&mut self) -> Option<Message> {
        Some(Message::Pose(PoseMessage {
            robot: self.u16()?,
            seq: self.u32()?,
            stamp: self.f64()?,
            pose: self.pose()?,
        }))
    }

    fn twist(&mut self) -> Option<Twist> {
        Some(Twist {
            v: self.f64()?,
            omega: self.f64()?,
        })
    }

    fn reference(&mut self) -> Option<Message> {
        Some(Message::Reference(ReferenceMessage {
            seq: self.u32()?,
            stamp: self.f64()?,
            pose: self.pose()?,
            twist: self.twist()?,
        }))
    }

    fn surroundings(&mut self) -> Option<Message> {
        let robot = self.u16()?;
        let stamp = self.f64()?;
        let count = usize::from(self.u16()?);
        let mut poses = Vec::with_capacity(count.min(MAX_SURROUNDINGS));
        for _ in 0..count {
            poses.push(self.pose()?);
        }
        Some(Message::Surroundings(SurroundingsMessage {
            robot,
            stamp,
            poses,
        }))
    }

    /// A command, `safe` with its safety sample.
    fn command(&mut self, safe: bool) -> Option<Message> {
        let mut m = CommandMessage {
            robot: self.u16()?,
            seq: self.u32()?,
            stamp: self.f64()?,
            twist: self.twist()?,
            filter: FilterState {
                x: self.f64()?,
                theta: self.f64()?,
            },
            estimate: LeaderEstimate {
                pose: self.pose()?,
                speed: self.f64()?,
            },
            safety: None,
        };
        if safe {
            let nominal = self.twist()?;
            let flags = self.u8()?;
            m.safety = Some(SafetySample {
                nominal,
                changed: flags & FLAG_CHANGED != 0,
                infeasible: flags & FLAG_INFEASIBLE != 0,
                blocked: flags & FLAG_BLOCKED != 0,
            });
        }
        Some(Message::Command(m))
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// Values whose bits a lossy codec would change (subnormal, negative zero,
    /// extremes, a non-terminating binary fraction).
    pub(crate) fn leader_message() -> LeaderMessage {
        LeaderMessage {
            seq: 0xDEAD_BEEF,
            stamp: 12.345_678_901_234_567,
            state: LeaderState {
                pose: Pose::new(-0.0, f64::MIN_POSITIVE / 3.0, 1.0 / 3.0),
                rate: PoseRate::new(f64::MAX, -f64::MAX, std::f64::consts::PI),
                speed: -2.5e-300,
            },
        }
    }

    pub(crate) fn follower_message() -> FollowerMessage {
        FollowerMessage {
            id: 0xBEEF,
            seq: u32::MAX,
            stamp: 1e300,
            estimate: LeaderEstimate {
                pose: Pose::new(0.1, -0.2, 7.0 * std::f64::consts::PI),
                speed: 3.25,
            },
            rate: PoseRate::new(-1.0 / 7.0, 2e-310, -0.0),
            hops: 3,
        }
    }

    fn encoded(m: Message) -> Vec<u8> {
        let mut out = Vec::new();
        m.encode(&mut out);
        out
    }

    fn bits_leader(m: &LeaderMessage) -> Vec<u64> {
        let s = &m.state;
        [
            m.stamp,
            s.pose.x,
            s.pose.y,
            s.pose.theta,
            s.rate.x,
            s.rate.y,
            s.rate.theta,
            s.speed,
        ]
        .map(f64::to_bits)
        .to_vec()
    }

    fn bits_follower(m: &FollowerMessage) -> Vec<u64> {
        let e = &m.estimate;
        [
            m.stamp,
            e.pose.x,
            e.pose.y,
            e.pose.theta,
            e.speed,
            m.rate.x,
            m.rate.y,
            m.rate.theta,
        ]
        .map(f64::to_bits)
        .to_vec()
    }

    #[test]
    fn round_trip_is_bit_exact_for_both_kinds() {
        let l = leader_message();
        let bytes = encoded(Message::Leader(l));
        assert_eq!(bytes.len(), LEADER_LEN);
        assert_eq!(LEADER_LEN, 72);
        assert_eq!(&bytes[..4], &[b'F', b'M', VERSION, 0]);
        // seq is little endian right after the header.
        assert_eq!(&bytes[4..8], &[0xEF, 0xBE, 0xAD, 0xDE]);
        match Message::decode(&bytes) {
            Ok(Message::Leader(d)) => {
                assert_eq!(d.seq, l.seq);
                assert_eq!(bits_leader(&d), bits_leader(&l));
            }
            other => panic!("{other:?}"),
        }

        let f = follower_message();
        let bytes = encoded(Message::Follower(f));
        assert_eq!(bytes.len(), FOLLOWER_LEN);
        assert_eq!(FOLLOWER_LEN, 75);
        assert_eq!(&bytes[..6], &[b'F', b'M', VERSION, 1, 0xEF, 0xBE]);
        assert_eq!(bytes[FOLLOWER_LEN - 1], 3);
        match Message::decode(&bytes) {
            Ok(Message::Follower(d)) => {
                assert_eq!((d.id, d.seq, d.hops), (f.id, f.seq, f.hops));
                assert_eq!(bits_follower(&d), bits_follower(&f));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn encode_clears_and_reuses_the_buffer() {
        let mut out = vec![1, 2, 3];
        Message::Follower(follower_message()).encode(&mut out);
        let capacity = out.capacity();
        Message::Leader(leader_message()).encode(&mut out);
        assert_eq!(out.len(), LEADER_LEN);
        assert_eq!(out.capacity(), capacity);
        assert!(Message::decode(&out).is_ok());
    }

    pub(crate) fn pose_message() -> PoseMessage {
        PoseMessage {
            robot: 0x0102,
            seq: 9,
            stamp: 0.1 + 0.2,
            pose: Pose::new(-1e-320, 4.0e12, -std::f64::consts::FRAC_PI_3),
        }
    }

    fn reference_message() -> ReferenceMessage {
        ReferenceMessage {
            seq: 1,
            stamp: 2.0,
            pose: Pose::new(0.5, 1.0, std::f64::consts::FRAC_PI_4),
            twist: Twist {
                v: 3.0,
                omega: -0.0,
            },
        }
    }

    pub(crate) fn command_message() -> CommandMessage {
        CommandMessage {
            robot: 3,
            seq: 77,
            stamp: 10.0,
            twist: Twist {
                v: 1.0 / 3.0,
                omega: -2.0,
            },
            filter: FilterState {
                x: 0.25,
                theta: -f64::MIN_POSITIVE,
            },
            estimate: LeaderEstimate {
                pose: Pose::new(1.0, 2.0, 3.0),
                speed: 4.0,
            },
            safety: None,
        }
    }

    /// A command with its safety sample.
    pub(crate) fn safe_command_message() -> CommandMessage {
        CommandMessage {
            safety: Some(SafetySample {
                nominal: Twist {
                    v: -1.0 / 7.0,
                    omega: 2e-310,
                },
                changed: true,
                infeasible: false,
                blocked: true,
            }),
            ..command_message()
        }
    }

    /// Surroundings of three robots, with bits a lossy codec would change.
    pub(crate) fn surroundings_message() -> SurroundingsMessage {
        SurroundingsMessage {
            robot: 0x0203,
            stamp: 0.7 + 0.1,
            poses: vec![
                Pose::new(-0.0, 1.0 / 3.0, -7.0 * std::f64::consts::PI),
                Pose::new(f64::MIN_POSITIVE / 5.0, -1e300, 0.0),
                Pose::new(2.5, -2.5, f64::MAX),
            ],
        }
    }

    /// The offsets of `fields` consecutive `f64` from `first`.
    fn run_of(first: usize, fields: usize) -> Vec<usize> {
        (0..fields).map(|f| first + 8 * f).collect()
    }

    /// One message of every kind, with its kind byte, its length and the
    /// offsets of its `f64` fields (counted by hand from the table of the
    /// module's documentation).
    fn every_kind() -> Vec<(Message, u8, usize, Vec<usize>)> {
        let surroundings = surroundings_message();
        // `stamp` after `robot`; the poses after `count`.
        let mut offsets = vec![6];
        offsets.extend(run_of(16, 3 * surroundings.poses.len()));
        vec![
            (
                Message::Leader(leader_message()),
                0,
                LEADER_LEN,
                run_of(8, 8),
            ),
            (
                Message::Follower(follower_message()),
                1,
                FOLLOWER_LEN,
                run_of(10, 8),
            ),
            (Message::Pose(pose_message()), 2, POSE_LEN, run_of(10, 4)),
            (
                Message::Reference(reference_message()),
                3,
                REFERENCE_LEN,
                run_of(8, 6),
            ),
            (
                Message::Command(command_message()),
                4,
                COMMAND_LEN,
                run_of(10, 9),
            ),
            (Message::End { stamp: -7.5 }, 5, END_LEN, run_of(4, 1)),
            (
                Message::Command(safe_command_message()),
                7,
                SAFE_COMMAND_LEN,
                run_of(10, 11),
            ),
            (
                Message::Surroundings(surroundings),
                6,
                surroundings_len(3),
                offsets,
            ),
        ]
    }

    #[test]
    fn the_plant_interface_kinds_round_trip_bit_exactly() {
        assert_eq!(
            [POSE_LEN, REFERENCE_LEN, COMMAND_LEN, END_LEN],
            [42, 56, 82, 12]
        );
        assert_eq!((SURROUNDINGS_FIXED_LEN, surroundings_len(3)), (16, 88));
        for (m, kind, len, offsets) in every_kind() {
            let bytes = encoded(m.clone());
            assert_eq!(bytes.len(), len);
            // The follower's hops and the safe command's flags end them.
            let last = offsets.last().unwrap() + 8;
            assert_eq!(last, len - usize::from(kind == 1 || kind == 7));
            assert_eq!(&bytes[..4], &[b'F', b'M', VERSION, kind]);
            let decoded = Message::decode(&bytes).unwrap();
            assert_eq!(decoded.stamp().to_bits(), m.stamp().to_bits());
            // Bit-exact: the re-encoding of the decoded message is the same bytes.
            assert_eq!(encoded(decoded), bytes);
        }
        let bytes = encoded(Message::Pose(pose_message()));
        assert_eq!(&bytes[4..10], &[0x02, 0x01, 9, 0, 0, 0]);
        let bytes = encoded(Message::Command(command_message()));
        assert_eq!(&bytes[18..26], &(1.0f64 / 3.0).to_le_bytes());
        let bytes = encoded(Message::Command(safe_command_message()));
        assert_eq!(SAFE_COMMAND_LEN, 99);
        assert_eq!(
            &bytes[..COMMAND_LEN][4..],
            &encoded(Message::Command(command_message()))[4..]
        );
        assert_eq!(&bytes[82..90], &(-1.0f64 / 7.0).to_le_bytes());
        assert_eq!(bytes[98], 0b101);
        let bytes = encoded(Message::Surroundings(surroundings_message()));
        assert_eq!(&bytes[4..6], &[0x03, 0x02]);
        assert_eq!(&bytes[14..16], &[3, 0]);
        assert_eq!(&bytes[24..32], &(1.0f64 / 3.0).to_le_bytes());
    }

    #[test]
    fn every_safety_sample_round_trips() {
        for flags in 0..8u8 {
            let m = CommandMessage {
                safety: Some(SafetySample {
                    nominal: Twist {
                        v: f64::from(flags),
                        omega: -0.5,
                    },
                    changed: flags & 1 != 0,
                    infeasible: flags & 2 != 0,
                    blocked: flags & 4 != 0,
                }),
                ..command_message()
            };
            let bytes = encoded(Message::Command(m));
            assert_eq!((bytes[3], bytes[98]), (7, flags));
            assert_eq!(Message::decode(&bytes), Ok(Message::Command(m)));
        }
    }

    #[test]
    fn surroundings_of_any_count_round_trip() {
        for count in [0, 1, 17, MAX_SURROUNDINGS] {
            let m = SurroundingsMessage {
                robot: 1,
                stamp: 0.02 * count as f64,
                poses: (0..count)
                    .map(|k| Pose::new(k as f64, -(k as f64) / 3.0, 0.1))
                    .collect(),
            };
            let bytes = encoded(Message::Surroundings(m.clone()));
            assert_eq!(bytes.len(), surroundings_len(count));
            assert_eq!(Message::decode(&bytes), Ok(Message::Surroundings(m)));
        }
        // More than the most a message carries: the first ones are written.
        let m = SurroundingsMessage {
            robot: 2,
            stamp: 1.0,
            poses: vec![Pose::new(1.0, 2.0, 3.0); MAX_SURROUNDINGS + 5],
        };
        let bytes = encoded(Message::Surroundings(m.clone()));
        assert_eq!(bytes.len(), surroundings_len(MAX_SURROUNDINGS));
        match Message::decode(&bytes) {
            Ok(Message::Surroundings(d)) => {
                assert_eq!(d.poses[..], m.poses[..MAX_SURROUNDINGS]);
            }
            other => panic!("{other:?}"),
        }
    }

    /// Bad inputs paired with the error they must give.
    pub(crate) fn bad_inputs() -> Vec<(Vec<u8>, DecodeError)> {
        let mut cases = Vec::new();
        cases.push((b"hello, world".to_vec(), DecodeError::BadMagic));
        for (m, kind, len, offsets) in every_kind() {
            let good = encoded(m);
            for cut in 0..len {
                let e = if cut < HEADER_LEN {
                    DecodeError::TooShort { found: cut }
                } else if kind == KIND_SURROUNDINGS && cut < SURROUNDINGS_FIXED_LEN {
                    // Not even the count.
                    DecodeError::WrongLength {
                        kind,
                        expected: SURROUNDINGS_FIXED_LEN,
                        found: cut,
                    }
                } else {
                    DecodeError::WrongLength {
                        kind,
                        expected: len,
                        found: cut,
                    }
                };
                cases.push((good[..cut].to_vec(), e));
            }
            let mut trailing = good.clone();
            trailing.push(0);
            cases.push((
                trailing,
                DecodeError::WrongLength {
                    kind,
                    expected: len,
                    found: len + 1,
                },
            ));
            let mut v2 = good.clone();
            v2[2] = 2;
            cases.push((v2, DecodeError::UnsupportedVersion(2)));
            let mut magic = good.clone();
            magic[1] = b'X';
            cases.push((magic, DecodeError::BadMagic));
            let mut unknown = good.clone();
            unknown[3] = 8;
            cases.push((unknown, DecodeError::UnknownKind(8)));
            // A NaN or an infinity in each f64 field in turn.
            for &at in &offsets {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut b = good.clone();
                    b[at..at + 8].copy_from_slice(&bad.to_le_bytes());
                    cases.push((b, DecodeError::NonFinite));
                }
            }
        }
        // A safe command with a flag this codec does not know.
        let good = encoded(Message::Command(safe_command_message()));
        for bit in 3..8 {
            let mut b = good.clone();
            b[SAFE_COMMAND_LEN - 1] |= 1 << bit;
            let flags = b[SAFE_COMMAND_LEN - 1];
            cases.push((b, DecodeError::UnknownFlags(flags)));
        }
        // Surroundings whose count does not match their poses, or exceeds the
        // most a message carries.
        let good = encoded(Message::Surroundings(surroundings_message()));
        let with_count = |count: u16| {
            let mut b = good.clone();
            b[14..16].copy_from_slice(&count.to_le_bytes());
            b
        };
        let wrong = |count: usize| DecodeError::WrongLength {
            kind: KIND_SURROUNDINGS,
            expected: surroundings_len(count),
            found: good.len(),
        };
        for count in [0, 2, 4, 100] {
            cases.push((with_count(count), wrong(usize::from(count))));
        }
        let over = MAX_SURROUNDINGS + 1;
        for count in [over, usize::from(u16::MAX)] {
            let b = with_count(u16::try_from(count).unwrap());
            cases.push((b, DecodeError::TooManyPoses { count }));
        }
        // One pose short of its count, and one pose over it.
        let mut short = good.clone();
        short.truncate(good.len() - SURROUNDINGS_POSE_LEN);
        cases.push((
            short,
            DecodeError::WrongLength {
                kind: KIND_SURROUNDINGS,
                expected: good.len(),
                found: good.len() - SURROUNDINGS_POSE_LEN,
            },
        ));
        let mut long = good.clone();
        long.extend_from_slice(&[0; SURROUNDINGS_POSE_LEN]);
        cases.push((
            long,
            DecodeError::WrongLength {
                kind: KIND_SURROUNDINGS,
                expected: good.len(),
                found: good.len() + SURROUNDINGS_POSE_LEN,
            },
        ));
        cases
    }

    #[test]
    fn bad_bytes_give_the_right_error() {
        let cases = bad_inputs();
        assert!(cases.len() > 2 * 72);
        for (bytes, error) in cases {
            assert_eq!(Message::decode(&bytes), Err(error), "{bytes:?}");
        }
    }

    #[test]
    fn every_hops_value_and_id_decodes() {
        for hops in [0, 1, 254, NO_PATH] {
            let f = FollowerMessage {
                hops,
                id: 1,
                ..follower_message()
            };
            assert_eq!(
                Message::decode(&encoded(Message::Follower(f))),
                Ok(Message::Follower(f))
            );
        }
    }
}
