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
//!
//! Work and memory are bounded: the budget counts the boxes *processed* (popped and
//! contracted), so a paving that keeps discarding boxes stops as surely as one that keeps
//! them, and the kept boxes and the depth-first stack are bounded by it too. A paving stopped
//! by its budget is no error: its kept boxes and the ones still to process together enclose
//! the set, so it returns them all, flagged ([`PaveStats::budget_stopped`]). An eps that
//! bisection cannot reach — below a few ulps of the coordinates of the box being cut, where the
//! midpoint is an endpoint and the halves stop shrinking — is an error, not an endless loop.

use crate::{Bisector, Contractor, Eps, LargestScaled, PaveStats, Subpaving};
use rayon::prelude::*;
use setloc_interval::{Interval, IntervalBox};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Why a paving was abandoned.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum PaverError {
    /// eps has a non-positive or NaN entry.
    #[error("eps for dimension {dim} must be positive, got {value}")]
    BadEps {
        /// The dimension.
        dim: usize,
        /// The offending value.
        value: f64,
    },
    /// eps is below what bisection can reach on a box of this magnitude.
    #[error(
        "eps {} for dimension {dim} cannot be reached: it is below the floor {} ({FLOOR_ULPS} \
         ulps of {}, the largest coordinate of a box to bisect there), where halving a box no \
         longer makes it smaller",
        short(*eps),
        short(*floor),
        short(*magnitude)
    )]
    EpsBelowFloor {
        /// The dimension.
        dim: usize,
        /// Its eps.
        eps: f64,
        /// The smallest eps bisection can reach on that box: [`FLOOR_ULPS`] ulps of `magnitude`
        /// (infinite on an unbounded box).
        floor: f64,
        /// The largest absolute coordinate of the box in that dimension.
        magnitude: f64,
    },
}

/// `x` for a message, to 4 significant digits: plain in [1e-4, 1e6), else in scientific
/// notation (Rust would print 1e308 with all its 309 digits).
fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        format!("{x}")
    } else if (1e-4..1e6).contains(&x.abs()) {
        let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.')
        } else {
            &s
        };
        s.to_string()
    } else {
        format!("{x:.3e}")
    }
}

/// SIVIA paver configuration: precision, box budget and bisection strategy.
pub struct Paver {
    eps: Eps,
    max_boxes: usize,
    bisector: Box<dyn Bisector>,
}

/// Default box budget (boxes processed per paving): 18 times what the largest paving of the
/// demo and the Codac files needs (the one-drone base-only arc of the demo at eps 0.01: 27 000
/// boxes processed, 13 000 kept), and a few seconds of work on a runaway input.
pub const DEFAULT_MAX_BOXES: usize = 500_000;

/// A dimension's eps must be at least this many ulps of the box's largest coordinate there:
/// with fewer floats inside, the midpoint rounds onto an endpoint and a half equals the box.
pub const FLOOR_ULPS: f64 = 4.0;

/// The smallest eps bisection can reach on `i`: [`FLOOR_ULPS`] ulps of its magnitude
/// (infinite if `i` is unbounded).
pub fn eps_floor(i: Interval) -> f64 {
    let m = i.mag();
    if !m.is_finite() {
        return f64::INFINITY;
    }
    // The ulp just below m when m is the largest double (above it is infinity).
    let ulp = if m == f64::MAX {
        m - m.next_down()
    } else {
        m.next_up() - m
    };
    FLOOR_ULPS * ulp
}

impl Paver {
    /// A paver with precision `eps`, the default budget and [`LargestScaled`] bisection.
    pub fn new(eps: Eps) -> Self {
        Paver {
            eps,
            max_boxes: DEFAULT_MAX_BOXES,
            bisector: Box::new(LargestScaled::default()),
        }
    }

    /// Sets the box budget: the number of boxes a paving may process (pop and contract). The
    /// result has fewer boxes than that, and the depth-first stack too.
    pub fn max_boxes(mut self, n: usize) -> Self {
        self.max_boxes = n;
        self
    }

    /// The box budget.
    pub fn budget(&self) -> usize {
        self.max_boxes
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
        let processed = AtomicUsize::new(0);
        self.pave_into(x0.clone(), ctc, &eps, &processed, &mut stats, &mut out)?;
        Ok(Subpaving::from_boxes(x0.len(), out, stats))
    }

    /// Counts one more processed box against the budget shared by all tasks of a paving;
    /// false once the budget is spent.
    fn count(&self, processed: &AtomicUsize) -> bool {
        processed.fetch_add(1, Ordering::Relaxed) < self.max_boxes
    }

    /// Where to cut `x` (`None`: keep it), or an error if the dimension to cut is too close to
    /// its floating-point resolution for its eps.
    fn split(&self, x: &IntervalBox, eps: &[f64]) -> Result<Option<(usize, f64)>, PaverError> {
        let Some((d, ratio)) = self.bisector.choose(x, eps) else {
            return Ok(None);
        };
        let floor = eps_floor(x[d]);
        if eps[d] < floor {
            return Err(PaverError::EpsBelowFloor {
                dim: d,
                eps: eps[d],
                floor,
                magnitude: x[d].mag(),
            });
        }
        Ok(Some((d, ratio)))
    }

    fn pave_into<C: Contractor>(
        &self,
        x0: IntervalBox,
        ctc: &mut C,
        eps: &[f64],
        processed: &AtomicUsize,
        stats: &mut PaveStats,
        out: &mut Vec<IntervalBox>,
    ) -> Result<(), PaverError> {
        let mut stack = vec![x0];
        while let Some(mut x) = stack.pop() {
            if !self.count(processed) {
                // The budget is spent: what is left to process still encloses its part of
                // the set. The stack's top comes next in left-first order.
                stats.budget_stopped = true;
                out.push(x);
                out.extend(stack.drain(..).rev());
                break;
            }
            stats.contractions += 1;
            ctc.contract(&mut x);
            if x.is_empty() {
                continue;
            }
            match self.split(&x, eps)? {
                Some((d, ratio)) => {
                    stats.bisections += 1;
                    let (l, r) = x.bisect(d, ratio);
                    stack.push(r);
                    stack.push(l);
                }
                None => out.push(x),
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
        let processed = AtomicUsize::new(0);
        let mut first = ctc.clone();
        let mut frontier = vec![Item::Pending(x0.clone())];
        while !stats.budget_stopped
            && frontier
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
                        if !self.count(&processed) {
                            stats.budget_stopped = true;
                            next.push(Item::Done(b));
                            continue;
                        }
                        stats.contractions += 1;
                        first.contract(&mut b);
                        if b.is_empty() {
                            continue;
                        }
                        match self.split(&b, &eps)? {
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
                        self.pave_into(b, c, &eps, &processed, &mut s, &mut out)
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
            stats.budget_stopped |= s.budget_stopped;
            out.extend(boxes);
        }
        Ok(Subpaving::from_boxes(x0.len(), out, stats))
    }
}

/// `pave(x0, ctc, eps)`: SIVIA with the default budget and bisector.
///
/// ```
/// use setloc_ctc::{pave, CtcHc4, Eps, Expr};
/// use setloc_interval::{Interval, IntervalBox};
/// let (x, y) = (Expr::var(0), Expr::var(1));
/// let mut ring = CtcHc4::new(&[(x.sqr() + y.sqr(), Interval::new(1.0, 1.1))], 2);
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
