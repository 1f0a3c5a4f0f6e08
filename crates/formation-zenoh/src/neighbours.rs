//! What an agent on ROS 2 senses around it, for its safety filter
//! (docs/method.md §14, §18): the other robots' pose topics, as its own
//! ([`PoseTopic`]: untrusted, counted), and at a tick the poses of those whose
//! look-ahead point is within the sensing radius of its own — the rule the
//! plant senses by ([`formation::dynamics::safety::TeamSafety`]).
//!
//! A robot whose newest pose is older than the pose timeout is not sensed;
//! a tick at which a robot sensed before is so dropped is counted *stale*:
//! the filter then knows less than it did, which the deployment's log and
//! report say (unlike the world's surroundings, a lost pose here cannot be
//! replaced by an earlier one without moving a robot back in time).

use crate::clock::RunClock;
use crate::pose_topic::PoseTopic;
use crate::ros2::messages::PoseType;
use formation::control::safety::filter::SafetyFilter;
use formation::model::unicycle::Pose;

/// The other robots' poses, by team number.
#[derive(Debug, Clone)]
pub struct Neighbours {
    filter: SafetyFilter,
    topics: Vec<(usize, PoseTopic)>,
    sensed: Vec<Pose>,
    /// Ticks at which a robot heard before had no fresh pose.
    pub stale_ticks: u64,
    /// The first such tick, s.
    pub first_stale_at: Option<f64>,
}

impl Neighbours {
    /// The robots `robots` (team numbers, not the agent's own) on topics of
    /// `kind`, stale after `timeout` s; sensed as `filter` senses.
    pub fn new(filter: SafetyFilter, robots: &[usize], kind: PoseType, timeout: f64) -> Self {
        Self {
            filter,
            topics: robots
                .iter()
                .map(|&r| (r, PoseTopic::new(kind, timeout)))
                .collect(),
            sensed: Vec::new(),
            stale_ticks: 0,
            first_stale_at: None,
        }
    }

    /// Takes bytes received on robot `robot`'s pose topic.
    pub fn take(&mut self, robot: usize, bytes: &[u8], clock: &RunClock, now: f64) {
        if let Some((_, topic)) = self.topics.iter_mut().find(|(r, _)| *r == robot) {
            topic.take(bytes, clock, now);
        }
    }

    /// The poses sensed at `now` by a robot at `own`.
    pub fn at(&mut self, own: &Pose, clock: &RunClock, now: f64) -> &[Pose] {
        let [x, y] = self.filter.point(own);
        self.sensed.clear();
        let mut lost = false;
        for (_, topic) in &self.topics {
            match topic.fresh(clock, now) {
                Some((pose, _)) => {
                    let [px, py] = self.filter.point(&pose);
                    if self.filter.senses((px - x).powi(2) + (py - y).powi(2)) {
                        self.sensed.push(pose);
                    }
                }
                None => lost |= topic.latest().is_some(),
            }
        }
        if lost {
            self.stale_ticks += 1;
            self.first_stale_at.get_or_insert(now);
        }
        &self.sensed
    }

    /// Poses taken, refused, and bytes that were not poses, over all topics.
    pub fn counts(&self) -> [u64; 3] {
        self.topics.iter().fold([0; 3], |[a, b, c], (_, t)| {
            [a + t.received, b + t.refused, c + t.malformed]
        })
    }
}
