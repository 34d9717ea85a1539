//! [`CtcDist`]: the distance constraint `‖a − b‖ = d` in 2-D or 3-D, both ends uncertain.
//!
//! Hand-written rather than taped: it is the workhorse of range-based localisation, built
//! afresh for every neighbour box of every cooperation round, and a constructor that only
//! stores its terms costs nothing where compiling a tape costs about as much as a hundred
//! contractions. The unrolled forward-backward over `Δᵢ = aᵢ − bᵢ`, `sᵢ = Δᵢ²`, `S = Σ sᵢ`,
//! `d = √S` runs, like the tape's HC4, on the fastest rounding back-end
//! (the rounding back-ends of `setloc-interval`); its speed is about that of the tape of the same constraint
//! (`cargo bench -p setloc-ctc --bench engine`), so its point is the free construction.

use crate::Contractor;
use setloc_interval::internal::{Avx512, Rounding, RoundingTask, preferred, run_fastest};
use setloc_interval::{Interval, IntervalBox};

/// Where a quantity of [`CtcDist`] lives: a box dimension, or a constant interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Term {
    /// Dimension `i` of the contracted box.
    Dim(usize),
    /// A known interval (e.g. a base station coordinate or a neighbour's position box).
    Const(Interval),
}

impl Term {
    #[inline(always)]
    fn get(&self, x: &IntervalBox) -> Interval {
        match *self {
            Term::Dim(i) => x[i],
            Term::Const(c) => c,
        }
    }

    /// Writes back a contracted value; a constant is only checked for emptiness.
    #[inline(always)]
    fn set(&self, x: &mut IntervalBox, v: Interval) {
        if let Term::Dim(i) = *self {
            x[i] = v;
        }
    }
}

/// `‖a − b‖₂ ∈ d` with `a, b ∈ ℝᴺ` (N = 2 or 3).
///
/// ```
/// use setloc_ctc::{Contractor, CtcDist, Term};
/// use setloc_interval::{Interval, IntervalBox};
/// // Point (x, y) at distance [1, 1.1] of the origin.
/// let origin = [Term::Const(Interval::ZERO), Term::Const(Interval::ZERO)];
/// let mut c = CtcDist::new([Term::Dim(0), Term::Dim(1)], origin, Term::Const(Interval::new(1.0, 1.1)));
/// let mut b = IntervalBox::new(&[Interval::new(-5.0, 5.0), Interval::new(0.0, 0.1)]);
/// c.contract(&mut b);
/// assert!(b[0].sup() <= 1.11 && b[0].inf() >= -1.11);
/// ```
#[derive(Clone, Debug)]
pub struct CtcDist<const N: usize> {
    a: [Term; N],
    b: [Term; N],
    d: Term,
    hw: Option<Avx512>,
}

impl<const N: usize> CtcDist<N> {
    /// The constraint `‖a − b‖ ∈ d`.
    pub fn new(a: [Term; N], b: [Term; N], d: Term) -> Self {
        CtcDist {
            a,
            b,
            d,
            hw: preferred(),
        }
    }

    /// Rounds portably, even where the CPU has hardware directed rounding (by default it
    /// rounds in hardware where it can; see [`crate::CtcHc4::portable`]).
    pub fn portable(mut self) -> Self {
        self.hw = None;
        self
    }

    /// Replaces the second end point (e.g. a neighbour's new position box).
    pub fn set_b(&mut self, b: [Term; N]) {
        self.b = b;
    }

    /// Replaces the distance term.
    pub fn set_d(&mut self, d: Term) {
        self.d = d;
    }

    /// Per axis `i`, `aᵢ − bᵢ = f + e` with `f` ranging over `F` (the box dimensions' part,
    /// enclosed outward: every value of the box is covered) and `e` over `E` (the constants'
    /// part, enclosed *inward*: every value of it is one the constants allow); `None` if
    /// unknown (an inward enclosure crossed, a bound not finite).
    #[inline(always)]
    fn split<R: Rounding>(&self, r: R, i: usize, x: &IntervalBox) -> Option<([f64; 2], [f64; 2])> {
        let (f, e) = match (self.a[i], self.b[i]) {
            (Term::Dim(p), Term::Const(c)) => ([x[p].inf(), x[p].sup()], [-c.sup(), -c.inf()]),
            (Term::Const(c), Term::Dim(p)) => ([-x[p].sup(), -x[p].inf()], [c.inf(), c.sup()]),
            (Term::Dim(p), Term::Dim(q)) => (
                [
                    r.sub_down(x[p].inf(), x[q].sup()),
                    r.sub_up(x[p].sup(), x[q].inf()),
                ],
                [0.0, 0.0],
            ),
            (Term::Const(c), Term::Const(k)) => (
                [0.0, 0.0],
                [r.sub_up(c.inf(), k.sup()), r.sub_down(c.sup(), k.inf())],
            ),
        };
        let finite = f.iter().chain(&e).all(|v| v.is_finite());
        (finite && f[0] <= f[1] && e[0] <= e[1]).then_some((f, e))
    }

