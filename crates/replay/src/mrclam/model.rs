//! The planar range-bearing model on the `setloc-ctc` engine, over a sliding window of
//! measurements transported to the current time.
//!
//! The box is the current pose `(x, y, θ)` followed by [`SLOT_VARS`] variables per window
//! slot: a measurement taken at an earlier time `tₖ`, with
//! * `r`, `β`: its range and bearing (the measured values minus the error interval);
//! * `γ`, `b = (bx, by)`: the robot's motion since `tₖ` — heading change and displacement,
//!   expressed in the body frame at `tₖ` (so they do not depend on the unknown pose, and
//!   grow from the odometry alone; see [`Slot::transport`]);
//! * `L = (Lx, Ly)`: where the target was at `tₖ` (a surveyed landmark ± 3σ, or the observed
//!   robot's box).
//!
//! With `θₖ = θ − γ` and `pₖ = p − R(θₖ)·b` the pose at `tₖ`, the measurement says
//! `L = pₖ + r·(cos(θₖ + β), sin(θₖ + β))`: two constraints per slot, one group of the
//! relaxed intersection ([`CtcQInter`]), which keeps the poses consistent with all but `q`
//! of the window's measurements. The reverse constraint of a robot-to-robot measurement (on
//! the observed robot) is a slot with `r = 0`: `pₖ ∈ L`, `L` the observer's box pushed by
//! the measurement. An unused slot has `L = ℝ²`: every pose satisfies it.

use super::distance::{Residuals, Travelled, reference_step};
use super::drift::{HeadingDrift, Since};
use setloc_ctc::{Contractor, CtcHc4, CtcQInter, Expr};
use setloc_interval::{Interval, IntervalBox};

/// The pose's dimensions: x, y, θ.
pub const POSE: usize = 3;
/// Variables per slot: r, β, γ, bx, by, Lx, Ly.
pub const SLOT_VARS: usize = 7;
/// Above this heading width (rad) the window is contracted on slices of the heading: HC4
/// alone cannot narrow a heading it knows nothing about.
const SLICE_ABOVE: f64 = 0.3;
/// The width of one heading slice (rad), and the most slices.
const SLICE_WIDTH: f64 = 0.1;
const MAX_SLICES: usize = 4;

/// One measurement in the window, transported to the current time.
#[derive(Clone, Copy, Debug)]
pub struct Slot {
    /// Range (m), the error interval taken off.
    pub range: Interval,
    /// Bearing (rad), the error interval taken off.
    pub bearing: Interval,
    /// Heading change since the measurement.
    pub gamma: Interval,
    /// Displacement since the measurement, in the body frame at the measurement.
    pub b: [Interval; 2],
    /// The target's position at the measurement.
    pub target: [Interval; 2],
    /// What the commands said since the measurement, for the drift bound.
    pub since: Since,
    /// What the delayed commanded speed says was travelled since, for the distance bound.
    pub travelled: Travelled,
}

impl Slot {
    /// A slot that every pose satisfies.
    pub const VACANT: Slot = Slot {
        range: Interval::ZERO,
        bearing: Interval::ZERO,
        gamma: Interval::ZERO,
        b: [Interval::ZERO, Interval::ZERO],
        target: [Interval::ENTIRE, Interval::ENTIRE],
        since: Since::start(Interval::ZERO),
        travelled: Travelled::START,
    };

    /// A measurement taken now.
    pub fn new(range: Interval, bearing: Interval, target: [Interval; 2]) -> Slot {
        Slot {
            range,
            bearing,
            target,
            ..Slot::VACANT
        }
    }

    /// Moves the slot on by one motion step of `dt` seconds: forward speed in `motion.v`,
    /// yaw rate in `motion.w` (the commands' hull `motion.commanded` widened by the rate
    /// bound). The heading over the step lies in the hull of its two ends, so the
    /// displacement lies in `v·dt·(cos, sin)` of that hull. With `drift` (the bounds and the
    /// delayed commands' integral at the step's end), `γ` is also narrowed by the drift
    /// since the measurement ([`HeadingDrift::narrow`]); with `distance` (the distance
    /// bound's residuals in the body frame and the delayed commanded speed's hull over the
    /// step), `b` by the distance error since it ([`Residuals::narrow`]).
    pub fn transport(
        &mut self,
        motion: &StepMotion,
        dt: Interval,
        drift: Option<(&HeadingDrift, Interval)>,
        distance: Option<(&Residuals, Interval)>,
    ) {
        let mut next = self.gamma + motion.w * dt;
        let during = self.gamma | next;
        let step = motion.v * dt;
        let u = [during.cos(), during.sin()];
        self.b[0] += step * u[0];
        self.b[1] += step * u[1];
        if let Some((d, speed)) = distance {
            self.travelled.step(reference_step(speed * dt, u), dt);
            self.b = d.narrow(self.b, [Interval::ZERO; 2], &self.travelled);
        }
        self.since.step(motion.commanded, dt);
        if let Some((d, delayed_now)) = drift {
            next = d.narrow(next, &self.since, delayed_now);
        }
        self.gamma = next;
    }
}

