//! Replay of a UTIAS MR.CLAM dataset (five ground robots, range-bearing to 15 landmarks and
//! to each other, commanded odometry, Vicon truth): loader ([`load`]), bounds from the
//! calibration segment ([`calibrate`]; the heading drift over a span in [`drift`], the
//! distance error over a span in [`distance`], both built on [`spans`]), the
//! range-bearing model on the engine ([`model`]), the guaranteed tracker ([`tracker`]) and
//! the baseline beside it: the centralised cooperative EKF ([`ekf`], on the crate's one EKF
//! kernel [`crate::ekf`]) with its noise from the calibration segment ([`ekf_noise`]). (The
//! decentralised EKF it is compared with lives in the example `mrclam_ekf`.)
//!
//! The estimators see only [`load::Sensors`] and the [`calibrate::Bounds`]; the truth
//! ([`load::Truth`]) goes to the calibration, which reads it only before
//! [`CALIBRATION_END`], and to the evaluation. See `docs/replay-mrclam.md`.

pub mod calibrate;
pub mod distance;
pub mod drift;
pub mod ekf;
pub mod ekf_noise;
pub mod load;
pub mod model;
pub mod spans;
pub mod tracker;
pub mod truth;

use crate::{Layout, Replay, ReplayError, ReplayOptions, RobotTrack, TrackPoint};
use calibrate::Bounds;
use ekf_noise::{EkfNoise, NoiseReport};
use setloc_model::csp::MaxOutliers;
use setloc_track::CorrectionStats;
use std::path::Path;
use tracker::TrackerConfig;

/// End of the calibration segment (s): bounds come from before it, evaluation from after.
pub const CALIBRATION_END: f64 = 60.0;
/// The evaluation rate's period (s): 10 Hz.
pub const EVAL_PERIOD: f64 = 0.1;
/// Measurements in each robot's window.
pub const WINDOW: usize = 6;
/// Outliers tolerated per window with [`MaxOutliers::Auto`].
pub const AUTO_OUTLIERS: usize = 1;
/// The robots start at most this far (m) outside the landmarks' bounding box (Dataset 7's
/// robots start within 0.3 m of it and roam up to 1.4 m outside it).
pub const ARENA_MARGIN: f64 = 2.0;
/// Sectors the unknown initial heading is cut into (0.39 rad each).
pub const HEADING_SECTORS: usize = 16;

/// A replay with what only MR.CLAM has: the typed bounds and per-robot counts.
#[derive(Clone, Debug)]
pub struct MrClamRun {
    /// The shared outcome.
    pub replay: Replay,
    /// The bounds used.
    pub bounds: Bounds,
    /// The tracker's configuration.
    pub config: TrackerConfig,
    /// Per robot, the tracker's correction counts.
    pub corrections: Vec<CorrectionStats>,
    /// The EKF's noise, and the calibration statistics it was chosen from.
    pub ekf_noise: (EkfNoise, NoiseReport),
    /// Per robot, the EKF's start (the tracker's first single box).
    pub ekf_start: Vec<ekf::Start>,
    /// Per robot (the observer), the measurements the EKF's gate dropped.
    pub ekf_gated: Vec<usize>,
    /// Per robot (the observer), the measurements the EKF skipped as not finite.
    pub ekf_skipped: Vec<usize>,
    /// The evaluation instants (from the start; the tracks keep those after the calibration
    /// segment).
    pub eval: Vec<f64>,
    /// The sensors the estimators saw (to run another EKF on the same start: [`Self::with_ekf`]).
    pub sensors: load::Sensors,
    /// Per robot, misread barcodes dropped by the loader.
    pub misreads: Vec<usize>,
    /// Per robot, when the tracker's heading sectors merged into one box (s; `None`: never).
    pub converged_at: Vec<Option<f64>>,
}

