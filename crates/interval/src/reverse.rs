//! Reverse (backward) operations for HC4 contractors.
//!
//! For a forward operation `z = f(x, y)` the reverse operation returns the contracted operands
//! `x' ⊆ x`, `y' ⊆ y` that keep every `(a, b) ∈ x × y` with `f(a, b) ∈ z`. **Law:** no such point
//! is ever removed (tested with random feasible points). An operand becomes empty when no point
//! is feasible.

use crate::Interval;
use crate::directed::{fmax, fmin};
use crate::rounding::{Portable, Rounding};

/// Reverse of `z = x + y`: `(x ∩ (z − y), y ∩ (z − x'))`, tightest per step. Empty operands
/// (both) when no point is feasible.
///
/// ```
/// # use setloc_interval::{Interval, add_rev};
/// let (x, y) = add_rev(Interval::new(0.0, 1.0), Interval::new(0.0, 10.0), Interval::new(0.5, 0.5));
/// assert!(x.is_superset(Interval::new(0.0, 0.5)) && y == Interval::new(0.5, 0.5));
/// assert!(x.sup() < 0.51);
/// ```
#[inline(always)]
pub fn add_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    add_rev_with(Portable, z, x, y)
}

#[inline(always)]
pub(crate) fn add_rev_with<R: Rounding>(
    r: R,
    z: Interval,
    x: Interval,
    y: Interval,
) -> (Interval, Interval) {
    // `x ∩ (z − y)` with the difference's bounds as they are (see `meet`).
    let x2 = meet(x, r.sub_down(z.lo, y.hi), r.sub_up(z.hi, y.lo));
    let y2 = meet(y, r.sub_down(z.lo, x2.hi), r.sub_up(z.hi, x2.lo));
    (x2, y2)
}

/// `x ∩ [lo, hi]` for the bounds of a sum or difference of intervals, not yet checked: one
/// emptiness test for the two operations. For non-empty operands the bounds are ordered (and
/// not NaN), and this is `x ∩ (their interval)`, bit for bit; an empty operand makes them
/// crossed or NaN (see `Interval::add`), where `x ∩ (…)` is empty, and so is this: crossed
/// bounds stay crossed under `max`/`min` with `x`'s, and a NaN bound is returned by
/// `fmax`/`fmin` and fails `raw`'s test.
#[inline(always)]
fn meet(x: Interval, lo: f64, hi: f64) -> Interval {
    Interval::raw(fmax(x.lo, lo), fmin(x.hi, hi))
}

/// Reverse of `z = x − y`: `(x ∩ (z + y), y ∩ (x' − z))`, tightest per step.
///
/// ```
/// # use setloc_interval::{Interval, sub_rev};
/// let (x, _) = sub_rev(Interval::new(0.0, 1.0), Interval::new(-10.0, 10.0), Interval::new(2.0, 3.0));
/// assert!((x).is_within_ulp_of(Interval::new(2.0, 4.0))); // tightest with FMA
/// ```
#[inline(always)]
pub fn sub_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    sub_rev_with(Portable, z, x, y)
}

#[inline(always)]
pub(crate) fn sub_rev_with<R: Rounding>(
    r: R,
    z: Interval,
    x: Interval,
    y: Interval,
) -> (Interval, Interval) {
    // `x ∩ (z + y)`, `y ∩ (x' − z)` (see `meet`).
    let x2 = meet(x, r.add_down(z.lo, y.lo), r.add_up(z.hi, y.hi));
    let y2 = meet(y, r.sub_down(x2.lo, z.hi), r.sub_up(x2.hi, z.lo));
    (x2, y2)
}

/// Reverse of `z = −x`: `x ∩ −z`, exact.
///
/// ```
/// # use setloc_interval::{Interval, neg_rev};
/// assert_eq!(neg_rev(Interval::new(1.0, 2.0), Interval::ENTIRE), Interval::new(-2.0, -1.0));
/// ```
#[inline(always)]
pub fn neg_rev(z: Interval, x: Interval) -> Interval {
    x & -z
}

