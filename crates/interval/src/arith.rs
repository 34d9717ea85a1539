//! Basic arithmetic: `+ − × ÷`, `sqr`, `sqrt`, `powi`, `abs`, `min`, `max`.
//!
//! Every bound is computed with the directed roundings of [`crate::directed`] (`add_down`,
//! `mul_up`, …): with a hardware FMA they are exact, so `+ − × ÷ sqr sqrt` return the tightest
//! `f64` enclosure (IEEE 1788's set-based flavor); elsewhere each inexact bound is stepped one
//! ulp outward (at most one ulp from tightest; two for results of magnitude in
//! `[2⁻¹⁰²², 2⁻¹⁰²⁰]`, see [`crate::directed`]). The rules for infinities follow
//! IEEE 1788: inside interval products `0 × ∞ = 0`, and division returns the hull of
//! `{a / b : a ∈ x, b ∈ y, b ≠ 0}`.

use crate::Interval;
use crate::directed::{EXACT_ROUNDING, fmax, fmin, mul_down, mul_up, pred_b, succ_b};
use crate::rounding::{Portable, Rounding};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

const NEG_INF: f64 = f64::NEG_INFINITY;
const POS_INF: f64 = f64::INFINITY;

/// Sign class of a non-empty interval: `[0, 0]` counts as non-negative.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Class {
    /// `lo ≥ 0`
    Pos,
    /// `hi ≤ 0`, `lo < 0`
    Neg,
    /// `lo < 0 < hi`
    Mixed,
}

/// Product with the interval convention `0 × ±∞ = 0`.
#[inline(always)]
fn bmul(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 { 0.0 } else { a * b }
}

#[inline(always)]
fn class(x: Interval) -> Class {
    if x.lo >= 0.0 {
        Class::Pos
    } else if x.hi <= 0.0 {
        Class::Neg
    } else {
        Class::Mixed
    }
}

// The named methods mirror IEEE 1788 (`add`, `mul`, …) and are what the operators call.
#[allow(clippy::should_implement_trait)]
impl Interval {
    /// `x + y`, tightest with a hardware FMA, else ≤ 1 ulp per bound. Empty if either operand is.
    ///
    /// Domain: all of `ℝ̄ × ℝ̄`; `[−∞, a] + [b, +∞]` is the entire line.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let s = Interval::new(0.1, 0.2) + Interval::new(0.2, 0.3);
    /// assert!(s.contains(0.1 + 0.2) && s.inf() <= 0.3 && s.sup() >= 0.5);
    /// assert!((Interval::new(1.0, 2.0) + Interval::new(3.0, 4.0)).is_within_ulp_of(Interval::new(4.0, 6.0))); // tightest with FMA
    /// ```
    #[inline(always)]
    pub fn add(self, y: Interval) -> Interval {
        add_with(Portable, self, y)
    }

    /// `x − y`, tightest with a hardware FMA, else ≤ 1 ulp per bound. Empty if either operand is.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let d = Interval::new(1.0, 2.0) - Interval::new(0.5, 1.0);
    /// assert!((d).is_within_ulp_of(Interval::new(0.0, 1.5))); // tightest with FMA
    /// ```
    #[inline(always)]
    pub fn sub(self, y: Interval) -> Interval {
        sub_with(Portable, self, y)
    }

