//! The distance error over a span: how far the true displacement over any `T` seconds lies
//! from the commanded speed, delayed by [`DistanceBound::delay`], driven along the true
//! heading — calibrated for the spans of [`SPANS`].
//!
//! The per-step speed bound (the hull of the last second's commands widened by the speed
//! error), applied at every step, lets the displacement grow linearly at its worst case, and
//! so does the width of the command hull, wide whenever the commands change. With `v_d` the
//! delayed commanded speed, `u(θ) = (cos θ, sin θ)` and `p` the true position, the
//! **residual** over `[t₀, t₁]` is `ρ = p(t₁) − p(t₀) − ∫ v_d(t)·u(θ(t)) dt`, taken in the
//! body frame at `t₀` (along and across the heading then). It comes from the truth's
//! positions at the span's ends (no differentiated Vicon noise) and its heading in between,
//! and it holds everything the commands do not say: the speed error along the heading (the
//! robots lag behind a new command: mostly negative), slip across it, however the heading
//! turns and whichever way the robot drives.
//!
//! **Assumption** (the rule of [`calibrate_distance`]): over any span of at most
//! [`SPANS`]`[i]` seconds the residual lies in `along[i] × across[i]` in the body frame at its
//! start. A longer span is cut into consecutive spans ([`parts`]); their residuals add, each
//! in its own frame, so their lengths (at most the boxes' corner radii) add. The tracker
//! encloses `∫ v_d·u(θ) dt` by summing `[v_d]·dt·u([θ])` over its steps (`[v_d]`: the delayed
//! commands' hull over the step, `[θ]` the step's heading box), adds the residual's box (in a
//! window slot's frame directly; rotated by the heading box then for a position in the world
//! frame) and intersects the result with the per-step enclosure: both enclose the same
//! displacement.

use super::calibrate::{CalibrationError, commands_during};
use super::load::{Odometry, Truth};
use super::spans::{
    CommandIntegral, Coverage, GRID, SPANS, SpanBounds, candidate_delays, narrowest, parts,
    pool_by_delay, truth_on_grid,
};
use setloc_interval::Interval;

/// What the bound is calibrated from (named when it is missing).
const DISTANCE_SAMPLES: &str = "ground-truth motion over the distance spans";

/// The calibrated bounds on the residual, in the body frame at the span's start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DistanceBound {
    /// Along the heading (m).
    pub along: SpanBounds,
    /// Across the heading, to the left (m).
    pub across: SpanBounds,
    /// The commands' delay (s): of the multiples of 0.1 s up to the command lag, the one
    /// whose bounds are the narrowest (sum of the widths) on the calibration segment.
    pub delay: f64,
}

/// The residuals of one robot's spans (`[d][k]`: over each span of `spans[k]` s starting on
/// the 0.05 s grid in `[from, to − spans[k]]`, against the commands delayed by `delays[d]`),
/// in the body frame at the span's start. `truth` is read only before `to`.
pub struct SpanResiduals {
    /// Along the heading (m).
    pub along: Vec<Vec<Vec<f64>>>,
    /// Across the heading (m).
    pub across: Vec<Vec<Vec<f64>>>,
}

