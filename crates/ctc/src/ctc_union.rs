//! [`CtcUnion`]: the hull of two contractions of the same box (union of their sets).

use crate::Contractor;
use setloc_interval::IntervalBox;

/// `a ∪ b`: contracts a copy with each and keeps the hull. Built by [`Contractor::or`].
#[derive(Clone, Debug)]
pub struct CtcUnion<A, B> {
    a: A,
    b: B,
    scratch: IntervalBox,
}

impl<A, B> CtcUnion<A, B> {
    /// Union of `a` and `b`.
    pub fn new(a: A, b: B) -> Self {
        CtcUnion {
            a,
            b,
            scratch: IntervalBox::default(),
        }
    }
}

impl<A: Contractor, B: Contractor> Contractor for CtcUnion<A, B> {
    fn contract(&mut self, x: &mut IntervalBox) {
        if x.is_empty() {
            return;
        }
        self.scratch.clone_from(x);
        self.a.contract(x);
        self.b.contract(&mut self.scratch);
        x.hull_with(&self.scratch);
    }

    fn involves(&self, dim: usize) -> bool {
        // A dimension only one side narrows can still shrink the union's hull.
        self.a.involves(dim) || self.b.involves(dim)
    }
}
