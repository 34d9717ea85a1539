//! The seeded fleet simulator: [`simulate`] turns a [`SimConfig`] into a [`Dataset`].
//!
//! World: drones hover around homes on a circle about the room centre (for 4 drones, near the
//! corners, as in the Codac scenario), each facing the centre ([`Trajectory`]); landmarks stand
//! on pillars and boxes near the centre (heights 0.3–1.5 m, mm-rounded), each visible from at
//! least two homes (one in a one-drone room) at `t = 0`. A landmark is observed when it is in
//! front (`Zc > min_depth_m`), within `max_view_m` and projects inside the image. With
//! [`Layout::Tiles`](crate::Layout::Tiles) the room is repeated as tiles (`simlayout.rs`),
//! each with its drones, landmarks and base station placed as in a room of that many drones;
//! a drone measures its range to every station within [`SimConfig::base_range_m`] (to every
//! station without it), or to the [`SimConfig::max_base_ranges`] nearest of them.
//!
//! Noise: `value = truth + U(−b, b)`, interval `[value − b, value + b]` rounded outward and
//! hulled with the truth (a no-op except at the last ulp), so **the truth is inside every
//! interval** unless the drone's image is under a [`FailureKind::Shift`] episode or a fault
//! is injected ([`FaultConfig`]: wrong associations, shifted images, NLOS ranges, wrong
//! broadcast boxes; drawn in `simfaults.rs`). Distance intervals are clamped to
//! `lo >= 0`. Yaw prior: compass `m = yaw + U(−b/2, b/2)`, prior `[m − b, m + b]` with
//! `b = yaw_prior`. Prior x, y: the room. One ChaCha8 stream drives everything but the faults,
//! which have a stream of their own, each in a fixed order: same config ⇒ byte-identical
//! dataset, and the same noise at any fault rate.
//!
//! Bounded: the configuration is checked ([`SimConfig::check`]) and the size of the dataset
//! estimated (an upper bound, [`estimated_bytes`]) before any epoch is allocated; a dataset
//! over [`SimLimits::max_bytes`] is an error. Inter-drone ranges exist only between drones
//! within radio range ([`SimConfig::comm_range_m`]), searched among the pairs whose flights can
//! come that close.

use std::f64::consts::TAU;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use setloc_interval::Interval;

use crate::camera::Camera;
use crate::dataset::{Dataset, Epoch, WrongBox};
use crate::error::{Ctx, DataError};
use crate::frames::Pose;
use crate::scenario::{
    BaseRange, BaseStation, DroneMeas, ImageObs, InterDist, Landmark, Prior, Scenario,
};
use crate::simconfig::{FailureEpisode, FailureKind, FaultConfig, Layout, SimConfig};
use crate::simfaults::{DroneDraws, PointDraws, RangeDraws, biased_range, fault_stream};
use crate::simlayout::Tiling;
use crate::trajectory::{Trajectory, uniform};

/// The `generator` name written into simulated scenarios.
pub const GENERATOR: &str = "setloc-model sim";

/// Limits on what the simulator may produce.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SimLimits {
    /// Largest dataset to produce, in bytes of the pretty JSON file (the dataset in memory is
    /// smaller). Default [`DEFAULT_MAX_DATASET_BYTES`].
    pub max_bytes: u64,
}

/// Default dataset size limit: 256 MB, 150 times the demo's dataset (1.7 MB).
pub const DEFAULT_MAX_DATASET_BYTES: u64 = 256_000_000;

impl Default for SimLimits {
    fn default() -> Self {
        SimLimits {
            max_bytes: DEFAULT_MAX_DATASET_BYTES,
        }
    }
}

