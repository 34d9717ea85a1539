//! [`Tape`]: an expression DAG compiled once into a flat, topologically sorted instruction list.
//!
//! Slots are laid out as `[variables | constants and parameters | instruction results]`. Forward
//! evaluation runs the instructions in order, backward (HC4-revise) in reverse order; a node
//! used by several parents is narrowed by each of them before its own backward step runs, since
//! all of its parents come after it in the order. Structurally equal sub-expressions share one
//! slot (hash-consing), so nothing is evaluated twice.

use crate::expr::{BinaryOp, Expr, Node, UnaryOp};
use setloc_interval::{self as iv, Interval};
use std::collections::HashMap;

/// An operation of the tape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Op {
    /// One operand.
    Unary(UnaryOp),
    /// Two operands.
    Binary(BinaryOp),
}

/// One instruction: `slot[out] = op(slot[a], slot[b])` (`b` unused for unary ops).
#[derive(Clone, Copy, Debug)]
pub struct Instr {
    /// The operation.
    pub op: Op,
    /// Result slot.
    pub out: u32,
    /// First operand slot.
    pub a: u32,
    /// Second operand slot (equal to `a` for unary operations).
    pub b: u32,
}

/// A compiled set of expressions over `n_vars` variables.
#[derive(Clone, Debug)]
pub struct Tape {
    n_vars: usize,
    /// Value of every slot before a call: constants set, the rest entire.
    init: Vec<Interval>,
    /// First slot holding an instruction result (slots below it and ≥ n_vars are read-only).
    first_instr_slot: usize,
    instrs: Vec<Instr>,
    outputs: Vec<u32>,
    /// Slot of parameter k, if the parameter is used.
    params: Vec<Option<u32>>,
    var_used: Vec<bool>,
}

#[derive(Hash, PartialEq, Eq)]
enum Key {
    Const(u64, u64),
    Param(usize),
    Op(Op, u32, u32),
}

struct Compiler {
    n_vars: usize,
    leaves: Vec<Interval>,
    leaf_params: Vec<(usize, usize)>,
    instrs: Vec<(Op, u32, u32)>,
    keys: HashMap<Key, u32>,
    seen: HashMap<*const Node, u32>,
}

/// Temporary slot ids during compilation: vars, then leaves (`LEAF + k`), then instructions
/// (`INSTR + k`); renumbered densely at the end.
const LEAF: u32 = 1 << 30;
const INSTR: u32 = 1 << 31;

impl Compiler {
    fn slot(&mut self, e: &Expr) -> u32 {
        let ptr = std::rc::Rc::as_ptr(&e.0);
        if let Some(&s) = self.seen.get(&ptr) {
            return s;
        }
        let s = match e.node() {
            Node::Var(i) => {
                assert!(
                    *i < self.n_vars,
                    "variable {i} used but the tape has {} variables",
                    self.n_vars
                );
                *i as u32
            }
            Node::Const(c) => {
                let key = Key::Const(c.inf().to_bits(), c.sup().to_bits());
                self.leaf(key, *c, None)
            }
            Node::Param(k) => self.leaf(Key::Param(*k), Interval::ENTIRE, Some(*k)),
            Node::Unary(op, a) => {
                let a = self.slot(a);
                self.instr(Op::Unary(*op), a, a)
            }
            Node::Binary(op, a, b) => {
                let (mut a, mut b) = (self.slot(a), self.slot(b));
                if matches!(
                    op,
                    BinaryOp::Add | BinaryOp::Mul | BinaryOp::Min | BinaryOp::Max
                ) && b < a
                {
                    std::mem::swap(&mut a, &mut b); // commutative: one canonical order
                }
                self.instr(Op::Binary(*op), a, b)
            }
        };
        self.seen.insert(ptr, s);
        s
    }

    fn leaf(&mut self, key: Key, value: Interval, param: Option<usize>) -> u32 {
        if let Some(&s) = self.keys.get(&key) {
            return s;
        }
        let s = LEAF + self.leaves.len() as u32;
        if let Some(k) = param {
            self.leaf_params.push((k, self.leaves.len()));
        }
        self.leaves.push(value);
        self.keys.insert(key, s);
        s
    }

    fn instr(&mut self, op: Op, a: u32, b: u32) -> u32 {
        *self.keys.entry(Key::Op(op, a, b)).or_insert_with(|| {
            self.instrs.push((op, a, b));
            INSTR + self.instrs.len() as u32 - 1
        })
    }
}

