//! [`CtcCentred`]: the centred-form (mean-value) step after HC4, on the same tape.

use crate::CtcHc4;
use setloc_interval::internal::IntervalVec;
use setloc_interval::{Interval, IntervalBox, div_rev_hull};

/// The centred form of every constraint of a [`CtcHc4`]: after forward-backward, the
/// mean-value linearisation `f(m) + ∇f([x])·([x] − m) ∈ Y` contracted as a linear constraint
/// (tighter on small boxes, about twice the cost of HC4 alone).
///
/// It runs on the HC4 contractor's tape, after it: compose them with `&`,
/// `CtcHc4::new(…) & CtcCentred::new()` (a [`CtcTape`](crate::CtcTape)). It reuses HC4's
/// forward values, and shares its gradients with a [`CtcJoint`](crate::CtcJoint) after it.
///
/// ```
/// use setloc_ctc::{Contractor, CtcCentred, CtcHc4, Expr};
/// use setloc_interval::{Interval, IntervalBox};
/// let (x, y) = (Expr::var(0), Expr::var(1));
/// let c = [(&x + &y - &x * y.sqr(), Interval::new(0.7, 0.705))];
/// let mut plain = CtcHc4::new(&c, 2);
/// let mut centred = CtcHc4::new(&c, 2) & CtcCentred::new();
/// let b0 = IntervalBox::new(&[Interval::new(0.5, 0.6), Interval::new(0.3, 0.4)]);
/// let (mut a, mut b) = (b0.clone(), b0.clone());
/// plain.contract(&mut a);
/// centred.contract(&mut b);
/// assert!(b.is_subset(&a));
/// ```
#[derive(Clone, Debug, Default)]
pub struct CtcCentred {
    /// Per output: whether it holds on the whole box (see `step`).
    pub(crate) holds: Vec<bool>,
    /// The workspace at the expansion point (constants and parameters as HC4's).
    pub(crate) mid_vals: IntervalVec,
    /// Sparse gradient arena (`Tape::grad_workspace`).
    pub(crate) grads: Vec<Interval>,
    pub(crate) mids: Vec<f64>,
    /// Scratch: the terms `gᵢ·(xᵢ − mᵢ)` of one output, and their suffix sums.
    terms: Vec<Interval>,
    suffix: Vec<Interval>,
}

impl CtcCentred {
    /// The centred step, to compose after a [`CtcHc4`] (its scratch is sized then).
    pub fn new() -> Self {
        CtcCentred::default()
    }

    /// Sizes the scratch for `hc4`'s tape; the expansion point's workspace starts as HC4's,
    /// with its constants and parameters.
    pub(crate) fn attach(mut self, hc4: &CtcHc4) -> Self {
        let tape = &hc4.tape;
        let n = tape.n_vars();
        self.holds = vec![false; tape.outputs().len()];
        self.mid_vals = hc4.vals.clone();
        self.grads = tape.grad_workspace();
        self.mids = vec![0.0; n];
        self.terms = vec![Interval::ZERO; n];
        self.suffix = vec![Interval::ZERO; n + 1];
        self
    }

    /// Sets parameter `k` at the expansion point (see [`CtcHc4::set_param`]).
    pub(crate) fn set_param(&mut self, hc4: &CtcHc4, k: usize, value: Interval) {
        if let Some(s) = hc4.tape.param_slot(k) {
            self.mid_vals.set(s, value);
        }
    }

