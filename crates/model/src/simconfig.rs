//! [`SimConfig`]: every knob of the fleet simulator, with a paper-like default.
//!
//! The default mirrors the experiment of Kenmogne, Drevelle & Marchand: 4 drones, 5 landmarks,
//! ±0.5 px, ±5 cm ranges, 20 s at 5 Hz (100 epochs) in a 4 × 4 × 2.5 m room, drone R1 (index 0)
//! without valid image tracking for half of the run (blind 5–10 s, then tracking on wrong
//! points 10–15 s), the other drones failing occasionally (one random episode each).
//!
//! Large fleets: [`Layout::Tiles`] (or [`SimConfig::tiled`]) repeats that room as tiles of
//! [`SimConfig::tile_drones`] drones, each with its landmarks and base station, so that the
//! area, the landmarks and the stations grow with the fleet at one room's density.

use serde::{Deserialize, Serialize};

use crate::error::{Ctx, DataError};
use crate::interchange::RawCamera;
use crate::scenario::Bounds;

/// Largest fleet: neighbours in radio range are searched among all pairs of drones.
/// (A tiled world of this many drones has up to `MAX_DRONES` landmarks per landmark of a tile.)
pub const MAX_DRONES: usize = 10_000;
/// Most landmarks (of the room, or of each tile): each is placed by up to 1000 trials against
/// every home of its room.
pub const MAX_LANDMARKS: usize = 1_000;
/// Most random failure episodes per drone.
pub const MAX_RANDOM_FAILURES: usize = 1_000;
/// Largest coordinate of the room and the base station (m): far beyond any room, and small
/// enough that every sum and difference of coordinates is exact to the millimetre.
pub const MAX_COORD_M: f64 = 1e6;

/// The simulator's configuration (written as `config` in a dataset file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Number of drones (ids `1..=drones`, index `k` has id `k + 1`).
    pub drones: usize,
    /// Number of landmarks (ids `0..landmarks`).
    pub landmarks: usize,
    /// Seed of the ChaCha8 generator: same seed, same dataset, byte for byte.
    pub seed: u64,
    /// Length of the run (s).
    pub duration_s: f64,
    /// Epoch rate (Hz): epoch `k` is at `t = k / rate_hz`, `k < round(duration_s · rate_hz)`.
    pub rate_hz: f64,
    /// Room `[lo, hi]` per world axis (m); also the x, y prior of every drone (of its tile's
    /// copy of the room with [`Layout::Tiles`]).
    pub room: [[f64; 2]; 3],
    /// How the world grows with the fleet (absent in a file ⇒ [`Layout::Room`], and written
    /// only when not, so room datasets are the same files as before layouts existed).
    #[serde(default, skip_serializing_if = "Layout::is_room")]
    pub layout: Layout,
    /// Drones per tile with [`Layout::Tiles`] (default 4, the paper's fleet; ignored in a
    /// room). Absent in a file ⇒ 4, written only when not 4.
    #[serde(
        default = "default_tile_drones",
        skip_serializing_if = "is_default_tile_drones"
    )]
    pub tile_drones: usize,
    /// Camera intrinsics and downward tilt (as in the scenario format).
    pub camera: RawCamera,
    /// Measurement half-widths.
    pub bounds: Bounds,
    /// UWB base station position (m) in the room (with [`Layout::Tiles`], each tile has one at
    /// the same place in its copy of the room).
    pub base_station: [f64; 3],
    /// Inter-drone ranges exist only between drones closer than this (m).
    pub comm_range_m: f64,
    /// Ranges to base stations exist only for stations closer than this (m); absent: to every
    /// station (written only when given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_range_m: Option<f64>,
    /// A drone ranges at most this many stations of those in range, the nearest in the epoch
    /// (ties: the lower id); absent: all of them (written only when given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_base_ranges: Option<usize>,
    /// Landmarks farther than this are not seen (m).
    pub max_view_m: f64,
    /// Landmarks with optical depth `Zc` below this are not seen (m).
    pub min_depth_m: f64,
    /// Indices of drones without a UWB range to the base station.
    pub no_base_dist: Vec<usize>,
    /// Magnitude range of the image shift during a [`FailureKind::Shift`] episode (px).
    pub shift_px: [f64; 2],
    /// Explicit failure episodes.
    pub failures: Vec<FailureEpisode>,
    /// Random failure episodes for the drones without explicit ones.
    pub random_failures: RandomFailures,
    /// Injected faults beyond the episodes (all rates 0 by default; absent in the file ⇒
    /// the default, and written only when not the default, so a dataset without injected
    /// faults is the same file as before they existed).
    #[serde(default, skip_serializing_if = "FaultConfig::is_default")]
    pub faults: FaultConfig,
}