impl Tape {
    /// Compiles `exprs` (the outputs, in order) over `n_vars` variables.
    ///
    /// # Panics
    /// If an expression uses a variable index `≥ n_vars` (a programming error).
    pub fn compile(exprs: &[Expr], n_vars: usize) -> Tape {
        let mut c = Compiler {
            n_vars,
            leaves: Vec::new(),
            leaf_params: Vec::new(),
            instrs: Vec::new(),
            keys: HashMap::new(),
            seen: HashMap::new(),
        };
        let roots: Vec<u32> = exprs.iter().map(|e| c.slot(e)).collect();
        let first_leaf = n_vars;
        let first_instr_slot = n_vars + c.leaves.len();
        let map = |s: u32| -> u32 {
            if s >= INSTR {
                (s - INSTR) + first_instr_slot as u32
            } else if s >= LEAF {
                (s - LEAF) + first_leaf as u32
            } else {
                s
            }
        };
        let mut init = vec![Interval::ENTIRE; first_instr_slot + c.instrs.len()];
        init[first_leaf..first_instr_slot].copy_from_slice(&c.leaves);
        let instrs: Vec<Instr> = c
            .instrs
            .iter()
            .enumerate()
            .map(|(k, &(op, a, b))| Instr {
                op,
                out: (first_instr_slot + k) as u32,
                a: map(a),
                b: map(b),
            })
            .collect();
        let n_params = c.leaf_params.iter().map(|&(k, _)| k + 1).max().unwrap_or(0);
        let mut params = vec![None; n_params];
        for &(k, leaf) in &c.leaf_params {
            params[k] = Some((first_leaf + leaf) as u32);
        }
        let mut var_used = vec![false; n_vars];
        for e in exprs {
            mark_vars(e, &mut var_used);
        }
        Tape {
            n_vars,
            init,
            first_instr_slot,
            instrs,
            outputs: roots.into_iter().map(map).collect(),
            params,
            var_used,
        }
    }

    /// Number of variables (box dimensions).
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// Number of slots (size of a workspace).
    pub fn n_slots(&self) -> usize {
        self.init.len()
    }

    /// The instructions, in evaluation order.
    pub fn instrs(&self) -> &[Instr] {
        &self.instrs
    }

    /// Slot of each output expression.
    pub fn outputs(&self) -> &[u32] {
        &self.outputs
    }

    /// True if variable `i` appears in some expression.
    pub fn uses_var(&self, i: usize) -> bool {
        self.var_used.get(i).copied().unwrap_or(false)
    }

    /// A fresh workspace: one value per slot, constants set.
    pub fn workspace(&self) -> Vec<Interval> {
        self.init.clone()
    }

    /// Slot of parameter `k` (None if the expressions never use it).
    pub fn param_slot(&self, k: usize) -> Option<usize> {
        self.params.get(k).copied().flatten().map(|s| s as usize)
    }

    /// True if backward steps may write into `slot` (variables and instruction results; not
    /// constants or parameters, which must keep their value across calls).
    #[inline(always)]
    fn writable(&self, slot: usize) -> bool {
        slot < self.n_vars || slot >= self.first_instr_slot
    }

    /// Forward (natural) evaluation: `vals[0..n_vars]` must hold the variables.
    #[inline]
    pub fn forward(&self, vals: &mut [Interval]) {
        for ins in &self.instrs {
            let a = vals[ins.a as usize];
            let b = vals[ins.b as usize];
            vals[ins.out as usize] = eval(ins.op, a, b);
        }
    }

    /// Backward (HC4-revise) propagation after the outputs were intersected with their targets.
    /// Returns `false` as soon as some slot becomes empty (the box is infeasible).
    #[inline]
    pub fn backward(&self, vals: &mut [Interval]) -> bool {
        for ins in self.instrs.iter().rev() {
            let z = vals[ins.out as usize];
            let (ia, ib) = (ins.a as usize, ins.b as usize);
            let (a, b) = (vals[ia], vals[ib]);
            let (a2, b2) = rev(ins.op, z, a, b);
            if a2.is_empty() || b2.is_empty() {
                return false;
            }
            if self.writable(ia) {
                vals[ia] = a2;
            }
            if matches!(ins.op, Op::Binary(_)) && self.writable(ib) {
                // For `x · x` (a == b) both narrowings apply to the same slot.
                vals[ib] = if ia == ib { a2 & b2 } else { b2 };
            }
        }
        true
    }

    /// Forward evaluation with the interval gradient (forward-mode differentiation):
    /// `grads[slot * n_vars + i]` encloses `∂slot/∂x_i` over the box in `vals[0..n_vars]`.
    pub fn forward_grad(&self, vals: &mut [Interval], grads: &mut [Interval]) {
        let n = self.n_vars;
        for g in grads[..self.first_instr_slot * n].iter_mut() {
            *g = Interval::ZERO;
        }
        for i in 0..n {
            grads[i * n + i] = Interval::point(1.0);
        }
        for ins in &self.instrs {
            let (ia, ib, io) = (ins.a as usize, ins.b as usize, ins.out as usize);
            let (a, b) = (vals[ia], vals[ib]);
            let z = eval(ins.op, a, b);
            vals[io] = z;
            for i in 0..n {
                let (da, db) = (grads[ia * n + i], grads[ib * n + i]);
                grads[io * n + i] = deriv(ins.op, z, a, b, da, db);
            }
        }
    }
}