    /// `−x`, exact. Empty stays empty.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert_eq!(-Interval::new(1.0, 2.0), Interval::new(-2.0, -1.0));
    /// ```
    #[inline(always)]
    pub fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }

    /// `x × y`, tightest with a hardware FMA, else ≤ 1 ulp per bound, with `0 × ∞ = 0` (so `[0, 0] × [−∞, +∞] = [0, 0]`). Empty if
    /// either operand is.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let p = Interval::new(-1.0, 2.0) * Interval::new(3.0, 4.0);
    /// assert!((p).is_within_ulp_of(Interval::new(-4.0, 8.0))); // tightest with FMA
    /// assert_eq!(Interval::ZERO * Interval::ENTIRE, Interval::ZERO);
    /// ```
    #[inline(always)]
    pub fn mul(self, y: Interval) -> Interval {
        let (a, b, c, d) = (self.lo, self.hi, y.lo, y.hi);
        if !EXACT_ROUNDING {
            // Fast path: four finite bounds (so both operands are non-empty: an empty interval
            // has infinite bounds) give four finite or overflowing products, never NaN, and
            // `0 × finite = 0` needs no special case.
            let m = fmax(fmax(a.abs(), b.abs()), fmax(c.abs(), d.abs()));
            if m < POS_INF {
                return mul_stepped(a, b, c, d, a * c, a * d, b * c, b * d);
            }
        }
        if !EXACT_ROUNDING {
            if self.is_empty() || y.is_empty() {
                return Interval::EMPTY;
            }
            // Four products, branch-free but for the `0 × ∞ = 0` convention. Each is within half
            // an ulp of the exact product, so stepping the min down and the max up encloses them
            // all.
            let (p1, p2, p3, p4) = (bmul(a, c), bmul(a, d), bmul(b, c), bmul(b, d));
            return mul_stepped(a, b, c, d, p1, p2, p3, p4);
        }
        mul_with(Portable, self, y)
    }

    /// `x ÷ y`, tightest with a hardware FMA, else ≤ 1 ulp per bound: the hull of `{a / b : a ∈ x, b ∈ y, b ≠ 0}`.
    ///
    /// Empty if either operand is empty or `y = [0, 0]`; `[0, 0] ÷ y = [0, 0]` otherwise; a
    /// half line when `y` touches zero at one end; the entire line when `y` contains zero in its
    /// interior (or both contain zero) and `x ≠ [0, 0]`.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let q = Interval::new(1.0, 2.0) / Interval::new(0.0, 4.0);
    /// assert!((q).is_within_ulp_of(Interval::new(0.25, f64::INFINITY))); // tightest with FMA
    /// assert_eq!(Interval::new(-1.0, 2.0) / Interval::new(-1.0, 1.0), Interval::ENTIRE);
    /// assert_eq!(Interval::ZERO / Interval::new(-1.0, 1.0), Interval::ZERO);
    /// assert!((Interval::new(1.0, 2.0) / Interval::ZERO).is_empty());
    /// ```
    #[inline(always)]
    pub fn div(self, y: Interval) -> Interval {
        div_with(Portable, self, y)
    }

    /// `1 / x`, tightest (same rules as [`Interval::div`]).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!((Interval::new(2.0, 4.0).recip()).is_within_ulp_of(Interval::new(0.25, 0.5))); // tightest with FMA
    /// assert!((Interval::new(0.0, 2.0).recip()).is_within_ulp_of(Interval::new(0.5, f64::INFINITY))); // tightest with FMA
    /// ```
    #[inline]
    pub fn recip(self) -> Interval {
        Interval::point(1.0).div(self)
    }

    /// `x²` (tighter than `x × x`: the result is never negative), tightest with a hardware FMA, else ≤ 1 ulp per bound.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!((Interval::new(-1.0, 2.0).sqr()).is_within_ulp_of(Interval::new(0.0, 4.0))); // tightest with FMA
    /// ```
    #[inline]
    pub fn sqr(self) -> Interval {
        sqr_with(Portable, self)
    }

    /// `√x` over `x ∩ [0, +∞]`, tightest with a hardware FMA, else ≤ 1 ulp per bound. Empty if `x < 0` (no real square root).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let r = Interval::new(-1.0, 4.0).sqrt();
    /// assert!((r).is_within_ulp_of(Interval::new(0.0, 2.0))); // tightest with FMA
    /// assert!(Interval::new(-2.0, -1.0).sqrt().is_empty());
    /// ```
    #[inline]
    pub fn sqrt(self) -> Interval {
        sqrt_with(Portable, self)
    }

    /// `xⁿ` for an integer `n` (IEEE 1788 `pown`), valid: each bound is a product of `≤ 2·log₂|n|`
    /// directed-rounded multiplications, so it is within that many ulps of the tightest (exact
    /// for `n ∈ {0, ±1}`, tightest for `n = 2`). `x⁰ = [1, 1]` for non-empty `x`; negative `n`
    /// is `1 / x^|n|` (so `[0, 0]⁻¹` is empty). Empty input gives empty.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let c = Interval::new(-2.0, 1.0).powi(3);
    /// // Within 2·log₂3 ≈ 3 ulps of the tightest [-8, 1]:
    /// assert!(c.is_superset(Interval::new(-8.0, 1.0)) && c.inf() > -8.00001 && c.sup() < 1.00001);
    /// assert_eq!(Interval::new(-2.0, 1.0).powi(2).inf(), 0.0);
    /// let r = Interval::new(-1.0, 1.0).powi(-2);
    /// assert!(r.is_superset(Interval::new(1.0, f64::INFINITY)) && r.inf() > 0.99999);
    /// ```
    pub fn powi(self, n: i32) -> Interval {
        if self.is_empty() {
            return Interval::EMPTY;
        }
        match n {
            0 => return Interval::point(1.0),
            1 => return self,
            2 => return self.sqr(),
            -1 => return self.recip(),
            _ => {}
        }
        let m = n.unsigned_abs();
        let p = pow_pos(self, m);
        if n >= 0 {
            return p;
        }
        // x⁻ᵐ two ways, both valid: 1 / xᵐ, and (1 / x)ᵐ (better near the overflow and
        // underflow thresholds, e.g. `MAX⁻²`); the intersection is valid and tighter.
        let a = p.recip();
        let r = self.recip();
        if r == Interval::ENTIRE || r.is_empty() {
            return a;
        }
        let b = pow_pos(r, m);
        let c = a.intersection(b);
        if c.is_empty() { a } else { c }
    }

    /// `|x|`, exact. Empty stays empty.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert_eq!(Interval::new(-3.0, 2.0).abs(), Interval::new(0.0, 3.0));
    /// ```
    #[inline]
    pub fn abs(self) -> Interval {
        if self.is_empty() {
            Interval::EMPTY
        } else if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            self.neg()
        } else {
            Interval::raw(0.0, (-self.lo).max(self.hi))
        }
    }

    /// Pointwise minimum `{min(a, b)}`, exact. Empty if either operand is.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let m = Interval::new(0.0, 3.0).min(Interval::new(1.0, 2.0));
    /// assert_eq!(m, Interval::new(0.0, 2.0));
    /// ```
    #[inline]
    pub fn min(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(self.lo.min(y.lo), self.hi.min(y.hi))
    }

    /// Pointwise maximum `{max(a, b)}`, exact. Empty if either operand is.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let m = Interval::new(0.0, 3.0).max(Interval::new(1.0, 2.0));
    /// assert_eq!(m, Interval::new(1.0, 3.0));
    /// ```
    #[inline]
    pub fn max(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(self.lo.max(y.lo), self.hi.max(y.hi))
    }

    /// `self × [−1, −1]` if `neg`, else `self × [1, 1]`: bit for bit what [`Interval::mul`]
    /// returns (in either operand order), without its case analysis. Products by a unit are
    /// exact, but `mul` still rounds them as it rounds any product (one ulp outward without an
    /// FMA; tiny bounds stepped with one), so the same roundings are applied here.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let x = Interval::new(-1.0, 2.0);
    /// assert_eq!(x.mul_sign(true), x * Interval::point(-1.0));
    /// assert_eq!(x.mul_sign(false), Interval::point(1.0) * x);
    /// ```
    #[inline(always)]
    pub fn mul_sign(self, neg: bool) -> Interval {
        if self.is_empty() {
            return Interval::EMPTY;
        }
        let (p, q) = if neg {
            (-self.hi, -self.lo)
        } else {
            (self.lo, self.hi)
        };
        if !EXACT_ROUNDING {
            // `mul_stepped` on the exact products: a nonzero bound steps, a zero one stays (a
            // nonzero times ±1 cannot underflow to zero).
            return Interval {
                lo: if p == 0.0 { 0.0 } else { pred_b(p) },
                hi: if q == 0.0 { 0.0 } else { succ_b(q) },
            };
        }
        // The class table of `mul` picks these bound products for a unit of either sign.
        let s = if neg { -1.0 } else { 1.0 };
        let (a, b) = if neg {
            (self.hi, self.lo)
        } else {
            (self.lo, self.hi)
        };
        Interval::raw(mul_down(a, s), mul_up(b, s))
    }
}

