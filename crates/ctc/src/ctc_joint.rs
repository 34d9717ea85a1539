//! [`CtcJoint`]: all the centred linearisations of a tape contracted together.

use crate::linear::{Combination, LinearScratch, precond_gauss_seidel};
use crate::{CtcCentred, CtcHc4};
use setloc_interval::{Interval, IntervalBox};

/// All outputs' linearisations at once, after the per-constraint centred step: `∇f · (x − m) ∈
/// Y − f(m)` contracted by preconditioned interval Gauss–Seidel, which sees how the
/// constraints agree on shared variables (several times tighter when many constraints pin few
/// variables). The row combinations are chosen by [`Combination`]; any combination is valid,
/// the final step being outward-rounded.
///
/// It runs on the linearisation (gradients, expansion point) of the [`CtcCentred`] before it:
/// `CtcHc4::new(…) & CtcCentred::new() & CtcJoint::new(Combination::LinearPrograms)`
/// (composed onto a tape without a centred step, it adds one).
///
/// With [`Combination::LinearPrograms`] the centred step leaves out the constraints with a
/// bounded target: the programs bound every variable by the best combination of those rows,
/// one row alone included (same hulls on the drone problems, fewer instructions).
/// Constraints with a half-line target (`Zc ≥ 0`) are not in the joint system and keep their
/// own centred step.
#[derive(Clone, Debug)]
pub struct CtcJoint {
    combination: Combination,
    /// Scratch: the dense Jacobian (outputs × variables), `Y − f(m)`, `x − m`.
    a: Vec<Interval>,
    b: Vec<Interval>,
    d: Vec<Interval>,
    lin: LinearScratch,
}

impl CtcJoint {
    /// The joint step with row combinations chosen by `combination`.
    pub fn new(combination: Combination) -> Self {
        CtcJoint {
            combination,
            a: Vec::new(),
            b: Vec::new(),
            d: Vec::new(),
            lin: LinearScratch::new(combination),
        }
    }

    /// How the row combinations are chosen.
    pub fn combination(&self) -> Combination {
        self.combination
    }

    /// Sizes the scratch for `hc4`'s tape.
    pub(crate) fn attach(mut self, hc4: &CtcHc4) -> Self {
        let (n, m) = (hc4.tape.n_vars(), hc4.tape.outputs().len());
        self.a = vec![Interval::ZERO; m * n];
        self.b = vec![Interval::ENTIRE; m];
        self.d = vec![Interval::ZERO; n];
        self
    }

    /// Whether this step subsumes the centred step of the constraints with a bounded target
    /// (see the type's doc; the joint step needs two outputs or more).
    pub(crate) fn covers_bounded_rows(&self, hc4: &CtcHc4) -> bool {
        self.combination == Combination::LinearPrograms && hc4.tape.outputs().len() >= 2
    }

    /// The joint step on the linearisation `centred` just computed (its gradients and `f(m)`
    /// are still valid on the box it narrowed). Returns false if infeasible.
    pub(crate) fn step(&mut self, hc4: &CtcHc4, centred: &CtcCentred, x: &mut IntervalBox) -> bool {
        let tape = &*hc4.tape;
        let n = tape.n_vars();
        let outputs = tape.outputs();
        if outputs.len() < 2 {
            return true;
        }
        for (k, &o) in outputs.iter().enumerate() {
            let o = o as usize;
            let row = &mut self.a[k * n..(k + 1) * n];
            row.fill(Interval::ZERO);
            // Rows with an unbounded entry or right-hand side are skipped by the solver: so the
            // constraints that hold on the whole box (not evaluated, see `CtcCentred::step`).
            if centred.holds[k] {
                self.b[k] = Interval::ENTIRE;
                continue;
            }
            let (vars, p0) = tape.grad_row(o);
            for (t, &v) in vars.iter().enumerate() {
                row[v as usize] = centred.grads[p0 + t];
            }
            self.b[k] = hc4.targets[k] - centred.mid_vals.get(o);
        }
        for i in 0..n {
            self.d[i] = x[i] - centred.mids[i];
        }
        if !precond_gauss_seidel(&self.a, &self.b, &mut self.d, &mut self.lin) {
            return false;
        }
        for i in 0..n {
            x[i] = x[i] & (self.d[i] + centred.mids[i]);
            if x[i].is_empty() {
                return false;
            }
        }
        true
    }
}
