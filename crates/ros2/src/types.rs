//! RIHS01 type hashes (REP 2011) of the published types, as ROS 2 Jazzy computes them; rmw_zenoh
//! puts them in every key expression and liveliness token (`rosidl_stringify_type_hash`:
//! `RIHS01_` + 64 lowercase hex digits), so a subscriber with another definition of the type
//! never matches.
//!
//! Where each value comes from (no ROS 2 install exists here, so they are copied, not
//! computed):
//! * `PoseWithCovarianceStamped`: the `geometry_msgs__msg__PoseWithCovarianceStamped__EXPECTED_HASH`
//!   array that `rosidl_generator_c` (`idl__description.c.em`) writes into the generated
//!   `*__description.c` of every type that references it; four independent generated files
//!   (`nav_msgs/srv/SetMap`, `nav2_msgs/srv/SetInitialPose`, two robot packages) agree byte
//!   for byte.
//! * `MarkerArray`: `visualization_msgs__msg__MarkerArray__TYPE_HASH` in the generated
//!   `visualization_msgs/msg/detail/marker_array__struct.h` (`idl__struct.h.em`), equal to the
//!   value other projects captured from a running Jazzy (`ros2 topic info -v`).
//!
//! The hashes cover the whole type tree, so they change only if a message definition changes
//! (`Marker` did in Iron: texture and mesh fields, which [`crate::msgs::Marker`] has).

/// `geometry_msgs/msg/PoseWithCovarianceStamped`.
pub const POSE_WITH_COVARIANCE_STAMPED_HASH: &str =
    "RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e";

/// `visualization_msgs/msg/MarkerArray`.
pub const MARKER_ARRAY_HASH: &str =
    "RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf";