// The algorithms of `+ − × ÷ sqr sqrt`, generic over the rounding back-end (see
// `crate::rounding`); the `Interval` methods are these on `Portable` (with its faster
// products and quotients where the steps are in floating point).

#[inline(always)]
pub(crate) fn add_with<R: Rounding>(r: R, x: Interval, y: Interval) -> Interval {
    // No emptiness test needed: an empty operand ([+∞, −∞]) makes the lower bound +∞ or NaN
    // and the upper −∞ or NaN, which `raw` maps to the empty set. For non-empty operands
    // lo + lo is never NaN: lower bounds are < +∞ (and upper bounds > −∞).
    Interval::raw(r.add_down(x.lo, y.lo), r.add_up(x.hi, y.hi))
}

#[inline(always)]
pub(crate) fn sub_with<R: Rounding>(r: R, x: Interval, y: Interval) -> Interval {
    // Empty operands fall out of `raw` as in `add_with`.
    Interval::raw(r.sub_down(x.lo, y.hi), r.sub_up(x.hi, y.lo))
}

/// The product by sign classes: one directed product per bound (two for mixed × mixed).
#[inline(always)]
pub(crate) fn mul_with<R: Rounding>(r: R, x: Interval, y: Interval) -> Interval {
    if x.is_empty() || y.is_empty() {
        return Interval::EMPTY;
    }
    let (a, b, c, d) = (x.lo, x.hi, y.lo, y.hi);
    let (lo, hi) = match (class(x), class(y)) {
        (Class::Pos, Class::Pos) => (r.mul_down(a, c), r.mul_up(b, d)),
        (Class::Pos, Class::Neg) => (r.mul_down(b, c), r.mul_up(a, d)),
        (Class::Pos, Class::Mixed) => (r.mul_down(b, c), r.mul_up(b, d)),
        (Class::Neg, Class::Pos) => (r.mul_down(a, d), r.mul_up(b, c)),
        (Class::Neg, Class::Neg) => (r.mul_down(b, d), r.mul_up(a, c)),
        (Class::Neg, Class::Mixed) => (r.mul_down(a, d), r.mul_up(a, c)),
        (Class::Mixed, Class::Pos) => (r.mul_down(a, d), r.mul_up(b, d)),
        (Class::Mixed, Class::Neg) => (r.mul_down(b, c), r.mul_up(a, c)),
        (Class::Mixed, Class::Mixed) => (
            r.mul_down(a, d).min(r.mul_down(b, c)),
            r.mul_up(a, c).max(r.mul_up(b, d)),
        ),
    };
    Interval::raw(lo, hi)
}