    #[inline(always)] // into the back-end's entry point (see `Dist`)
    fn run<R: Rounding>(&self, r: R, x: &mut IntervalBox) -> bool {
        let mut a = [Interval::EMPTY; N];
        let mut b = [Interval::EMPTY; N];
        let mut delta = [Interval::EMPTY; N];
        let mut sq = [Interval::EMPTY; N];
        let mut s = Interval::ZERO;
        for i in 0..N {
            a[i] = self.a[i].get(x);
            b[i] = self.b[i].get(x);
            delta[i] = r.sub(a[i], b[i]);
            sq[i] = r.sqr(delta[i]);
            s = r.add(s, sq[i]);
        }
        let d = self.d.get(x) & r.sqrt(s);
        if d.is_empty() {
            return false;
        }
        let s = s & r.sqr(d);
        if s.is_empty() {
            return false;
        }
        for i in 0..N {
            let mut others = Interval::ZERO;
            for (j, sj) in sq.iter().enumerate() {
                if j != i {
                    others = r.add(others, *sj);
                }
            }
            sq[i] = sq[i] & r.sub(s, others);
            delta[i] = r.sqr_rev(sq[i], delta[i]);
            a[i] = a[i] & r.add(delta[i], b[i]);
            b[i] = b[i] & r.sub(a[i], delta[i]);
            if a[i].is_empty() || b[i].is_empty() {
                return false;
            }
        }
        for i in 0..N {
            self.a[i].set(x, a[i]);
            self.b[i].set(x, b[i]);
        }
        self.d.set(x, d);
        true
    }
}

impl<const N: usize> Contractor for CtcDist<N> {
    fn contract(&mut self, x: &mut IntervalBox) {
        if x.is_empty() {
            return;
        }
        if !run_fastest(self.hw, Dist { ctc: self, x }) {
            x.set_empty();
        }
    }

    fn involves(&self, dim: usize) -> bool {
        let hit = |t: &Term| *t == Term::Dim(dim);
        self.a.iter().any(hit) || self.b.iter().any(hit) || hit(&self.d)
    }

    /// Every point of `x` satisfies `‖a − b‖ ∈ d` for some values of the constant terms iff,
    /// at every point, the nearest and the farthest the constants allow bracket some value of
    /// `d`: `max over x of min over the constants of ‖a − b‖ ≤ sup d` and `min over x of max
    /// over the constants ≥ inf d`. Both separate by axis (the terms are independent): with
    /// `aᵢ − bᵢ = f + e`, `f ∈ F`, `e ∈ E`, the worst nearest is `max(0, F̄ + E̲, −(F̲ + Ē))`
    /// and the worst farthest `max(F̲ + Ē, −(F̄ + E̲), (Ē − E̲)/2)`, summed squared with
    /// rounding against the claim.
    fn holds_everywhere(&self, x: &IntervalBox) -> bool {
        // On the fastest back-end: the focused relaxed intersection asks it of every part for
        // every few boxes (44 % of a 100-drone robust evaluation in one room when it rounded
        // portably). Both back-ends round each operation correctly, so the answer is the same.
        run_fastest(self.hw, Holds { ctc: self, x })
    }
}

impl<const N: usize> CtcDist<N> {
    #[inline(always)] // into the back-end's entry point (see `Holds`)
    fn holds<R: Rounding>(&self, r: R, x: &IntervalBox) -> bool {
        let Term::Const(d) = self.d else {
            return false;
        };
        if x.is_empty() || d.is_empty() || d.sup() < 0.0 {
            return false;
        }
        let (mut nearest, mut farthest) = (0.0f64, 0.0f64); // squared: upper, lower bounds
        for i in 0..N {
            let Some(([f_lo, f_hi], [e_lo, e_hi])) = self.split(r, i, x) else {
                return false;
            };
            let near = 0f64.max(r.add_up(f_hi, e_lo)).max(-r.add_down(f_lo, e_hi));
            let far = 0f64
                .max(r.add_down(f_lo, e_hi))
                .max(-r.add_up(f_hi, e_lo))
                .max(r.mul_down(r.sub_down(e_hi, e_lo), 0.5));
            nearest = r.add_up(nearest, r.sqr_up(near));
            farthest = r.add_down(farthest, r.sqr_down0(far));
        }
        nearest <= r.sqr_down0(d.sup()) && (d.inf() <= 0.0 || farthest >= r.sqr_up(d.inf()))
    }
}

/// [`CtcDist::holds`] as a job for [`run_fastest`].
struct Holds<'a, const N: usize> {
    ctc: &'a CtcDist<N>,
    x: &'a IntervalBox,
}

impl<const N: usize> RoundingTask for Holds<'_, N> {
    type Output = bool;
    #[inline(always)]
    fn run<R: Rounding>(self, r: R) -> bool {
        self.ctc.holds(r, self.x)
    }
}

/// [`CtcDist::run`] as a job for [`run_fastest`].
struct Dist<'a, const N: usize> {
    ctc: &'a CtcDist<N>,
    x: &'a mut IntervalBox,
}

impl<const N: usize> RoundingTask for Dist<'_, N> {
    type Output = bool;
    #[inline(always)]
    fn run<R: Rounding>(self, r: R) -> bool {
        self.ctc.run(r, self.x)
    }
}
