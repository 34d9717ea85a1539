//! The sparse forward-mode gradient: the plan fixed at compile time and its evaluation.

use super::ops::{BinaryOp, Op, binary_grad_runs, deriv1, deriv2};
use super::{Instr, Tape};
use rustc_hash::FxHashMap as HashMap;
use setloc_interval::Interval;
use setloc_interval::internal::IntervalVec;

/// Sparse forward-mode differentiation plan, fixed at compile time.
///
/// Every slot `s` has a *row*: the variables it depends on (structurally), in increasing order,
/// `row_vars[row_start[s]..row_start[s + 1]]`; the derivative `∂s/∂x_{row_vars[p]}` lives at
/// position `p` of the gradient arena. Derivatives outside the row are identically zero and are
/// neither stored nor computed. A variable's row is itself, with the constant derivative 1;
/// constants and parameters have empty rows.
///
/// Derivatives that are the same on every box are computed here, once, and kept in the initial
/// arena: those of the variables, and whatever sums, differences and negations make of
/// constants only (`∂(c − x)/∂x = −1`), computed by the same interval operations as at run
/// time, so bit for bit the same. [`Tape::forward_grad_sparse`] writes the other entries of the
/// instruction rows only.
#[derive(Clone, Debug, Default)]
pub(super) struct GradPlan {
    row_start: Vec<u32>,
    row_vars: Vec<u32>,
    /// Per instruction with a non-constant entry: what to compute.
    instrs: Vec<GradInstr>,
    /// `(d_out, d_a, d_b)` arena positions, `NONE` where the operand does not depend on the
    /// variable; per instruction, grouped as [`GradInstr::runs`] says.
    entries: Vec<[u32; 3]>,
    /// The initial arena: the constant derivatives, 0 elsewhere.
    init: Vec<Interval>,
}

/// Marks a missing operand derivative (structurally zero).
pub(super) const NONE: u32 = u32::MAX;

/// An instruction's entries, by which operand derivatives they have, so that the loops over
/// them test nothing per entry: `entries[first..runs[0]]` have both, `..runs[1]` only `d_a`
/// (for unary operations: all of them), `..runs[2]` only `d_a`, equal to ±1 (a multiplication
/// by it is a sign change and the rounding `mul` would apply), then likewise `..runs[3]` only
/// `d_b`, `..runs[4]` only `d_b = ±1`.
#[derive(Clone, Copy, Debug)]
struct GradInstr {
    op: Op,
    a: u32,
    b: u32,
    out: u32,
    first: u32,
    runs: [u32; 5],
    /// For `sin`/`cos`: a slot holding `cos a` / `sin a` if the tape computes it (else NONE).
    partner: u32,
}

impl Tape {
    /// A fresh sparse gradient arena for [`Tape::forward_grad_sparse`].
    pub fn grad_workspace(&self) -> Vec<Interval> {
        self.grad.init.clone()
    }

    /// The sparse gradient row of `slot`: the variables it depends on (increasing) and the
    /// arena position of the first one (the others follow contiguously). Derivatives with
    /// respect to the other variables are identically zero.
    pub fn grad_row(&self, slot: usize) -> (&[u32], usize) {
        (self.grad.row(slot), self.grad.row_start[slot] as usize)
    }

    /// Forward evaluation with the sparse interval gradient: after the call, for every slot `s`,
    /// `grads[p + k]` encloses `∂s/∂x_{vars[k]}` over the box in the first `n_vars` intervals of `vals`, where
    /// `(vars, p) = grad_row(s)`. `grads` must come from [`Tape::grad_workspace`] (only
    /// instruction rows are written; the variables' unit derivatives are kept from it).
    pub fn forward_grad_sparse(&self, vals: &mut IntervalVec, grads: &mut [Interval]) {
        self.forward(vals);
        self.grad_sparse(vals, grads);
    }

