//! Deploying formation's agents over [Zenoh](https://zenoh.io): every robot's
//! agent in its own process, a plant-simulator world, and a launcher.
//!
//! - [`keys`]: the team's key expressions, all under `formation/<team>/`.
//! - [`session`]: opening a session — loopback-only by default.
//! - [`transport`]: [`transport::ZenohTransport`], the agents'
//!   [`formation::transport::Transport`] over Zenoh.
//! - [`agent`]: one robot's agent process; [`gate`]: what it believes of what
//!   it hears, and [`world_id`]: which world's poses.
//! - [`surroundings`]: what an agent senses around it, for its safety filter,
//!   held until the tick it is for.
//! - [`world`]: the plant simulator, which integrates every robot's kinematics
//!   in (scaled) real time and records the run like `formation run`.
//! - [`launch`]: the world and one agent process per robot on loopback.
//! - [`ros2`]: commands as ROS 2 `geometry_msgs/msg/Twist` for `rmw_zenoh`.
//! - [`secure`]: secured mode — the team's certificates (mutual TLS) and
//!   access control by certificate common name, default deny.

pub mod agent;
pub mod deployment;
pub mod gate;
pub mod inbox;
pub mod keys;
pub mod launch;
pub mod ros2;
pub mod secure;
pub mod session;
pub mod surroundings;
pub mod transport;
pub mod world;
pub mod world_id;
pub use zenoh;
