//! Presence in the ROS 2 graph as `rmw_zenoh` declares it: one Zenoh
//! liveliness token per node, publisher and subscription, whose key says what
//! the entity is. With these tokens declared, `ros2 node list` and
//! `ros2 topic info -v` (on `rmw_zenoh_cpp`) show this project's processes.
//!
//! **Tokens** (`rmw_zenoh` `docs/design.md`, "Graph Cache", and
//! `liveliness_utils.cpp`, `Entity::Entity`):
//!
//! ```text
//! node:   @ros2_lv/<domain>/<zid>/<node id>/<node id>/NN/<enclave>/<namespace>/<node name>
//! entity: @ros2_lv/<domain>/<zid>/<node id>/<entity id>/<MP|MS>/<enclave>/<namespace>/<node name>/<topic>/<type>/<hash>/<qos>
//! ```
//!
//! - `<zid>`: the Zenoh session's id as Zenoh displays it (`ZenohId`'s
//!   `Display`, which `rmw_zenoh` prints through `z_id_to_string`): the
//!   128-bit id, least significant byte first on the wire, as lowercase hex
//!   without leading zeros — `session.zid().to_string()` in Rust.
//! - Ids: `rmw_zenoh` numbers nodes and entities of one context with one
//!   counter; any ids unique within the session do.
//! - `<enclave>`, `<namespace>`, `<topic>` are *mangled*: each `/` written
//!   `%`. The root enclave and the root namespace are `/`, so `%`. `<topic>`
//!   is the fully qualified name (`/robot1/cmd_vel` → `%robot1%cmd_vel`).
//! - `<qos>`: the profile as `qos_to_keyexpr` writes it, see [`Qos`].
//!
//! Only the kinds `NN`, `MP` and `MS` are written here (not services).

use std::time::Duration;

/// The hermetic Zenoh namespace of every `rmw_zenoh` liveliness token.
pub const ADMIN_SPACE: &str = "@ros2_lv";

/// `/` written `%`, as in a token's chunk.
fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// `name` as an absolute ROS 2 name: `""` and `"/"` are the root `/`.
fn absolute(name: &str) -> String {
    format!("/{}", name.trim_matches('/'))
}

/// A ROS 2 node of this process.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Node {
    /// The ROS domain id (`ROS_DOMAIN_ID`).
    pub domain: u32,
    /// The Zenoh session's id as Zenoh displays it (lowercase hex).
    pub zid: String,
    /// The node's id in the session.
    pub id: u64,
    /// The SROS enclave: `""` or `"/"` for the root enclave.
    pub enclave: String,
    /// The namespace: `""` or `"/"` for the root, otherwise like `/robot3`.
    pub namespace: String,
    /// The node's name (a ROS 2 name: letters, digits, `_`).
    pub name: String,
}

impl Node {
    /// The chunks every token of this node starts with, up to the kind.
    fn prefix(&self, entity_id: u64, kind: &str) -> String {
        format!(
            "{ADMIN_SPACE}/{}/{}/{}/{entity_id}/{kind}/{}/{}/{}",
            self.domain,
            self.zid,
            self.id,
            mangle(&absolute(&self.enclave)),
            mangle(&absolute(&self.namespace)),
            mangle(&self.name),
        )
    }

    /// The node's liveliness token: its id stands as node and entity id.
    pub fn token(&self) -> String {
        self.prefix(self.id, "NN")
    }
}

/// What an [`Entity`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EntityKind {
    /// A message publisher: `MP`.
    Publisher,
    /// A message subscription: `MS`.
    Subscription,
}

impl EntityKind {
    /// Its chunk in a token.
    pub fn code(self) -> &'static str {
        match self {
            Self::Publisher => "MP",
            Self::Subscription => "MS",
        }
    }
}

/// A publisher or subscription of a [`Node`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entity {
    /// Publisher or subscription.
    pub kind: EntityKind,
    /// Its id in the session.
    pub id: u64,
    /// Its topic: absolute (`/mocap/robot3/pose`) or relative to the node's
    /// namespace (`cmd_vel`).
    pub topic: String,
    /// The DDS type name, like `geometry_msgs::msg::dds_::Twist_`.
    pub type_name: String,
    /// The type hash, like `RIHS01_…`.
    pub type_hash: String,
    /// Its QoS profile.
    pub qos: Qos,
}

