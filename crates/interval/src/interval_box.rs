//! [`IntervalBox`]: a vector of intervals (a box in ℝⁿ), stored inline up to 7 dimensions so
//! that copying a box in a paver does not allocate.

use crate::Interval;
use std::ops::{Index, IndexMut};

/// Dimensions stored inline: with 7 a box is 128 bytes (16 for the tag and length), which the
/// compiler copies with a few vector moves; with 8 every copy became a `memcpy` call, a tenth
/// of a small contraction. setloc's boxes have 3 or 6 dimensions.
const INLINE: usize = 7;

/// A box `[x₁] × … × [xₙ]`. It is empty as soon as one component is empty.
pub struct IntervalBox {
    c: Repr,
}

impl Clone for IntervalBox {
    fn clone(&self) -> Self {
        IntervalBox { c: self.c.clone() }
    }

    /// Reuses a heap box's buffer: contractors keep scratch copies of boxes of any dimension.
    fn clone_from(&mut self, source: &Self) {
        self.c.assign(&source.c);
    }
}

/// Up to [`INLINE`] components in a fixed array (unused entries are [`Interval::ZERO`]), so a
/// clone is one fixed-size copy: `SmallVec`'s clone went through a length-dependent extend
/// with capacity checks, a third of a small HC4 contraction.
///
/// The length is a `usize`, not a `u8`: with a byte the variants shared no layout past the tag
/// (the `Vec` at offset 8 against the array at 8 and a byte at 1), and a box was copied in
/// odd pieces (two overlapping 4-byte moves, three 8-byte ones, 16-byte moves at offsets 31,
/// 47, …) that the next reads of the copy could not take from the store buffer (a clone cost
/// three times as much; `bench/RESULTS.md`). Now the tag and the length fill the first 16
/// bytes, and the intervals are 16-byte aligned chunks.
#[derive(Clone)]
enum Repr {
    Inline { len: usize, c: [Interval; INLINE] },
    Heap(Vec<Interval>),
}

impl Repr {
    /// `clone_from` that copies a heap box into the existing buffer (the derived one allocates).
    fn assign(&mut self, source: &Self) {
        match (self, source) {
            (Repr::Heap(a), Repr::Heap(b)) => a.clone_from(b),
            (a, b) => *a = b.clone(),
        }
    }
}

impl Default for IntervalBox {
    fn default() -> Self {
        IntervalBox::new(&[])
    }
}

impl PartialEq for IntervalBox {
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl IntervalBox {
    /// A box from its components.
    pub fn new(components: &[Interval]) -> Self {
        if components.len() <= INLINE {
            let mut c = [Interval::ZERO; INLINE];
            c[..components.len()].copy_from_slice(components);
            IntervalBox {
                c: Repr::Inline {
                    len: components.len(),
                    c,
                },
            }
        } else {
            IntervalBox {
                c: Repr::Heap(components.to_vec()),
            }
        }
    }

    /// The n-dimensional entire box.
    pub fn entire(n: usize) -> Self {
        if n <= INLINE {
            let mut c = [Interval::ZERO; INLINE];
            c[..n].fill(Interval::ENTIRE);
            IntervalBox {
                c: Repr::Inline { len: n, c },
            }
        } else {
            IntervalBox {
                c: Repr::Heap(vec![Interval::ENTIRE; n]),
            }
        }
    }

    /// Number of dimensions.
    #[inline]
    pub fn len(&self) -> usize {
        self.as_slice().len()
    }

    /// True if the box has no dimension.
    #[inline]
    pub fn is_empty_dims(&self) -> bool {
        self.as_slice().is_empty()
    }

    /// True if some component is empty (the box is the empty set).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.as_slice().iter().any(|i| i.is_empty())
    }

    /// Marks the whole box empty (every component).
    #[inline]
    pub fn set_empty(&mut self) {
        for i in self.as_mut_slice().iter_mut() {
            *i = Interval::EMPTY;
        }
    }

    /// Components as a slice.
    #[inline]
    pub fn as_slice(&self) -> &[Interval] {
        match &self.c {
            Repr::Inline { len, c } => &c[..*len],
            Repr::Heap(v) => v,
        }
    }

    /// Components as a mutable slice.
    #[inline]
    pub fn as_mut_slice(&mut self) -> &mut [Interval] {
        match &mut self.c {
            Repr::Inline { len, c } => &mut c[..*len],
            Repr::Heap(v) => v,
        }
    }

