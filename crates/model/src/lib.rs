//! # setloc-model — the drone-fleet model of setloc
//!
//! Everything that knows what a drone, a camera or a landmark is, in plain `f64` and
//! [`setloc_interval::Interval`] data:
//!
//! * [`frames`]: **the** frame conventions (rotation order, world → body, rigid mountings),
//!   written once;
//! * [`Camera`]: pinhole intrinsics, mounting, projection;
//! * [`Scenario`]: one epoch of fleet measurements, read from / written to the interchange
//!   format `schema_version: 1` with validated, path-naming errors ([`DataError`]);
//!   raw serde mirror in [`interchange`];
//! * [`result`]: the result format `setloc-result/1`;
//! * [`sim`] ([`SimConfig`], [`Trajectory`](trajectory::Trajectory)) and [`Dataset`]: a seeded
//!   fleet simulator of the paper's experiment and its multi-epoch file format
//!   `setloc-dataset/1` (`docs/dataset.md`), with injected faults ([`FaultConfig`]) and
//!   their ground truth ([`bounds_check`]: which measurements hold their bounds);
//! * [`csp`]: one drone's constraint satisfaction problem — each sensor's measurement as
//!   `(expression, target)` pairs over the pose box, compiled into one tape and contracted by
//!   the contractors [`csp::Contraction`] composes (`setloc-ctc`'s `CtcHc4 & CtcCentred &
//!   CtcJoint`) — and [`csp::solve_drone`], which paves it with the paper's fallback to the
//!   base range alone when the image is inconsistent.
//!
//! The contractors and the paver themselves live in `setloc-ctc`, cooperation between drones in
//! `setloc-coop`. Nothing here prints.
//!
//! ```
//! use setloc_model::{Camera, Pose};
//! let cam = Camera::tilted_down(560.0, 560.0, 320.0, 180.0, 640, 360, 20f64.to_radians());
//! let pose = Pose { x: 0.0, y: 0.0, z: 1.5, roll: 0.0, pitch: 0.0, yaw: 0.0 };
//! let (u, v) = cam.project(&pose, [3.0, 0.0, 1.0]).unwrap();
//! assert!(cam.in_image(u, v));
//! ```

pub mod bounds_check;
pub mod camera;
pub mod csp;
pub mod dataset;
pub mod error;
pub mod export;
pub mod frames;
pub mod interchange;
pub mod result;
pub mod scenario;
pub mod serde_ext;
pub mod sim;
pub mod simconfig;
pub mod simconfig_file;
mod simfaults;
mod simlayout;
pub mod trajectory;
mod validate;

pub use camera::Camera;
pub use dataset::{Dataset, Epoch, WrongBox};
pub use error::DataError;
pub use frames::{Pose, RigidTransform, rot_wb};
pub use result::{Box3, DomainStatus, DroneResult, ResultFile};
pub use scenario::{
    BaseRange, BaseStation, Bounds, DroneMeas, ImageObs, InterDist, Landmark, Prior, Scenario,
};
pub use sim::{SimLimits, simulate, simulate_within};
pub use simconfig::{
    FailureEpisode, FailureKind, FaultConfig, Layout, RandomFailures, SimConfig,
    TILED_BASE_RANGE_M, TILED_MAX_VIEW_M, TILED_RADIO_RANGE_M,
};
pub use simconfig_file::read_sim_config;
