//! [`Tape::compile`]: expressions to a flat instruction list, with hash-consing of equal
//! sub-expressions and constant folding.
//!
//! The compiler's maps are keyed by small integers and pointers that no adversary chooses:
//! FxHash (`rustc-hash`) instead of SipHash, which was most of the compile time (and a compile
//! per solve is a tenth of a small solve). Nothing iterates the maps, so the tape does not
//! depend on the hash.

use super::gradient::GradPlan;
use super::lower::{Lowered, lower};
use super::ops::{Op, eval};
use super::{Instr, Tape};
use crate::expr::{Expr, Node};
use rustc_hash::FxHashMap as HashMap;
use setloc_interval::Interval;
use setloc_interval::internal::IntervalVec;

/// What makes two nodes one slot. A point constant is a number: equal points are one value.
/// A constant of positive width is an *unknown* quantity known to lie in it (a measured cos φ,
/// say), and two such constants with equal bounds are in general two different quantities
/// (cos φ and sin φ are both `[-1, 1]` for a wide φ): merging them would make every expression
/// built on them one slot too, and HC4 would then narrow `cos φ · e` by the constraint on
/// `sin φ · e` (losing feasible points). So a wide constant is one quantity per node (reuse the
/// node to mean the same quantity), and a folded operation on constants is keyed by its
/// operands' slots, like any other operation, unless its value is a point.
#[derive(Hash, PartialEq, Eq)]
enum Key {
    Point(u64),
    WideConst(*const Node),
    Param(usize),
    Op(Op, u32, u32),
    Folded(Op, u32, u32),
}

impl Key {
    /// The key of a constant leaf of value `c`: by value if `c` is a point, else `wide`.
    fn constant(c: Interval, wide: Key) -> Key {
        if c.inf() == c.sup() {
            // -0.0 and +0.0 are the same number; they share a slot, as they compare equal.
            Key::Point((c.inf() + 0.0).to_bits())
        } else {
            wide
        }
    }
}

struct Compiler {
    n_vars: usize,
    leaves: Vec<Interval>,
    /// Per leaf: true for a parameter (its value is not known at compile time).
    leaf_is_param: Vec<bool>,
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
                let key = Key::constant(*c, Key::WideConst(ptr));
                self.leaf(key, *c, None)
            }
            Node::Param(k) => self.leaf(Key::Param(*k), Interval::ENTIRE, Some(*k)),
            Node::Unary(op, a) => {
                let a = self.slot(a);
                self.instr(Op::Unary(*op), a, a)
            }
            Node::Binary(op, a, b) => {
                let (mut a, mut b) = (self.slot(a), self.slot(b));
                if op.commutative() && b < a {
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
        self.leaf_is_param.push(param.is_some());
        self.leaves.push(value);
        self.keys.insert(key, s);
        s
    }

    /// The value of temporary slot `s` if it is a constant leaf (not a parameter).
    fn const_value(&self, s: u32) -> Option<Interval> {
        if (LEAF..INSTR).contains(&s) {
            let k = (s - LEAF) as usize;
            (!self.leaf_is_param[k]).then(|| self.leaves[k])
        } else {
            None
        }
    }

    fn instr(&mut self, op: Op, a: u32, b: u32) -> u32 {
        // Constant folding: an operation on constants is evaluated once, here, with the same
        // (outward-rounded) code the tape would run, so the slot gets exactly the value every
        // forward pass would compute; it becomes a read-only constant leaf.
        if let (Some(va), Some(vb)) = (self.const_value(a), self.const_value(b)) {
            let v = eval(op, va, vb);
            return self.leaf(Key::constant(v, Key::Folded(op, a, b)), v, None);
        }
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
            leaf_is_param: Vec::new(),
            leaf_params: Vec::new(),
            instrs: Vec::new(),
            keys: HashMap::default(),
            seen: HashMap::default(),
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
        let mut init = IntervalVec::from_elem(Interval::ENTIRE, first_instr_slot + c.instrs.len());
        for (k, &v) in c.leaves.iter().enumerate() {
            init.set(first_leaf + k, v);
        }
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
        let outputs: Vec<u32> = roots.into_iter().map(map).collect();
        let n_slots = init.len();
        let Lowered {
            steps,
            n_ws,
            loose_outputs,
            fuse_last,
        } = lower(&instrs, &outputs, n_vars, first_instr_slot, &mut init);
        let grad = GradPlan::build(n_vars, n_slots, &instrs);
        let mut var_used = vec![false; n_vars];
        for &o in &outputs {
            for &v in grad.row(o as usize) {
                var_used[v as usize] = true;
            }
        }
        Tape {
            n_vars,
            init,
            instrs,
            steps,
            n_slots,
            n_ws,
            outputs,
            fuse_last,
            loose_outputs,
            params,
            var_used,
            grad,
        }
    }
}
