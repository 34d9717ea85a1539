//! The [`Contractor`] trait.

use setloc_interval::IntervalBox;

/// A contractor narrows a box without removing any point of the set it represents.
///
/// **Law** (tested for every contractor with random boxes and random feasible points): if a
/// point `p ∈ x` satisfies the constraint, then `p ∈ contract(x)`. Emptiness is a state of the
/// box ([`IntervalBox::is_empty`]), not an error.
///
/// ## Why `&mut self`
/// `contract(&mut self, …)` lets a contractor keep its own scratch space (a tape's value arena,
/// gradients) and never allocate per call. Parallel paving therefore clones one contractor per
/// worker (`Clone + Send`) instead of sharing one behind a lock or passing scratch around; a
/// tape's immutable instruction list is shared between clones through an `Arc`, so a clone costs
/// one small allocation per worker, not per box.
pub trait Contractor {
    /// Contracts `x` in place.
    fn contract(&mut self, x: &mut IntervalBox);

    /// Whether the constraint involves box dimension `dim` (default: yes). The paver never
    /// bisects a dimension that no contractor can narrow (bisecting it only multiplies boxes).
    fn involves(&self, dim: usize) -> bool {
        let _ = dim;
        true
    }

    /// An inner test: true only if **every** point of `x` satisfies the constraint, so that no
    /// contraction of `x`, or of a box inside it, can remove anything. `false` means unknown
    /// (the default). [`crate::CtcQInter::focus`] uses it to skip the parts that hold on a
    /// whole neighbourhood of boxes.
    fn holds_everywhere(&self, x: &IntervalBox) -> bool {
        let _ = x;
        false
    }

    /// Intersection `self ∩ other` (both applied in sequence).
    fn and<C: Contractor>(self, other: C) -> crate::CtcInter<Self, C>
    where
        Self: Sized,
    {
        crate::CtcInter::new(self, other)
    }

    /// Union `self ∪ other` (the hull of both contractions of the same box).
    fn or<C: Contractor>(self, other: C) -> crate::CtcUnion<Self, C>
    where
        Self: Sized,
    {
        crate::CtcUnion::new(self, other)
    }

    /// Repeats `self` until no component shrinks by more than `ratio` of its width.
    fn fixpoint(self, ratio: f64) -> crate::CtcFixpoint<Self>
    where
        Self: Sized,
    {
        crate::CtcFixpoint::new(self, ratio)
    }
}

impl<C: Contractor + ?Sized> Contractor for &mut C {
    fn contract(&mut self, x: &mut IntervalBox) {
        (**self).contract(x)
    }
    fn involves(&self, dim: usize) -> bool {
        (**self).involves(dim)
    }
    fn holds_everywhere(&self, x: &IntervalBox) -> bool {
        (**self).holds_everywhere(x)
    }
}

impl<C: Contractor + ?Sized> Contractor for Box<C> {
    fn contract(&mut self, x: &mut IntervalBox) {
        (**self).contract(x)
    }
    fn involves(&self, dim: usize) -> bool {
        (**self).involves(dim)
    }
    fn holds_everywhere(&self, x: &IntervalBox) -> bool {
        (**self).holds_everywhere(x)
    }
}

/// An n-ary intersection of boxed contractors (for lists whose length is known at run time).
impl Contractor for Vec<Box<dyn Contractor + Send>> {
    fn contract(&mut self, x: &mut IntervalBox) {
        for c in self.iter_mut() {
            if x.is_empty() {
                return;
            }
            c.contract(x);
        }
    }
    fn involves(&self, dim: usize) -> bool {
        self.iter().any(|c| c.involves(dim))
    }
}
