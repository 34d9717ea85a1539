//! # setloc-zenoh — drones exchanging position boxes over Eclipse Zenoh
//!
//! A [`setloc_coop::Transport`] whose messages travel between processes (or machines) over
//! Zenoh, peer to peer, authenticated with the fleet key ([`setloc_wire`]). The core crates
//! never depend on this one.
//!
//! * [`ZenohTransport`]: one drone's link. [`publish`](setloc_coop::Transport::publish) seals
//!   the [`PositionMsg`](setloc_coop::PositionMsg) and puts it on the drone's key;
//!   a subscriber callback (Zenoh's runtime thread) queues what arrives on the neighbours'
//!   keys, and [`drain`](setloc_coop::Transport::drain) verifies it on the caller's thread:
//!   frames without the fleet key, replayed, claiming another drone's id, of another fleet or
//!   version, or malformed are dropped and counted ([`ZenohTransport::rejections`]).
//! * [`PeerConfig`]: peer mode, multicast scouting off, explicit `listen` / `connect` endpoints,
//!   TCP only; by default it listens on 127.0.0.1 alone, never on every interface.
//! * [`box_key`] / [`parse_box_key`]: key expressions `setloc/<fleet>/<id>/box`.
//! * [`free_ports`] / [`loopback_mesh`]: free ports and a full mesh of peers on 127.0.0.1.
//! * [`Ros2Publisher`]: the drone's pose and subpaving as ROS 2 topics over rmw_zenoh
//!   (`docs/ros2.md`).
//!
//! Zenoh's API is asynchronous (tokio); the `Transport` trait is synchronous, so this crate
//! uses Zenoh's blocking calls (`.wait()`) and a channel between the callback and `drain`.

mod config;
mod convert;
mod keys;
mod loopback;
pub mod ros2_publisher;
mod transport;

pub use config::{ConfigError, PeerConfig};
pub use convert::{from_report, to_report};
pub use keys::{box_key, fleet_selector, parse_box_key};
pub use loopback::{free_ports, loopback_mesh};
pub use ros2_publisher::{Ros2Error, Ros2Publisher};
pub use setloc_ros2;
pub use transport::{Traffic, ZenohError, ZenohTransport};
pub use zenoh;
