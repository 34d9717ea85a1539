//! The seeded fleet simulator: [`simulate`] turns a [`SimConfig`] into a [`Dataset`].
//!
//! World: drones hover around homes on a circle about the room centre (for 4 drones, near the
//! corners, as in the Codac scenario), each facing the centre ([`Trajectory`]); landmarks stand
//! on pillars and boxes near the centre (heights 0.3–1.5 m, mm-rounded), each visible from at
//! least one home at `t = 0`. A landmark is observed when it is in front (`Zc > min_depth_m`),
//! within `max_view_m` and projects inside the image.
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
use crate::simconfig::{FailureEpisode, FailureKind, FaultConfig, SimConfig};
use crate::simfaults::{DroneDraws, PointDraws, RangeDraws, biased_range, fault_stream};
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
}

/// An upper bound on the size (bytes) of the dataset file of `cfg`, with at most
/// `ranges_per_epoch` inter-drone ranges per epoch (every landmark counted as seen by every
/// drone). In `f64`: absurd configurations must not overflow the estimate.
pub fn estimated_bytes(cfg: &SimConfig, ranges_per_epoch: usize) -> f64 {
    use part_bytes::*;
    let epochs = (cfg.duration_s * cfg.rate_hz).round();
    let (n, m) = (cfg.drones as f64, cfg.landmarks as f64);
    let items = (cfg.failures.len() + cfg.no_base_dist.len()) as f64;
    let (faults, wrong_box) = if cfg.faults.is_default() {
        (0.0, 0.0)
    } else {
        (FAULTS, WRONG_BOX)
    };
    CONFIG
        + faults
        + CONFIG_ITEM * items
        + epochs
            * (EPOCH
                + LANDMARK * m
                + n * (DRONE + IMAGE_POINT * m + wrong_box)
                + RANGE * ranges_per_epoch as f64)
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
    check_size(cfg, limits, None, &ctx)?;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let c = &cfg.camera;
    let camera = Camera::tilted_down(c.px, c.py, c.u0, c.v0, c.width, c.height, c.tilt_down_rad);
    let [rx, ry, rz] = cfg.room;
    let centre = [(rx[0] + rx[1]) / 2.0, (ry[0] + ry[1]) / 2.0];
    let half = f64::min(rx[1] - rx[0], ry[1] - ry[0]) / 2.0;
    let n = cfg.drones;
    let trajectories: Vec<Trajectory> = (0..n)
        .map(|k| {
            let a = 1.25 * std::f64::consts::PI + TAU * k as f64 / n as f64;
            let r = if n == 1 { 0.55 * half } else { 0.78 * half };
            let z = (1.5 + uniform(&mut rng, [-0.2, 0.2])).clamp(rz[0] + 0.3, rz[1] - 0.3);
            // keep 0.6 m from the walls: the excursions are at most 0.5 m
            let x = (centre[0] + r * a.cos()).clamp(rx[0] + 0.6, rx[1] - 0.6);
            let y = (centre[1] + r * a.sin()).clamp(ry[0] + 0.6, ry[1] - 0.6);
            let home = [x, y, z];
            Trajectory::random(&mut rng, home, centre)
        })
        .collect();
    let ranges = count_pairs_in_reach(&trajectories, cfg.comm_range_m);
    check_size(cfg, limits, Some(ranges), &ctx)?;
    let pairs = pairs_in_reach(&trajectories, cfg.comm_range_m, ranges);
    let homes: Vec<Pose> = trajectories.iter().map(|t| t.pose(0.0)).collect();
    let mut landmarks = Vec::with_capacity(cfg.landmarks);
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
                >= n.min(2))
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
    let mut episodes = vec![Vec::new(); n];
    for e in failure_episodes(&mut rng, cfg) {
        episodes[e.drone].push(e);
    }
    let world = World {
        cfg,
        camera,
        landmarks,
        trajectories,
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
/// counted yet, taken as 0), could exceed the size limit.
fn check_size(
    cfg: &SimConfig,
    limits: &SimLimits,
    ranges: Option<usize>,
    ctx: &Ctx,
) -> Result<(), DataError> {
    let estimate = estimated_bytes(cfg, ranges.unwrap_or(0));
    if estimate <= limits.max_bytes as f64 {
        return Ok(());
    }
    let epochs = (cfg.duration_s * cfg.rate_hz).round();
    let ranges = match ranges {
        Some(r) => format!(", up to {r} inter-drone ranges per epoch"),
        None => String::new(),
    };
    Err(DataError::TooLarge {
        file: ctx.file.to_string(),
        what: format!(
            "the dataset ({epochs} epochs of {} drones and {} landmarks{ranges})",
            cfg.drones, cfg.landmarks
        ),
        estimate: estimate.min(u64::MAX as f64) as u64,
        limit: limits.max_bytes,
    })
}

/// True if drones flying `a` and `b` can ever be within `range` of each other: their homes
/// are closer than the range plus both excursions (with a margin for rounding).
fn in_reach(a: &Trajectory, b: &Trajectory, range: f64) -> bool {
    let reach = range + a.max_excursion() + b.max_excursion();
    dist3(a.home, b.home) <= reach * (1.0 + 1e-9) + 1e-9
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

/// The explicit episodes plus `per_drone` random ones for each drone without explicit ones.
fn failure_episodes(rng: &mut impl Rng, cfg: &SimConfig) -> Vec<FailureEpisode> {
    let mut out = cfg.failures.clone();
    let r = cfg.random_failures;
    for drone in (0..cfg.drones).filter(|k| !cfg.failures.iter().any(|f| f.drone == *k)) {
        for _ in 0..r.per_drone {
            let len = uniform(rng, [r.min_s, r.max_s]).min(cfg.duration_s);
            let start_s = uniform(rng, [0.0, cfg.duration_s - len]);
            let kind = if rng.random::<bool>() {
                FailureKind::Blind
            } else {
                FailureKind::Shift
            };
            out.push(FailureEpisode {
                drone,
                start_s,
                end_s: start_s + len,
                kind,
            });
        }
    }
    out
}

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
    landmarks: Vec<[f64; 3]>,
    trajectories: Vec<Trajectory>,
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
            room: cfg.room.map(|[lo, hi]| Interval::new(lo, hi)),
            bounds: cfg.bounds,
            base_stations: vec![BaseStation {
                id: 0,
                pos: cfg.base_station,
            }],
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
        let in_view: Vec<(usize, (f64, f64))> = (self.landmarks.iter().enumerate())
            .filter_map(|(n, l)| Some((n, sees(cfg, &self.camera, pose, *l)?)))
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
        let base = dist3(pose.position(), cfg.base_station);
        let base_ranges = (!cfg.no_base_dist.contains(&k))
            .then(|| BaseRange {
                station_id: 0,
                station: 0,
                d: range(rng, faults, &cfg.faults, base, b.base_dist),
            })
            .into_iter()
            .collect();
        let compass = pose.yaw + uniform(rng, [-b.yaw_prior / 2.0, b.yaw_prior / 2.0]);
        let yaw = Interval::centered(compass, b.yaw_prior).convex_hull(Interval::point(pose.yaw));
        let [rx, ry, _] = cfg.room;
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
