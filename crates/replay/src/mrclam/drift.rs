//! The heading drift over a span: how far the true heading change over any `T` seconds lies
//! from what the commands say over it, calibrated for a few spans `T`, against two
//! references:
//! * **hull**: the tracker's per-step command hull ([`command_hull`]) integrated over the
//!   span with zero rate error — the error is the distance outside that interval;
//! * **delayed**: the commanded yaw rate, delayed by [`HeadingDrift::delay`], integrated over
//!   the span (a number) — the error is the difference.
//!
//! The per-step yaw-rate bound, applied at every step, makes the heading grow linearly with
//! time at its worst case, and so does the width of the integrated hull (the hull of the last
//! second's commands is wide whenever they change); over seconds the true heading follows
//! the delayed commands within a few tenths of a radian.
//!
//! **Assumption** (the rule of [`calibrate_drift`]): over any span of at most
//! [`SPANS`]`[i]` seconds the true heading change lies in each reference plus its
//! bound `[i]`. A span longer than the last is cut into consecutive spans, whose drifts add
//! ([`SpanBounds::over`]). The tracker intersects both with the per-step bound: each is an
//! enclosure of the same true heading change.

use super::calibrate::{CalibrationError, command_hull};
use super::load::{Odometry, Truth};
use super::spans::{
    CommandIntegral, Coverage, GRID, SPANS, SpanBounds, candidate_delays, narrowest, pool,
    pool_by_delay, truth_on_grid,
};
use setloc_interval::Interval;

/// What the drift is calibrated from (named when it is missing).
const DRIFT_SAMPLES: &str = "ground-truth motion over the drift spans";

/// The calibrated drift bounds against both references.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadingDrift {
    /// Against the command hull integrated over the span.
    pub hull: SpanBounds,
    /// Against the commands delayed by `delay` integrated over the span.
    pub delayed: SpanBounds,
    /// The commands' delay (s): of the multiples of 0.1 s up to the command lag, the one
    /// whose `delayed` bounds are the narrowest (sum of the widths) on the calibration segment.
    pub delay: f64,
}

/// The command hull's yaw rate integrated from the first command, `∫₀^{GRID·j} hull(s) ds` for `j = 0..n`, with `hull(s)` the yaw-rate hull (no error) the
/// tracker uses at `s`: [`command_hull`] of the latest command, zero before the first.
fn hull_turn(odometry: &[Odometry], n: usize) -> Vec<[f64; 2]> {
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

/// The errors of one robot's spans: `outside[k]`, the truth's heading change over each span
/// of `spans[k]` s starting on the 0.05 s grid in `[from, to − spans[k]]`, outside the
/// integrated command hull; `off[d][k]`, the same change minus the commands delayed by
/// `delays[d]` integrated over the span. `truth` is read only before `to`.
pub struct SpanErrors {
    /// Per span, the distance outside the integrated hull (rad).
    pub outside: Vec<Vec<f64>>,
    /// Per delay and span, the difference from the integrated delayed commands (rad).
    pub off: Vec<Vec<Vec<f64>>>,
}

impl SpanErrors {
    /// The errors of `robot` (its commands `odometry`) over `[from, to]`.
    pub fn of(
        odometry: &[Odometry],
        truth: &Truth,
        robot: usize,
        (from, to): (f64, f64),
        spans: &[f64],
        delays: &[f64],
    ) -> SpanErrors {
        let n = (to / GRID).floor() as usize;
        let first = (from / GRID).ceil() as usize;
        let hull = hull_turn(odometry, n);
        let turn = CommandIntegral::turn(odometry);
        let delayed: Vec<Vec<f64>> = delays
            .iter()
            .map(|d| {
                (0..n)
                    .map(|j| turn.at(Interval::point(j as f64 * GRID - d)).mid())
                    .collect()
            })
            .collect();
        let heading: Vec<Option<f64>> = truth_on_grid(truth, robot, n)
            .into_iter()
            .map(|p| p.map(|p| p[2]))
            .collect();
        let coverage = Coverage::of(&heading);
        let mut outside = vec![Vec::new(); spans.len()];
        let mut off = vec![vec![Vec::new(); spans.len()]; delays.len()];
        for (k, &span) in spans.iter().enumerate() {
            let steps = (span / GRID).round() as usize;
            for j in first..n.saturating_sub(steps) {
                // a gap inside the span: the unwrapped heading may be a turn off
                let (true, Some(a), Some(b)) =
                    (coverage.complete(j, steps), heading[j], heading[j + steps])
                else {
                    continue;
                };
                let change = b - a;
                let (lo, hi) = (
                    hull[j + steps][0] - hull[j][0],
                    hull[j + steps][1] - hull[j][1],
                );
                outside[k].push((change - hi).max(0.0) + (change - lo).min(0.0));
                for (d, p) in delayed.iter().enumerate() {
                    off[d][k].push(change - (p[j + steps] - p[j]));
                }
            }
        }
        SpanErrors { outside, off }
    }
}

/// The drift bounds from the segment `0..end` (`truth` already cut to it), per robot pooled:
/// for each span `T` of [`SPANS`] and each start `t` on a 0.05 s grid, the truth's
/// heading change over `[t, t + T]` outside the integrated command hull, and its difference
/// from the integrated delayed commands ([`SpanErrors`]); the 1st..99th percentile of these
/// per `T`, then the hull with the shorter spans' bounds and with 0.
pub fn calibrate_drift(
    odometry: &[&[Odometry]],
    truth: &Truth,
    end: f64,
) -> Result<HeadingDrift, CalibrationError> {
    let delays = candidate_delays();
    let mut outside: Vec<Vec<f64>> = vec![Vec::new(); SPANS.len()];
    let mut off: Vec<Vec<Vec<f64>>> = vec![vec![Vec::new(); SPANS.len()]; delays.len()];
    for (robot, odo) in odometry.iter().enumerate() {
        let e = SpanErrors::of(odo, truth, robot, (0.0, end), &SPANS, &delays);
        pool(&mut outside, e.outside);
        pool_by_delay(&mut off, e.off);
    }
    let (delay, delayed) = narrowest(
        delays.iter().zip(off).map(|(d, errors)| {
            SpanBounds::from_errors(errors, end, DRIFT_SAMPLES).map(|b| (*d, b))
        }),
        |(_, b)| b.total_width(),
    )?;
    Ok(HeadingDrift {
        hull: SpanBounds::from_errors(outside, end, DRIFT_SAMPLES)?,
        delayed,
        delay,
    })
}

/// What the commands said since an instant, accumulated by the tracker step by step: the
/// start of a span whose heading change the drift bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Since {
    /// The command hull integrated since the instant (no rate error).
    pub commanded: Interval,
    /// The delayed commands' integral ([`CommandIntegral::at`]) at the instant minus the delay.
    pub delayed_from: Interval,
    /// Time since the instant (s).
    pub age: Interval,
}

