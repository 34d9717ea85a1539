//! Elementary functions: `exp`, `ln`, `sin`, `cos`, `atan2`.
//!
//! Endpoint values come from the `libm` crate (musl/msun port; < 1 ulp error for these
//! functions) and are padded by [`PAD_ULPS`] ulps outward, then clamped to the function's range.
//! Extrema inside the argument interval are detected with an outward enclosure of the argument
//! divided by an enclosure of π or π/2: if an extremum *might* lie inside, it is included.

use crate::Interval;
use crate::directed::{down, up};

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

/// Up to this magnitude, extrema of `sin`/`cos` are located with an outward enclosure of
/// `x / (π/2)` (cheap; the enclosure's absolute error `≈ |x|·2⁻⁵²` only matters within that
/// distance of an extremum, where the function is flat to `≈ |x|²·2⁻¹⁰⁵ < 2⁻⁶⁴`). Beyond it the
/// derivative-sign method is used (see [`trig`]).
const QUADRANT_LIMIT: f64 = 1_048_576.0; // 2^20

/// A bound of `atan2(y, x)` rounded down (exact `0` on the positive x axis).
fn atan2_down(y: f64, x: f64) -> f64 {
    if y == 0.0 && x > 0.0 {
        return 0.0;
    }
    pad_down(libm::atan2(y, x), PAD_ULPS).max(-Interval::PI.hi)
}

/// A bound of `atan2(y, x)` rounded up.
fn atan2_up(y: f64, x: f64) -> f64 {
    if y == 0.0 && x > 0.0 {
        return 0.0;
    }
    pad_up(libm::atan2(y, x), PAD_ULPS).min(Interval::PI.hi)
}

impl Interval {
    /// `eˣ`, valid (≤ 3 ulps from tightest per bound; exact at `x = 0`). Domain: all of `ℝ̄`
    /// (`e^−∞ = 0`, `e^+∞ = +∞`); the empty set maps to the empty set.
    ///
    /// Proof: libm's `exp` is faithful (error < 1 ulp), so stepping its result two ulps outward
    /// brackets the exact value.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::new(0.0, 1.0).exp().contains(std::f64::consts::E));
    /// assert!((Interval::new(f64::NEG_INFINITY, 0.0).exp()).is_within_ulp_of(Interval::new(0.0, 1.0))); // tightest with FMA
    /// ```
    pub fn exp(self) -> Interval {
        if self.is_empty() {
            return Interval::EMPTY;
        }
        let lo = if self.lo == f64::NEG_INFINITY {
            0.0
        } else if self.lo == 0.0 {
            1.0
        } else {
            pad_down(libm::exp(self.lo), PAD_ULPS).max(0.0)
        };
        let hi = if self.hi == f64::INFINITY {
            f64::INFINITY
        } else if self.hi == 0.0 {
            1.0
        } else {
            pad_up(libm::exp(self.hi), PAD_ULPS)
        };
        Interval::raw(lo, hi)
    }

    /// Natural logarithm over `x ∩ [0, +∞]` (`ln 0 = −∞`), valid (≤ 3 ulps from tightest per
    /// bound; exact at `x = 1`). Empty if `x ∩ (0, +∞]` is empty (e.g. `x = [0, 0]` or `x < 0`).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::new(1.0, std::f64::consts::E).ln().contains(1.0));
    /// assert!((Interval::new(0.0, 1.0).ln()).is_within_ulp_of(Interval::new(f64::NEG_INFINITY, 0.0))); // tightest with FMA
    /// assert!(Interval::new(-2.0, 0.0).ln().is_empty());
    /// ```
    pub fn ln(self) -> Interval {
        let x = self.intersection(Interval::POSITIVE);
        if x.is_empty() || x.hi == 0.0 {
            return Interval::EMPTY;
        }
        let lo = if x.lo == 0.0 {
            f64::NEG_INFINITY
        } else if x.lo == 1.0 {
            0.0
        } else {
            pad_down(libm::log(x.lo), PAD_ULPS)
        };
        let hi = if x.hi == f64::INFINITY {
            f64::INFINITY
        } else if x.hi == 1.0 {
            0.0
        } else {
            pad_up(libm::log(x.hi), PAD_ULPS)
        };
        Interval::raw(lo, hi)
    }

