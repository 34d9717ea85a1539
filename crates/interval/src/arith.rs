//! Basic arithmetic: `+ − × ÷`, `sqr`, `sqrt`, `powi`, `abs`, `min`, `max`.
//!
//! Every bound is computed in round-to-nearest and then stepped one ulp outward (see the crate
//! doc); the rules for infinities follow IEEE 1788 (`0 × ∞ = 0` inside interval products).

use crate::{Interval, down, up};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// Product of two bounds with the interval convention `0 × ±∞ = 0`.
#[inline(always)]
fn bmul(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 { 0.0 } else { a * b }
}

/// `down` that keeps an exact zero (a product or quotient with a zero factor is exact).
#[inline(always)]
fn down0(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { down(x) }
}

/// `up` that keeps an exact zero.
#[inline(always)]
fn up0(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { up(x) }
}

// The named methods mirror IEEE 1788 (`add`, `mul`, …) and are what the operators call.
#[allow(clippy::should_implement_trait)]
impl Interval {
    /// `x + y`, valid (≤ 1 ulp from tightest per bound). Empty if either operand is.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let s = Interval::new(0.1, 0.2) + Interval::new(0.2, 0.3);
    /// assert!(s.contains(0.1 + 0.2) && s.inf() <= 0.3 && s.sup() >= 0.5);
    /// ```
    #[inline(always)]
    pub fn add(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        // lo + lo is never NaN: lower bounds are < +∞.
        Interval::raw(down(self.lo + y.lo), up(self.hi + y.hi))
    }

    /// `x − y`, valid. Empty if either operand is.
    #[inline(always)]
    pub fn sub(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(down(self.lo - y.hi), up(self.hi - y.lo))
    }