/// Upper bounds on the bytes of each part of a dataset file (pretty JSON with 17-digit
/// numbers; the demo's largest are 1232, 125, 1339, 475 and 203 bytes, and the config 1195).
mod part_bytes {
    /// The config without its failure episodes and drone lists.
    pub const CONFIG: f64 = 1600.0;
    /// One failure episode or list entry of the config.
    pub const CONFIG_ITEM: f64 = 160.0;
    /// An epoch without landmarks, drones or ranges (time, camera, room, bounds, ...).
    pub const EPOCH: f64 = 1500.0;
    /// A landmark.
    pub const LANDMARK: f64 = 160.0;
    /// A drone without image points (truth, z, roll, pitch, base range, prior, flag).
    pub const DRONE: f64 = 1600.0;
    /// An image point.
    pub const IMAGE_POINT: f64 = 560.0;
    /// An inter-drone range.
    pub const RANGE: f64 = 260.0;
    /// The injected faults' settings in the config.
    pub const FAULTS: f64 = 400.0;
    /// One wrong broadcast box of an epoch.
    pub const WRONG_BOX: f64 = 120.0;
    /// A base range beyond the first (which `DRONE` counts), and a base station.
    pub const BASE_RANGE: f64 = 260.0;
}

/// An upper bound on the size (bytes) of the dataset file of `cfg`, with at most
/// `ranges_per_epoch` inter-drone ranges per epoch (every landmark and station of the tiles
/// within reach of a drone counted as seen by it). In `f64`: absurd configurations must not
/// overflow the estimate.
pub fn estimated_bytes(cfg: &SimConfig, ranges_per_epoch: usize) -> f64 {
    let tiling = Tiling::new(cfg);
    // Excursions are at most 0.5 m horizontally.
    let seen_tiles = tiling.tiles_within(cfg.max_view_m + 0.5) as f64;
    let station_tiles = (cfg.base_range_m)
        .map_or(tiling.tiles() as f64, |r| {
            tiling.tiles_within(r + 0.5) as f64
        })
        .min(cfg.max_base_ranges.map_or(f64::INFINITY, |m| m as f64));
    let n = cfg.drones as f64;
    bytes_of(
        cfg,
        EpochCounts {
            inter_ranges: ranges_per_epoch as f64,
            image_points: n * cfg.landmarks as f64 * seen_tiles,
            base_ranges: n * station_tiles,
        },
    )
}

/// The most of each variable-size part an epoch can hold.
#[derive(Clone, Copy, Debug)]
struct EpochCounts {
    inter_ranges: f64,
    image_points: f64,
    base_ranges: f64,
}

/// The size bound of a dataset of `cfg` whose epochs hold at most `c`.
fn bytes_of(cfg: &SimConfig, c: EpochCounts) -> f64 {
    use part_bytes::*;
    let epochs = (cfg.duration_s * cfg.rate_hz).round();
    let tiles = Tiling::new(cfg).tiles() as f64;
    let n = cfg.drones as f64;
    let items = (cfg.failures.len() + cfg.no_base_dist.len()) as f64;
    let (faults, wrong_box) = if cfg.faults.is_default() {
        (0.0, 0.0)
    } else {
        (FAULTS, WRONG_BOX)
    };
    // `DRONE` counts one base range per drone and `EPOCH` one station.
    let extra_base = (c.base_ranges - n).max(0.0) + (tiles - 1.0);
    CONFIG
        + faults
        + CONFIG_ITEM * items
        + epochs
            * (EPOCH
                + LANDMARK * cfg.landmarks as f64 * tiles
                + BASE_RANGE * extra_base
                + n * (DRONE + wrong_box)
                + IMAGE_POINT * c.image_points
                + RANGE * c.inter_ranges)
}

/// Runs the simulator within the default [`SimLimits`]. Errors: an invalid config, a dataset
/// over the size limit, or landmarks that cannot be placed visibly.
pub fn simulate(cfg: &SimConfig) -> Result<Dataset, DataError> {
    simulate_within(cfg, &SimLimits::default())
}