/// The bounds on one motion step's rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMotion {
    /// Forward speed (m/s).
    pub v: Interval,
    /// Yaw rate (rad/s): the commands' hull widened by the rate bound.
    pub w: Interval,
    /// The commands' yaw-rate hull alone (rad/s), which the drift bound is relative to.
    pub commanded: Interval,
}

/// The two constraints of slot `k` (box variables from `POSE + k·SLOT_VARS`).
fn slot_constraints(k: usize) -> [(Expr, Interval); 2] {
    let (x, y, theta) = (Expr::var(0), Expr::var(1), Expr::var(2));
    let v = |i: usize| Expr::var(POSE + k * SLOT_VARS + i);
    let (r, beta, gamma, bx, by, lx, ly) = (v(0), v(1), v(2), v(3), v(4), v(5), v(6));
    let theta_k = theta - gamma;
    let (c, s) = (theta_k.cos(), theta_k.sin());
    let seen = &theta_k + beta;
    let ex = x + &r * seen.cos() - &c * &bx + &s * &by - lx;
    let ey = y + &r * seen.sin() - &s * &bx - &c * &by - ly;
    [(ex, Interval::ZERO), (ey, Interval::ZERO)]
}

/// The relaxed intersection of a window of `m` slots, with its scratch boxes.
pub struct Window {
    ctc: CtcQInter,
    m: usize,
    work: IntervalBox,
    slice: IntervalBox,
    hull: IntervalBox,
}

impl Window {
    /// A window of `m` slots tolerating `q` outliers among them.
    pub fn new(m: usize, q: usize) -> Window {
        let n = POSE + m * SLOT_VARS;
        let parts = (0..m)
            .map(|k| Box::new(CtcHc4::new(&slot_constraints(k), n)) as Box<dyn Contractor + Send>)
            .collect();
        let ctc = CtcQInter::new(parts, q);
        Window {
            ctc,
            m,
            work: IntervalBox::entire(n),
            slice: IntervalBox::entire(n),
            hull: IntervalBox::entire(n),
        }
    }

    /// The number of slots.
    pub fn len(&self) -> usize {
        self.m
    }

    /// Always false: a window has at least one slot.
    pub fn is_empty(&self) -> bool {
        self.m == 0
    }

    /// Contracts `pose` with the slots (`slots.len() == self.len()`); returns false, leaving
    /// `pose` unchanged, if no pose satisfies all but `q` of them.
    pub fn contract(&mut self, pose: &mut [Interval; POSE], slots: &[Slot]) -> bool {
        debug_assert_eq!(slots.len(), self.m);
        for (d, p) in pose.iter().enumerate() {
            self.work[d] = *p;
        }
        for (k, s) in slots.iter().enumerate() {
            let o = POSE + k * SLOT_VARS;
            let vals = [
                s.range,
                s.bearing,
                s.gamma,
                s.b[0],
                s.b[1],
                s.target[0],
                s.target[1],
            ];
            for (i, v) in vals.into_iter().enumerate() {
                self.work[o + i] = v;
            }
        }
        let heading = pose[2];
        if heading.wid() > SLICE_ABOVE {
            let n = ((heading.wid() / SLICE_WIDTH).ceil() as usize).clamp(2, MAX_SLICES);
            self.hull.set_empty();
            for i in 0..n {
                self.slice.clone_from(&self.work);
                self.slice[2] = piece(heading, n, i);
                self.ctc.contract(&mut self.slice);
                self.hull.hull_with(&self.slice); // an emptied slice adds nothing
            }
            if self.hull.is_empty() {
                return false;
            }
            std::mem::swap(&mut self.work, &mut self.hull);
        } else {
            self.ctc.contract(&mut self.work);
            if self.work.is_empty() {
                return false;
            }
        }
        for (d, p) in pose.iter_mut().enumerate() {
            *p = self.work[d];
        }
        true
    }
}