/// How the simulated world grows with the fleet.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// Every drone in [`SimConfig::room`], on one circle (the paper's experiment): a large
    /// fleet is crowded, every drone within radio range of every other.
    #[default]
    Room,
    /// The room repeated as tiles on a square grid, [`SimConfig::tile_drones`] drones in each
    /// (the last tile may have fewer), each tile with [`SimConfig::landmarks`] landmarks and a
    /// base station of its own placed as in the room: a drone of any fleet flies in the world
    /// a drone of a one-tile fleet flies in (its x, y prior is its tile).
    Tiles,
}

impl Layout {
    /// True for [`Layout::Room`].
    pub fn is_room(&self) -> bool {
        *self == Layout::Room
    }
}

/// Default [`SimConfig::tile_drones`]: the paper's fleet.
pub const DEFAULT_TILE_DRONES: usize = 4;

fn default_tile_drones() -> usize {
    DEFAULT_TILE_DRONES
}

fn is_default_tile_drones(n: &usize) -> bool {
    *n == DEFAULT_TILE_DRONES
}

/// Inter-drone radio range of [`SimConfig::tiled`] (m): in the default 4 × 4 m tiles of 4
/// drones (homes about 2 m apart), about 8 neighbours per drone.
pub const TILED_RADIO_RANGE_M: f64 = 3.5;
/// Base-station range of [`SimConfig::tiled`] (m): every drone reaches its own tile's station
/// (at most 4.75 m away in the default room), as every drone of the room reaches its one; of
/// the stations in range it ranges the nearest ([`SimConfig::max_base_ranges`] 1), one range
/// as in the room.
pub const TILED_BASE_RANGE_M: f64 = 5.0;
/// Camera range of [`SimConfig::tiled`] (m): a drone sees the landmarks of its own tile (at
/// most 2.9 m away in the default room, all of them within 8 m as in the room) and none of
/// the other tiles', as a drone of the room sees no other landmarks.
pub const TILED_MAX_VIEW_M: f64 = 3.5;

/// Faults injected at random, each with its own rate (a probability in `[0, 1]`), drawn from
/// a generator stream of their own: the noise of every measurement is the same at any rate,
/// and with one seed the faults of a lower rate are a subset of those of a higher one.
///
/// A fault is an injected *cause*; whether a measurement then violates its bound is read off
/// the truth ([`crate::bounds_check`]), e.g. an NLOS bias below the bound is no violation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FaultConfig {
    /// Per image point: the tracker reports the pixel of another landmark in view (a random
    /// pixel of the image if none) as this landmark. Not applied to a shifted image.
    pub wrong_association_rate: f64,
    /// Per drone and epoch outside a failure episode: every image point shifted by
    /// [`SimConfig::shift_px`], as in a [`FailureKind::Shift`] episode.
    pub shift_rate: f64,
    /// Per UWB range (to the base and between drones): a positive non-line-of-sight bias
    /// drawn uniformly in [`FaultConfig::nlos_bias_m`] is added to the measured value.
    pub nlos_rate: f64,
    /// `[lo, hi]` of the NLOS bias (m). The range violates its bound `b` for certain when
    /// `lo > 2b` (the noise is within `±b`); the default `[0.2, 1.0]` does at `b = 0.05`.
    pub nlos_bias_m: [f64; 2],
    /// Per drone and epoch: the drone broadcasts its position box offset horizontally by a
    /// vector of length in [`FaultConfig::wrong_box_offset_m`] (random direction); its own
    /// domain is untouched (`Epoch::broadcast_offset`).
    pub wrong_box_rate: f64,
    /// `[lo, hi]` of the length of a wrong box's offset (m).
    pub wrong_box_offset_m: [f64; 2],
}

