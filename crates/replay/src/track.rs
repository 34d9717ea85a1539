//! What a replay produces: per robot, the guaranteed box and the EKF estimate over time.

use crate::{Layout, ReplayOptions};
use setloc_interval::Interval;
use setloc_track::CorrectionStats;

/// One evaluation instant of one robot.
#[derive(Clone, Debug)]
pub struct TrackPoint {
    /// Time since the start of the recording (s).
    pub t: f64,
    /// The guaranteed horizontal position box `[x, y]` (m), in the truth's frame.
    pub position: [Interval; 2],
    /// The truth `[x, y]` at `t` (interpolated; evaluation only).
    pub truth: [f64; 2],
    /// The EKF's mean `[x, y]` at `t`.
    pub ekf_mean: [f64; 2],
    /// The EKF's covariance of `[x, y]` at `t`.
    pub ekf_cov: [[f64; 2]; 2],
}

/// One robot's track over the recording.
#[derive(Clone, Debug)]
pub struct RobotTrack {
    /// The robot's name in the recording (e.g. `ifo001`, `robot3`).
    pub robot: String,
    /// The evaluation instants, in time order.
    pub points: Vec<TrackPoint>,
    /// Wall-clock time the guaranteed tracker spent on this robot (s).
    pub solve_seconds: f64,
    /// Wall-clock time the EKF spent on this robot (s).
    pub ekf_seconds: f64,
    /// The `q` of its corrections' relaxed intersections, and how often the assumption failed.
    pub assumption: CorrectionStats,
}

/// A measurement bound chosen from the data (as written in `summary.json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BoundRecord {
    /// What it bounds, e.g. `anchor_range_error`.
    pub name: String,
    /// Lower end of the error interval.
    pub lo: f64,
    /// Upper end of the error interval.
    pub hi: f64,
    /// The rule that chose it, e.g. `1st..99th percentile of the calibration segment 0..20 s`.
    pub rule: String,
}

/// A parameter of the EKF baseline's noise model chosen from the data (as written in
/// `summary.json`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct NoiseRecord {
    /// What it is, e.g. `anchor_range_std`.
    pub name: String,
    /// Its value, in the unit the rule names.
    pub value: f64,
    /// The rule that chose it.
    pub rule: String,
}

impl NoiseRecord {
    /// A record named `name` of `value` chosen by `rule`.
    pub fn new(name: &str, value: f64, rule: impl Into<String>) -> NoiseRecord {
        NoiseRecord {
            name: name.into(),
            value,
            rule: rule.into(),
        }
    }
}

/// The outcome of a replay.
#[derive(Clone, Debug)]
pub struct Replay {
    /// The layout replayed.
    pub layout: Layout,
    /// The options used.
    pub options: ReplayOptions,
    /// Length of the recording replayed (s).
    pub recording_seconds: f64,
    /// One track per robot.
    pub robots: Vec<RobotTrack>,
    /// The bounds used.
    pub bounds: Vec<BoundRecord>,
    /// The EKF baseline's noise model.
    pub ekf_noise: Vec<NoiseRecord>,
    /// What was left out of the recording (counted skips), stated.
    pub notes: Vec<String>,
    /// The bounds as a bounds file (JSON, `setloc-bounds/1`) another replay can take with
    /// `--bounds`; `None` where the layout writes none.
    pub bounds_file: Option<String>,
}