    /// The gradient pass of [`Tape::forward_grad_sparse`] on forward values already computed.
    pub fn grad_sparse(&self, vals: &IntervalVec, grads: &mut [Interval]) {
        let entries = &self.grad.entries;
        for gi in &self.grad.instrs {
            let (a, b, z) = (
                vals.get(gi.a as usize),
                vals.get(gi.b as usize),
                vals.get(gi.out as usize),
            );
            let r = gi.runs.map(|e| e as usize);
            let runs = [
                &entries[gi.first as usize..r[0]],
                &entries[r[0]..r[1]],
                &entries[r[1]..r[2]],
                &entries[r[2]..r[3]],
                &entries[r[3]..r[4]],
            ];
            match gi.op {
                Op::Unary(u) => {
                    // dz = f'(a) · da (the factor computed once for all variables).
                    let partner = (gi.partner != NONE).then(|| vals.get(gi.partner as usize));
                    let factor = u.factor(a, z, partner);
                    for &[o, pa, _] in runs[1] {
                        grads[o as usize] = deriv1(u, factor, grads[pa as usize]);
                    }
                    // Only `factor · (±1)` entries are put in this run.
                    for &[o, pa, _] in runs[2] {
                        grads[o as usize] = factor.mul_sign(grads[pa as usize].inf() < 0.0);
                    }
                }
                Op::Binary(o) => binary_grad_runs(o, z, a, b, runs, grads),
            }
        }
    }
}

/// `2·x`, exact in f64 except where a bound overflows: a lower bound past `MAX` becomes `MAX`
/// (not `+∞`, which would make the interval empty), an upper bound below `−MAX` becomes `−MAX`.
#[inline(always)]
pub(super) fn twice(x: Interval) -> Interval {
    if x.is_empty() {
        return x;
    }
    let (lo, hi) = (2.0 * x.inf(), 2.0 * x.sup());
    Interval::new(
        if lo == f64::INFINITY { f64::MAX } else { lo },
        if hi == f64::NEG_INFINITY {
            -f64::MAX
        } else {
            hi
        },
    )
}

/// The entries of one binary instruction (see [`GradInstr`]).
#[inline(always)]
pub(super) fn binary_runs(
    o: BinaryOp,
    z: Interval,
    a: Interval,
    b: Interval,
    runs: [&[[u32; 3]]; 5],
    grads: &mut [Interval],
) {
    for &[out, pa, pb] in runs[0] {
        let (da, db) = (grads[pa as usize], grads[pb as usize]);
        grads[out as usize] = deriv2(o, z, a, b, Some(da), Some(db));
    }
    for &[out, pa, _] in runs[1] {
        grads[out as usize] = deriv2(o, z, a, b, Some(grads[pa as usize]), None);
    }
    // Unit runs exist for products only: `(±1) · b`, `a · (±1)`.
    for &[out, pa, _] in runs[2] {
        grads[out as usize] = b.mul_sign(grads[pa as usize].inf() < 0.0);
    }
    for &[out, _, pb] in runs[3] {
        grads[out as usize] = deriv2(o, z, a, b, None, Some(grads[pb as usize]));
    }
    for &[out, _, pb] in runs[4] {
        grads[out as usize] = a.mul_sign(grads[pb as usize].inf() < 0.0);
    }
}

