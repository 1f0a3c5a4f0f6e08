//! The ROS 2 messages this project reads and writes, as planar poses and
//! unicycle twists, with their DDS type names, type hashes and keys.
//!
//! **Frames and units** (REP-103, REP-105): metres, radians, seconds; `x`
//! forward, `y` left, `z` up; a heading is counter-clockwise from the world
//! `x` axis. An `Odometry` pose is in `header.frame_id` (the world, `odom` or
//! `map`), its twist in `child_frame_id` (the robot's body): `v = linear.x`,
//! `ω = angular.z`. Stamps are `builtin_interfaces/Time` — `sec` (`int32`) and
//! `nanosec` (`uint32`, below 10⁹) since the UNIX epoch.
//!
//! **Heading.** The yaw of the orientation quaternion `(x, y, z, w)`, once
//! normalised: `atan2(2(wz + xy), 1 − 2(y² + z²))`, in `(−π, π]` (roll and
//! pitch are ignored). A quaternion with a non-finite component, or whose
//! norm is not within 10⁻³ of 1, is refused.
//!
//! **Wire layout** (CDR, see [`super::cdr`]: offsets are from the start of the
//! payload, the 4-byte encapsulation header included, and alignment counts
//! from byte 4). Every message here starts with a `std_msgs/Header`:
//!
//! | field | type | at |
//! |---|---|---|
//! | `header.stamp.sec` | `int32` | 4 |
//! | `header.stamp.nanosec` | `uint32` | 8 |
//! | `header.frame_id` | string | 12: `uint32` length `L` (NUL included), then `L` bytes |
//!
//! then, for `nav_msgs/msg/Odometry`: `child_frame_id` (string, aligned to
//! 4); `pose.pose.position.{x,y,z}` and `pose.pose.orientation.{x,y,z,w}`
//! (7 `float64`, the first aligned to 8); `pose.covariance` (36 `float64`,
//! row-major 6×6 over `x, y, z`, rotation about `x, y, z`);
//! `twist.twist.linear.{x,y,z}`, `twist.twist.angular.{x,y,z}` (6 `float64`);
//! `twist.covariance` (36 `float64`). For `geometry_msgs/msg/PoseStamped`:
//! `pose.position` and `pose.orientation` (7 `float64`, aligned to 8). A
//! `geometry_msgs/msg/Twist` has no header: its 6 `float64` start at byte 4.
//!
//! **What is checked.** Every pose and twist component must be finite; the
//! covariances are read and skipped; frame ids are at most
//! [`MAX_FRAME_ID_LEN`] bytes of UTF-8; at most 3 bytes may follow the last
//! field (see [`super::cdr`]). Decoding never panics.

use super::cdr::{CdrError, Reader, Writer};
use formation::model::unicycle::{Pose, Twist};
use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// The DDS type name of `nav_msgs/msg/Odometry`.
pub const ODOMETRY_TYPE: &str = "nav_msgs::msg::dds_::Odometry_";
/// Its type hash (REP-2016) for ROS 2 Jazzy.
pub const ODOMETRY_HASH: &str =
    "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0";
/// The DDS type name of `geometry_msgs/msg/PoseStamped`.
pub const POSE_STAMPED_TYPE: &str = "geometry_msgs::msg::dds_::PoseStamped_";
/// Its type hash (REP-2016) for ROS 2 Jazzy.
pub const POSE_STAMPED_HASH: &str =
    "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8";
/// The longest frame id read or written, in bytes (its NUL excluded).
pub const MAX_FRAME_ID_LEN: usize = 256;
/// How far from 1 the norm of an orientation quaternion may be.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

const NS_PER_S: i64 = 1_000_000_000;

