//! MCAP logs of formation runs: `run.mcap`, which Foxglove opens to show the
//! team moving, and which any MCAP reader can check against `timeseries.csv`.
//!
//! [`McapLog`] is a [`Recorder`](formation::sim::simulation::Recorder): every
//! output row of a run becomes, at log time `t` (the row's time, in
//! nanoseconds from the run's start at 0, **not** the Unix epoch), these
//! JSON-encoded messages ([`topics`], [`schemas`]):
//!
//! | topic | schema | per row |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransform` | one per robot: `world` → `reference`, `leader`, `follower_<i>` |
//! | `/formation/commands` | `formation.Command` | one per robot: its `(v, ω)` |
//! | `/formation/points` | `foxglove.PosesInFrame` | where each follower should be |
//! | `/formation/estimates` | `foxglove.PosesInFrame` | each follower's estimate of the leader |
//! | `/formation/error` | `formation.FormationError` | the total formation error `E` |
//!
//! and [`McapLog::log_twist`] adds the ROS 2 commands a deployment sees, as CDR
//! `geometry_msgs/msg/Twist` on `/robot<N>/cmd_vel`.
//!
//! Frames and units: the world frame of the scenario (`x` east, `y` north, `z`
//! up), metres, radians, seconds; a robot's frame has `x` forward, `y` to its
//! left and its origin at the robot's position, at `z = 0`. Values are the ones
//! `timeseries.csv` holds, bit for bit (both print the shortest decimal that
//! reads back as the same `f64`).

pub mod frames;
pub mod log;
pub mod messages;
pub mod quaternion;
pub mod schemas;
pub mod time;
pub mod topics;

pub use log::McapLog;
