//! Directed rounding on top of round-to-nearest.
//!
//! With round-to-nearest the exact result `r` of a basic operation lies within half an ulp of
//! the computed `r̃`, so `down(r̃) ≤ r ≤ up(r̃)`. That one-ulp step is valid but usually one ulp
//! too wide. The `*_down` / `*_up` functions here are **exact directed roundings** (the result
//! is the largest double `≤ r`, resp. the smallest `≥ r`): they compute `r̃` and the *sign* of
//! the rounding error `r − r̃` with an error-free transform, and step only when `r̃` lies on the
//! wrong side of `r`.
//!
//! * `a + b`: TwoSum (Knuth) gives `e = r − r̃` exactly whenever no intermediate overflows;
//!   an overflow makes `e` non-finite and we fall back to the unconditional step.
//! * `a × b`: `e = fma(a, b, −r̃)` is correctly rounded (Rust's `mul_add` is a true fused
//!   multiply-add on every platform, in software if needed), so `sign(e) = sign(r − r̃)` unless
//!   the exact error is so small that it rounds to zero. The exact error is a multiple of
//!   `2^(e_a + e_b − 104)`, which is `≥ 2^−1074` when `|r̃| ≥ 2^−960`; below that threshold we
//!   step unconditionally.
//! * `a ÷ b`: the residual `a − q̃·b` (one `fma`) has the sign of `(r − q̃)·sign(b)`; it is a
//!   multiple of `2^(e_a − 105)`, representable as nonzero when `|a| ≥ 2^−960`.
//! * `√a`: the residual `a − s̃²` has the sign of `√a − s̃`; same threshold on `a`.
//!
//! Infinite operands give exact (extended-real) results; a finite operation that overflows to
//! `±∞` is rounded to `±f64::MAX` on the inner side, as IEEE 754 directed rounding would.

/// True where the exact directed roundings are used: targets with a hardware fused
/// multiply-add (aarch64 always; x86-64 only when built with the `fma` target feature).
/// Elsewhere `f64::mul_add` is a library call costing more than the whole interval operation,
/// so `+ − × ÷ √` step one ulp outward unconditionally instead — still valid, at most one ulp
/// from tightest per bound, and about five times cheaper than the error-free transforms (the
/// HC4 hot loop is made of these operations).
pub const EXACT_ROUNDING: bool = cfg!(any(target_arch = "aarch64", target_feature = "fma"));

/// Largest double strictly below `x` (identity on −∞ and NaN).
#[inline(always)]
pub fn down(x: f64) -> f64 {
    -up(-x)
}

/// Smallest double strictly above `x` (identity on +∞ and NaN).
///
/// Branch-free (the hot loops call it twice per operation): `x + 0.0` turns −0 into +0, then a
/// finite double's successor is one step of its bit pattern, up for a positive sign bit and down
/// for a negative one; +∞ and NaN are returned as they are.
#[inline(always)]
pub fn up(x: f64) -> f64 {
    let y = x + 0.0;
    let b = y.to_bits() as i64;
    // b ≥ 0: b + 1; b < 0 (sign bit set): b − 1.
    let next = f64::from_bits((b + 1 + ((b >> 63) << 1)) as u64);
    if y < f64::INFINITY { next } else { y }
}

/// [`down`] for `x ≠ 0` (the callers test for an exact zero anyway): the bit pattern steps
/// down for `x > 0` (`+∞` to `MAX`) and up in magnitude for `x < 0`; `−∞` and NaN are kept.
/// Equal to `down(x)` there, without the sign flips and the `−0` fix-up.
#[inline(always)]
pub(crate) fn down_nz(x: f64) -> f64 {
    let b = x.to_bits() as i64;
    if x > f64::NEG_INFINITY {
        f64::from_bits((b - 1 + ((b >> 63) & 2)) as u64)
    } else {
        x
    }
}

/// [`up`] for `x ≠ 0` (mirror of [`down_nz`]).
#[inline(always)]
pub(crate) fn up_nz(x: f64) -> f64 {
    let b = x.to_bits() as i64;
    if x < f64::INFINITY {
        f64::from_bits((b + 1 - ((b >> 63) & 2)) as u64)
    } else {
        x
    }
}

