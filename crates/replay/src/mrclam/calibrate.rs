//! Bounds from data: the error intervals of every sensor, chosen from its errors against the
//! truth on the calibration segment (the start of the recording, never evaluated).
//!
//! The rule, per error: the 1st..99th percentile interval of the calibration errors, widened
//! on each side by [`MARGIN`] times its width (zero: what stays outside is for the relaxed
//! intersection). The motion model's errors are taken
//! against the hull of the commands of the last [`LAG`] seconds (the robots follow a new
//! command with a lag), and the heading drift over spans against the integrated commands
//! ([`super::drift`]), and the distance travelled over spans against the delayed commanded
//! speed ([`super::distance`]); the EKF's Gaussian noise is the mean and standard deviation of the
//! errors between their 0.5th and 99.5th percentiles.

use super::distance::{DistanceBound, calibrate_distance};
use super::drift::{HeadingDrift, calibrate_drift};
use super::load::{Measurement, Odometry, Sensors, Target, Truth};
use super::spans::SPANS;
use super::truth::wrap;
use crate::BoundRecord;

/// Lower and upper percentile of the rule.
const QUANTILES: (f64, f64) = (0.01, 0.99);
/// The EKF's noise: mean and standard deviation of the errors between these percentiles.
const EKF_QUANTILES: (f64, f64) = (0.005, 0.995);
/// Widening of each side, as a fraction of the percentile interval's width.
pub const MARGIN: f64 = 0.0;
/// How far back the commands' hull reaches (s): the robot's true rates lie in the hull of the
/// commands of the last `LAG` seconds, widened by the rate bounds.
pub const LAG: f64 = 1.0;
/// The differencing step of the truth's rates (s): long enough that the Vicon's noise does
/// not dominate the rate errors.
const RATE_STEP: f64 = 0.25;
/// The spacing of the instants where the truth's rates are sampled (s).
const RATE_SPACING: f64 = 0.05;

/// The error bounds are the core's; here `mean` and `std` are those of the calibration errors
/// between their 0.5th and 99.5th percentiles (the EKF's).
pub use setloc_track::ErrorBound;

/// Every bound the tracker uses, and the EKF's noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Range error to a landmark (m).
    pub landmark_range: ErrorBound,
    /// Bearing error to a landmark (rad).
    pub landmark_bearing: ErrorBound,
    /// Range error to another robot (m).
    pub robot_range: ErrorBound,
    /// Bearing error to another robot (rad).
    pub robot_bearing: ErrorBound,
    /// True forward velocity minus the hull of the recent commands (m/s).
    pub velocity: ErrorBound,
    /// True yaw rate minus the hull of the recent commands (rad/s).
    pub yaw_rate: ErrorBound,
    /// True heading change over a span against the integrated commands (rad).
    pub heading_drift: HeadingDrift,
    /// The true displacement over a span against the delayed commanded speed (m).
    pub distance: DistanceBound,
    /// Standard deviation of the true forward velocity minus the current command (m/s), for
    /// the EKF.
    pub velocity_std: f64,
    /// Standard deviation of the true yaw rate minus the current command (rad/s), for the EKF.
    pub yaw_rate_std: f64,
    /// End of the calibration segment (s since the start).
    pub calibration_end: f64,
}

impl Bounds {
    /// The bounds as recorded in a [`crate::Replay`].
    pub fn records(&self) -> Vec<BoundRecord> {
        let seg = format!("calibration segment 0..{:.0} s", self.calibration_end);
        let rule = |what: &str, b: &ErrorBound| {
            format!(
                "{what}{}..{} percentile of {} errors on the {seg}, each side widened by {:.0} % of the width",
                ordinal(QUANTILES.0 * 100.0),
                ordinal(QUANTILES.1 * 100.0),
                b.samples,
                MARGIN * 100.0
            )
        };
        let hull = format!("against the hull of the commands of the last {LAG} s: ");
        [
            ("landmark_range_error", &self.landmark_range, String::new()),
            (
                "landmark_bearing_error",
                &self.landmark_bearing,
                String::new(),
            ),
            ("robot_range_error", &self.robot_range, String::new()),
            ("robot_bearing_error", &self.robot_bearing, String::new()),
            ("velocity_error", &self.velocity, hull.clone()),
            ("yaw_rate_error", &self.yaw_rate, hull),
        ]
        .into_iter()
        .map(|(name, b, pre)| BoundRecord {
            name: name.to_owned(),
            lo: b.lo,
            hi: b.hi,
            rule: rule(&pre, b),
        })
        .chain(self.drift_records(&rule))
        .chain(self.distance_records())
        .collect()
    }
}

