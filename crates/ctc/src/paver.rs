//! [`Paver`]: SIVIA outer paving with contractors (the paper's Algorithm 1).
//!
//! ```text
//! stack ← [x0]
//! while let Some(x) = stack.pop():
//!     contract(x); if x is empty: continue
//!     if some dimension is wider than its eps: push both halves (left on top)
//!     else: keep x
//! ```
//! Dimensions that no constraint involves are never bisected. Leaves come out in left-first
//! depth-first order, and the multithreaded variant returns exactly the same list.

use crate::{Bisector, Contractor, Eps, LargestScaled, PaveStats, Subpaving};
use rayon::prelude::*;
use setloc_interval::IntervalBox;

/// Why a paving was abandoned.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum PaverError {
    /// The result would exceed the box budget.
    #[error("paving needs more than {limit} boxes (raise the box budget or use a larger eps)")]
    BudgetExceeded {
        /// The budget that was hit.
        limit: usize,
    },
    /// eps has a non-positive or NaN entry.
    #[error("eps for dimension {dim} must be positive, got {value}")]
    BadEps {
        /// The dimension.
        dim: usize,
        /// The offending value.
        value: f64,
    },
}

/// SIVIA paver configuration: precision, box budget and bisection strategy.
pub struct Paver {
    eps: Eps,
    max_boxes: usize,
    bisector: Box<dyn Bisector>,
}

/// Default box budget: large enough for every problem in this repository, small enough to fail
/// fast (and with a clear error) on a runaway eps.
pub const DEFAULT_MAX_BOXES: usize = 2_000_000;

impl Paver {
    /// A paver with precision `eps`, the default budget and [`LargestScaled`] bisection.
    pub fn new(eps: Eps) -> Self {
        Paver {
            eps,
            max_boxes: DEFAULT_MAX_BOXES,
            bisector: Box::new(LargestScaled::default()),
        }
    }

    /// Sets the box budget (number of boxes in the result).
    pub fn max_boxes(mut self, n: usize) -> Self {
        self.max_boxes = n;
        self
    }

    /// Sets the bisection strategy.
    pub fn bisector(mut self, b: impl Bisector + 'static) -> Self {
        self.bisector = Box::new(b);
        self
    }

    /// The effective precision for `ctc` on an `n`-dimensional box: infinite where the
    /// contractor never narrows the dimension.
    fn effective_eps<C: Contractor>(&self, ctc: &C, n: usize) -> Result<Vec<f64>, PaverError> {
        (0..n)
            .map(|d| {
                let e = self.eps.get(d);
                if e.is_nan() || e <= 0.0 {
                    Err(PaverError::BadEps { dim: d, value: e })
                } else if ctc.involves(d) {
                    Ok(e)
                } else {
                    Ok(f64::INFINITY)
                }
            })
            .collect()
    }

    /// Paves `x0` with `ctc` on the calling thread.
    pub fn pave<C: Contractor>(
        &self,
        x0: &IntervalBox,
        ctc: &mut C,
    ) -> Result<Subpaving, PaverError> {
        let eps = self.effective_eps(ctc, x0.len())?;
        let mut stats = PaveStats::default();
        let mut out = Vec::new();
        self.pave_into(x0.clone(), ctc, &eps, &mut stats, &mut out)?;
        Ok(Subpaving::from_boxes(x0.len(), out, stats))
    }

    fn pave_into<C: Contractor>(
        &self,
        x0: IntervalBox,
        ctc: &mut C,
        eps: &[f64],
        stats: &mut PaveStats,
        out: &mut Vec<IntervalBox>,
    ) -> Result<(), PaverError> {
        let mut stack = vec![x0];
        while let Some(mut x) = stack.pop() {
            stats.contractions += 1;
            ctc.contract(&mut x);
            if x.is_empty() {
                continue;
            }
            match self.bisector.choose(&x, eps) {
                Some((d, ratio)) => {
                    stats.bisections += 1;
                    let (l, r) = x.bisect(d, ratio);
                    stack.push(r);
                    stack.push(l);
                }
                None => {
                    if out.len() >= self.max_boxes {
                        return Err(PaverError::BudgetExceeded {
                            limit: self.max_boxes,
                        });
                    }
                    out.push(x);
                }
            }
        }
        Ok(())
    }