    /// Iterator over the components.
    pub fn iter(&self) -> std::slice::Iter<'_, Interval> {
        self.as_slice().iter()
    }

    /// Widths of all components.
    pub fn widths(&self) -> impl Iterator<Item = f64> + '_ {
        self.as_slice().iter().map(|i| i.wid())
    }

    /// Largest component width.
    pub fn max_wid(&self) -> f64 {
        self.widths().fold(0.0, f64::max)
    }

    /// Midpoint of each component.
    pub fn mid(&self) -> Vec<f64> {
        self.as_slice().iter().map(|i| i.mid()).collect()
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
        p.len() == self.len() && self.as_slice().iter().zip(p).all(|(i, &x)| i.contains(x))
    }

    /// True if `self ⊆ other`.
    pub fn is_subset(&self, other: &IntervalBox) -> bool {
        self.is_empty()
            || self
                .iter()
                .zip(other.as_slice().iter())
                .all(|(a, b)| a.is_subset(*b))
    }

    /// Componentwise intersection, in place.
    pub fn intersect_with(&mut self, other: &IntervalBox) {
        for (a, b) in self.as_mut_slice().iter_mut().zip(other.as_slice().iter()) {
            *a = *a & *b;
        }
    }

    /// Componentwise hull, in place (the hull with an empty box is the other box).
    pub fn hull_with(&mut self, other: &IntervalBox) {
        if other.is_empty() {
            return;
        }
        if self.is_empty() {
            self.clone_from(other);
            return;
        }
        for (a, b) in self.as_mut_slice().iter_mut().zip(other.as_slice().iter()) {
            *a = *a | *b;
        }
    }

    /// Splits dimension `i` at `ratio` of its width.
    pub fn bisect(&self, i: usize, ratio: f64) -> (IntervalBox, IntervalBox) {
        let (l, r) = self[i].bisect(ratio);
        let mut a = self.clone();
        let mut b = self.clone();
        a[i] = l;
        b[i] = r;
        (a, b)
    }

    /// The sub-box made of the given dimensions, in order.
    pub fn project(&self, dims: &[usize]) -> IntervalBox {
        dims.iter().map(|&d| self[d]).collect()
    }
}

impl Index<usize> for IntervalBox {
    type Output = Interval;
    #[inline(always)]
    fn index(&self, i: usize) -> &Interval {
        &self.as_slice()[i]
    }
}

impl IndexMut<usize> for IntervalBox {
    #[inline(always)]
    fn index_mut(&mut self, i: usize) -> &mut Interval {
        &mut self.as_mut_slice()[i]
    }
}

impl std::fmt::Debug for IntervalBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.as_slice().iter()).finish()
    }
}

impl From<Vec<Interval>> for IntervalBox {
    fn from(v: Vec<Interval>) -> Self {
        if v.len() <= INLINE {
            Self::new(&v)
        } else {
            IntervalBox { c: Repr::Heap(v) }
        }
    }
}

impl FromIterator<Interval> for IntervalBox {
    fn from_iter<T: IntoIterator<Item = Interval>>(iter: T) -> Self {
        let mut c = [Interval::ZERO; INLINE];
        let mut it = iter.into_iter();
        for len in 0..=INLINE {
            match it.next() {
                None => {
                    return IntervalBox {
                        c: Repr::Inline { len, c },
                    };
                }
                Some(x) if len < INLINE => c[len] = x,
                Some(x) => {
                    // Too long: spill to the heap.
                    let mut v = c.to_vec();
                    v.push(x);
                    v.extend(it);
                    return IntervalBox { c: Repr::Heap(v) };
                }
            }
        }
        unreachable!("the loop returns by its last iteration")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inline and heap boxes behave alike.
    #[test]
    fn inline_and_heap_boxes() {
        assert!(std::mem::size_of::<IntervalBox>() <= 128);
        for n in [0, 1, INLINE - 1, INLINE, INLINE + 1, 2 * INLINE + 3] {
            let v: Vec<Interval> = (0..n)
                .map(|i| Interval::new(i as f64, i as f64 + 1.0))
                .collect();
            let b = IntervalBox::new(&v);
            assert_eq!(b.as_slice(), &v[..]);
            assert_eq!(b, IntervalBox::from(v.clone()));
            assert_eq!(b, v.iter().copied().collect::<IntervalBox>());
            assert_eq!(b.clone(), b);
            assert_eq!(
                IntervalBox::entire(n).as_slice(),
                &vec![Interval::ENTIRE; n][..]
            );
            let mut c = IntervalBox::default();
            c.clone_from(&b);
            assert_eq!(c, b);
            // Into a box of every other size, inline or heap (the heap one keeps its buffer).
            for m in [0, 3, INLINE, INLINE + 1, 12] {
                let mut d = IntervalBox::entire(m);
                d.clone_from(&b);
                assert_eq!(d, b);
            }
            if n > 0 {
                let (l, r) = b.bisect(n - 1, 0.5);
                assert_eq!(l.len(), n);
                assert_eq!(l[n - 1].sup(), r[n - 1].inf());
                c.set_empty();
                assert!(c.is_empty() && c != b);
            }
        }
    }
}
