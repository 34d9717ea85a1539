//! [`CtcTape`]: the HC4-revise contractor of a compiled tape, with an optional centred form.

use crate::{Contractor, Expr, LinearScratch, Tape, precond_gauss_seidel};
use setloc_interval::rounding::{preferred, run_fastest};
use setloc_interval::{
    Avx512, Interval, IntervalBox, IntervalVec, Rounding, RoundingTask, div_rev_hull,
};
use std::sync::Arc;

/// Whether [`CtcTape`] adds a centred-form (mean-value) step after forward-backward.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CenteredForm {
    /// Forward-backward only.
    #[default]
    Off,
    /// Forward-backward, then the mean-value linearisation `f(m) + ∇f([x])·([x] − m) ∈ Y`
    /// contracted as a linear constraint (tighter on small boxes, about twice the cost).
    On,
    /// As `On`, then all the linearisations together: a preconditioned interval Gauss–Seidel
    /// step ([`crate::precond_gauss_seidel`]) that sees how the constraints agree on shared
    /// variables (several times tighter when many constraints pin few variables).
    Joint,
}

/// Contractor for the constraints `fᵢ(x) ∈ Yᵢ`, all compiled into one tape: one forward pass,
/// the outputs intersected with their targets, one backward pass.
///
/// ```
/// use setloc_ctc::{Contractor, CtcTape, Expr};
/// use setloc_interval::{Interval, IntervalBox};
/// let (x, y) = (Expr::var(0), Expr::var(1));
/// let mut ring = CtcTape::new(&[(x.sqr() + y.sqr(), Interval::new(1.0, 1.01))], 2);
/// let mut b = IntervalBox::new(&[Interval::new(0.9, 2.0), Interval::new(-0.1, 0.1)]);
/// ring.contract(&mut b);
/// assert!(b[0].sup() < 1.01 && b[0].inf() > 0.99);
/// ```
#[derive(Clone, Debug)]
pub struct CtcTape {
    tape: Arc<Tape>,
    targets: Vec<Interval>,
    vals: IntervalVec,
    /// The forward values of the last HC4 pass (kept for the centred step), and whether that
    /// pass narrowed the box.
    fwd: IntervalVec,
    narrowed: bool,
    /// Per output: whether it holds on the whole box (see `centered_step`).
    holds: Vec<bool>,
    /// Slots narrowed since the forward pass (see [`Tape::backward`]).
    dirty: Vec<bool>,
    centered: CenteredForm,
    mid_vals: IntervalVec,
    /// Sparse gradient arena ([`Tape::grad_workspace`]).
    grads: Vec<Interval>,
    mids: Vec<f64>,
    /// Scratch of the centred step: the terms `gᵢ·(xᵢ − mᵢ)` of one output, and their suffix
    /// sums.
    terms: Vec<Interval>,
    suffix: Vec<Interval>,
    /// Scratch of the joint step: the dense Jacobian (outputs × variables), `Y − f(m)`, `x − m`.
    joint_a: Vec<Interval>,
    joint_b: Vec<Interval>,
    joint_d: Vec<Interval>,
    lin: LinearScratch,
    /// Hardware directed rounding for the forward-backward pass, where the CPU has it (see
    /// [`CtcTape::with_hardware_rounding`]).
    hw: Option<Avx512>,
}

impl CtcTape {
    /// Compiles the constraints `exprᵢ ∈ targetᵢ` over a box of `n_vars` dimensions.
    pub fn new(constraints: &[(Expr, Interval)], n_vars: usize) -> Self {
        let exprs: Vec<Expr> = constraints.iter().map(|(e, _)| e.clone()).collect();
        let tape = Tape::compile(&exprs, n_vars);
        let vals = tape.workspace();
        CtcTape {
            targets: constraints.iter().map(|&(_, y)| y).collect(),
            mid_vals: vals.clone(),
            fwd: vals.clone(),
            narrowed: true,
            holds: vec![false; constraints.len()],
            dirty: vec![false; vals.len()],
            vals,
            grads: Vec::new(),
            mids: vec![0.0; n_vars],
            terms: Vec::new(),
            suffix: Vec::new(),
            joint_a: Vec::new(),
            joint_b: Vec::new(),
            joint_d: Vec::new(),
            lin: LinearScratch::default(),
            tape: Arc::new(tape),
            centered: CenteredForm::Off,
            hw: preferred(),
        }
    }

    /// Whether the forward-backward pass rounds in hardware (AVX-512 embedded rounding,
    /// [`setloc_interval::rounding`]) where the CPU supports it: on by default, unless the
    /// environment variable `SETLOC_PORTABLE_ROUNDING` is set. Both ways are rigorous;
    /// hardware rounding is exact (tightest), the portable way at most one ulp wider per bound
    /// (so results can differ in the last bits between machines; the variable makes them
    /// reproducible). The centred and joint steps always round portably.
    pub fn with_hardware_rounding(mut self, on: bool) -> Self {
        self.hw = if on { preferred() } else { None };
        self
    }