/// Reverse of `z = x · y`: `x' = hull{a ∈ x : ∃ b ∈ y, a·b ∈ z}`, then `y'` likewise (IEEE 1788
/// `mulRev`, tightest per step; a divisor straddling zero gives two half lines, intersected
/// with the operand before the hull). Any operand is kept when `0 ∈ z` and `0 ∈` the other.
///
/// ```
/// # use setloc_interval::{Interval, mul_rev};
/// let (x, y) = mul_rev(Interval::new(1.0, 2.0), Interval::new(-10.0, 10.0), Interval::new(-1.0, 1.0));
/// // a·b ∈ [1, 2] with |b| ≤ 1 forces |a| ≥ 1: the hull of the two pieces is still [-10, 10]
/// assert!((x).is_within_ulp_of(Interval::new(-10.0, 10.0))); // tightest with FMA
/// let (x, _) = mul_rev(Interval::new(1.0, 2.0), Interval::new(0.0, 10.0), Interval::new(-1.0, 1.0));
/// assert!((x).is_within_ulp_of(Interval::new(1.0, 10.0))); // tightest with FMA
/// ```
#[inline(always)]
pub fn mul_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    mul_rev_with(Portable, z, x, y)
}

#[inline(always)]
pub(crate) fn mul_rev_with<R: Rounding>(
    r: R,
    z: Interval,
    x: Interval,
    y: Interval,
) -> (Interval, Interval) {
    let x2 = div_rev_hull_with(r, z, y, x);
    let y2 = div_rev_hull_with(r, z, x2, y);
    (x2, y2)
}

/// Reverse of `z = x / y`: `x' = x ∩ z·y`, `y' = hull{b ∈ y : ∃ a ∈ x', a / b ∈ z}`.
///
/// ```
/// # use setloc_interval::{Interval, div_rev};
/// let (x, y) = div_rev(Interval::new(2.0, 2.0), Interval::new(0.0, 10.0), Interval::new(1.0, 100.0));
/// assert!(x.is_superset(Interval::new(2.0, 10.0)) && y.is_superset(Interval::new(1.0, 5.0)));
/// assert!(x.inf() > 1.99 && y.sup() < 5.01);
/// ```
#[inline(always)]
pub fn div_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    div_rev_with(Portable, z, x, y)
}

#[inline(always)]
pub(crate) fn div_rev_with<R: Rounding>(
    r: R,
    z: Interval,
    x: Interval,
    y: Interval,
) -> (Interval, Interval) {
    let x2 = x & r.mul(z, y);
    // a = z·b  ⇔  b ∈ a / z (for z ∌ 0), handled by the pair division.
    let y2 = div_rev_hull_with(r, x2, z, y);
    (x2, y2)
}

/// `hull(r ∩ {c / b : c ∈ c_, b ∈ b_})` where `c / b` may be two half lines (IEEE 1788's
/// `mulRevToPair`, intersected with `r` before taking the hull, which is tighter than dividing
/// first). Also handles `b ∋ 0, c ∋ 0` (any `r` value is feasible).
///
/// ```
/// # use setloc_interval::{Interval, div_rev_hull};
/// // {t ∈ [-10, 10] : t·s = 1 for some s ∈ [-1, 2]} = [-10, -1] ∪ [0.5, 10]
/// let r = div_rev_hull(Interval::point(1.0), Interval::new(-1.0, 2.0), Interval::new(-10.0, 10.0));
/// assert!((r).is_within_ulp_of(Interval::new(-10.0, 10.0))); // tightest with FMA
/// let r = div_rev_hull(Interval::point(1.0), Interval::new(-1.0, 2.0), Interval::new(0.0, 10.0));
/// assert!((r).is_within_ulp_of(Interval::new(0.5, 10.0))); // tightest with FMA
/// ```
#[inline(always)]
pub fn div_rev_hull(c: Interval, b: Interval, r: Interval) -> Interval {
    div_rev_hull_with(Portable, c, b, r)
}

#[inline(always)]
fn div_rev_hull_with<R: Rounding>(rnd: R, c: Interval, b: Interval, r: Interval) -> Interval {
    // Common case first: a divisor of constant sign (not touching zero), where the result is
    // the plain `r ∩ c / b` (an empty operand gives an empty quotient or intersection).
    if b.inf() > 0.0 || b.sup() < 0.0 {
        return r & rnd.div(c, b);
    }
    div_rev_hull_general(c, b, r)
}

