//! The EKF's Gaussian noise, chosen from the calibration segment only (the same statistics as
//! the tracker's bounds), by the rules of [`EkfNoise::calibrate`]; [`EkfNoise::naive`] is
//! the earlier choice, kept to measure what each rule changes.

use super::calibrate::{Bounds, ErrorBound, LAG};
use super::load::{Measurement, Odometry, Sensors, Target, Truth};
use super::spans::SPANS;
use super::truth::wrap;
use crate::NoiseRecord;

/// The grid (s) the truth is sampled on and the calibration spans start on.
const GRID: f64 = 0.05;
/// Errors outside these quantiles are gross (the gate's business), as for the bounds' means:
/// they are left out of the measurement errors' correlation.
const TRIM: (f64, f64) = (0.005, 0.995);
/// Two measurements of the same target by the same robot this close in time (s) are
/// consecutive for the error's correlation.
const CONSECUTIVE: f64 = 1.0;

/// A Gaussian error: `measured − true ~ N(mean, var)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gaussian {
    /// Mean (subtracted from the measurement).
    pub mean: f64,
    /// Variance.
    pub var: f64,
}

/// Everything the EKF assumes about its noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EkfNoise {
    /// The robots follow their commands this late (s): the EKF drives each robot with the
    /// command in force this long ago.
    pub delay: f64,
    /// The true forward speed is about this times the (delayed) command.
    pub speed_scale: f64,
    /// The true yaw rate is about this times the (delayed) command.
    pub yaw_scale: f64,
    /// White-noise density of the forward speed's error (m²/s): the along-track distance
    /// error over `T` s has variance `speed_density·T`.
    pub speed_density: f64,
    /// White-noise density of the yaw rate's error (rad²/s).
    pub yaw_density: f64,
    /// Range error to a landmark (m).
    pub landmark_range: Gaussian,
    /// Bearing error to a landmark (rad).
    pub landmark_bearing: Gaussian,
    /// Range error to another robot (m).
    pub robot_range: Gaussian,
    /// Bearing error to another robot (rad).
    pub robot_bearing: Gaussian,
}

/// The calibration statistics behind [`EkfNoise::calibrate`], printed by the example.
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseReport {
    /// Per span of [`SPANS`], the along-track distance error's (mean, mean square /
    /// span).
    pub speed: Vec<(f64, f64)>,
    /// Per span, the heading change error's (mean, mean square / span).
    pub yaw: Vec<(f64, f64)>,
    /// The densities `[speed, yaw]` with the commands unscaled (scales 1).
    pub unscaled_density: [f64; 2],
    /// Lag-1 correlation of consecutive errors of the same robot and target: landmark
    /// range, landmark bearing, robot range, robot bearing.
    pub correlation: [f64; 4],
}

impl EkfNoise {
    /// The earlier noise: the current command (no delay), the rates' errors against it as a
    /// white noise of density `σ²·LAG`, the measurement errors' trimmed mean and variance
    /// (each consecutive measurement taken as independent).
    pub fn naive(bounds: &Bounds) -> EkfNoise {
        let g = |b: &ErrorBound| Gaussian {
            mean: b.mean,
            var: b.std.powi(2),
        };
        EkfNoise {
            delay: 0.0,
            speed_scale: 1.0,
            yaw_scale: 1.0,
            speed_density: bounds.velocity_std.powi(2) * LAG,
            yaw_density: bounds.yaw_rate_std.powi(2) * LAG,
            landmark_range: g(&bounds.landmark_range),
            landmark_bearing: g(&bounds.landmark_bearing),
            robot_range: g(&bounds.robot_range),
            robot_bearing: g(&bounds.robot_bearing),
        }
    }