impl Default for FaultConfig {
    fn default() -> Self {
        FaultConfig {
            wrong_association_rate: 0.0,
            shift_rate: 0.0,
            nlos_rate: 0.0,
            // MILUV's UWB ranges: 99th percentile of the error +0.96 m.
            nlos_bias_m: [0.2, 1.0],
            wrong_box_rate: 0.0,
            wrong_box_offset_m: [0.5, 2.0],
        }
    }
}

impl FaultConfig {
    /// True for the default (no fault injected).
    pub fn is_default(&self) -> bool {
        *self == FaultConfig::default()
    }

    /// `(json name, value)` of every rate.
    pub fn rates(&self) -> [(&'static str, f64); 4] {
        [
            ("wrong_association_rate", self.wrong_association_rate),
            ("shift_rate", self.shift_rate),
            ("nlos_rate", self.nlos_rate),
            ("wrong_box_rate", self.wrong_box_rate),
        ]
    }

    /// `(json name, [lo, hi])` of every magnitude range (m).
    pub fn ranges(&self) -> [(&'static str, [f64; 2]); 2] {
        [
            ("nlos_bias_m", self.nlos_bias_m),
            ("wrong_box_offset_m", self.wrong_box_offset_m),
        ]
    }

    /// Checks every rate (finite, in `[0, 1]`) and range (finite, `0 <= lo <= hi <=`
    /// [`MAX_COORD_M`]); errors name `faults.<field>`.
    pub(crate) fn check_in(&self, ctx: &Ctx) -> Result<(), DataError> {
        for (name, p) in self.rates() {
            if !(p.is_finite() && (0.0..=1.0).contains(&p)) {
                return Err(ctx.invalid(
                    format!("faults.{name}"),
                    p,
                    "a probability: must be in [0, 1]",
                ));
            }
        }
        for (name, [lo, hi]) in self.ranges() {
            if !(lo.is_finite() && hi.is_finite() && 0.0 <= lo && lo <= hi && hi <= MAX_COORD_M) {
                return Err(ctx.invalid(
                    format!("faults.{name}"),
                    format!("[{lo}, {hi}]"),
                    format!("need finite 0 <= lo <= hi <= {MAX_COORD_M} m"),
                ));
            }
        }
        Ok(())
    }
}

/// A time window in which one drone's image tracking fails.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailureEpisode {
    /// Drone index (0-based).
    pub drone: usize,
    /// Start time (s, inclusive).
    pub start_s: f64,
    /// End time (s, exclusive).
    pub end_s: f64,
    /// What the tracker does.
    pub kind: FailureKind,
}

/// How image tracking fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// No landmark is reported (empty image): the bounds still hold.
    Blind,
    /// Every reported point is shifted by a random offset of [`SimConfig::shift_px`] pixels:
    /// the bounds are violated (`tracking_failure = true`).
    Shift,
}