/// [`div_rev_hull`] for a divisor touching or containing zero (or empty); rare, so on the
/// portable back-end whatever the caller's.
#[inline(never)]
fn div_rev_hull_general(c: Interval, b: Interval, r: Interval) -> Interval {
    if c.is_empty() || b.is_empty() || r.is_empty() {
        return Interval::EMPTY;
    }
    if c.contains(0.0) && b.contains(0.0) {
        return r;
    }
    if !(b.inf() < 0.0 && b.sup() > 0.0) {
        // b touches zero at most at one end: the plain division is a single interval.
        return r & (c / b);
    }
    // b straddles 0 and c excludes 0: c / b is two half lines.
    let (neg, pos) = if c.sup() < 0.0 {
        // c < 0: b > 0 gives negatives (≤ c.sup / b.sup), b < 0 gives positives.
        (
            Interval::new(f64::NEG_INFINITY, (c / Interval::new(0.0, b.sup())).sup()),
            Interval::new((c / Interval::new(b.inf(), 0.0)).inf(), f64::INFINITY),
        )
    } else {
        (
            Interval::new(f64::NEG_INFINITY, (c / Interval::new(b.inf(), 0.0)).sup()),
            Interval::new((c / Interval::new(0.0, b.sup())).inf(), f64::INFINITY),
        )
    };
    (r & neg) | (r & pos)
}

/// Reverse of `z = x²`: `x ∩ (−√z ∪ √z)` (hull of the two pieces).
///
/// ```
/// # use setloc_interval::{Interval, sqr_rev};
/// let x = sqr_rev(Interval::new(1.0, 4.0), Interval::new(0.0, 10.0));
/// assert!(x.contains(1.0) && x.contains(2.0) && x.inf() > 0.99 && x.sup() < 2.01);
/// ```
#[inline(always)]
pub fn sqr_rev(z: Interval, x: Interval) -> Interval {
    sqr_rev_with(Portable, z, x)
}

#[inline(always)]
pub(crate) fn sqr_rev_with<R: Rounding>(rnd: R, z: Interval, x: Interval) -> Interval {
    // Empty if z is (or z < 0); then so is every piece below.
    sqr_rev_of_root(rnd.sqrt(z), x)
}

/// [`sqr_rev_with`] for a `z` that is empty or has no negative point (a narrowed square, in
/// a tape): `√z` without intersecting `z` with `[0, +∞]` first, a `max` fewer on the
/// critical path of every range constraint's backward step. The same set as `sqr_rev`; a
/// bound may differ in the sign of a zero (`z.lo = −0` gives `√−0 = −0`).
#[inline(always)]
pub(crate) fn sqr_rev_nonneg_with<R: Rounding>(rnd: R, z: Interval, x: Interval) -> Interval {
    debug_assert!(z.is_empty() || z.lo >= 0.0, "sqr_rev_nonneg of {z:?}");
    let r = if z.is_empty() {
        Interval::EMPTY
    } else {
        Interval::raw(rnd.sqrt_down(z.lo), rnd.sqrt_up(z.hi))
    };
    sqr_rev_of_root(r, x)
}

/// `x ∩ (−r ∪ r)` for `r = √z` (the end of [`sqr_rev_with`]).
#[inline(always)]
fn sqr_rev_of_root(r: Interval, x: Interval) -> Interval {
    if x.lo > 0.0 {
        return x & r; // x ∩ −r ⊆ [−∞, 0] is empty (also when x is)
    }
    if x.hi < 0.0 {
        return x & -r;
    }
    // x ∋ 0: the hull of the two pieces, either possibly empty (the same bounds as
    // `(x & r) | (x & -r)`, without making empty pieces canonical first).
    let (plo, phi) = (fmax(x.lo, r.lo), fmin(x.hi, r.hi));
    let (nlo, nhi) = (fmax(x.lo, -r.hi), fmin(x.hi, -r.lo));
    match (plo <= phi, nlo <= nhi) {
        (true, true) => Interval {
            lo: fmin(plo, nlo),
            hi: fmax(phi, nhi),
        },
        (true, false) => Interval { lo: plo, hi: phi },
        (false, true) => Interval { lo: nlo, hi: nhi },
        (false, false) => Interval::EMPTY,
    }
}

/// Reverse of `z = √x`: `x ∩ sqr(z ∩ [0, +∞])`, tightest. Empty if `z < 0`.
///
/// ```
/// # use setloc_interval::{Interval, sqrt_rev};
/// assert!((sqrt_rev(Interval::new(1.0, 2.0), Interval::ENTIRE)).is_within_ulp_of(Interval::new(1.0, 4.0))); // tightest with FMA
/// ```
#[inline(always)]
pub fn sqrt_rev(z: Interval, x: Interval) -> Interval {
    sqrt_rev_with(Portable, z, x)
}

