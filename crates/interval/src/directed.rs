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
//!
//! # Without an FMA: outward steps in floating point
//!
//! Where [`EXACT_ROUNDING`] is off, an inexact bound `c̃` is moved outward by [`pred_b`] /
//! [`succ_b`] (Rump, Zimmermann, Boldo, Melquiond, *Computing predecessor and successor in
//! rounding to nearest*, BIT 49, 2009): `c̃ ∓ (φ·|c̃| + η)` with `φ = 2⁻⁵³(1 + 2⁻⁵²)` and
//! `η = 2⁻¹⁰⁷⁴`, four floating-point operations, no branch and no trip through the integer
//! registers (fewer instructions than the bit-stepping [`up`] / [`down`]).
//!
//! Proof sketch, for `c > 0` finite (`c < 0` is the mirror image, rounding to nearest being
//! symmetric; `c = ±0` gives `±η`). Let `2^k ≤ c < 2^(k+1)`, `ulp = ulp(c)`, `u = 2⁻⁵³`; then
//! `u·2^k ≤ ulp/2` (equality for normal `c`). First, `e = fl(φc + η) > ulp/2`: if `φc` is
//! normal, `e ≥ fl(φc) ≥ φc(1 − u) = u·c·(1 + 2u)(1 − u) > u·2^k`; otherwise `φc + η` is rounded
//! with an absolute error of at most `η/2`, so `e ≥ φc + η/2 > u·c ≥ u·2^k`. Now the gap from `c`
//! to `succ(c)` is `ulp`, and the gap down to `pred(c)` is `ulp`, or `ulp/2` at a power of two:
//! both are `< 2e`, so `c + e` lies strictly beyond the midpoint of `c` and `succ(c)`, and `c − e`
//! strictly below that of `pred(c)` and `c`, which round to `≥ succ(c)` and `≤ pred(c)`.
//! (`succ_b(MAX) = +∞`: `e > ulp(MAX)/2` is past the overflow threshold.)
//!
//! How far beyond: `e < 1.5·ulp` (`0.75·ulp` for `pred_b` at a power of two) keeps the result
//! at `succ(c)` exactly, which holds unless `η` is not small against `ulp`, i.e. for
//! `2⁻¹⁰²² ≤ |c| ≤ 2⁻¹⁰²⁰`, where the result can be `succ(succ(c))` (e.g. `e = 3η` rounds
//! `2⁻¹⁰²⁰ − 3η` to even, two steps down). So: the exact neighbour, except **two ulps** in that
//! sliver just above the underflow threshold (the tests below check this over random doubles
//! of every exponent, subnormals and the special values included).
//!
//! Infinities: `+∞ − ∞` would be NaN, so `pred_b` maps `+∞` (a finite result that overflowed)
//! to `MAX` and `succ_b` maps `−∞` to `−MAX`, as [`down`] and [`up`] do; `−∞` stays `−∞` for
//! `pred_b` and `+∞` stays `+∞` for `succ_b`. A NaN (only ever from an empty operand, whose
//! result is then made empty by the other bound) becomes `MAX` resp. `−MAX`: a lower bound `MAX`
//! with an upper bound `≤ −MAX` or NaN is still empty for [`crate::Interval`]'s checks.

/// True where the exact directed roundings are used: targets with a hardware fused
/// multiply-add (aarch64 always; x86-64 only when built with the `fma` target feature).
/// Elsewhere `f64::mul_add` is a library call costing more than the whole interval operation,
/// so `+ − × ÷ √` step one ulp outward unconditionally instead (`pred_b` / `succ_b`) —
/// still valid, at most one ulp from tightest per bound (two in `[2⁻¹⁰²², 2⁻¹⁰²⁰]`), and
/// several times cheaper than the error-free transforms (the HC4 hot loop is made of these
/// operations).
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

/// `φ = 2⁻⁵³·(1 + 2⁻⁵²)` (see the module doc).
const PHI: f64 = f64::from_bits(((1023 - 53) << 52) | 1);

/// `η = 2⁻¹⁰⁷⁴`, the smallest positive subnormal.
const ETA: f64 = f64::from_bits(1);