/// The key on which `rmw_zenoh` carries `topic` of `type_name` (with
/// `type_hash`) in `domain`: `<domain>/<fully qualified topic without its
/// leading />/<type_name>/<type_hash>`.
///
/// A `topic` that starts with `/` is absolute and ignores `namespace`; a
/// relative one is under `namespace` (`""` or `"/"` for the root, otherwise
/// like `/robot3`). Names must be valid ROS 2 names (no `~`, no
/// substitutions).
///
/// ```
/// use formation_zenoh::ros2::messages::{ODOMETRY_HASH, ODOMETRY_TYPE, topic_key};
/// let key = topic_key(0, "/robot3", "odom", ODOMETRY_TYPE, ODOMETRY_HASH);
/// assert_eq!(key, format!("0/robot3/odom/{ODOMETRY_TYPE}/{ODOMETRY_HASH}"));
/// let key = topic_key(0, "/robot3", "/mocap/robot3/pose", "T", "H");
/// assert_eq!(key, "0/mocap/robot3/pose/T/H");
/// ```
pub fn topic_key(
    domain: u32,
    namespace: &str,
    topic: &str,
    type_name: &str,
    type_hash: &str,
) -> String {
    let name = super::fully_qualified(namespace, topic);
    let name = name.trim_start_matches('/');
    format!("{domain}/{name}/{type_name}/{type_hash}")
}

/// Which message type a pose topic carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PoseType {
    /// `nav_msgs/msg/Odometry` (a robot's odometry or localisation).
    Odometry,
    /// `geometry_msgs/msg/PoseStamped` (motion capture).
    PoseStamped,
}

impl PoseType {
    /// The DDS type name, as in the topic's key.
    pub fn type_name(self) -> &'static str {
        match self {
            Self::Odometry => ODOMETRY_TYPE,
            Self::PoseStamped => POSE_STAMPED_TYPE,
        }
    }

    /// The type hash, as in the topic's key.
    pub fn type_hash(self) -> &'static str {
        match self {
            Self::Odometry => ODOMETRY_HASH,
            Self::PoseStamped => POSE_STAMPED_HASH,
        }
    }
}

impl fmt::Display for PoseType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Odometry => "odometry",
            Self::PoseStamped => "pose_stamped",
        })
    }
}

/// A pose type name that is neither `odometry` nor `pose_stamped`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error(
    "unknown pose message type `{0}`: expected `odometry` (nav_msgs/msg/Odometry) or `pose_stamped` (geometry_msgs/msg/PoseStamped)"
)]
pub struct UnknownPoseType(pub String);

impl FromStr for PoseType {
    type Err = UnknownPoseType;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "odometry" => Ok(Self::Odometry),
            "pose_stamped" => Ok(Self::PoseStamped),
            other => Err(UnknownPoseType(other.to_owned())),
        }
    }
}

/// A `std_msgs/msg/Header`: its stamp and frame.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Header {
    /// Seconds since the UNIX epoch.
    pub sec: i32,
    /// Nanoseconds past `sec`, below 10⁹.
    pub nanosec: u32,
    /// The frame the message's data is in.
    pub frame_id: String,
}

impl Header {
    /// A header stamped `unix_ns` ns since the UNIX epoch, if its seconds fit
    /// an `int32` (until 2038-01-19).
    pub fn at_unix_ns(unix_ns: i64, frame_id: impl Into<String>) -> Option<Self> {
        let sec = i32::try_from(unix_ns.div_euclid(NS_PER_S)).ok()?;
        // In 0..10⁹.
        let nanosec = unix_ns.rem_euclid(NS_PER_S) as u32;
        Some(Self {
            sec,
            nanosec,
            frame_id: frame_id.into(),
        })
    }

    /// The stamp in ns since the UNIX epoch (exact: every stamp fits).
    pub fn unix_ns(&self) -> i64 {
        i64::from(self.sec) * NS_PER_S + i64::from(self.nanosec)
    }
}

/// A planar `nav_msgs/msg/Odometry`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Odometry {
    /// Stamp and the frame of the pose.
    pub header: Header,
    /// The frame of the twist: the robot's body.
    pub child_frame_id: String,
    /// Position and heading in `header.frame_id`.
    pub pose: Pose,
    /// Forward speed and yaw rate in `child_frame_id`.
    pub twist: Twist,
}

/// A planar `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PoseStamped {
    /// Stamp and the frame of the pose.
    pub header: Header,
    /// Position and heading in `header.frame_id`.
    pub pose: Pose,
}

