//! # setloc-eval — the paper's Table 1 experiment
//!
//! One job: run a dataset through the own solves and the cooperation for every fleet size,
//! collect one record per drone and epoch, build Table 1 from them and write it as CSV and
//! JSON. The cooperation runtime (`setloc-coop`) and the model (`setloc-model`) know nothing of
//! it; the `setloc eval` and `setloc demo` commands call it.
//!
//! * [`select`]: what runs — the fleet sizes ([`largest_fleet`], [`fleet_sizes`]), their
//!   sub-scenarios ([`sub_fleet`]), the epochs kept for pictures ([`pick_snapshots`],
//!   [`nearest_epoch`]).
//! * [`run`]: [`evaluate_dataset`] — own solves once per epoch, one cooperation per fleet size,
//!   epochs in parallel, results in epoch order ([`DatasetEval`]: records and [`Snapshot`]s).
//! * [`record`]: [`DroneEpoch`], one drone in one epoch for one fleet size, before and after
//!   cooperation, each domain measured by [`DomainEval`] (box count, hull widths, error,
//!   containment of the truth).
//! * [`table1`]: [`Table1`], the means per fleet size and drone ([`CellStats`]).
//! * [`faults`]: Table 2, [`FaultSummary`]: per fleet size, containment, empty domains and
//!   width of the healthy drone-epochs (own measurements within their bounds, from the
//!   dataset's truth) apart from the faulty ones.
//! * [`truth`]: the ground truth of the faults per drone and fleet ([`fleet_truth`]: own
//!   measurements outside their bounds, bad ranges, faulty neighbours, wrong boxes).
//! * [`detections`]: the suspicions of fault-tolerant cooperation against the injected truth
//!   ([`fleet_detections`]: true and false alarms, missed wrong neighbours, own tracker).
//! * [`guarantee`]: the stated assumption of the cooperation's guarantee, checked per
//!   drone-epoch against the truth ([`fleet_guarantee`], [`own_covered`]).
//! * [`report`]: Table 1 as text, `table1.csv`, `table1.json`, `epochs.csv`; Table 2 as text,
//!   `faults.csv`, `faults.json`.
//!
//! The figures are drawn by the `setloc` binary from [`DatasetEval`]: drawing needs a plotting
//! library and an embedded font, which a user of the numbers should not have to build.
//! Nothing here prints.
//!
//! ```no_run
//! use setloc_coop::CoopOptions;
//! use setloc_eval::{EvalOptions, Table1, evaluate_dataset, largest_fleet, pick_snapshots};
//! let ds = setloc_model::simulate(&setloc_model::SimConfig::default()).unwrap();
//! let opts = EvalOptions {
//!     coop: CoopOptions::default(),
//!     fleet_sizes: (1..=largest_fleet(&ds).unwrap()).collect(),
//!     snapshots: pick_snapshots(&ds, 4),
//! };
//! let ev = evaluate_dataset(&ds, &opts, &|| ()).unwrap();
//! let table = Table1::from_records(&ev.records);
//! print!("{}", setloc_eval::report::table1_text(&table, ds.epochs.len(), &opts.coop));
//! ```

pub mod detections;
mod error;
pub mod faults;
pub mod guarantee;
pub mod record;
pub mod report;
pub mod run;
pub mod select;
pub mod table1;
pub mod truth;

pub use detections::{Detections, OwnFacts, fleet_detections};
pub use error::EvalError;
pub use faults::{FaultRow, FaultSummary};
pub use guarantee::{fleet_guarantee, own_covered};
pub use record::{DomainEval, DroneEpoch};
pub use run::{
    DatasetEval, EvalOptions, SNAPSHOT_DRONES, Snapshot, SnapshotDrone, evaluate_dataset,
    evaluate_epoch,
};
pub use select::{fleet_sizes, largest_fleet, nearest_epoch, pick_snapshots, sub_fleet};
pub use table1::{CellStats, Table1};
pub use truth::{DroneTruth, fleet_truth};