impl GradPlan {
    pub(super) fn build(n_vars: usize, n_slots: usize, instrs: &[Instr]) -> GradPlan {
        let mut row_start = Vec::with_capacity(n_slots + 1);
        let mut row_vars: Vec<u32> = Vec::new();
        let mut init = Vec::new();
        row_start.push(0u32);
        for i in 0..n_vars {
            row_vars.push(i as u32);
            init.push(Interval::point(1.0));
            row_start.push(row_vars.len() as u32);
        }
        // Constants and parameters: empty rows.
        let first_instr = instrs.first().map_or(n_slots, |i| i.out as usize);
        for _ in n_vars..first_instr {
            row_start.push(row_vars.len() as u32);
        }
        // Partners (`cos a` for `sin a`, see `UnaryOp::partner`): the slot of each operation
        // that is some operation's partner, by operation and argument slot.
        let mut value_of = HashMap::default();
        for ins in instrs {
            if let Op::Unary(u) = ins.op
                && u.partner().is_some()
            {
                value_of.insert((u, ins.a), ins.out);
            }
        }
        // Per arena position: its value if it is the same on every box (see `GradPlan`).
        let mut konst: Vec<Option<Interval>> = init.iter().map(|&d| Some(d)).collect();
        let unit = |d: Option<Interval>| {
            d.is_some_and(|d| d == Interval::point(1.0) || d == Interval::point(-1.0))
        };
        let mut plan_instrs = Vec::new();
        let mut entries = Vec::new();
        for ins in instrs {
            debug_assert_eq!(ins.out as usize, row_start.len() - 1);
            let (ra, rb) = (ins.a as usize, ins.b as usize);
            let (sa, ea) = (row_start[ra] as usize, row_start[ra + 1] as usize);
            let (sb, eb) = (row_start[rb] as usize, row_start[rb + 1] as usize);
            let unary = matches!(ins.op, Op::Unary(_));
            // Whether `f'(a) · d_a` (resp. `d_a · b`, `a · d_b`) is a product computed by `mul`.
            let unit_mul = match ins.op {
                Op::Unary(u) => u.chain_is_product(),
                Op::Binary(o) => o.is_product(),
            };
            // The entries by run (see `GradInstr`).
            let mut runs: [Vec<[u32; 3]>; 5] = Default::default();
            // Merge the two sorted rows (a unary operation has no second row).
            let (mut p, mut q) = (sa, if unary { eb } else { sb });
            while p < ea || q < eb {
                let va = if p < ea { row_vars[p] } else { u32::MAX };
                let vb = if q < eb { row_vars[q] } else { u32::MAX };
                let v = va.min(vb);
                let da = if va == v {
                    p += 1;
                    (p - 1) as u32
                } else {
                    NONE
                };
                let db = if vb == v {
                    q += 1;
                    (q - 1) as u32
                } else {
                    NONE
                };
                let out = row_vars.len() as u32;
                row_vars.push(v);
                let ka = (da != NONE).then(|| konst[da as usize]);
                let kb = (db != NONE).then(|| konst[db as usize]);
                // Constant entries (negations, sums and differences of constants): operations
                // whose derivative reads no operand value, on constant operand derivatives,
                // computed as `forward_grad_sparse` would.
                let z = Interval::ENTIRE; // not read (see `constant_derivative`)
                let value = match (ins.op, ka, kb) {
                    (Op::Unary(u), Some(Some(d)), _) if u.constant_derivative() => {
                        Some(deriv1(u, u.factor(z, z, None), d))
                    }
                    (Op::Binary(o), ka, kb)
                        if o.constant_derivative() && ka != Some(None) && kb != Some(None) =>
                    {
                        Some(deriv2(o, z, z, z, ka.flatten(), kb.flatten()))
                    }
                    _ => None,
                };
                init.push(value.unwrap_or(Interval::ZERO));
                konst.push(value);
                if value.is_some() {
                    continue;
                }
                let run = match (ka, kb) {
                    (Some(_), Some(_)) if !unary => 0,
                    (Some(k), _) => {
                        if unit_mul && unit(k) {
                            2
                        } else {
                            1
                        }
                    }
                    (None, Some(k)) => {
                        if unit_mul && unit(k) {
                            4
                        } else {
                            3
                        }
                    }
                    (None, None) => unreachable!("an entry has an operand derivative"),
                };
                runs[run].push([out, da, db]);
            }
            row_start.push(row_vars.len() as u32);
            let first = entries.len() as u32;
            let mut ends = [0u32; 5];
            for (e, run) in ends.iter_mut().zip(&runs) {
                entries.extend_from_slice(run);
                *e = entries.len() as u32;
            }
            if ends[4] > first {
                let partner = match ins.op {
                    Op::Unary(u) => u.partner().and_then(|p| value_of.get(&(p, ins.a)).copied()),
                    Op::Binary(_) => None,
                }
                .unwrap_or(NONE);
                plan_instrs.push(GradInstr {
                    op: ins.op,
                    a: ins.a,
                    b: ins.b,
                    out: ins.out,
                    first,
                    runs: ends,
                    partner,
                });
            }
        }
        GradPlan {
            row_start,
            row_vars,
            instrs: plan_instrs,
            entries,
            init,
        }
    }