    /// Sine, valid for **every** argument (≤ 3 ulps from tightest per bound), `[-1, 1]` for
    /// unbounded arguments or arguments wider than `2π`. Empty maps to empty.
    ///
    /// Large arguments (`1e15`, `1e300`) are handled tightly: libm reduces any argument exactly
    /// (Payne–Hanek), and extrema are detected from the signs of the derivative at the endpoints.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let s = Interval::new(0.0, 2.0).sin();
    /// assert_eq!(s.sup(), 1.0); // the maximum at π/2 is inside
    /// assert!(s.inf() <= 0.0 && s.inf() > -1e-300);
    /// let big = Interval::point(1e300).sin();
    /// assert!(big.wid() < 1e-15);
    /// ```
    pub fn sin(self) -> Interval {
        if self.is_empty() {
            return Interval::EMPTY;
        }
        if self.lo == 0.0 && self.hi == 0.0 {
            return Interval::ZERO;
        }
        // Extrema of sin at x = k·π/2 with k odd: +1 for k ≡ 1 (mod 4), −1 for k ≡ 3.
        trig(self, libm::sin, libm::cos, Interval::HALF_PI, |k| {
            match k.rem_euclid(4) {
                1 => Some(true),
                3 => Some(false),
                _ => None,
            }
        })
    }

    /// Cosine, valid for **every** argument (≤ 3 ulps from tightest per bound), `[-1, 1]` for
    /// unbounded arguments or arguments wider than `2π`. Empty maps to empty.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let c = Interval::new(-0.5, 0.5).cos();
    /// assert_eq!(c.sup(), 1.0);
    /// assert!(c.contains(0.5f64.cos()));
    /// assert_eq!(Interval::new(3.0, 3.5).cos().inf(), -1.0);
    /// ```
    pub fn cos(self) -> Interval {
        if self.is_empty() {
            return Interval::EMPTY;
        }
        if self.lo == 0.0 && self.hi == 0.0 {
            return Interval::point(1.0);
        }
        // Extrema of cos at x = k·π: +1 for k even, −1 for k odd.
        trig(
            self,
            libm::cos,
            |t| -libm::sin(t),
            Interval::PI,
            |k| Some(k.rem_euclid(2) == 0),
        )
    }

    /// Two-argument arctangent `atan2(y = self, x)` (IEEE 1788: values in `(−π, π]`, `π` on the
    /// negative x axis), valid (≤ 3 ulps from tightest per bound; exact `0` on the positive x
    /// axis). Empty if either operand is, or if both are `[0, 0]` (the origin is excluded from
    /// the domain). Signed zeros are the same point: `[-0, 0]` is `{0}`.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let a = Interval::new(1.0, 1.0).atan2(Interval::new(1.0, 1.0));
    /// assert!(a.contains(std::f64::consts::FRAC_PI_4));
    /// let on_cut = Interval::ZERO.atan2(Interval::new(-2.0, -1.0));
    /// assert_eq!(on_cut, Interval::PI);
    /// ```
    pub fn atan2(self, x: Interval) -> Interval {
        let y = self;
        if y.is_empty() || x.is_empty() {
            return Interval::EMPTY;
        }
        let (yl, yh, xl, xh) = (y.lo, y.hi, x.lo, x.hi);
        let pi = Interval::PI;
        let hp = Interval::HALF_PI;
        if xl > 0.0 {
            // Right half plane: increasing in y; decreasing in x for y > 0, increasing for y < 0.
            let lo = atan2_down(yl, if yl >= 0.0 { xh } else { xl });
            let hi = atan2_up(yh, if yh >= 0.0 { xl } else { xh });
            return Interval::raw(lo, hi);
        }
        if yl > 0.0 {
            // Upper half plane: decreasing in x; increasing in y for x > 0, decreasing for x < 0.
            let lo = atan2_down(if xh >= 0.0 { yl } else { yh }, xh).max(0.0);
            let hi = atan2_up(if xl >= 0.0 { yh } else { yl }, xl);
            return Interval::raw(lo, hi);
        }
        if yh < 0.0 {
            // Lower half plane: the mirror image of the upper one.
            let m = y.neg().atan2(x);
            return m.neg();
        }
        // Now 0 ∈ y and xl ≤ 0: the box meets the closed negative x axis or the origin.
        let full = Interval::raw(-pi.hi, pi.hi);
        if xh < 0.0 {
            return if yl < 0.0 {
                full
            } else if yh > 0.0 {
                Interval::raw(atan2_down(yh, xh), pi.hi)
            } else {
                pi
            };
        }
        if xl < 0.0 {
            // x straddles or touches 0 from below, xh ≥ 0.
            return if yl < 0.0 {
                full
            } else if xh > 0.0 {
                Interval::raw(0.0, pi.hi)
            } else if yh > 0.0 {
                Interval::raw(hp.lo, pi.hi)
            } else {
                pi
            };
        }
        // x = [0, xh].
        if xh == 0.0 {
            return match (yl < 0.0, yh > 0.0) {
                (true, true) => Interval::raw(-hp.hi, hp.hi),
                (false, true) => hp,
                (true, false) => hp.neg(),
                (false, false) => Interval::EMPTY,
            };
        }
        let lo = if yl < 0.0 { -hp.hi } else { 0.0 };
        let hi = if yh > 0.0 { hp.hi } else { 0.0 };
        Interval::raw(lo, hi)
    }
}

