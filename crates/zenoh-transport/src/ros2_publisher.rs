//! [`Ros2Publisher`]: a drone's estimate published the way ROS 2 tools read it over rmw_zenoh
//! (`ros2 topic echo`, rviz2), on an open Zenoh session. The bytes and names come from
//! [`setloc_ros2`]; this file declares them on Zenoh: one node token, and per topic a
//! publisher token and a publisher whose samples carry rmw_zenoh's attachment.

use setloc_interval::Interval;
use setloc_ros2::keys::{self, NodeName, PublisherInfo, Qos};
use setloc_ros2::{
    Attachment, CubeStyle, EstimateError, Header, MarkerArray, Message, NameError, PoseBox,
    PoseWithCovarianceStamped, Time, cube_markers, pose_message,
};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};
use zenoh::Session;
use zenoh::Wait;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::Publisher;
use zenoh::qos::CongestionControl;

/// The pose topic, private to the node: `<namespace>/<node>/pose`.
pub const POSE_TOPIC: &str = "pose";
/// The subpaving topic, private to the node: `<namespace>/<node>/boxes`.
pub const BOXES_TOPIC: &str = "boxes";
/// Announced QoS: rclcpp's default `QoS(10)`, which rviz2 and `ros2 topic echo` match.
pub const QOS: Qos = Qos::keep_last(10);

/// rmw_zenoh numbers the entities of a session (nodes, publishers, ...) from one counter; one
/// process-wide counter keeps ids unique however many publishers share a session.
static NEXT_ENTITY_ID: AtomicU64 = AtomicU64::new(0);

/// Why the ROS 2 output cannot be set up or sent.
#[derive(Debug, thiserror::Error)]
pub enum Ros2Error {
    /// A node name or namespace ROS would refuse.
    #[error(transparent)]
    Name(#[from] NameError),
    /// A frame id ROS tools cannot use.
    #[error("ROS frame_id {0:?}: must be non-empty, without spaces or NUL")]
    FrameId(String),
    /// An estimate that has no pose (empty box).
    #[error(transparent)]
    Estimate(#[from] EstimateError),
    /// A stamp that `builtin_interfaces/Time` cannot hold.
    #[error("stamp {0} s is not a finite time within int32 seconds")]
    Stamp(f64),
    /// Zenoh refused a declaration or a publication.
    #[error("zenoh: {what}: {reason}")]
    Zenoh {
        /// What was being done.
        what: String,
        /// Zenoh's message.
        reason: String,
    },
}

fn zerr(what: impl Into<String>) -> impl FnOnce(zenoh::Error) -> Ros2Error {
    move |e| Ros2Error::Zenoh {
        what: what.into(),
        reason: e.to_string(),
    }
}

/// One ROS topic: its publisher, its liveliness token and its attachment state.
struct Topic {
    key: String,
    token_key: String,
    gid: [u8; 16],
    sequence_number: i64,
    publisher: Publisher<'static>,
    _token: LivelinessToken,
}

impl Topic {
    fn declare<M: Message>(
        session: &Session,
        node: &NodeName,
        zid: &str,
        node_id: u64,
        topic: &str,
    ) -> Result<Topic, Ros2Error> {
        let topic = node.private_topic(topic);
        let key = keys::topic_key(node.domain_id(), &topic, M::DDS_TYPE_NAME, M::TYPE_HASH);
        let info = PublisherInfo {
            id: NEXT_ENTITY_ID.fetch_add(1, Ordering::Relaxed),
            topic: &topic,
            dds_type: M::DDS_TYPE_NAME,
            type_hash: M::TYPE_HASH,
            qos: QOS,
        };
        let token_key = keys::publisher_token(node, zid, node_id, &info);
        // As rmw_zenoh for a keep-last publisher: drop rather than block when congested.
        let publisher = session
            .declare_publisher(key.clone())
            .congestion_control(CongestionControl::Drop)
            .wait()
            .map_err(zerr(format!("declaring publisher {key}")))?;
        let token = session
            .liveliness()
            .declare_token(token_key.clone())
            .wait()
            .map_err(zerr(format!("declaring liveliness token {token_key}")))?;
        Ok(Topic {
            key,
            gid: keys::gid(&token_key),
            token_key,
            sequence_number: 0,
            publisher,
            _token: token,
        })
    }

    fn put(&mut self, payload: Vec<u8>) -> Result<(), Ros2Error> {
        self.sequence_number += 1; // rmw_zenoh's first sample is 1
        let attachment = Attachment {
            sequence_number: self.sequence_number,
            source_timestamp: now_ns(),
            gid: self.gid,
        };
        self.publisher
            .put(payload)
            .attachment(attachment.encode().to_vec())
            .wait()
            .map_err(zerr(format!("publishing on {}", self.key)))
    }
}

/// Wall-clock nanoseconds since the Unix epoch (rmw_zenoh's `get_system_time_in_ns`); 0 for a
/// clock set before 1970.
fn now_ns() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
}

/// A ROS 2 node of one drone on a Zenoh session, publishing its pose
/// (`geometry_msgs/msg/PoseWithCovarianceStamped` on `~/pose`) and its subpaving
/// (`visualization_msgs/msg/MarkerArray` of cubes on `~/boxes`). Dropping it withdraws the
/// liveliness tokens, so ROS tools see the node leave.
pub struct Ros2Publisher {
    frame_id: String,
    style: CubeStyle,
    node_token_key: String,
    pose: Topic,
    boxes: Topic,
    _node_token: LivelinessToken,
}

impl Ros2Publisher {
    /// Declares node `namespace`/`node_name` (namespace `/` or absolute) on ROS domain
    /// `domain_id`, and its two publishers; coordinates are in frame `frame_id`.
    pub fn new(
        session: &Session,
        domain_id: u32,
        namespace: &str,
        node_name: &str,
        frame_id: &str,
    ) -> Result<Ros2Publisher, Ros2Error> {
        let node = NodeName::new(domain_id, namespace, node_name)?;
        if frame_id.is_empty() || frame_id.contains(|c: char| c.is_whitespace() || c == '\0') {
            return Err(Ros2Error::FrameId(frame_id.to_owned()));
        }
        let zid = session.zid().to_string();
        let node_id = NEXT_ENTITY_ID.fetch_add(1, Ordering::Relaxed);
        let node_token_key = keys::node_token(&node, &zid, node_id);
        let node_token = session
            .liveliness()
            .declare_token(node_token_key.clone())
            .wait()
            .map_err(zerr(format!("declaring liveliness token {node_token_key}")))?;
        let pose =
            Topic::declare::<PoseWithCovarianceStamped>(session, &node, &zid, node_id, POSE_TOPIC)?;
        let boxes = Topic::declare::<MarkerArray>(session, &node, &zid, node_id, BOXES_TOPIC)?;
        Ok(Ros2Publisher {
            frame_id: frame_id.to_owned(),
            style: CubeStyle::default(),
            node_token_key,
            pose,
            boxes,
            _node_token: node_token,
        })
    }

