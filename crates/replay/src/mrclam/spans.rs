//! Bounds over spans of time, calibrated like the heading drift and the distance error: one
//! bound per span of [`SPANS`] (the 1st..99th percentile of the calibration spans' errors,
//! hulled with the shorter spans' and with 0), composed for longer spans; and the commands
//! integrated over time, the reference those errors are taken against.

use super::calibrate::{CalibrationError, ErrorBound, LAG, bound};
use super::load::{Odometry, Truth};
use super::truth::wrap;
use setloc_interval::Interval;

/// The spans (s) the bounds are calibrated over, increasing. None longer than 4 s: the
/// calibration segment holds too few independent longer spans for their percentiles to
/// hold later; a longer span is composed of these.
pub const SPANS: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];
/// The grid (s) on which the truth is sampled and the spans start: a divisor of every span.
pub(super) const GRID: f64 = 0.05;
/// The candidate delays of the commands are the multiples of this (s) up to [`LAG`].
const DELAY_STEP: f64 = 0.1;
/// Added to a span's remainder before looking its bound up, far above the rounding error of
/// the subtraction (an ulp of 10⁴ s is 2·10⁻¹²), so that the bound is that of a span at least
/// as long.
const REMAINDER_SLACK: f64 = 1e-9;

/// A span of at most `age` seconds cut into calibrated spans: `n` of the longest and one of
/// `SPANS[i]` at least as long as the rest (`n = 0`: the shortest span at least `age` long).
pub fn parts(age: f64) -> (f64, usize) {
    let last = SPANS.len() - 1;
    if age <= SPANS[last] {
        return (0.0, SPANS.partition_point(|&t| t < age));
    }
    let n = (age / SPANS[last]).floor();
    let rest = (age - n * SPANS[last]).max(0.0) + REMAINDER_SLACK;
    (n, SPANS.partition_point(|&t| t < rest).min(last))
}

/// One bound per span of [`SPANS`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpanBounds {
    /// `bounds[i]`: the error over any span of at most `SPANS[i]` s. The hull of
    /// the percentile intervals of the spans up to it, and of 0: it grows with the span.
    pub bounds: [ErrorBound; SPANS.len()],
}

impl SpanBounds {
    /// The error over a span of at most `age` seconds: the bound of the shortest calibrated
    /// span at least as long; beyond the longest, `n` longest spans and the rest ([`parts`],
    /// whose errors add).
    pub fn over(&self, age: f64) -> Interval {
        let (n, i) = parts(age);
        if n == 0.0 {
            return self.of(i);
        }
        Interval::point(n) * self.of(SPANS.len() - 1) + self.of(i)
    }

    /// The bound of calibrated span `i`.
    pub fn of(&self, i: usize) -> Interval {
        Interval::new(self.bounds[i].lo, self.bounds[i].hi)
    }

    /// The percentile intervals of `errors[i]` (the spans' errors), hulled as the rule says.
    pub(super) fn from_errors(
        errors: Vec<Vec<f64>>,
        end: f64,
        what: &'static str,
    ) -> Result<SpanBounds, CalibrationError> {
        let mut bounds = Vec::with_capacity(SPANS.len());
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for e in errors {
            let mut b = bound(e, end, what)?;
            // The bound of the spans of at most T covers the shorter spans' bounds too.
            lo = lo.min(b.lo);
            hi = hi.max(b.hi);
            (b.lo, b.hi) = (lo, hi);
            bounds.push(b);
        }
        Ok(SpanBounds {
            bounds: bounds.try_into().expect("one bound per span"),
        })
    }

    pub(super) fn total_width(&self) -> f64 {
        self.bounds.iter().map(|b| b.hi - b.lo).sum()
    }
}

/// A commanded rate (the yaw rate or the forward speed) integrated from the first command
/// (zero before it), in outward-rounded interval arithmetic.
#[derive(Clone, Debug)]
pub struct CommandIntegral<'a> {
    odometry: &'a [Odometry],
    /// Which rate of a command is integrated.
    rate: fn(&Odometry) -> f64,
    /// `prefix[i]`: the integral up to command `i`.
    prefix: Vec<Interval>,
}

impl<'a> CommandIntegral<'a> {
    /// The commanded yaw rate's integral (rad).
    pub fn turn(odometry: &'a [Odometry]) -> Self {
        Self::new(odometry, |o| o.w)
    }

    /// The commanded forward speed's integral (m).
    pub fn distance(odometry: &'a [Odometry]) -> Self {
        Self::new(odometry, |o| o.v)
    }

    fn new(odometry: &'a [Odometry], rate: fn(&Odometry) -> f64) -> Self {
        let mut prefix = Vec::with_capacity(odometry.len());
        let mut acc = Interval::ZERO;
        for (i, o) in odometry.iter().enumerate() {
            if i > 0 {
                let prev = &odometry[i - 1];
                acc +=
                    Interval::point(rate(prev)) * (Interval::point(o.t) - Interval::point(prev.t));
            }
            prefix.push(acc);
        }
        CommandIntegral {
            odometry,
            rate,
            prefix,
        }
    }

    /// The integral up to any instant in `t`.
    pub fn at(&self, t: Interval) -> Interval {
        // The integral is continuous and linear between commands: the linear pieces that
        // `t` meets, each evaluated over all of `t`, enclose it wherever the cuts fall.
        let piece = |i: usize| match i {
            0 => Interval::ZERO,
            i => {
                let o = &self.odometry[i - 1];
                self.prefix[i - 1] + Interval::point((self.rate)(o)) * (t - Interval::point(o.t))
            }
        };
        let a = self.odometry.partition_point(|o| o.t <= t.inf());
        let b = self.odometry.partition_point(|o| o.t <= t.sup());
        (a + 1..=b).fold(piece(a), |acc, i| acc | piece(i))
    }
}