#[inline(always)]
pub(crate) fn sqrt_rev_with<R: Rounding>(r: R, z: Interval, x: Interval) -> Interval {
    let zp = z & Interval::POSITIVE;
    if zp.is_empty() {
        return Interval::EMPTY;
    }
    x & r.sqr(zp)
}

/// Reverse of `z = eˣ`: `x ∩ ln(z)` (≤ 3 ulps). Empty if `z ≤ 0`.
///
/// ```
/// # use setloc_interval::{Interval, exp_rev};
/// assert!(exp_rev(Interval::new(1.0, 1.0), Interval::ENTIRE).contains(0.0));
/// assert!(exp_rev(Interval::new(-1.0, 0.0), Interval::ENTIRE).is_empty());
/// ```
#[inline]
pub fn exp_rev(z: Interval, x: Interval) -> Interval {
    x & z.ln()
}

/// Reverse of `z = ln x`: `x ∩ exp(z)` (≤ 3 ulps).
///
/// ```
/// # use setloc_interval::{Interval, ln_rev};
/// assert!((ln_rev(Interval::ZERO, Interval::ENTIRE)).is_within_ulp_of(Interval::point(1.0))); // tightest with FMA
/// ```
#[inline]
pub fn ln_rev(z: Interval, x: Interval) -> Interval {
    x & z.exp()
}

/// Reverse of `z = |x|`: `hull(x ∩ (−z' ∪ z'))`, `z' = z ∩ [0, +∞]`, exact.
///
/// ```
/// # use setloc_interval::{Interval, abs_rev};
/// assert_eq!(abs_rev(Interval::new(1.0, 2.0), Interval::new(0.0, 5.0)), Interval::new(1.0, 2.0));
/// ```
#[inline]
pub fn abs_rev(z: Interval, x: Interval) -> Interval {
    let zp = z & Interval::POSITIVE;
    (x & zp) | (x & -zp)
}

/// Reverse of `z = xⁿ` (integer `n`, IEEE 1788 `pownRev`): the hull of
/// `{t ∈ x : tⁿ ∈ z}` (for `n < 0`, `t = 0` is excluded as `0ⁿ` is undefined).
///
/// The `n`-th roots are computed with libm's `pow` (plus one Newton step) and then **verified**
/// with directed-rounded powers and stepped outward until `r_lo ⁿ ≤ z.inf`, `r_hi ⁿ ≥ z.sup`, so
/// the result never loses a feasible point and is within a few ulps of the tightest.
///
/// ```
/// # use setloc_interval::{Interval, powi_rev};
/// let x = powi_rev(Interval::new(8.0, 27.0), Interval::ENTIRE, 3);
/// assert!(x.contains(2.0) && x.contains(3.0) && x.inf() > 1.999 && x.sup() < 3.001);
/// let e = powi_rev(Interval::new(4.0, 9.0), Interval::new(-10.0, 0.0), 2);
/// assert!(e.contains(-3.0) && e.contains(-2.0) && e.sup() < -1.99);
/// assert!(powi_rev(Interval::new(-2.0, -1.0), Interval::ENTIRE, 4).is_empty());
/// ```
pub fn powi_rev(z: Interval, x: Interval, n: i32) -> Interval {
    if z.is_empty() || x.is_empty() {
        return Interval::EMPTY;
    }
    match n {
        0 => {
            if z.contains(1.0) {
                x
            } else {
                Interval::EMPTY
            }
        }
        1 => x & z,
        2 => sqr_rev(z, x),
        _ if n > 0 => pow_rev_pos(z, x, n.unsigned_abs()),
        _ => {
            // tⁿ = 1 / t^m with m = |n| ≥ 1 and t ≠ 0: t^m ∈ 1 / (z ∩ [−∞, 0]) ∪ 1 / (z ∩ [0, ∞]).
            let m = n.unsigned_abs();
            let zn = (z & Interval::new(f64::NEG_INFINITY, 0.0)).recip();
            let zp = (z & Interval::POSITIVE).recip();
            let a = if zn.is_empty() {
                zn
            } else {
                pow_rev_pos(zn, x, m)
            };
            let b = if zp.is_empty() {
                zp
            } else {
                pow_rev_pos(zp, x, m)
            };
            a | b
        }
    }
}