    /// Centred-form step on a box `hc4` just contracted
    /// ([`CtcHc4::contract_keeping_forward`]). With
    /// `skip_bounded`, the constraints with a bounded target are left to a step that follows
    /// and bounds every variable by the best combination of those rows, one row alone
    /// included ([`CtcJoint`](crate::CtcJoint) with linear programs).
    ///
    /// For each output `f ∈ Y` with gradient enclosure `g` over the box and expansion point
    /// `m`: `f(x) ∈ f(m) + Σ gᵢ (xᵢ − mᵢ)` for every `x` in the box (mean value theorem), so
    /// `S = (f(m) + Σ gᵢ (xᵢ − mᵢ)) ∩ Y` must be non-empty, and each term is contracted in turn:
    /// `gᵢ (xᵢ − mᵢ) ∈ S − f(m) − Σ_{j≠i} gⱼ (xⱼ − mⱼ)`. Only the variables the output depends
    /// on have terms (the others have a zero gradient and would not be contracted). The sum over
    /// `j ≠ i` is `prefix + suffix`: the prefix over the already contracted `xⱼ` (j < i),
    /// extended after each step, and the suffix sums over the not yet contracted ones (j > i),
    /// precomputed — O(n) per output instead of O(n²), each an outward enclosure of the same
    /// real sum. If the centred enclosure `f(m) + Σ …` is already inside `Y` the output is
    /// skipped: then `S − Σ_{j≠i}` contains every term `gᵢ (xᵢ − mᵢ)`, and the step could not
    /// remove any point.
    pub(crate) fn step(
        &mut self,
        hc4: &mut CtcHc4,
        x: &mut IntervalBox,
        skip_bounded: bool,
    ) -> Centred {
        let tape = &*hc4.tape;
        let n = tape.n_vars();
        // A constraint whose range over the box (HC4's forward value, on the box before HC4
        // narrowed it) lies inside its target holds on the whole box: no step of it can remove
        // a point, so it is left out (and if all are, the box is inside the set).
        let mut any = false;
        for ((&o, y), holds) in tape.outputs().iter().zip(&hc4.targets).zip(&mut self.holds) {
            *holds = hc4.fwd.get(o as usize).is_subset(*y);
            any |= !*holds;
        }
        if !any {
            return Centred::Holds;
        }
        if hc4.narrowed {
            hc4.vals.load(x.as_slice());
            tape.forward_grad_sparse(&mut hc4.vals, &mut self.grads);
        } else {
            // The box is the one HC4 evaluated: its forward values are the ones wanted.
            tape.grad_sparse(&hc4.fwd, &mut self.grads);
        }
        for i in 0..n {
            // The expansion point stays fixed while x narrows: f(x) ∈ f(m) + g·(x − m) holds
            // for every x in the original box, hence in every sub-box.
            self.mids[i] = x[i].mid();
            self.mid_vals.set(i, Interval::point(self.mids[i]));
        }
        tape.forward(&mut self.mid_vals);
        let m = &self.mids;
        for (k, &o) in tape.outputs().iter().enumerate() {
            let o = o as usize;
            let y = hc4.targets[k];
            if self.holds[k] {
                continue; // holds on the whole box (see above)
            }
            if skip_bounded && y.is_bounded() {
                continue; // the step that follows does better (see above)
            }
            let fm = self.mid_vals.get(o);
            let (vars, p0) = tape.grad_row(o);
            let g = &self.grads[p0..p0 + vars.len()];
            if g.iter().any(|gi| !gi.is_bounded()) || !fm.is_bounded() {
                continue; // not differentiable (or unbounded) on this box: nothing to gain
            }
            let r = vars.len();
            let terms = &mut self.terms[..r];
            let mut sum = fm;
            for ((t, gi), &v) in terms.iter_mut().zip(g).zip(vars) {
                let v = v as usize;
                *t = *gi * (x[v] - m[v]);
                sum += *t;
            }
            if sum.is_subset(y) {
                continue; // no contraction possible (see above)
            }
            let s = sum & y;
            if s.is_empty() {
                return Centred::Infeasible;
            }
            // suffix[j] = terms[j] + … + terms[r − 1]; suffix[r] is unused (no term).
            let suffix = &mut self.suffix[..=r];
            if r > 0 {
                suffix[r - 1] = terms[r - 1];
                for j in (0..r - 1).rev() {
                    suffix[j] = terms[j] + suffix[j + 1];
                }
            }
            let mut prefix = fm;
            for (j, (gi, &v)) in g.iter().zip(vars).enumerate() {
                let v = v as usize;
                if *gi == Interval::ZERO {
                    continue; // zero term, nothing to contract
                }
                let others = if j + 1 < r {
                    prefix + suffix[j + 1]
                } else {
                    prefix
                };
                let d = div_rev_hull(s - others, *gi, x[v] - m[v]);
                x[v] = x[v] & (d + m[v]);
                if x[v].is_empty() {
                    return Centred::Infeasible;
                }
                if j + 1 < r {
                    prefix += *gi * (x[v] - m[v]);
                }
            }
        }
        Centred::Linearised
    }
}

/// What [`CtcCentred::step`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Centred {
    /// The box is infeasible.
    Infeasible,
    /// Every constraint holds on the whole box: nothing to contract (and no linearisation).
    Holds,
    /// The box is contracted, and the linearisation (gradients, expansion point) computed.
    Linearised,
}