/// Runs the simulator; errors as [`simulate`], with `limits`.
pub fn simulate_within(cfg: &SimConfig, limits: &SimLimits) -> Result<Dataset, DataError> {
    let ctx = Ctx::new("<sim config>");
    cfg.check_in(&ctx)?;
    // Before the rest of the config is allocated: a fleet too large for the limit is
    // reported without counting its pairs.
    check_size(cfg, limits, None, None, &ctx)?;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let c = &cfg.camera;
    let camera = Camera::tilted_down(c.px, c.py, c.u0, c.v0, c.width, c.height, c.tilt_down_rad);
    let tiling = Tiling::new(cfg);
    let n = cfg.drones;
    let trajectories: Vec<Trajectory> = (0..n)
        .map(|k| {
            let t = tiling.tile_of(k);
            let (here, [rx, ry, rz]) = (tiling.drones_in(t), tiling.room(t));
            let (slot, nt) = (k - here.start, here.len());
            let (centre, half) = centre_and_half(tiling.room(t));
            let a = 1.25 * std::f64::consts::PI + TAU * slot as f64 / nt as f64;
            let r = if nt == 1 { 0.55 * half } else { 0.78 * half };
            let z = (1.5 + uniform(&mut rng, [-0.2, 0.2])).clamp(rz[0] + 0.3, rz[1] - 0.3);
            // keep 0.6 m from the walls: the excursions are at most 0.5 m
            let x = (centre[0] + r * a.cos()).clamp(rx[0] + 0.6, rx[1] - 0.6);
            let y = (centre[1] + r * a.sin()).clamp(ry[0] + 0.6, ry[1] - 0.6);
            let home = [x, y, z];
            Trajectory::random(&mut rng, home, centre)
        })
        .collect();
    let ranges = count_pairs_in_reach(&trajectories, cfg.comm_range_m);
    check_size(cfg, limits, Some(ranges), None, &ctx)?;
    let pairs = pairs_in_reach(&trajectories, cfg.comm_range_m, ranges);
    let homes: Vec<Pose> = trajectories.iter().map(|t| t.pose(0.0)).collect();
    let mut landmarks = Vec::with_capacity(cfg.landmarks * tiling.tiles());
    for t in 0..tiling.tiles() {
        let (centre, half) = centre_and_half(tiling.room(t));
        let rz = cfg.room[2];
        let homes = &homes[tiling.drones_in(t)];
        for _ in 0..cfg.landmarks {
            let placed = (0..1000).find_map(|_| {
                let (rad, ang) = (
                    0.3 * half * rng.random::<f64>().sqrt(),
                    uniform(&mut rng, [0.0, TAU]),
                );
                let h = uniform(&mut rng, [0.5, 1.3]).clamp(rz[0], rz[1]);
                let p = [centre[0] + rad * ang.cos(), centre[1] + rad * ang.sin(), h]
                    .map(|v| (v * 1000.0).round() / 1000.0);
                (homes
                    .iter()
                    .filter(|h| sees(cfg, &camera, h, p).is_some())
                    .count()
                    >= homes.len().min(2))
                .then_some(p)
            });
            let p = placed.ok_or_else(|| {
                ctx.invalid(
                    "landmarks",
                    cfg.landmarks,
                    "could not place a visible landmark",
                )
            })?;
            landmarks.push(p);
        }
    }
    let stations: Vec<[f64; 3]> = (0..tiling.tiles())
        .map(|t| tiling.place(t, cfg.base_station))
        .collect();
    let in_view = in_view_candidates(cfg, &trajectories, &landmarks);
    let in_base_range = base_candidates(cfg, &trajectories, &stations);
    let seen = |c: &[Vec<usize>]| c.iter().map(Vec::len).sum::<usize>();
    let counts = (seen(&in_view), seen(&in_base_range));
    check_size(cfg, limits, Some(ranges), Some(counts), &ctx)?;
    let mut episodes = vec![Vec::new(); n];
    for e in failure_episodes(&mut rng, cfg) {
        episodes[e.drone].push(e);
    }
    let world = World {
        cfg,
        camera,
        extent: tiling.extent(),
        priors: (0..n).map(|k| tiling.room(tiling.tile_of(k))).collect(),
        landmarks,
        stations,
        trajectories,
        in_view,
        in_base_range,
        episodes,
        pairs,
    };
    let mut faults = fault_stream(cfg.seed);
    let epochs = (0..cfg.epochs())
        .map(|k| world.epoch(&mut rng, &mut faults, k as f64 / cfg.rate_hz))
        .collect();
    Ok(Dataset {
        config: cfg.clone(),
        epochs,
    })
}

