//! # formation
//!
//! Distributed leader–follower formation control of nonholonomic (unicycle)
//! robots: a leader tracks a virtual reference robot with a backstepping
//! controller; each follower estimates the leader's pose and speed with a
//! distributed estimator over an undirected communication graph, and tracks its
//! place in the formation with a "bioinspired" backstepping controller whose
//! errors pass through Grossberg's shunting model, so that its commands stay
//! bounded and smooth.
//!
//! The modules follow the method:
//!
//! | module | what | SPEC |
//! |---|---|---|
//! | [`angle`] | `wrap`, `sinc` | §2 |
//! | [`unicycle`] | poses, twists, kinematics | §1 |
//! | [`tracking`] | tracking errors, backstepping and bioinspired laws | §2, §4, §8 |
//! | [`shunting`] | the shunting neural filter | §3 |
//! | [`graph`] | the communication graph and `H` | §5 |
//! | [`cholesky`] | the sparse Cholesky factor of `H` and its parallel solve | §6 |
//! | [`estimator`] | the distributed estimator of the leader's state | §6 |
//! | [`formation_reference`] | each follower's formation point | §7 |
//! | [`closed_loop`], [`integrator`] | the whole system and RK4/Euler | §9 |
//! | [`parallel`] | deterministic parallelism over robots | §9 |
//! | [`per_follower`] | parameters stored once when all followers share them | — |
//! | [`metrics`] | errors, peaks, convergence, the summary | §10, §12 |
//! | [`separation`] | the minimum separation between robots in `O(n)` | §10 |
//! | [`distribution`] | per-follower distributions for large teams | §12 |
//! | [`scenario`], [`presets`] | scenario files, generated swarms, the paper's experiments | §11, §13 |
//! | [`simulation`], [`output`] | the run loop, CSV and JSON outputs | §9, §12 |
//! | [`network`] | the simulated network: latency, jitter, loss, failures, sensing noise | §6 (agents) |
//! | [`sampled`] | sampled-data agents over a simulated network | §6 (agents) |
//! | [`benchmark`] | the scale benchmark and its hardware floor | — |
//! | [`agent`] | per-robot sampled-data agents, their message codec and transport | §4–§8 |
//!
//! "SPEC" is the project's specification of the method; `docs/method.md` in the
//! repository explains it. Per-robot laws ([`tracking::Controller::control`],
//! [`estimator::pose_rate`], [`estimator::speed_rate`],
//! [`formation_reference::follower_reference`]) are pure functions of one robot's
//! local inputs, so the same code can run on a robot.
//!
//! ```
//! use formation::{scenario::presets, sim::simulation::{Discard, Simulation}};
//! let mut scenario = presets::find("paper-formation").unwrap().scenario().unwrap();
//! scenario.duration = 1.0;
//! let summary = Simulation::new(&scenario).unwrap().run(&mut Discard).unwrap();
//! assert_eq!(summary.steps, 1000);
//! ```

pub mod agent;
pub mod control;
pub mod dynamics;
pub mod estimation;
pub mod io;
pub mod metrics;
pub mod model;
pub mod scenario;
pub mod sim;
pub mod team;
pub mod transport;