#[inline(always)]
pub(crate) fn div_with<R: Rounding>(r: R, x: Interval, y: Interval) -> Interval {
    // Fast path: finite bounds (hence non-empty operands) and a divisor of constant sign. For
    // y > 0 the quotient is increasing in the dividend and monotone in the divisor with the
    // dividend's sign, so the lower bound is `a / (a ≥ 0 ? d : c)` and the upper
    // `b / (b ≥ 0 ? c : d)`; y < 0 is `(−x) / (−y)`. A zero dividend bound gives an exact zero.
    let (a, b, c, d) = (x.lo, x.hi, y.lo, y.hi);
    let m = fmax(fmax(a.abs(), b.abs()), fmax(c.abs(), d.abs()));
    if m < POS_INF && (c > 0.0 || d < 0.0) {
        let (a, b, c, d) = if c > 0.0 {
            (a, b, c, d)
        } else {
            (-b, -a, -d, -c)
        };
        let lo = if a == 0.0 {
            0.0
        } else {
            r.div_down(a, if a >= 0.0 { d } else { c })
        };
        let hi = if b == 0.0 {
            0.0
        } else {
            r.div_up(b, if b >= 0.0 { c } else { d })
        };
        return Interval { lo, hi };
    }
    div_general(r, x, y)
}

