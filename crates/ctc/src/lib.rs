//! # setloc-ctc — contractor programming on interval boxes
//!
//! The constraint engine of setloc, usable on its own for any set-inversion problem (it knows
//! nothing about drones): the Rust counterpart of Codac's core.
//!
//! * [`Contractor`]: one trait, `contract(&mut self, &mut IntervalBox)`, with combinators
//!   [`Contractor::and`] ([`CtcInter`]), [`Contractor::or`] ([`CtcUnion`]),
//!   [`Contractor::fixpoint`] ([`CtcFixpoint`]), [`CtcSubset`] (act on some dimensions),
//!   [`CtcQInter`] (q-relaxed intersection, for outliers), [`CtcRelaxed`] (the same over
//!   groups of constraints of one compiled tape, with the full contractor where the outliers
//!   are known).
//! * [`Expr`] → [`CtcHc4`]: expressions built by operator overloading, compiled **once** into
//!   a flat, topologically sorted tape where shared sub-expressions are evaluated once;
//!   HC4-revise (forward then backward) over a preallocated workspace, so a contraction
//!   allocates nothing.
//! * On the same compiled tape, composed after HC4 with `&` into a [`CtcTape`]: [`CtcCentred`]
//!   (the mean-value form of each constraint) and [`CtcJoint`] (all linearisations together by
//!   preconditioned interval Gauss–Seidel, with row combinations by least squares or by small
//!   linear programs, [`Combination`]), e.g.
//!   `CtcHc4::new(&cs, n) & CtcCentred::new() & CtcJoint::new(Combination::LinearPrograms)`.
//! * [`CtcDist`]: the hand-written distance constraint `‖a − b‖ = d` (2-D / 3-D).
//! * [`Paver`] / [`pave`]: SIVIA returning a [`Subpaving`], with eps per dimension ([`Eps`]),
//!   pluggable [`Bisector`], a budget on the boxes processed, an eps floor ([`eps_floor`]),
//!   and a multithreaded variant returning the same set.
//!
//! Why hand-written: no Rust crate offers contractors or pavers (inari stops at arithmetic).
//!
//! The compiled tape, its operators and the linear solvers are internals (a hidden
//! `internal` module for the workspace's other crates); the tape's module doc says how to add
//! an operator (one entry in its table).
//!
//! ```
//! use setloc_ctc::{pave, CtcHc4, Eps, Expr};
//! use setloc_interval::{Interval, IntervalBox};
//! let (x, y) = (Expr::var(0), Expr::var(1));
//! let mut ring = CtcHc4::new(&[(x.sqr() + y.sqr(), Interval::new(1.0, 1.01))], 2);
//! let x0 = IntervalBox::new(&[Interval::new(-2.0, 2.0), Interval::new(-2.0, 2.0)]);
//! let sp = pave(&x0, &mut ring, &Eps::uniform(0.01, 2)).unwrap();
//! assert!(sp.hull()[0].sup() < 1.02);
//! ```

mod bisector;
mod contractor;
mod ctc_centred;
mod ctc_dist;
mod ctc_fixpoint;
mod ctc_hc4;
mod ctc_inter;
mod ctc_joint;
mod ctc_qinter;
mod ctc_relaxed;
mod ctc_subset;
mod ctc_tape;
mod ctc_union;
mod expr;
mod linear;
mod paver;
mod subpaving;
mod tape;
#[cfg(test)]
mod test_rng;

pub use bisector::{Bisector, Eps, LargestFirst, LargestScaled};
pub use contractor::Contractor;
pub use ctc_centred::CtcCentred;
pub use ctc_dist::{CtcDist, Term};
pub use ctc_fixpoint::CtcFixpoint;
pub use ctc_hc4::CtcHc4;
pub use ctc_inter::CtcInter;
pub use ctc_joint::CtcJoint;
pub use ctc_qinter::CtcQInter;
pub use ctc_relaxed::CtcRelaxed;
pub use ctc_subset::CtcSubset;
pub use ctc_tape::CtcTape;
pub use ctc_union::CtcUnion;
pub use expr::Expr;
pub use linear::Combination;
pub use paver::{DEFAULT_MAX_BOXES, FLOOR_ULPS, Paver, PaverError, eps_floor, pave};
pub use subpaving::{PaveStats, Subpaving};

/// **Not part of the API**: the compiled tape and the linear algebra under the contractors,
/// for the other crates of the setloc workspace (the drone model encloses its ray constraints
/// with [`Tape::enclose`](internal::Tape::enclose)) and for tests and benchmarks that look
/// inside. Hidden from the documentation, with no stability promise: they change with the
/// engine.
#[doc(hidden)]
pub mod internal {
    pub use crate::expr::Node;
    pub use crate::linear::{LinearScratch, precond_gauss_seidel};
    pub use crate::tape::{BinaryOp, Instr, Op, Tape, UnaryOp};
}

/// The README's library example, compiled and run as a doctest so that it stays true.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
