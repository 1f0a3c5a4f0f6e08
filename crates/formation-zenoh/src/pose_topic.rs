//! What an agent believes of its ROS 2 pose topic (docs/method.md §18): the
//! newest plausible pose, with its stamp, from `nav_msgs/msg/Odometry` or
//! `geometry_msgs/msg/PoseStamped` messages.
//!
//! Anyone on the ROS 2 network can publish on a topic, so every message is
//! untrusted: bytes that do not decode as the topic's type are *malformed*;
//! a pose stamped no later than the newest one taken is *replayed* (or out of
//! order) and one stamped ahead of the agent's clock by more than the pose
//! timeout is *from the future* — both refused; everything is counted. A pose
//! stamped a little ahead (within the timeout: clocks of two machines that
//! disagree slightly) is taken, and its age counts as zero: the agent never
//! extrapolates a pose backwards in time.

use crate::clock::RunClock;
use crate::ros2::messages::{PoseType, decode_odometry, decode_pose_stamped};
use formation::model::unicycle::Pose;

/// A pose from the topic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StampedPose {
    /// Planar pose in the world frame (m, m, rad).
    pub pose: Pose,
    /// Its header stamp, ns since the UNIX epoch.
    pub stamp_ns: i128,
}

/// One agent's pose topic.
#[derive(Debug, Clone)]
pub struct PoseTopic {
    kind: PoseType,
    /// Run seconds: the pose timeout, also the bound on stamps ahead.
    timeout: f64,
    latest: Option<StampedPose>,
    /// Poses taken.
    pub received: u64,
    /// Bytes that were not a pose of the topic's type.
    pub malformed: u64,
    /// Poses replayed or from the future.
    pub refused: u64,
}

impl PoseTopic {
    /// A topic of `kind`, whose poses are too old after `timeout` s of run time.
    pub fn new(kind: PoseType, timeout: f64) -> Self {
        Self {
            kind,
            timeout,
            latest: None,
            received: 0,
            malformed: 0,
            refused: 0,
        }
    }

    /// Takes bytes received on the topic at run time `now` of `clock`.
    pub fn take(&mut self, bytes: &[u8], clock: &RunClock, now: f64) {
        let decoded = match self.kind {
            PoseType::Odometry => {
                decode_odometry(bytes).map(|m| (m.pose, i128::from(m.header.unix_ns())))
            }
            PoseType::PoseStamped => {
                decode_pose_stamped(bytes).map(|m| (m.pose, i128::from(m.header.unix_ns())))
            }
        };
        let Ok((pose, stamp_ns)) = decoded else {
            self.malformed += 1;
            return;
        };
        let replayed = self.latest.is_some_and(|l| stamp_ns <= l.stamp_ns);
        let ahead = clock.at_unix_ns(stamp_ns) - now;
        if replayed || ahead > self.timeout {
            self.refused += 1;
            return;
        }
        self.received += 1;
        self.latest = Some(StampedPose { pose, stamp_ns });
    }

    /// The newest pose taken, however old.
    pub fn latest(&self) -> Option<Pose> {
        self.latest.map(|l| l.pose)
    }

    /// The newest pose and its age at run time `now` (s, never negative), if
    /// it is not older than the timeout.
    pub fn fresh(&self, clock: &RunClock, now: f64) -> Option<(Pose, f64)> {
        let latest = self.latest?;
        let age = (now - clock.at_unix_ns(latest.stamp_ns)).max(0.0);
        (age <= self.timeout).then_some((latest.pose, age))
    }
}
