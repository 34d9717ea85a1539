//! [`CtcFixpoint`]: repeat a contractor until it stops paying.

use crate::Contractor;
use setloc_interval::IntervalBox;

/// Repeats the inner contractor while some component loses more than `ratio` of its width in
/// a pass (and at most `max_iter` passes). Unlike a volume ratio, this criterion is defined for
/// flat and unbounded boxes. Built by [`Contractor::fixpoint`].
#[derive(Clone, Debug)]
pub struct CtcFixpoint<C> {
    inner: C,
    ratio: f64,
    max_iter: usize,
    before: IntervalBox,
}

impl<C> CtcFixpoint<C> {
    /// Fixpoint of `inner` with relative width gain threshold `ratio` (e.g. 0.01).
    pub fn new(inner: C, ratio: f64) -> Self {
        CtcFixpoint {
            inner,
            ratio,
            max_iter: 50,
            before: IntervalBox::default(),
        }
    }

    /// Caps the number of passes (default 50).
    pub fn max_iter(mut self, n: usize) -> Self {
        self.max_iter = n.max(1);
        self
    }

    /// The inner contractor.
    pub fn inner_mut(&mut self) -> &mut C {
        &mut self.inner
    }
}

/// True if some component of `after` is narrower than `before` by more than `ratio` of its
/// former width (an infinite width that becomes finite counts as progress).
pub(crate) fn shrank(before: &IntervalBox, after: &IntervalBox, ratio: f64) -> bool {
    before.iter().zip(after.iter()).any(|(b, a)| {
        let (wb, wa) = (b.wid(), a.wid());
        if wb.is_infinite() {
            wa.is_finite()
        } else {
            wb - wa > ratio * wb
        }
    })
}

impl<C: Contractor> Contractor for CtcFixpoint<C> {
    fn contract(&mut self, x: &mut IntervalBox) {
        for _ in 0..self.max_iter {
            if x.is_empty() {
                return;
            }
            self.before.clone_from(x);
            self.inner.contract(x);
            if x.is_empty() || !shrank(&self.before, x, self.ratio) {
                return;
            }
        }
    }

    fn involves(&self, dim: usize) -> bool {
        self.inner.involves(dim)
    }
}