/// The tracker's configuration for `opts`.
pub fn config(opts: &ReplayOptions) -> TrackerConfig {
    TrackerConfig {
        window: WINDOW,
        q: match opts.max_outliers {
            MaxOutliers::Fixed(q) => q,
            MaxOutliers::Auto => AUTO_OUTLIERS,
        },
        cooperation: opts.cooperation,
        arena_margin: ARENA_MARGIN,
        sectors: HEADING_SECTORS,
        heading_drift: true,
        // Off: on Dataset 7 it narrows the boxes by 2-4 % only (docs/replay-mrclam.md).
        distance: false,
    }
}

/// The evaluation instants: every [`EVAL_PERIOD`] from the first to `end`.
fn instants(end: f64) -> Vec<f64> {
    let n = (end / EVAL_PERIOD).floor() as usize;
    (1..=n).map(|k| k as f64 * EVAL_PERIOD).collect()
}

/// A loaded recording, its bounds (calibration segment) and its evaluation instants: what
/// the replay and every node of a fleet start from.
pub struct Prepared {
    /// The recording.
    pub rec: load::Recording,
    /// Its bounds.
    pub bounds: Bounds,
    /// The evaluation instants.
    pub eval: Vec<f64>,
    /// The end of the replayed part: the truth's and every odometry's (s).
    pub end: f64,
}

/// Loads and calibrates the recording in `dir`.
pub fn prepare(dir: &Path) -> Result<Prepared, ReplayError> {
    let rec = load::load(dir)?;
    let bounds = calibrate::calibrate(&rec.sensors, &rec.truth, CALIBRATION_END)
        .map_err(|e| ReplayError::Solve(format!("{}: {e}", dir.display())))?;
    let end = rec.truth.end().min(
        rec.sensors
            .robots
            .iter()
            .filter_map(|r| r.odometry.last().map(|o| o.t))
            .fold(f64::INFINITY, f64::min),
    );
    if end <= CALIBRATION_END {
        return Err(ReplayError::Solve(format!(
            "{}: the recording lasts {end:.1} s, not longer than the {CALIBRATION_END} s calibration segment",
            dir.display()
        )));
    }
    let eval = instants(end);
    Ok(Prepared {
        rec,
        bounds,
        eval,
        end,
    })
}