/// The error if the dataset of `cfg`, with `ranges` inter-drone ranges per epoch (`None`: not
/// counted yet, taken as 0) and, in a tiled world, `seen` image points and base ranges per
/// epoch (`None`: not known yet, taken as 0), could exceed the size limit. (A room's drones
/// are counted as seeing every landmark: its bound does not need the homes.)
fn check_size(
    cfg: &SimConfig,
    limits: &SimLimits,
    ranges: Option<usize>,
    seen: Option<(usize, usize)>,
    ctx: &Ctx,
) -> Result<(), DataError> {
    let estimate = match cfg.layout {
        Layout::Room => estimated_bytes(cfg, ranges.unwrap_or(0)),
        Layout::Tiles => {
            let (image_points, base_ranges) = seen.unwrap_or((0, 0));
            bytes_of(
                cfg,
                EpochCounts {
                    inter_ranges: ranges.unwrap_or(0) as f64,
                    image_points: image_points as f64,
                    base_ranges: base_ranges as f64,
                },
            )
        }
    };
    if estimate <= limits.max_bytes as f64 {
        return Ok(());
    }
    let epochs = (cfg.duration_s * cfg.rate_hz).round();
    let ranges = match ranges {
        Some(r) => format!(", up to {r} inter-drone ranges per epoch"),
        None => String::new(),
    };
    let landmarks = Tiling::new(cfg).tiles() * cfg.landmarks;
    Err(DataError::TooLarge {
        file: ctx.file.to_string(),
        what: format!(
            "the dataset ({epochs} epochs of {} drones and {landmarks} landmarks{ranges})",
            cfg.drones
        ),
        estimate: estimate.min(u64::MAX as f64) as u64,
        limit: limits.max_bytes,
    })
}

/// The centre `(x, y)` of `room` and half its smaller side.
fn centre_and_half([rx, ry, _]: [[f64; 2]; 3]) -> ([f64; 2], f64) {
    let centre = [(rx[0] + rx[1]) / 2.0, (ry[0] + ry[1]) / 2.0];
    (centre, f64::min(rx[1] - rx[0], ry[1] - ry[0]) / 2.0)
}

/// True if a drone flying `tr` can ever be within `range` of the point `p`, with a margin
/// for rounding.
fn can_reach(tr: &Trajectory, p: [f64; 3], range: f64) -> bool {
    let reach = range + tr.max_excursion();
    dist3(tr.home, p) <= reach * (1.0 + 1e-9) + 1e-9
}

/// For each drone, the landmarks (indices, ascending) it can ever see: those within
/// `max_view_m` of some point of its flight. Only they are projected in each epoch, so a
/// drone's cost does not grow with the world.
fn in_view_candidates(
    cfg: &SimConfig,
    trajectories: &[Trajectory],
    landmarks: &[[f64; 3]],
) -> Vec<Vec<usize>> {
    (trajectories.iter())
        .map(|tr| {
            (0..landmarks.len())
                .filter(|&n| can_reach(tr, landmarks[n], cfg.max_view_m))
                .collect()
        })
        .collect()
}

/// For each drone, the base stations (indices, ascending) it can ever be within
/// `base_range_m` of (every station without a base range; none for `no_base_dist`).
fn base_candidates(
    cfg: &SimConfig,
    trajectories: &[Trajectory],
    stations: &[[f64; 3]],
) -> Vec<Vec<usize>> {
    (trajectories.iter().enumerate())
        .map(|(k, tr)| {
            if cfg.no_base_dist.contains(&k) {
                return Vec::new();
            }
            (0..stations.len())
                .filter(|&s| {
                    cfg.base_range_m
                        .is_none_or(|r| can_reach(tr, stations[s], r))
                })
                .collect()
        })
        .collect()
}