impl Bounds {
    /// The heading drift bounds as records, each span against both references.
    fn drift_records(&self, rule: &dyn Fn(&str, &ErrorBound) -> String) -> Vec<BoundRecord> {
        let d = &self.heading_drift;
        let refs = [
            (
                "hull",
                &d.hull,
                format!("the commands' hull of the last {LAG} s integrated over the span"),
            ),
            (
                "delayed",
                &d.delayed,
                format!(
                    "the commands delayed by {:.1} s (of 0, 0.1, ..., {LAG} s the one with the narrowest bounds) integrated over the span",
                    d.delay
                ),
            ),
        ];
        refs.iter()
            .flat_map(|(name, spans, against)| {
                SPANS
                    .iter()
                    .zip(&spans.bounds)
                    .map(move |(span, b)| BoundRecord {
                        name: format!("heading_drift_{name}_{span}s"),
                        lo: b.lo,
                        hi: b.hi,
                        rule: rule(
                            &format!(
                                "true heading change over any span of at most {span} s against {against}: hull with the shorter spans and 0 of the "
                            ),
                            b,
                        ),
                    })
            })
            .collect()
    }
}

impl Bounds {
    /// The distance bounds as records, each span along and across the heading.
    fn distance_records(&self) -> Vec<BoundRecord> {
        let d = &self.distance;
        [("along", &d.along), ("across", &d.across)]
            .into_iter()
            .flat_map(|(name, spans)| {
                SPANS.iter().zip(&spans.bounds).map(move |(span, b)| BoundRecord {
                    name: format!("distance_{name}_{span}s"),
                    lo: b.lo,
                    hi: b.hi,
                    rule: format!(
                        "true displacement over any span of at most {span} s minus the commanded speed delayed by {:.1} s (of 0, 0.1, ..., {LAG} s the one with the narrowest bounds) driven along the true heading, {name} the heading at the span's start: hull with the shorter spans and 0 of the {}..{} percentile of {} spans on the calibration segment 0..{:.0} s (recorded; the tracker uses it only with TrackerConfig.distance, off by default)",
                        d.delay,
                        ordinal(QUANTILES.0 * 100.0),
                        ordinal(QUANTILES.1 * 100.0),
                        b.samples,
                        self.calibration_end
                    ),
                })
            })
            .collect()
    }
}

/// `1` → `1st`, `99` → `99th`, `0.5` → `0.5th`.
fn ordinal(p: f64) -> String {
    let suffix = match (p.fract() == 0.0, p as u64 % 10, p as u64 % 100) {
        (true, 1, n) if n != 11 => "st",
        (true, 2, n) if n != 12 => "nd",
        (true, 3, n) if n != 13 => "rd",
        _ => "th",
    };
    format!("{p}{suffix}")
}

/// Why calibration failed.
#[derive(Debug, thiserror::Error)]
#[error("calibration segment 0..{end:.0} s has no {what} to choose a bound from")]
pub struct CalibrationError {
    /// End of the segment.
    pub end: f64,
    /// What was missing.
    pub what: &'static str,
}

/// Value at quantile `q` of sorted `v` (linear interpolation).
fn quantile(v: &[f64], q: f64) -> f64 {
    let pos = q * (v.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos.fract());
    if i + 1 < v.len() {
        v[i] + f * (v[i + 1] - v[i])
    } else {
        v[i]
    }
}

pub(super) fn bound(
    mut errors: Vec<f64>,
    end: f64,
    what: &'static str,
) -> Result<ErrorBound, CalibrationError> {
    if errors.len() < 2 {
        return Err(CalibrationError { end, what });
    }
    errors.sort_by(f64::total_cmp);
    let (a, b) = (
        quantile(&errors, QUANTILES.0),
        quantile(&errors, QUANTILES.1),
    );
    let pad = MARGIN * (b - a);
    let (lo, hi) = (a - pad, b + pad);
    // The EKF's statistics drop the gross errors by a rule of their own, so that they do not
    // depend on how tight the bounds are.
    let (ga, gb) = (
        quantile(&errors, EKF_QUANTILES.0),
        quantile(&errors, EKF_QUANTILES.1),
    );
    let inside: Vec<f64> = errors
        .iter()
        .copied()
        .filter(|e| (ga..=gb).contains(e))
        .collect();
    let n = inside.len() as f64;
    let mean = inside.iter().sum::<f64>() / n;
    let var = inside.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    Ok(ErrorBound {
        lo,
        hi,
        mean,
        std: var.sqrt(),
        samples: errors.len(),
    })
}

/// The hull `[lo, hi]` of the commands `(v, w)` in force during `[t − LAG, t]` (zero before
/// the first command: a robot that was told nothing stands still).
pub fn command_hull(odometry: &[Odometry], t: f64) -> ([f64; 2], [f64; 2]) {
    commands_during(odometry, t - LAG, t)
}

