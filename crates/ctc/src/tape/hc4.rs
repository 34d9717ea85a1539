//! The HC4-revise passes over a lowered tape: forward, backward, and both fused.

use super::Tape;
use super::lower::{NO_TARGET, Step};
use super::ops::{backward_step, forward_step};
use super::workspace::{Flags, Ws};
use setloc_interval::Interval;
use setloc_interval::internal::{IntervalVec, Portable, Rounding};

impl Tape {
    /// Forward (natural) evaluation: `vals` is a workspace whose first `n_vars` intervals hold
    /// the variables.
    #[inline]
    pub fn forward(&self, vals: &mut IntervalVec) {
        self.forward_inline(Portable, vals);
    }

    /// [`Tape::forward`] on rounding back-end `r`, inlined always: into CtcHc4's contraction,
    /// where it runs next to [`Tape::backward`] (a call is a measurable share of a small
    /// tape's pass). `+ − × ÷ sqr sqrt` round with `r`, the other operations portably.
    #[inline(always)]
    pub(crate) fn forward_inline<R: Rounding>(&self, r: R, vals: &mut IntervalVec) {
        self.forward_ws(r, &mut Ws::new(vals, self.init.len()));
    }

    #[inline(always)]
    fn forward_ws<R: Rounding>(&self, r: R, vals: &mut Ws<'_>) {
        Self::forward_revise_ws::<R, false>(&self.steps, r, vals, &[], &mut Flags::none());
    }

    /// The forward pass; with `REVISE`, each step computing an output intersects it with its
    /// target at once (and sets its change flag, as [`Tape::revise_but_vars`] does); false if
    /// one is then empty (the box is infeasible, the pass stops there).
    #[inline(always)]
    fn forward_revise_ws<R: Rounding, const REVISE: bool>(
        steps: &[Step],
        r: R,
        vals: &mut Ws<'_>,
        targets: &[Interval],
        dirty: &mut Flags<'_>,
    ) -> bool {
        for s in steps {
            let a = vals.get(s.a);
            let f = forward_step(r, vals, s, a).0;
            if REVISE && s.target != NO_TARGET {
                if !revise_output(vals, dirty, s.out, f, targets[s.target as usize]) {
                    return false;
                }
            } else {
                vals.set(s.out, f);
            }
        }
        true
    }

    /// Backward (HC4-revise) propagation after the outputs were intersected with their targets
    /// (`vals` as left by [`Tape::forward`]). Returns `false` if some slot became empty (the box
    /// is infeasible; the variables are then not all narrowed).
    ///
    /// `dirty` (one flag per workspace slot) marks the slots narrowed since the forward pass:
    /// the caller marks the outputs its targets narrowed, each step marks the operands it
    /// narrows. A step whose result is not marked is skipped, exactly: its result still holds
    /// the forward value `f(a, b)`, which encloses `f` over the operands (narrowed or not), so
    /// its reverse operation would return them unchanged. All flags `true` processes every
    /// step. The flags of the instruction slots are cleared on the way (those of variables and
    /// sinks are never read). The sinks are reset first, so that a skipped step cannot leave
    /// an empty sink from an earlier call behind.
    #[inline(always)] // into CtcHc4's contraction (a call costs the ring benchmark ~4 %)
    pub fn backward(&self, vals: &mut IntervalVec, dirty: &mut [bool]) -> bool {
        self.backward_but_vars(Portable, vals, dirty) && !vals.any_empty(0..self.n_vars)
    }

    /// [`Tape::backward`] without the emptiness test of the variables (left to the caller, who
    /// reads them next anyway): `false` if a sink is empty; otherwise some slot became empty
    /// iff some variable is.
    #[inline(always)]
    pub(crate) fn backward_but_vars<R: Rounding>(
        &self,
        r: R,
        vals: &mut IntervalVec,
        dirty: &mut [bool],
    ) -> bool {
        let mut vals = Ws::new(vals, self.init.len());
        let dirty = &mut Flags::new(dirty, &vals);
        self.backward_ws(r, &mut vals, dirty)
    }

