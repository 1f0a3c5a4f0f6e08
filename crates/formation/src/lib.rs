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
//! The folders are the layers of the method, each using only those above it;
//! section numbers are those of `docs/method.md`, the repository's reference
//! for the method:
//!
//! | layer | modules | what | method.md |
//! |---|---|---|---|
//! | [`model`] | `angle`, `trig`, `unicycle`, `arc`, `robot` | angles, vectorized heading vectors, the unicycle, arc kinematics, which robot | §1, §2 |
//! | [`team`] | `parallel`, `per_follower` | deterministic chunks over followers; parameters stored once | §13 |
//! | [`control`] | `tracking`, `shunting`, `formation_reference`, `law` | errors and controllers, the shunting filter, the formation point, **the per-robot law** | §3, §4, §7 |
//! | [`estimation`] | `graph`, `cholesky`, `estimator` | the communication graph and `H`, its sparse factor, the distributed estimator | §5, §6, §13 |
//! | [`transport`] | `Transport`, `network` | how agents' bytes travel; the simulated network | §9 |
//! | [`agent`] | `LeaderAgent`, `FollowerAgent`, `message`, `hold`, sources | one sampled-data agent per robot | §9 |
//! | [`dynamics`] | `layout`, `closed_loop`, `integrator` | the state vector, the whole team as one ODE, RK4/Euler | §8 |
//! | [`scenario`] | `raw`, `validate`, `expr`, `swarm`, `presets` | scenario files, generated swarms, the paper's experiments | §12 |
//! | [`metrics`] | `formation_error`, `separation`, `distribution`, `summary` | errors, peaks, convergence, the summary | §10 |
//! | [`sim`] | `simulation`, `system`, `sampled`, `benchmark` | the run driver, the sampled-data loop, the scale benchmark | §8, §9, §13 |
//! | [`io`] | `output` | `timeseries.csv` and `summary.json`, written whole or not at all | — |
//! | [`sweep`] | `file`, `seeds`, `execute`, `shard`, `results` | parameter sweeps of a base scenario: the sweep file, its runs and seeds, running them, shards, `results.csv`, resume and merge (docs/sweeps.md) | — |
//!
//! Every robot's command is computed by one law, [`control::law::Tracking`]
//! (its formation point or reference, its errors, its controller), from that
//! robot's local inputs only; the continuous closed loop, the sampled-data
//! agents and a deployed agent all call it, with the estimator's per-robot
//! laws ([`estimation::estimator::pose_rate`],
//! [`estimation::estimator::speed_rate`]), so the same code can run on a robot.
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
pub mod sweep;
pub mod team;
pub mod transport;