/// `tᵐ` rounded towards −∞ (`down = true`) or +∞, for `t ≥ 0`.
fn pow_dir(t: f64, m: u32, down: bool) -> f64 {
    if down {
        crate::arith::pow_down(t, m)
    } else {
        crate::arith::pow_up(t, m)
    }
}

/// Largest-ish `r ≥ 0` with `rᵐ ≤ v` (a lower bound of `v^(1/m)`), `v ≥ 0`.
fn root_down(v: f64, m: u32) -> f64 {
    if v == 0.0 || v == f64::INFINITY {
        return v;
    }
    let mut r = root_guess(v, m);
    for _ in 0..64 {
        if pow_dir(r, m, false) <= v {
            return r;
        }
        r = crate::directed::down(r).max(0.0);
    }
    0.0
}

/// Smallest-ish `r` with `rᵐ ≥ v` (an upper bound of `v^(1/m)`), `v ≥ 0`.
fn root_up(v: f64, m: u32) -> f64 {
    if v == 0.0 || v == f64::INFINITY {
        return v;
    }
    let mut r = root_guess(v, m);
    for _ in 0..64 {
        if pow_dir(r, m, true) >= v {
            return r;
        }
        r = crate::directed::up(r);
    }
    f64::INFINITY
}

/// `v^(1/m)` to about an ulp: libm `pow` (whose error is amplified by the rounding of `1/m`),
/// refined by one Newton step.
fn root_guess(v: f64, m: u32) -> f64 {
    let r0 = if m == 3 {
        libm::cbrt(v)
    } else {
        libm::pow(v, 1.0 / m as f64)
    };
    if !(r0.is_finite() && r0 > 0.0) {
        return r0.max(0.0);
    }
    let mf = m as f64;
    let p = libm::pow(r0, mf - 1.0);
    let r1 = r0 - (p * r0 - v) / (mf * p);
    if r1.is_finite() && r1 > 0.0 { r1 } else { r0 }
}

/// Reverse of `tᵐ ∈ z` for `m ≥ 1` (`m` odd: monotone; even: ±roots).
fn pow_rev_pos(z: Interval, x: Interval, m: u32) -> Interval {
    if z.is_empty() || x.is_empty() {
        return Interval::EMPTY;
    }
    if m == 1 {
        return x & z;
    }
    if m.is_multiple_of(2) {
        let zp = z & Interval::POSITIVE;
        if zp.is_empty() {
            return Interval::EMPTY;
        }
        let r = Interval::raw(root_down(zp.inf(), m), root_up(zp.sup(), m));
        return (x & r) | (x & -r);
    }
    // Odd: t ↦ tᵐ is increasing, with (−t)ᵐ = −tᵐ.
    let (zl, zh) = (z.inf(), z.sup());
    let lo = if zl >= 0.0 {
        root_down(zl, m)
    } else {
        -root_up(-zl, m)
    };
    let hi = if zh >= 0.0 {
        root_up(zh, m)
    } else {
        -root_down(-zh, m)
    };
    x & Interval::raw(lo, hi)
}

/// Enclosure of `asin(v)` for `v ∈ [−1, 1]`.
fn asin_encl(v: f64) -> Interval {
    use crate::elementary::{PAD_ULPS, pad_down, pad_up};
    let hp = Interval::HALF_PI.sup();
    if v == 0.0 {
        return Interval::ZERO;
    }
    let a = libm::asin(v);
    Interval::raw(pad_down(a, PAD_ULPS).max(-hp), pad_up(a, PAD_ULPS).min(hp))
}

/// Enclosure of `acos(v)` for `v ∈ [−1, 1]`.
fn acos_encl(v: f64) -> Interval {
    use crate::elementary::{PAD_ULPS, pad_down, pad_up};
    if v == 1.0 {
        return Interval::ZERO;
    }
    let a = libm::acos(v);
    Interval::raw(
        pad_down(a, PAD_ULPS).max(0.0),
        pad_up(a, PAD_ULPS).min(Interval::PI.sup()),
    )
}

/// Beyond this magnitude the trigonometric reverse operations only contract on the side(s)
/// whose bound is smaller; the enclosure `j·π` of the period offsets stays valid at any size
/// but loosens linearly with `j`.
const TRIG_REV_LIMIT: f64 = 1.0e12;

