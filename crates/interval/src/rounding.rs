//! Rounding back-ends: the same interval algorithms over two ways of rounding a bound.
//!
//! [`Portable`] is the crate's default: IEEE 754 round-to-nearest, stepped outward in floating
//! point (or made exact with an FMA; see [`crate::round`]). It runs everywhere and is what every
//! [`Interval`] method uses.
//!
//! [`Avx512`] rounds each bound **in hardware**: AVX-512's scalar instructions carry their own
//! rounding mode (`vaddsd {rd-sae}`: "embedded rounding", no change to the FPU control word),
//! so `a + b` rounded down is one instruction, exact (the largest double `≤ a + b`), as fast as
//! a plain add. The outward step of the portable path costs four more floating-point
//! operations per bound, dependent on each other (measured: `+ × ÷ sqr add_rev` 1.3–1.9×
//! faster here, the ring's HC4 1.7×; `cargo bench -p setloc-interval --bench ops`,
//! `cargo bench -p setloc-ctc --bench engine`). It exists
//! only where the CPU has AVX-512F, found at run time ([`Avx512::detect`]); setloc is still
//! built with no target-cpu flags.
//!
//! Interval algorithms written once, generically over [`Rounding`], serve both: the provided
//! methods (`add`, `mul`, `sqr_rev`, …) are the crate's own operations, instantiated with the
//! back-end's primitives. A caller runs a hot loop on the fastest back-end with
//! [`Avx512::run`], which compiles the loop (a [`RoundingTask`]) with AVX-512 enabled.
//!
//! # Why `unsafe` here, and why it is sound
//! This module is the crate's only `unsafe` code: the rounded operations are one AVX-512
//! instruction each, written as inline assembly (`unsafe`) and run inside a
//! `#[target_feature(enable = "avx512f")]` entry point (`unsafe` to call). Both obligations are
//! the same two facts. First, on a CPU without AVX-512F these are illegal instructions: every
//! one is reached through a value of type [`Avx512`], and that type
//! has exactly one constructor, [`Avx512::detect`], which returns `Some` only after
//! `is_x86_feature_detected!("avx512f")` (CPUID plus the OS's register-state check) said yes.
//! A value is therefore a proof that the instructions exist; it is `Copy` but cannot be forged.
//! On other targets the type is uninhabited. Second, each assembly block tells the compiler
//! exactly what its one instruction does: it reads two `xmm` registers and writes a third,
//! touches no memory, stack or flags (`sae` suppresses the floating-point exception flags too).
//!
//! Embedded rounding obeys the IEEE 754 directed modes exactly, including overflow (rounded
//! toward zero to `±MAX` on the inner side, as [`crate::round`] requires) and subnormals. It
//! assumes the default floating-point environment (no flush-to-zero), as all of Rust does.

use crate::Interval;
use crate::arith;
use crate::reverse;
use crate::round;