/// Random failure episodes: `per_drone` each, duration uniform in `[min_s, max_s]`, kind 50/50.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RandomFailures {
    pub per_drone: usize,
    pub min_s: f64,
    pub max_s: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            drones: 4,
            landmarks: 5,
            seed: 1,
            duration_s: 20.0,
            rate_hz: 5.0,
            room: [[0.0, 4.0], [0.0, 4.0], [0.0, 2.5]],
            layout: Layout::Room,
            tile_drones: DEFAULT_TILE_DRONES,
            camera: RawCamera {
                px: 560.0,
                py: 560.0,
                u0: 320.0,
                v0: 180.0,
                width: 640,
                height: 360,
                tilt_down_rad: 20f64.to_radians(),
            },
            bounds: Bounds {
                pixel: 0.5,
                base_dist: 0.05,
                inter_dist: 0.05,
                z: 0.01,
                roll: 0.1f64.to_radians(),
                pitch: 0.1f64.to_radians(),
                yaw_prior: 10f64.to_radians(),
            },
            base_station: [3.8, 0.2, 0.4],
            comm_range_m: 10.0,
            base_range_m: None,
            max_base_ranges: None,
            max_view_m: 8.0,
            min_depth_m: 0.1,
            no_base_dist: Vec::new(),
            shift_px: [15.0, 40.0],
            failures: vec![
                FailureEpisode {
                    drone: 0,
                    start_s: 5.0,
                    end_s: 10.0,
                    kind: FailureKind::Blind,
                },
                FailureEpisode {
                    drone: 0,
                    start_s: 10.0,
                    end_s: 15.0,
                    kind: FailureKind::Shift,
                },
            ],
            random_failures: RandomFailures {
                per_drone: 1,
                min_s: 0.6,
                max_s: 2.0,
            },
            faults: FaultConfig::default(),
        }
    }
}

impl SimConfig {
    /// This configuration with the world growing with the fleet: [`Layout::Tiles`], and the
    /// ranges that keep a drone's world its tile's and its neighbourhood bounded
    /// ([`TILED_RADIO_RANGE_M`], [`TILED_BASE_RANGE_M`], [`TILED_MAX_VIEW_M`]).
    pub fn tiled(self) -> SimConfig {
        SimConfig {
            layout: Layout::Tiles,
            comm_range_m: TILED_RADIO_RANGE_M,
            base_range_m: Some(TILED_BASE_RANGE_M),
            max_base_ranges: Some(1),
            max_view_m: TILED_MAX_VIEW_M,
            ..self
        }
    }

    /// Number of epochs: `round(duration_s · rate_hz)`.
    pub fn epochs(&self) -> usize {
        (self.duration_s * self.rate_hz).round() as usize
    }

    /// Checks the configuration: every number finite and in its range, every count below the
    /// simulator's limits ([`MAX_DRONES`], ...), every drone index known; errors name the field
    /// (`origin` names the source). The size of the dataset is checked by the simulator.
    pub fn check(&self, origin: &str) -> Result<(), DataError> {
        self.check_in(&Ctx::new(origin))
    }