/// Why a payload is not a message of the expected type.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DecodeError {
    /// Not well-formed CDR of the message's layout.
    #[error(transparent)]
    Cdr(#[from] CdrError),
    /// A stamp's `nanosec` of 10⁹ or more.
    #[error("header.stamp.nanosec at byte {offset} is {nanosec}, not below 10^9")]
    Nanosec {
        /// Offset of the field.
        offset: usize,
        /// The value read.
        nanosec: u32,
    },
    /// An orientation that is not a unit quaternion.
    #[error("orientation at byte {offset} has norm {norm}, not within 1e-3 of 1")]
    NotUnitQuaternion {
        /// Offset of its `x`.
        offset: usize,
        /// Its norm.
        norm: f64,
    },
}

fn read_header(r: &mut Reader<'_>) -> Result<Header, DecodeError> {
    let sec = r.read_i32("header.stamp.sec")?;
    let offset = r.offset();
    let nanosec = r.read_u32("header.stamp.nanosec")?;
    if i64::from(nanosec) >= NS_PER_S {
        return Err(DecodeError::Nanosec { offset, nanosec });
    }
    let frame_id = r.read_string(MAX_FRAME_ID_LEN, "header.frame_id")?;
    Ok(Header {
        sec,
        nanosec,
        frame_id,
    })
}

/// The planar part of a `geometry_msgs/Pose`, whose 7 fields are named in
/// `fields`.
fn read_pose(r: &mut Reader<'_>, fields: &[&'static str; 7]) -> Result<Pose, DecodeError> {
    let x = r.read_finite_f64(fields[0])?;
    let y = r.read_finite_f64(fields[1])?;
    r.read_finite_f64(fields[2])?;
    // Padded to 8 like every float64: orientation.x starts where z ends.
    let offset = r.offset();
    let mut q = [0.0; 4];
    for (component, field) in q.iter_mut().zip(&fields[3..]) {
        *component = r.read_finite_f64(field)?;
    }
    let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err(DecodeError::NotUnitQuaternion { offset, norm });
    }
    let [qx, qy, qz, qw] = q.map(|c| c / norm);
    let theta = f64::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
    Ok(Pose { x, y, theta })
}

/// The unicycle part of a `geometry_msgs/Twist`, whose 6 fields are named in
/// `fields`.
fn read_twist(r: &mut Reader<'_>, fields: &[&'static str; 6]) -> Result<Twist, DecodeError> {
    let mut c = [0.0; 6];
    for (component, field) in c.iter_mut().zip(fields) {
        *component = r.read_finite_f64(field)?;
    }
    Ok(Twist {
        v: c[0],
        omega: c[5],
    })
}

/// Decodes a CDR `nav_msgs/msg/Odometry` (layout in the [module docs](self)).
pub fn decode_odometry(payload: &[u8]) -> Result<Odometry, DecodeError> {
    let mut r = Reader::new(payload)?;
    let header = read_header(&mut r)?;
    let child_frame_id = r.read_string(MAX_FRAME_ID_LEN, "child_frame_id")?;
    let pose = read_pose(
        &mut r,
        &[
            "pose.pose.position.x",
            "pose.pose.position.y",
            "pose.pose.position.z",
            "pose.pose.orientation.x",
            "pose.pose.orientation.y",
            "pose.pose.orientation.z",
            "pose.pose.orientation.w",
        ],
    )?;
    r.read_f64_array::<36>("pose.covariance")?;
    let twist = read_twist(
        &mut r,
        &[
            "twist.twist.linear.x",
            "twist.twist.linear.y",
            "twist.twist.linear.z",
            "twist.twist.angular.x",
            "twist.twist.angular.y",
            "twist.twist.angular.z",
        ],
    )?;
    r.read_f64_array::<36>("twist.covariance")?;
    r.finish()?;
    Ok(Odometry {
        header,
        child_frame_id,
        pose,
        twist,
    })
}