/// True if drones flying `a` and `b` can ever be within `range` of each other: their homes
/// are closer than the range plus both excursions (with a margin for rounding).
fn in_reach(a: &Trajectory, b: &Trajectory, range: f64) -> bool {
    // (range + a) + b, as the sum was always written: the same bits, the same pairs
    can_reach(b, a.home, range + a.max_excursion())
}

/// The number of pairs of drones that can ever be in radio range (one pass over all pairs,
/// without allocating: it decides whether the list may be built).
fn count_pairs_in_reach(trajectories: &[Trajectory], range: f64) -> usize {
    let mut count = 0;
    for (i, a) in trajectories.iter().enumerate() {
        count += trajectories[i + 1..]
            .iter()
            .filter(|b| in_reach(a, b, range))
            .count();
    }
    count
}

/// The pairs `(i, j)`, `i < j`, of drones that can ever be in radio range, in lexicographic
/// order: the only pairs an epoch has to measure (the others are never in range).
fn pairs_in_reach(trajectories: &[Trajectory], range: f64, count: usize) -> Vec<(usize, usize)> {
    let mut pairs = Vec::with_capacity(count);
    for (i, a) in trajectories.iter().enumerate() {
        for (j, b) in trajectories.iter().enumerate().skip(i + 1) {
            if in_reach(a, b, range) {
                pairs.push((i, j));
            }
        }
    }
    pairs
}

/// Pixel of `l` if `pose` observes it (in front, in range, inside the image).
pub fn sees(cfg: &SimConfig, camera: &Camera, pose: &Pose, l: [f64; 3]) -> Option<(f64, f64)> {
    let [_, _, zc] = camera.camera_coords(pose, l);
    let d = (0..3)
        .map(|a| (l[a] - pose.position()[a]).powi(2))
        .sum::<f64>()
        .sqrt();
    let (u, v) = camera.project(pose, l)?;
    (zc > cfg.min_depth_m && d <= cfg.max_view_m && camera.in_image(u, v)).then_some((u, v))
}

/// The explicit episodes plus `per_drone` random ones for each drone without explicit ones,
/// placed in a window of at least [`EPISODE_WINDOW_S`]: a shorter flight is the start of such a
/// window and keeps the episodes (or the parts of them) that fall in it. Without the window a
/// 1 s flight put every drone in an episode of 0.6-2 s (91 % of the drone-epochs of a 100-drone
/// flight blind or shifted, against 3 % in a 50 s flight), so a short flight of a large fleet
/// was another world per drone. Flights of the window's length or longer are unchanged.
fn failure_episodes(rng: &mut impl Rng, cfg: &SimConfig) -> Vec<FailureEpisode> {
    let mut out = cfg.failures.clone();
    let r = cfg.random_failures;
    let window = cfg.duration_s.max(EPISODE_WINDOW_S);
    for drone in (0..cfg.drones).filter(|k| !cfg.failures.iter().any(|f| f.drone == *k)) {
        for _ in 0..r.per_drone {
            let len = uniform(rng, [r.min_s, r.max_s]).min(window);
            let start_s = uniform(rng, [0.0, window - len]);
            let kind = if rng.random::<bool>() {
                FailureKind::Blind
            } else {
                FailureKind::Shift
            };
            if start_s >= cfg.duration_s {
                continue; // after the flight
            }
            out.push(FailureEpisode {
                drone,
                start_s,
                end_s: (start_s + len).min(cfg.duration_s),
                kind,
            });
        }
    }
    out
}

/// The shortest window random failure episodes are placed in (s): the default flight's
/// length, so that the default flight, and every longer one, is simulated as before.
pub const EPISODE_WINDOW_S: f64 = 20.0;

/// `[value − b, value + b]` around a noisy value, rounded outward and hulled with the truth.
fn bounded(rng: &mut impl Rng, truth: f64, b: f64) -> Interval {
    let value = truth + uniform(rng, [-b, b]);
    Interval::centered(value, b).convex_hull(Interval::point(truth))
}

