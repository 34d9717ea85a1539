//! Raw serde types of the scenario format (`schema_version: 1`, `docs/interchange.md`).
//!
//! Revision 1.0 has one `base_station` and per drone one `meas.base_dist`; revision 1.1 has a
//! list `base_stations` of stations with ids and per drone `meas.base_ranges`, each naming its
//! station. A file has one form or the other ([`crate::validate`] says which mixtures are
//! errors).
//!
//! These mirror the JSON one to one and carry no invariants; [`crate::Scenario`] is the
//! validated native form. Unknown fields are ignored (a superset is allowed, e.g. the dataset's
//! per-drone `tracking_failure`); optional fields are written only when present.

use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

use crate::frames::Pose;
use crate::scenario::Bounds;

/// The whole scenario file.
#[allow(missing_docs)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawScenario {
    pub schema_version: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generator: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub conventions: Option<String>,
    pub camera: RawCamera,
    pub room: RawRoom,
    pub bounds: Bounds,
    /// Revision 1.0: the one base station (its id is 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_station: Option<[f64; 3]>,
    /// Revision 1.1: every base station, with its id.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_stations: Option<Vec<RawBaseStation>>,
    pub landmarks: Vec<RawLandmark>,
    pub drones: Vec<RawDrone>,
    #[serde(default)]
    pub inter_dist: Vec<RawInterDist>,
}

/// `camera`: intrinsics and the downward tilt of a camera at the body origin.
#[allow(missing_docs)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawCamera {
    pub px: f64,
    pub py: f64,
    pub u0: f64,
    pub v0: f64,
    pub width: u32,
    pub height: u32,
    pub tilt_down_rad: f64,
}

/// `room`: `[lo, hi]` per world axis.
#[allow(missing_docs)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawRoom {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub z: [f64; 2],
}

/// `base_stations[k]` (revision 1.1).
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawBaseStation {
    pub id: i64,
    pub pos: [f64; 3],
}

/// `landmarks[k]`.
#[allow(missing_docs)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawLandmark {
    pub id: i64,
    pub pos: [Coord; 3],
}

/// One landmark coordinate: a number (exact point) or a `[lo, hi]` pair (setloc extension).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Coord {
    /// An exact coordinate.
    Point(f64),
    /// A bounded coordinate `[lo, hi]`.
    Range([f64; 2]),
}

impl<'de> Deserialize<'de> for Coord {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Coord;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a [lo, hi] pair of numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Coord, E> {
                Ok(Coord::Point(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Coord, E> {
                Ok(Coord::Point(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Coord, E> {
                Ok(Coord::Point(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Coord, A::Error> {
                let lo = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let hi = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(Coord::Range([lo, hi]))
            }
        }
        d.deserialize_any(V)
    }
}

/// `drones[k]`.
#[allow(missing_docs)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawDrone {
    pub id: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub true_pose: Option<Pose>,
    pub meas: RawMeas,
    pub prior: RawPrior,
    /// Dataset extension: the image points of this epoch violate their bounds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracking_failure: Option<bool>,
}

/// `drones[k].meas`.
#[allow(missing_docs)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawMeas {
    pub z: RawValue,
    pub roll: RawValue,
    pub pitch: RawValue,
    /// Revision 1.0: the range to `base_station`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_dist: Option<RawValue>,
    /// Revision 1.1: ranges to stations of `base_stations`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub base_ranges: Vec<RawBaseRange>,
    #[serde(default)]
    pub image: Vec<RawImageObs>,
}

/// `drones[k].meas.base_ranges[m]` (revision 1.1): the range to station `station` (an id).
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawBaseRange {
    pub station: i64,
    #[serde(rename = "true", default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    pub lo: f64,
    pub hi: f64,
}

/// A measured quantity `{"true"?, "value"?, "lo", "hi"}`; only `lo`, `hi` are used to solve.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawValue {
    #[serde(rename = "true", default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    pub lo: f64,
    pub hi: f64,
}

/// `drones[k].meas.image[m]`: landmark `landmark` (an id) seen at `(u, v)`.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawImageObs {
    pub landmark: i64,
    pub u: RawValue,
    pub v: RawValue,
}

/// `drones[k].prior`: the initial box.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawPrior {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub yaw: [f64; 2],
}

/// `inter_dist[k]`: distance between drones `i` and `j` (ids).
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RawInterDist {
    pub i: u32,
    pub j: u32,
    #[serde(rename = "true", default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    pub lo: f64,
    pub hi: f64,
}