    /// Variables slot `s` depends on, in increasing order.
    pub(super) fn row(&self, s: usize) -> &[u32] {
        &self.row_vars[self.row_start[s] as usize..self.row_start[s + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Expr;

    /// by `mul_sign`) gives, bit for bit, what a dense forward-mode pass with the same
    /// formulas gives, and zeros are structural exactly outside the rows.
    #[test]
    #[allow(clippy::needless_range_loop)] // three rows of `dense` at once
    fn sparse_gradient_equals_the_dense_reference() {
        let (x, y, w) = (Expr::var(0), Expr::var(1), Expr::var(2));
        let exprs = [
            (2.0 - &x) * w.cos() - (3.0 - &y) * w.sin(),
            (2.0 - &x) * w.sin() + (3.0 - &y) * w.cos(),
            ((2.0 - &x) * w.cos() - (3.0 - &y) * w.sin()) / ((2.0 - &x) * w.sin() + 1.5),
            x.sqr() + y.sqr() + (&x - 1.0).sqr(),
            -(&x) + (1.0 - &y) - (&x - 4.0) + (-(&y) - (1.0 - &x)) * 2.0,
            (&x * &y) / (w.exp() + 1.0) + (&x + &x) * (&y - &y) + &x * &x,
            x.sqrt() + y.ln() + w.abs() + x.powi(3) + y.atan2(&x) + x.min(&y) + w.max(&x),
            (-(&w)).sin() * 0.5 + (1.0 - (2.0 - &x)) * (&y - 3.0),
        ];
        let t = Tape::compile(&exprs, 3);
        let boxes = [
            [
                Interval::new(0.5, 1.5),
                Interval::new(0.25, 2.0),
                Interval::new(-0.3, 0.2),
            ],
            [
                Interval::new(1.0, 1.0),
                Interval::new(2.0, 2.5),
                Interval::new(0.1, 0.4),
            ],
            [
                Interval::new(-1.0, 3.0),
                Interval::new(-2.0, 0.5),
                Interval::new(-4.0, 4.0),
            ],
            [
                Interval::new(0.0, 1e-300),
                Interval::new(1e300, f64::MAX),
                Interval::ENTIRE,
            ],
        ];
        let bits = |i: Interval| (i.inf().to_bits(), i.sup().to_bits());
        for bx in boxes {
            let mut vals = t.workspace();
            vals.load(&bx);
            let mut g = t.grad_workspace();
            t.forward_grad_sparse(&mut vals, &mut g);
            let n = t.n_vars();
            let mut dense = vec![vec![None; n]; vals.len()];
            for (v, row) in dense.iter_mut().enumerate().take(n) {
                row[v] = Some(Interval::point(1.0));
            }
            for ins in t.instrs() {
                let (sa, sb, so) = (ins.a as usize, ins.b as usize, ins.out as usize);
                let (a, b, z) = (vals.get(sa), vals.get(sb), vals.get(so));
                for v in 0..n {
                    let (da, db) = (dense[sa][v], dense[sb][v]);
                    dense[so][v] = match ins.op {
                        Op::Unary(u) => da.map(|da| deriv1(u, u.factor(a, z, None), da)),
                        Op::Binary(_) if da.is_none() && db.is_none() => None,
                        Op::Binary(o) => Some(deriv2(o, z, a, b, da, db)),
                    };
                }
            }
            for (s, row) in dense.iter().enumerate().take(t.n_slots()) {
                let (vars, p) = t.grad_row(s);
                for (v, d) in row.iter().enumerate() {
                    match vars.iter().position(|&u| u as usize == v) {
                        Some(k) => assert_eq!(bits(g[p + k]), bits(d.unwrap()), "slot {s} var {v}"),
                        None => assert!(d.is_none(), "slot {s} var {v}"),
                    }
                }
            }
        }
    }
}
