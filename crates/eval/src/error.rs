//! [`EvalError`]: what can go wrong choosing what to evaluate and writing the tables.

use std::path::PathBuf;

/// An evaluation error; the messages name the file or the value at fault.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The dataset has no epoch (or an epoch without drones): there is nothing to evaluate.
    #[error("the dataset has no epoch")]
    NoEpoch,
    /// A requested fleet size is 0 or larger than the dataset's fleet.
    #[error("{k} is not a fleet size of this dataset (1..={n})")]
    FleetSize {
        /// The requested size.
        k: usize,
        /// The largest fleet of the dataset.
        n: usize,
    },
    /// A requested time lies outside the flight (by more than one epoch step).
    #[error("t = {t} s is outside the flight ({first} s to {last} s)")]
    OutsideFlight {
        /// The requested time (s).
        t: f64,
        /// Time of the first epoch (s).
        first: f64,
        /// Time of the last epoch (s).
        last: f64,
    },
    /// A table file could not be written.
    #[error("{}: cannot write", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A CSV table could not be written.
    #[error("{}: cannot write", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: csv::Error,
    },
}