/// Minimum of two non-NaN doubles (one `minsd`; `f64::min` also handles NaN, at a cost).
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// Maximum of two non-NaN doubles.
#[inline(always)]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// `2^−960`: below this magnitude the FMA residual tests may underflow, so we step blindly.
const TINY: f64 = f64::from_bits(((1023 - 960) as u64) << 52);

/// Sign information of `exact − computed`: negative, zero, positive or unknown.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Sgn {
    Neg,
    Zero,
    Pos,
    Unknown,
}

#[inline(always)]
fn err_of(e: f64) -> Sgn {
    if e < 0.0 {
        Sgn::Neg
    } else if e > 0.0 {
        Sgn::Pos
    } else if e == 0.0 {
        Sgn::Zero
    } else {
        Sgn::Unknown
    }
}

#[inline(always)]
fn fix_down(r: f64, e: Sgn) -> f64 {
    match e {
        Sgn::Zero | Sgn::Pos => r,
        Sgn::Neg | Sgn::Unknown => down(r),
    }
}

#[inline(always)]
fn fix_up(r: f64, e: Sgn) -> f64 {
    match e {
        Sgn::Zero | Sgn::Neg => r,
        Sgn::Pos | Sgn::Unknown => up(r),
    }
}

#[inline(always)]
fn sum_err(a: f64, b: f64, s: f64) -> Sgn {
    if !s.is_finite() {
        // Exact if an operand is infinite; otherwise an overflow: |exact| < ∞ = |s|.
        return if a.is_finite() && b.is_finite() {
            if s > 0.0 { Sgn::Neg } else { Sgn::Pos }
        } else {
            Sgn::Zero
        };
    }
    // TwoSum: e = (a + b) − s exactly (no overflow possible once s is finite, except in
    // pathological intermediate cases, which yield a non-finite e → Unknown).
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    if e.is_finite() {
        err_of(e)
    } else {
        Sgn::Unknown
    }
}

/// `a + b` rounded towards −∞ (exact directed rounding). NaN if `a + b` is NaN.
#[inline(always)]
pub fn add_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    if !EXACT_ROUNDING {
        // A zero sum is exact (an underflowing sum is exact: Hauser), so it is not stepped.
        return if s == 0.0 { 0.0 } else { down_nz(s) };
    }
    fix_down(s, sum_err(a, b, s))
}

/// `a + b` rounded towards +∞.
#[inline(always)]
pub fn add_up(a: f64, b: f64) -> f64 {
    let s = a + b;
    if !EXACT_ROUNDING {
        return if s == 0.0 { 0.0 } else { up_nz(s) };
    }
    fix_up(s, sum_err(a, b, s))
}

/// `a − b` rounded towards −∞.
#[inline(always)]
pub fn sub_down(a: f64, b: f64) -> f64 {
    add_down(a, -b)
}

/// `a − b` rounded towards +∞.
#[inline(always)]
pub fn sub_up(a: f64, b: f64) -> f64 {
    add_up(a, -b)
}

#[inline(always)]
fn mul_err(a: f64, b: f64, p: f64) -> Sgn {
    if !p.is_finite() {
        return if a.is_finite() && b.is_finite() {
            if p > 0.0 { Sgn::Neg } else { Sgn::Pos }
        } else {
            Sgn::Zero
        };
    }
    if p.abs() < TINY {
        // Possible underflow (including p = 0 from nonzero operands): unknown unless an
        // operand is zero.
        return if a == 0.0 || b == 0.0 {
            Sgn::Zero
        } else {
            Sgn::Unknown
        };
    }
    err_of(a.mul_add(b, -p))
}

/// `a × b` rounded towards −∞, with the interval convention `0 × ±∞ = 0`.
#[inline(always)]
pub fn mul_down(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    let p = a * b;
    if !EXACT_ROUNDING {
        return down(p);
    }
    fix_down(p, mul_err(a, b, p))
}

/// `a × b` rounded towards +∞, with the interval convention `0 × ±∞ = 0`.
#[inline(always)]
pub fn mul_up(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    let p = a * b;
    if !EXACT_ROUNDING {
        return up(p);
    }
    fix_up(p, mul_err(a, b, p))
}