impl SpanResiduals {
    /// The residuals of `robot` (its commands `odometry`) over `[from, to]`.
    pub fn of(
        odometry: &[Odometry],
        truth: &Truth,
        robot: usize,
        (from, to): (f64, f64),
        spans: &[f64],
        delays: &[f64],
    ) -> SpanResiduals {
        let n = (to / GRID).floor() as usize;
        let first = (from / GRID).ceil() as usize;
        let poses = truth_on_grid(truth, robot, n);
        let coverage = Coverage::of(&poses);
        let distance = CommandIntegral::distance(odometry);
        let mut along = vec![vec![Vec::new(); spans.len()]; delays.len()];
        let mut across = along.clone();
        for (d, delay) in delays.iter().enumerate() {
            let travelled = |t: f64| distance.at(Interval::point(t - delay)).mid();
            // `reference[j]`: ∫ v_d·u(θ) from the grid's start to point j, each 0.05 s cell's
            // commanded distance along its mid heading (the heading turns by a few
            // hundredths of a radian per cell: the rule's error is micrometres).
            let mut reference = vec![[0.0, 0.0]; n];
            for j in 1..n {
                let r = reference[j - 1];
                reference[j] = match (poses[j - 1], poses[j]) {
                    (Some(a), Some(b)) => {
                        let s = travelled(j as f64 * GRID) - travelled((j - 1) as f64 * GRID);
                        let mid = 0.5 * (a[2] + b[2]);
                        [r[0] + s * mid.cos(), r[1] + s * mid.sin()]
                    }
                    _ => r,
                };
            }
            for (k, span) in spans.iter().enumerate() {
                let steps = (span / GRID).round() as usize;
                for j in first..n.saturating_sub(steps) {
                    if !coverage.complete(j, steps) {
                        continue;
                    }
                    let (a, b) = (poses[j].unwrap(), poses[j + steps].unwrap());
                    let (ra, rb) = (reference[j], reference[j + steps]);
                    let rx = (b[0] - a[0]) - (rb[0] - ra[0]);
                    let ry = (b[1] - a[1]) - (rb[1] - ra[1]);
                    let (c, s) = (a[2].cos(), a[2].sin());
                    along[d][k].push(c * rx + s * ry);
                    across[d][k].push(c * ry - s * rx);
                }
            }
        }
        SpanResiduals { along, across }
    }
}

/// The distance bounds from the segment `0..end` (`truth` already cut to it), per robot
/// pooled: for each span `T` of [`SPANS`] and each start on a 0.05 s grid, the residual
/// along and across the heading at the start ([`SpanResiduals`]); the 1st..99th percentile
/// of each per `T`, then the hull with the shorter spans' bounds and with 0.
pub fn calibrate_distance(
    odometry: &[&[Odometry]],
    truth: &Truth,
    end: f64,
) -> Result<DistanceBound, CalibrationError> {
    let delays = candidate_delays();
    let mut along: Vec<Vec<Vec<f64>>> = vec![vec![Vec::new(); SPANS.len()]; delays.len()];
    let mut across = along.clone();
    for (robot, odo) in odometry.iter().enumerate() {
        let r = SpanResiduals::of(odo, truth, robot, (0.0, end), &SPANS, &delays);
        pool_by_delay(&mut along, r.along);
        pool_by_delay(&mut across, r.across);
    }
    narrowest(
        delays
            .iter()
            .zip(along)
            .zip(across)
            .map(|((delay, along), across)| {
                Ok(DistanceBound {
                    along: SpanBounds::from_errors(along, end, DISTANCE_SAMPLES)?,
                    across: SpanBounds::from_errors(across, end, DISTANCE_SAMPLES)?,
                    delay: *delay,
                })
            }),
        |b| b.along.total_width() + b.across.total_width(),
    )
}

/// What the delayed commands say the robot travelled since an instant, accumulated by the
/// tracker step by step: `∫ v_d·u(θ) dt` enclosed, in the frame the steps' headings are in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Travelled {
    /// The enclosure of `∫ v_d·u(θ) dt` since the instant (m).
    pub reference: [Interval; 2],
    /// Time since the instant (s).
    pub age: Interval,
}

impl Travelled {
    /// A span starting now.
    pub const START: Travelled = Travelled {
        reference: [Interval::ZERO, Interval::ZERO],
        age: Interval::ZERO,
    };

    /// One more step of `dt` s whose reference displacement is `step` ([`reference_step`]).
    pub fn step(&mut self, step: [Interval; 2], dt: Interval) {
        self.reference[0] += step[0];
        self.reference[1] += step[1];
        self.age += dt;
    }
}