impl Since {
    /// A span starting now, where the delayed commands' integral is `delayed_now`.
    pub const fn start(delayed_now: Interval) -> Since {
        Since {
            commanded: Interval::ZERO,
            delayed_from: delayed_now,
            age: Interval::ZERO,
        }
    }

    /// One more step of `dt` s with the command hull `commanded` (rad/s).
    pub fn step(&mut self, commanded: Interval, dt: Interval) {
        self.commanded += commanded * dt;
        self.age += dt;
    }
}

impl HeadingDrift {
    /// `change`, an enclosure of the true heading change over the span from `since` to now,
    /// narrowed by both drift bounds (`delayed_now`: the delayed commands' integral now).
    /// Each encloses the same change, so the intersection does; if it is empty an assumption
    /// is broken, and `change` is kept.
    pub fn narrow(&self, change: Interval, since: &Since, delayed_now: Interval) -> Interval {
        let age = since.age.sup();
        let by_hull = since.commanded + self.hull.over(age);
        let by_delayed = (delayed_now - since.delayed_from) + self.delayed.over(age);
        let both = change & by_hull & by_delayed;
        if both.is_empty() { change } else { both }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mrclam::load::Pose;
    use crate::mrclam::truth::wrap;

    /// One robot told to turn at +0.2 and −0.2 rad/s by turns, 2 s each, which it does
    /// 0.3 s late, its heading also stepping up by 0.05 rad for the first second of every
    /// two (from 0.025 s past the second, between the 0.05 s grid points): the change over any
    /// span is the delayed commands' ± 0.05 rad exactly.
    fn delayed_robot_with_steps() -> (Vec<Odometry>, Truth) {
        let odometry = (0..=30)
            .map(|k| Odometry {
                t: 2.0 * k as f64,
                v: 0.0,
                w: if k % 2 == 0 { 0.2 } else { -0.2 },
            })
            .collect();
        let heading = |t: f64| {
            let step = if ((t - 0.025).floor() as i64).rem_euclid(2) == 0 {
                0.05
            } else {
                0.0
            };
            // The commands' integral, 0.3 s late: a triangle wave of period 4 s.
            let r = (t - 0.3).max(0.0).rem_euclid(4.0);
            let turned = if r <= 2.0 {
                0.2 * r
            } else {
                0.4 - 0.2 * (r - 2.0)
            };
            turned + step
        };
        let poses = (0..=6000)
            .map(|k| {
                let t = k as f64 * 0.01;
                Pose {
                    t,
                    x: 0.0,
                    y: 0.0,
                    theta: wrap(heading(t)),
                }
            })
            .collect();
        (
            odometry,
            Truth {
                robots: vec![poses],
            },
        )
    }

    #[test]
    fn the_calibration_finds_the_delay_and_the_known_drift() {
        let (odometry, truth) = delayed_robot_with_steps();
        let d = calibrate_drift(&[&odometry], &truth.before(60.0), 60.0).unwrap();
        assert!((d.delay - 0.3).abs() < 1e-9, "delay {}", d.delay);
        for (span, b) in SPANS.iter().zip(&d.delayed.bounds) {
            // The 1st and 99th percentiles of changes that are ±0.05 on a share of the spans
            // well above 1 % (a quarter of the 0.25 s spans, all of the 1 s spans, and the
            // hull with the shorter spans beyond).
            assert!(
                (b.lo + 0.05).abs() < 1e-9 && (b.hi - 0.05).abs() < 1e-9,
                "{span} s: [{}, {}]",
                b.lo,
                b.hi
            );
        }
        // Against the hull (both commands for a second after a change, then the command
        // alone) the steps stay outside by 0.05 rad at most; the delay is inside the hull.
        for b in &d.hull.bounds {
            assert!(b.lo >= -0.05 - 1e-9 && b.hi <= 0.05 + 1e-9 && b.lo < -0.04 && b.hi > 0.04);
        }
    }
}
