//! [`RangeToBase`]: the UWB distance to a base station.

use super::PoseExprs;
use setloc_ctc::Expr;
use setloc_interval::Interval;

/// `‖p − b‖ ∈ [d]`, written as `‖p − b‖² ∈ [d]²` (no square root to invert).
pub struct RangeToBase;

impl RangeToBase {
    /// `(expression, target)` for a measured range `d` to the base station at `base`; one per
    /// measured station.
    pub fn constraint(pose: &PoseExprs, base: [f64; 3], d: Interval) -> (Expr, Interval) {
        let [x, y, z] = pose.position();
        let e = (x - base[0]).sqr() + (y - base[1]).sqr() + (z - base[2]).sqr();
        (e, (d & Interval::POSITIVE).sqr())
    }
}
