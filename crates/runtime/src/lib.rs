//! # setloc-runtime — the fleet runtime
//!
//! One job: run drones as a fleet. A drone as a node ([`run_node`]: its own solve from what it
//! knows of the input, cooperation over Zenoh with the protocol its options name, its part of
//! the result), and a fleet ([`run_fleet`]: one node process per drone over Zenoh on
//! 127.0.0.1, or one thread per drone over the in-process bus), gathered into one result.
//!
//! Nothing here parses flags: the command line turns its flags into [`NodeOptions`] and
//! [`FleetOptions`] once, and a launched node receives its [`NodeOptions`] whole, as one
//! serialized value (`setloc node --options FILE`), so a child runs with exactly the settings
//! its launcher validated. Zenoh itself stays behind `setloc-zenoh`.
//!
//! * [`Input`], [`epochs_of`]: the epochs of a scenario or dataset file.
//! * [`own_view`], [`own_estimator`]: what one drone knows of an epoch, and its own solve.
//! * [`NodePart`], [`NodeEpoch`], [`NetReport`]: a node's part of the result (its file).
//! * [`FleetRun`]: the gathered parts, the result files and the summary of a fleet run.
//! * [`run_recording_node`], [`run_recording_fleet`]: a recording tracked over time, one node
//!   per drone, with the replay's boxes ([`TrackPart`]).

mod fleet;
mod input;
mod net;
mod node;
mod part;
mod recording;
mod view;

pub use fleet::{FleetOptions, FleetRun, FleetTransport, run_fleet};
pub use input::{EpochInput, Input, epochs_of};
pub use net::NetOptions;
pub use node::{KEY_ENV, NodeOptions, run_node};
pub use part::{NetReport, NodeEpoch, NodePart, PART_SCHEMA, read_part};
pub use recording::{
    Recording, RecordingRun, TRACK_PART_SCHEMA, TrackPart, read_track_part, run_recording_fleet,
    run_recording_node,
};
pub use view::{drone_result, own_estimator, own_view};