    /// Paves `x0` on the rayon thread pool, with one clone of `ctc` per task. Returns the same
    /// boxes, in the same order, as [`Paver::pave`].
    pub fn pave_par<C: Contractor + Clone + Send + Sync>(
        &self,
        x0: &IntervalBox,
        ctc: &C,
    ) -> Result<Subpaving, PaverError> {
        let eps = self.effective_eps(ctc, x0.len())?;
        let mut stats = PaveStats::default();
        // Breadth-first expansion until there is work for every thread; leaves found on the way
        // keep their place in the left-to-right order.
        enum Item {
            Pending(IntervalBox),
            Done(IntervalBox),
        }
        let target = 8 * rayon::current_num_threads();
        let mut first = ctc.clone();
        let mut frontier = vec![Item::Pending(x0.clone())];
        while frontier
            .iter()
            .filter(|i| matches!(i, Item::Pending(_)))
            .count()
            < target
            && frontier.iter().any(|i| matches!(i, Item::Pending(_)))
        {
            let mut next = Vec::with_capacity(2 * frontier.len());
            for item in frontier {
                match item {
                    Item::Done(b) => next.push(Item::Done(b)),
                    Item::Pending(mut b) => {
                        stats.contractions += 1;
                        first.contract(&mut b);
                        if b.is_empty() {
                            continue;
                        }
                        match self.bisector.choose(&b, &eps) {
                            Some((d, ratio)) => {
                                stats.bisections += 1;
                                let (l, r) = b.bisect(d, ratio);
                                next.push(Item::Pending(l));
                                next.push(Item::Pending(r));
                            }
                            None => next.push(Item::Done(b)),
                        }
                    }
                }
            }
            frontier = next;
        }
        let parts: Vec<Result<(Vec<IntervalBox>, PaveStats), PaverError>> = frontier
            .into_par_iter()
            .map_init(
                || ctc.clone(),
                |c, item| match item {
                    Item::Done(b) => Ok((vec![b], PaveStats::default())),
                    Item::Pending(b) => {
                        let mut s = PaveStats::default();
                        let mut out = Vec::new();
                        self.pave_into(b, c, &eps, &mut s, &mut out)
                            .map(|_| (out, s))
                    }
                },
            )
            .collect();
        let mut out = Vec::new();
        for p in parts {
            let (boxes, s) = p?;
            stats.contractions += s.contractions;
            stats.bisections += s.bisections;
            out.extend(boxes);
            if out.len() > self.max_boxes {
                return Err(PaverError::BudgetExceeded {
                    limit: self.max_boxes,
                });
            }
        }
        Ok(Subpaving::from_boxes(x0.len(), out, stats))
    }
}

/// `pave(x0, ctc, eps)`: SIVIA with the default budget and bisector.
///
/// ```
/// use setloc_ctc::{pave, CtcTape, Eps, Expr};
/// use setloc_interval::{Interval, IntervalBox};
/// let (x, y) = (Expr::var(0), Expr::var(1));
/// let mut ring = CtcTape::new(&[(x.sqr() + y.sqr(), Interval::new(1.0, 1.1))], 2);
/// let x0 = IntervalBox::new(&[Interval::new(-2.0, 2.0), Interval::new(-2.0, 2.0)]);
/// let sp = pave(&x0, &mut ring, &Eps::uniform(0.05, 2)).unwrap();
/// assert!(sp.contains(&[1.02, 0.0]) && !sp.contains(&[0.0, 0.0]));
/// ```
pub fn pave<C: Contractor>(
    x0: &IntervalBox,
    ctc: &mut C,
    eps: &Eps,
) -> Result<Subpaving, PaverError> {
    Paver::new(eps.clone()).pave(x0, ctc)
}