/// Replays the recording in `dir`.
pub fn replay(
    dir: &Path,
    opts: &ReplayOptions,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<Replay, ReplayError> {
    run(dir, opts, progress).map(|r| r.replay)
}

/// Replays the recording in `dir`, keeping the MR.CLAM details.
pub fn run(
    dir: &Path,
    opts: &ReplayOptions,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<MrClamRun, ReplayError> {
    run_with(dir, opts, config(opts), progress)
}

/// [`run`] with the tracker's configuration `cfg` instead of [`config`]`(opts)` (the
/// cooperation of the EKF follows `cfg`).
pub fn run_with(
    dir: &Path,
    opts: &ReplayOptions,
    cfg: TrackerConfig,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<MrClamRun, ReplayError> {
    let Prepared {
        rec,
        bounds,
        eval,
        end,
    } = prepare(dir)?;
    let tracked = tracker::track(&rec.sensors, &bounds, &cfg, &eval, progress);
    // The EKF starts from the tracker's first single box (or, if the sectors never merged,
    // its initial box at t = 0): never from the truth.
    let start: Vec<ekf::Start> = tracked
        .converged
        .iter()
        .map(|c| match c {
            Some((t, b)) => ekf::Start::from_box(*t, b),
            None => ekf::Start::from_box(0.0, &tracked.start),
        })
        .collect();
    let (noise, report) = EkfNoise::calibrate(&rec.sensors, &rec.truth, &bounds);
    let ekf = ekf::run(&rec.sensors, &noise, cfg.cooperation, &start, &eval)
        .map_err(|e| ReplayError::Solve(format!("{}: {e}", dir.display())))?;

    let mut robots = Vec::with_capacity(tracked.snapshots.len());
    for (r, snaps) in tracked.snapshots.iter().enumerate() {
        let points = snaps
            .iter()
            .filter(|s| s.t >= CALIBRATION_END)
            .filter_map(|s| {
                let truth = rec.truth.at(r, s.t)?;
                Some(TrackPoint {
                    t: s.t,
                    position: [s.pose[0], s.pose[1]],
                    truth: [truth.x, truth.y],
                    ekf_mean: [f64::NAN; 2],
                    ekf_cov: [[f64::NAN; 2]; 2],
                })
            })
            .collect();
        let track = RobotTrack {
            robot: format!("robot{}", r + 1),
            points,
            solve_seconds: tracked.seconds[r],
            ekf_seconds: 0.0,
            // q is fixed here: a window left empty by it skips its correction (counted as
            // failed) instead of raising q.
            assumption: tracked.stats[r],
        };
        robots.push(with_ekf(&track, &ekf, r, &start[r]));
    }
    Ok(MrClamRun {
        replay: Replay {
            layout: Layout::MrClam,
            options: *opts,
            recording_seconds: end,
            robots,
            bounds: bounds.records(),
            ekf_noise: noise.records(CALIBRATION_END),
            notes: Vec::new(),
            bounds_file: None,
        },
        bounds,
        config: cfg,
        corrections: tracked.stats,
        ekf_noise: (noise, report),
        ekf_start: start,
        ekf_gated: ekf.gated,
        ekf_skipped: ekf.skipped,
        eval,
        misreads: rec.sensors.robots.iter().map(|r| r.misreads).collect(),
        sensors: rec.sensors,
        converged_at: tracked
            .converged
            .iter()
            .map(|c| c.map(|(t, _)| t))
            .collect(),
    })
}

/// `track` with its EKF columns from robot `r`'s estimates in `ekf` (run on the evaluation
/// instants) and its wall-clock time. Before the robot's `start` the EKF has no estimate of
/// its own: each point then reports the prior it would start from at that instant (the
/// tracker's box, as [`ekf::Start::from_box`]), not the later start (that would be the future).
pub fn with_ekf(
    track: &RobotTrack,
    ekf: &ekf::EkfOutput,
    r: usize,
    start: &ekf::Start,
) -> RobotTrack {
    let estimates = &ekf.estimates[r];
    let points = track
        .points
        .iter()
        .map(|p| {
            let (mean, cov) = if p.t < start.t {
                let w = |i: usize| p.position[i].wid().powi(2) / 12.0;
                (
                    [p.position[0].mid(), p.position[1].mid()],
                    [[w(0), 0.0], [0.0, w(1)]],
                )
            } else {
                let k = estimates.partition_point(|e| e.t < p.t);
                match estimates.get(k).filter(|e| e.t == p.t) {
                    Some(e) => (
                        [e.mean[0], e.mean[1]],
                        [[e.cov[0][0], e.cov[0][1]], [e.cov[1][0], e.cov[1][1]]],
                    ),
                    None => ([f64::NAN; 2], [[f64::NAN; 2]; 2]),
                }
            };
            TrackPoint {
                ekf_mean: mean,
                ekf_cov: cov,
                ..p.clone()
            }
        })
        .collect();
    RobotTrack {
        robot: track.robot.clone(),
        points,
        solve_seconds: track.solve_seconds,
        ekf_seconds: ekf.seconds[r],
        assumption: track.assumption,
    }
}

impl MrClamRun {
    /// The tracks with the EKF columns of another filter's output `ekf` (run on
    /// [`Self::sensors`] from [`Self::ekf_start`] at [`Self::eval`]), the boxes unchanged.
    pub fn with_ekf(&self, ekf: &ekf::EkfOutput) -> Vec<RobotTrack> {
        self.replay
            .robots
            .iter()
            .enumerate()
            .map(|(r, t)| with_ekf(t, ekf, r, &self.ekf_start[r]))
            .collect()
    }
}
