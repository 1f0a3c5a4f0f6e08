//! The first stage of loading a scenario: serde structs as close to the TOML as
//! possible (docs/scenario-format.md §3). Unknown keys are errors; values are
//! checked in [`super::validate`].

use serde::Deserialize;
use serde::de::{self, Visitor};
use std::fmt;
use toml::Spanned;

/// A real number as written: a TOML number or a string holding an expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Real {
    /// A TOML float or integer.
    Number(f64),
    /// An expression such as `"pi/3"`.
    Expression(String),
}

impl<'de> Deserialize<'de> for Real {
    fn deserialize<D: de::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct RealVisitor;
        impl Visitor<'_> for RealVisitor {
            type Value = Real;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an expression string")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Real, E> {
                Ok(Real::Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Real, E> {
                Ok(Real::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Real, E> {
                Ok(Real::Number(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Real, E> {
                Ok(Real::Expression(v.to_owned()))
            }
        }
        deserializer.deserialize_any(RealVisitor)
    }
}

pub type SReal = Spanned<Real>;
pub type SReals = Spanned<Vec<SReal>>;
pub type SIndices = Spanned<Vec<Spanned<i64>>>;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorName {
    Rk4,
    Euler,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LeaderControllerName {
    Bioinspired,
    Backstepping,
    OpenLoop,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FollowerControllerName {
    Bioinspired,
    Backstepping,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeName {
    Distributed,
    Global,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeadingName {
    Leader,
    Path,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    pub name: Option<Spanned<String>>,
    pub description: Option<String>,
    pub duration: SReal,
    pub dt: Option<SReal>,
    pub sample: Option<SReal>,
    pub integrator: Option<IntegratorName>,
    pub reference: RawReference,
    pub leader: RawLeader,
    pub shunting: Option<RawShunting>,
    pub estimator: Option<Spanned<RawEstimator>>,
    pub formation: Option<RawFormation>,
    pub metrics: Option<RawMetrics>,
    #[serde(default)]
    pub follower: Vec<RawFollower>,
    pub topology: Option<Spanned<RawTopology>>,
    pub network: Option<Spanned<RawNetwork>>,
    pub swarm: Option<Spanned<RawSwarm>>,
    pub robot: Option<RawRobot>,
    pub safety: Option<Spanned<RawSafety>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FilterName {
    Cbf,
}

/// `[safety]` (docs/scenario-format.md §3).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSafety {
    pub filter: FilterName,
    pub distance: SReal,
    pub gamma: Option<SReal>,
    pub lookahead: Option<SReal>,
    pub sensing_radius: Option<SReal>,
    pub boundary: Option<SReals>,
    #[serde(default)]
    pub obstacles: Vec<Spanned<RawObstacle>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObstacle {
    pub center: SReals,
    pub radius: SReal,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawReference {
    pub pose: SReals,
    pub v: SReal,
    pub omega: SReal,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLeader {
    pub pose: SReals,
    pub controller: LeaderControllerName,
    pub gains: Option<SReals>,
    pub robot: Option<RawRobot>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawShunting {
    pub a: Option<SReal>,
    pub b: Option<SReal>,
    pub d: Option<SReal>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEstimator {
    pub mode: Option<ModeName>,
    pub xi: Option<SReals>,
    pub alpha: Option<SReal>,
    pub beta: Option<SReal>,
    pub sign_width: Option<SReal>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFormation {
    pub heading: Option<HeadingName>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMetrics {
    pub settle: Option<SReal>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFollower {
    pub pose: SReals,
    pub offset: SReals,
    pub estimate: Option<SReals>,
    pub controller: FollowerControllerName,
    pub gains: SReals,
    pub xi: Option<SReals>,
    pub robot: Option<RawRobot>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelName {
    Unicycle,
    DifferentialDrive,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SaturationName {
    Scale,
    Clip,
}

/// `[robot]`, and the `robot = { ... }` override of `[leader]` or a
/// `[[follower]]`: every key optional (which are required depends on `model`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRobot {
    pub model: Option<Spanned<ModelName>>,
    pub wheel_radius: Option<SReal>,
    pub wheel_separation: Option<SReal>,
    pub max_wheel_speed: Option<SReal>,
    pub max_speed: Option<SReal>,
    pub max_turn_rate: Option<SReal>,
    pub max_accel: Option<SReal>,
    pub max_turn_accel: Option<SReal>,
    pub saturation: Option<Spanned<SaturationName>>,
    pub mass: Option<SReal>,
    pub inertia: Option<SReal>,
    pub com_offset: Option<SReal>,
    pub max_torque: Option<SReal>,
    pub dynamics_gain: Option<SReal>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTopology {
    pub leader: Option<SIndices>,
    pub leader_weights: Option<SReals>,
    pub edges: Option<Spanned<Vec<SIndices>>>,
    pub edge_weights: Option<SReals>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawNetwork {
    pub period: SReal,
    pub latency: Option<SReal>,
    pub jitter: Option<SReal>,
    pub loss: Option<SReal>,
    pub seed: Option<Spanned<i64>>,
    pub timeout: Option<SReal>,
    pub noise: Option<RawNoise>,
    #[serde(default)]
    pub failures: Vec<RawFailure>,
    #[serde(default)]
    pub link: Vec<RawLink>,
    pub silence: Option<SReal>,
    #[serde(default)]
    pub outages: Vec<RawOutage>,
    #[serde(default)]
    pub partitions: Vec<RawPartition>,
    pub recovery: Option<RawRecovery>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutage {
    pub robots: SIndices,
    pub from: SReal,
    pub to: SReal,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPartition {
    pub groups: Spanned<Vec<SIndices>>,
    pub from: SReal,
    pub to: SReal,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRecovery {
    pub catch_up: Option<SReal>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawNoise {
    pub position: Option<SReal>,
    pub heading: Option<SReal>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFailure {
    pub robot: Spanned<i64>,
    pub at: SReal,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLink {
    pub from: Spanned<i64>,
    pub to: Spanned<i64>,
    pub latency: Option<SReal>,
    pub jitter: Option<SReal>,
    pub loss: Option<SReal>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeName {
    Line,
    Wedge,
    Grid,
    Circle,
    Polygon,
    Random,
    Csv,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LinksName {
    Path,
    Ring,
    Star,
    Grid,
    Nearest,
    Geometric,
    Csv,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HearsName {
    First,
    Nearest,
    All,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialName {
    Formation,
    Jitter,
    Csv,
}

/// `estimate` of `[swarm]`: an array of reals or a name (`"leader"`).
#[derive(Debug, Clone, PartialEq)]
pub enum RawEstimate {
    Named(String),
    Values(Vec<SReal>),
}

impl<'de> Deserialize<'de> for RawEstimate {
    fn deserialize<D: de::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct EstimateVisitor;
        impl<'de> Visitor<'de> for EstimateVisitor {
            type Value = RawEstimate;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an array of 3 or 4 numbers, or \"leader\"")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawEstimate, E> {
                Ok(RawEstimate::Named(v.to_owned()))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<RawEstimate, A::Error> {
                let mut values = Vec::new();
                while let Some(v) = seq.next_element()? {
                    values.push(v);
                }
                Ok(RawEstimate::Values(values))
            }
        }
        deserializer.deserialize_any(EstimateVisitor)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSwarm {
    pub followers: Spanned<i64>,
    pub shape: Spanned<ShapeName>,
    pub spacing: Option<SReal>,
    pub columns: Option<Spanned<i64>>,
    pub sides: Option<Spanned<i64>>,
    pub offsets: Option<Spanned<String>>,
    pub topology: Option<Spanned<LinksName>>,
    pub neighbours: Option<Spanned<i64>>,
    pub radius: Option<SReal>,
    pub edges: Option<Spanned<String>>,
    pub weight: Option<SReal>,
    pub hears_leader: Option<Spanned<HearsName>>,
    pub leaders: Option<Spanned<i64>>,
    pub leader_weight: Option<SReal>,
    pub initial: Option<Spanned<InitialName>>,
    pub jitter: Option<SReals>,
    pub seed: Option<Spanned<i64>>,
    pub poses: Option<Spanned<String>>,
    pub estimate: Option<Spanned<RawEstimate>>,
    pub controller: FollowerControllerName,
    pub gains: SReals,
    pub xi: Option<SReals>,
}