/// Encodes `odometry` as a CDR (`CDR_LE`) `nav_msgs/msg/Odometry`: position
/// `(x, y, 0)`, orientation `(0, 0, sin θ/2, cos θ/2)`, twist `linear =
/// (v, 0, 0)`, `angular = (0, 0, ω)`, covariances 0. Values are written as
/// given; a frame id longer than [`MAX_FRAME_ID_LEN`] or with a NUL byte is
/// refused.
pub fn encode_odometry(odometry: &Odometry) -> Result<Vec<u8>, CdrError> {
    let mut w = Writer::new();
    w.write_i32(odometry.header.sec);
    w.write_u32(odometry.header.nanosec);
    w.write_string(&odometry.header.frame_id, MAX_FRAME_ID_LEN)?;
    w.write_string(&odometry.child_frame_id, MAX_FRAME_ID_LEN)?;
    let Pose { x, y, theta } = odometry.pose;
    let (sin, cos) = (theta / 2.0).sin_cos();
    w.write_f64_array(&[x, y, 0.0, 0.0, 0.0, sin, cos]);
    w.write_f64_array(&[0.0; 36]);
    let Twist { v, omega } = odometry.twist;
    w.write_f64_array(&[v, 0.0, 0.0, 0.0, 0.0, omega]);
    w.write_f64_array(&[0.0; 36]);
    Ok(w.into_bytes())
}

/// Decodes a CDR `geometry_msgs/msg/PoseStamped` (layout in the
/// [module docs](self)).
pub fn decode_pose_stamped(payload: &[u8]) -> Result<PoseStamped, DecodeError> {
    let mut r = Reader::new(payload)?;
    let header = read_header(&mut r)?;
    let pose = read_pose(
        &mut r,
        &[
            "pose.position.x",
            "pose.position.y",
            "pose.position.z",
            "pose.orientation.x",
            "pose.orientation.y",
            "pose.orientation.z",
            "pose.orientation.w",
        ],
    )?;
    r.finish()?;
    Ok(PoseStamped { header, pose })
}

/// Decodes a CDR `geometry_msgs/msg/Twist` into `(v, ω) = (linear.x,
/// angular.z)`; all six components must be finite. The inverse of
/// [`super::encode_twist`] (key: [`super::TWIST_TYPE`],
/// [`super::TWIST_HASH`]).
pub fn decode_twist(payload: &[u8]) -> Result<Twist, DecodeError> {
    let mut r = Reader::new(payload)?;
    let twist = read_twist(
        &mut r,
        &[
            "linear.x",
            "linear.y",
            "linear.z",
            "angular.x",
            "angular.y",
            "angular.z",
        ],
    )?;
    r.finish()?;
    Ok(twist)
}

#[cfg(test)]
mod tests {
    use super::super::encode_twist;
    use super::*;
    use proptest::prelude::*;
    use serde_json::Value;

    const ODOMETRY: &str = include_str!("../../tests/data/ros2/odometry.hex");
    const ODOMETRY_BE: &str = include_str!("../../tests/data/ros2/odometry_be.hex");
    const ODOMETRY_ENCODED: &str = include_str!("../../tests/data/ros2/odometry_encoded.hex");
    const POSE_STAMPED: &str = include_str!("../../tests/data/ros2/pose_stamped.hex");
    const TWIST: &str = include_str!("../../tests/data/ros2/twist.hex");
    const VALUES: &str = include_str!("../../tests/data/ros2/values.json");

    /// The bytes of a fixture: hex pairs separated by whitespace, `#` to the
    /// end of a line is a comment.
    fn hex(text: &str) -> Vec<u8> {
        let digits: String = text
            .lines()
            .map(|line| line.split('#').next().unwrap_or(""))
            .flat_map(|line| line.split_whitespace())
            .collect();
        assert_eq!(digits.len() % 2, 0, "odd number of hex digits");
        (0..digits.len())
            .step_by(2)
            .map(|k| u8::from_str_radix(&digits[k..k + 2], 16).expect("hex digit"))
            .collect()
    }

    fn values(name: &str) -> Value {
        let all: Value = serde_json::from_str(VALUES).expect("values.json");
        all[name].clone()
    }

    fn f(v: &Value) -> f64 {
        v.as_f64().expect("a number")
    }

