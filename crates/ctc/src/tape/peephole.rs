//! Peephole fusion of the lowered steps: sums of squares in one step ([`Code::AddSqr`],
//! [`Code::SqrAddSqr`]), and how the fused steps run forward and backward.

use super::Instr;
use super::hc4::{narrowed, store};
use super::lower::Step;
use super::ops::{Code, Op};
use super::workspace::{Flags, Ws};
use setloc_interval::Interval;
use setloc_interval::internal::Rounding;

/// Merges each square used only by one sum into that sum's step ([`Code::AddSqr`]): sums of
/// squares are everywhere in localisation (every range constraint), and the merged step saves
/// one dispatch and one round trip through the workspace on each pass. Only squares that are
/// no output and are read by nothing else are merged; the sum's other operand must not be the
/// squared slot itself (`x + x²`, whose two narrowings would then meet in one slot). The
/// square still gets its slot (gradients read it), written by the merged step.
pub(super) fn fuse_sums_of_squares(
    mut steps: Vec<Step>,
    instrs: &[Instr],
    first_instr_slot: usize,
    outputs: &[u32],
) -> Vec<Step> {
    let n = first_instr_slot + instrs.len();
    let mut uses = vec![0u32; n];
    for ins in instrs {
        uses[ins.a as usize] += 1;
        if matches!(ins.op, Op::Binary(_)) {
            uses[ins.b as usize] += 1;
        }
    }
    for &o in outputs {
        uses[o as usize] += 1; // an output is read by its target
    }
    let mut keep = vec![true; steps.len()];
    for j in 0..steps.len() {
        let sum = steps[j];
        if !matches!(sum.code, Code::Add) {
            continue;
        }
        for (t, p, wp) in [(sum.b, sum.a, sum.wa), (sum.a, sum.b, sum.wb)] {
            let Some(k) = (t as usize).checked_sub(first_instr_slot) else {
                continue;
            };
            let sq = steps[k];
            if !matches!(sq.code, Code::Sqr) || !keep[k] || uses[t as usize] != 1 || sq.a == p {
                continue;
            }
            steps[j] = Step {
                code: Code::AddSqr,
                a: p,
                wa: wp,
                b: sq.a,
                wb: sq.wa,
                aux: t,
                ..sum
            };
            keep[k] = false;
            // The other term a square too (of another slot): `a² + b²`.
            if let Some(k2) = (p as usize).checked_sub(first_instr_slot) {
                let sq2 = steps[k2];
                if matches!(sq2.code, Code::Sqr)
                    && keep[k2]
                    && uses[p as usize] == 1
                    && sq2.a != sq.a
                {
                    steps[j] = Step {
                        code: Code::SqrAddSqr,
                        a: sq2.a,
                        wa: sq2.wa,
                        aux2: p,
                        ..steps[j]
                    };
                    keep[k2] = false;
                }
            }
            break;
        }
    }
    steps
        .into_iter()
        .zip(keep)
        .filter_map(|(s, kept)| kept.then_some(s))
        .collect()
}

/// Forward step of [`Code::AddSqr`], `a + b²` (`b` the value of slot `b`): the square is
/// stored in its slot `aux` (every slot keeps its forward value: gradients read it) and in
/// `t.1`, for a backward step that follows at once.
#[inline(always)]
pub(super) fn add_sqr_forward<R: Rounding>(
    r: R,
    vals: &mut Ws<'_>,
    s: &Step,
    a: Interval,
    b: Interval,
    t: &mut (Interval, Interval),
) -> Interval {
    let sq = r.sqr(b);
    vals.set(s.aux, sq);
    t.1 = sq;
    r.add(a, sq)
}

/// Forward step of [`Code::SqrAddSqr`], `a² + b²` (`b` read from its slot): the squares
/// stored in `aux2`, `aux` and `t`.
#[inline(always)]
pub(super) fn sqr_add_sqr_forward<R: Rounding>(
    r: R,
    vals: &mut Ws<'_>,
    s: &Step,
    a: Interval,
    t: &mut (Interval, Interval),
) -> Interval {
    let (sa, sb) = (r.sqr(a), r.sqr(vals.get(s.b)));
    vals.set(s.aux2, sa);
    vals.set(s.aux, sb);
    *t = (sa, sb);
    r.add(sa, sb)
}