/// A distance interval: [`bounded`], clamped to `lo >= 0`.
fn distance(rng: &mut impl Rng, truth: f64, b: f64) -> Interval {
    let d = bounded(rng, truth, b);
    Interval::new(d.inf().max(0.0), d.sup())
}

/// The Euclidean distance, as the simulator computes every true range (so a reader that
/// recomputes one from the true poses gets the same bits).
pub(crate) fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

struct World<'a> {
    cfg: &'a SimConfig,
    camera: Camera,
    /// The box of every room of the world (the scenario's `room`).
    extent: [[f64; 2]; 3],
    /// Each drone's room, its x, y prior.
    priors: Vec<[[f64; 2]; 3]>,
    landmarks: Vec<[f64; 3]>,
    /// Base station positions; the id of station `s` is `s`.
    stations: Vec<[f64; 3]>,
    trajectories: Vec<Trajectory>,
    /// Per drone, the landmarks it can see ([`in_view_candidates`]).
    in_view: Vec<Vec<usize>>,
    /// Per drone, the stations it can range ([`base_candidates`]).
    in_base_range: Vec<Vec<usize>>,
    /// Failure episodes of each drone, in the order they were drawn.
    episodes: Vec<Vec<FailureEpisode>>,
    /// The pairs of drones that can be in radio range ([`pairs_in_reach`]).
    pairs: Vec<(usize, usize)>,
}

