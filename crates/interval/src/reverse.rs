//! Reverse (backward) operations for HC4 contractors.
//!
//! For a forward operation `z = f(x, y)` the reverse operation returns the contracted operands
//! `x' ⊆ x`, `y' ⊆ y` that keep every `(a, b) ∈ x × y` with `f(a, b) ∈ z`. **Law:** no such point
//! is ever removed (tested with random feasible points). An operand becomes empty when no point
//! is feasible.

use crate::Interval;

/// Reverse of `z = x + y`: `(x ∩ (z − y), y ∩ (z − x'))`.
#[inline]
pub fn add_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    let x2 = x & (z - y);
    let y2 = y & (z - x2);
    (x2, y2)
}

/// Reverse of `z = x − y`: `(x ∩ (z + y), y ∩ (x' − z))`.
#[inline]
pub fn sub_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    let x2 = x & (z + y);
    let y2 = y & (x2 - z);
    (x2, y2)
}

/// Reverse of `z = −x`.
#[inline]
pub fn neg_rev(z: Interval, x: Interval) -> Interval {
    x & -z
}

/// Reverse of `z = x · y`: `x' = {a ∈ x : ∃ b ∈ y, a·b ∈ z}` (hull), then `y'` likewise.
#[inline]
pub fn mul_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    let x2 = div_rev_hull(z, y, x);
    let y2 = div_rev_hull(z, x2, y);
    (x2, y2)
}

/// Reverse of `z = x / y`: `x' = x ∩ z·y`, `y' = {b ∈ y : ∃ a ∈ x', a / b ∈ z}`.
#[inline]
pub fn div_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    let x2 = x & (z * y);
    // a = z·b  ⇔  b ∈ a / z (for z ∌ 0), handled by the pair division.
    let y2 = div_rev_hull(x2, z, y);
    (x2, y2)
}

/// `hull(r ∩ {c / b : c ∈ c_, b ∈ b_})` where `c / b` may be two half lines (IEEE 1788's
/// `mulRevToPair`, intersected with `r` before taking the hull, which is tighter than dividing
/// first). Also handles `b ∋ 0, c ∋ 0` (any `r` value is feasible).
pub fn div_rev_hull(c: Interval, b: Interval, r: Interval) -> Interval {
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
#[inline]
pub fn sqr_rev(z: Interval, x: Interval) -> Interval {
    let r = z.sqrt();
    if r.is_empty() {
        return Interval::EMPTY;
    }
    (x & r) | (x & -r)
}

/// Reverse of `z = √x`: `x ∩ sqr(z ∩ [0, +∞])`.
#[inline]
pub fn sqrt_rev(z: Interval, x: Interval) -> Interval {
    let zp = z & Interval::POSITIVE;
    if zp.is_empty() {
        return Interval::EMPTY;
    }
    x & zp.sqr()
}

/// Reverse of `z = eˣ`: `x ∩ ln(z)`.
#[inline]
pub fn exp_rev(z: Interval, x: Interval) -> Interval {
    x & z.ln()
}

/// Reverse of `z = ln x`: `x ∩ exp(z)`.
#[inline]
pub fn ln_rev(z: Interval, x: Interval) -> Interval {
    x & z.exp()
}

/// Reverse of `z = |x|`: `x ∩ (−z' ∪ z')`, `z' = z ∩ [0, +∞]`.
#[inline]
pub fn abs_rev(z: Interval, x: Interval) -> Interval {
    let zp = z & Interval::POSITIVE;
    (x & zp) | (x & -zp)
}

/// Reverse of `z = xⁿ` (integer `n`).
pub fn powi_rev(z: Interval, x: Interval, n: i32) -> Interval {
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
        _ => {
            // Feasibility check only (valid): keep x if some xⁿ may lie in z.
            if (x.powi(n) & z).is_empty() {
                Interval::EMPTY
            } else {
                x
            }
        }
    }
}

/// Reverse of `z = sin x` (valid; tightened by [`crate`]'s trigonometric pieces).
pub fn sin_rev(z: Interval, x: Interval) -> Interval {
    if (x.sin() & z).is_empty() {
        Interval::EMPTY
    } else {
        x
    }
}

/// Reverse of `z = cos x` (valid).
pub fn cos_rev(z: Interval, x: Interval) -> Interval {
    if (x.cos() & z).is_empty() {
        Interval::EMPTY
    } else {
        x
    }
}

/// Reverse of `z = atan2(y, x)` (valid): returns contracted `(y, x)`.
pub fn atan2_rev(z: Interval, y: Interval, x: Interval) -> (Interval, Interval) {
    if (y.atan2(x) & z).is_empty() {
        (Interval::EMPTY, Interval::EMPTY)
    } else {
        (y, x)
    }
}

/// Reverse of `z = min(x, y)`.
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

/// Reverse of `z = max(x, y)`.
pub fn max_rev(z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
    let (x2, y2) = min_rev(-z, -x, -y);
    (-x2, -y2)
}