/// Hull of `x ∩ ⋃ⱼ P(j)`, where the preimage pieces `P(j) ⊆ [jπ + off − ½π·s, …]` are ordered
/// (every piece `j` lies in the half period `[jπ + off, (j+1)π + off]` up to rounding, and is
/// non-empty) and `piece(j)` returns an outer enclosure of `P(j)`.
///
/// Soundness: a feasible `t ∈ x` lies in some `P(j_t)`. The search from below stops at the
/// first `j*` whose outer piece meets `x`, so `j* ≤ j_t`; the lower bound returned is
/// `min(lo(j*), lo(j*+1))`, and every piece `j ≥ j*+2` starts above `lo(j*)` (a full half
/// period further), so it is `≤ t`. Symmetrically for the upper bound.
fn periodic_rev(x: Interval, off: f64, piece: impl Fn(f64) -> Interval) -> Interval {
    use std::f64::consts::PI;
    let mut lo = x.inf();
    let mut hi = x.sup();
    if lo.is_finite() && lo.abs() <= TRIG_REV_LIMIT {
        // Index of the half period containing lo, minus a safety margin of 2.
        let mut j = ((lo - off) / PI).floor() - 2.0;
        let mut found = false;
        for _ in 0..8 {
            let p = piece(j);
            if p.inf() > hi && piece(j + 1.0).inf() > hi {
                return Interval::EMPTY;
            }
            if !(p & x).is_empty() {
                lo = lo.max(p.inf().min(piece(j + 1.0).inf()));
                found = true;
                break;
            }
            j += 1.0;
        }
        if !found {
            // Cannot happen (each half period has a piece); stay valid.
            lo = x.inf();
        }
    }
    if hi.is_finite() && hi.abs() <= TRIG_REV_LIMIT {
        let mut j = ((hi - off) / PI).floor() + 2.0;
        let mut found = false;
        for _ in 0..8 {
            let p = piece(j);
            if p.sup() < lo && piece(j - 1.0).sup() < lo {
                return Interval::EMPTY;
            }
            if !(p & x).is_empty() {
                hi = hi.min(p.sup().max(piece(j - 1.0).sup()));
                found = true;
                break;
            }
            j -= 1.0;
        }
        if !found {
            hi = x.sup();
        }
    }
    Interval::new(lo, hi)
}

/// Reverse of `z = sin x` (IEEE 1788 `sinRev`): the hull of `{t ∈ x : sin t ∈ z}`, within a
/// few ulps of the tightest for `|x| ≤ 10¹²`; a bound beyond that (or infinite) is kept as is.
/// Empty if `z ∩ [−1, 1]` is empty or no point of `x` maps into `z`.
///
/// The preimage is `⋃ⱼ jπ + (−1)ʲ·asin(z ∩ [−1, 1])`; `asin` comes from libm, padded, and `jπ`
/// from the enclosure [`Interval::PI`], so each piece is outer-enclosed.
///
/// ```
/// # use setloc_interval::{Interval, sin_rev};
/// // yaw ∈ [-π, π] with sin(yaw) ∈ [0.5, 0.6]: two branches, hull ≈ [asin 0.5, π − asin 0.5]
/// let x = sin_rev(Interval::new(0.5, 0.6), Interval::new(-3.2, 3.2));
/// assert!(x.contains(0.5f64.asin()) && x.contains(std::f64::consts::PI - 0.5f64.asin()));
/// assert!(x.inf() > 0.52 && x.sup() < 2.62);
/// // a narrow yaw box
/// let y = sin_rev(Interval::new(0.5, 0.6), Interval::new(0.0, 1.0));
/// assert!(y.inf() > 0.5235 && y.sup() < 0.6436);
/// assert!(sin_rev(Interval::new(2.0, 3.0), Interval::ENTIRE).is_empty());
/// ```
pub fn sin_rev(z: Interval, x: Interval) -> Interval {
    let z = z & Interval::new(-1.0, 1.0);
    if z.is_empty() || x.is_empty() {
        return Interval::EMPTY;
    }
    if z.inf() <= -1.0 && z.sup() >= 1.0 {
        return x;
    }
    let a = asin_encl(z.inf());
    let b = asin_encl(z.sup());
    let r = periodic_rev(x, -std::f64::consts::FRAC_PI_2, |j| {
        let jp = Interval::point(j) * Interval::PI;
        if (j as i64).rem_euclid(2) == 0 {
            Interval::raw((jp + a).inf(), (jp + b).sup())
        } else {
            Interval::raw((jp - b).inf(), (jp - a).sup())
        }
    });
    // A final forward check catches boxes whose bounds were kept (huge or infinite).
    if (r.sin() & z).is_empty() {
        Interval::EMPTY
    } else {
        r
    }
}

