//! The JSON messages of `run.mcap`, shaped as their [`schemas`](crate::schemas)
//! say; serialized with `serde_json`, which writes each `f64` as the shortest
//! decimal that reads back as the same number (as `timeseries.csv` does).

use crate::quaternion::Quaternion;
use crate::time::Timestamp;
use serde::Serialize;

/// A vector, m (`foxglove.Vector3`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector3 {
    /// m
    pub x: f64,
    /// m
    pub y: f64,
    /// m
    pub z: f64,
}

/// A position and orientation (`foxglove.Pose`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// Position, m.
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// The pose at `(x, y, 0)` (m) with heading `theta` (rad) about `z`.
    pub fn planar(x: f64, y: f64, theta: f64) -> Self {
        Self {
            position: Vector3 { x, y, z: 0.0 },
            orientation: Quaternion::yaw(theta),
        }
    }
}

/// The pose of frame `child_frame_id` in frame `parent_frame_id`
/// (`foxglove.FrameTransform`): a point `p` of the child frame is
/// `translation + rotation · p` in the parent frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameTransform<'a> {
    /// Time since the run's start.
    pub timestamp: Timestamp,
    /// The parent frame.
    pub parent_frame_id: &'a str,
    /// The child frame.
    pub child_frame_id: &'a str,
    /// The child frame's origin in the parent frame, m.
    pub translation: Vector3,
    /// The child frame's orientation in the parent frame.
    pub rotation: Quaternion,
}

impl<'a> FrameTransform<'a> {
    /// The frame `child` of a robot at `(x, y)` (m) with heading `theta` (rad)
    /// in the frame `parent`, at `timestamp`.
    pub fn planar(
        timestamp: Timestamp,
        parent: &'a str,
        child: &'a str,
        x: f64,
        y: f64,
        theta: f64,
    ) -> Self {
        let pose = Pose::planar(x, y, theta);
        Self {
            timestamp,
            parent_frame_id: parent,
            child_frame_id: child,
            translation: pose.position,
            rotation: pose.orientation,
        }
    }
}

/// Poses in one frame at one time (`foxglove.PosesInFrame`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PosesInFrame<'a> {
    /// Time since the run's start.
    pub timestamp: Timestamp,
    /// The frame the poses are in.
    pub frame_id: &'a str,
    /// The poses.
    pub poses: &'a [Pose],
}

/// One robot's velocity (`formation.Command`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Command<'a> {
    /// The robot's frame name: `reference`, `leader` or `follower_<i>`.
    pub robot: &'a str,
    /// Linear speed along its heading, m/s.
    pub v: f64,
    /// Turn rate, counter-clockwise, rad/s.
    pub omega: f64,
}

/// The total formation error (`formation.FormationError`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FormationError {
    /// `E` (docs/method.md §10).
    #[serde(rename = "E")]
    pub e: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_transform_is_written_as_its_schema_names_it() {
        let t = FrameTransform::planar(
            Timestamp::of_nanoseconds(1_500_000_000),
            "world",
            "leader",
            1.25,
            -2.0,
            0.0,
        );
        assert_eq!(
            serde_json::to_string(&t).unwrap(),
            r#"{"timestamp":{"sec":1,"nsec":500000000},"parent_frame_id":"world","child_frame_id":"leader","translation":{"x":1.25,"y":-2.0,"z":0.0},"rotation":{"x":0.0,"y":0.0,"z":0.0,"w":1.0}}"#
        );
        let e = FormationError { e: 0.1 + 0.2 };
        assert_eq!(
            serde_json::to_string(&e).unwrap(),
            r#"{"E":0.30000000000000004}"#
        );
    }
}
