//! [`Avx512`]: hardware directed rounding (AVX-512 embedded rounding), x86-64 only; see the
//! parent module's doc for why its `unsafe` is sound.

use super::{Rounding, RoundingTask};
use crate::Interval;
use crate::directed::{fmax, fmin};
/// Hardware directed rounding (AVX-512 embedded rounding). A value exists only on a CPU
/// with AVX-512F: see [`Avx512::detect`] and the module doc.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Avx512 {
    _proof: (),
}

impl Avx512 {
    /// `Some` iff this CPU (and OS) supports AVX-512F. Cheap after the first call (the
    /// standard library caches the answer).
    #[inline]
    pub fn detect() -> Option<Avx512> {
        if std::is_x86_feature_detected!("avx512f") {
            Some(Avx512 { _proof: () })
        } else {
            None
        }
    }

    /// Runs `task` compiled with AVX-512 enabled (so that the hardware roundings, and the
    /// interval code around them, inline into one loop).
    #[inline(always)]
    pub fn run<T: RoundingTask>(self, task: T) -> T::Output {
        #[target_feature(enable = "avx512f")]
        fn entry<T: RoundingTask>(hw: Avx512, task: T) -> T::Output {
            task.run(hw)
        }
        // SAFETY: `self` exists, so AVX-512F was detected on this CPU (module doc).
        unsafe { entry(self, task) }
    }
}

/// One scalar operation with embedded rounding, as one instruction of inline assembly.
///
/// Not the `_mm_*_round_sd` intrinsics: they take vectors, and the compiler zeroed the
/// upper lane of each operand first (a `vmovq` per operand, on the critical path), though
/// only lane 0 is read.
macro_rules! rounded {
    ($insn:literal, $mode:literal, $a:expr, $b:expr) => {{
        let (a, b): (f64, f64) = ($a, $b);
        let r: f64;
        // SAFETY: only used in methods of `Avx512`, whose receiver proves the feature
        // (module doc). The instruction reads two registers and writes one: no memory,
        // no stack, no flags (`sae` suppresses every floating-point exception).
        unsafe {
            std::arch::asm!(
                concat!($insn, " {r}, {a}, {b}, {{", $mode, "}}"),
                r = lateout(xmm_reg) r,
                a = in(xmm_reg) a,
                b = in(xmm_reg) b,
                options(pure, nomem, nostack, preserves_flags),
            );
        }
        r
    }};
}

impl Rounding for Avx512 {
    #[inline(always)]
    fn add_down(self, a: f64, b: f64) -> f64 {
        rounded!("vaddsd", "rd-sae", a, b)
    }
    #[inline(always)]
    fn add_up(self, a: f64, b: f64) -> f64 {
        rounded!("vaddsd", "ru-sae", a, b)
    }
    // The subtraction itself, not `a + (−b)`: the same result (IEEE 754 defines them
    // alike, signed zeros included), without the sign flip on the critical path.
    #[inline(always)]
    fn sub_down(self, a: f64, b: f64) -> f64 {
        rounded!("vsubsd", "rd-sae", a, b)
    }
    #[inline(always)]
    fn sub_up(self, a: f64, b: f64) -> f64 {
        rounded!("vsubsd", "ru-sae", a, b)
    }
    #[inline(always)]
    fn mul_down(self, a: f64, b: f64) -> f64 {
        if a == 0.0 || b == 0.0 {
            return 0.0;
        }
        rounded!("vmulsd", "rd-sae", a, b)
    }
    #[inline(always)]
    fn mul_up(self, a: f64, b: f64) -> f64 {
        if a == 0.0 || b == 0.0 {
            return 0.0;
        }
        rounded!("vmulsd", "ru-sae", a, b)
    }
    #[inline(always)]
    fn div_down(self, a: f64, b: f64) -> f64 {
        rounded!("vdivsd", "rd-sae", a, b)
    }
    #[inline(always)]
    fn div_up(self, a: f64, b: f64) -> f64 {
        rounded!("vdivsd", "ru-sae", a, b)
    }
    #[inline(always)]
    fn sqrt_down(self, a: f64) -> f64 {
        // `vsqrtsd r, a, b` takes the root of `b` (and the upper lane of `a`).
        rounded!("vsqrtsd", "rd-sae", a, a)
    }
    #[inline(always)]
    fn sqrt_up(self, a: f64) -> f64 {
        rounded!("vsqrtsd", "ru-sae", a, a)
    }
    #[inline(always)]
    fn sqr_down0(self, x: f64) -> f64 {
        // x·x ≥ 0 rounded down is ≥ 0 (an underflow rounds to +0): no zero test needed.
        rounded!("vmulsd", "rd-sae", x, x)
    }
    #[inline(always)]
    fn sqr_up(self, x: f64) -> f64 {
        // No `0 × ∞` in a square: no zero test needed.
        rounded!("vmulsd", "ru-sae", x, x)
    }

