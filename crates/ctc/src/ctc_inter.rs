//! [`CtcInter`]: apply two contractors in sequence (intersection of their sets).

use crate::Contractor;
use setloc_interval::IntervalBox;

/// `a ∩ b`: contracts with `a`, then with `b`. Built by [`Contractor::and`].
#[derive(Clone, Debug)]
pub struct CtcInter<A, B> {
    a: A,
    b: B,
}

impl<A, B> CtcInter<A, B> {
    /// Intersection of `a` and `b`.
    pub fn new(a: A, b: B) -> Self {
        CtcInter { a, b }
    }

    /// The two parts.
    pub fn parts_mut(&mut self) -> (&mut A, &mut B) {
        (&mut self.a, &mut self.b)
    }
}

impl<A: Contractor, B: Contractor> Contractor for CtcInter<A, B> {
    fn contract(&mut self, x: &mut IntervalBox) {
        self.a.contract(x);
        if !x.is_empty() {
            self.b.contract(x);
        }
    }

    fn involves(&self, dim: usize) -> bool {
        self.a.involves(dim) || self.b.involves(dim)
    }
}