/// Backward step of [`Code::AddSqr`] on its narrowed result `z`, operands `a`, `b` and
/// square `t = b²`.
#[allow(clippy::too_many_arguments)] // the step's values, all in registers
#[inline(always)]
pub(super) fn add_sqr_backward<R: Rounding>(
    r: R,
    vals: &mut Ws<'_>,
    dirty: &mut Flags<'_>,
    s: &Step,
    z: Interval,
    a: Interval,
    b: Interval,
    t: Interval,
) {
    // `z = a + t`, `t = b²`: the two reverse steps in a row, the second one skipped,
    // exactly, when the first left `t` as it was. The narrowed `t ⊆ b²` has no negative
    // point (or is empty), so the reverse square need not clamp it.
    let (a2, t2) = r.add_rev(z, a, t);
    store(vals, dirty, s.wa, a2, a);
    if narrowed(t2, t) {
        vals.set(s.aux, t2);
        store(vals, dirty, s.wb, r.sqr_rev_nonneg(t2, b), b);
    }
}

/// Backward step of [`Code::SqrAddSqr`] on its narrowed result `z`, operands `a`, `b` and
/// squares `(ta, tb)`.
#[allow(clippy::too_many_arguments)] // the step's values, all in registers
#[inline(always)]
pub(super) fn sqr_add_sqr_backward<R: Rounding>(
    r: R,
    vals: &mut Ws<'_>,
    dirty: &mut Flags<'_>,
    s: &Step,
    z: Interval,
    a: Interval,
    b: Interval,
    (ta, tb): (Interval, Interval),
) {
    // As `AddSqr`, for both terms (their operands are distinct slots, so the order of the
    // two square steps does not matter).
    let (ta2, tb2) = r.add_rev(z, ta, tb);
    if narrowed(ta2, ta) {
        vals.set(s.aux2, ta2);
        store(vals, dirty, s.wa, r.sqr_rev_nonneg(ta2, a), a);
    }
    if narrowed(tb2, tb) {
        vals.set(s.aux, tb2);
        store(vals, dirty, s.wb, r.sqr_rev_nonneg(tb2, b), b);
    }
}

#[cfg(test)]
mod tests {
    use super::super::Tape;
    use super::*;
    use crate::Expr;
    use setloc_interval::Interval;

    /// A square read only by a sum is merged into the sum's step (both terms, when both are
    /// such squares), and the merged step contracts exactly as the separate steps do (compared
    /// with the same constraint where the square is also an output, with an entire target, so
    /// that it is not merged).
    #[test]
    fn merged_sums_of_squares_contract_as_the_two_steps() {
        use crate::{Contractor, CtcHc4, test_rng::uniform};
        use setloc_interval::IntervalBox;
        let (x, y, z) = (Expr::var(0), Expr::var(1), Expr::var(2));
        let sum = x.sqr() + y.sqr() + (&z - 1.0).sqr();
        let merged = Tape::compile(std::slice::from_ref(&sum), 3);
        let count = |t: &Tape, c: fn(&Code) -> bool| t.steps.iter().filter(|s| c(&s.code)).count();
        let add_sqr: fn(&Code) -> bool = |c| matches!(c, Code::AddSqr);
        let sqr_add_sqr: fn(&Code) -> bool = |c| matches!(c, Code::SqrAddSqr);
        // x² + y² in one step, then (…) + (z − 1)² in another.
        assert_eq!(
            (count(&merged, add_sqr), count(&merged, sqr_add_sqr)),
            (1, 1)
        );
        let y_range = Interval::new(1.0, 1.3);
        let mut a = CtcHc4::new(&[(sum.clone(), y_range)], 3);
        let mut b = CtcHc4::new(
            &[
                (sum, y_range),
                (x.sqr(), Interval::ENTIRE),
                (y.sqr(), Interval::ENTIRE),
                ((&z - 1.0).sqr(), Interval::ENTIRE),
            ],
            3,
        );
        assert_eq!(count(b.tape(), add_sqr) + count(b.tape(), sqr_add_sqr), 0);
        let (mut centre, mut radius) = (uniform(7, -1.5, 1.5), uniform(11, 0.0, 1.0));
        let mut narrowed = 0;
        for _ in 0..2000 {
            let bx: IntervalBox = (0..3)
                .map(|_| {
                    let c = centre();
                    Interval::new(c - radius(), c + radius())
                })
                .collect();
            let (mut xa, mut xb) = (bx.clone(), bx.clone());
            a.contract(&mut xa);
            b.contract(&mut xb);
            assert!(
                xa == xb || (xa.is_empty() && xb.is_empty()),
                "{bx:?}: {xa:?} vs {xb:?}"
            );
            narrowed += usize::from(xa != bx);
        }
        assert!(narrowed > 500, "only {narrowed} boxes narrowed");
    }
}
