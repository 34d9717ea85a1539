//! Lowering: the instructions as the hot loops run them ([`Step`]s), with the write slots of
//! read-only operands (sinks), the targets applied by the steps, and the workspace padding.

use super::Instr;
use super::ops::{Code, Op, code};
use super::peephole::fuse_sums_of_squares;
use setloc_interval::Interval;
use setloc_interval::internal::IntervalVec;

/// One instruction as [`Tape::forward`] and [`Tape::backward`] run it.
///
/// Backward writes the narrowed operands to `wa`, `wb` unconditionally: the operand's own slot
/// when it is writable (a variable or an instruction result), else a *sink* slot of its own
/// past the slots proper, for a constant or a parameter, which must keep its value. Nothing
/// reads a sink but the final emptiness check, so no step tests writability or emptiness:
///
/// * an empty narrowing of a read-only operand stays in its sink until that check;
/// * every reverse operation returns narrowings inside its operands, and all of them empty
///   when the result `z` is empty (tested below), so an empty instruction slot empties all
///   its operands in turn when its own step runs, down to variables and sinks.
///
/// Hence some narrowing is empty iff some variable or sink is empty at the end, and otherwise
/// every step computes exactly what a step-by-step check would have.
#[derive(Clone, Copy, Debug)]
pub(super) struct Step {
    pub(super) code: Code,
    pub(super) out: u32,
    pub(super) a: u32,
    /// Equal to `a` for unary operations.
    pub(super) b: u32,
    pub(super) wa: u32,
    /// Unused for unary operations and [`Code::Same`].
    pub(super) wb: u32,
    /// The output (index into the targets) whose slot this step computes, intersected with
    /// its target as soon as it is computed (HC4 only, see [`Tape::hc4_but_vars`]); `NO_TARGET`
    /// if none, or if that output is revised by the loop over [`Tape::loose_outputs`].
    pub(super) target: u32,
    /// [`Code::AddSqr`], [`Code::SqrAddSqr`]: the slot of the square of `b` (unused otherwise).
    pub(super) aux: u32,
    /// [`Code::SqrAddSqr`]: the slot of the square of `a` (unused otherwise).
    pub(super) aux2: u32,
}

pub(super) const NO_TARGET: u32 = u32::MAX;

/// What [`lower`] adds to the tape.
pub(super) struct Lowered {
    pub(super) steps: Vec<Step>,
    pub(super) n_ws: usize,
    pub(super) loose_outputs: Vec<u32>,
    pub(super) fuse_last: bool,
}

/// Lowers `instrs` (results from slot `first_instr_slot` on) to steps; `init` (the slots
/// proper) gains the sinks and the padding.
pub(super) fn lower(
    instrs: &[Instr],
    outputs: &[u32],
    n_vars: usize,
    first_instr_slot: usize,
    init: &mut IntervalVec,
) -> Lowered {
    let writable = |s: u32| (s as usize) < n_vars || s as usize >= first_instr_slot;
    let mut sink = |s: u32| {
        if writable(s) {
            s
        } else {
            init.push(Interval::ENTIRE);
            init.len() as u32 - 1
        }
    };
    let steps: Vec<Step> = instrs
        .iter()
        .map(|ins| {
            let code = code(ins.op, ins.a == ins.b);
            let wa = sink(ins.a);
            let two = matches!(ins.op, Op::Binary(_)) && ins.a != ins.b;
            let wb = if two { sink(ins.b) } else { wa };
            Step {
                code,
                out: ins.out,
                a: ins.a,
                b: ins.b,
                wa,
                wb,
                target: NO_TARGET,
                aux: NO_TARGET,
                aux2: NO_TARGET,
            }
        })
        .collect();
    let mut steps = steps;
    let mut loose_outputs = Vec::new();
    for (k, &o) in outputs.iter().enumerate() {
        let step = (o as usize).checked_sub(first_instr_slot);
        match step.map(|i| &mut steps[i]) {
            Some(s) if s.target == NO_TARGET => s.target = k as u32,
            _ => loose_outputs.push(k as u32),
        }
    }
    let steps = fuse_sums_of_squares(steps, instrs, first_instr_slot, outputs);
    let fuse_last = steps.last().is_some_and(|s| s.target != NO_TARGET) && loose_outputs.is_empty();
    // Slots and sinks, then padding (entire, never used) to a power of two: the hot loops
    // index the workspace modulo its length, which needs no bounds checks (see `Ws`).
    let n_ws = init.len();
    while !init.len().is_power_of_two() {
        init.push(Interval::ENTIRE);
    }
    Lowered {
        steps,
        n_ws,
        loose_outputs,
        fuse_last,
    }
}

#[cfg(test)]
mod tests {
    use super::super::Tape;
    use super::*;
    use crate::Expr;

    /// Outputs applied by their step and outputs revised by the loop (a bare variable, a
    /// second target on a shared slot) together give the intersection of all the targets.
    #[test]
    fn every_target_is_applied_whether_by_its_step_or_by_the_loop() {
        use crate::{Contractor, CtcHc4};
        use setloc_interval::IntervalBox;
        let x = Expr::var(0);
        let tape = Tape::compile(&[x.clone(), x.sqr(), x.sqr()], 1);
        // x is a variable; the second x² shares the first one's slot.
        assert_eq!(tape.loose_outputs, vec![0, 2]);
        assert_eq!(
            tape.steps.iter().filter(|s| s.target != NO_TARGET).count(),
            1
        );
        let cases = [
            ([0.5, 2.5], [0.0, 1.0], [0.25, 4.0], Some([0.5, 1.0])),
            ([-3.0, 3.0], [0.0, 1.0], [0.25, 4.0], Some([-1.0, 1.0])),
            ([-3.0, 3.0], [0.0, 1.0], [1.5, 4.0], None),
            ([1.5, 2.5], [0.0, 9.0], [0.25, 4.0], Some([1.5, 2.0])),
        ];
        for (tx, tsq, tsq2, want) in cases {
            let iv = |b: [f64; 2]| Interval::new(b[0], b[1]);
            let mut c = CtcHc4::new(
                &[(x.clone(), iv(tx)), (x.sqr(), iv(tsq)), (x.sqr(), iv(tsq2))],
                1,
            );
            let mut b = IntervalBox::new(&[Interval::new(-3.0, 3.0)]);
            c.contract(&mut b);
            match want {
                None => assert!(b.is_empty(), "{b:?}"),
                Some(w) => {
                    let (got, w) = (b[0], iv(w));
                    assert!(got.is_superset(w), "{got:?} misses {w:?}");
                    assert!(
                        got.inf() > w.inf() - 1e-9 && got.sup() < w.sup() + 1e-9,
                        "{got:?}"
                    );
                }
            }
        }
    }
}