/// Shared body of `sin` and `cos` (`f`), with derivative `df`.
///
/// * Bounded `x` with `|x| ≤ 2²⁰`: `unit` encloses the spacing of the candidate extrema (π/2 for
///   sin, π for cos) and `extremum(k)` says whether the candidate `k·unit` is a maximum
///   (`Some(true)`), a minimum (`Some(false)`) or neither. Any integer `k` in the outward
///   enclosure of `x / unit` might be an extremum inside `x`, and is included.
/// * Larger `x`: `x` is cut into pieces narrower than 3 (< π), so each piece holds at most one
///   zero of the derivative (zeros are π apart) and it is there iff the derivative's sign
///   differs at the piece's ends. The signs come from libm, which is faithful: a faithful
///   result of a nonzero value has the same sign or is zero (a zero answer means "don't know",
///   and we return `[-1, 1]`; it never happens since `sin`, `cos` vanish at no nonzero double).
///   A sign change `+ → −` of the derivative is a maximum (`+1`), `− → +` a minimum (`−1`).
fn trig(
    x: Interval,
    f: fn(f64) -> f64,
    df: fn(f64) -> f64,
    unit: Interval,
    extremum: fn(i64) -> Option<bool>,
) -> Interval {
    let full = Interval::raw(-1.0, 1.0);
    if !x.is_bounded() || crate::directed::sub_up(x.hi, x.lo) >= 6.0 {
        // Width ≥ 6 (close to 2π ≈ 6.283): [-1, 1] loses at most a hair of tightness.
        return full;
    }
    // Endpoint values, padded; f(0) (sin 0 = 0, cos 0 = 1) is exact.
    let bounds = |t: f64| {
        let v = f(t);
        if t == 0.0 {
            (v, v)
        } else {
            (pad_down(v, PAD_ULPS), pad_up(v, PAD_ULPS))
        }
    };
    let (l1, h1) = bounds(x.lo);
    let (l2, h2) = bounds(x.hi);
    let mut lo = l1.min(l2);
    let mut hi = h1.max(h2);
    if x.mag() <= QUADRANT_LIMIT {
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
    } else {
        // Pieces of width < 3: one piece if narrow, else three.
        let w = x.hi - x.lo;
        let cuts: [f64; 4] = if crate::directed::sub_up(x.hi, x.lo) < 3.0 {
            [x.lo, x.hi, x.hi, x.hi]
        } else {
            let m1 = (x.lo + w / 3.0).clamp(x.lo, x.hi);
            let m2 = (x.lo + 2.0 * (w / 3.0)).clamp(m1, x.hi);
            [x.lo, m1, m2, x.hi]
        };
        let mut d_prev = df(cuts[0]);
        for i in 1..4 {
            if cuts[i] == cuts[i - 1] && i > 1 {
                continue;
            }
            if crate::directed::sub_up(cuts[i], cuts[i - 1]) >= 3.0 {
                return full;
            }
            let d = df(cuts[i]);
            if d_prev == 0.0 || d == 0.0 || d.is_nan() || d_prev.is_nan() {
                return full;
            }
            if d_prev > 0.0 && d < 0.0 {
                hi = 1.0;
            } else if d_prev < 0.0 && d > 0.0 {
                lo = -1.0;
            }
            // Interior cut points are sampled values of f too.
            if i < 3 && cuts[i] != x.hi {
                let (l, h) = bounds(cuts[i]);
                lo = lo.min(l);
                hi = hi.max(h);
            }
            d_prev = d;
        }
    }
    Interval::raw(lo.max(-1.0), hi.min(1.0))
}
