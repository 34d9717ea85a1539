//! [`Avx512`] where there is no AVX-512 (targets other than x86-64): an uninhabited type.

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