    #[inline(always)]
    fn mul(self, x: Interval, y: Interval) -> Interval {
        let (a, b, c, d) = (x.lo, x.hi, y.lo, y.hi);
        // Four finite bounds (so both operands are non-empty): the eight directed
        // products, branch-free (`0 × finite` needs no convention); the exact product set
        // lies between the least rounded-down and the greatest rounded-up corner.
        let m = fmax(fmax(a.abs(), b.abs()), fmax(c.abs(), d.abs()));
        if m < f64::INFINITY {
            let lo = |u: f64, v: f64| rounded!("vmulsd", "rd-sae", u, v);
            let hi = |u: f64, v: f64| rounded!("vmulsd", "ru-sae", u, v);
            return Interval {
                lo: fmin(fmin(lo(a, c), lo(a, d)), fmin(lo(b, c), lo(b, d))),
                hi: fmax(fmax(hi(a, c), hi(a, d)), fmax(hi(b, c), hi(b, d))),
            };
        }
        crate::arith::mul_with(self, x, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Interval;
    use crate::directed::{down, up};

    /// Random doubles of every exponent (bit patterns), of ordinary sizes, and the special
    /// values.
    fn samples() -> Vec<f64> {
        let mut xs = vec![
            0.0,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            1.0,
            0.1,
            3.0,
            f64::INFINITY,
        ];
        let mut next = crate::test_rng::xorshift(0x9e37_79b9_7f4a_7c15);
        for k in 0..600 {
            let s = next();
            xs.push(if k % 2 == 0 {
                f64::from_bits(s >> 1) // any exponent, NaN patterns filtered below
            } else {
                (s >> 11) as f64 / (1u64 << 40) as f64
            });
        }
        xs.retain(|x| !x.is_nan());
        let neg: Vec<f64> = xs.iter().map(|x| -x).collect();
        xs.extend(neg);
        xs
    }

    /// The exact directed roundings of `computed` given the sign of `exact − computed`.
    fn expect(computed: f64, err: f64) -> (f64, f64) {
        let lo = if err < 0.0 { down(computed) } else { computed };
        let hi = if err > 0.0 { up(computed) } else { computed };
        (lo, hi)
    }

    /// Below this the residuals below may underflow, so those cases are not checked exactly.
    const TINY: f64 = 1e-280;

    #[test]
    fn hardware_roundings_are_the_exact_directed_roundings() {
        let Some(hw) = setloc_testkit::avx512_or_skip(
            "hardware_roundings_are_the_exact_directed_roundings",
            Avx512::detect(),
        ) else {
            return;
        };
        let xs = samples();
        let mut checked = 0usize;
        for &a in &xs {
            for &b in xs.iter().step_by(7) {
                // Sum: TwoSum's error is exact when the sum is finite.
                let s = a + b;
                if s.is_finite() {
                    let bb = s - a;
                    let e = (a - (s - bb)) + (b - bb);
                    let (lo, hi) = expect(s, e);
                    assert_eq!(
                        (hw.add_down(a, b), hw.add_up(a, b)),
                        (lo, hi),
                        "{a:e} + {b:e}"
                    );
                    // The subtraction of −b, bit for bit (signed zeros included).
                    let bits = |(x, y): (f64, f64)| (x.to_bits(), y.to_bits());
                    assert_eq!(
                        bits((hw.sub_down(a, -b), hw.sub_up(a, -b))),
                        bits((hw.add_down(a, b), hw.add_up(a, b))),
                        "{a:e} − {:e}",
                        -b
                    );
                    checked += 1;
                }
                // Product: the FMA residual (correctly rounded, in software if need be) has
                // the sign of the error unless it underflows.
                let p = a * b;
                if p.is_finite() && p.abs() > TINY {
                    let (lo, hi) = expect(p, a.mul_add(b, -p));
                    assert_eq!(
                        (hw.mul_down(a, b), hw.mul_up(a, b)),
                        (lo, hi),
                        "{a:e} × {b:e}"
                    );
                    checked += 1;
                }
                // Quotient: `a − q·b` has the sign of `(a/b − q)·sign(b)`.
                let q = a / b;
                if q.is_finite() && q.abs() > TINY && a.abs() > TINY && b.is_finite() {
                    let r = (-q).mul_add(b, a);
                    let (lo, hi) = expect(q, if b > 0.0 { r } else { -r });
                    assert_eq!(
                        (hw.div_down(a, b), hw.div_up(a, b)),
                        (lo, hi),
                        "{a:e} / {b:e}"
                    );
                    checked += 1;
                }
            }
            // Square: as the product (no `0 × ∞` to special-case).
            assert_eq!(
                (hw.sqr_down0(a).max(0.0), hw.sqr_up(a)),
                (hw.mul_down(a, a).max(0.0), hw.mul_up(a, a)),
                "{a:e}²"
            );
            // Square root: `a − s²` has the sign of `√a − s`.
            if a > TINY && a.is_finite() {
                let s = a.sqrt();
                let (lo, hi) = expect(s, (-s).mul_add(s, a));
                assert_eq!((hw.sqrt_down(a), hw.sqrt_up(a)), (lo, hi), "√{a:e}");
            }
        }
        assert!(checked > 100_000, "only {checked} cases checked");
        // The special cases the interval code relies on.
        assert_eq!(hw.add_down(f64::MAX, f64::MAX), f64::MAX); // overflow: inner side
        assert_eq!(hw.add_up(f64::MAX, f64::MAX), f64::INFINITY);
        assert_eq!(hw.add_up(-f64::MAX, -f64::MAX), -f64::MAX);
        assert_eq!(hw.mul_down(0.0, f64::INFINITY), 0.0); // 0 × ∞ = 0
        assert_eq!(hw.mul_up(f64::NEG_INFINITY, 0.0), 0.0);
        assert_eq!(
            hw.add_up(f64::from_bits(1), f64::from_bits(1)),
            f64::from_bits(2)
        );
        assert_eq!(hw.mul_up(f64::from_bits(1), 0.5), f64::from_bits(1)); // underflow, up
        assert_eq!(hw.mul_down(f64::from_bits(1), 0.5), 0.0);
        assert_eq!(hw.sqr_down0(f64::from_bits(1)), 0.0);
        assert_eq!((hw.sqrt_down(4.0), hw.sqrt_up(4.0)), (2.0, 2.0)); // exact stays exact
        assert_eq!(hw.sqrt_down(2.0).next_up(), hw.sqrt_up(2.0)); // one ulp apart
    }

    /// The interval operations on the hardware back-end are within the portable ones (each
    /// bound is the tightest). That they contain the exact results is the exactness test
    /// above for the primitives, and the ITF1788 test for the operations.
    #[test]
    fn hardware_interval_operations_are_within_the_portable_ones() {
        let Some(hw) = setloc_testkit::avx512_or_skip(
            "hardware_interval_operations_are_within_the_portable_ones",
            Avx512::detect(),
        ) else {
            return;
        };
        let xs: Vec<f64> = samples()
            .into_iter()
            .filter(|x| x.is_finite())
            .step_by(5)
            .collect();
        let iv = |i: usize, j: usize| Interval::new(xs[i].min(xs[j]), xs[i].max(xs[j]));
        let n = xs.len();
        for k in 0..4000 {
            let x = iv(k % n, (k * 7 + 3) % n);
            let y = iv((k * 13 + 1) % n, (k * 31 + 5) % n);
            let z = iv((k * 17 + 2) % n, (k * 3 + 11) % n);
            let pairs = [
                (hw.add(x, y), x + y),
                (hw.sub(x, y), x - y),
                (hw.mul(x, y), x * y),
                (hw.div(x, y), x / y),
                (hw.sqr(x), x.sqr()),
                (hw.sqrt(x), x.sqrt()),
                (hw.sqr_rev(z, x), crate::sqr_rev(z, x)),
                (hw.sqrt_rev(z, x), crate::sqrt_rev(z, x)),
                (hw.add_rev(z, x, y).0, crate::add_rev(z, x, y).0),
                (hw.sub_rev(z, x, y).1, crate::sub_rev(z, x, y).1),
                (hw.mul_rev(z, x, y).0, crate::mul_rev(z, x, y).0),
                (hw.div_rev(z, x, y).1, crate::div_rev(z, x, y).1),
            ];
            for (op, (h, p)) in pairs.into_iter().enumerate() {
                assert!(
                    p.is_superset(h),
                    "op {op}: {x:?} {y:?} {z:?}: {h:?} ⊄ {p:?}"
                );
            }
        }
    }
}
