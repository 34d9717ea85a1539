//! [`Dataset`]: a sequence of epochs, each a [`Scenario`], in the file format
//! `setloc-dataset/1` (`docs/dataset.md`).
//!
//! ```text
//! { "schema": "setloc-dataset/1", "config": <SimConfig>,
//!   "epochs": [ { "t": f64, "scenario": <scenario v1, drones[k].tracking_failure: bool> } ] }
//! ```
//! Each `scenario` is a scenario file of `schema_version: 1` (a superset: every drone also
//! carries `tracking_failure`, absent ⇒ false), validated by the same rules, with error paths
//! prefixed by `epochs[k].scenario.`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Ctx, DataError};
use crate::interchange::RawScenario;
use crate::scenario::Scenario;
use crate::simconfig::SimConfig;

/// The `schema` tag of a dataset file.
pub const DATASET_SCHEMA: &str = "setloc-dataset/1";

/// A multi-epoch dataset with the configuration that produced it.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    /// The simulator configuration.
    pub config: SimConfig,
    /// The epochs, in time order.
    pub epochs: Vec<Epoch>,
}

/// One epoch: a full scenario plus per-drone ground-truth flags.
#[derive(Clone, Debug, PartialEq)]
pub struct Epoch {
    /// Time (s).
    pub t: f64,
    /// The measurements of this epoch.
    pub scenario: Scenario,
    /// Per drone (aligned with `scenario.drones`): true iff its image points violate their
    /// bounds in this epoch (evaluation only; a solver must not read it).
    pub tracking_failure: Vec<bool>,
}

#[derive(Serialize, Deserialize)]
struct RawDataset {
    schema: String,
    config: SimConfig,
    epochs: Vec<RawEpoch>,
}

#[derive(Serialize, Deserialize)]
struct RawEpoch {
    t: f64,
    scenario: RawScenario,
}

impl Dataset {
    /// Reads and validates a dataset file; errors name `path`.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, DataError> {
        let (file, text) = DataError::read_file(path.as_ref())?;
        Self::from_json_str(&text, &file)
    }

    /// Parses and validates dataset JSON; `origin` names the source in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Self, DataError> {
        let raw: RawDataset = DataError::parse(text, origin)?;
        let ctx = Ctx::new(origin);
        if raw.schema != DATASET_SCHEMA {
            return Err(ctx.invalid("schema", &raw.schema, format!("expected {DATASET_SCHEMA}")));
        }
        raw.config.check_in(&Ctx {
            file: origin,
            prefix: "config.".into(),
        })?;
        let mut epochs = Vec::with_capacity(raw.epochs.len());
        let mut last = f64::NEG_INFINITY;
        for (k, e) in raw.epochs.iter().enumerate() {
            if !e.t.is_finite() || e.t < last {
                return Err(ctx.invalid(
                    format!("epochs[{k}].t"),
                    e.t,
                    "times must be finite and non-decreasing",
                ));
            }
            last = e.t;
            let sctx = Ctx {
                file: origin,
                prefix: format!("epochs[{k}].scenario."),
            };
            let scenario = crate::validate::validate(&e.scenario, &sctx)?;
            let tracking_failure = e
                .scenario
                .drones
                .iter()
                .map(|d| d.tracking_failure.unwrap_or(false))
                .collect();
            epochs.push(Epoch {
                t: e.t,
                scenario,
                tracking_failure,
            });
        }
        Ok(Dataset {
            config: raw.config,
            epochs,
        })
    }

    /// Pretty JSON in the format `setloc-dataset/1`.
    pub fn to_json(&self) -> Result<String, DataError> {
        let raw = self.to_raw("<dataset>")?;
        Ok(serde_json::to_string_pretty(&raw).expect("dataset serializes") + "\n")
    }

    fn to_raw(&self, file: &str) -> Result<RawDataset, DataError> {
        let mut epochs = Vec::with_capacity(self.epochs.len());
        for (k, e) in self.epochs.iter().enumerate() {
            let ctx = Ctx::new(file);
            if e.tracking_failure.len() != e.scenario.drones.len() {
                let n = e.tracking_failure.len();
                return Err(ctx.invalid(
                    format!("epochs[{k}].tracking_failure"),
                    n,
                    "one flag per drone",
                ));
            }
            let mut scenario =
                crate::export::to_raw(&e.scenario, file).map_err(|err| prefixed(err, k))?;
            for (d, f) in scenario.drones.iter_mut().zip(&e.tracking_failure) {
                d.tracking_failure = Some(*f);
            }
            epochs.push(RawEpoch { t: e.t, scenario });
        }
        Ok(RawDataset {
            schema: DATASET_SCHEMA.to_string(),
            config: self.config.clone(),
            epochs,
        })
    }

    /// Writes [`Dataset::to_json`] to `path`, streamed (the text is never whole in memory).
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), DataError> {
        use std::io::Write;
        let file = path.as_ref().display().to_string();
        let raw = self.to_raw(&file)?;
        let io = |source| DataError::Io {
            file: file.clone(),
            source,
        };
        let mut w = std::io::BufWriter::new(std::fs::File::create(path.as_ref()).map_err(io)?);
        serde_json::to_writer_pretty(&mut w, &raw).map_err(|e| io(e.into()))?;
        w.write_all(b"\n").map_err(io)?;
        w.flush().map_err(io)
    }
}

fn prefixed(err: DataError, k: usize) -> DataError {
    match err {
        DataError::Invalid {
            file,
            path,
            value,
            reason,
        } => DataError::Invalid {
            file,
            path: format!("epochs[{k}].scenario.{path}"),
            value,
            reason,
        },
        other => other,
    }
}
