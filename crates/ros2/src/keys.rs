//! rmw_zenoh's names on the Zenoh side: the key expression a topic's data travels on, the
//! liveliness tokens through which ROS 2 tools discover nodes and publishers, and the GID that
//! identifies a publisher. All as in rmw_zenoh `detail/liveliness_utils.cpp` (Jazzy, 0.2 and
//! later):
//!
//! * topic key (`TopicInfo`): `<domain_id>/<topic without its leading slash>/<type>/<hash>`;
//! * token (`Entity`): `@ros2_lv/<domain_id>/<zid>/<node id>/<entity id>/<kind>/<enclave>/
//!   <namespace>/<node name>` and, for a publisher (`MP`; a node is `NN`),
//!   `/<topic>/<type>/<hash>/<qos>`, where names are *mangled*: every `/` becomes `%`
//!   (`mangle_name`), so `/` alone (the root namespace, the default enclave) is `%`;
//! * GID: XXH3-128 of the whole token string, its low 64 bits then its high 64 bits in
//!   little-endian byte order (the `memcpy`s of `Entity::Entity` on a little-endian host).

/// A ROS name that rmw_zenoh (or ROS) would refuse.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("ROS {what} {value:?}: {reason}")]
pub struct NameError {
    /// `node name` or `namespace`.
    pub what: &'static str,
    /// The name given.
    pub value: String,
    /// The rule it breaks.
    pub reason: &'static str,
}

/// One token of a ROS name: `[A-Za-z_][A-Za-z0-9_]*` (rcl's `rmw_validate_node_name` and
/// `rmw_validate_namespace`); this also keeps Zenoh's reserved `* $ # ?` out of every key.
fn check_token(what: &'static str, whole: &str, token: &str) -> Result<(), NameError> {
    let err = |reason| NameError {
        what,
        value: whole.to_owned(),
        reason,
    };
    let mut chars = token.chars();
    match chars.next() {
        None => return Err(err("empty name or empty namespace part")),
        Some(c) if c.is_ascii_digit() => return Err(err("starts with a digit")),
        _ => {}
    }
    if !token.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(err("only letters, digits and '_' are allowed"));
    }
    Ok(())
}

/// Where a node sits in the ROS graph: domain, namespace and name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NodeName {
    domain_id: u32,
    namespace: String,
    name: String,
}

impl NodeName {
    /// `namespace`: `/` or absolute (`/fleet/a`), no trailing slash; `name`: one token.
    pub fn new(domain_id: u32, namespace: &str, name: &str) -> Result<NodeName, NameError> {
        check_token("node name", name, name)?;
        if namespace != "/" {
            let Some(rest) = namespace.strip_prefix('/') else {
                return Err(NameError {
                    what: "namespace",
                    value: namespace.to_owned(),
                    reason: "must start with '/'",
                });
            };
            for part in rest.split('/') {
                check_token("namespace", namespace, part)?;
            }
        }
        Ok(NodeName {
            domain_id,
            namespace: namespace.to_owned(),
            name: name.to_owned(),
        })
    }

    /// The ROS domain id (`ROS_DOMAIN_ID`).
    pub fn domain_id(&self) -> u32 {
        self.domain_id
    }

    /// The namespace, `/` or absolute.
    pub fn namespace(&self) -> &str {
        &self.namespace
    }

    /// The node name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The fully qualified name of the node's private topic `~/<topic>`:
    /// `<namespace>/<node>/<topic>` (rcl's expansion of `~`).
    pub fn private_topic(&self, topic: &str) -> String {
        let ns = self.namespace.trim_end_matches('/');
        format!("{ns}/{}/{topic}", self.name)
    }
}

/// The QoS a publisher announces in its token. Durability is always *volatile*: a
/// transient-local publisher must also answer late joiners from a cache (rmw_zenoh's
/// `AdvancedPublisher`), which this crate does not do, so it never claims to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Qos {
    /// Reliable (true) or best effort.
    pub reliable: bool,
    /// History depth (keep last).
    pub depth: u32,
}

