//! Rounding back-ends: the same interval algorithms over two ways of rounding a bound.
//!
//! [`Portable`] is the crate's default: IEEE 754 round-to-nearest, stepped outward in floating
//! point (or made exact with an FMA; see [`crate::directed`]). It runs everywhere and is what every
//! [`Interval`] method uses.
//!
//! [`Avx512`] rounds each bound **in hardware**: AVX-512's scalar instructions carry their own
//! rounding mode (`vaddsd {rd-sae}`: "embedded rounding", no change to the FPU control word),
//! so `a + b` rounded down is one instruction, exact (the largest double `≤ a + b`), as fast as
//! a plain add. The outward step of the portable path costs four more floating-point
//! operations per bound, dependent on each other (`bench/RESULTS.md` has the measured gain).
//! It exists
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
//! toward zero to `±MAX` on the inner side, as [`crate::directed`] requires) and subnormals. It
//! assumes the default floating-point environment (no flush-to-zero), as all of Rust does.
//!
//! One back-end a file: [`Portable`] (`portable.rs`), [`Avx512`] (`avx512.rs` on x86-64,
//! `fallback.rs`, an uninhabited type, elsewhere); this file has the trait and the choice of
//! back-end at run time.

use crate::Interval;
use crate::arith;
use crate::directed;
use crate::reverse;

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)] // see the module doc: every call is guarded by an `Avx512` value
mod avx512;
#[cfg(not(target_arch = "x86_64"))]
mod fallback;
mod portable;

#[cfg(target_arch = "x86_64")]
pub use avx512::Avx512;
#[cfg(not(target_arch = "x86_64"))]
pub use fallback::Avx512;
pub use portable::Portable;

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
        directed::fmax(self.mul_down(x, x), 0.0)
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

#[cfg(test)]
mod tests {
    use super::*;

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