    /// Changes how the cubes look (namespace, colour).
    pub fn set_cube_style(&mut self, style: CubeStyle) {
        self.style = style;
    }

    /// Publishes the estimate at time `stamp` (seconds since the Unix epoch, or the dataset's
    /// time origin): the pose of `pose` and one cube per box of `boxes` (empty or unbounded
    /// boxes are not drawn). An empty `pose` box is an error and publishes nothing.
    pub fn publish(
        &mut self,
        stamp: f64,
        pose: &PoseBox,
        boxes: &[[Interval; 3]],
    ) -> Result<(), Ros2Error> {
        let stamp = Time::from_secs_f64(stamp).ok_or(Ros2Error::Stamp(stamp))?;
        let header = Header {
            stamp,
            frame_id: self.frame_id.clone(),
        };
        let message = pose_message(header.clone(), pose)?;
        let markers = cube_markers(&header, &self.style, boxes);
        self.pose.put(message.to_cdr())?;
        self.boxes.put(markers.to_cdr())
    }

    /// The key expression of the pose samples.
    pub fn pose_key(&self) -> &str {
        &self.pose.key
    }

    /// The key expression of the marker samples.
    pub fn boxes_key(&self) -> &str {
        &self.boxes.key
    }

    /// The node's liveliness token.
    pub fn node_token(&self) -> &str {
        &self.node_token_key
    }

    /// The pose publisher's liveliness token.
    pub fn pose_token(&self) -> &str {
        &self.pose.token_key
    }

    /// The marker publisher's liveliness token.
    pub fn boxes_token(&self) -> &str {
        &self.boxes.token_key
    }
}
