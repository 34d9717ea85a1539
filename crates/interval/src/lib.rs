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
//! * Basic operations `+ − × ÷ sqrt` are correctly rounded by IEEE 754: the computed value `r̃`
//!   satisfies `|r̃ − r| ≤ ½ ulp(r̃)`. Hence `r ∈ [next_down(r̃), next_up(r̃)]`; we take the lower
//!   bound as `next_down` of the rounded lower endpoint and the upper bound as `next_up` of the
//!   rounded upper endpoint. Results that are exact (e.g. integers, zero) may still be widened by
//!   one ulp: valid, at most 1 ulp from tightest.
//! * Elementary functions come from the `libm` crate (a port of musl/FreeBSD msun), whose
//!   documented error is below 1 ulp for `sin cos exp log atan2`. We pad their results by two ulps
//!   (one for the function's error, one for safety) and clamp to the function's known range
//!   (e.g. `[-1, 1]` for sine).
//! * Monotone pieces: each unary function is evaluated at interval endpoints on monotone pieces
//!   and extrema (e.g. `sin` reaching ±1) are detected with an outward-rounded enclosure of
//!   `x / (π/2)`, so that a doubt always produces the wider answer.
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
mod elementary;
mod ibox;
mod interval;
mod reverse;
pub mod round;

pub use ibox::IntervalBox;
pub use interval::Interval;
pub use reverse::*;
pub use round::{down, up};