    /// `−x`, exact.
    #[inline(always)]
    pub fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }

    /// `x × y`, valid. Empty if either operand is.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let p = Interval::new(-1.0, 2.0) * Interval::new(3.0, 4.0);
    /// assert!(p.contains(-4.0) && p.contains(8.0));
    /// ```
    #[inline]
    pub fn mul(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        let (a, b, c, d) = (self.lo, self.hi, y.lo, y.hi);
        let p1 = bmul(a, c);
        let p2 = bmul(a, d);
        let p3 = bmul(b, c);
        let p4 = bmul(b, d);
        let lo = p1.min(p2).min(p3.min(p4));
        let hi = p1.max(p2).max(p3.max(p4));
        Interval::raw(down0(lo), up0(hi))
    }

    /// `x ÷ y`, valid: the hull of `{a / b : a ∈ x, b ∈ y, b ≠ 0}`. Empty if `y = [0, 0]`;
    /// entire if both contain zero; a half line when `y` touches zero at one end.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let q = Interval::new(1.0, 2.0) / Interval::new(0.0, 4.0);
    /// assert_eq!(q.sup(), f64::INFINITY);
    /// assert!(q.contains(0.25));
    /// ```
    pub fn div(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        let (a, b, c, d) = (self.lo, self.hi, y.lo, y.hi);
        let (lo, hi) = if c > 0.0 {
            if a >= 0.0 {
                (a / d, b / c)
            } else if b <= 0.0 {
                (a / c, b / d)
            } else {
                (a / c, b / c)
            }
        } else if d < 0.0 {
            if a >= 0.0 {
                (b / d, a / c)
            } else if b <= 0.0 {
                (b / c, a / d)
            } else {
                (b / d, a / d)
            }
        } else {
            // 0 ∈ y.
            if c == 0.0 && d == 0.0 {
                return Interval::EMPTY;
            }
            if a <= 0.0 && b >= 0.0 {
                return Interval::ENTIRE;
            }
            if c == 0.0 {
                // y = [0, d], d > 0
                if b < 0.0 {
                    (f64::NEG_INFINITY, b / d)
                } else {
                    (a / d, f64::INFINITY)
                }
            } else if d == 0.0 {
                // y = [c, 0], c < 0
                if b < 0.0 {
                    (b / c, f64::INFINITY)
                } else {
                    (f64::NEG_INFINITY, a / c)
                }
            } else {
                return Interval::ENTIRE;
            }
        };
        Interval::raw(down0(lo), up0(hi))
    }

    /// `1 / x`, valid.
    #[inline]
    pub fn recip(self) -> Interval {
        Interval::point(1.0).div(self)
    }

    /// `x²` (tighter than `x × x`: the result is never negative), valid.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert_eq!(Interval::new(-1.0, 2.0).sqr().inf(), 0.0);
    /// ```
    #[inline]
    pub fn sqr(self) -> Interval {
        if self.is_empty() {
            return Interval::EMPTY;
        }
        let (l, h) = (self.lo, self.hi);
        if l >= 0.0 {
            Interval::raw(down0(l * l).max(0.0), up0(h * h))
        } else if h <= 0.0 {
            Interval::raw(down0(h * h).max(0.0), up0(l * l))
        } else {
            Interval::raw(0.0, up((l * l).max(h * h)))
        }
    }

    /// `√x` over `x ∩ [0, +∞]`, valid. Empty if `x < 0`.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let r = Interval::new(-1.0, 4.0).sqrt();
    /// assert!(r.inf() == 0.0 && r.contains(2.0));
    /// ```
    #[inline]
    pub fn sqrt(self) -> Interval {
        let x = self.intersection(Interval::POSITIVE);
        if x.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(down0(x.lo.sqrt()).max(0.0), up0(x.hi.sqrt()))
    }

    /// `xⁿ` for an integer `n` (by interval squaring, so every step is outward rounded), valid.
    /// `x⁰ = [1, 1]` for non-empty `x`; negative `n` is `1 / x^|n|`.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let c = Interval::new(-2.0, 1.0).powi(3);
    /// assert!(c.contains(-8.0) && c.contains(1.0));
    /// assert_eq!(Interval::new(-2.0, 1.0).powi(2).inf(), 0.0);
    /// ```
    pub fn powi(self, n: i32) -> Interval {
        if self.is_empty() {
            return Interval::EMPTY;
        }
        if n == 0 {
            return Interval::point(1.0);
        }
        if n < 0 {
            return self.powi(n.unsigned_abs() as i32).recip();
        }
        let n = n as u32;
        if n.is_multiple_of(2) {
            pow_nonneg(self.abs(), n)
        } else if self.lo >= 0.0 {
            pow_nonneg(self, n)
        } else if self.hi <= 0.0 {
            pow_nonneg(self.neg(), n).neg()
        } else {
            let neg = pow_nonneg(Interval::raw(0.0, -self.lo), n);
            let pos = pow_nonneg(Interval::raw(0.0, self.hi), n);
            Interval::raw(-neg.hi, pos.hi)
        }
    }

    /// `|x|`, exact.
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

    /// Pointwise minimum `{min(a, b)}`, exact.
    #[inline]
    pub fn min(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(self.lo.min(y.lo), self.hi.min(y.hi))
    }

    /// Pointwise maximum `{max(a, b)}`, exact.
    #[inline]
    pub fn max(self, y: Interval) -> Interval {
        if self.is_empty() || y.is_empty() {
            return Interval::EMPTY;
        }
        Interval::raw(self.lo.max(y.lo), self.hi.max(y.hi))
    }
}

/// `xⁿ` for `x ⊆ [0, +∞]`, `n ≥ 1`, by binary exponentiation on outward-rounded products.
fn pow_nonneg(x: Interval, mut n: u32) -> Interval {
    let mut base = x;
    let mut acc = Interval::point(1.0);
    while n > 0 {
        if n & 1 == 1 {
            acc = acc.mul(base);
        }
        n >>= 1;
        if n > 0 {
            base = base.sqr();
        }
    }
    acc.intersection(Interval::POSITIVE)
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