    /// The noise as records for `summary.json`, each with the rule that chose it (calibration
    /// segment `0..end` s).
    pub fn records(&self, end: f64) -> Vec<NoiseRecord> {
        let seg = format!("the calibration segment 0..{end:.0} s");
        let mut out = vec![
            NoiseRecord::new(
                "command_delay_s",
                self.delay,
                "the robots follow their commands this late (s): the heading drift calibration's delay",
            ),
            NoiseRecord::new(
                "speed_scale",
                self.speed_scale,
                format!(
                    "true forward speed / delayed command, least squares over 4 s spans of {seg}"
                ),
            ),
            NoiseRecord::new(
                "yaw_scale",
                self.yaw_scale,
                format!("true yaw rate / delayed command, least squares over 4 s spans of {seg}"),
            ),
            NoiseRecord::new(
                "speed_density",
                self.speed_density,
                format!(
                    "white-noise density of the speed error (m²/s): the largest E[e²]/T over spans T of 0.25..4 s of {seg}, untrimmed"
                ),
            ),
            NoiseRecord::new(
                "yaw_density",
                self.yaw_density,
                "white-noise density of the yaw-rate error (rad²/s): as the speed's",
            ),
        ];
        for (name, g) in [
            ("landmark_range", self.landmark_range),
            ("landmark_bearing", self.landmark_bearing),
            ("robot_range", self.robot_range),
            ("robot_bearing", self.robot_bearing),
        ] {
            out.push(NoiseRecord::new(
                &format!("{name}_mean"),
                g.mean,
                format!("0.5..99.5 % trimmed mean of the errors on {seg}"),
            ));
            out.push(NoiseRecord::new(&format!("{name}_std"), g.var.sqrt(), format!("0.5..99.5 % trimmed standard deviation on {seg}, times sqrt((1 + ρ)/(1 − ρ)), ρ the lag-1 correlation of consecutive errors to the same target")));
        }
        out
    }

    /// The noise from the segment `0..bounds.calibration_end` (`truth` is cut to it here):
    /// * the commands delayed by the drift calibration's delay (the robots' lag);
    /// * each rate's density: the largest over the spans `T` of [`SPANS`] of
    ///   `E[e_T²]/T`, `e_T` the truth's along-track distance (heading change) over a span
    ///   minus the delayed commands' integral, spans starting every 0.05 s — the density a
    ///   zero-mean white noise must have to cover the errors accumulated over every span up
    ///   to 4 s (they are correlated and biased, so `E[e²]/T` grows with `T`). Not trimmed:
    ///   a measurement outlier meets the gate, a motion outlier (a slip, a push) has nothing
    ///   but this noise, and a filter made overconfident in its heading by a trimmed density
    ///   gates the measurements that would bring it back;
    /// * each measurement error: the bounds' trimmed mean, and the trimmed variance times
    ///   `(1 + ρ)/(1 − ρ)`, `ρ` the lag-1 correlation of consecutive errors of the same robot
    ///   and target (the variance of the mean of an AR(1) series over many samples relative to
    ///   independent ones): the camera repeats much of its error while the geometry stays.
    pub fn calibrate(sensors: &Sensors, truth: &Truth, bounds: &Bounds) -> (EkfNoise, NoiseReport) {
        let end = bounds.calibration_end;
        let truth = &truth.before(end);
        let delay = bounds.heading_drift.delay;
        let mut speed = vec![Vec::new(); SPANS.len()];
        let mut yaw = vec![Vec::new(); SPANS.len()];
        for (robot, s) in sensors.robots.iter().enumerate() {
            span_errors(&s.odometry, truth, robot, end, delay, &mut speed, &mut yaw);
        }
        // Least squares through the origin of the true change on the commanded one, over the
        // longest spans (the shorter ones are parts of them).
        let scale = |pairs: &[Vec<[f64; 2]>]| {
            let last = &pairs[SPANS.len() - 1];
            let (tc, cc) = last
                .iter()
                .fold((0.0, 0.0), |(a, b), p| (a + p[0] * p[1], b + p[1] * p[1]));
            if cc > 0.0 { tc / cc } else { 1.0 }
        };
        let per_span = |pairs: &[Vec<[f64; 2]>], k: f64| -> Vec<(f64, f64)> {
            pairs
                .iter()
                .zip(SPANS)
                .map(|(p, t)| {
                    let n = p.len().max(1) as f64;
                    let e = p.iter().map(|p| p[0] - k * p[1]);
                    let mean = e.clone().sum::<f64>() / n;
                    (mean, e.map(|x| x * x).sum::<f64>() / n / t)
                })
                .collect()
        };
        let density = |d: &[(f64, f64)]| d.iter().map(|x| x.1).fold(0.0, f64::max);
        let unscaled_density = [
            density(&per_span(&speed, 1.0)),
            density(&per_span(&yaw, 1.0)),
        ];
        let (speed_scale, yaw_scale) = (scale(&speed), scale(&yaw));
        let (speed, yaw) = (per_span(&speed, speed_scale), per_span(&yaw, yaw_scale));
        let correlation = measurement_correlation(sensors, truth);
        let inflate = |b: &ErrorBound, rho: f64| {
            let rho = rho.clamp(0.0, 0.95);
            Gaussian {
                mean: b.mean,
                var: b.std.powi(2) * (1.0 + rho) / (1.0 - rho),
            }
        };
        let noise = EkfNoise {
            delay,
            speed_scale,
            yaw_scale,
            speed_density: density(&speed),
            yaw_density: density(&yaw),
            landmark_range: inflate(&bounds.landmark_range, correlation[0]),
            landmark_bearing: inflate(&bounds.landmark_bearing, correlation[1]),
            robot_range: inflate(&bounds.robot_range, correlation[2]),
            robot_bearing: inflate(&bounds.robot_bearing, correlation[3]),
        };
        (
            noise,
            NoiseReport {
                speed,
                yaw,
                unscaled_density,
                correlation,
            },
        )
    }
}