    /// HC4-revise after [`Tape::forward`]: intersects output `k` with `targets[k]` and sets its
    /// change flag (see [`Tape::backward`]), then [`Tape::backward_but_vars`] on the same view
    /// of the workspace (one set of length checks, none per output). `false` if an output is
    /// empty, else as `backward_but_vars`.
    #[inline(always)]
    pub(crate) fn revise_but_vars<R: Rounding>(
        &self,
        r: R,
        vals: &mut IntervalVec,
        targets: &[Interval],
        dirty: &mut [bool],
    ) -> bool {
        let mut vals = Ws::new(vals, self.init.len());
        let dirty = &mut Flags::new(dirty, &vals);
        self.revise_ws(r, &mut vals, targets, dirty)
    }

    /// [`Tape::forward`] then [`Tape::revise_but_vars`], on one view of the workspace, with
    /// each output intersected with its target by the step that computes it (one loop fewer;
    /// later steps reading that slot then see the narrower value, which is still an enclosure
    /// of every feasible point).
    #[inline(always)]
    pub(crate) fn hc4_but_vars<R: Rounding>(
        &self,
        r: R,
        vals: &mut IntervalVec,
        targets: &[Interval],
        dirty: &mut [bool],
    ) -> bool {
        let mut vals = Ws::new(vals, self.init.len());
        let dirty = &mut Flags::new(dirty, &vals);
        if let Some((last, rest)) = self.steps.split_last().filter(|_| self.fuse_last) {
            // The last step's backward step follows its forward step at once: its result,
            // operand and squares stay in registers (and its change flag is not used), where
            // the two passes stored and reloaded them (two store-to-load round trips on the
            // critical path, and a second dispatch).
            if !Self::forward_revise_ws::<R, true>(rest, r, &mut vals, targets, dirty) {
                return false;
            }
            // As the backward pass would read it: forward steps write only results and squares,
            // and no output is loose.
            let a = vals.get(last.a);
            let (f, t) = forward_step(r, &mut vals, last, a);
            let z = f & targets[last.target as usize];
            vals.set(last.out, z);
            if z.is_empty() {
                return false;
            }
            self.reset_sinks(&mut vals);
            if narrowed(z, f) {
                backward_step(r, &mut vals, dirty, last, z, a, |_| t);
            }
            return self.backward_steps(r, &mut vals, dirty, rest);
        }
        if !Self::forward_revise_ws::<R, true>(&self.steps, r, &mut vals, targets, dirty) {
            return false;
        }
        for &k in &self.loose_outputs {
            let k = k as usize;
            let o = self.outputs[k];
            let f = vals.get(o);
            if !revise_output(&mut vals, dirty, o, f, targets[k]) {
                return false;
            }
        }
        self.backward_ws(r, &mut vals, dirty)
    }

    #[inline(always)]
    fn revise_ws<R: Rounding>(
        &self,
        r: R,
        vals: &mut Ws<'_>,
        targets: &[Interval],
        dirty: &mut Flags<'_>,
    ) -> bool {
        for (&o, &y) in self.outputs.iter().zip(targets) {
            let f = vals.get(o);
            if !revise_output(vals, dirty, o, f, y) {
                return false;
            }
        }
        self.backward_ws(r, vals, dirty)
    }

    #[inline(always)]
    fn backward_ws<R: Rounding>(&self, r: R, vals: &mut Ws<'_>, dirty: &mut Flags<'_>) -> bool {
        self.reset_sinks(vals);
        self.backward_steps(r, vals, dirty, &self.steps)
    }

    /// Sets the sinks entire (see [`Step`]), before a backward pass.
    #[inline(always)]
    fn reset_sinks(&self, vals: &mut Ws<'_>) {
        for k in self.n_slots..self.n_ws {
            vals.set(k as u32, Interval::ENTIRE);
        }
    }

