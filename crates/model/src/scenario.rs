//! [`Scenario`]: one epoch of fleet measurements, validated, with intervals as
//! [`setloc_interval::Interval`].
//!
//! Read from and written to the interchange format `schema_version: 1` (see
//! [`crate::interchange`] and `docs/interchange.md`; revision 1.1 adds several base stations). Measurement intervals are the file's
//! `lo`/`hi` doubles exactly (`Interval::new(lo, hi)`), never recomputed from `value ± bound`.

use std::path::Path;

use serde::{Deserialize, Serialize};
use setloc_interval::Interval;

use crate::camera::Camera;
use crate::error::{Ctx, DataError};
use crate::frames::Pose;
use crate::interchange::RawScenario;

/// A scenario: the camera, the room, the landmarks and each drone's measurements for one epoch.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The camera model shared by all drones.
    pub camera: Camera,
    /// The room `[x, y, z]` (m).
    pub room: [Interval; 3],
    /// The half-widths the measurements were generated with (informational only: solving
    /// uses the intervals).
    pub bounds: Bounds,
    /// The UWB base stations (possibly none); a revision 1.0 file's single `base_station` is
    /// the station of id 0.
    pub base_stations: Vec<BaseStation>,
    /// Georeferenced landmarks; an exact landmark has degenerate intervals.
    pub landmarks: Vec<Landmark>,
    /// One entry per drone, in file order (at least one).
    pub drones: Vec<DroneMeas>,
    /// Inter-drone distance measurements (empty without cooperation).
    pub inter_dist: Vec<InterDist>,
    /// Seed of the generator, when given.
    pub seed: Option<u64>,
    /// Name of the generator, when given.
    pub generator: Option<String>,
}

/// Measurement half-widths `b` (`interval = [value − b, value + b]`), in m, rad and px.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    pub pixel: f64,
    pub base_dist: f64,
    pub inter_dist: f64,
    pub z: f64,
    pub roll: f64,
    pub pitch: f64,
    pub yaw_prior: f64,
}

impl Bounds {
    /// `(json name, value)` of every field, in file order.
    pub fn named(&self) -> [(&'static str, f64); 7] {
        [
            ("pixel", self.pixel),
            ("base_dist", self.base_dist),
            ("inter_dist", self.inter_dist),
            ("z", self.z),
            ("roll", self.roll),
            ("pitch", self.pitch),
            ("yaw_prior", self.yaw_prior),
        ]
    }
}

/// A landmark: file id and position box in W (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landmark {
    /// Id used by image observations.
    pub id: i64,
    /// Position `[X, Y, Z]`; degenerate for an exact landmark.
    pub pos: [Interval; 3],
}

/// A UWB base station: file id and position in W (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseStation {
    /// Id named by the drones' ranges (unique in the scenario).
    pub id: i64,
    /// Position `[x, y, z]` (m).
    pub pos: [f64; 3],
}

/// A measured UWB range from a drone to a base station, `‖p − station‖` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseRange {
    /// The station's file id.
    pub station_id: i64,
    /// Index of the station in [`Scenario::base_stations`].
    pub station: usize,
    /// Measured distance interval (`lo >= 0`).
    pub d: Interval,
}

/// One drone's measurements in one epoch.
#[derive(Clone, Debug, PartialEq)]
pub struct DroneMeas {
    /// Drone id (unique in the scenario).
    pub id: u32,
    /// Ground truth, for evaluation only: never used to solve.
    pub true_pose: Option<Pose>,
    /// Altimeter: world z (m).
    pub z: Interval,
    /// IMU roll (rad).
    pub roll: Interval,
    /// IMU pitch (rad).
    pub pitch: Interval,
    /// UWB ranges to base stations (m), in file order (possibly none).
    pub base_ranges: Vec<BaseRange>,
    /// Landmark observations (possibly none).
    pub image: Vec<ImageObs>,
    /// Initial box over `(x, y, yaw)`.
    pub prior: Prior,
}

/// The initial box of a drone's unknowns.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prior {
    pub x: Interval,
    pub y: Interval,
    pub yaw: Interval,
}

/// A landmark seen at pixel `(u, v)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageObs {
    /// The landmark's file id.
    pub landmark_id: i64,
    /// Index of the landmark in [`Scenario::landmarks`].
    pub landmark: usize,
    /// Measured u (px).
    pub u: Interval,
    /// Measured v (px).
    pub v: Interval,
    /// True pixel, for evaluation only.
    pub true_uv: Option<(f64, f64)>,
}

/// A measured distance between drones `i` and `j` (ids), `‖p_i − p_j‖` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterDist {
    /// First drone id.
    pub i: u32,
    /// Second drone id (`!= i`).
    pub j: u32,
    /// Measured distance interval (`lo >= 0`).
    pub d: Interval,
    /// True distance, for evaluation only.
    pub truth: Option<f64>,
}

impl Scenario {
    /// Reads and validates a scenario file; errors name `path`.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, DataError> {
        let (file, text) = DataError::read_file(path.as_ref())?;
        Self::from_json_str(&text, &file)
    }

    /// Parses and validates scenario JSON; `origin` names the source in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Self, DataError> {
        let raw: RawScenario = DataError::parse(text, origin)?;
        Self::from_raw(&raw, origin)
    }

    /// Validates raw interchange data (see [`crate::interchange`]); `origin` names it in errors.
    pub fn from_raw(raw: &RawScenario, origin: &str) -> Result<Self, DataError> {
        crate::validate::validate(raw, &Ctx::new(origin))
    }

    /// The position of the station `r` measures.
    pub fn station_pos(&self, r: &BaseRange) -> [f64; 3] {
        self.base_stations[r.station].pos
    }

    /// The drone with this id.
    pub fn drone(&self, id: u32) -> Option<&DroneMeas> {
        self.drones.iter().find(|d| d.id == id)
    }

    /// Converts back to raw interchange data (see [`crate::export`] for the rules).
    pub fn to_raw(&self) -> Result<RawScenario, DataError> {
        crate::export::to_raw(self, "<scenario>")
    }

    /// Pretty JSON in the interchange format `schema_version: 1`.
    pub fn to_json(&self) -> Result<String, DataError> {
        let raw = crate::export::to_raw(self, "<scenario>")?;
        Ok(serde_json::to_string_pretty(&raw).expect("raw scenario serializes"))
    }

    /// Writes [`Scenario::to_json`] to `path`.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), DataError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let raw = crate::export::to_raw(self, &file)?;
        let text = serde_json::to_string_pretty(&raw).expect("raw scenario serializes");
        std::fs::write(path, text + "\n").map_err(|source| DataError::Io { file, source })
    }
}