    /// True if the forward-backward pass rounds in hardware (see
    /// [`CtcTape::with_hardware_rounding`]).
    pub fn hardware_rounding(&self) -> bool {
        self.hw.is_some()
    }

    /// Switches the centred-form step on or off.
    pub fn with_centered_form(mut self, cf: CenteredForm) -> Self {
        self.centered = cf;
        if cf != CenteredForm::Off {
            self.grads = self.tape.grad_workspace();
            let n = self.tape.n_vars();
            self.terms = vec![Interval::ZERO; n];
            self.suffix = vec![Interval::ZERO; n + 1];
        }
        if cf == CenteredForm::Joint {
            let (n, m) = (self.tape.n_vars(), self.tape.outputs().len());
            self.joint_a = vec![Interval::ZERO; m * n];
            self.joint_b = vec![Interval::ENTIRE; m];
            self.joint_d = vec![Interval::ZERO; n];
        }
        self
    }

    /// With [`CenteredForm::Joint`], also bounds each variable with the row combinations that a
    /// small linear program finds best ([`LinearScratch::with_lp`]; default off).
    ///
    /// With the linear programs on, the per-constraint centred step is skipped for constraints
    /// with a bounded target: the programs bound every variable by the best combination of
    /// those rows, one row alone included (same hulls on the drone problems, 11 % fewer
    /// instructions). Constraints with a half-line target (`Zc ≥ 0`) are not in the joint
    /// system and keep their own step.
    pub fn with_joint_lp(mut self, on: bool) -> Self {
        self.lin = LinearScratch::default().with_lp(on);
        self
    }

    /// The compiled tape.
    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// Sets parameter `k` (see [`Expr::param`]); a no-op if the expressions do not use it.
    pub fn set_param(&mut self, k: usize, value: Interval) {
        if let Some(s) = self.tape.param_slot(k) {
            self.vals.set(s, value);
            self.mid_vals.set(s, value);
        }
    }

    /// Replaces the target interval of constraint `i`.
    pub fn set_target(&mut self, i: usize, y: Interval) {
        self.targets[i] = y;
    }

    /// [`Contractor::contract`] with the centred step. Out of line, so that the plain HC4 path
    /// needs no stack frame of its own (it is a tail call into the back-end's entry point).
    #[inline(never)]
    fn contract_centred(&mut self, x: &mut IntervalBox) {
        if run_fastest(self.hw, Hc4::<true> { ctc: self, x }) && !self.centered_step(x) {
            x.set_empty();
        }
    }

    /// Copies the box into the workspace; false if some component is empty.
    #[inline]
    fn load(&mut self, x: &IntervalBox) -> bool {
        self.vals.load(x.as_slice())
    }

    /// HC4-revise on the box just loaded, rounding with `r`; returns false if the box is
    /// infeasible.
    #[inline(always)] // into the back-end's entry point (see `Hc4`)
    fn hc4<R: Rounding, const CENTRED: bool>(&mut self, r: R, x: &mut IntervalBox) -> bool {
        let (tape, vals, dirty) = (&self.tape, &mut self.vals, &mut self.dirty[..]);
        let revised = if CENTRED {
            tape.forward_inline(r, vals);
            self.fwd.clone_from(vals); // for the centred step (see `narrowed`)
            tape.revise_but_vars(r, vals, &self.targets, dirty)
        } else {
            tape.hc4_but_vars(r, vals, &self.targets, dirty)
        };
        if !revised {
            return false;
        }
        // Each variable's slot was loaded from the box and only ever intersected since, so it
        // is inside the box: `x ∩ v = v`, bit for bit (`fmax`/`fmin` return `v`'s bound on
        // ties, signed zeros included). The copy tests the variables' emptiness, which
        // `revise_but_vars` leaves out (an infeasible box is then made empty anyway).
        if !CENTRED {
            return self.vals.store_nonempty(x.as_mut_slice());
        }
        let (mut narrowed, mut empty) = (false, false);
        for (i, xi) in x.as_mut_slice().iter_mut().enumerate() {
            let v = self.vals.get(i);
            narrowed |= v.inf() != xi.inf() || v.sup() != xi.sup();
            empty |= v.is_empty();
            *xi = v;
        }
        self.narrowed = narrowed;
        !empty
    }

