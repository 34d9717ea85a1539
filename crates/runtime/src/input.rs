//! The epochs a node or a fleet runs: one scenario, or every epoch of a dataset.

use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use setloc_model::{Dataset, Scenario};
use std::path::PathBuf;
use std::sync::Arc;

/// Where the measurements come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Input {
    /// A scenario file (interchange format): one epoch at t = 0.
    Scenario(PathBuf),
    /// A dataset file (setloc-dataset/1): every epoch in turn.
    Dataset(PathBuf),
    /// A recording directory (MILUV): every measurement in time order, tracked over time.
    Recording(PathBuf),
}

/// One epoch of the input: time (s), measurements, the offset a faulty drone adds to the
/// boxes it sends (per drone index; a dataset's `wrong_boxes`).
pub type EpochInput = (f64, Arc<Scenario>, Vec<Option<[f64; 2]>>);

/// The epochs of `input`; an error names the file and what is wrong.
pub fn epochs_of(input: &Input) -> Result<Vec<EpochInput>> {
    match input {
        Input::Scenario(p) => {
            let scn = Scenario::from_path(p)?;
            let n = scn.drones.len();
            Ok(vec![(0.0, Arc::new(scn), vec![None; n])])
        }
        Input::Recording(p) => bail!(
            "{}: a recording is tracked over time, not read as epochs",
            p.display()
        ),
        Input::Dataset(p) => {
            let ds = Dataset::from_path(p)?;
            if ds.epochs.is_empty() {
                bail!("{}: epochs: the dataset has none", p.display());
            }
            Ok(ds
                .epochs
                .iter()
                .map(|e| {
                    let offsets = (0..e.scenario.drones.len())
                        .map(|k| e.broadcast_offset(k))
                        .collect();
                    (e.t, Arc::new(e.scenario.clone()), offsets)
                })
                .collect())
        }
    }
}