#[inline(always)]
fn div_err(a: f64, b: f64, q: f64) -> Sgn {
    if a == 0.0 || !a.is_finite() || !b.is_finite() {
        // 0 / b, ∞ / b and a / ∞ are exact in the extended reals (or NaN, never used).
        return Sgn::Zero;
    }
    if !q.is_finite() {
        return if q > 0.0 { Sgn::Neg } else { Sgn::Pos };
    }
    if a.abs() < TINY || q == 0.0 || q.abs() < f64::MIN_POSITIVE {
        return Sgn::Unknown;
    }
    // r = a − q·b; exact quotient − q = r / b.
    let r = (-q).mul_add(b, a);
    let e = err_of(r);
    if b > 0.0 {
        e
    } else {
        match e {
            Sgn::Neg => Sgn::Pos,
            Sgn::Pos => Sgn::Neg,
            other => other,
        }
    }
}

/// `a ÷ b` rounded towards −∞ (`b ≠ 0`; `0 ÷ b = 0`).
#[inline(always)]
pub fn div_down(a: f64, b: f64) -> f64 {
    let q = a / b;
    if !EXACT_ROUNDING {
        // 0 / b, ∞ / b and a / ∞ are exact; everything else steps.
        return if a == 0.0 || !a.is_finite() || !b.is_finite() {
            q
        } else {
            down(q)
        };
    }
    fix_down(q, div_err(a, b, q))
}

/// `a ÷ b` rounded towards +∞ (`b ≠ 0`; `0 ÷ b = 0`).
#[inline(always)]
pub fn div_up(a: f64, b: f64) -> f64 {
    let q = a / b;
    if !EXACT_ROUNDING {
        return if a == 0.0 || !a.is_finite() || !b.is_finite() {
            q
        } else {
            up(q)
        };
    }
    fix_up(q, div_err(a, b, q))
}

#[inline(always)]
fn sqrt_err(a: f64, s: f64) -> Sgn {
    if a == 0.0 || a == f64::INFINITY {
        return Sgn::Zero;
    }
    if a < TINY {
        return Sgn::Unknown;
    }
    err_of((-s).mul_add(s, a))
}

/// `√a` rounded towards −∞ (`a ≥ 0`).
#[inline(always)]
pub fn sqrt_down(a: f64) -> f64 {
    let s = a.sqrt();
    if !EXACT_ROUNDING {
        // √0 and √∞ are exact (and NaN stays NaN); for a finite a > 0, s is a positive
        // normal double, whose predecessor is one bit pattern below.
        return if a > 0.0 && a < f64::INFINITY {
            f64::from_bits(s.to_bits() - 1)
        } else {
            s
        };
    }
    fix_down(s, sqrt_err(a, s))
}

/// `√a` rounded towards +∞ (`a ≥ 0`).
#[inline(always)]
pub fn sqrt_up(a: f64) -> f64 {
    let s = a.sqrt();
    if !EXACT_ROUNDING {
        // As in `sqrt_down`: s < √MAX, so its successor is finite and one pattern above.
        return if a > 0.0 && a < f64::INFINITY {
            f64::from_bits(s.to_bits() + 1)
        } else {
            s
        };
    }
    fix_up(s, sqrt_err(a, s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonzero_steps_equal_the_general_ones() {
        let mut xs = vec![
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::from_bits(1),
            -f64::from_bits(1),
            1.0,
            -1.0,
            0.1,
            -3.5e300,
        ];
        let mut r: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..10_000 {
            r ^= r << 13;
            r ^= r >> 7;
            r ^= r << 17;
            xs.push(f64::from_bits(r));
        }
        for x in xs.into_iter().filter(|x| *x != 0.0 && !x.is_nan()) {
            assert_eq!(down_nz(x).to_bits(), down(x).to_bits(), "{x:e}");
            assert_eq!(up_nz(x).to_bits(), up(x).to_bits(), "{x:e}");
        }
        assert!(down_nz(f64::NAN).is_nan() && up_nz(f64::NAN).is_nan());
    }
}
