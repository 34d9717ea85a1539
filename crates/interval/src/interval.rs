//! The [`Interval`] type: constructors, set operations and numeric queries.

use crate::directed::{fmax, fmin};
use std::fmt;

/// A closed interval `[inf, sup]` of extended reals with `f64` bounds, or the empty set.
///
/// Invariant: either `inf <= sup` (neither NaN, `inf < +∞`, `sup > −∞`), or the interval is
/// empty and stored as `[+∞, −∞]`. `Copy`, 16 bytes.
#[derive(Clone, Copy, PartialEq)]
pub struct Interval {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
}

impl Interval {
    /// The empty set.
    pub const EMPTY: Interval = Interval {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };
    /// The whole real line `[−∞, +∞]`.
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };
    /// `[0, 0]`.
    pub const ZERO: Interval = Interval { lo: 0.0, hi: 0.0 };
    /// `[0, +∞]`.
    pub const POSITIVE: Interval = Interval {
        lo: 0.0,
        hi: f64::INFINITY,
    };
    /// An enclosure of π: `[3.141592653589793, 3.1415926535897936]`.
    pub const PI: Interval = Interval {
        lo: std::f64::consts::PI,
        hi: 3.141_592_653_589_793_6,
    };
    /// An enclosure of π/2.
    pub const HALF_PI: Interval = Interval {
        lo: std::f64::consts::FRAC_PI_2,
        hi: 1.570_796_326_794_896_8,
    };

    /// `[lo, hi]`. Returns [`Interval::EMPTY`] if `lo > hi`, if either bound is NaN, or if the
    /// interval would contain no real (`[+∞, +∞]`, `[−∞, −∞]`).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::new(1.0, 2.0).wid() >= 1.0);
    /// assert!(Interval::new(2.0, 1.0).is_empty());
    /// assert!(Interval::new(f64::NAN, 1.0).is_empty());
    /// ```
    #[inline]
    pub fn new(lo: f64, hi: f64) -> Self {
        if lo <= hi && lo != f64::INFINITY && hi != f64::NEG_INFINITY {
            Interval { lo, hi }
        } else {
            Self::EMPTY
        }
    }

    /// `[x, x]` (empty if `x` is NaN or infinite).
    #[inline]
    pub fn point(x: f64) -> Self {
        Self::new(x, x)
    }

    /// `[x − r, x + r]`, rounded outward (`r ≥ 0`).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let i = Interval::centered(0.1, 0.05);
    /// assert!(i.contains(0.05) && i.contains(0.15));
    /// ```
    pub fn centered(x: f64, r: f64) -> Self {
        Self::new(
            crate::directed::sub_down(x, r),
            crate::directed::add_up(x, r),
        )
    }

    /// Builds an interval from bounds that are already known to satisfy the invariant or to be
    /// "crossed" (then empty). Internal fast path after outward rounding.
    #[inline(always)]
    pub(crate) fn raw(lo: f64, hi: f64) -> Self {
        if lo <= hi {
            Interval { lo, hi }
        } else {
            // Out of line and cold, so that this stays a predictable branch: as a select the
            // compiler spent a dozen vector instructions on every call.
            Self::empty_cold()
        }
    }

    #[cold]
    #[inline(never)]
    fn empty_cold() -> Self {
        Self::EMPTY
    }

    /// Lower bound (`+∞` for the empty set).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert_eq!(Interval::new(1.0, 2.0).inf(), 1.0);
    /// assert_eq!(Interval::EMPTY.inf(), f64::INFINITY);
    /// ```
    #[inline(always)]
    pub fn inf(self) -> f64 {
        self.lo
    }

    /// Upper bound (`−∞` for the empty set).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert_eq!(Interval::new(1.0, 2.0).sup(), 2.0);
    /// ```
    #[inline(always)]
    pub fn sup(self) -> f64 {
        self.hi
    }

    /// True for the empty set.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::EMPTY.is_empty() && !Interval::ZERO.is_empty());
    /// ```
    #[inline(always)]
    pub fn is_empty(self) -> bool {
        self.lo > self.hi
    }

    /// True if both bounds are finite (false for the empty set).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::ZERO.is_bounded() && !Interval::POSITIVE.is_bounded());
    /// ```
    #[inline]
    pub fn is_bounded(self) -> bool {
        !self.is_empty() && self.lo.is_finite() && self.hi.is_finite()
    }

    /// Width `sup − inf`, rounded up; 0 for the empty set (IEEE 1788 says NaN: setloc prefers a
    /// number that orders sensibly in bisection heuristics).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::new(1.0, 3.5).wid() >= 2.5); // rounded up
    /// assert_eq!(Interval::EMPTY.wid(), 0.0);
    /// ```
    #[inline]
    pub fn wid(self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            crate::directed::sub_up(self.hi, self.lo)
        }
    }

    /// Radius: half the width, rounded up so that `[mid − rad, mid + rad]` encloses `self`.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let x = Interval::new(0.0, 1.0);
    /// assert!(Interval::centered(x.mid(), x.rad()).is_superset(x));
    /// ```
    #[inline]
    pub fn rad(self) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        let m = self.mid();
        crate::directed::sub_up(m, self.lo).max(crate::directed::sub_up(self.hi, m))
    }

    /// A midpoint inside the interval (NaN for the empty set). Finite for unbounded intervals:
    /// `0` for the entire line, `±f64::MAX` for half lines.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert_eq!(Interval::new(1.0, 2.0).mid(), 1.5);
    /// assert_eq!(Interval::ENTIRE.mid(), 0.0);
    /// assert!(Interval::EMPTY.mid().is_nan());
    /// ```
    #[inline]
    pub fn mid(self) -> f64 {
        if self.is_empty() {
            return f64::NAN;
        }
        match (self.lo == f64::NEG_INFINITY, self.hi == f64::INFINITY) {
            (true, true) => 0.0,
            (true, false) => f64::MIN,
            (false, true) => f64::MAX,
            (false, false) => {
                let s = self.lo + self.hi;
                // (lo + hi)·½ is the correctly rounded midpoint when the sum does not overflow
                // (an inexact sum is far from the subnormal range, so halving is exact);
                // otherwise halving first avoids the overflow. Monotone, hence inside.
                let m = if s.is_finite() {
                    0.5 * s
                } else {
                    0.5 * self.lo + 0.5 * self.hi
                };
                m.clamp(self.lo, self.hi)
            }
        }
    }

    /// Magnitude `max |x|` (NaN for the empty set).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert_eq!(Interval::new(-3.0, 2.0).mag(), 3.0);
    /// ```
    #[inline]
    pub fn mag(self) -> f64 {
        if self.is_empty() {
            f64::NAN
        } else {
            self.lo.abs().max(self.hi.abs())
        }
    }

    /// Mignitude `min |x|` (NaN for the empty set).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert_eq!(Interval::new(-3.0, 2.0).mig(), 0.0);
    /// assert_eq!(Interval::new(2.0, 3.0).mig(), 2.0);
    /// ```
    #[inline]
    pub fn mig(self) -> f64 {
        if self.is_empty() {
            f64::NAN
        } else if self.lo > 0.0 {
            self.lo
        } else if self.hi < 0.0 {
            -self.hi
        } else {
            0.0
        }
    }

    /// True if `x ∈ self`.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::new(1.0, 2.0).contains(2.0) && !Interval::ENTIRE.contains(f64::NAN));
    /// ```
    #[inline(always)]
    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// True if `self ⊆ other` (the empty set is a subset of everything).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::EMPTY.is_subset(Interval::ZERO) && Interval::ZERO.is_subset(Interval::POSITIVE));
    /// ```
    #[inline]
    pub fn is_subset(self, other: Interval) -> bool {
        self.is_empty() || (other.lo <= self.lo && self.hi <= other.hi)
    }

    /// True if `self` contains `tightest` and each bound lies at most one ulp outside it: the
    /// accuracy of `+ − × ÷ √` without a hardware FMA (see `EXACT_ROUNDING` in `directed.rs`;
    /// except for bounds of magnitude in `[2⁻¹⁰²², 2⁻¹⁰²⁰]`, which may lie two ulps outside).
    /// Handy in tests that state the tightest result.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let s = Interval::new(1.0, 2.0) + Interval::new(3.0, 4.0);
    /// assert!(s.is_within_ulp_of(Interval::new(4.0, 6.0)));
    /// assert!(!Interval::new(3.9, 6.0).is_within_ulp_of(Interval::new(4.0, 6.0)));
    /// ```
    pub fn is_within_ulp_of(self, tightest: Interval) -> bool {
        self.is_superset(tightest)
            && (tightest.is_empty()
                || (self.lo >= crate::directed::down(tightest.lo)
                    && self.hi <= crate::directed::up(tightest.hi)))
    }

    /// True if `other ⊆ self`.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::ENTIRE.is_superset(Interval::PI));
    /// ```
    #[inline]
    pub fn is_superset(self, other: Interval) -> bool {
        other.is_subset(self)
    }

    /// True if `self` lies in the interior of `other` (IEEE 1788 `interior`).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::new(1.0, 2.0).is_interior(Interval::new(0.0, 3.0)));
    /// assert!(!Interval::new(0.0, 2.0).is_interior(Interval::new(0.0, 3.0)));
    /// ```
    #[inline]
    pub fn is_interior(self, other: Interval) -> bool {
        self.is_empty()
            || ((other.lo < self.lo || other.lo == f64::NEG_INFINITY)
                && (self.hi < other.hi || other.hi == f64::INFINITY))
    }

    /// True if the two intervals share no point.
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert!(Interval::new(0.0, 1.0).is_disjoint(Interval::new(1.5, 2.0)));
    /// assert!(!Interval::new(0.0, 1.0).is_disjoint(Interval::new(1.0, 2.0)));
    /// ```
    #[inline]
    pub fn is_disjoint(self, other: Interval) -> bool {
        self.is_empty() || other.is_empty() || self.hi < other.lo || other.hi < self.lo
    }

    /// Intersection `self ∩ other` (exact).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert_eq!(Interval::new(0.0, 2.0) & Interval::new(1.0, 3.0), Interval::new(1.0, 2.0));
    /// assert!((Interval::new(0.0, 1.0) & Interval::new(2.0, 3.0)).is_empty());
    /// ```
    #[inline(always)]
    pub fn intersection(self, other: Interval) -> Interval {
        Interval::raw(fmax(self.lo, other.lo), fmin(self.hi, other.hi))
    }

    /// Convex hull `□(self ∪ other)` (exact).
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// assert_eq!(Interval::new(0.0, 1.0) | Interval::new(2.0, 3.0), Interval::new(0.0, 3.0));
    /// assert_eq!(Interval::EMPTY | Interval::ZERO, Interval::ZERO);
    /// ```
    #[inline(always)]
    pub fn convex_hull(self, other: Interval) -> Interval {
        // min/max ignore the crossed bounds of an empty operand.
        Interval {
            lo: fmin(self.lo, other.lo),
            hi: fmax(self.hi, other.hi),
        }
    }

    /// Splits at `inf + ratio·wid` (ratio in (0,1)); both halves share the cut point, so their
    /// union is exactly `self`. An unbounded interval is cut at its [`Interval::mid`].
    ///
    /// ```
    /// # use setloc_interval::Interval;
    /// let (a, b) = Interval::new(0.0, 2.0).bisect(0.5);
    /// assert_eq!((a, b), (Interval::new(0.0, 1.0), Interval::new(1.0, 2.0)));
    /// ```
    pub fn bisect(self, ratio: f64) -> (Interval, Interval) {
        debug_assert!(ratio > 0.0 && ratio < 1.0);
        if self.is_empty() {
            return (Self::EMPTY, Self::EMPTY);
        }
        let w = self.hi - self.lo;
        let c = if self.is_bounded() && w.is_finite() {
            (self.lo + ratio * w).clamp(self.lo, self.hi)
        } else {
            self.mid()
        };
        (
            Interval { lo: self.lo, hi: c },
            Interval { lo: c, hi: self.hi },
        )
    }
}

impl Default for Interval {
    /// The entire line, the neutral element of intersection.
    fn default() -> Self {
        Self::ENTIRE
    }
}

impl fmt::Debug for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            write!(f, "[empty]")
        } else if let Some(p) = f.precision() {
            write!(f, "[{:.*}, {:.*}]", p, self.lo, p, self.hi)
        } else {
            write!(f, "[{:?}, {:?}]", self.lo, self.hi)
        }
    }
}

impl std::ops::BitAnd for Interval {
    type Output = Interval;
    /// Intersection.
    #[inline(always)]
    fn bitand(self, rhs: Interval) -> Interval {
        self.intersection(rhs)
    }
}

impl std::ops::BitOr for Interval {
    type Output = Interval;
    /// Convex hull.
    #[inline(always)]
    fn bitor(self, rhs: Interval) -> Interval {
        self.convex_hull(rhs)
    }
}

impl From<f64> for Interval {
    fn from(x: f64) -> Self {
        Interval::point(x)
    }
}