/// Piece `i` of `n` equal pieces of `iv`: piece i ends where piece i + 1 starts (the same
/// expression), the first and last at `iv`'s ends, so the pieces cover `iv` whatever the
/// rounding of the cut points.
pub(super) fn piece(iv: Interval, n: usize, i: usize) -> Interval {
    let cut = |k: usize| iv.inf() + iv.wid() * (k as f64 / n as f64);
    let lo = if i == 0 { iv.inf() } else { cut(i) };
    let hi = if i + 1 == n { iv.sup() } else { cut(i + 1) };
    Interval::new(lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mrclam::calibrate::{ErrorBound, command_hull};
    use crate::mrclam::distance::DistanceBound;
    use crate::mrclam::load::Odometry;
    use crate::mrclam::spans::{CommandIntegral, SPANS, SpanBounds};

    const DT: f64 = 1.0 / 64.0;
    const DELAY: f64 = 0.3;
    /// The true yaw rate is the command `DELAY` s late plus `WOBBLE·sin 2t`, whose integral
    /// over any span is within ±`WOBBLE`: inside the bounds below, never at their edge.
    const WOBBLE: f64 = 0.025;
    const BOUND: f64 = 0.03;
    /// The true speed is the command `DELAY` s late plus `SPEED_WOBBLE·sin 2t`: along the
    /// heading, the residual over any span is within ±`SPEED_WOBBLE`.
    const SPEED_WOBBLE: f64 = 0.01;
    const SPEED_BOUND: f64 = 0.012;

    /// The command in force at `t` (zero before the first).
    fn command(odometry: &[Odometry], t: f64) -> f64 {
        match odometry.partition_point(|o| o.t <= t) {
            0 => 0.0,
            i => odometry[i - 1].v,
        }
    }

    /// The true speed at `t`.
    fn true_speed(odometry: &[Odometry], t: f64) -> f64 {
        command(odometry, t - DELAY) + SPEED_WOBBLE * (2.0 * t).sin()
    }

    /// A distance bound of ±`SPEED_BOUND` along and across the heading over every span.
    fn distance_bound() -> DistanceBound {
        let spans = SpanBounds {
            bounds: [ErrorBound {
                lo: -SPEED_BOUND,
                hi: SPEED_BOUND,
                mean: 0.0,
                std: 0.0,
                samples: 1,
            }; SPANS.len()],
        };
        DistanceBound {
            along: spans,
            across: spans,
            delay: DELAY,
        }
    }

    /// The true heading change since 0 (the commands' integral to `t − DELAY`, exactly).
    fn true_heading(odometry: &[Odometry], t: f64) -> f64 {
        let until = t - DELAY;
        let mut turned = 0.0;
        for (i, o) in odometry.iter().enumerate() {
            let end = odometry
                .get(i + 1)
                .map_or(f64::INFINITY, |n| n.t)
                .min(until);
            if end > o.t {
                turned += o.w * (end - o.t);
            }
        }
        turned + 0.5 * WOBBLE * (1.0 - (2.0 * t).cos())
    }

    /// A slot taken at 0 on a robot told 0.4 and 0.6 m/s and turns of ±0.3 rad/s by turns
    /// every 0.75 s, transported for 10 s with (or without) the drift and distance bounds;
    /// also the true heading change and displacement (in the frame at 0) at each step's end.
    fn transported(
        drift: Option<&HeadingDrift>,
        distance: Option<&DistanceBound>,
    ) -> Vec<(Slot, f64, [f64; 2])> {
        let odometry: Vec<Odometry> = (0..20)
            .map(|k| Odometry {
                t: 0.75 * k as f64,
                v: if k % 2 == 0 { 0.4 } else { 0.6 },
                w: if k % 2 == 0 { 0.3 } else { -0.3 },
            })
            .collect();
        let turn = CommandIntegral::turn(&odometry);
        // As the tracker does: the commands' integral at now minus the bound's delay.
        let delay = drift.map_or(0.0, |d| d.delay);
        let delayed = |t: f64| turn.at(Interval::point(t) - Interval::point(delay));
        let mut slot = Slot::new(Interval::point(1.0), Interval::ZERO, [Interval::ZERO; 2]);
        slot.since = Since::start(delayed(0.0));
        let (mut truth_b, mut out) = ([0.0, 0.0], Vec::new());
        for n in 0..640 {
            let t = n as f64 * DT;
            // The tracker's bounds: the hull of the last second's commands at the latest one.
            let latest = odometry.partition_point(|o| o.t <= t) - 1;
            let (v, w) = command_hull(&odometry, odometry[latest].t);
            let hull = Interval::new(w[0], w[1]);
            let motion = StepMotion {
                v: Interval::new(v[0], v[1]) + Interval::new(-0.03, 0.03),
                w: hull + Interval::new(-BOUND, BOUND),
                commanded: hull,
            };
            let dt = Interval::point(DT);
            let speed = distance.map(|d| d.delayed_speed(&odometry, t, t + DT));
            let residuals = distance.map(|d| d.residuals(None));
            slot.transport(
                &motion,
                dt,
                drift.map(|d| (d, delayed(t + DT))),
                residuals.as_ref().zip(speed),
            );
            // The true displacement, integrated finely (midpoint rule).
            for k in 0..100 {
                let s = t + (k as f64 + 0.5) * DT / 100.0;
                let th = true_heading(&odometry, s);
                let v = true_speed(&odometry, s);
                truth_b[0] += v * th.cos() * DT / 100.0;
                truth_b[1] += v * th.sin() * DT / 100.0;
            }
            out.push((slot, true_heading(&odometry, t + DT), truth_b));
        }
        out
    }

    fn drift_bound() -> HeadingDrift {
        let bound = ErrorBound {
            lo: -BOUND,
            hi: BOUND,
            mean: 0.0,
            std: 0.0,
            samples: 1,
        };
        let spans = SpanBounds {
            bounds: [bound; SPANS.len()],
        };
        HeadingDrift {
            hull: spans,
            delayed: spans,
            delay: DELAY,
        }
    }

    #[test]
    fn the_drift_narrows_the_transported_heading_change_and_keeps_the_truth() {
        let drift = drift_bound();
        let with = transported(Some(&drift), None);
        let without = transported(None, None);
        for ((s, gamma, b), (alone, _, _)) in with.iter().zip(&without) {
            assert!(
                s.gamma.contains(*gamma),
                "{:?}: γ {:?} ∌ {gamma}",
                s.since.age,
                s.gamma
            );
            assert!(
                s.b[0].contains(b[0]) && s.b[1].contains(b[1]),
                "{:?} ∌ {b:?}",
                s.b
            );
            assert!(alone.gamma.contains(*gamma));
            assert!(s.gamma.is_subset(alone.gamma));
        }
        // After 10 s the per-step bound alone has grown γ by 0.06 rad/s and the commands'
        // hull (0.6 rad/s wide); the drift keeps it within the delayed commands' integral
        // and the drift of 10 s (two 4 s spans and a 2 s one: ± 0.09 rad).
        let (s, _, _) = with.last().unwrap();
        let (alone, _, _) = without.last().unwrap();
        assert!(
            s.gamma.wid() < drift.delayed.over(10.0).wid() + 1e-9,
            "γ {:?}",
            s.gamma
        );
        assert!(
            alone.gamma.wid() > 10.0 * s.gamma.wid(),
            "alone {:?}",
            alone.gamma
        );
        assert!(s.b[1].wid() < alone.b[1].wid());
    }

    #[test]
    fn the_distance_bound_narrows_the_transported_displacement_and_keeps_the_truth() {
        let drift = drift_bound();
        let distance = distance_bound();
        let with = transported(Some(&drift), Some(&distance));
        let without = transported(Some(&drift), None);
        for ((s, _, b), (alone, _, _)) in with.iter().zip(&without) {
            for i in 0..2 {
                assert!(
                    s.b[i].contains(b[i]),
                    "{:?}: b {:?} ∌ {b:?}",
                    s.travelled.age,
                    s.b
                );
                assert!(alone.b[i].contains(b[i]));
                assert!(s.b[i].is_subset(alone.b[i]));
            }
        }
        // After 10 s the per-step bound has grown b along the way by the commands' hull
        // (0.2 m/s wide) and the speed bound; the distance bound keeps it near the delayed
        // commands driven along γ. Across, what is left is mostly γ's width (± 0.09 rad
        // with the drift) times the 5 m travelled.
        let (s, _, _) = with.last().unwrap();
        let (alone, _, _) = without.last().unwrap();
        for (i, most) in [(0, 0.1), (1, 0.8)] {
            assert!(
                s.b[i].wid() < most * alone.b[i].wid(),
                "{i}: {:?} against {:?}",
                s.b[i],
                alone.b[i]
            );
        }
    }
}