    /// Centred-form step on an already contracted box; returns false if infeasible.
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
    fn centered_step(&mut self, x: &mut IntervalBox) -> bool {
        let n = self.tape.n_vars();
        // A constraint whose range over the box (HC4's forward value, on the box before HC4
        // narrowed it) lies inside its target holds on the whole box: no step of it can remove
        // a point, so it is left out (and if all are, the box is inside the set).
        let mut any = false;
        for ((&o, y), holds) in self
            .tape
            .outputs()
            .iter()
            .zip(&self.targets)
            .zip(&mut self.holds)
        {
            *holds = self.fwd.get(o as usize).is_subset(*y);
            any |= !*holds;
        }
        if !any {
            return true;
        }
        if self.narrowed {
            self.load(x);
            self.tape
                .forward_grad_sparse(&mut self.vals, &mut self.grads);
        } else {
            // The box is the one HC4 evaluated: its forward values are the ones wanted.
            self.tape.grad_sparse(&self.fwd, &mut self.grads);
        }
        for i in 0..n {
            // The expansion point stays fixed while x narrows: f(x) ∈ f(m) + g·(x − m) holds
            // for every x in the original box, hence in every sub-box.
            self.mids[i] = x[i].mid();
            self.mid_vals.set(i, Interval::point(self.mids[i]));
        }
        self.tape.forward(&mut self.mid_vals);
        let m = &self.mids;
        // (The joint step needs two outputs or more, see joint_step.)
        let lp_covers =
            self.lin.lp() && self.centered == CenteredForm::Joint && self.tape.outputs().len() >= 2;
        for (k, &o) in self.tape.outputs().iter().enumerate() {
            let o = o as usize;
            let y = self.targets[k];
            if self.holds[k] {
                continue; // holds on the whole box (see above)
            }
            if lp_covers && y.is_bounded() {
                continue; // the joint step's linear programs do better (see with_joint_lp)
            }
            let fm = self.mid_vals.get(o);
            let (vars, p0) = self.tape.grad_row(o);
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
                return false;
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
                    return false;
                }
                if j + 1 < r {
                    prefix += *gi * (x[v] - m[v]);
                }
            }
        }
        if self.centered == CenteredForm::Joint {
            return self.joint_step(x);
        }
        true
    }

    /// All outputs' linearisations at once (the gradients and `f(m)` of [`Self::centered_step`],
    /// still valid on the narrowed box): `∇f · (x − m) ∈ Y − f(m)`, contracted by preconditioned
    /// Gauss–Seidel. Returns false if infeasible.
    fn joint_step(&mut self, x: &mut IntervalBox) -> bool {
        let n = self.tape.n_vars();
        let outputs = self.tape.outputs();
        if outputs.len() < 2 {
            return true;
        }
        for (k, &o) in outputs.iter().enumerate() {
            let o = o as usize;
            let row = &mut self.joint_a[k * n..(k + 1) * n];
            row.fill(Interval::ZERO);
            // Rows with an unbounded entry or right-hand side are skipped by the solver: so the
            // constraints that hold on the whole box (not evaluated, see centered_step).
            if self.holds[k] {
                self.joint_b[k] = Interval::ENTIRE;
                continue;
            }
            let (vars, p0) = self.tape.grad_row(o);
            for (t, &v) in vars.iter().enumerate() {
                row[v as usize] = self.grads[p0 + t];
            }
            self.joint_b[k] = self.targets[k] - self.mid_vals.get(o);
        }
        for i in 0..n {
            self.joint_d[i] = x[i] - self.mids[i];
        }
        if !precond_gauss_seidel(
            &self.joint_a,
            &self.joint_b,
            &mut self.joint_d,
            &mut self.lin,
        ) {
            return false;
        }
        for i in 0..n {
            x[i] = x[i] & (self.joint_d[i] + self.mids[i]);
            if x[i].is_empty() {
                return false;
            }
        }
        true
    }
}

impl Contractor for CtcTape {
    fn contract(&mut self, x: &mut IntervalBox) {
        debug_assert_eq!(
            x.len(),
            self.tape.n_vars(),
            "box and tape dimensions differ"
        );
        // The whole forward-backward pass, load and store included, runs inside the rounding
        // back-end's entry point (one call frame).
        if self.centered == CenteredForm::Off {
            run_fastest(self.hw, Hc4::<false> { ctc: self, x });
        } else {
            self.contract_centred(x);
        }
    }

    fn involves(&self, dim: usize) -> bool {
        self.tape.uses_var(dim)
    }
}

/// [`CtcTape`]'s forward-backward pass as a job for [`run_fastest`] (compiled once per rounding
/// back-end).
struct Hc4<'a, const CENTRED: bool> {
    ctc: &'a mut CtcTape,
    x: &'a mut IntervalBox,
}

impl<const CENTRED: bool> RoundingTask for Hc4<'_, CENTRED> {
    type Output = bool;
    /// False if the box is (or was made) empty.
    #[inline(always)]
    fn run<R: Rounding>(self, r: R) -> bool {
        if !self.ctc.vals.load_nonempty(self.x.as_slice()) {
            return false; // an empty box stays as it is
        }
        let ok = self.ctc.hc4::<R, CENTRED>(r, self.x);
        if !ok {
            self.x.set_empty();
        }
        ok
    }
}
