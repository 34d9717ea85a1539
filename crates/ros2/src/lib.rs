//! # setloc-ros2 — setloc's estimates as ROS 2 messages on rmw_zenoh's wire format
//!
//! One job: turn a drone's guaranteed position box and subpaving into the bytes and names that
//! ROS 2 tools (`ros2 topic echo`, rviz2) read over rmw_zenoh, without a ROS 2 install and
//! without a Zenoh dependency (the `setloc-zenoh` crate sends what this one builds).
//!
//! * [`msgs`]: `geometry_msgs/msg/PoseWithCovarianceStamped`, `visualization_msgs/msg/MarkerArray`
//!   and the types inside them, field for field, encoded and decoded by [`cdr`] (plain CDR,
//!   little-endian, 4-byte encapsulation header `00 01 00 00`).
//! * [`estimate`]: from boxes to messages: centre and covariance bound of a [`PoseBox`],
//!   `CUBE` markers that contain their boxes (coordinates rounded outward).
//! * [`keys`]: rmw_zenoh's topic key expressions, liveliness tokens (`@ros2_lv/...`) and
//!   publisher GIDs; [`attachment`]: the 33-byte attachment every sample carries.
//! * [`types`]: the RIHS01 type hashes, with where they come from.
//!
//! Hand-written, and small, because no crate fits this job: `cdr` (serde CDR) covers the
//! payload only, not rmw_zenoh's keys, tokens and attachment; `r2r` and `ros2-client` link a
//! ROS install or speak DDS; `zenoh-plugin-ros2dds` bridges DDS; `hiroz` (0.2) is a whole
//! ROS 2 client stack with its own node and session model, more than publishing two topics
//! from an existing session needs. The formats are fixed and every constant is checked against
//! rmw_zenoh's source or captures of it in the golden tests (`tests/golden.rs`).

pub mod attachment;
pub mod cdr;
pub mod estimate;
pub mod keys;
pub mod msgs;
pub mod types;

pub use attachment::Attachment;
pub use estimate::{CubeStyle, EstimateError, PoseBox, cube_markers, pose_message};
pub use keys::{NameError, NodeName, PublisherInfo, Qos};
pub use msgs::{Header, MarkerArray, Message, PoseWithCovarianceStamped, Time};