/// Reverse of `z = cos x` (IEEE 1788 `cosRev`): the hull of `{t ∈ x : cos t ∈ z}`, within a
/// few ulps of the tightest for `|x| ≤ 10¹²`; a bound beyond that (or infinite) is kept as is.
/// Empty if `z ∩ [−1, 1]` is empty or no point of `x` maps into `z`.
///
/// The preimage is `⋃ⱼ` of `jπ + acos(z)` for even `j` and `(j+1)π − acos(z)` for odd `j`.
///
/// ```
/// # use setloc_interval::{Interval, cos_rev};
/// let x = cos_rev(Interval::new(0.9, 1.0), Interval::new(-3.2, 3.2));
/// let a = 0.9f64.acos();
/// assert!(x.contains(-a) && x.contains(a) && x.sup() < a + 1e-12 && x.inf() > -a - 1e-12);
/// assert!(cos_rev(Interval::new(0.9, 1.0), Interval::new(1.0, 2.0)).is_empty());
/// ```
pub fn cos_rev(z: Interval, x: Interval) -> Interval {
    let z = z & Interval::new(-1.0, 1.0);
    if z.is_empty() || x.is_empty() {
        return Interval::EMPTY;
    }
    if z.inf() <= -1.0 && z.sup() >= 1.0 {
        return x;
    }
    // acos is decreasing: acos(z) = [acos(z.sup), acos(z.inf)].
    let a = acos_encl(z.sup());
    let b = acos_encl(z.inf());
    let r = periodic_rev(x, 0.0, |j| {
        let jp = Interval::point(j) * Interval::PI;
        if (j as i64).rem_euclid(2) == 0 {
            Interval::raw((jp + a).inf(), (jp + b).sup())
        } else {
            let j1 = Interval::point(j + 1.0) * Interval::PI;
            Interval::raw((j1 - b).inf(), (j1 - a).sup())
        }
    });
    if (r.cos() & z).is_empty() {
        Interval::EMPTY
    } else {
        r
    }
}

/// Reverse of `z = atan2(y, x)`: returns contracted `(y, x)`, never losing a point `(a, b)`
/// with `atan2(a, b) ∈ z`.
///
/// With `θ = z ∩ [−π, π]` and `ρ = √(x² + y²)`: every feasible point satisfies `a = ρ sin θ`,
/// `b = ρ cos θ`, `a = b·tan θ` (when `cos θ ≠ 0`) and `b = a / tan θ` (when `sin θ ≠ 0`);
/// `tan θ` is enclosed by `sin θ / cos θ`. Two rounds of these projections are applied.
/// Empty if no point of the box maps into `z`.
///
/// ```
/// # use setloc_interval::{Interval, atan2_rev};
/// // angle in [0, 0.1], x ∈ [1, 2] ⇒ y ∈ [0, 2·tan 0.1]
/// let (y, x) = atan2_rev(Interval::new(0.0, 0.1), Interval::new(-5.0, 5.0), Interval::new(1.0, 2.0));
/// assert!(y.inf() >= 0.0 && y.sup() < 0.21 && x == Interval::new(1.0, 2.0));
/// ```
pub fn atan2_rev(z: Interval, y: Interval, x: Interval) -> (Interval, Interval) {
    let pi = Interval::PI.sup();
    let th = z & Interval::new(-pi, pi);
    let none = (Interval::EMPTY, Interval::EMPTY);
    if th.is_empty() || y.is_empty() || x.is_empty() {
        return none;
    }
    let (s, c) = (th.sin(), th.cos());
    let (mut y2, mut x2) = (y, x);
    for _ in 0..2 {
        if (y2.atan2(x2) & th).is_empty() {
            return none;
        }
        let rho = (x2.sqr() + y2.sqr()).sqrt();
        y2 = y2 & (rho * s);
        x2 = x2 & (rho * c);
        if !c.contains(0.0) {
            y2 = y2 & (x2 * (s / c));
        }
        if !s.contains(0.0) {
            x2 = x2 & (y2 * (c / s));
        }
        if y2.is_empty() || x2.is_empty() {
            return none;
        }
    }
    if (y2.atan2(x2) & th).is_empty() {
        return none;
    }
    (y2, x2)
}