/// [`Interval::div`] for all cases.
#[inline(never)]
fn div_general<R: Rounding>(r: R, x: Interval, y: Interval) -> Interval {
    if x.is_empty() || y.is_empty() || (y.lo == 0.0 && y.hi == 0.0) {
        return Interval::EMPTY;
    }
    let (a, b, c, d) = (x.lo, x.hi, y.lo, y.hi);
    if a == 0.0 && b == 0.0 {
        return Interval::ZERO;
    }
    let (lo, hi) = if c > 0.0 {
        match class(x) {
            Class::Pos => (r.div_down(a, d), r.div_up(b, c)),
            Class::Neg => (r.div_down(a, c), r.div_up(b, d)),
            Class::Mixed => (r.div_down(a, c), r.div_up(b, c)),
        }
    } else if d < 0.0 {
        match class(x) {
            Class::Pos => (r.div_down(b, d), r.div_up(a, c)),
            Class::Neg => (r.div_down(b, c), r.div_up(a, d)),
            Class::Mixed => (r.div_down(b, d), r.div_up(a, d)),
        }
    } else if c == 0.0 {
        // y = [0, d], d > 0.
        if b < 0.0 {
            (NEG_INF, r.div_up(b, d))
        } else if b == 0.0 {
            (NEG_INF, 0.0)
        } else if a > 0.0 {
            (r.div_down(a, d), POS_INF)
        } else if a == 0.0 {
            (0.0, POS_INF)
        } else {
            return Interval::ENTIRE;
        }
    } else if d == 0.0 {
        // y = [c, 0], c < 0.
        if b < 0.0 {
            (r.div_down(b, c), POS_INF)
        } else if b == 0.0 {
            (0.0, POS_INF)
        } else if a > 0.0 {
            (NEG_INF, r.div_up(a, c))
        } else if a == 0.0 {
            (NEG_INF, 0.0)
        } else {
            return Interval::ENTIRE;
        }
    } else {
        // c < 0 < d and x ≠ [0, 0].
        return Interval::ENTIRE;
    };
    Interval::raw(lo, hi)
}

#[inline(always)]
pub(crate) fn sqr_with<R: Rounding>(r: R, x: Interval) -> Interval {
    if x.is_empty() {
        return Interval::EMPTY;
    }
    let (l, h) = (x.lo, x.hi);
    // No NaN here (non-empty bounds; a product of a nonzero by itself), so the cheap
    // min/max apply; `max(0)` repairs a lower bound stepped below an underflowed zero.
    if l >= 0.0 {
        Interval::raw(r.sqr_down0(l), r.sqr_up(h))
    } else if h <= 0.0 {
        Interval::raw(r.sqr_down0(h), r.sqr_up(l))
    } else {
        let m = fmax(-l, h);
        Interval::raw(0.0, r.sqr_up(m))
    }
}

#[inline(always)]
pub(crate) fn sqrt_with<R: Rounding>(r: R, x: Interval) -> Interval {
    let x = x.intersection(Interval::POSITIVE);
    if x.is_empty() {
        return Interval::EMPTY;
    }
    // `x.lo ≥ 0` (not NaN, not −0: `intersection` returns `+0` for `−0`), so its root
    // rounded down is `≥ 0` on every back-end: no clamp needed.
    Interval::raw(r.sqrt_down(x.lo), r.sqrt_up(x.hi))
}

/// The non-FMA product `[a, b] × [c, d]` from its four bound products (computed with the
/// `0 × ∞ = 0` convention, none NaN): each is within half an ulp of the exact product, so
/// stepping the min down and the max up encloses them all; a zero bound is kept exact unless
/// some nonzero product underflowed to zero.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn mul_stepped(a: f64, b: f64, c: f64, d: f64, p1: f64, p2: f64, p3: f64, p4: f64) -> Interval {
    let lo = fmin(fmin(p1, p2), fmin(p3, p4));
    let hi = fmax(fmax(p1, p2), fmax(p3, p4));
    if lo != 0.0 && hi != 0.0 {
        return Interval {
            lo: pred_b(lo),
            hi: succ_b(hi),
        };
    }
    mul_zero_bound(a, b, c, d, p1, p2, p3, p4, lo, hi)
}

/// Slow part of [`mul_stepped`]: a bound is zero.
#[allow(clippy::too_many_arguments)]
#[cold]
#[inline(never)]
fn mul_zero_bound(
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    p1: f64,
    p2: f64,
    p3: f64,
    p4: f64,
    lo: f64,
    hi: f64,
) -> Interval {
    let uf = |p: f64, u: f64, v: f64| p == 0.0 && u != 0.0 && v != 0.0;
    let underflow = uf(p1, a, c) || uf(p2, a, d) || uf(p3, b, c) || uf(p4, b, d);
    let step_lo = lo != 0.0 || underflow;
    let step_hi = hi != 0.0 || underflow;
    Interval {
        lo: if step_lo { pred_b(lo) } else { 0.0 },
        hi: if step_hi { succ_b(hi) } else { 0.0 },
    }
}