    /// The backward pass over `steps` (a prefix of the tape's), in reverse order, and the
    /// final emptiness test of the sinks (see [`Tape::backward_ws`]).
    #[inline(always)]
    fn backward_steps<R: Rounding>(
        &self,
        r: R,
        vals: &mut Ws<'_>,
        dirty: &mut Flags<'_>,
        steps: &[Step],
    ) -> bool {
        for s in steps.iter().rev() {
            // Read and cleared: each instruction slot is the result of one step only, so the
            // flags are all false again at the end (the caller need not clear them).
            if !dirty.take(s.out) {
                continue;
            }
            let z = vals.get(s.out);
            let a = vals.get(s.a);
            backward_step(r, vals, dirty, s, z, a, |v: &Ws| {
                (v.get(s.aux2), v.get(s.aux))
            });
        }
        // See `Step`: an empty slot anywhere shows in a variable or a sink.
        !vals.0.any_empty(self.n_slots..self.n_ws)
    }
}

/// Stores the forward value `f` of output slot `o` intersected with its target `y`, and sets
/// the slot's change flag; false if that is empty. (Backward leaves every flag false; one left
/// over by an early return of the caller only makes the next call process a step for nothing.)
#[inline(always)]
fn revise_output(vals: &mut Ws, dirty: &mut Flags, o: u32, f: Interval, y: Interval) -> bool {
    let v = f & y;
    vals.set(o, v);
    dirty.put(o, narrowed(v, f));
    !v.is_empty()
}

/// [`store`] of both narrowed operands `(a2, b2)` of a binary step, whose old values are
/// `(a, b)`.
#[inline(always)]
pub(super) fn store2(
    vals: &mut Ws,
    dirty: &mut Flags,
    s: &Step,
    (a2, b2): (Interval, Interval),
    (a, b): (Interval, Interval),
) {
    store(vals, dirty, s.wa, a2, a);
    store(vals, dirty, s.wb, b2, b);
}

/// Stores a narrowed operand and marks its slot if it changed.
#[inline(always)]
pub(super) fn store(vals: &mut Ws, dirty: &mut Flags, w: u32, new: Interval, old: Interval) {
    vals.set(w, new);
    dirty.mark(w, narrowed(new, old));
}

/// Whether `new ⊆ old` is narrower. A non-empty `new` has bounds, not NaN, inside `old`'s, so
/// it is narrower iff a bound moved inward; an empty `new` (`[+∞, −∞]`) counts as narrower
/// unless `old` was empty too, when no step reads it anyway. (Two comparisons, no `!=` with
/// its unordered case.)
#[inline(always)]
pub(super) fn narrowed(new: Interval, old: Interval) -> bool {
    new.inf() > old.inf() || new.sup() < old.sup()
}

#[cfg(test)]
mod tests {
    use super::super::Tape;
    use super::*;
    use crate::Expr;

    /// HC4 with the last step fused across the passes gives, bit for bit, what the forward
    /// pass followed by the backward pass gives, whatever the last operation.
    #[test]
    fn the_fused_last_step_contracts_as_the_two_passes() {
        use crate::test_rng::uniform;
        let (x, y, w) = (Expr::var(0), Expr::var(1), Expr::var(2));
        let c = |v: f64| Expr::constant(v);
        // Each list's last step is a different operation (the fused one).
        let cases: Vec<(Vec<Expr>, Vec<Interval>)> = vec![
            (vec![x.sqr() + y.sqr()], vec![Interval::new(1.0, 1.01)]),
            (vec![&x + y.sqr()], vec![Interval::new(0.5, 0.7)]),
            (
                vec![
                    &x * &y - w.sin(),
                    (&x - 1.0).sqr() + (&y + 0.5).sqr() + w.sqr(),
                ],
                vec![Interval::new(-0.2, 0.1), Interval::new(0.3, 0.9)],
            ),
            (
                vec![(&x - &y) * (&w + 2.0)],
                vec![Interval::new(-0.5, 0.25)],
            ),
            (vec![&x / (c(0.5) + w.sqr())], vec![Interval::new(0.1, 0.4)]),
            (
                vec![(x.sqr() + y.sqr()).sqrt()],
                vec![Interval::new(0.2, 0.5)],
            ),
            (vec![w.cos() * &x + &y], vec![Interval::new(-0.1, 0.1)]),
            (vec![&x * &x - &y], vec![Interval::new(0.0, 0.3)]),
        ];
        let (mut centre, mut radius) = (uniform(5, -1.5, 1.5), uniform(9, 0.0, 1.2));
        let mut narrowed = 0;
        for (exprs, targets) in &cases {
            let tape = Tape::compile(exprs, 3);
            assert!(tape.fuse_last, "{exprs:?}");
            let (mut fused, mut split) = (tape.workspace(), tape.workspace());
            let mut dirty = vec![false; fused.len()];
            for _ in 0..1500 {
                let b: Vec<Interval> = (0..3)
                    .map(|_| {
                        let m = centre();
                        Interval::new(m - radius(), m + radius())
                    })
                    .collect();
                fused.load(&b);
                let ok_fused = tape.hc4_but_vars(Portable, &mut fused, targets, &mut dirty)
                    && !fused.any_empty(0..3);
                // The two passes one after the other (as the centred form runs them).
                split.load(&b);
                tape.forward(&mut split);
                let ok_split = tape.revise_but_vars(Portable, &mut split, targets, &mut dirty)
                    && !split.any_empty(0..3);
                assert_eq!(ok_fused, ok_split, "{exprs:?} on {b:?}");
                if !ok_fused {
                    continue;
                }
                for (i, bi) in b.iter().enumerate() {
                    let (p, q) = (fused.get(i), split.get(i));
                    assert!(
                        p.inf().to_bits() == q.inf().to_bits()
                            && p.sup().to_bits() == q.sup().to_bits(),
                        "{exprs:?} on {b:?}: {p} vs {q}"
                    );
                    narrowed += usize::from(p != *bi);
                }
            }
        }
        assert!(narrowed > 2000, "only {narrowed} variables narrowed");
        // A loose output (here the variable x) keeps the two passes.
        let loose = Tape::compile(&[x.clone(), x.sqr() + y.sqr()], 2);
        assert!(!loose.fuse_last);
    }