/// Reverse of `z = min(x, y)`: both operands are `≥ z.inf`; an operand is `≤ z.sup` when the
/// other certainly exceeds `z.sup`. Empty pair if `z` is empty.
///
/// ```
/// # use setloc_interval::{Interval, min_rev};
/// let (x, y) = min_rev(Interval::new(0.0, 1.0), Interval::new(-5.0, 5.0), Interval::new(2.0, 3.0));
/// assert_eq!((x, y), (Interval::new(0.0, 1.0), Interval::new(2.0, 3.0)));
/// ```
pub fn min_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    // min(a, b) ≥ z.inf ⇒ a, b ≥ z.inf. The upper side cannot be split without a union.
    let lower = Interval::new(z.inf(), f64::INFINITY);
    let (mut x2, mut y2) = (x & lower, y & lower);
    // If y certainly exceeds z.sup, x must be the minimum: x ≤ z.sup.
    if y2.inf() > z.sup() {
        x2 = x2 & z;
    }
    if x2.inf() > z.sup() {
        y2 = y2 & z;
    }
    if z.is_empty() {
        return (Interval::EMPTY, Interval::EMPTY);
    }
    (x2, y2)
}

/// Reverse of `z = max(x, y)` (mirror of [`min_rev`]).
///
/// ```
/// # use setloc_interval::{Interval, max_rev};
/// let (x, _) = max_rev(Interval::new(0.0, 1.0), Interval::new(-5.0, 5.0), Interval::new(-3.0, -2.0));
/// assert!((x).is_within_ulp_of(Interval::new(0.0, 1.0))); // tightest with FMA
/// ```
pub fn max_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    let (x2, y2) = min_rev(-z, -x, -y);
    (-x2, -y2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The empty set and every `Interval::new(a, b)` of two points (crossed pairs are empty).
    fn grid(pts: &[f64]) -> Vec<Interval> {
        let mut ivs = vec![Interval::EMPTY];
        for &a in pts {
            for &b in pts {
                ivs.push(Interval::new(a, b));
            }
        }
        ivs
    }

    /// `sqr_rev` by its definition, bit for bit (signed zeros included).
    #[test]
    fn sqr_rev_is_the_hull_of_both_pieces() {
        let pts = [
            f64::NEG_INFINITY,
            -4.0,
            -1.0,
            -0.5,
            -0.0,
            0.0,
            0.25,
            1.0,
            2.0,
            9.0,
            f64::INFINITY,
        ];
        let ivs = grid(&pts);
        let bits = |i: Interval| (i.inf().to_bits(), i.sup().to_bits());
        for &z in &ivs {
            for &x in &ivs {
                let r = z.sqrt();
                let want = if r.is_empty() {
                    Interval::EMPTY
                } else {
                    (x & r) | (x & -r)
                };
                assert_eq!(bits(sqr_rev(z, x)), bits(want), "z={z} x={x}");
            }
        }
    }

    /// On a `z` with no negative point (or empty), `sqr_rev_nonneg` is `sqr_rev`, as a set,
    /// on every back-end there is; its bounds differ at most in the sign of a zero.
    #[test]
    fn sqr_rev_nonneg_is_sqr_rev_where_it_applies() {
        let pts = [
            -4.0,
            -1.0,
            -0.0,
            0.0,
            1e-300,
            0.25,
            1.0,
            2.0,
            9.0,
            f64::INFINITY,
        ];
        let mut ivs = grid(&pts);
        ivs.push(Interval::new(f64::NEG_INFINITY, 1.0));
        let (mut checked, mut hw_checked) = (0, 0);
        for &z in ivs.iter().filter(|z| z.is_empty() || z.inf() >= 0.0) {
            for &x in &ivs {
                let want = sqr_rev(z, x);
                let got = sqr_rev_nonneg_with(Portable, z, x);
                // `==` compares bounds as numbers (−0 = +0); empty equals empty.
                assert!(got == want, "z={z} x={x}: {got} vs {want}");
                checked += 1;
                if let Some(hw) = crate::rounding::preferred() {
                    let got = sqr_rev_nonneg_with(hw, z, x);
                    assert!(
                        got == sqr_rev_with(hw, z, x),
                        "hardware, z={z} x={x}: {got}"
                    );
                    hw_checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{checked}");
        assert!(hw_checked == 0 || hw_checked == checked);
    }
}
