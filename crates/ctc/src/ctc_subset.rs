//! [`CtcSubset`]: run a contractor on some dimensions of a larger box (projection).

use crate::Contractor;
use setloc_interval::IntervalBox;

/// Applies `inner`, written over a box of `dims.len()` dimensions, to the dimensions `dims` of a
/// larger box (in that order), leaving the others untouched.
#[derive(Clone, Debug)]
pub struct CtcSubset<C> {
    inner: C,
    dims: Vec<usize>,
    sub: IntervalBox,
}

impl<C> CtcSubset<C> {
    /// `inner` acting on `dims` of the outer box.
    pub fn new(inner: C, dims: &[usize]) -> Self {
        CtcSubset {
            inner,
            dims: dims.to_vec(),
            sub: IntervalBox::entire(dims.len()),
        }
    }
}

impl<C: Contractor> Contractor for CtcSubset<C> {
    fn contract(&mut self, x: &mut IntervalBox) {
        if x.is_empty() {
            return;
        }
        for (k, &d) in self.dims.iter().enumerate() {
            self.sub[k] = x[d];
        }
        self.inner.contract(&mut self.sub);
        if self.sub.is_empty() {
            x.set_empty();
            return;
        }
        for (k, &d) in self.dims.iter().enumerate() {
            x[d] = self.sub[k];
        }
    }

    fn involves(&self, dim: usize) -> bool {
        self.dims
            .iter()
            .position(|&d| d == dim)
            .is_some_and(|k| self.inner.involves(k))
    }
}