    fn fixtures() -> Vec<(&'static str, Vec<u8>)> {
        vec![
            ("odometry", hex(ODOMETRY)),
            ("odometry_be", hex(ODOMETRY_BE)),
            ("odometry_encoded", hex(ODOMETRY_ENCODED)),
            ("pose_stamped", hex(POSE_STAMPED)),
            ("twist", hex(TWIST)),
        ]
    }

    fn check_header(header: &Header, message: &Value, planar: &Value) {
        let h = &message["header"];
        assert_eq!(i64::from(header.sec), h["stamp"]["sec"].as_i64().unwrap());
        assert_eq!(
            i64::from(header.nanosec),
            h["stamp"]["nanosec"].as_i64().unwrap()
        );
        assert_eq!(header.frame_id, h["frame_id"].as_str().unwrap());
        assert_eq!(header.unix_ns(), planar["unix_ns"].as_i64().unwrap());
    }

    fn check_pose(pose: Pose, position: &Value, planar: &Value) {
        // Positions are copied bit for bit; the heading goes through atan2.
        assert_eq!(pose.x, f(&position["x"]));
        assert_eq!(pose.y, f(&position["y"]));
        assert_eq!(pose.x, f(&planar["x"]));
        assert_eq!(pose.y, f(&planar["y"]));
        assert!(
            (pose.theta - f(&planar["theta"])).abs() < 1e-12,
            "θ = {} against {}",
            pose.theta,
            planar["theta"]
        );
    }

