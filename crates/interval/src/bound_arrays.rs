//! [`IntervalVec`]: a vector of intervals stored as two arrays of bounds.

use crate::Interval;

/// `$copy`, compiled once for each length 1 to 7 (a box's inline capacity) and once for the
/// others: in each arm the compiler knows `$len`, so the copy loop there is unrolled into
/// straight-line code, chosen by one jump.
macro_rules! by_length {
    ($len:expr, $copy:expr) => {
        match $len {
            1 => $copy,
            2 => $copy,
            3 => $copy,
            4 => $copy,
            5 => $copy,
            6 => $copy,
            7 => $copy,
            _ => $copy,
        }
    };
}

/// A vector of intervals stored as separate lower- and upper-bound arrays (struct of arrays).
///
/// Meant for interpreters' workspaces where each step reads results the previous steps have
/// just written: an operation's bounds are computed (and stored) one by one, and reading an
/// `Interval` back from an array of `Interval`s is one 16-byte load that the processor cannot
/// forward from two pending 8-byte stores (a store-forwarding stall of about a dozen cycles,
/// per operand). Separate arrays make every access a scalar one. Every element is a valid
/// interval, since only [`Interval`]s are ever stored.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IntervalVec {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl IntervalVec {
    /// `n` copies of `x`.
    pub fn from_elem(x: Interval, n: usize) -> Self {
        IntervalVec {
            lo: vec![x.lo; n],
            hi: vec![x.hi; n],
        }
    }

    /// Number of intervals.
    #[inline]
    pub fn len(&self) -> usize {
        self.lo.len()
    }

    /// True if there are no intervals.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.lo.is_empty()
    }

    /// Interval `i`.
    ///
    /// # Panics
    /// If `i ≥ len()`.
    #[inline(always)]
    pub fn get(&self, i: usize) -> Interval {
        Interval {
            lo: self.lo[i],
            hi: self.hi[i],
        }
    }

    /// Sets interval `i`.
    ///
    /// # Panics
    /// If `i ≥ len()`.
    #[inline(always)]
    pub fn set(&mut self, i: usize, x: Interval) {
        self.lo[i] = x.lo;
        self.hi[i] = x.hi;
    }

    /// A view for interpreters, indexed modulo the length, which must be a power of two (see
    /// [`IntervalSliceMasked`]).
    ///
    /// # Panics
    /// If `len()` is not a power of two.
    #[inline(always)]
    pub fn as_masked_view(&mut self) -> IntervalSliceMasked<'_> {
        let n = self.lo.len();
        // (A constant message: formatting `n` kept it alive in a register across hot loops.)
        assert!(
            n.is_power_of_two(),
            "masked view of a length not a power of two"
        );
        IntervalSliceMasked {
            lo: &mut self.lo[..],
            hi: &mut self.hi[..n],
            mask: n - 1,
        }
    }

    /// Appends an interval.
    pub fn push(&mut self, x: Interval) {
        self.lo.push(x.lo);
        self.hi.push(x.hi);
    }

    /// Copies `xs` into the first `xs.len()` intervals; true if none of them is empty.
    ///
    /// # Panics
    /// If `xs.len() > len()`.
    #[inline(always)]
    pub fn load(&mut self, xs: &[Interval]) -> bool {
        let n = xs.len();
        let mut empty = false;
        for ((x, lo), hi) in xs.iter().zip(&mut self.lo[..n]).zip(&mut self.hi[..n]) {
            *lo = x.lo;
            *hi = x.hi;
            empty |= x.lo > x.hi;
        }
        !empty
    }

    /// [`IntervalVec::load`] for a hot loop: boxes of up to 7 intervals (an
    /// [`crate::IntervalBox`]'s inline capacity) are copied by straight-line code chosen by
    /// their length (one jump); the loop's bounds checks, counter and per-element branch were
    /// a sixth of a two-variable HC4 contraction.
    ///
    /// # Panics
    /// If `xs.len() > len()`.
    #[inline(always)]
    pub fn load_nonempty(&mut self, xs: &[Interval]) -> bool {
        by_length!(xs.len(), self.load(xs))
    }

    /// [`IntervalVec::store`] for a hot loop that discards an empty box: false if some interval
    /// is empty (the copy may then be incomplete). Unrolled by length as
    /// [`IntervalVec::load_nonempty`].
    ///
    /// # Panics
    /// If `xs.len() > len()`.
    #[inline(always)]
    pub fn store_nonempty(&self, xs: &mut [Interval]) -> bool {
        by_length!(xs.len(), {
            let n = xs.len();
            let mut ok = true;
            for ((x, &lo), &hi) in xs.iter_mut().zip(&self.lo[..n]).zip(&self.hi[..n]) {
                // A branch per interval: without it the unrolled copy is vectorised, and its
                // 16-byte loads of two bounds just stored one by one stall (see the type's
                // doc), 15 % of a ring contraction.
                if lo > hi {
                    ok = false;
                    break;
                }
                *x = Interval { lo, hi };
            }
            ok
        })
    }

    /// Copies the first `xs.len()` intervals into `xs` (the converse of [`IntervalVec::load`]);
    /// true if none of them is empty.
    ///
    /// # Panics
    /// If `xs.len() > len()`.
    #[inline]
    pub fn store(&self, xs: &mut [Interval]) -> bool {
        let n = xs.len();
        let mut empty = false;
        for ((x, &lo), &hi) in xs.iter_mut().zip(&self.lo[..n]).zip(&self.hi[..n]) {
            *x = Interval { lo, hi };
            empty |= lo > hi;
        }
        !empty
    }

    /// True if some interval in `range` is empty.
    ///
    /// # Panics
    /// If the range is out of bounds.
    #[inline]
    pub fn any_empty(&self, range: std::ops::Range<usize>) -> bool {
        any_empty(&self.lo[range.clone()], &self.hi[range])
    }

    /// The intervals, in order.
    pub fn iter(&self) -> impl Iterator<Item = Interval> + '_ {
        self.lo
            .iter()
            .zip(&self.hi)
            .map(|(&lo, &hi)| Interval { lo, hi })
    }
}