/// A double `≤ pred(x)` and `≥ pred(pred(x))`, equal to `pred(x)` unless
/// `2⁻¹⁰²² ≤ |x| ≤ 2⁻¹⁰²⁰` (see the module doc); `+∞` and NaN give `MAX`, `−∞` stays.
#[inline(always)]
pub fn pred_b(x: f64) -> f64 {
    // `f64::min` maps NaN (from `x = +∞` or `x` NaN) to `MAX`: one `minsd` against a constant
    // (a hand-written select became a branch once inlined).
    (x - (PHI * x.abs() + ETA)).min(f64::MAX)
}

/// A double `≥ succ(x)` and `≤ succ(succ(x))`, equal to `succ(x)` unless
/// `2⁻¹⁰²² ≤ |x| ≤ 2⁻¹⁰²⁰`; `−∞` and NaN give `−MAX`, `+∞` stays.
#[inline(always)]
pub fn succ_b(x: f64) -> f64 {
    (x + (PHI * x.abs() + ETA)).max(-f64::MAX)
}

/// [`pred_b`] for a result whose zero is exact (a sum): `0` stays `0`, branch-free. For `x ≠ 0`,
/// `|x| ≥ η`, so `min(|x|, η) = η` and this is `pred_b(x)`; for `x = ±0` the step is `0`.
#[inline(always)]
fn pred_b0(x: f64) -> f64 {
    let a = x.abs();
    (x - (PHI * a + a.min(ETA))).min(f64::MAX)
}

/// [`succ_b`] for a result whose zero is exact (see [`pred_b0`]).
#[inline(always)]
fn succ_b0(x: f64) -> f64 {
    let a = x.abs();
    (x + (PHI * a + a.min(ETA))).max(-f64::MAX)
}

/// `1 − 2⁻⁵³`, the predecessor of 1.
const ONE_DOWN: f64 = f64::from_bits(0x3FEF_FFFF_FFFF_FFFF);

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

/// `a + b` rounded towards −∞ (exact directed rounding). NaN if `a + b` is NaN (without an
/// FMA: `MAX`, see [`pred_b`]).
#[inline(always)]
pub fn add_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    if !EXACT_ROUNDING {
        // A zero sum is exact (an underflowing sum is exact: Hauser), so it is not stepped.
        return pred_b0(s);
    }
    fix_down(s, sum_err(a, b, s))
}

/// `a + b` rounded towards +∞.
#[inline(always)]
pub fn add_up(a: f64, b: f64) -> f64 {
    let s = a + b;
    if !EXACT_ROUNDING {
        return succ_b0(s);
    }
    fix_up(s, sum_err(a, b, s))
}

/// `a + b` rounded towards +∞ **exactly** (the smallest double `≥ a + b`) on every target,
/// whatever [`EXACT_ROUNDING`] says: TwoSum's error sign, as [`add_up`] uses with an FMA. For
/// cold code whose bounds are shown to people (a one-ulp step would turn round numbers into
/// odd ones); hot loops use [`add_up`].
pub fn add_up_exact(a: f64, b: f64) -> f64 {
    let s = a + b;
    fix_up(s, sum_err(a, b, s))
}

/// `a − b` rounded towards +∞ exactly, as [`add_up_exact`].
pub fn sub_up_exact(a: f64, b: f64) -> f64 {
    add_up_exact(a, -b)
}

/// `a²` rounded towards +∞ exactly on every target (the fused multiply-add gives the product's
/// error, in software where the CPU has none); cold code, as [`add_up_exact`].
pub fn sqr_up_exact(a: f64) -> f64 {
    if a == 0.0 {
        return 0.0;
    }
    let p = a * a;
    fix_up(p, mul_err(a, a, p))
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
        return pred_b(p);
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
        return succ_b(p);
    }
    fix_up(p, mul_err(a, b, p))
}