/// `xᵐ` for `m ≥ 1` and non-empty `x`, bounds by directed-rounded binary exponentiation.
fn pow_pos(x: Interval, m: u32) -> Interval {
    if m.is_multiple_of(2) {
        let a = x.abs();
        Interval::raw(pow_down(a.lo, m), pow_up(a.hi, m))
    } else {
        // Odd power: increasing, with (−t)ᵐ = −tᵐ.
        let lo = if x.lo >= 0.0 {
            pow_down(x.lo, m)
        } else {
            -pow_up(-x.lo, m)
        };
        let hi = if x.hi >= 0.0 {
            pow_up(x.hi, m)
        } else {
            -pow_down(-x.hi, m)
        };
        Interval::raw(lo, hi)
    }
}

/// `tⁿ` rounded down, for `t ≥ 0` (or `+∞`), `n ≥ 1`: binary exponentiation where every product
/// of non-negative lower bounds is rounded down (monotonicity keeps the bound valid).
pub(crate) fn pow_down(t: f64, mut n: u32) -> f64 {
    let mut base = t;
    let mut acc = 1.0;
    while n > 0 {
        if n & 1 == 1 {
            acc = mul_down(acc, base).max(0.0);
        }
        n >>= 1;
        if n > 0 {
            base = mul_down(base, base).max(0.0);
        }
    }
    acc
}

/// `tⁿ` rounded up, for `t ≥ 0` (or `+∞`), `n ≥ 1`.
pub(crate) fn pow_up(t: f64, mut n: u32) -> f64 {
    let mut base = t;
    let mut acc = 1.0;
    while n > 0 {
        if n & 1 == 1 {
            acc = mul_up(acc, base);
        }
        n >>= 1;
        if n > 0 {
            base = mul_up(base, base);
        }
    }
    acc
}

macro_rules! binop {
    ($tr:ident, $m:ident, $atr:ident, $am:ident, $f:ident) => {
        impl $tr for Interval {
            type Output = Interval;
            #[inline(always)]
            fn $m(self, rhs: Interval) -> Interval {
                Interval::$f(self, rhs)
            }
        }
        impl $tr<f64> for Interval {
            type Output = Interval;
            #[inline(always)]
            fn $m(self, rhs: f64) -> Interval {
                Interval::$f(self, Interval::point(rhs))
            }
        }
        impl $tr<Interval> for f64 {
            type Output = Interval;
            #[inline(always)]
            fn $m(self, rhs: Interval) -> Interval {
                Interval::$f(Interval::point(self), rhs)
            }
        }
        impl $atr for Interval {
            #[inline(always)]
            fn $am(&mut self, rhs: Interval) {
                *self = Interval::$f(*self, rhs);
            }
        }
    };
}

binop!(Add, add, AddAssign, add_assign, add);
binop!(Sub, sub, SubAssign, sub_assign, sub);
binop!(Mul, mul, MulAssign, mul_assign, mul);
binop!(Div, div, DivAssign, div_assign, div);

impl Neg for Interval {
    type Output = Interval;
    #[inline(always)]
    fn neg(self) -> Interval {
        Interval::neg(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `mul_sign` is `mul` by `[±1, ±1]`, bit for bit, in both operand orders.
    #[test]
    fn mul_sign_is_mul_by_a_unit() {
        let mut xs = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            -3.5e300,
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::from_bits(1),
            -f64::from_bits(1),
            1e-300,
            -1e-300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut next = crate::test_rng::xorshift(0x2545_F491_4F6C_DD1D);
        for _ in 0..2000 {
            xs.push(f64::from_bits(next()));
        }
        xs.retain(|x| !x.is_nan());
        let bits = |i: Interval| (i.lo.to_bits(), i.hi.to_bits());
        let check = |x: Interval| {
            for (neg, u) in [(false, Interval::point(1.0)), (true, Interval::point(-1.0))] {
                let m = x.mul_sign(neg);
                assert_eq!(bits(m), bits(x * u), "{x:?} {neg}");
                assert_eq!(bits(m), bits(u * x), "{x:?} {neg}");
            }
        };
        check(Interval::EMPTY);
        for w in xs.windows(2) {
            check(Interval::new(w[0].min(w[1]), w[0].max(w[1])));
            check(Interval::new(w[0], w[0]));
            check(Interval::new(-w[0].abs(), w[1].abs()));
        }
    }
}