/// A mutable view of an [`IntervalVec`] of `2^k` intervals whose accesses take the index modulo
/// `2^k` (one `and`): the compiler sees every access in bounds, so it checks none. An index
/// below the length (an interpreter's slot numbers, validated when its program was built)
/// is unchanged by the mask; a larger one would wrap instead of panicking.
#[derive(Debug)]
pub struct IntervalSliceMasked<'a> {
    lo: &'a mut [f64],
    hi: &'a mut [f64],
    /// `len − 1`.
    mask: usize,
}

impl IntervalSliceMasked<'_> {
    /// Number of intervals (a power of two).
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.mask + 1
    }

    /// Always false (a power of two is at least 1).
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// `len() − 1`, to mask other arrays of the same length with (see [`Self::get`]).
    #[inline(always)]
    pub fn mask(&self) -> usize {
        self.mask
    }

    /// Interval `i mod len()`.
    #[inline(always)]
    pub fn get(&self, i: usize) -> Interval {
        let i = i & self.mask;
        Interval {
            lo: self.lo[i],
            hi: self.hi[i],
        }
    }

    /// Sets interval `i mod len()`.
    #[inline(always)]
    pub fn set(&mut self, i: usize, x: Interval) {
        let i = i & self.mask;
        self.lo[i] = x.lo;
        self.hi[i] = x.hi;
    }

    /// True if some interval in `range` is empty.
    ///
    /// # Panics
    /// If the range is out of bounds.
    #[inline]
    pub fn any_empty(&self, range: std::ops::Range<usize>) -> bool {
        any_empty(&self.lo[range.clone()], &self.hi[range])
    }
}

/// True if some pair of bounds is crossed (an empty interval).
#[inline]
fn any_empty(lo: &[f64], hi: &[f64]) -> bool {
    lo.iter().zip(hi).any(|(l, h)| l > h)
}

impl From<&[Interval]> for IntervalVec {
    fn from(xs: &[Interval]) -> Self {
        IntervalVec {
            lo: xs.iter().map(|x| x.lo).collect(),
            hi: xs.iter().map(|x| x.hi).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let xs = [Interval::new(1.0, 2.0), Interval::EMPTY, Interval::ENTIRE];
        let mut v = IntervalVec::from(&xs[..]);
        assert_eq!(v.iter().collect::<Vec<_>>(), xs);
        assert!(v.any_empty(0..3) && !v.any_empty(2..3));
        assert!(!v.load(&xs[..2]) && v.load(&xs[2..]));
        assert_eq!(v.get(0), Interval::ENTIRE);
        v.set(1, Interval::ZERO);
        v.push(Interval::POSITIVE);
        assert_eq!(v.len(), 4);
        assert_eq!(v.get(1), Interval::ZERO);
        assert_eq!(v.get(3), Interval::POSITIVE);
        v.set(0, Interval::EMPTY);
        assert!(v.any_empty(0..1) && !v.any_empty(1..4));
        assert_eq!(v.get(0), Interval::EMPTY);
        let mut m = v.as_masked_view();
        m.set(5, Interval::ZERO); // 5 mod 4
        assert!(m.len() == 4 && m.mask() == 3 && !m.is_empty());
        assert_eq!(m.get(1), Interval::ZERO);
        assert!(m.any_empty(0..1) && !m.any_empty(1..4));
    }

    /// Every length, unrolled (1 to 7) or not: the copy round-trips, and an empty interval
    /// anywhere is reported, loading and storing.
    #[test]
    fn nonempty_copies_of_every_length() {
        for n in 0..=9 {
            let xs: Vec<Interval> = (0..n)
                .map(|i| Interval::new(i as f64, i as f64 + 0.5))
                .collect();
            let mut v = IntervalVec::from_elem(Interval::ENTIRE, 12);
            assert!(v.load_nonempty(&xs), "n = {n}");
            assert_eq!(v.iter().take(n).collect::<Vec<_>>(), xs);
            assert_eq!(v.get(n), Interval::ENTIRE, "n = {n}: wrote past the box");
            let mut back = vec![Interval::ZERO; n];
            assert!(v.store_nonempty(&mut back), "n = {n}");
            assert_eq!(back, xs);
            for k in 0..n {
                let mut with_empty = xs.clone();
                with_empty[k] = Interval::EMPTY;
                assert!(!v.load_nonempty(&with_empty), "n = {n}, empty at {k}");
                v.load(&with_empty);
                assert!(!v.store_nonempty(&mut back), "n = {n}, empty at {k}");
            }
        }
    }
}