impl World<'_> {
    /// Epoch at `t`: noise from `rng`, faults from `faults`.
    fn epoch(&self, rng: &mut impl Rng, faults: &mut impl Rng, t: f64) -> Epoch {
        let cfg = self.cfg;
        let poses: Vec<Pose> = self.trajectories.iter().map(|tr| tr.pose(t)).collect();
        let mut drones = Vec::with_capacity(poses.len());
        let mut tracking_failure = Vec::with_capacity(poses.len());
        let mut wrong_boxes = Vec::new();
        for (k, pose) in poses.iter().enumerate() {
            let fail = self.episodes[k]
                .iter()
                .find(|e| e.start_s <= t && t < e.end_s);
            let (d, failed, offset) = self.drone(rng, faults, k, pose, fail.map(|e| e.kind));
            if let Some(offset) = offset {
                wrong_boxes.push(WrongBox {
                    drone: d.id,
                    offset,
                });
            }
            drones.push(d);
            tracking_failure.push(failed);
        }
        let mut inter_dist = Vec::new();
        for &(i, j) in &self.pairs {
            let truth = dist3(poses[i].position(), poses[j].position());
            if truth <= cfg.comm_range_m {
                let d = range(rng, faults, &cfg.faults, truth, cfg.bounds.inter_dist);
                inter_dist.push(InterDist {
                    i: drones[i].id,
                    j: drones[j].id,
                    d,
                    truth: Some(truth),
                });
            }
        }
        let scenario = Scenario {
            camera: self.camera,
            room: self.extent.map(|[lo, hi]| Interval::new(lo, hi)),
            bounds: cfg.bounds,
            base_stations: (self.stations.iter().enumerate())
                .map(|(s, &pos)| BaseStation { id: s as i64, pos })
                .collect(),
            landmarks: (self.landmarks.iter().enumerate())
                .map(|(id, p)| Landmark {
                    id: id as i64,
                    pos: p.map(Interval::point),
                })
                .collect(),
            drones,
            inter_dist,
            seed: Some(cfg.seed),
            generator: Some(GENERATOR.to_string()),
        };
        Epoch {
            t,
            scenario,
            tracking_failure,
            wrong_boxes,
        }
    }

    /// One drone's measurements, the flag true iff a reported image point misses its truth,
    /// and the offset of its broadcast box if it broadcasts a wrong one.
    fn drone(
        &self,
        rng: &mut impl Rng,
        faults: &mut impl Rng,
        k: usize,
        pose: &Pose,
        fail: Option<FailureKind>,
    ) -> (DroneMeas, bool, Option<[f64; 2]>) {
        let (cfg, b) = (self.cfg, self.cfg.bounds);
        let episode_shift = (fail == Some(FailureKind::Shift)).then(|| {
            let (m, a) = (uniform(rng, cfg.shift_px), uniform(rng, [0.0, TAU]));
            (m * a.cos(), m * a.sin())
        });
        let draws = DroneDraws::draw(faults);
        let shift = match fail {
            Some(_) => episode_shift,
            None => draws.shift(&cfg.faults, cfg.shift_px),
        };
        let in_view: Vec<(usize, (f64, f64))> = (self.in_view[k].iter())
            .filter_map(|&n| Some((n, sees(cfg, &self.camera, pose, self.landmarks[n])?)))
            .collect();
        let true_pixels: Vec<(f64, f64)> = in_view.iter().map(|&(_, p)| p).collect();
        let size = (self.camera.width as f64, self.camera.height as f64);
        let mut image = Vec::new();
        let mut failed = false;
        for (slot, &(n, (tu, tv))) in in_view.iter().enumerate() {
            let point = PointDraws::draw(faults);
            if fail == Some(FailureKind::Blind) {
                continue;
            }
            let (u, v) = match shift {
                None => {
                    let healthy = (bounded(rng, tu, b.pixel), bounded(rng, tv, b.pixel));
                    point
                        .wrong_association(&cfg.faults, slot, &true_pixels, b.pixel, size)
                        .unwrap_or(healthy)
                }
                Some((du, dv)) => {
                    let u =
                        Interval::centered(tu + du + uniform(rng, [-b.pixel, b.pixel]), b.pixel);
                    let v =
                        Interval::centered(tv + dv + uniform(rng, [-b.pixel, b.pixel]), b.pixel);
                    if !self.camera.in_image(u.mid(), v.mid()) {
                        continue; // a tracker reports nothing outside the image
                    }
                    (u, v)
                }
            };
            failed |= !(u.contains(tu) && v.contains(tv));
            image.push(ImageObs {
                landmark_id: n as i64,
                landmark: n,
                u,
                v,
                true_uv: Some((tu, tv)),
            });
        }
        let mut in_range: Vec<(f64, usize)> = (self.in_base_range[k].iter())
            .map(|&s| (dist3(pose.position(), self.stations[s]), s))
            .filter(|&(truth, _)| cfg.base_range_m.is_none_or(|r| truth <= r))
            .collect();
        if let Some(most) = cfg.max_base_ranges
            && in_range.len() > most
        {
            // The nearest, then back in station order.
            in_range.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            in_range.truncate(most);
            in_range.sort_by_key(|&(_, s)| s);
        }
        let base_ranges = (in_range.into_iter())
            .map(|(truth, s)| BaseRange {
                station_id: s as i64,
                station: s,
                d: range(rng, faults, &cfg.faults, truth, b.base_dist),
            })
            .collect();
        let compass = pose.yaw + uniform(rng, [-b.yaw_prior / 2.0, b.yaw_prior / 2.0]);
        let yaw = Interval::centered(compass, b.yaw_prior).convex_hull(Interval::point(pose.yaw));
        let [rx, ry, _] = self.priors[k];
        let meas = DroneMeas {
            id: k as u32 + 1,
            true_pose: Some(*pose),
            z: bounded(rng, pose.z, b.z),
            roll: bounded(rng, pose.roll, b.roll),
            pitch: bounded(rng, pose.pitch, b.pitch),
            base_ranges,
            image,
            prior: Prior {
                x: Interval::new(rx[0], rx[1]),
                y: Interval::new(ry[0], ry[1]),
                yaw,
            },
        };
        (meas, failed, draws.wrong_box(&cfg.faults))
    }
}

/// A UWB range: [`distance`], or with an NLOS bias if one is injected (`faults` drawn from the
/// fault stream either way).
fn range(
    rng: &mut impl Rng,
    faults: &mut impl Rng,
    cfg: &FaultConfig,
    truth: f64,
    b: f64,
) -> Interval {
    match RangeDraws::draw(faults).nlos_bias(cfg) {
        Some(bias) => biased_range(rng, truth, b, bias),
        None => distance(rng, truth, b),
    }
}
