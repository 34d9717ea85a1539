//! [`Dataset`]: a sequence of epochs, each a [`Scenario`], in the file format
//! `setloc-dataset/1` (`docs/dataset.md`).
//!
//! ```text
//! { "schema": "setloc-dataset/1", "config": <SimConfig>,
//!   "epochs": [ { "t": f64, "scenario": <scenario v1, drones[k].tracking_failure: bool>,
//!                 "wrong_boxes"?: [ {"drone": id, "offset": [dx, dy]} ] } ] }
//! ```
//! Each `scenario` is a scenario file of `schema_version: 1` (a superset: every drone also
//! carries `tracking_failure`, absent ⇒ false), validated by the same rules, with error paths
//! prefixed by `epochs[k].scenario.`. `wrong_boxes` (absent ⇒ none) lists the drones that
//! broadcast a wrong position box in that epoch ([`Epoch::broadcast_offset`]).
//!
//! Whether each measurement holds its bound is read off the truth the scenario carries
//! ([`crate::bounds_check`]); a solver reads neither.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Ctx, DataError};
use crate::interchange::RawScenario;
use crate::scenario::Scenario;
use crate::simconfig::{MAX_COORD_M, SimConfig};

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
    /// The drones that broadcast a wrong position box in this epoch (an injected fault, at
    /// most one entry per drone, in drone order; empty without).
    pub wrong_boxes: Vec<WrongBox>,
}

/// A drone that broadcasts a wrong position box: a fault of its cooperation software, not of
/// its measurements. Its own domain is unaffected; the box it sends its neighbours is its
/// position box moved by `offset`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WrongBox {
    /// The drone's id.
    pub drone: u32,
    /// Horizontal offset `[dx, dy]` (m) added to the box it sends.
    pub offset: [f64; 2],
}

impl Epoch {
    /// The offset `[dx, dy]` (m) the drone at `index` of `scenario.drones` adds to the position
    /// box it broadcasts, if it broadcasts a wrong one in this epoch. Only the cooperation's
    /// sending side may use it (`setloc_coop::Estimator::set_broadcast_offset`): a receiver
    /// must not know.
    pub fn broadcast_offset(&self, index: usize) -> Option<[f64; 2]> {
        let id = self.scenario.drones.get(index)?.id;
        self.wrong_boxes
            .iter()
            .find(|w| w.drone == id)
            .map(|w| w.offset)
    }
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
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    wrong_boxes: Vec<WrongBox>,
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
            check_wrong_boxes(&e.wrong_boxes, &scenario, &ctx, k)?;
            epochs.push(Epoch {
                t: e.t,
                scenario,
                tracking_failure,
                wrong_boxes: e.wrong_boxes.clone(),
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
            check_wrong_boxes(&e.wrong_boxes, &e.scenario, &ctx, k)?;
            epochs.push(RawEpoch {
                t: e.t,
                scenario,
                wrong_boxes: e.wrong_boxes.clone(),
            });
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

/// Each wrong box names a drone of the scenario, once, with a finite offset within
/// [`MAX_COORD_M`]; errors name `epochs[k].wrong_boxes[m]`.
fn check_wrong_boxes(
    boxes: &[WrongBox],
    scn: &Scenario,
    ctx: &Ctx,
    k: usize,
) -> Result<(), DataError> {
    for (m, w) in boxes.iter().enumerate() {
        let path = format!("epochs[{k}].wrong_boxes[{m}]");
        if scn.drone(w.drone).is_none() {
            return Err(ctx.invalid(format!("{path}.drone"), w.drone, "no drone has this id"));
        }
        if boxes[..m].iter().any(|o| o.drone == w.drone) {
            return Err(ctx.invalid(
                format!("{path}.drone"),
                w.drone,
                "a drone broadcasts one box per epoch",
            ));
        }
        if !w
            .offset
            .iter()
            .all(|x| x.is_finite() && x.abs() <= MAX_COORD_M)
        {
            return Err(ctx.invalid(
                format!("{path}.offset"),
                format!("{:?}", w.offset),
                format!("must be finite and within ±{MAX_COORD_M} m"),
            ));
        }
    }
    Ok(())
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
