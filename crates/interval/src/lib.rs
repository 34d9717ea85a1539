//! # setloc-interval — rigorous interval arithmetic on `f64`
//!
//! The bottom layer of setloc: closed intervals of doubles with **outward rounding on every
//! operation**, the reverse (backward) operations that HC4 contractors need, and [`IntervalBox`],
//! a small vector of intervals. It knows nothing about robots or contractors.
//!
//! ## Why hand-written
//! `inari` is the reference Rust interval library, but it refuses to build without
//! `-Ctarget-cpu=haswell` and needs GMP/MPFR (C) for its elementary functions. setloc must build
//! on stable Rust, on x86-64 and aarch64 alike, with no C and no target flags. So this crate uses
//! only IEEE 754 `f64` operations in round-to-nearest mode and widens results outward.
//!
//! ## Proof sketch of containment
//! Every operation must return an interval containing the exact (real) result of the
//! set-based operation (IEEE 1788 "set-based flavor" semantics: the hull of `{f(a, b)}` over the
//! points of the operands where `f` is defined). Nothing here changes the FPU rounding mode.
//!
//! * **Basic operations `+ − × ÷ √ sqr`**: IEEE 754 round-to-nearest gives `r̃` with
//!   `|r − r̃| ≤ ½ ulp`, so `r ∈ [next_down(r̃), next_up(r̃)]`. Two modes, chosen at compile time
//!   (`EXACT_ROUNDING` in `directed.rs`):
//!   - with a hardware fused multiply-add (aarch64; x86-64 built with `fma`), bounds are
//!     *tightest*: an error-free transform gives the sign of `r − r̃` (TwoSum for sums, one
//!     `mul_add` residual for products, quotients and square roots) and we step one ulp only
//!     when `r̃` is on the wrong side (unconditionally where the residual could underflow);
//!   - elsewhere (`mul_add` is then a library call dearer than the whole operation) every
//!     inexact bound is stepped one ulp outward, in floating point (`r̃ ∓ (φ|r̃| + η)`, Rump et
//!     al. 2009): valid, at most one ulp from tightest, two for results of magnitude in
//!     `[2⁻¹⁰²², 2⁻¹⁰²⁰]` just above the underflow threshold (square roots: always one). Exact
//!     zeros stay exact (a zero sum is exact; a zero product is exact when an operand is zero).
//!     See `directed.rs`.
//! * **Hardware rounding** (`rounding/`): on CPUs with AVX-512F (detected at run time; no
//!   target flags), hot loops can run the same algorithms for `+ − × ÷ √ sqr` and their
//!   reverses on the `Avx512` back-end, whose instructions carry their own directed rounding
//!   mode: each bound is then the exact directed rounding in one instruction (tightest, and
//!   faster: `bench/RESULTS.md`). [`Interval`]'s methods always round portably. The engine
//!   (`setloc-ctc`) uses it; it is not part of this crate's API (see below).
//! * **Interval rules** follow IEEE 1788: `0 × ∞ = 0` inside interval products; division is the
//!   hull over the non-zero divisors (`[1, 2] / [0, 4] = [0.25, +∞]`, `[0, 0] / y = [0, 0]`,
//!   `x / [0, 0] = ∅`); the empty set propagates; signed zeros denote the same point.
//! * **`powi`**: bounds by binary exponentiation with directed roundings of non-negative
//!   factors (monotone), so each bound is within `2·log₂ n` ulps; `x⁻ⁿ` is the intersection of
//!   `1 / xⁿ` and `(1 / x)ⁿ`, both valid.
//! * **Elementary functions** `exp ln sin cos atan2` (and `asin acos` inside the reverse
//!   operations) come from the `libm` crate (a port of musl/FreeBSD msun), which is *faithful*
//!   (error < 1 ulp) for these functions. We step its results two ulps outward (one would do;
//!   the second is a safety margin) and clamp to the known range. Exact special values are
//!   returned exactly (`e⁰ = 1`, `ln 1 = 0`, `sin 0 = 0`, `atan2(0, x > 0) = 0`). The oracle
//!   tests measure libm against a correctly rounded big-float library.
//! * **Monotone pieces**: unary functions are evaluated at endpoints of monotone pieces.
//!   `sin`/`cos` find interior extrema with an outward enclosure of `x / (π/2)` for
//!   `|x| ≤ 2²⁰`; for larger arguments (any size up to `f64::MAX`: libm's argument reduction is
//!   exact) the interval is cut into pieces narrower than 3 < π and an extremum is inside a
//!   piece iff the derivative's sign differs at its ends (a faithful result never has the wrong
//!   sign; an exact-zero answer, which cannot happen, would give `[-1, 1]`).
//! * **Reverse operations** (HC4 backward steps) intersect the operand with an outer enclosure
//!   of the preimage, so they never remove a feasible point (see [`reverse`](crate#reverse)).
//!
//! Everything is checked by the tests: ITF1788 (IEEE 1788 conformance vectors: every result
//! must contain the standard's), an arbitrary-precision oracle (astro-float) on random and hard
//! cases (huge trig arguments, subnormals, infinities, signed zeros), and property tests of
//! every forward and reverse operation.
//!
//! ## Accuracy summary
//! | operations | accuracy per bound |
//! | --- | --- |
//! | `+ − × ÷ recip sqr sqrt` | tightest with FMA or on the AVX-512 back-end, else ≤ 1 ulp (≤ 2 for `\|r\| ∈ [2⁻¹⁰²², 2⁻¹⁰²⁰]`) |
//! | `neg abs min max`, set ops | tightest |
//! | `powi(n)` | tightest for `\|n\| ≤ 2`, else ≤ `2·log₂\|n\|` ulps |
//! | `exp ln sin cos atan2` | ≤ 3 ulps (2 ulps padding around a faithful libm result) |
//! | `sqr_rev abs_rev mul_rev div_rev add_rev sub_rev min_rev max_rev` | hull of the tightest pieces |
//! | `sin_rev cos_rev` | ≤ a few ulps for bounds up to `10¹²` in magnitude; beyond, that bound is kept |
//! | `powi_rev` | few ulps (roots verified by directed powers) |
//! | `atan2_rev` | valid, not tightest (polar projections) |
//!
//! ## Reverse
//! See the functions re-exported from the `reverse` module: `add_rev`, `sub_rev`, `mul_rev`,
//! `div_rev`, `div_rev_hull`, `sqr_rev`, `sqrt_rev`, `abs_rev`, `powi_rev`, `exp_rev`,
//! `ln_rev`, `sin_rev`, `cos_rev`, `atan2_rev`, `min_rev`, `max_rev`, `neg_rev`.
//!
//! ## Scope of the API
//! The API is [`Interval`], [`IntervalBox`] and the reverse operations. The rounding
//! back-ends, the directed roundings and the tape's two-array interval vector are internals
//! of the workspace, gathered in a hidden `internal` module (see its doc).
//!
//! ## Conventions
//! * The empty set is a value ([`Interval::EMPTY`]); every operation on it returns it.
//! * Names follow IEEE 1788 in Rust casing: `inf sup mid rad wid mag mig intersection
//!   convex_hull sqr sqrt powi sin cos atan2`, reverse operations `sqr_rev`, `mul_rev`, …
//!
//! ```
//! use setloc_interval::Interval;
//! let x = Interval::new(1.0, 2.0);
//! let y = x * x - x; // dependency: wider than the true range [0, 2]
//! assert!(y.contains(0.0) && y.contains(2.0));
//! assert!((x.sqr() - x).is_superset(Interval::new(0.0, 2.0)));
//! ```

mod arith;
mod bound_arrays;
mod directed;
mod elementary;
mod interval;
mod interval_box;
mod reverse;
mod rounding;
#[cfg(test)]
mod test_rng;

pub use interval::Interval;
pub use interval_box::IntervalBox;
pub use reverse::*;

/// **Not part of the API**: the internals that other crates of the setloc workspace use (the
/// expression tape's workspace layout, the rounding back-ends its hot loops are generic over,
/// the directed roundings of `f64` operations), and the tests and benchmarks that look inside.
/// Hidden from the documentation, with no stability promise: they change with the engine.
#[doc(hidden)]
pub mod internal {
    pub use crate::bound_arrays::{IntervalSliceMasked, IntervalVec};
    pub use crate::directed::{EXACT_ROUNDING, add_up_exact, down, sqr_up_exact, sub_up_exact, up};
    pub use crate::rounding::{
        Avx512, PORTABLE_ENV, Portable, Rounding, RoundingTask, preferred, run_fastest,
    };
}
