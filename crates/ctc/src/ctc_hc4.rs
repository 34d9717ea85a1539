//! [`CtcHc4`]: the HC4-revise contractor of constraints compiled into one tape.

use crate::tape::Tape;
use crate::{Contractor, Expr};
use setloc_interval::internal::{
    Avx512, IntervalVec, Rounding, RoundingTask, preferred, run_fastest,
};
use setloc_interval::{Interval, IntervalBox};
use std::sync::Arc;

/// Contractor for the constraints `fᵢ(x) ∈ Yᵢ`, all compiled into one tape: one forward pass,
/// the outputs intersected with their targets, one backward pass (HC4-revise).
///
/// The first contractor of a tape: [`CtcCentred`](crate::CtcCentred) and
/// [`CtcJoint`](crate::CtcJoint) follow it on the same compiled tape, composed with `&`
/// (see [`CtcTape`](crate::CtcTape)).
///
/// ```
/// use setloc_ctc::{Contractor, CtcHc4, Expr};
/// use setloc_interval::{Interval, IntervalBox};
/// let (x, y) = (Expr::var(0), Expr::var(1));
/// let mut ring = CtcHc4::new(&[(x.sqr() + y.sqr(), Interval::new(1.0, 1.01))], 2);
/// let mut b = IntervalBox::new(&[Interval::new(0.9, 2.0), Interval::new(-0.1, 0.1)]);
/// ring.contract(&mut b);
/// assert!(b[0].sup() < 1.01 && b[0].inf() > 0.99);
/// ```
#[derive(Clone, Debug)]
pub struct CtcHc4 {
    pub(crate) tape: Arc<Tape>,
    pub(crate) targets: Vec<Interval>,
    pub(crate) vals: IntervalVec,
    /// The forward values of the last HC4 pass run for a following centred step (see
    /// [`CtcHc4::contract_keeping_forward`]), and whether that pass narrowed the box.
    pub(crate) fwd: IntervalVec,
    pub(crate) narrowed: bool,
    /// Slots narrowed since the forward pass (see [`Tape::backward`]).
    dirty: Vec<bool>,
    /// Hardware directed rounding for the forward-backward pass, where the CPU has it (see
    /// [`CtcHc4::portable`]).
    hw: Option<Avx512>,
}

impl CtcHc4 {
    /// Compiles the constraints `exprᵢ ∈ targetᵢ` over a box of `n_vars` dimensions.
    pub fn new(constraints: &[(Expr, Interval)], n_vars: usize) -> Self {
        let exprs: Vec<Expr> = constraints.iter().map(|(e, _)| e.clone()).collect();
        let tape = Tape::compile(&exprs, n_vars);
        let vals = tape.workspace();
        CtcHc4 {
            targets: constraints.iter().map(|&(_, y)| y).collect(),
            fwd: vals.clone(),
            narrowed: true,
            dirty: vec![false; vals.len()],
            vals,
            tape: Arc::new(tape),
            hw: preferred(),
        }
    }

    /// Rounds portably, even where the CPU has hardware directed rounding.
    ///
    /// By default the forward-backward pass rounds in hardware (AVX-512 embedded rounding)
    /// where the CPU supports it, unless the environment variable `SETLOC_PORTABLE_ROUNDING`
    /// is set. Both ways are rigorous; hardware rounding is exact (tightest), the portable
    /// way at most one ulp wider per bound (so results can differ in the last bits between
    /// machines; portable rounding makes them reproducible). The centred and joint steps
    /// always round portably.
    pub fn portable(mut self) -> Self {
        self.hw = None;
        self
    }

    /// True if the forward-backward pass rounds in hardware (see [`CtcHc4::portable`]).
    pub fn hardware_rounding(&self) -> bool {
        self.hw.is_some()
    }

    /// The compiled tape.
    #[doc(hidden)] // internal (see `setloc_ctc::internal`)
    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// Number of constraints (outputs of the tape).
    pub fn n_constraints(&self) -> usize {
        self.targets.len()
    }

    /// Sets parameter `k` (see [`Expr::param`]); a no-op if the expressions do not use it.
    pub fn set_param(&mut self, k: usize, value: Interval) {
        if let Some(s) = self.tape.param_slot(k) {
            self.vals.set(s, value);
        }
    }

    /// Replaces the target interval of constraint `i`.
    pub fn set_target(&mut self, i: usize, y: Interval) {
        self.targets[i] = y;
    }

    /// HC4 keeping what a centred step that follows reads: the forward values of the box as
    /// it was ([`CtcHc4::fwd`]) and whether the pass narrowed it. False if the box is (or was
    /// made) empty.
    #[inline]
    pub(crate) fn contract_keeping_forward(&mut self, x: &mut IntervalBox) -> bool {
        run_fastest(self.hw, Hc4::<true> { ctc: self, x })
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
}

impl Contractor for CtcHc4 {
    #[inline]
    fn contract(&mut self, x: &mut IntervalBox) {
        debug_assert_eq!(
            x.len(),
            self.tape.n_vars(),
            "box and tape dimensions differ"
        );
        // The whole forward-backward pass, load and store included, runs inside the rounding
        // back-end's entry point (one call frame).
        run_fastest(self.hw, Hc4::<false> { ctc: self, x });
    }

    fn involves(&self, dim: usize) -> bool {
        self.tape.uses_var(dim)
    }
}

/// [`CtcHc4`]'s forward-backward pass as a job for [`run_fastest`] (compiled once per rounding
/// back-end).
struct Hc4<'a, const CENTRED: bool> {
    ctc: &'a mut CtcHc4,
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
