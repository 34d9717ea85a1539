//! The heading drift over a span: how far the true heading change over any `T` seconds lies
//! outside what the commands allow over it (the per-step command hull of the tracker, see
//! [`command_hull`], integrated with zero rate error), calibrated for a few spans `T`.
//!
//! The per-step yaw-rate bound, applied at every step, makes the heading grow linearly with
//! time at its worst case; over seconds the true rate errors do not all take their extreme
//! at once, so the drift over a span is much smaller than the rate bound times its length.
//!
//! **Assumption** (the rule of [`calibrate_drift`]): over any span of at most
//! [`DRIFT_SPANS`]`[i]` seconds the true heading change lies in the commanded interval plus
//! [`HeadingDrift::bounds`]`[i]`. A span longer than the last is cut into consecutive spans,
//! whose drifts add ([`HeadingDrift::over`]). The tracker intersects this with the per-step
//! bound: each is an enclosure of the same true heading change.

use super::calibrate::{CalibrationError, ErrorBound, bound, command_hull};
use super::load::{Odometry, Truth};
use super::truth::wrap;
use setloc_interval::Interval;

/// The spans (s) the drift is calibrated over, increasing.
pub const DRIFT_SPANS: [f64; 7] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0];
/// The grid (s) on which the truth's heading is sampled and the spans start: a divisor of
/// every span.
const GRID: f64 = 0.05;
/// Added to a span's remainder before looking its bound up, far above the rounding error of
/// the subtraction (an ulp of 10⁴ s is 2·10⁻¹²), so that the bound is that of a span at least
/// as long.
const REMAINDER_SLACK: f64 = 1e-9;

/// The calibrated drift bounds, one per span of [`DRIFT_SPANS`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadingDrift {
    /// `bounds[i]`: the drift over any span of at most `DRIFT_SPANS[i]` s (rad). The hull of
    /// the percentile intervals of the spans up to it, and of 0: it grows with the span.
    pub bounds: [ErrorBound; DRIFT_SPANS.len()],
}

impl HeadingDrift {
    /// The drift over a span of at most `age` seconds: the bound of the shortest calibrated
    /// span at least as long; beyond the longest, `n` longest spans and the rest.
    pub fn over(&self, age: f64) -> Interval {
        let last = DRIFT_SPANS.len() - 1;
        let of = |i: usize| Interval::new(self.bounds[i].lo, self.bounds[i].hi);
        if age <= DRIFT_SPANS[last] {
            let i = DRIFT_SPANS.partition_point(|&t| t < age);
            return of(i);
        }
        let n = (age / DRIFT_SPANS[last]).floor();
        let rest = (age - n * DRIFT_SPANS[last]).max(0.0) + REMAINDER_SLACK;
        let i = DRIFT_SPANS.partition_point(|&t| t < rest).min(last);
        Interval::point(n) * of(last) + of(i)
    }
}

/// `∫₀^{GRID·j} hull(s) ds` for `j = 0..n`, with `hull(s)` the yaw-rate hull (no error) the
/// tracker uses at `s`: [`command_hull`] of the latest command, zero before the first.
fn commanded_turn(odometry: &[Odometry], n: usize) -> Vec<[f64; 2]> {
    let hulls: Vec<[f64; 2]> = odometry
        .iter()
        .map(|o| command_hull(odometry, o.t).1)
        .collect();
    let mut next = odometry.partition_point(|o| o.t <= 0.0);
    let (mut acc, mut s) = ([0.0, 0.0], 0.0);
    let mut out = Vec::with_capacity(n);
    out.push(acc);
    for j in 1..n {
        let target = j as f64 * GRID;
        while s < target {
            let h = if next == 0 {
                [0.0, 0.0]
            } else {
                hulls[next - 1]
            };
            let until = odometry.get(next).map_or(target, |o| o.t.min(target));
            acc = [acc[0] + h[0] * (until - s), acc[1] + h[1] * (until - s)];
            s = until;
            if odometry.get(next).is_some_and(|o| o.t <= s) {
                next += 1;
            }
        }
        out.push(acc);
    }
    out
}

/// The drift bounds from the segment `0..end` (`truth` already cut to it), per robot pooled:
/// for each span `T` of [`DRIFT_SPANS`] and each start on the grid, the truth's heading
/// change over `[t, t + T]` outside the commanded interval over it; the 1st..99th
/// percentile of these per `T`, then the hull with the shorter spans' bounds and with 0.
pub fn calibrate_drift(
    odometry: &[&[Odometry]],
    truth: &Truth,
    end: f64,
) -> Result<HeadingDrift, CalibrationError> {
    let mut errors: Vec<Vec<f64>> = vec![Vec::new(); DRIFT_SPANS.len()];
    let n = (end / GRID).floor() as usize;
    for (robot, odo) in odometry.iter().enumerate() {
        let turn = commanded_turn(odo, n);
        // The truth's heading on the grid, unwrapped (it turns far less than π per step),
        // over the grid points where it is known (a contiguous run).
        let mut heading: Vec<Option<f64>> = Vec::with_capacity(n);
        let mut prev: Option<(f64, f64)> = None;
        for j in 0..n {
            let h = truth.at(robot, j as f64 * GRID).map(|p| {
                let u = prev.map_or(p.theta, |(raw, u)| u + wrap(p.theta - raw));
                prev = Some((p.theta, u));
                u
            });
            heading.push(h);
        }
        for (k, &span) in DRIFT_SPANS.iter().enumerate() {
            let steps = (span / GRID).round() as usize;
            for j in 0..n.saturating_sub(steps) {
                let (Some(a), Some(b)) = (heading[j], heading[j + steps]) else {
                    continue;
                };
                let (lo, hi) = (
                    turn[j + steps][0] - turn[j][0],
                    turn[j + steps][1] - turn[j][1],
                );
                let change = b - a;
                errors[k].push((change - hi).max(0.0) + (change - lo).min(0.0));
            }
        }
    }
    let mut bounds = Vec::with_capacity(DRIFT_SPANS.len());
    let mut grown: Option<ErrorBound> = None;
    for e in errors {
        let mut b = bound(e, end, "ground-truth motion over the drift spans")?;
        // The bound of the spans of at most T covers the shorter spans' bounds too.
        let (lo, hi) = grown.map_or((0.0, 0.0), |g| (g.lo, g.hi));
        b.lo = b.lo.min(lo);
        b.hi = b.hi.max(hi);
        grown = Some(b);
        bounds.push(b);
    }
    Ok(HeadingDrift {
        bounds: bounds.try_into().expect("one bound per span"),
    })
}