/// `[∫v, ∫w]` of the commands from 0 to any instant (zero before the first command).
struct Integral<'a> {
    odometry: &'a [Odometry],
    /// `prefix[i]`: the integrals up to command `i`.
    prefix: Vec<[f64; 2]>,
}

impl<'a> Integral<'a> {
    fn new(odometry: &'a [Odometry]) -> Self {
        let mut acc = [0.0, 0.0];
        let mut prefix = Vec::with_capacity(odometry.len());
        for (i, o) in odometry.iter().enumerate() {
            if let Some(p) = i.checked_sub(1).map(|k| &odometry[k]) {
                acc = [acc[0] + p.v * (o.t - p.t), acc[1] + p.w * (o.t - p.t)];
            }
            prefix.push(acc);
        }
        Integral { odometry, prefix }
    }

    fn at(&self, t: f64) -> [f64; 2] {
        match self.odometry.partition_point(|o| o.t <= t) {
            0 => [0.0, 0.0],
            i => {
                let (o, p) = (&self.odometry[i - 1], self.prefix[i - 1]);
                [p[0] + o.v * (t - o.t), p[1] + o.w * (t - o.t)]
            }
        }
    }
}

/// Appends, per span, robot `robot`'s along-track distance and heading change errors against
/// the commands delayed by `delay`, over the spans starting on the grid in `[0, end − T]`.
fn span_errors(
    odometry: &[Odometry],
    truth: &Truth,
    robot: usize,
    end: f64,
    delay: f64,
    speed: &mut [Vec<[f64; 2]>],
    yaw: &mut [Vec<[f64; 2]>],
) {
    let n = (end / GRID).floor() as usize;
    let integral = Integral::new(odometry);
    let commanded: Vec<[f64; 2]> = (0..n)
        .map(|j| integral.at(j as f64 * GRID - delay))
        .collect();
    // The truth's distance along its path and unwrapped heading on the grid (None where it
    // is not known).
    let mut travelled = Vec::with_capacity(n);
    let mut prev: Option<(f64, f64, f64, f64, f64)> = None; // x, y, raw θ, unwrapped θ, s
    for j in 0..n {
        let p = truth.at(robot, j as f64 * GRID);
        let cur = p.map(|p| match prev {
            None => (p.x, p.y, p.theta, p.theta, 0.0),
            Some((x, y, raw, u, s)) => {
                let u2 = u + wrap(p.theta - raw);
                let mid = 0.5 * (u + u2);
                let ds = (p.x - x) * mid.cos() + (p.y - y) * mid.sin();
                (p.x, p.y, p.theta, u2, s + ds)
            }
        });
        if cur.is_some() {
            prev = cur;
        }
        travelled.push(cur.map(|c| [c.4, c.3]));
    }
    for (k, &span) in SPANS.iter().enumerate() {
        let steps = (span / GRID).round() as usize;
        for j in 0..n.saturating_sub(steps) {
            let (Some(a), Some(b)) = (travelled[j], travelled[j + steps]) else {
                continue;
            };
            let (ca, cb) = (commanded[j], commanded[j + steps]);
            speed[k].push([b[0] - a[0], cb[0] - ca[0]]);
            yaw[k].push([b[1] - a[1], cb[1] - ca[1]]);
        }
    }
}