    #[test]
    fn odometry_fixtures_decode_to_their_values() {
        for name in ["odometry", "odometry_be", "odometry_encoded"] {
            let bytes = hex(match name {
                "odometry" => ODOMETRY,
                "odometry_be" => ODOMETRY_BE,
                _ => ODOMETRY_ENCODED,
            });
            let expected = values(name);
            let (message, planar) = (&expected["message"], &expected["planar"]);
            let odometry = decode_odometry(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
            check_header(&odometry.header, message, planar);
            assert_eq!(
                odometry.child_frame_id,
                message["child_frame_id"].as_str().unwrap()
            );
            check_pose(odometry.pose, &message["pose"]["pose"]["position"], planar);
            let twist = &message["twist"]["twist"];
            assert_eq!(odometry.twist.v, f(&twist["linear"]["x"]));
            assert_eq!(odometry.twist.omega, f(&twist["angular"]["z"]));
            assert_eq!(odometry.twist.v, f(&planar["v"]));
            assert_eq!(odometry.twist.omega, f(&planar["omega"]));
        }
        // A heading near π on the wire: the fixture's 3.12 rad.
        let odometry = decode_odometry(&hex(ODOMETRY)).unwrap();
        assert!((odometry.pose.theta - 3.12).abs() < 1e-12);
        assert_eq!(odometry.header.frame_id, "robot_3/odom");
        assert_eq!(odometry.child_frame_id, "robot_3/base_footprint");
    }

    #[test]
    fn encode_odometry_matches_the_hand_built_vector() {
        let planar = &values("odometry_encoded")["planar"];
        let odometry = Odometry {
            header: Header::at_unix_ns(planar["unix_ns"].as_i64().unwrap(), "world").unwrap(),
            child_frame_id: "robot_12/base_link".to_owned(),
            pose: Pose {
                x: f(&planar["x"]),
                y: f(&planar["y"]),
                theta: f(&planar["theta"]),
            },
            twist: Twist {
                v: f(&planar["v"]),
                omega: f(&planar["omega"]),
            },
        };
        assert_eq!(odometry.header.sec, 1_718_000_001);
        assert_eq!(odometry.header.nanosec, 5);
        let bytes = encode_odometry(&odometry).unwrap();
        assert_eq!(bytes, hex(ODOMETRY_ENCODED));
        let back = decode_odometry(&bytes).unwrap();
        assert_eq!(back.header, odometry.header);
        assert!((back.pose.theta - odometry.pose.theta).abs() < 1e-12);
    }

    #[test]
    fn encode_odometry_refuses_bad_frame_ids() {
        let mut odometry = Odometry {
            child_frame_id: "a\0b".to_owned(),
            ..Odometry::default()
        };
        assert!(matches!(
            encode_odometry(&odometry),
            Err(CdrError::StringEmbeddedNul { .. })
        ));
        odometry.child_frame_id = "x".repeat(MAX_FRAME_ID_LEN + 1);
        assert!(matches!(
            encode_odometry(&odometry),
            Err(CdrError::StringTooLong { .. })
        ));
        odometry.child_frame_id = "x".repeat(MAX_FRAME_ID_LEN);
        let bytes = encode_odometry(&odometry).unwrap();
        assert_eq!(decode_odometry(&bytes).unwrap().child_frame_id.len(), 256);
    }

    #[test]
    fn pose_stamped_fixture_decodes_to_its_values() {
        let expected = values("pose_stamped");
        let (message, planar) = (&expected["message"], &expected["planar"]);
        let pose = decode_pose_stamped(&hex(POSE_STAMPED)).unwrap();
        check_header(&pose.header, message, planar);
        check_pose(pose.pose, &message["pose"]["position"], planar);
        // The fixture's quaternion has w < 0 (it is −q for the yaw −3.13).
        assert!(f(&message["pose"]["orientation"]["w"]) < 0.0);
        assert!((pose.pose.theta + 3.13).abs() < 1e-12);
        assert_eq!(pose.header.nanosec, 999_999_999);
    }

    #[test]
    fn twist_fixture_decodes_and_inverts_encode_twist() {
        let planar = &values("twist")["planar"];
        let twist = decode_twist(&hex(TWIST)).unwrap();
        assert_eq!(twist.v, f(&planar["v"]));
        assert_eq!(twist.omega, f(&planar["omega"]));
        let command = Twist {
            v: -0.7,
            omega: 2.5,
        };
        assert_eq!(decode_twist(&encode_twist(command)).unwrap(), command);
    }

    #[test]
    fn decoders_refuse_the_wrong_type() {
        let odometry = hex(ODOMETRY);
        let pose = hex(POSE_STAMPED);
        let twist = hex(TWIST);
        assert!(decode_pose_stamped(&odometry).is_err());
        assert!(decode_twist(&odometry).is_err());
        assert!(decode_odometry(&pose).is_err());
        assert!(decode_twist(&pose).is_err());
        assert!(decode_odometry(&twist).is_err());
        assert!(decode_pose_stamped(&twist).is_err());
    }

    /// `bytes` with the `float64` at payload offset `at` replaced.
    fn with_f64(bytes: &[u8], at: usize, value: f64) -> Vec<u8> {
        let mut out = bytes.to_vec();
        out[at..at + 8].copy_from_slice(&value.to_le_bytes());
        out
    }

    #[test]
    fn bad_values_are_refused_with_their_place() {
        let pose = hex(POSE_STAMPED);
        // Offsets from the fixture's annotations.
        let err = decode_pose_stamped(&with_f64(&pose, 36, f64::NAN)).unwrap_err();
        assert!(matches!(
            err,
            DecodeError::Cdr(CdrError::NonFinite {
                offset: 36,
                field: "pose.position.y",
                ..
            })
        ));
        let err = decode_pose_stamped(&with_f64(&pose, 68, 0.9)).unwrap_err();
        assert!(
            matches!(err, DecodeError::NotUnitQuaternion { offset: 52, norm } if (norm - 0.9).abs() < 1e-3),
            "{err}"
        );
        assert!(err.to_string().contains("byte 52"), "{err}");
        let err = decode_pose_stamped(&with_f64(&pose, 60, f64::INFINITY)).unwrap_err();
        assert!(
            err.to_string().contains("pose.orientation.y at byte 60"),
            "{err}"
        );

        let mut late = pose.clone();
        late[8..12].copy_from_slice(&1_000_000_000u32.to_le_bytes());
        assert_eq!(
            decode_pose_stamped(&late).unwrap_err(),
            DecodeError::Nanosec {
                offset: 8,
                nanosec: 1_000_000_000
            }
        );

        let twist = hex(TWIST);
        let err = decode_twist(&with_f64(&twist, 20, f64::NEG_INFINITY)).unwrap_err();
        assert!(err.to_string().contains("linear.z at byte 20"), "{err}");

        let mut long = twist.clone();
        long.extend_from_slice(&[0; 4]);
        assert!(matches!(
            decode_twist(&long),
            Err(DecodeError::Cdr(CdrError::TrailingBytes {
                offset: 52,
                count: 4
            }))
        ));
        long.truncate(52 + 3);
        assert!(decode_twist(&long).is_ok());
    }

    #[test]
    fn every_truncation_is_an_error() {
        for (name, bytes) in fixtures() {
            for len in 0..bytes.len() {
                let cut = &bytes[..len];
                let result = if name.starts_with("odometry") {
                    decode_odometry(cut).map(drop)
                } else if name == "pose_stamped" {
                    decode_pose_stamped(cut).map(drop)
                } else {
                    decode_twist(cut).map(drop)
                };
                assert!(result.is_err(), "{name} cut to {len} bytes decoded");
            }
        }
    }

    fn decode_all(bytes: &[u8]) {
        let _ = decode_odometry(bytes);
        let _ = decode_pose_stamped(bytes);
        let _ = decode_twist(bytes);
    }

    proptest! {
        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..800)) {
            decode_all(&bytes);
            let mut framed = vec![0x00, 0x01, 0x00, 0x00];
            framed.extend_from_slice(&bytes);
            decode_all(&framed);
        }