/// `max(x·x rounded towards −∞, 0)`: `mul_down(x, x).max(0)`, without the zero test of
/// [`mul_down`] where the outward step does not need it (`x = ±0` gives `pred_b(0) = −η`,
/// which the `max` makes `0`, as `mul_down` would).
#[inline(always)]
pub(crate) fn sqr_down0(x: f64) -> f64 {
    if !EXACT_ROUNDING {
        return fmax(pred_b(x * x), 0.0);
    }
    fmax(mul_down(x, x), 0.0)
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
            pred_b(q)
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
            succ_b(q)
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
        // √0 and √∞ are exact, and stay (NaN stays NaN). For a finite a > 0, s ≥ 2⁻⁵³⁷ is
        // normal, and `s·(1 − 2⁻⁵³)` is its predecessor: with 2^k ≤ s < 2^(k+1), the exact
        // product `s − s·2⁻⁵³` lies in (s − ulp, s − ulp/2] and is nearer to `s − ulp` than to
        // `s`; at s = 2^k it is exactly the predecessor `s − ulp/2`.
        return s * ONE_DOWN;
    }
    fix_down(s, sqrt_err(a, s))
}

/// `√a` rounded towards +∞ (`a ≥ 0`).
#[inline(always)]
pub fn sqrt_up(a: f64) -> f64 {
    let s = a.sqrt();
    if !EXACT_ROUNDING {
        // As in `sqrt_down`: for a finite a > 0, s is normal and `s·φ` (normal too, within
        // a relative 2⁻⁵³ of `s·2⁻⁵³·(1 + 2⁻⁵²)`) lies in (ulp/2, 1.5·ulp): `s + s·φ` rounds
        // to the successor `s + ulp` exactly. √0, √∞ and NaN stay as they are.
        return s + s * PHI;
    }
    fix_up(s, sqrt_err(a, s))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `r` is the smallest double `≥ exact` for an integer `exact` (`|exact| < 2¹²⁰`): `r ≥
    /// exact`, and either `r == exact` or the double below `r` is `< exact`. Every double
    /// involved is an integer (an inexact result is above 2⁵³ in magnitude), so `as i128` is
    /// exact.
    fn is_exact_up(r: f64, exact: i128) -> bool {
        r as i128 >= exact && (r as i128 == exact || (down(r) as i128) < exact)
    }

    #[test]
    fn exact_upward_roundings_are_the_smallest_double_above() {
        let mut next = crate::test_rng::xorshift(0x2545_F491_4F6C_DD1D);
        for k in 0..200_000 {
            // Integer-valued doubles of every size up to 2⁶⁰, signs mixed, some near-cancelling.
            let bits = |n: u64| (n >> (4 + n % 60)) as i64 * if n & 2 == 0 { 1 } else { -1 };
            let (i, j) = (bits(next()), bits(next()));
            let (a, b) = (
                i as f64,
                if k % 7 == 0 {
                    -(i as f64) + 3.0
                } else {
                    j as f64
                },
            );
            let (ia, ib) = (a as i128, b as i128);
            assert!(is_exact_up(add_up_exact(a, b), ia + ib), "{a} + {b}");
            assert!(is_exact_up(sub_up_exact(a, b), ia - ib), "{a} - {b}");
            let s = (i >> 30) as f64; // squares up to 2⁶⁰
            assert!(
                is_exact_up(sqr_up_exact(s), (s as i128) * (s as i128)),
                "{s}²"
            );
        }
        // Overflow: no finite double is above MAX + MAX; the exact −2·MAX has −MAX above it.
        assert_eq!(add_up_exact(f64::MAX, f64::MAX), f64::INFINITY);
        assert_eq!(add_up_exact(-f64::MAX, -f64::MAX), -f64::MAX);
        assert_eq!(sqr_up_exact(0.0), 0.0);
        assert_eq!(sqr_up_exact(f64::INFINITY), f64::INFINITY);
        // Tiny squares whose error underflows are stepped, never rounded down to 0.
        assert!(sqr_up_exact(1e-200) > 0.0);
    }

    /// Doubles of every exponent (random bit patterns, then random mantissas in each binade,
    /// subnormals included) and the special values, as `(x, -x)` pairs.
    fn samples() -> Vec<f64> {
        let mut xs = vec![
            0.0,
            f64::INFINITY,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            f64::from_bits(2),
            f64::from_bits(3),
            f64::MIN_POSITIVE * 2.0,
            f64::MIN_POSITIVE * 4.0,
            1.0,
            0.1,
            3.5e300,
        ];
        let mut next = crate::test_rng::xorshift(0x9E37_79B9_7F4A_7C15);
        for _ in 0..100_000 {
            let x = f64::from_bits(next() & !(1 << 63));
            if !x.is_nan() {
                xs.push(x);
            }
        }
        for e in 0..2047u64 {
            for k in 0..200 {
                let m = match k {
                    0 => 0,
                    1 => 1,
                    2 => (1 << 52) - 1,
                    _ => next() >> 12,
                };
                xs.push(f64::from_bits((e << 52) | m));
            }
        }
        xs.iter().flat_map(|&x| [x, -x]).collect()
    }

    /// The square's lower bound is `mul_down(x, x).max(0)` bit for bit.
    #[test]
    fn square_down_as_product() {
        for x in samples() {
            let product = fmax(mul_down(x, x), 0.0);
            assert_eq!(sqr_down0(x).to_bits(), product.to_bits(), "{x:e}");
        }
    }

    #[test]
    fn float_steps_bracket_the_neighbours() {
        // 2⁻¹⁰²² ≤ |x| ≤ 2⁻¹⁰²⁰: the only place where a step may go two ulps.
        let sliver = |x: f64| (f64::MIN_POSITIVE..=4.0 * f64::MIN_POSITIVE).contains(&x.abs());
        let mut two = 0;
        for x in samples() {
            let (p, s) = (pred_b(x), succ_b(x));
            let (dp, us) = (down(x), up(x));
            assert!(p <= dp && p >= down(dp), "pred_b({x:e}) = {p:e}");
            assert!(s >= us && s <= up(us), "succ_b({x:e}) = {s:e}");
            if !sliver(x) {
                // (Compared as numbers: `succ_b(−η)` is `+0` where `up` gives `−0`.)
                assert_eq!(p, dp, "pred_b({x:e})");
                assert_eq!(s, us, "succ_b({x:e})");
            } else if p != dp || s != us {
                two += 1;
            }
        }
        assert!(
            two > 0,
            "the two-ulp sliver is real (else tighten the docs)"
        );
        assert_eq!(pred_b(f64::INFINITY), f64::MAX);
        assert_eq!(pred_b(f64::NEG_INFINITY), f64::NEG_INFINITY);
        assert_eq!(succ_b(f64::NEG_INFINITY), -f64::MAX);
        assert_eq!(succ_b(f64::INFINITY), f64::INFINITY);
        assert_eq!(pred_b(f64::NAN), f64::MAX);
        assert_eq!(succ_b(f64::NAN), -f64::MAX);
        assert_eq!(succ_b(f64::MAX), f64::INFINITY);
        assert_eq!(pred_b(-f64::MAX), f64::NEG_INFINITY);
        for x in samples() {
            if x != 0.0 {
                assert_eq!(pred_b0(x).to_bits(), pred_b(x).to_bits(), "{x:e}");
                assert_eq!(succ_b0(x).to_bits(), succ_b(x).to_bits(), "{x:e}");
            }
        }
        for z in [0.0, -0.0] {
            assert!(pred_b0(z) == 0.0 && succ_b0(z) == 0.0);
        }
        for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            assert_eq!(pred_b0(x).to_bits(), pred_b(x).to_bits(), "{x:e}");
            assert_eq!(succ_b0(x).to_bits(), succ_b(x).to_bits(), "{x:e}");
        }
        assert_eq!(pred_b(0.0), -f64::from_bits(1));
        assert_eq!(succ_b(-0.0), f64::from_bits(1));
    }

    /// Without an FMA the square roots step exactly one ulp: the predecessor and successor
    /// of the rounded root, bit for bit; `√0`, `√∞` exact.
    #[test]
    fn sqrt_steps_are_the_neighbours() {
        for x in samples()
            .into_iter()
            .filter(|x| *x > 0.0 && *x < f64::INFINITY)
        {
            let s = x.sqrt();
            let (lo, hi) = (sqrt_down(x), sqrt_up(x));
            assert!(lo <= s && s <= hi);
            if !EXACT_ROUNDING {
                assert_eq!(lo.to_bits(), down(s).to_bits(), "sqrt_down({x:e})");
                assert_eq!(hi.to_bits(), up(s).to_bits(), "sqrt_up({x:e})");
            }
        }
        for x in [0.0, f64::INFINITY] {
            assert_eq!((sqrt_down(x), sqrt_up(x)), (x, x));
        }
        assert!(sqrt_down(f64::NAN).is_nan() && sqrt_up(f64::NAN).is_nan());
    }
}
