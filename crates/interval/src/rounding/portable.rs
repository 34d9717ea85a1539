//! [`Portable`]: round-to-nearest stepped outward, on every CPU.

use super::Rounding;
use crate::Interval;
use crate::directed;

/// The default back-end: round-to-nearest stepped outward (see `directed.rs`). Every
/// [`Interval`] method uses it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Portable;

impl Rounding for Portable {
    #[inline(always)]
    fn add_down(self, a: f64, b: f64) -> f64 {
        directed::add_down(a, b)
    }
    #[inline(always)]
    fn add_up(self, a: f64, b: f64) -> f64 {
        directed::add_up(a, b)
    }
    #[inline(always)]
    fn mul_down(self, a: f64, b: f64) -> f64 {
        directed::mul_down(a, b)
    }
    #[inline(always)]
    fn mul_up(self, a: f64, b: f64) -> f64 {
        directed::mul_up(a, b)
    }
    #[inline(always)]
    fn div_down(self, a: f64, b: f64) -> f64 {
        directed::div_down(a, b)
    }
    #[inline(always)]
    fn div_up(self, a: f64, b: f64) -> f64 {
        directed::div_up(a, b)
    }
    #[inline(always)]
    fn sqrt_down(self, a: f64) -> f64 {
        directed::sqrt_down(a)
    }
    #[inline(always)]
    fn sqrt_up(self, a: f64) -> f64 {
        directed::sqrt_up(a)
    }
    #[inline(always)]
    fn sqr_down0(self, x: f64) -> f64 {
        directed::sqr_down0(x)
    }
    // Products have a faster portable path (one outward step for the min and the max of the
    // four products, instead of a directed rounding of each).
    #[inline(always)]
    fn mul(self, x: Interval, y: Interval) -> Interval {
        x.mul(y)
    }
}