        #[test]
        fn corrupted_fixtures_never_panic(
            which in 0usize..5,
            edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        ) {
            let mut bytes = fixtures().swap_remove(which).1;
            for (at, value) in edits {
                let at = at.index(bytes.len());
                bytes[at] = value;
            }
            decode_all(&bytes);
        }
    }

    #[test]
    fn pose_types_parse_and_name_their_messages() {
        assert_eq!("odometry".parse(), Ok(PoseType::Odometry));
        assert_eq!("pose_stamped".parse(), Ok(PoseType::PoseStamped));
        let err = "Odometry".parse::<PoseType>().unwrap_err().to_string();
        assert!(
            err.contains("`odometry`") && err.contains("`pose_stamped`"),
            "{err}"
        );
        for t in [PoseType::Odometry, PoseType::PoseStamped] {
            assert_eq!(t.to_string().parse(), Ok(t));
        }
        assert_eq!(PoseType::Odometry.type_name(), ODOMETRY_TYPE);
        assert_eq!(PoseType::Odometry.type_hash(), ODOMETRY_HASH);
        assert_eq!(PoseType::PoseStamped.type_name(), POSE_STAMPED_TYPE);
        assert_eq!(PoseType::PoseStamped.type_hash(), POSE_STAMPED_HASH);
    }

    #[test]
    fn keys_follow_rmw_zenoh() {
        // rmw_zenoh docs/design.md, "Topic and Service name mapping to Zenoh
        // key expressions", the `demo_nodes_cpp` examples.
        let hash = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18";
        let string = "std_msgs::msg::dds_::String_";
        assert_eq!(
            topic_key(0, "", "chatter", string, hash),
            "0/chatter/std_msgs::msg::dds_::String_/RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
        );
        assert_eq!(
            topic_key(0, "/robot1", "chatter", string, hash),
            "0/robot1/chatter/std_msgs::msg::dds_::String_/RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
        );
        assert_eq!(
            topic_key(0, "/robot1", "/chatter", string, hash),
            topic_key(0, "/", "chatter", string, hash)
        );
        assert_eq!(
            topic_key(4, "/", "odom", ODOMETRY_TYPE, ODOMETRY_HASH),
            format!("4/odom/{ODOMETRY_TYPE}/{ODOMETRY_HASH}")
        );
    }

    #[test]
    fn headers_convert_unix_ns_both_ways() {
        let h = Header::at_unix_ns(-1, "f").unwrap();
        assert_eq!((h.sec, h.nanosec), (-1, 999_999_999));
        assert_eq!(h.unix_ns(), -1);
        let max = Header {
            sec: i32::MAX,
            nanosec: 999_999_999,
            frame_id: String::new(),
        };
        assert_eq!(Header::at_unix_ns(max.unix_ns(), "").unwrap(), max);
        assert_eq!(Header::at_unix_ns(max.unix_ns() + 1, ""), None);
    }
}