fn mark_vars(e: &Expr, used: &mut [bool]) {
    match e.node() {
        Node::Var(i) => used[*i] = true,
        Node::Const(_) | Node::Param(_) => {}
        Node::Unary(_, a) => mark_vars(a, used),
        Node::Binary(_, a, b) => {
            mark_vars(a, used);
            mark_vars(b, used);
        }
    }
}

/// Forward value of one operation.
#[inline(always)]
pub(crate) fn eval(op: Op, a: Interval, b: Interval) -> Interval {
    match op {
        Op::Unary(u) => match u {
            UnaryOp::Neg => -a,
            UnaryOp::Sqr => a.sqr(),
            UnaryOp::Sqrt => a.sqrt(),
            UnaryOp::Powi(n) => a.powi(n),
            UnaryOp::Sin => a.sin(),
            UnaryOp::Cos => a.cos(),
            UnaryOp::Exp => a.exp(),
            UnaryOp::Ln => a.ln(),
            UnaryOp::Abs => a.abs(),
        },
        Op::Binary(o) => match o {
            BinaryOp::Add => a + b,
            BinaryOp::Sub => a - b,
            BinaryOp::Mul => a * b,
            BinaryOp::Div => a / b,
            BinaryOp::Atan2 => a.atan2(b),
            BinaryOp::Min => a.min(b),
            BinaryOp::Max => a.max(b),
        },
    }
}

/// Backward step of one operation: contracted operands given the result `z`.
#[inline(always)]
fn rev(op: Op, z: Interval, a: Interval, b: Interval) -> (Interval, Interval) {
    match op {
        Op::Unary(u) => {
            let a2 = match u {
                UnaryOp::Neg => iv::neg_rev(z, a),
                UnaryOp::Sqr => iv::sqr_rev(z, a),
                UnaryOp::Sqrt => iv::sqrt_rev(z, a),
                UnaryOp::Powi(n) => iv::powi_rev(z, a, n),
                UnaryOp::Sin => iv::sin_rev(z, a),
                UnaryOp::Cos => iv::cos_rev(z, a),
                UnaryOp::Exp => iv::exp_rev(z, a),
                UnaryOp::Ln => iv::ln_rev(z, a),
                UnaryOp::Abs => iv::abs_rev(z, a),
            };
            (a2, a2)
        }
        Op::Binary(o) => match o {
            BinaryOp::Add => iv::add_rev(z, a, b),
            BinaryOp::Sub => iv::sub_rev(z, a, b),
            BinaryOp::Mul => iv::mul_rev(z, a, b),
            BinaryOp::Div => iv::div_rev(z, a, b),
            BinaryOp::Atan2 => iv::atan2_rev(z, a, b),
            BinaryOp::Min => iv::min_rev(z, a, b),
            BinaryOp::Max => iv::max_rev(z, a, b),
        },
    }
}

/// Derivative of one operation (chain rule), as an enclosure over the box.
#[inline(always)]
fn deriv(op: Op, z: Interval, a: Interval, b: Interval, da: Interval, db: Interval) -> Interval {
    let zero = Interval::ZERO;
    match op {
        Op::Unary(u) => {
            if da == zero {
                return zero;
            }
            match u {
                UnaryOp::Neg => -da,
                UnaryOp::Sqr => 2.0 * a * da,
                UnaryOp::Sqrt => da / (2.0 * z),
                UnaryOp::Powi(n) => f64::from(n) * a.powi(n - 1) * da,
                UnaryOp::Sin => a.cos() * da,
                UnaryOp::Cos => -(a.sin() * da),
                UnaryOp::Exp => z * da,
                UnaryOp::Ln => da / a,
                UnaryOp::Abs => {
                    let s = if a.inf() >= 0.0 {
                        Interval::point(1.0)
                    } else if a.sup() <= 0.0 {
                        Interval::point(-1.0)
                    } else {
                        Interval::new(-1.0, 1.0)
                    };
                    s * da
                }
            }
        }
        Op::Binary(o) => match o {
            BinaryOp::Add => da + db,
            BinaryOp::Sub => da - db,
            BinaryOp::Mul => da * b + a * db,
            BinaryOp::Div => (da - z * db) / b,
            BinaryOp::Atan2 => {
                // atan2(y = a, x = b) jumps by 2π across the negative x axis: no mean-value
                // form holds on a box meeting it (nor at the origin), so the derivative is
                // reported unbounded and the centred form skips the constraint.
                if b.inf() <= 0.0 && a.contains(0.0) {
                    Interval::ENTIRE
                } else {
                    (b * da - a * db) / (a.sqr() + b.sqr())
                }
            }
            BinaryOp::Min | BinaryOp::Max => {
                // Where the choice of operand is ambiguous, the derivative is in their hull.
                let pick_a = if o == BinaryOp::Min {
                    a.sup() < b.inf()
                } else {
                    a.inf() > b.sup()
                };
                let pick_b = if o == BinaryOp::Min {
                    b.sup() < a.inf()
                } else {
                    b.inf() > a.sup()
                };
                if pick_a {
                    da
                } else if pick_b {
                    db
                } else {
                    da | db
                }
            }
        },
    }
}