/// The error of `m` against the truth: `(range error, bearing error)`.
fn error(sensors: &Sensors, truth: &Truth, robot: usize, m: &Measurement) -> Option<[f64; 2]> {
    let me = truth.at(robot, m.t)?;
    let target = match m.target {
        Target::Landmark(l) => sensors.landmarks[l].position,
        Target::Robot(j) => {
            let p = truth.at(j, m.t)?;
            [p.x, p.y]
        }
    };
    let (dx, dy) = (target[0] - me.x, target[1] - me.y);
    Some([
        m.range - dx.hypot(dy),
        wrap(m.bearing - wrap(dy.atan2(dx) - me.theta)),
    ])
}

/// The lag-1 correlation of consecutive errors (within [`CONSECUTIVE`] s) of the same robot
/// and target, trimmed like the means: landmark range, bearing, robot range, bearing.
fn measurement_correlation(sensors: &Sensors, truth: &Truth) -> [f64; 4] {
    // Pairs (previous error, error) per statistic.
    let mut pairs: [Vec<[f64; 2]>; 4] = Default::default();
    for (robot, s) in sensors.robots.iter().enumerate() {
        let mut last: Vec<(Target, f64, [f64; 2])> = Vec::new();
        for m in &s.measurements {
            let Some(e) = error(sensors, truth, robot, m) else {
                continue;
            };
            let base = if matches!(m.target, Target::Landmark(_)) {
                0
            } else {
                2
            };
            if let Some(k) = last.iter().position(|l| l.0 == m.target) {
                let (_, t, prev) = last[k];
                if m.t - t <= CONSECUTIVE {
                    pairs[base].push([prev[0], e[0]]);
                    pairs[base + 1].push([prev[1], e[1]]);
                }
                last[k] = (m.target, m.t, e);
            } else {
                last.push((m.target, m.t, e));
            }
        }
    }
    pairs.map(|p| correlation(&p))
}

/// Pearson's correlation of the pairs whose both values lie within the [`TRIM`] quantiles.
fn correlation(pairs: &[[f64; 2]]) -> f64 {
    if pairs.len() < 3 {
        return 0.0;
    }
    let mut all: Vec<f64> = pairs.iter().map(|p| p[1]).collect();
    all.sort_by(f64::total_cmp);
    let at = |q: f64| all[((all.len() - 1) as f64 * q).round() as usize];
    let (lo, hi) = (at(TRIM.0), at(TRIM.1));
    let kept: Vec<[f64; 2]> = pairs
        .iter()
        .copied()
        .filter(|p| p.iter().all(|x| (lo..=hi).contains(x)))
        .collect();
    let n = kept.len() as f64;
    let m = [0, 1].map(|k| kept.iter().map(|p| p[k]).sum::<f64>() / n);
    let cov = kept
        .iter()
        .map(|p| (p[0] - m[0]) * (p[1] - m[1]))
        .sum::<f64>();
    let var = [0, 1].map(|k| kept.iter().map(|p| (p[k] - m[k]).powi(2)).sum::<f64>());
    let r = cov / (var[0] * var[1]).sqrt();
    if r.is_finite() { r } else { 0.0 }
}