    pub(crate) fn check_in(&self, ctx: &Ctx) -> Result<(), DataError> {
        let pos = |path: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(ctx.invalid(path, x, "must be finite and > 0"))
            }
        };
        let at_most = |path: &str, x: usize, max: usize, why: &str| {
            if x <= max {
                Ok(())
            } else {
                Err(ctx.invalid(path, x, format!("at most {max} ({why})")))
            }
        };
        let coord = |path: String, x: f64| {
            if x.is_finite() && x.abs() <= MAX_COORD_M {
                Ok(())
            } else {
                Err(ctx.invalid(
                    path,
                    x,
                    format!("must be finite and within ±{MAX_COORD_M} m"),
                ))
            }
        };
        if self.drones == 0 {
            return Err(ctx.invalid("drones", 0, "at least one drone"));
        }
        at_most(
            "drones",
            self.drones,
            MAX_DRONES,
            "the simulator searches radio neighbours among all pairs",
        )?;
        at_most(
            "landmarks",
            self.landmarks,
            MAX_LANDMARKS,
            "each is placed by trial against every drone",
        )?;
        pos("duration_s", self.duration_s)?;
        pos("rate_hz", self.rate_hz)?;
        if self.epochs() == 0 {
            return Err(ctx.invalid(
                "duration_s",
                self.duration_s,
                "shorter than one epoch at rate_hz: the flight would have no epoch",
            ));
        }
        pos("comm_range_m", self.comm_range_m)?;
        if let Some(r) = self.base_range_m {
            pos("base_range_m", r)?;
        }
        if self.max_base_ranges == Some(0) {
            return Err(ctx.invalid(
                "max_base_ranges",
                0,
                "at least 1 (no_base_dist lists drones without any)",
            ));
        }
        if self.tile_drones == 0 {
            return Err(ctx.invalid("tile_drones", 0, "at least one drone per tile"));
        }
        pos("max_view_m", self.max_view_m)?;
        if !(self.min_depth_m.is_finite() && self.min_depth_m >= 0.0) {
            return Err(ctx.invalid("min_depth_m", self.min_depth_m, "must be finite and >= 0"));
        }
        pos("camera.px", self.camera.px)?;
        pos("camera.py", self.camera.py)?;
        for (name, v) in [
            ("u0", self.camera.u0),
            ("v0", self.camera.v0),
            ("tilt_down_rad", self.camera.tilt_down_rad),
        ] {
            if !v.is_finite() {
                return Err(ctx.invalid(format!("camera.{name}"), v, "must be finite"));
            }
        }
        for (name, v) in [("width", self.camera.width), ("height", self.camera.height)] {
            if v == 0 {
                return Err(ctx.invalid(format!("camera.{name}"), v, "must be > 0"));
            }
        }
        for (a, [lo, hi]) in self.room.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(ctx.invalid(
                    format!("room[{a}]"),
                    format!("[{lo}, {hi}]"),
                    "need finite lo < hi",
                ));
            }
            coord(format!("room[{a}][0]"), *lo)?;
            coord(format!("room[{a}][1]"), *hi)?;
            let min = if a < 2 { 1.2 } else { 0.6 };
            if hi - lo < min {
                return Err(ctx.invalid(
                    format!("room[{a}]"),
                    format!("[{lo}, {hi}]"),
                    format!("need >= {min} m"),
                ));
            }
        }
        for (a, &x) in self.base_station.iter().enumerate() {
            coord(format!("base_station[{a}]"), x)?;
        }
        for (name, b) in self.bounds.named() {
            if !(b.is_finite() && b >= 0.0) {
                return Err(ctx.invalid(format!("bounds.{name}"), b, "must be finite and >= 0"));
            }
        }
        for (k, &d) in self.no_base_dist.iter().enumerate() {
            if d >= self.drones {
                return Err(ctx.invalid(
                    format!("no_base_dist[{k}]"),
                    d,
                    "no drone has this index",
                ));
            }
        }
        let [s0, s1] = self.shift_px;
        if !(s0.is_finite() && s1.is_finite() && 0.0 <= s0 && s0 <= s1) {
            return Err(ctx.invalid("shift_px", format!("[{s0}, {s1}]"), "need 0 <= lo <= hi"));
        }
        for (k, f) in self.failures.iter().enumerate() {
            if f.drone >= self.drones {
                return Err(ctx.invalid(
                    format!("failures[{k}].drone"),
                    f.drone,
                    "no drone has this index",
                ));
            }
            if !(f.start_s.is_finite() && f.end_s.is_finite() && f.start_s <= f.end_s) {
                return Err(ctx.invalid(
                    format!("failures[{k}]"),
                    format!("[{}, {}]", f.start_s, f.end_s),
                    "need finite start_s <= end_s",
                ));
            }
        }
        let r = &self.random_failures;
        at_most(
            "random_failures.per_drone",
            r.per_drone,
            MAX_RANDOM_FAILURES,
            "episodes per drone",
        )?;
        if !(r.min_s.is_finite() && r.max_s.is_finite() && 0.0 <= r.min_s && r.min_s <= r.max_s) {
            return Err(ctx.invalid(
                "random_failures",
                format!("[{}, {}]", r.min_s, r.max_s),
                "need 0 <= min_s <= max_s",
            ));
        }
        self.faults.check_in(ctx)
    }
}
