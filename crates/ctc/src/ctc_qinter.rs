//! [`CtcQInter`]: q-relaxed intersection, for robustness to outliers.

use crate::Contractor;
use setloc_interval::{Interval, IntervalBox};

/// Keeps the points satisfying all but at most `q` of the inner contractors.
///
/// Each contractor narrows its own copy of the box; per dimension the result is the hull of the
/// points covered by at least `m − q` of the `m` contracted intervals (a valid outer enclosure:
/// a point in `m − q` boxes has every coordinate in `m − q` intervals).
pub struct CtcQInter {
    parts: Vec<Box<dyn Contractor + Send>>,
    q: usize,
    copies: Vec<IntervalBox>,
    events: Vec<(f64, i32)>,
}

/// How many of the constraints may be violated (outliers) in a [`CtcQInter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MaxOutliers(pub usize);

impl CtcQInter {
    /// The q-relaxed intersection of `parts`, tolerating `q.0` outliers.
    pub fn new(parts: Vec<Box<dyn Contractor + Send>>, q: MaxOutliers) -> Self {
        CtcQInter {
            parts,
            q: q.0,
            copies: Vec::new(),
            events: Vec::new(),
        }
    }
}

impl Contractor for CtcQInter {
    fn contract(&mut self, x: &mut IntervalBox) {
        let m = self.parts.len();
        if x.is_empty() || self.q >= m {
            return; // every point may be an outlier of every part
        }
        self.copies.resize(m, x.clone());
        for (c, part) in self.copies.iter_mut().zip(self.parts.iter_mut()) {
            c.clone_from(x);
            part.contract(c);
        }
        let need = (m - self.q) as i32;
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
                .sort_by(|p, q| p.0.total_cmp(&q.0).then(q.1.cmp(&p.1)));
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

    fn involves(&self, dim: usize) -> bool {
        self.parts.iter().any(|p| p.involves(dim))
    }
}
