//! setloc's HC4 ring benchmark, hand-written over the [`inari`] crate's intervals.
//!
//! One forward-backward (HC4) pass of `x² + y² ∈ [1, 1.01]`, the constraint that
//! `crates/ctc/benches/engine.rs` contracts with setloc's `CtcHc4`, so that
//! `bench/compare_inari.sh` can time both in the same run. This package is outside the main
//! workspace (its own empty `[workspace]`) because inari only compiles with
//! `RUSTFLAGS=-Ctarget-cpu=haswell` or newer, flags the main workspace and CI must never use.

use inari::{Interval, const_interval};

/// The box: `[x, y]`.
pub type Box2 = [Interval; 2];

/// The ring's target, `x² + y² ∈ [1, 1.01]`.
pub const RING: Interval = const_interval!(1.0, 1.01);

/// The benchmark box, `x = [0.5, 1.5]`, `y = [-0.2, 0.3]` (as in setloc's bench).
pub const BOX: Box2 = [const_interval!(0.5, 1.5), const_interval!(-0.2, 0.3)];

/// Reverse of `z = x²`: `x ∩ (√z ∪ −√z)`, the hull of `x ∩ √z` and `x ∩ −√z` (inari has no
/// reverse operations). inari's `sqrt` already restricts `z` to its domain `[0, +∞]`. When `x`
/// is on one side of 0, the other piece is empty and is not computed (same result).
#[inline]
pub fn sqr_rev(z: Interval, x: Interval) -> Interval {
    let r = z.sqrt();
    if x.inf() > 0.0 {
        x.intersection(r)
    } else if x.sup() < 0.0 {
        x.intersection(-r)
    } else {
        x.intersection(r).convex_hull(x.intersection(-r))
    }
}

/// One HC4 pass of `x² + y² ∈ [1, 1.01]` on `b`, in place; the box becomes empty (both
/// components) if the constraint has no solution in it. An empty box stays empty.
#[inline]
pub fn hc4_ring(b: &mut Box2) {
    let [x, y] = *b;
    // Forward.
    let a = x.sqr();
    let c = y.sqr();
    let s = (a + c).intersection(RING);
    if s.is_empty() {
        *b = [Interval::EMPTY; 2];
        return;
    }
    // Backward: a ∩= s − c, c ∩= s − a (with the new a), then the squares.
    let a = a.intersection(s - c);
    let c = c.intersection(s - a);
    let (x, y) = (sqr_rev(a, x), sqr_rev(c, y));
    *b = if x.is_empty() || y.is_empty() {
        [Interval::EMPTY; 2]
    } else {
        [x, y]
    };
}