/// How an interval operation rounds its bounds outward.
///
/// The primitives return a bound on the exact result of one real operation: `*_down ≤ exact ≤
/// *_up`. `mul_*` use the interval convention `0 × ±∞ = 0`. The provided interval operations
/// are the crate's algorithms on these primitives; each has the contract of the [`Interval`]
/// method or reverse function of the same name.
pub trait Rounding: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// `a + b` rounded towards −∞.
    fn add_down(self, a: f64, b: f64) -> f64;
    /// `a + b` rounded towards +∞.
    fn add_up(self, a: f64, b: f64) -> f64;
    /// `a × b` rounded towards −∞ (`0 × ±∞ = 0`).
    fn mul_down(self, a: f64, b: f64) -> f64;
    /// `a × b` rounded towards +∞ (`0 × ±∞ = 0`).
    fn mul_up(self, a: f64, b: f64) -> f64;
    /// `a ÷ b` rounded towards −∞ (`b ≠ 0`).
    fn div_down(self, a: f64, b: f64) -> f64;
    /// `a ÷ b` rounded towards +∞ (`b ≠ 0`).
    fn div_up(self, a: f64, b: f64) -> f64;
    /// `√a` rounded towards −∞ (`a ≥ 0`).
    fn sqrt_down(self, a: f64) -> f64;
    /// `√a` rounded towards +∞ (`a ≥ 0`).
    fn sqrt_up(self, a: f64) -> f64;

    /// `a − b` rounded towards −∞.
    #[inline(always)]
    fn sub_down(self, a: f64, b: f64) -> f64 {
        self.add_down(a, -b)
    }
    /// `a − b` rounded towards +∞.
    #[inline(always)]
    fn sub_up(self, a: f64, b: f64) -> f64 {
        self.add_up(a, -b)
    }
    /// `max(x·x rounded towards −∞, 0)`.
    #[inline(always)]
    fn sqr_down0(self, x: f64) -> f64 {
        round::fmax(self.mul_down(x, x), 0.0)
    }
    /// `x·x` rounded towards +∞.
    #[inline(always)]
    fn sqr_up(self, x: f64) -> f64 {
        self.mul_up(x, x)
    }

    /// [`Interval::add`].
    #[inline(always)]
    fn add(self, x: Interval, y: Interval) -> Interval {
        arith::add_with(self, x, y)
    }
    /// [`Interval::sub`].
    #[inline(always)]
    fn sub(self, x: Interval, y: Interval) -> Interval {
        arith::sub_with(self, x, y)
    }
    /// [`Interval::mul`].
    #[inline(always)]
    fn mul(self, x: Interval, y: Interval) -> Interval {
        arith::mul_with(self, x, y)
    }
    /// [`Interval::div`].
    #[inline(always)]
    fn div(self, x: Interval, y: Interval) -> Interval {
        arith::div_with(self, x, y)
    }
    /// [`Interval::sqr`].
    #[inline(always)]
    fn sqr(self, x: Interval) -> Interval {
        arith::sqr_with(self, x)
    }
    /// [`Interval::sqrt`].
    #[inline(always)]
    fn sqrt(self, x: Interval) -> Interval {
        arith::sqrt_with(self, x)
    }
    /// [`crate::add_rev`].
    #[inline(always)]
    fn add_rev(self, z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
        reverse::add_rev_with(self, z, x, y)
    }
    /// [`crate::sub_rev`].
    #[inline(always)]
    fn sub_rev(self, z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
        reverse::sub_rev_with(self, z, x, y)
    }
    /// [`crate::mul_rev`].
    #[inline(always)]
    fn mul_rev(self, z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
        reverse::mul_rev_with(self, z, x, y)
    }
    /// [`crate::div_rev`].
    #[inline(always)]
    fn div_rev(self, z: Interval, x: Interval, y: Interval) -> (Interval, Interval) {
        reverse::div_rev_with(self, z, x, y)
    }
    /// [`crate::sqr_rev`].
    #[inline(always)]
    fn sqr_rev(self, z: Interval, x: Interval) -> Interval {
        reverse::sqr_rev_with(self, z, x)
    }
    /// [`crate::sqr_rev`] for a `z` that is empty or has no negative point, such as a
    /// narrowed square: the same set, one operation fewer (a bound may differ in the sign of
    /// a zero).
    #[inline(always)]
    fn sqr_rev_nonneg(self, z: Interval, x: Interval) -> Interval {
        reverse::sqr_rev_nonneg_with(self, z, x)
    }
    /// [`crate::sqrt_rev`].
    #[inline(always)]
    fn sqrt_rev(self, z: Interval, x: Interval) -> Interval {
        reverse::sqrt_rev_with(self, z, x)
    }
}

/// The default back-end: round-to-nearest stepped outward (see [`crate::round`]). Every
/// [`Interval`] method uses it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Portable;

impl Rounding for Portable {
    #[inline(always)]
    fn add_down(self, a: f64, b: f64) -> f64 {
        round::add_down(a, b)
    }
    #[inline(always)]
    fn add_up(self, a: f64, b: f64) -> f64 {
        round::add_up(a, b)
    }
    #[inline(always)]
    fn mul_down(self, a: f64, b: f64) -> f64 {
        round::mul_down(a, b)
    }
    #[inline(always)]
    fn mul_up(self, a: f64, b: f64) -> f64 {
        round::mul_up(a, b)
    }
    #[inline(always)]
    fn div_down(self, a: f64, b: f64) -> f64 {
        round::div_down(a, b)
    }
    #[inline(always)]
    fn div_up(self, a: f64, b: f64) -> f64 {
        round::div_up(a, b)
    }
    #[inline(always)]
    fn sqrt_down(self, a: f64) -> f64 {
        round::sqrt_down(a)
    }
    #[inline(always)]
    fn sqrt_up(self, a: f64) -> f64 {
        round::sqrt_up(a)
    }
    #[inline(always)]
    fn sqr_down0(self, x: f64) -> f64 {
        round::sqr_down0(x)
    }
    // Products have a faster portable path (one outward step for the min and the max of the
    // four products, instead of a directed rounding of each).
    #[inline(always)]
    fn mul(self, x: Interval, y: Interval) -> Interval {
        x.mul(y)
    }
}