impl Entity {
    /// The entity's liveliness token, as an entity of `node`.
    pub fn token(&self, node: &Node) -> String {
        let topic = super::fully_qualified(&node.namespace, &self.topic);
        format!(
            "{}/{}/{}/{}/{}",
            node.prefix(self.id, self.kind.code()),
            mangle(&topic),
            mangle(&self.type_name),
            mangle(&self.type_hash),
            self.qos.keyexpr(),
        )
    }
}

/// QoS reliability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reliability {
    /// `RMW_QOS_POLICY_RELIABILITY_RELIABLE` (1), `rmw_zenoh`'s default.
    Reliable,
    /// `RMW_QOS_POLICY_RELIABILITY_BEST_EFFORT` (2).
    BestEffort,
}

/// QoS durability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Durability {
    /// `RMW_QOS_POLICY_DURABILITY_VOLATILE` (2), `rmw_zenoh`'s default.
    Volatile,
    /// `RMW_QOS_POLICY_DURABILITY_TRANSIENT_LOCAL` (1).
    TransientLocal,
}

/// QoS history.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum History {
    /// `RMW_QOS_POLICY_HISTORY_KEEP_LAST` (1), `rmw_zenoh`'s default, with
    /// its depth (0 lets `rmw_zenoh` choose: 42).
    KeepLast(u32),
    /// `RMW_QOS_POLICY_HISTORY_KEEP_ALL` (2); `rclcpp` gives it depth 0,
    /// which `rmw_zenoh` makes 42.
    KeepAll,
}

/// QoS liveliness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Liveliness {
    /// `RMW_QOS_POLICY_LIVELINESS_AUTOMATIC` (1), `rmw_zenoh`'s default.
    Automatic,
    /// `RMW_QOS_POLICY_LIVELINESS_MANUAL_BY_TOPIC` (3).
    ManualByTopic,
}

/// A QoS profile as `rmw_zenoh` holds it once adapted (`QoS::best_available_qos`:
/// system defaults and unspecified values replaced by its own defaults).
///
/// Durations: `None` is infinite; `Some(Duration::ZERO)` is rmw's
/// "unspecified", which `rmw_zenoh` also makes infinite.
///
/// **Encoding** (`liveliness_utils.cpp`, `qos_to_keyexpr`):
///
/// ```text
/// <reliability>:<durability>:<history>,<depth>:<deadline s>,<deadline ns>:<lifespan s>,<lifespan ns>:<liveliness>,<lease s>,<lease ns>
/// ```
///
/// each field the decimal integer of the rmw value, or *empty* where it equals
/// `rmw_zenoh`'s default: reliable, volatile, keep last, depth 42, durations
/// infinite (`{9223372036 s, 854775807 ns}`, each half compared on its own),
/// automatic liveliness. The ROS 2 default profile ([`Qos::default`]:
/// reliable, volatile, keep last 10) is `::,10:,:,:,,`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Qos {
    /// Reliability.
    pub reliability: Reliability,
    /// Durability.
    pub durability: Durability,
    /// History and depth.
    pub history: History,
    /// Deadline.
    pub deadline: Option<Duration>,
    /// Lifespan.
    pub lifespan: Option<Duration>,
    /// Liveliness.
    pub liveliness: Liveliness,
    /// Liveliness lease duration.
    pub liveliness_lease: Option<Duration>,
}

impl Default for Qos {
    /// `rmw_qos_profile_default`: reliable, volatile, keep last 10, the rest
    /// unspecified (hence `rmw_zenoh`'s infinite durations and automatic
    /// liveliness) — what `rclcpp` gives `create_publisher(topic, 10)`.
    fn default() -> Self {
        Self {
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
            history: History::KeepLast(10),
            deadline: None,
            lifespan: None,
            liveliness: Liveliness::Automatic,
            liveliness_lease: None,
        }
    }
}