/// The hull of the commands in force during `[from, to]`.
pub(super) fn commands_during(odometry: &[Odometry], from: f64, to: f64) -> ([f64; 2], [f64; 2]) {
    let end = odometry.partition_point(|o| o.t <= to);
    let start = odometry.partition_point(|o| o.t <= from);
    // The command in force at `from` is the one before `start`.
    let first = start.saturating_sub(1);
    let mut v = [f64::INFINITY, f64::NEG_INFINITY];
    let mut w = v;
    if start == 0 {
        v = [0.0, 0.0];
        w = [0.0, 0.0];
    }
    for o in &odometry[first..end] {
        v = [v[0].min(o.v), v[1].max(o.v)];
        w = [w[0].min(o.w), w[1].max(o.w)];
    }
    (v, w)
}

/// The error of one measurement against the truth: `(range error, bearing error)`.
fn measurement_error(
    truth: &Truth,
    sensors: &Sensors,
    robot: usize,
    m: &Measurement,
) -> Option<(f64, f64)> {
    let me = truth.at(robot, m.t)?;
    let target = match m.target {
        Target::Landmark(i) => sensors.landmarks[i].position,
        Target::Robot(j) => {
            let p = truth.at(j, m.t)?;
            [p.x, p.y]
        }
    };
    let (dx, dy) = (target[0] - me.x, target[1] - me.y);
    let range = dx.hypot(dy);
    let bearing = wrap(dy.atan2(dx) - me.theta);
    Some((m.range - range, wrap(m.bearing - bearing)))
}

/// The bounds from the segment `0..end` of the recording. The truth is read only inside it.
pub fn calibrate(sensors: &Sensors, truth: &Truth, end: f64) -> Result<Bounds, CalibrationError> {
    // Only the samples before `end`: interpolating at an instant just before it must not
    // reach the first sample after it.
    let truth = &truth.before(end);
    let (mut lr, mut lb, mut rr, mut rb) = (vec![], vec![], vec![], vec![]);
    let (mut ev, mut ew, mut dv, mut dw) = (vec![], vec![], vec![], vec![]);
    for (robot, s) in sensors.robots.iter().enumerate() {
        for m in s.measurements.iter().take_while(|m| m.t < end) {
            if let Some((er, eb)) = measurement_error(truth, sensors, robot, m) {
                match m.target {
                    Target::Landmark(_) => {
                        lr.push(er);
                        lb.push(eb);
                    }
                    Target::Robot(_) => {
                        rr.push(er);
                        rb.push(eb);
                    }
                }
            }
        }
        let h = RATE_STEP / 2.0;
        let mut t = h;
        while t + h < end {
            if let (Some(a), Some(b)) = (truth.at(robot, t - h), truth.at(robot, t + h)) {
                let heading = a.theta + wrap(b.theta - a.theta) / 2.0;
                let v = ((b.x - a.x) * heading.cos() + (b.y - a.y) * heading.sin()) / RATE_STEP;
                let w = wrap(b.theta - a.theta) / RATE_STEP;
                // The mean rate over [t − h, t + h] against the commands that may have driven it.
                let (hv, hw) = commands_during(&s.odometry, t - h - LAG, t + h);
                let outside = |x: f64, [lo, hi]: [f64; 2]| (x - hi).max(0.0) + (x - lo).min(0.0);
                ev.push(outside(v, hv));
                ew.push(outside(w, hw));
                let (cv, cw) = command_at(&s.odometry, t);
                dv.push(v - cv);
                dw.push(w - cw);
            }
            t += RATE_SPACING;
        }
    }
    let std = |d: &[f64]| {
        let n = d.len().max(2) as f64;
        let m = d.iter().sum::<f64>() / n;
        (d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    };
    let odometry: Vec<&[Odometry]> = sensors
        .robots
        .iter()
        .map(|r| r.odometry.as_slice())
        .collect();
    Ok(Bounds {
        landmark_range: bound(lr, end, "landmark measurement")?,
        landmark_bearing: bound(lb, end, "landmark measurement")?,
        robot_range: bound(rr, end, "robot-to-robot measurement")?,
        robot_bearing: bound(rb, end, "robot-to-robot measurement")?,
        velocity: bound(ev, end, "ground-truth motion")?,
        yaw_rate: bound(ew, end, "ground-truth motion")?,
        heading_drift: calibrate_drift(&odometry, truth, end)?,
        distance: calibrate_distance(&odometry, truth, end)?,
        velocity_std: std(&dv),
        yaw_rate_std: std(&dw),
        calibration_end: end,
    })
}

/// The command in force at `t` (zero before the first).
pub fn command_at(odometry: &[Odometry], t: f64) -> (f64, f64) {
    match odometry.partition_point(|o| o.t <= t) {
        0 => (0.0, 0.0),
        i => (odometry[i - 1].v, odometry[i - 1].w),
    }
}