/// `∫ v_d·u(θ) dt` over one step: `distance` encloses `v_d·dt` at every instant of it (the
/// delayed speed's hull times the step) and `u` encloses `(cos θ, sin θ)` throughout (the
/// step's own motion already needs them), so each instant's `v_d·u(θ)·dt` lies in the
/// product and so does their mean.
pub fn reference_step(distance: Interval, u: [Interval; 2]) -> [Interval; 2] {
    [distance * u[0], distance * u[1]]
}

/// `√(a² + c²)` for the farthest corner of the box `a × c`, rounded up.
fn radius(a: Interval, c: Interval) -> f64 {
    let m = |x: Interval| Interval::point(x.inf().abs().max(x.sup().abs()));
    (m(a).sqr() + m(c).sqr()).sqrt().sup()
}

impl DistanceBound {
    /// The hull of the commanded speeds in force, delayed, during the step `[from, to]` (s).
    pub fn delayed_speed(&self, odometry: &[Odometry], from: f64, to: f64) -> Interval {
        // the window's ends rounded outward, so that no command in force is left out
        let delayed = |t: f64| Interval::point(t) - Interval::point(self.delay);
        let ([lo, hi], _) = commands_during(odometry, delayed(from).inf(), delayed(to).sup());
        Interval::new(lo, hi)
    }

    /// The residual's bounds in the frame of the steps' headings: the body frame at the
    /// span's start when `start` is `None`, else a frame in which the heading at the start
    /// has its cosine and sine in `start`.
    pub fn residuals(&self, start: Option<[Interval; 2]>) -> Residuals {
        let mut boxes = [[Interval::ZERO; 2]; SPANS.len()];
        let mut radii = [0.0; SPANS.len()];
        for (i, (b, r)) in boxes.iter_mut().zip(&mut radii).enumerate() {
            let (a, c) = (self.along.of(i), self.across.of(i));
            *r = radius(a, c);
            *b = match start {
                None => [a, c],
                Some([cos, sin]) => {
                    // Rotated by the heading then; a vector of the box is no longer than
                    // its corners, whatever the rotation.
                    let disc = Interval::new(-*r, *r);
                    [(cos * a - sin * c) & disc, (sin * a + cos * c) & disc]
                }
            };
        }
        Residuals { boxes, radii }
    }
}

/// The distance bound's residual over each calibrated span, in one frame
/// ([`DistanceBound::residuals`]), looked up per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residuals {
    /// Per span, the residual's box.
    boxes: [[Interval; 2]; SPANS.len()],
    /// Per span, the box's corner radius (m, rounded up): no residual is longer.
    radii: [f64; SPANS.len()],
}

impl Residuals {
    /// No bound: every residual.
    pub const NONE: Residuals = Residuals {
        boxes: [[Interval::ENTIRE; 2]; SPANS.len()],
        radii: [f64::INFINITY; SPANS.len()],
    };

    /// The residual over a span of at most `age` s: its span's box; beyond the longest
    /// calibrated span, the disc of the parts' lengths added (their frames differ).
    pub fn over(&self, age: f64) -> [Interval; 2] {
        let (n, i) = parts(age);
        if n == 0.0 {
            return self.boxes[i];
        }
        let r = (Interval::point(n) * Interval::point(self.radii[SPANS.len() - 1])
            + Interval::point(self.radii[i]))
        .sup();
        [Interval::new(-r, r), Interval::new(-r, r)]
    }