/// `rmw_zenoh`'s default depth (`RMW_ZENOH_DEFAULT_HISTORY_DEPTH`).
const DEFAULT_DEPTH: u32 = 42;
/// `RMW_DURATION_INFINITE`, `rmw_zenoh`'s default duration.
const INFINITE: (u64, u64) = (9_223_372_036, 854_775_807);

/// `value` if it is not `default`, else nothing.
fn unless_default<T: PartialEq + ToString>(value: T, default: T) -> String {
    if value == default {
        String::new()
    } else {
        value.to_string()
    }
}

/// A duration's two fields, each empty where it is the infinite default's.
fn duration(d: Option<Duration>) -> String {
    let (sec, nsec) = match d {
        Some(d) if !d.is_zero() => (d.as_secs(), u64::from(d.subsec_nanos())),
        _ => INFINITE,
    };
    format!(
        "{},{}",
        unless_default(sec, INFINITE.0),
        unless_default(nsec, INFINITE.1)
    )
}

impl Qos {
    /// The profile's chunk in a token (see the [type docs](Qos)).
    pub fn keyexpr(&self) -> String {
        let reliability = match self.reliability {
            Reliability::Reliable => 1,
            Reliability::BestEffort => 2,
        };
        let durability = match self.durability {
            Durability::TransientLocal => 1,
            Durability::Volatile => 2,
        };
        let (history, depth) = match self.history {
            History::KeepLast(0) => (1, DEFAULT_DEPTH),
            History::KeepLast(depth) => (1, depth),
            History::KeepAll => (2, DEFAULT_DEPTH),
        };
        let liveliness = match self.liveliness {
            Liveliness::Automatic => 1,
            Liveliness::ManualByTopic => 3,
        };
        format!(
            "{}:{}:{},{}:{}:{}:{},{}",
            unless_default(reliability, 1),
            unless_default(durability, 2),
            unless_default(history, 1),
            unless_default(depth, DEFAULT_DEPTH),
            duration(self.deadline),
            duration(self.lifespan),
            unless_default(liveliness, 1),
            duration(self.liveliness_lease),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STRING_TYPE: &str = "std_msgs::msg::dds_::String_";
    const STRING_HASH: &str =
        "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18";

    fn node(zid: &str, name: &str) -> Node {
        Node {
            domain: 2,
            zid: zid.to_owned(),
            id: 0,
            enclave: "/".to_owned(),
            namespace: String::new(),
            name: name.to_owned(),
        }
    }

    fn chatter(kind: EntityKind, depth: u32) -> Entity {
        Entity {
            kind,
            id: 10,
            topic: "chatter".to_owned(),
            type_name: STRING_TYPE.to_owned(),
            type_hash: STRING_HASH.to_owned(),
            qos: Qos {
                history: History::KeepLast(depth),
                ..Qos::default()
            },
        }
    }

    /// rmw_zenoh `docs/design.md`, section "Graph Cache", "Examples using the
    /// demo_nodes_cpp package" (quoted byte for byte).
    #[test]
    fn tokens_match_the_rmw_zenoh_design_examples() {
        let listener = node("aac3178e146ba6f1fc6e6a4085e77f21", "listener");
        // "`listener` node (with `ROS_DOMAIN_ID=0` by default)" — its example
        // says domain 2.
        assert_eq!(
            listener.token(),
            "@ros2_lv/2/aac3178e146ba6f1fc6e6a4085e77f21/0/0/NN/%/%/listener"
        );
        // "`listener` node's subscription on `chatter` topic"
        assert_eq!(
            chatter(EntityKind::Subscription, 10).token(&listener),
            "@ros2_lv/2/aac3178e146ba6f1fc6e6a4085e77f21/0/10/MS/%/%/listener/%chatter/std_msgs::msg::dds_::String_/RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18/::,10:,:,:,,"
        );
        // "`talker` node's publisher on `chatter` topic" (the talker's depth is 7)
        let talker = node("8b20917502ee955ac4476e0266340d5c", "talker");
        assert_eq!(
            chatter(EntityKind::Publisher, 7).token(&talker),
            "@ros2_lv/2/8b20917502ee955ac4476e0266340d5c/0/10/MP/%/%/talker/%chatter/std_msgs::msg::dds_::String_/RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18/::,7:,:,:,,"
        );
    }

    #[test]
    fn namespaces_enclaves_and_absolute_topics_are_mangled() {
        let robot = Node {
            domain: 0,
            zid: "1f".to_owned(),
            id: 3,
            enclave: String::new(),
            namespace: "/robot3".to_owned(),
            name: "formation_agent".to_owned(),
        };
        assert_eq!(
            robot.token(),
            "@ros2_lv/0/1f/3/3/NN/%/%robot3/formation_agent"
        );
        let cmd_vel = Entity {
            kind: EntityKind::Publisher,
            id: 4,
            topic: "cmd_vel".to_owned(),
            type_name: super::super::TWIST_TYPE.to_owned(),
            type_hash: super::super::TWIST_HASH.to_owned(),
            qos: Qos::default(),
        };
        assert_eq!(
            cmd_vel.token(&robot),
            format!(
                "@ros2_lv/0/1f/3/4/MP/%/%robot3/formation_agent/%robot3%cmd_vel/{}/{}/::,10:,:,:,,",
                super::super::TWIST_TYPE,
                super::super::TWIST_HASH
            )
        );
        let mocap = Entity {
            kind: EntityKind::Subscription,
            topic: "/mocap/robot3/pose".to_owned(),
            ..cmd_vel
        };
        let secure = Node {
            enclave: "/team/robot3".to_owned(),
            namespace: "/a/b/".to_owned(),
            ..robot
        };
        let token = mocap.token(&secure);
        assert!(
            token.starts_with(
                "@ros2_lv/0/1f/3/4/MS/%team%robot3/%a%b/formation_agent/%mocap%robot3%pose/"
            ),
            "{token}"
        );
        for t in [secure.token(), token] {
            zenoh::key_expr::KeyExpr::try_from(t.as_str())
                .unwrap_or_else(|e| panic!("{t} is no key expression: {e}"));
        }
    }

    /// Fields set off their defaults, each written as `qos_to_keyexpr` does.
    #[test]
    fn qos_fields_off_their_defaults() {
        let qos = Qos {
            reliability: Reliability::BestEffort,
            durability: Durability::TransientLocal,
            history: History::KeepAll,
            deadline: Some(Duration::from_millis(1500)),
            lifespan: Some(Duration::from_secs(2)),
            liveliness: Liveliness::ManualByTopic,
            liveliness_lease: Some(Duration::from_nanos(250)),
        };
        assert_eq!(qos.keyexpr(), "2:1:2,:1,500000000:2,0:3,0,250");
        // rclcpp's sensor-data profile: best effort, keep last 5.
        let sensor = Qos {
            reliability: Reliability::BestEffort,
            history: History::KeepLast(5),
            ..Qos::default()
        };
        assert_eq!(sensor.keyexpr(), "2::,5:,:,:,,");
        // Depth 0 and 42 are rmw_zenoh's default depth; zero durations are
        // unspecified, hence infinite.
        let chosen = Qos {
            history: History::KeepLast(0),
            deadline: Some(Duration::ZERO),
            ..Qos::default()
        };
        assert_eq!(chosen.keyexpr(), "::,:,:,:,,");
        let transient = Qos {
            durability: Durability::TransientLocal,
            history: History::KeepLast(42),
            ..Qos::default()
        };
        assert_eq!(transient.keyexpr(), ":1:,:,:,:,,");
    }

    #[test]
    fn zids_are_written_as_zenoh_displays_them() {
        // Least significant byte first on the wire, printed as one lowercase
        // hex number without leading zeros.
        let bytes = [0x21, 0x7f, 0x0e, 0xaa];
        let zid = zenoh::session::ZenohId::try_from(&bytes[..]).unwrap();
        assert_eq!(zid.to_string(), "aa0e7f21");
        let zid: zenoh::session::ZenohId = "aac3178e146ba6f1fc6e6a4085e77f21".parse().unwrap();
        assert_eq!(zid.to_string(), "aac3178e146ba6f1fc6e6a4085e77f21");
    }
}