    /// bit for bit, what processing every step gives — also right after an infeasible box,
    /// whose empty sinks must not leak into the next call.
    #[test]
    fn skipping_unchanged_steps_changes_nothing() {
        let (x, y, w) = (Expr::var(0), Expr::var(1), Expr::var(2));
        let (c, s) = (w.cos(), w.sin());
        let lx = Expr::constant(2.0) - &x;
        let ly = Expr::constant(-1.0) - &y;
        let exprs = [
            &c * &lx + &s * &ly,
            -(&s * &lx) + &c * &ly,
            (x.sqr() + y.sqr()).sqrt(),
            &lx / (Expr::constant(0.5) + w.sqr()),
        ];
        let targets = [
            Interval::new(1.0, 1.3),
            Interval::new(-1.2, -0.8),
            Interval::new(0.2, 0.5),
            Interval::new(-10.0, 10.0),
        ];
        let tape = Tape::compile(&exprs, 3);
        let mut rnd = crate::test_rng::uniform(42, 0.0, 1.0);
        let mut tracked = tape.workspace();
        let mut dirty = vec![false; tracked.len()];
        for _ in 0..3000 {
            let b: Vec<Interval> = (0..3)
                .map(|_| {
                    let lo = 4.0 * rnd() - 2.0;
                    Interval::new(lo, lo + 2.0 * rnd())
                })
                .collect();
            // Reference: every step processed, on a fresh workspace.
            let mut full = tape.workspace();
            full.load(&b);
            tape.forward(&mut full);
            tracked.load(&b);
            tape.forward(&mut tracked);
            let mut empty = false;
            let mut all = vec![true; full.len()];
            for (&o, &t) in tape.outputs().iter().zip(&targets) {
                let f = full.get(o as usize);
                let v = f & t;
                full.set(o as usize, v);
                tracked.set(o as usize, v);
                dirty[o as usize] = v != f;
                all[o as usize] = true;
                empty |= v.is_empty();
            }
            if empty {
                continue;
            }
            let ok_full = tape.backward(&mut full, &mut all);
            let ok_tracked = tape.backward(&mut tracked, &mut dirty);
            assert_eq!(ok_full, ok_tracked, "{b:?}");
            if ok_full {
                for i in 0..3 {
                    let (p, q) = (full.get(i), tracked.get(i));
                    assert!(
                        p.inf().to_bits() == q.inf().to_bits()
                            && p.sup().to_bits() == q.sup().to_bits(),
                        "{b:?}: {p} vs {q}"
                    );
                }
            }
        }
    }
}