/// A job to run on some [`Rounding`] back-end, compiled once per back-end: see [`Avx512::run`].
///
/// `run` must be `#[inline(always)]` (and so should everything it calls in its hot loop) so
/// that it is compiled inside the AVX-512 entry point, where the hardware roundings inline.
pub trait RoundingTask {
    /// What the job returns.
    type Output;
    /// The job, on back-end `r`.
    fn run<R: Rounding>(self, r: R) -> Self::Output;
}

/// The environment variable that turns the hardware back-end off for the whole process
/// (any value but empty or `0`): every result is then the same on every machine, bit for bit
/// (the hardware roundings are tighter by up to an ulp per bound, so results can differ in
/// the last bits between machines with and without AVX-512).
pub const PORTABLE_ENV: &str = "SETLOC_PORTABLE_ROUNDING";

/// The back-end hot loops should use: [`Avx512`] where the CPU has it, unless
/// [`PORTABLE_ENV`] is set. Read once per process.
pub fn preferred() -> Option<Avx512> {
    static PREFERRED: std::sync::OnceLock<Option<Avx512>> = std::sync::OnceLock::new();
    *PREFERRED.get_or_init(|| {
        if portable_forced(std::env::var_os(PORTABLE_ENV).as_deref()) {
            None
        } else {
            Avx512::detect()
        }
    })
}

/// Whether a value of [`PORTABLE_ENV`] turns the hardware back-end off.
fn portable_forced(value: Option<&std::ffi::OsStr>) -> bool {
    value.is_some_and(|v| !v.is_empty() && v != "0")
}

/// Runs `task` on [`Avx512`] if `hw` is `Some`, else on [`Portable`]. Either way the task is
/// compiled in a function of its own (so the caller stays small: often a tail call).
#[inline(always)]
pub fn run_fastest<T: RoundingTask>(hw: Option<Avx512>, task: T) -> T::Output {
    #[inline(never)]
    fn portable<T: RoundingTask>(task: T) -> T::Output {
        task.run(Portable)
    }
    match hw {
        Some(hw) => hw.run(task),
        None => portable(task),
    }
}

pub use hw::Avx512;

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)] // see the module doc: every call is guarded by an `Avx512` value
mod hw {
    use super::{Rounding, RoundingTask};
    use crate::Interval;
    use crate::round::{fmax, fmin};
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
}

#[cfg(not(target_arch = "x86_64"))]
mod hw {
    use super::{Rounding, RoundingTask};

    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    enum Never {}

    /// Hardware directed rounding (AVX-512 embedded rounding): x86-64 only. On this target
    /// no value exists ([`Avx512::detect`] returns `None`).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub struct Avx512(Never);

    impl Avx512 {
        /// Always `None` on this target.
        #[inline]
        pub fn detect() -> Option<Avx512> {
            None
        }

        /// Unreachable on this target (no value exists).
        #[inline(always)]
        pub fn run<T: RoundingTask>(self, _task: T) -> T::Output {
            match self.0 {}
        }
    }

    impl Rounding for Avx512 {
        fn add_down(self, _: f64, _: f64) -> f64 {
            match self.0 {}
        }
        fn add_up(self, _: f64, _: f64) -> f64 {
            match self.0 {}
        }
        fn mul_down(self, _: f64, _: f64) -> f64 {
            match self.0 {}
        }
        fn mul_up(self, _: f64, _: f64) -> f64 {
            match self.0 {}
        }
        fn div_down(self, _: f64, _: f64) -> f64 {
            match self.0 {}
        }
        fn div_up(self, _: f64, _: f64) -> f64 {
            match self.0 {}
        }
        fn sqrt_down(self, _: f64) -> f64 {
            match self.0 {}
        }
        fn sqrt_up(self, _: f64) -> f64 {
            match self.0 {}
        }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::round::{down, up};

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

    #[test]
    fn the_environment_variable_turns_the_hardware_off_unless_empty_or_zero() {
        use std::ffi::OsStr;
        assert!(!portable_forced(None));
        assert!(!portable_forced(Some(OsStr::new(""))));
        assert!(!portable_forced(Some(OsStr::new("0"))));
        assert!(portable_forced(Some(OsStr::new("1"))));
        assert!(portable_forced(Some(OsStr::new("yes"))));
    }

    #[test]
    fn run_fastest_runs_the_task_on_the_back_end_given() {
        struct Name;
        impl RoundingTask for Name {
            type Output = String;
            #[inline(always)]
            fn run<R: Rounding>(self, r: R) -> String {
                format!("{r:?}")
            }
        }
        assert_eq!(run_fastest(None, Name), "Portable");
        if let Some(hw) =
            setloc_testkit::avx512_or_skip("run_fastest (AVX-512 part)", Avx512::detect())
        {
            assert!(run_fastest(Some(hw), Name).starts_with("Avx512"));
        }
    }
}
