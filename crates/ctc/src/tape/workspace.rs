//! [`Ws`] and [`Flags`]: the workspace and the change flags as the hot loops index them.

use setloc_interval::Interval;
use setloc_interval::internal::{IntervalSliceMasked, IntervalVec};

/// A workspace as [`Tape::forward`] and [`Tape::backward`] index it: by the slot numbers of
/// their [`Step`]s, modulo the workspace length (a power of two, see [`Tape::compile`]), so
/// that no access needs a bounds check. [`Tape::compile`] numbers every slot of a step below
/// `n_ws ≤ init.len()`, so the mask never changes one; [`Ws::new`] checks once per pass that
/// the workspace is this tape's (the same power-of-two length).
pub(super) struct Ws<'a>(pub(super) IntervalSliceMasked<'a>);

impl<'a> Ws<'a> {
    /// # Panics
    /// If `vals` does not have `len` intervals (a workspace of another tape).
    #[inline(always)]
    pub(super) fn new(vals: &'a mut IntervalVec, len: usize) -> Self {
        // (`assert!`, not `assert_eq!`: formatting both lengths kept them alive in registers
        // across the hot loops.)
        assert!(vals.len() == len, "workspace of another tape");
        Ws(vals.as_masked_view())
    }

    #[inline(always)]
    pub(super) fn get(&self, i: u32) -> Interval {
        self.0.get(i as usize)
    }

    #[inline(always)]
    pub(super) fn set(&mut self, i: u32, x: Interval) {
        self.0.set(i as usize, x)
    }
}

/// [`Tape::backward`]'s change flags, indexed like [`Ws`] (modulo the same length).
pub(super) struct Flags<'a> {
    flags: &'a mut [bool],
    mask: usize,
}

impl Flags<'_> {
    /// No flags (for a pass that sets none).
    #[inline(always)]
    pub(super) fn none() -> Self {
        Flags {
            flags: &mut [],
            mask: 0,
        }
    }
}

impl<'a> Flags<'a> {
    /// # Panics
    /// If `dirty` does not have one flag per workspace slot.
    #[inline(always)]
    pub(super) fn new(dirty: &'a mut [bool], ws: &Ws) -> Self {
        let n = ws.0.len();
        Flags {
            flags: &mut dirty[..n],
            mask: ws.0.mask(),
        }
    }

    /// Reads and clears flag `i`.
    #[inline(always)]
    pub(super) fn take(&mut self, i: u32) -> bool {
        std::mem::take(&mut self.flags[i as usize & self.mask])
    }

    /// Sets flag `i` to `changed`.
    #[inline(always)]
    pub(super) fn put(&mut self, i: u32, changed: bool) {
        self.flags[i as usize & self.mask] = changed;
    }

    /// Sets flag `i` if `changed`.
    #[inline(always)]
    pub(super) fn mark(&mut self, i: u32, changed: bool) {
        self.flags[i as usize & self.mask] |= changed;
    }
}
