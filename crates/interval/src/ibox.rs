//! [`IntervalBox`]: a vector of intervals (a box in ℝⁿ), stored inline up to 8 dimensions so
//! that copying a box in a paver does not allocate.

use crate::Interval;
use smallvec::SmallVec;
use std::ops::{Index, IndexMut};

/// A box `[x₁] × … × [xₙ]`. It is empty as soon as one component is empty.
#[derive(Clone, PartialEq, Default)]
pub struct IntervalBox {
    c: SmallVec<[Interval; 8]>,
}

impl IntervalBox {
    /// A box from its components.
    pub fn new(components: &[Interval]) -> Self {
        IntervalBox {
            c: SmallVec::from_slice(components),
        }
    }

    /// The n-dimensional entire box.
    pub fn entire(n: usize) -> Self {
        IntervalBox {
            c: SmallVec::from_elem(Interval::ENTIRE, n),
        }
    }

    /// Number of dimensions.
    #[inline]
    pub fn len(&self) -> usize {
        self.c.len()
    }

    /// True if the box has no dimension.
    #[inline]
    pub fn is_empty_dims(&self) -> bool {
        self.c.is_empty()
    }

    /// True if some component is empty (the box is the empty set).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.c.iter().any(|i| i.is_empty())
    }

    /// Marks the whole box empty (every component).
    #[inline]
    pub fn set_empty(&mut self) {
        for i in self.c.iter_mut() {
            *i = Interval::EMPTY;
        }
    }

    /// Components as a slice.
    #[inline]
    pub fn as_slice(&self) -> &[Interval] {
        &self.c
    }

    /// Components as a mutable slice.
    #[inline]
    pub fn as_mut_slice(&mut self) -> &mut [Interval] {
        &mut self.c
    }

    /// Iterator over the components.
    pub fn iter(&self) -> std::slice::Iter<'_, Interval> {
        self.c.iter()
    }

    /// Widths of all components.
    pub fn widths(&self) -> impl Iterator<Item = f64> + '_ {
        self.c.iter().map(|i| i.wid())
    }

    /// Largest component width.
    pub fn max_wid(&self) -> f64 {
        self.widths().fold(0.0, f64::max)
    }

    /// Midpoint of each component.
    pub fn mid(&self) -> Vec<f64> {
        self.c.iter().map(|i| i.mid()).collect()
    }

    /// Volume (product of widths); 0 for an empty box.
    pub fn volume(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            self.widths().product()
        }
    }

    /// True if the point lies in the box.
    pub fn contains(&self, p: &[f64]) -> bool {
        p.len() == self.len() && self.c.iter().zip(p).all(|(i, &x)| i.contains(x))
    }

    /// True if `self ⊆ other`.
    pub fn is_subset(&self, other: &IntervalBox) -> bool {
        self.is_empty()
            || self
                .c
                .iter()
                .zip(other.c.iter())
                .all(|(a, b)| a.is_subset(*b))
    }

    /// Componentwise intersection, in place.
    pub fn intersect_with(&mut self, other: &IntervalBox) {
        for (a, b) in self.c.iter_mut().zip(other.c.iter()) {
            *a = *a & *b;
        }
    }

    /// Componentwise hull, in place (the hull with an empty box is the other box).
    pub fn hull_with(&mut self, other: &IntervalBox) {
        if other.is_empty() {
            return;
        }
        if self.is_empty() {
            self.c.clone_from(&other.c);
            return;
        }
        for (a, b) in self.c.iter_mut().zip(other.c.iter()) {
            *a = *a | *b;
        }
    }

    /// Splits dimension `i` at `ratio` of its width.
    pub fn bisect(&self, i: usize, ratio: f64) -> (IntervalBox, IntervalBox) {
        let (l, r) = self.c[i].bisect(ratio);
        let mut a = self.clone();
        let mut b = self.clone();
        a.c[i] = l;
        b.c[i] = r;
        (a, b)
    }

    /// The sub-box made of the given dimensions, in order.
    pub fn project(&self, dims: &[usize]) -> IntervalBox {
        IntervalBox {
            c: dims.iter().map(|&d| self.c[d]).collect(),
        }
    }
}

impl Index<usize> for IntervalBox {
    type Output = Interval;
    #[inline(always)]
    fn index(&self, i: usize) -> &Interval {
        &self.c[i]
    }
}

impl IndexMut<usize> for IntervalBox {
    #[inline(always)]
    fn index_mut(&mut self, i: usize) -> &mut Interval {
        &mut self.c[i]
    }
}

impl std::fmt::Debug for IntervalBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.c.iter()).finish()
    }
}

impl From<Vec<Interval>> for IntervalBox {
    fn from(v: Vec<Interval>) -> Self {
        IntervalBox {
            c: SmallVec::from_vec(v),
        }
    }
}

impl FromIterator<Interval> for IntervalBox {
    fn from_iter<T: IntoIterator<Item = Interval>>(iter: T) -> Self {
        IntervalBox {
            c: iter.into_iter().collect(),
        }
    }
}