    /// `now`, an enclosure of a position, narrowed by the bound: the position `then` plus
    /// the reference travelled `since` and the residual over its age. Both enclose the same
    /// position, so the intersection does; if it is empty an assumption is broken, and
    /// `now` is kept.
    pub fn narrow(
        &self,
        now: [Interval; 2],
        then: [Interval; 2],
        since: &Travelled,
    ) -> [Interval; 2] {
        let rho = self.over(since.age.sup());
        let by_reference = [
            now[0] & (then[0] + since.reference[0] + rho[0]),
            now[1] & (then[1] + since.reference[1] + rho[1]),
        ];
        if by_reference[0].is_empty() || by_reference[1].is_empty() {
            now
        } else {
            by_reference
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mrclam::load::Pose;
    use crate::mrclam::truth::wrap;

    const DELAY: f64 = 0.3;
    /// The robot drives `FAST` m/s faster than the commands `DELAY` s late.
    const FAST: f64 = 0.01;
    /// Its yaw rate (rad/s), commanded and true.
    const TURN: f64 = 0.2;

    /// One robot told 0.2 m/s and 0.1 m/s by turns, 1 s each, turning at `TURN`: over any
    /// span of `T` s its residual is `FAST` times the chord of the arc it turns through,
    /// `FAST·2·sin(TURN·T/2)/TURN`, whatever the commands.
    fn fast_robot() -> (Vec<Odometry>, Truth) {
        let odometry: Vec<Odometry> = (0..=60)
            .map(|k| Odometry {
                t: k as f64,
                v: if k % 2 == 0 { 0.2 } else { 0.1 },
                w: TURN,
            })
            .collect();
        // The true position: the integral of the speed along the heading `TURN·t`, exact
        // over each piece of constant speed.
        let along = |a: f64, b: f64, v: f64| {
            let [sa, ca] = [(TURN * a).sin(), (TURN * a).cos()];
            let [sb, cb] = [(TURN * b).sin(), (TURN * b).cos()];
            [v * (sb - sa) / TURN, v * (ca - cb) / TURN]
        };
        let position = |t: f64| {
            let mut p = along(0.0, t.min(DELAY), FAST);
            for (k, o) in odometry.iter().enumerate() {
                let (a, b) = (o.t + DELAY, (k as f64 + 1.0 + DELAY).min(t));
                if b > a {
                    let d = along(a, b, o.v + FAST);
                    p = [p[0] + d[0], p[1] + d[1]];
                }
            }
            p
        };
        let poses = (0..=6000)
            .map(|k| {
                let t = k as f64 * 0.01;
                let [x, y] = position(t);
                Pose {
                    t,
                    x,
                    y,
                    theta: wrap(TURN * t),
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
    fn the_calibration_finds_the_delay_and_the_known_residual() {
        let (odometry, truth) = fast_robot();
        let d = calibrate_distance(&[&odometry], &truth.before(60.0), 60.0).unwrap();
        assert!((d.delay - DELAY).abs() < 1e-9, "delay {}", d.delay);
        for (k, span) in SPANS.iter().enumerate() {
            // FAST·∫₀ᵀ u(TURN·s) ds in the frame at the start, the same for every span.
            let along = FAST * (TURN * span).sin() / TURN;
            let across = FAST * (1.0 - (TURN * span).cos()) / TURN;
            let (a, c) = (d.along.bounds[k], d.across.bounds[k]);
            // Hulled with 0; the cells' mid headings are micrometres off the exact integral.
            assert_eq!((a.lo, c.lo), (0.0, 0.0), "{span} s");
            assert!(
                (a.hi - along).abs() < 1e-5,
                "{span} s: {} for {along}",
                a.hi
            );
            assert!(
                (c.hi - across).abs() < 1e-5,
                "{span} s: {} for {across}",
                c.hi
            );
        }
        // Another delay leaves the commands' steps in the residual: a wider bound.
        let r = SpanResiduals::of(&odometry, &truth, 0, (0.0, 60.0), &[1.0], &[0.0]);
        let most = r.along[0][0].iter().copied().fold(0.0, f64::max);
        assert!(most > FAST * 1.0 + 0.02, "{most}");
    }

    #[test]
    fn the_delayed_speed_is_the_hull_of_the_commands_in_force() {
        let odometry =
            [(0.0, 0.5), (1.0, -0.25), (3.0, 0.1)].map(|(t, v)| Odometry { t, v, w: 0.0 });
        let zero = SpanBounds {
            bounds: [super::super::calibrate::ErrorBound {
                lo: 0.0,
                hi: 0.0,
                mean: 0.0,
                std: 0.0,
                samples: 1,
            }; SPANS.len()],
        };
        let b = DistanceBound {
            along: zero,
            across: zero,
            delay: 0.5,
        };
        assert_eq!(b.delayed_speed(&odometry, 0.6, 1.4), Interval::point(0.5));
        assert_eq!(
            b.delayed_speed(&odometry, 1.4, 1.6),
            Interval::new(-0.25, 0.5)
        );
        // Before the first command the robot was told nothing: zero.
        assert_eq!(
            b.delayed_speed(&odometry, 0.0, 0.6),
            Interval::new(0.0, 0.5)
        );
    }

    /// A bound of `along` × `across` on every span.
    fn bound(along: (f64, f64), across: (f64, f64)) -> DistanceBound {
        let spans = |(lo, hi): (f64, f64)| SpanBounds {
            bounds: [super::super::calibrate::ErrorBound {
                lo,
                hi,
                mean: 0.0,
                std: 0.0,
                samples: 1,
            }; SPANS.len()],
        };
        DistanceBound {
            along: spans(along),
            across: spans(across),
            delay: 0.0,
        }
    }

    #[test]
    fn the_residual_rotates_with_the_heading_then_and_composes_by_length() {
        let d = bound((-0.03, 0.01), (-0.01, 0.02));
        // In the body frame: the box itself.
        let body = d.residuals(None);
        assert_eq!(
            body.over(1.0),
            [Interval::new(-0.03, 0.01), Interval::new(-0.01, 0.02)]
        );
        // In the world frame, for headings then in [0.9, 1.3]: every residual of the box
        // turned by any of them is inside, and the box is narrower than the disc of its
        // corner radius.
        let heading = Interval::new(0.9, 1.3);
        let world = d.residuals(Some([heading.cos(), heading.sin()])).over(1.0);
        let r = 0.03f64.hypot(0.02);
        for k in 0..=20 {
            let th = 0.9 + 0.4 * k as f64 / 20.0;
            for (a, c) in [
                (-0.03, -0.01),
                (-0.03, 0.02),
                (0.01, -0.01),
                (0.01, 0.02),
                (0.0, 0.0),
            ] {
                let v = [a * th.cos() - c * th.sin(), a * th.sin() + c * th.cos()];
                assert!(
                    world[0].contains(v[0]) && world[1].contains(v[1]),
                    "{th}: {v:?}"
                );
            }
        }
        assert!(
            world[0].wid() < 2.0 * r && world[1].wid() < 2.0 * r,
            "{world:?}"
        );
        // Over 9 s (two 4 s spans and a 1 s one, in frames unknown to each other): the disc
        // of their corner radii added, whatever the frame.
        for res in [body, d.residuals(Some([heading.cos(), heading.sin()]))] {
            let [x, y] = res.over(9.0);
            assert!(
                (x.sup() - 3.0 * r).abs() < 1e-12 && x == -x && y == x,
                "{x:?}"
            );
        }
    }

    #[test]
    fn a_narrowing_keeps_what_both_enclosures_hold() {
        let d = bound((-0.1, 0.1), (-0.1, 0.1));
        let r = d.residuals(None);
        let mut since = Travelled::START;
        since.step(
            reference_step(
                Interval::new(0.9, 1.0),
                [Interval::point(1.0), Interval::ZERO],
            ),
            Interval::point(1.0),
        );
        // The per-step enclosure [0, 2] × [-1, 1] and 0.9..1.0 travelled ± 0.1.
        let now = [Interval::new(0.0, 2.0), Interval::new(-1.0, 1.0)];
        let got = r.narrow(now, [Interval::ZERO; 2], &since);
        assert!(got[0].contains(0.8) && got[0].contains(1.1) && got[0].wid() < 0.31);
        assert!(got[1].contains(-0.1) && got[1].contains(0.1) && got[1].wid() < 0.21);
        // Disjoint (an assumption broken): the per-step enclosure is kept.
        let far = [Interval::new(5.0, 6.0), Interval::new(-1.0, 1.0)];
        assert_eq!(r.narrow(far, [Interval::ZERO; 2], &since), far);
    }
}