impl Qos {
    /// rclcpp's `QoS(depth)`: reliable, volatile, keep last `depth`.
    pub const fn keep_last(depth: u32) -> Qos {
        Qos {
            reliable: true,
            depth,
        }
    }

    /// rmw_zenoh `qos_to_keyexpr`: `reliability:durability:history,depth:deadline_s,
    /// deadline_ns:lifespan_s,lifespan_ns:liveliness,lease_s,lease_ns`, each left empty when
    /// it equals rmw_zenoh's default (`detail/qos.cpp`: reliable, volatile, keep last 42,
    /// infinite deadline, lifespan and lease, automatic liveliness). Enum values are those of
    /// `rmw/types.h` (`RMW_QOS_POLICY_RELIABILITY_BEST_EFFORT` = 2).
    pub fn to_keyexpr(&self) -> String {
        const DEFAULT_DEPTH: u32 = 42;
        let reliability = if self.reliable {
            String::new()
        } else {
            "2".to_owned()
        };
        let depth = if self.depth == DEFAULT_DEPTH {
            String::new()
        } else {
            self.depth.to_string()
        };
        format!("{reliability}::,{depth}:,:,:,,")
    }
}

/// rmw_zenoh `mangle_name`: every `/` becomes `%`.
pub fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// The key expression a topic's samples are put on: `<domain>/<topic>/<type>/<hash>` (the
/// topic's leading slash removed; its inner slashes stay, so the key has several chunks).
pub fn topic_key(domain_id: u32, topic: &str, dds_type: &str, type_hash: &str) -> String {
    format!(
        "{domain_id}/{}/{dds_type}/{type_hash}",
        topic.trim_matches('/')
    )
}

/// The selector of every ROS 2 liveliness token of a domain (what rmw_zenoh subscribes to).
pub fn liveliness_selector(domain_id: u32) -> String {
    format!("@ros2_lv/{domain_id}/**")
}

/// The default enclave (`/`, mangled).
const ENCLAVE: &str = "%";

/// The liveliness token of a node: `@ros2_lv/<domain>/<zid>/<node id>/<node id>/NN/%/
/// <namespace>/<name>`. `zid`: the Zenoh session id as Zenoh prints it (lowercase hex).
pub fn node_token(node: &NodeName, zid: &str, node_id: u64) -> String {
    format!(
        "@ros2_lv/{}/{zid}/{node_id}/{node_id}/NN/{ENCLAVE}/{}/{}",
        node.domain_id,
        mangle(&node.namespace),
        mangle(&node.name)
    )
}

/// What a publisher's token says about it besides its node.
#[derive(Clone, Copy, Debug)]
pub struct PublisherInfo<'a> {
    /// Entity id, unique within the session (rmw_zenoh counts nodes, publishers, ... from 0).
    pub id: u64,
    /// Fully qualified topic name, e.g. `/drone_3/pose`.
    pub topic: &'a str,
    /// DDS-mangled type name ([`crate::Message::DDS_TYPE_NAME`]).
    pub dds_type: &'a str,
    /// RIHS01 type hash ([`crate::Message::TYPE_HASH`]).
    pub type_hash: &'a str,
    /// Announced QoS.
    pub qos: Qos,
}

/// The liveliness token of a publisher (`MP`) of node `node_id`.
pub fn publisher_token(node: &NodeName, zid: &str, node_id: u64, p: &PublisherInfo<'_>) -> String {
    format!(
        "@ros2_lv/{}/{zid}/{node_id}/{}/MP/{ENCLAVE}/{}/{}/{}/{}/{}/{}",
        node.domain_id,
        p.id,
        mangle(&node.namespace),
        mangle(&node.name),
        mangle(p.topic),
        mangle(p.dds_type),
        mangle(p.type_hash),
        p.qos.to_keyexpr()
    )
}

/// The GID rmw_zenoh gives the entity of liveliness token `token` (and puts in the attachment
/// of each sample a publisher sends): XXH3-128 of the token, low half first, little-endian.
pub fn gid(token: &str) -> [u8; 16] {
    // The u128's little-endian bytes are its low 64 bits, little-endian, then its high 64.
    xxhash_rust::xxh3::xxh3_128(token.as_bytes()).to_le_bytes()
}
