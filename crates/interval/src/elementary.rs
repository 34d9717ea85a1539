//! Elementary functions: `exp`, `ln`, `sin`, `cos`, `atan2`.
//!
//! Endpoint values come from the `libm` crate (musl/msun port; < 1 ulp error for these
//! functions) and are padded by [`PAD_ULPS`] ulps outward, then clamped to the function's range.
//! Extrema inside the argument interval are detected with an outward enclosure of the argument
//! divided by an enclosure of π or π/2: if an extremum *might* lie inside, it is included.

use crate::{Interval, down, up};

/// Ulps of padding around a libm result (1 for libm's documented error, 1 for safety).
pub(crate) const PAD_ULPS: u32 = 2;

#[inline]
pub(crate) fn pad_down(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = down(x);
    }
    x
}

#[inline]
pub(crate) fn pad_up(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = up(x);
    }
    x
}

/// Beyond this magnitude the quadrant of an endpoint is not resolved here and the trigonometric
/// functions answer `[-1, 1]` (valid, not tight).
const TRIG_REDUCTION_LIMIT: f64 = 1.0e15;

impl Interval {
    /// `eˣ`, valid (≤ 3 ulps from tightest per bound).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::new(0.0, 1.0).exp().contains(std::f64::consts::E));
    /// ```
    pub fn exp(self) -> Interval {
        if self.is_empty() {
            return Interval::EMPTY;
        }
        let lo = if self.lo == f64::NEG_INFINITY {
            0.0
        } else {
            pad_down(libm::exp(self.lo), PAD_ULPS).max(0.0)
        };
        let hi = if self.hi == f64::INFINITY {
            f64::INFINITY
        } else {
            pad_up(libm::exp(self.hi), PAD_ULPS)
        };
        Interval::raw(lo, hi)
    }

    /// Natural logarithm over `x ∩ [0, +∞]` (`ln 0 = −∞`), valid. Empty if `x < 0`.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::new(1.0, std::f64::consts::E).ln().contains(1.0));
    /// ```
    pub fn ln(self) -> Interval {
        let x = self.intersection(Interval::POSITIVE);
        if x.is_empty() || x.hi == 0.0 {
            return Interval::EMPTY;
        }
        let lo = if x.lo == 0.0 {
            f64::NEG_INFINITY
        } else {
            pad_down(libm::log(x.lo), PAD_ULPS)
        };
        let hi = if x.hi == f64::INFINITY {
            f64::INFINITY
        } else {
            pad_up(libm::log(x.hi), PAD_ULPS)
        };
        Interval::raw(lo, hi)
    }

    /// Sine, valid; `[-1, 1]` for unbounded or very large arguments.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let s = Interval::new(0.0, 2.0).sin();
    /// assert_eq!(s.sup(), 1.0); // the maximum at π/2 is inside
    /// assert!(s.inf() <= 0.0);
    /// ```
    pub fn sin(self) -> Interval {
        if self.is_empty() {
            return Interval::EMPTY;
        }
        // Extrema of sin at x = k·π/2 with k odd: +1 for k ≡ 1 (mod 4), −1 for k ≡ 3.
        trig(self, libm::sin, Interval::HALF_PI, |k| {
            match k.rem_euclid(4) {
                1 => Some(true),
                3 => Some(false),
                _ => None,
            }
        })
    }

    /// Cosine, valid; `[-1, 1]` for unbounded or very large arguments.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let c = Interval::new(-0.5, 0.5).cos();
    /// assert_eq!(c.sup(), 1.0);
    /// assert!(c.contains(0.5f64.cos()));
    /// ```
    pub fn cos(self) -> Interval {
        if self.is_empty() {
            return Interval::EMPTY;
        }
        // Extrema of cos at x = k·π: +1 for k even, −1 for k odd.
        trig(self, libm::cos, Interval::PI, |k| {
            Some(k.rem_euclid(2) == 0)
        })
    }

    /// Two-argument arctangent `atan2(y = self, x)` with values in `[−π, π]`, valid.
    /// Empty if either operand is, or if both are `[0, 0]`.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let a = Interval::new(1.0, 1.0).atan2(Interval::new(1.0, 1.0));
    /// assert!(a.contains(std::f64::consts::FRAC_PI_4));
    /// ```
    pub fn atan2(self, x: Interval) -> Interval {
        let y = self;
        if y.is_empty() || x.is_empty() || (y == Interval::ZERO && x == Interval::ZERO) {
            return Interval::EMPTY;
        }
        let full = Interval::new(-Interval::PI.hi, Interval::PI.hi);
        // Branch cut on the negative x axis: a box touching it spans the full range.
        if x.lo <= 0.0 && y.lo <= 0.0 && y.hi >= 0.0 {
            return full;
        }
        // The box is inside one of: upper half plane, lower half plane, or right half plane
        // minus nothing (x > 0). atan2 is monotone on each coordinate there, so the extremes
        // are at corners; take the hull of the four corners, each padded.
        let corners = [(y.lo, x.lo), (y.lo, x.hi), (y.hi, x.lo), (y.hi, x.hi)];
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for (cy, cx) in corners {
            let a = libm::atan2(cy, cx);
            if a.is_nan() {
                continue;
            }
            lo = lo.min(a);
            hi = hi.max(a);
        }
        Interval::raw(pad_down(lo, PAD_ULPS), pad_up(hi, PAD_ULPS)).intersection(full)
    }
}

/// Shared body of `sin` and `cos`. `period_unit` encloses the spacing of the candidate extrema
/// (π/2 for sin, π for cos); `extremum(k)` says whether the candidate `k·unit` is a maximum
/// (`Some(true)`), a minimum (`Some(false)`) or neither.
fn trig(
    x: Interval,
    f: fn(f64) -> f64,
    unit: Interval,
    extremum: fn(i64) -> Option<bool>,
) -> Interval {
    let full = Interval::new(-1.0, 1.0);
    if !x.is_bounded() || x.mag() > TRIG_REDUCTION_LIMIT || x.wid() >= 2.0 * std::f64::consts::PI {
        return full;
    }
    let fl = f(x.lo);
    let fh = f(x.hi);
    let mut lo = pad_down(fl.min(fh), PAD_ULPS);
    let mut hi = pad_up(fl.max(fh), PAD_ULPS);
    // Outer enclosure of x / unit: any integer k in it might be an extremum inside x.
    let t = x.div(unit);
    let k0 = t.lo.ceil() as i64;
    let k1 = t.hi.floor() as i64;
    for k in k0..=k1 {
        match extremum(k) {
            Some(true) => hi = 1.0,
            Some(false) => lo = -1.0,
            None => {}
        }
    }
    Interval::raw(lo.max(-1.0), hi.min(1.0))
}
