//! Per-robot figures of merit of a [`Replay`]: containment of the truth in the guaranteed box,
//! its widths, the error of its centre, and the EKF's error and consistency beside it.

use crate::{BoundRecord, Layout, NoiseRecord, Replay, RobotTrack};
use serde::Serialize;
use setloc_track::BoxVsTruth;

/// One robot's record in `summary.json`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RobotSummary {
    /// Robot name.
    pub robot: String,
    /// Evaluation instants.
    pub epochs: usize,
    /// Fraction of the instants whose box holds the truth.
    pub containment: f64,
    /// Instants whose box misses the truth.
    pub misses: usize,
    /// Mean width of the box in x (m).
    pub mean_width_x: f64,
    /// Mean width of the box in y (m).
    pub mean_width_y: f64,
    /// RMSE of the box centre, horizontal (m).
    pub rmse: f64,
    /// RMSE of the EKF's mean, horizontal (m).
    pub ekf_rmse: f64,
    /// Mean 2-D NEES of the EKF (2 for a consistent filter).
    pub ekf_nees: f64,
    /// Fraction of the instants where the truth lies within the EKF's 3σ per axis.
    pub ekf_within_3sigma: f64,
    /// Wall-clock time of the guaranteed tracker (s).
    pub solve_seconds: f64,
    /// Wall-clock time of the EKF (s).
    pub ekf_seconds: f64,
    /// Corrections of the guaranteed tracker.
    pub corrections: usize,
    /// Corrections where the requested q gave an empty set and was raised.
    pub q_raised: usize,
    /// Largest q used.
    pub q_max: usize,
    /// Mean q used.
    pub q_mean: f64,
}

/// `summary.json`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    /// `miluv` or `mrclam`.
    pub layout: String,
    /// Whether the robots cooperated.
    pub cooperation: bool,
    /// The q requested (`auto` or a number).
    pub max_outliers: String,
    /// Length of the recording (s).
    pub recording_seconds: f64,
    /// Wall-clock time of both estimators over all robots (s).
    pub wall_seconds: f64,
    /// Recording seconds per wall-clock second.
    pub real_time_factor: f64,
    /// The bounds used.
    pub bounds: Vec<BoundRecord>,
    /// The EKF baseline's noise model.
    pub ekf_noise: Vec<NoiseRecord>,
    /// One record per robot.
    pub robots: Vec<RobotSummary>,
    /// What was left out of the recording (counted skips), stated.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = xs.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// The 2-D normalised estimation error squared of an estimate `mean` with covariance `cov`
/// against `truth`: `eᵀ cov⁻¹ e` (2 on average for a consistent filter). The off-diagonal
/// terms enter by their mean, as a prediction leaves them unequal in the last bits.
pub fn nees(mean: [f64; 2], cov: [[f64; 2]; 2], truth: [f64; 2]) -> f64 {
    let [[a, b], [c, d]] = cov;
    let det = a * d - b * c;
    let e = [truth[0] - mean[0], truth[1] - mean[1]];
    (d * e[0] * e[0] - (b + c) * e[0] * e[1] + a * e[1] * e[1]) / det
}

/// The summary of one robot's track.
pub fn robot_summary(r: &RobotTrack) -> RobotSummary {
    let pts = &r.points;
    // Each box against its truth once (widths, inside); the squared centre error is kept as
    // its own sum of squares, the RMSE's.
    let vs: Vec<BoxVsTruth> = pts
        .iter()
        .map(|p| BoxVsTruth::of(p.position, p.truth))
        .collect();
    let hits = vs.iter().filter(|v| v.inside).count();
    let sq = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
    let nees = |p: &crate::TrackPoint| nees(p.ekf_mean, p.ekf_cov, p.truth);
    let within = |p: &crate::TrackPoint| {
        (0..2).all(|k| (p.truth[k] - p.ekf_mean[k]).abs() <= 3.0 * p.ekf_cov[k][k].sqrt())
    };
    RobotSummary {
        robot: r.robot.clone(),
        epochs: pts.len(),
        containment: if pts.is_empty() {
            f64::NAN
        } else {
            hits as f64 / pts.len() as f64
        },
        misses: pts.len() - hits,
        mean_width_x: mean(vs.iter().map(|v| v.wx)),
        mean_width_y: mean(vs.iter().map(|v| v.wy)),
        rmse: mean(
            pts.iter()
                .map(|p| sq([p.position[0].mid(), p.position[1].mid()], p.truth)),
        )
        .sqrt(),
        ekf_rmse: mean(pts.iter().map(|p| sq(p.ekf_mean, p.truth))).sqrt(),
        ekf_nees: mean(pts.iter().map(nees)),
        ekf_within_3sigma: mean(pts.iter().map(|p| f64::from(u8::from(within(p))))),
        solve_seconds: r.solve_seconds,
        ekf_seconds: r.ekf_seconds,
        corrections: r.assumption.corrections,
        q_raised: r.assumption.failed,
        q_max: r.assumption.q_max,
        q_mean: r.assumption.q_mean(),
    }
}

/// The summary of a replay that took `wall_seconds` of wall-clock time.
pub fn summarize(replay: &Replay, wall_seconds: f64) -> Summary {
    Summary {
        layout: match replay.layout {
            Layout::Miluv => "miluv",
            Layout::MrClam => "mrclam",
        }
        .into(),
        cooperation: replay.options.cooperation,
        max_outliers: replay.options.max_outliers.to_string(),
        recording_seconds: replay.recording_seconds,
        wall_seconds,
        real_time_factor: replay.recording_seconds / wall_seconds.max(1e-9),
        bounds: replay.bounds.clone(),
        ekf_noise: replay.ekf_noise.clone(),
        robots: replay.robots.iter().map(robot_summary).collect(),
        notes: replay.notes.clone(),
    }
}
