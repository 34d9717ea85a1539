//! [`CtcQInter`]: q-relaxed intersection, for robustness to outliers.

use crate::Contractor;
use setloc_interval::{Interval, IntervalBox};

/// Keeps the points satisfying all but at most `q` of the `m` inner contractors.
///
/// Each contractor narrows its own copy of the box. A part whose copy comes out empty is
/// *violated on the whole box*: every point of the box is one of its outliers. With `v` such
/// parts,
/// * `v > q`: no point of the box can be kept — the result is empty;
/// * `v = q`: every kept point satisfies every other part, so the result is the intersection
///   of the other parts' copies, contracted once more by each of them in turn;
/// * `v < q`: per dimension, the hull of the points covered by at least `m − q` of the
///   contracted intervals (a point satisfying `m − q` parts lies in their `m − q` copies, so
///   each of its coordinates lies in `m − q` intervals).
///
/// With `q ≥ m` the box is returned unchanged (every point may be an outlier of every part),
/// but the parts still run, so that [`CtcQInter::last_violated`] says which of them the box
/// violates.
pub struct CtcQInter {
    parts: Vec<Box<dyn Contractor + Send>>,
    q: usize,
    copies: Vec<IntervalBox>,
    violated: Vec<bool>,
    events: Vec<(f64, i32)>,
}

/// How many of the constraints may be violated (outliers) in a [`CtcQInter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaxOutliers(pub usize);

impl CtcQInter {
    /// The q-relaxed intersection of `parts`, tolerating `q.0` outliers.
    pub fn new(parts: Vec<Box<dyn Contractor + Send>>, q: MaxOutliers) -> Self {
        let m = parts.len();
        CtcQInter {
            parts,
            q: q.0,
            copies: Vec::with_capacity(m),
            violated: vec![false; m],
            events: Vec::with_capacity(2 * m),
        }
    }

    /// Number of parts `m`.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// True if there is no part.
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// The tolerated number of violated parts.
    pub fn q(&self) -> usize {
        self.q
    }

    /// Changes the tolerated number of violated parts.
    pub fn set_q(&mut self, q: MaxOutliers) {
        self.q = q.0;
    }

    /// Per part, whether it was violated on the whole box of the last call (its contraction of
    /// the box came out empty). All false after a call on an empty box.
    pub fn last_violated(&self) -> &[bool] {
        &self.violated
    }

    /// How many parts the last call's box violated.
    pub fn violated_count(&self) -> usize {
        self.violated.iter().filter(|&&v| v).count()
    }

    /// Per dimension, the hull of the points covered by at least `need` of the non-empty copies.
    fn q_hull(&mut self, x: &mut IntervalBox, need: i32) {
        for d in 0..x.len() {
            self.events.clear();
            for c in &self.copies {
                if !c.is_empty() {
                    // Closed intervals: at equal abscissa, openings (+1) sort before closings.
                    self.events.push((c[d].inf(), 1));
                    self.events.push((c[d].sup(), -1));
                }
            }
            self.events
                .sort_unstable_by(|p, q| p.0.total_cmp(&q.0).then(q.1.cmp(&p.1)));
            let (mut depth, mut lo, mut hi) = (0, f64::INFINITY, f64::NEG_INFINITY);
            for &(v, e) in &self.events {
                if e > 0 {
                    depth += 1;
                    if depth >= need {
                        lo = lo.min(v);
                    }
                } else {
                    if depth >= need {
                        hi = hi.max(v);
                    }
                    depth -= 1;
                }
            }
            x[d] = x[d] & Interval::new(lo, hi);
            if x[d].is_empty() {
                x.set_empty();
                return;
            }
        }
    }
}

impl Contractor for CtcQInter {
    fn contract(&mut self, x: &mut IntervalBox) {
        let m = self.parts.len();
        self.violated.iter_mut().for_each(|v| *v = false);
        if x.is_empty() {
            return;
        }
        if self.copies.len() != m {
            self.copies.resize(m, x.clone());
        }
        let mut v = 0;
        for ((c, part), bad) in self
            .copies
            .iter_mut()
            .zip(self.parts.iter_mut())
            .zip(self.violated.iter_mut())
        {
            c.clone_from(x);
            part.contract(c);
            *bad = c.is_empty();
            v += usize::from(*bad);
        }
        if self.q >= m {
            return; // every point may be an outlier of every part
        }
        if v > self.q {
            x.set_empty();
        } else if v == self.q {
            // Every kept point satisfies all the parts not violated.
            for c in self.copies.iter().filter(|c| !c.is_empty()) {
                x.intersect_with(c);
            }
            for (part, _) in self
                .parts
                .iter_mut()
                .zip(&self.violated)
                .filter(|(_, bad)| !**bad)
            {
                if x.is_empty() {
                    break;
                }
                part.contract(x);
            }
            if x.is_empty() {
                x.set_empty();
            }
        } else {
            self.q_hull(x, (m - self.q) as i32);
        }
    }

    fn involves(&self, dim: usize) -> bool {
        self.parts.iter().any(|p| p.involves(dim))
    }
}