/// The candidate delays of the commands: 0, 0.1, ..., [`LAG`] s.
pub fn candidate_delays() -> Vec<f64> {
    let n = (LAG / DELAY_STEP).round() as usize;
    (0..=n).map(|k| k as f64 * DELAY_STEP).collect()
}

/// The truth's pose `[x, y, θ]` at the grid points `0..n` where it is known, the heading
/// unwrapped (it turns far less than π per grid step).
pub(super) fn truth_on_grid(truth: &Truth, robot: usize, n: usize) -> Vec<Option<[f64; 3]>> {
    let mut prev: Option<(f64, f64)> = None;
    (0..n)
        .map(|j| {
            truth.at(robot, j as f64 * GRID).map(|p| {
                let u = prev.map_or(p.theta, |(raw, u)| u + wrap(p.theta - raw));
                prev = Some((p.theta, u));
                [p.x, p.y, u]
            })
        })
        .collect()
}

/// Which spans of grid points the truth covers without a gap ([`truth_on_grid`] unwraps the
/// heading across a gap, where it may have turned by more than π).
pub(super) struct Coverage {
    /// `known[j]`: grid points known before `j`.
    known: Vec<usize>,
}

impl Coverage {
    /// The coverage of `poses` (one per grid point).
    pub(super) fn of<T>(poses: &[Option<T>]) -> Coverage {
        let mut known = Vec::with_capacity(poses.len() + 1);
        known.push(0usize);
        for p in poses {
            known.push(known.last().unwrap() + usize::from(p.is_some()));
        }
        Coverage { known }
    }

    /// True if every grid point from `j` to `j + steps` is known.
    pub(super) fn complete(&self, j: usize, steps: usize) -> bool {
        self.known[j + steps + 1] - self.known[j] == steps + 1
    }
}

/// Adds one robot's errors per span to the pooled ones.
pub(super) fn pool(all: &mut [Vec<f64>], mine: Vec<Vec<f64>>) {
    for (a, m) in all.iter_mut().zip(mine) {
        a.extend(m);
    }
}

/// Adds one robot's errors per delay and span to the pooled ones.
pub(super) fn pool_by_delay(all: &mut [Vec<Vec<f64>>], mine: Vec<Vec<Vec<f64>>>) {
    for (a, m) in all.iter_mut().zip(mine) {
        pool(a, m);
    }
}

/// Of the bounds against the candidate delays (in their order), the one of least `width`
/// (the first of equals).
pub(super) fn narrowest<B>(
    candidates: impl IntoIterator<Item = Result<B, CalibrationError>>,
    width: impl Fn(&B) -> f64,
) -> Result<B, CalibrationError> {
    let mut best: Option<B> = None;
    for b in candidates {
        let b = b?;
        if best.as_ref().is_none_or(|o| width(&b) < width(o)) {
            best = Some(b);
        }
    }
    Ok(best.expect("at least the zero delay"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_span_longer_than_the_last_adds_the_drift_of_its_parts() {
        let mut b = [ErrorBound {
            lo: 0.0,
            hi: 0.0,
            mean: 0.0,
            std: 0.0,
            samples: 1,
        }; SPANS.len()];
        for (i, b) in b.iter_mut().enumerate() {
            (b.lo, b.hi) = (-0.01 * (i + 1) as f64, 0.02 * (i + 1) as f64);
        }
        let s = SpanBounds { bounds: b };
        let last = SPANS.len() - 1;
        let of = |i: usize| Interval::new(b[i].lo, b[i].hi);
        // Between two spans: the longer one's bound.
        assert_eq!(s.over(0.1), of(0));
        assert_eq!(s.over(0.3), of(1));
        assert_eq!(s.over(SPANS[last]), of(last));
        // 2.3 longest spans: two of them and the bound of the rest.
        let age = 2.3 * SPANS[last];
        let rest = SPANS.partition_point(|&t| t < 0.3 * SPANS[last]);
        let want = Interval::point(2.0) * of(last) + of(rest);
        assert!(want.is_subset(s.over(age)) && s.over(age).wid() < want.wid() + 1e-12);
        // Longer spans never drift less.
        let mut prev = Interval::ZERO;
        for k in 1..400 {
            let o = s.over(k as f64 * 0.1);
            assert!(prev.is_subset(o), "{k}: {prev:?} then {o:?}");
            prev = o;
        }
    }

    #[test]
    fn the_commanded_turn_is_the_integral_of_the_commands() {
        let odometry =
            [(0.0, 0.5), (1.0, -0.25), (3.0, 0.0)].map(|(t, w)| Odometry { t, v: 0.0, w });
        let turn = CommandIntegral::turn(&odometry);
        for (t, want) in [
            (-1.0, 0.0),
            (0.5, 0.25),
            (1.0, 0.5),
            (2.0, 0.25),
            (5.0, 0.0),
        ] {
            let got = turn.at(Interval::point(t));
            assert!(got.contains(want) && got.wid() < 1e-12, "{t}: {got:?}");
        }
        // Across a command, both pieces.
        let got = turn.at(Interval::new(0.9, 1.1));
        assert!(got.contains(0.45) && got.contains(0.5) && got.contains(0.475));
    }
}
