//! Deploying formation's agents over [Zenoh](https://zenoh.io): every robot's
//! agent in its own process, a plant-simulator world, and a launcher.
//!
//! - [`keys`]: the team's key expressions, all under `formation/<team>/`.
//! - [`session`]: opening a session — loopback-only by default.
//! - [`transport`]: [`transport::ZenohTransport`], the agents'
//!   [`formation::transport::Transport`] over Zenoh.
//! - [`agent`]: one robot's agent process; [`gate`]: what it believes of what
//!   it hears, and [`world_id`]: which world's poses; [`pose_topic`]: its pose
//!   from ROS 2, [`neighbours`]: the other robots' for its safety filter, and
//!   [`clock`]: its own clock then.
//! - [`surroundings`]: what an agent senses around it, for its safety filter,
//!   held until the tick it is for.
//! - [`world`]: the plant simulator, which integrates every robot's kinematics
//!   in (scaled) real time and records the run like `formation run`.
//! - [`launch`]: the world and one agent process per robot on loopback;
//!   [`ros2_launch`]: a team on ROS 2 only — simulated robot drivers
//!   ([`robot`]) and agents on their own clocks — seen by an [`observer`].
//! - [`hosting`]: many robots in one process.
//! - [`ros2`]: ROS 2 on `rmw_zenoh`: its keys, CDR messages and graph tokens;
//!   [`presence`]: declaring a node in the ROS 2 graph.
//! - [`secure`]: secured mode — the team's certificates (mutual TLS) and
//!   access control by certificate common name, default deny.

pub mod agent;
pub mod clock;
pub mod deployment;
pub mod gate;
pub mod hosting;
pub mod inbox;
pub mod keys;
pub mod launch;
pub mod neighbours;
pub mod observer;
pub mod pose_topic;
pub mod presence;
pub mod report;
pub mod robot;
pub mod ros2;
pub mod ros2_launch;
pub mod secure;
pub mod session;
pub mod surroundings;
pub mod transport;
pub mod world;
pub mod world_id;
pub use zenoh;
