//! [`Tape`]: an expression DAG compiled once into a flat, topologically sorted instruction list.
//!
//! Slots are laid out as `[variables | constants and parameters | instruction results]`. Forward
//! evaluation runs the instructions in order, backward (HC4-revise) in reverse order; a node
//! used by several parents is narrowed by each of them before its own backward step runs, since
//! all of its parents come after it in the order. Structurally equal sub-expressions share one
//! slot (hash-consing), so nothing is evaluated twice.

use crate::expr::{BinaryOp, Expr, Node, UnaryOp};
use setloc_interval::{self as iv, Interval, IntervalSliceMasked, IntervalVec, Portable, Rounding};
use std::collections::HashMap as StdHashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// The compiler's maps, keyed by small integers and pointers that no adversary chooses: a
/// multiply-rotate hash (FxHash's) instead of SipHash, which was most of the compile time, and
/// a compile per solve is a tenth of a small solve. Nothing iterates the maps, so the tape does
/// not depend on the hash.
type HashMap<K, V> = StdHashMap<K, V, BuildHasherDefault<FxHasher>>;

#[derive(Default)]
struct FxHasher(u64);

impl FxHasher {
    #[inline]
    fn add(&mut self, w: u64) {
        self.0 = (self.0.rotate_left(5) ^ w).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

impl Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(w));
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.add(i.into());
    }
    fn write_u32(&mut self, i: u32) {
        self.add(i.into());
    }
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    fn write_i32(&mut self, i: i32) {
        self.add(i as u32 as u64);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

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
    init: IntervalVec,
    instrs: Vec<Instr>,
    /// The instructions as the hot loops run them (see [`Step`]).
    steps: Vec<Step>,
    /// Number of slots proper; the workspace has one more *sink* slot per read-only operand
    /// use, after them (see [`Step`]).
    n_slots: usize,
    /// Slots proper and sinks; the workspace is padded after them to a power of two.
    n_ws: usize,
    outputs: Vec<u32>,
    /// The outputs whose target no step applies (a variable, constant or parameter output,
    /// or a second output on the same slot): revised by a loop after the forward pass.
    loose_outputs: Vec<u32>,
    /// HC4 runs the last step's backward step right after its forward step (see
    /// [`Tape::hc4_but_vars`]): that step applies a target and no output is loose.
    fuse_last: bool,
    /// Slot of parameter k, if the parameter is used.
    params: Vec<Option<u32>>,
    var_used: Vec<bool>,
    grad: GradPlan,
}

/// An operation of the tape, flattened so that dispatch is one jump table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Code {
    Neg,
    Sqr,
    Sqrt,
    Powi(i32),
    Sin,
    Cos,
    Exp,
    Ln,
    Abs,
    Add,
    Sub,
    Mul,
    Div,
    Atan2,
    Min,
    Max,
    /// A binary operation whose operands are one slot (`x · x`): both narrowings apply to it.
    Same(BinaryOp),
    /// `a + b²`, two instructions in one step: the square, of slot `b`, is used by this sum
    /// only, and is kept in slot `aux` (see [`fuse_sums_of_squares`]).
    AddSqr,
    /// `a² + b²`, three instructions in one step, the squares kept in `aux2` and `aux`.
    SqrAddSqr,
}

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
struct Step {
    code: Code,
    out: u32,
    a: u32,
    /// Equal to `a` for unary operations.
    b: u32,
    wa: u32,
    /// Unused for unary operations and [`Code::Same`].
    wb: u32,
    /// The output (index into the targets) whose slot this step computes, intersected with
    /// its target as soon as it is computed (HC4 only, see [`Tape::hc4_but_vars`]); `NO_TARGET`
    /// if none, or if that output is revised by the loop over [`Tape::loose_outputs`].
    target: u32,
    /// [`Code::AddSqr`], [`Code::SqrAddSqr`]: the slot of the square of `b` (unused otherwise).
    aux: u32,
    /// [`Code::SqrAddSqr`]: the slot of the square of `a` (unused otherwise).
    aux2: u32,
}

const NO_TARGET: u32 = u32::MAX;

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
struct GradPlan {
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
const NONE: u32 = u32::MAX;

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
                let code = match ins.op {
                    Op::Unary(u) => match u {
                        UnaryOp::Neg => Code::Neg,
                        UnaryOp::Sqr => Code::Sqr,
                        UnaryOp::Sqrt => Code::Sqrt,
                        UnaryOp::Powi(n) => Code::Powi(n),
                        UnaryOp::Sin => Code::Sin,
                        UnaryOp::Cos => Code::Cos,
                        UnaryOp::Exp => Code::Exp,
                        UnaryOp::Ln => Code::Ln,
                        UnaryOp::Abs => Code::Abs,
                    },
                    Op::Binary(o) if ins.a == ins.b => Code::Same(o),
                    Op::Binary(o) => match o {
                        BinaryOp::Add => Code::Add,
                        BinaryOp::Sub => Code::Sub,
                        BinaryOp::Mul => Code::Mul,
                        BinaryOp::Div => Code::Div,
                        BinaryOp::Atan2 => Code::Atan2,
                        BinaryOp::Min => Code::Min,
                        BinaryOp::Max => Code::Max,
                    },
                };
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
        let steps = fuse_sums_of_squares(steps, &instrs, first_instr_slot, &outputs);
        let fuse_last =
            steps.last().is_some_and(|s| s.target != NO_TARGET) && loose_outputs.is_empty();
        // Slots and sinks, then padding (entire, never used) to a power of two: the hot loops
        // index the workspace modulo its length, which needs no bounds checks (see `Ws`).
        let n_ws = init.len();
        while !init.len().is_power_of_two() {
            init.push(Interval::ENTIRE);
        }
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

    /// Number of variables (box dimensions).
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// Number of slots (variables, constants, parameters and instruction results; a workspace
    /// also holds scratch slots after them).
    pub fn n_slots(&self) -> usize {
        self.n_slots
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

    /// A fresh workspace: one value per slot, constants set, then the scratch slots.
    pub fn workspace(&self) -> IntervalVec {
        self.init.clone()
    }

    /// Slot of parameter `k` (None if the expressions never use it).
    pub fn param_slot(&self, k: usize) -> Option<usize> {
        self.params.get(k).copied().flatten().map(|s| s as usize)
    }

    /// Forward (natural) evaluation: `vals` is a workspace whose first `n_vars` intervals hold
    /// the variables.
    #[inline]
    pub fn forward(&self, vals: &mut IntervalVec) {
        self.forward_inline(Portable, vals);
    }

    /// [`Tape::forward`] on rounding back-end `r`, inlined always: into CtcTape's HC4, where it
    /// runs next to [`Tape::backward`] (the call cost the ring benchmark 33 of its 653
    /// instructions). `+ − × ÷ sqr sqrt` round with `r`, the other operations portably.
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
    #[inline(always)] // into CtcTape's HC4 (a call costs the ring benchmark ~4 %)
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

    /// Enclosures of the outputs' ranges over the box `x` (one per output, in order): the
    /// natural extension intersected with the mean-value form `f(m) + ∇f([x])·([x] − m)` at the
    /// midpoint `m`. Both contain the range, hence so does their intersection; on a narrow box
    /// the mean-value form overestimates only to second order in the width, where the natural
    /// extension pays for every repeated variable. Allocates: meant for set-up, not hot loops.
    ///
    /// ```
    /// use setloc_ctc::{Expr, Tape};
    /// use setloc_interval::Interval;
    /// let x = Expr::var(0);
    /// let t = Tape::compile(&[&x * (Expr::constant(1.0) - &x)], 1);
    /// let r = t.enclose(&[Interval::new(0.2, 0.21)])[0];
    /// // The natural extension gives [0.158, 0.168]; the true range is [0.16, 0.1659].
    /// assert!(r.inf() > 0.1599 && r.sup() < 0.1661);
    /// ```
    pub fn enclose(&self, x: &[Interval]) -> Vec<Interval> {
        assert_eq!(x.len(), self.n_vars, "box and tape dimensions differ");
        let mut vals = self.workspace();
        vals.load(x);
        let mut grads = self.grad_workspace();
        self.forward_grad_sparse(&mut vals, &mut grads);
        let mut mid_vals = self.workspace();
        for (i, xi) in x.iter().enumerate() {
            mid_vals.set(i, Interval::point(xi.mid()));
        }
        self.forward(&mut mid_vals);
        self.outputs
            .iter()
            .map(|&o| {
                let o = o as usize;
                let natural = vals.get(o);
                let (vars, p0) = self.grad_row(o);
                let mut centred = mid_vals.get(o);
                for (k, &v) in vars.iter().enumerate() {
                    let v = v as usize;
                    centred += grads[p0 + k] * (x[v] - x[v].mid());
                }
                // An unbounded gradient (or f(m)) makes the centred form the whole line, and
                // the intersection the natural extension: still an enclosure.
                if centred.is_empty() {
                    natural
                } else {
                    natural & centred
                }
            })
            .collect()
    }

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
                    let factor = unary_factor(u, a, z, partner);
                    for &[o, pa, _] in runs[1] {
                        grads[o as usize] = deriv1(u, factor, grads[pa as usize]);
                    }
                    // Only `factor · (±1)` entries are put in this run.
                    for &[o, pa, _] in runs[2] {
                        grads[o as usize] = factor.mul_sign(grads[pa as usize].inf() < 0.0);
                    }
                }
                Op::Binary(o) => match o {
                    // One arm per operation, so that each loop is specialised to it.
                    BinaryOp::Add => binary_runs(BinaryOp::Add, z, a, b, runs, grads),
                    BinaryOp::Sub => binary_runs(BinaryOp::Sub, z, a, b, runs, grads),
                    BinaryOp::Mul => binary_runs(BinaryOp::Mul, z, a, b, runs, grads),
                    BinaryOp::Div => binary_runs(BinaryOp::Div, z, a, b, runs, grads),
                    BinaryOp::Atan2 => binary_runs(BinaryOp::Atan2, z, a, b, runs, grads),
                    BinaryOp::Min => binary_runs(BinaryOp::Min, z, a, b, runs, grads),
                    BinaryOp::Max => binary_runs(BinaryOp::Max, z, a, b, runs, grads),
                },
            }
        }
    }
}

/// `2·x`, exact in f64 except where a bound overflows: a lower bound past `MAX` becomes `MAX`
/// (not `+∞`, which would make the interval empty), an upper bound below `−MAX` becomes `−MAX`.
#[inline(always)]
fn twice(x: Interval) -> Interval {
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

/// `f'(a)` for a unary `z = f(a)` (`partner`: `cos a` for `sin`, `sin a` for `cos`, if the tape
/// has it).
#[inline(always)]
fn unary_factor(u: UnaryOp, a: Interval, z: Interval, partner: Option<Interval>) -> Interval {
    match u {
        UnaryOp::Neg => Interval::point(-1.0),
        UnaryOp::Sqr => twice(a),
        UnaryOp::Sqrt => twice(z),
        UnaryOp::Powi(n) => f64::from(n) * a.powi(n - 1),
        UnaryOp::Sin => partner.unwrap_or_else(|| a.cos()),
        UnaryOp::Cos => -partner.unwrap_or_else(|| a.sin()),
        UnaryOp::Exp => z,
        UnaryOp::Ln => a,
        UnaryOp::Abs => {
            if a.inf() >= 0.0 {
                Interval::point(1.0)
            } else if a.sup() <= 0.0 {
                Interval::point(-1.0)
            } else {
                Interval::new(-1.0, 1.0)
            }
        }
    }
}

/// Derivative of a unary operation from its factor ([`unary_factor`]) and the operand's.
#[inline(always)]
fn deriv1(u: UnaryOp, factor: Interval, da: Interval) -> Interval {
    if da == Interval::ZERO {
        return Interval::ZERO;
    }
    match u {
        UnaryOp::Neg => -da,
        UnaryOp::Sqrt | UnaryOp::Ln => da / factor,
        UnaryOp::Abs if factor.inf() == factor.sup() => {
            if factor.inf() > 0.0 {
                da
            } else {
                -da
            }
        }
        _ => factor * da,
    }
}

/// The entries of one binary instruction (see [`GradInstr`]).
#[inline(always)]
fn binary_runs(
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
    fn build(n_vars: usize, n_slots: usize, instrs: &[Instr]) -> GradPlan {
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
        // sin/cos partners: slot of `sin a` (resp. `cos a`) for each argument slot `a`.
        let mut sin_of = HashMap::default();
        let mut cos_of = HashMap::default();
        for ins in instrs {
            match ins.op {
                Op::Unary(UnaryOp::Sin) => sin_of.insert(ins.a, ins.out),
                Op::Unary(UnaryOp::Cos) => cos_of.insert(ins.a, ins.out),
                _ => None,
            };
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
                Op::Unary(u) => {
                    !matches!(u, UnaryOp::Neg | UnaryOp::Sqrt | UnaryOp::Ln | UnaryOp::Abs)
                }
                Op::Binary(o) => o == BinaryOp::Mul,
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
                // Constant entries: negations, sums and differences of constants, computed as
                // `forward_grad_sparse` would.
                let value = match (ins.op, ka, kb) {
                    (Op::Unary(UnaryOp::Neg), Some(Some(d)), _) => {
                        Some(deriv1(UnaryOp::Neg, Interval::point(-1.0), d))
                    }
                    (Op::Binary(o @ (BinaryOp::Add | BinaryOp::Sub)), ka, kb)
                        if ka != Some(None) && kb != Some(None) =>
                    {
                        let z = Interval::ENTIRE; // unused by sums and differences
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
                    Op::Unary(UnaryOp::Sin) => cos_of.get(&ins.a).copied().unwrap_or(NONE),
                    Op::Unary(UnaryOp::Cos) => sin_of.get(&ins.a).copied().unwrap_or(NONE),
                    _ => NONE,
                };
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
    fn row(&self, s: usize) -> &[u32] {
        &self.row_vars[self.row_start[s] as usize..self.row_start[s + 1] as usize]
    }
}

/// Merges each square used only by one sum into that sum's step ([`Code::AddSqr`]): sums of
/// squares are everywhere in localisation (every range constraint), and the merged step saves
/// one dispatch and one round trip through the workspace on each pass. Only squares that are
/// no output and are read by nothing else are merged; the sum's other operand must not be the
/// squared slot itself (`x + x²`, whose two narrowings would then meet in one slot). The
/// square still gets its slot (gradients read it), written by the merged step.
fn fuse_sums_of_squares(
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

/// One step of the forward pass on its first operand `a` (the other operands are read from
/// `vals`): the result, and for [`Code::AddSqr`] and [`Code::SqrAddSqr`] the squares stored in
/// `aux2` and `aux` (entire otherwise), for a backward step that follows at once.
#[inline(always)]
fn forward_step<R: Rounding>(
    r: R,
    vals: &mut Ws<'_>,
    s: &Step,
    a: Interval,
) -> (Interval, (Interval, Interval)) {
    // The second operand is loaded by the binary arms only.
    let b = || vals.get(s.b);
    let mut t = (Interval::ENTIRE, Interval::ENTIRE);
    let f = match s.code {
        Code::Neg => -a,
        Code::Sqr => r.sqr(a),
        Code::Sqrt => r.sqrt(a),
        Code::Powi(n) => a.powi(n),
        Code::Sin => a.sin(),
        Code::Cos => a.cos(),
        Code::Exp => a.exp(),
        Code::Ln => a.ln(),
        Code::Abs => a.abs(),
        Code::Add => r.add(a, b()),
        Code::Sub => r.sub(a, b()),
        Code::Mul => r.mul(a, b()),
        Code::Div => r.div(a, b()),
        Code::Atan2 => a.atan2(b()),
        Code::Min => a.min(b()),
        Code::Max => a.max(b()),
        Code::Same(o) => eval(Op::Binary(o), a, a),
        Code::AddSqr => {
            let sq = r.sqr(b());
            vals.set(s.aux, sq); // every slot keeps its forward value (gradients read it)
            t.1 = sq;
            r.add(a, sq)
        }
        Code::SqrAddSqr => {
            let (sa, sb) = (r.sqr(a), r.sqr(b()));
            vals.set(s.aux2, sa);
            vals.set(s.aux, sb);
            t = (sa, sb);
            r.add(sa, sb)
        }
    };
    (f, t)
}

/// One step of the backward pass, on the step's narrowed result `z` and first operand `a`;
/// `aux` reads the values of slots `aux2` and `aux` (a fused step's squares), called by those
/// steps only. Stores the narrowed operands and marks those that changed.
#[inline(always)]
fn backward_step<R: Rounding>(
    r: R,
    vals: &mut Ws<'_>,
    dirty: &mut Flags<'_>,
    s: &Step,
    z: Interval,
    a: Interval,
    aux: impl FnOnce(&Ws<'_>) -> (Interval, Interval),
) {
    let b = || vals.get(s.b);
    let (wa, wb) = (s.wa, s.wb);
    // Each arm stores its results itself (no tuple merged after the match: that went through
    // memory and stalled store forwarding).
    match s.code {
        Code::Neg => store(vals, dirty, wa, iv::neg_rev(z, a), a),
        Code::Sqr => store(vals, dirty, wa, r.sqr_rev(z, a), a),
        Code::Sqrt => store(vals, dirty, wa, r.sqrt_rev(z, a), a),
        Code::Powi(n) => store(vals, dirty, wa, iv::powi_rev(z, a, n), a),
        Code::Sin => store(vals, dirty, wa, iv::sin_rev(z, a), a),
        Code::Cos => store(vals, dirty, wa, iv::cos_rev(z, a), a),
        Code::Exp => store(vals, dirty, wa, iv::exp_rev(z, a), a),
        Code::Ln => store(vals, dirty, wa, iv::ln_rev(z, a), a),
        Code::Abs => store(vals, dirty, wa, iv::abs_rev(z, a), a),
        Code::Add => {
            let bv = b();
            store2(vals, dirty, s, r.add_rev(z, a, bv), (a, bv));
        }
        Code::Sub => {
            let bv = b();
            store2(vals, dirty, s, r.sub_rev(z, a, bv), (a, bv));
        }
        Code::Mul => {
            let bv = b();
            store2(vals, dirty, s, r.mul_rev(z, a, bv), (a, bv));
        }
        Code::Div => {
            let bv = b();
            store2(vals, dirty, s, r.div_rev(z, a, bv), (a, bv));
        }
        Code::Atan2 => {
            let bv = b();
            store2(vals, dirty, s, iv::atan2_rev(z, a, bv), (a, bv));
        }
        Code::Min => {
            let bv = b();
            store2(vals, dirty, s, iv::min_rev(z, a, bv), (a, bv));
        }
        Code::Max => {
            let bv = b();
            store2(vals, dirty, s, iv::max_rev(z, a, bv), (a, bv));
        }
        Code::Same(o) => {
            let (a2, b2) = rev(Op::Binary(o), z, a, a);
            store(vals, dirty, wa, a2 & b2, a);
        }
        Code::AddSqr => {
            // `z = a + t`, `t = b²`: the two reverse steps in a row, the second one
            // skipped, exactly, when the first left `t` as it was. The narrowed `t ⊆ b²` has
            // no negative point (or is empty), so the reverse square need not clamp it.
            let (bv, t) = (b(), aux(vals).1);
            let (a2, t2) = r.add_rev(z, a, t);
            store(vals, dirty, wa, a2, a);
            if narrowed(t2, t) {
                vals.set(s.aux, t2);
                store(vals, dirty, wb, r.sqr_rev_nonneg(t2, bv), bv);
            }
        }
        Code::SqrAddSqr => {
            // As `AddSqr`, for both terms (their operands are distinct slots, so the
            // order of the two square steps does not matter).
            let (bv, (ta, tb)) = (b(), aux(vals));
            let (ta2, tb2) = r.add_rev(z, ta, tb);
            if narrowed(ta2, ta) {
                vals.set(s.aux2, ta2);
                store(vals, dirty, wa, r.sqr_rev_nonneg(ta2, a), a);
            }
            if narrowed(tb2, tb) {
                vals.set(s.aux, tb2);
                store(vals, dirty, wb, r.sqr_rev_nonneg(tb2, bv), bv);
            }
        }
    }
}

/// [`store`] of both narrowed operands `(a2, b2)` of a binary step, whose old values are
/// `(a, b)`.
#[inline(always)]
fn store2(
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
fn store(vals: &mut Ws, dirty: &mut Flags, w: u32, new: Interval, old: Interval) {
    vals.set(w, new);
    dirty.mark(w, narrowed(new, old));
}

/// Whether `new ⊆ old` is narrower. A non-empty `new` has bounds, not NaN, inside `old`'s, so
/// it is narrower iff a bound moved inward; an empty `new` (`[+∞, −∞]`) counts as narrower
/// unless `old` was empty too, when no step reads it anyway. (Two comparisons, no `!=` with
/// its unordered case.)
#[inline(always)]
fn narrowed(new: Interval, old: Interval) -> bool {
    new.inf() > old.inf() || new.sup() < old.sup()
}

/// A workspace as [`Tape::forward`] and [`Tape::backward`] index it: by the slot numbers of
/// their [`Step`]s, modulo the workspace length (a power of two, see [`Tape::compile`]), so
/// that no access needs a bounds check. [`Tape::compile`] numbers every slot of a step below
/// `n_ws ≤ init.len()`, so the mask never changes one; [`Ws::new`] checks once per pass that
/// the workspace is this tape's (the same power-of-two length).
struct Ws<'a>(IntervalSliceMasked<'a>);

impl<'a> Ws<'a> {
    /// # Panics
    /// If `vals` does not have `len` intervals (a workspace of another tape).
    #[inline(always)]
    fn new(vals: &'a mut IntervalVec, len: usize) -> Self {
        // (`assert!`, not `assert_eq!`: formatting both lengths kept them alive in registers
        // across the hot loops.)
        assert!(vals.len() == len, "workspace of another tape");
        Ws(vals.as_masked_view())
    }

    #[inline(always)]
    fn get(&self, i: u32) -> Interval {
        self.0.get(i as usize)
    }

    #[inline(always)]
    fn set(&mut self, i: u32, x: Interval) {
        self.0.set(i as usize, x)
    }
}

/// [`Tape::backward`]'s change flags, indexed like [`Ws`] (modulo the same length).
struct Flags<'a> {
    flags: &'a mut [bool],
    mask: usize,
}

impl Flags<'_> {
    /// No flags (for a pass that sets none).
    #[inline(always)]
    fn none() -> Self {
        Flags {
            flags: &mut [],
            mask: 0,
        }
    }
}

impl<'a> Flags<'a> {
    /// # Panics
    /// If `dirty` does not have one flag per workspace slot.
    #[inline(always)]
    fn new(dirty: &'a mut [bool], ws: &Ws) -> Self {
        let n = ws.0.len();
        Flags {
            flags: &mut dirty[..n],
            mask: ws.0.mask(),
        }
    }

    /// Reads and clears flag `i`.
    #[inline(always)]
    fn take(&mut self, i: u32) -> bool {
        std::mem::take(&mut self.flags[i as usize & self.mask])
    }

    /// Sets flag `i` to `changed`.
    #[inline(always)]
    fn put(&mut self, i: u32, changed: bool) {
        self.flags[i as usize & self.mask] = changed;
    }

    /// Sets flag `i` if `changed`.
    #[inline(always)]
    fn mark(&mut self, i: u32, changed: bool) {
        self.flags[i as usize & self.mask] |= changed;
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

/// Derivative of a binary operation (chain rule) as an enclosure over the box; `None` is a
/// structurally zero operand derivative (at least one is present).
#[inline(always)]
fn deriv2(
    o: BinaryOp,
    z: Interval,
    a: Interval,
    b: Interval,
    da: Option<Interval>,
    db: Option<Interval>,
) -> Interval {
    match o {
        BinaryOp::Add => match (da, db) {
            (Some(da), Some(db)) => da + db,
            (Some(d), None) | (None, Some(d)) => d,
            (None, None) => Interval::ZERO,
        },
        BinaryOp::Sub => match (da, db) {
            (Some(da), Some(db)) => da - db,
            (Some(da), None) => da,
            (None, Some(db)) => -db,
            (None, None) => Interval::ZERO,
        },
        BinaryOp::Mul => match (da, db) {
            (Some(da), Some(db)) => da * b + a * db,
            (Some(da), None) => da * b,
            (None, Some(db)) => a * db,
            (None, None) => Interval::ZERO,
        },
        BinaryOp::Div => match (da, db) {
            (Some(da), Some(db)) => (da - z * db) / b,
            (Some(da), None) => da / b,
            (None, Some(db)) => -(z * db) / b,
            (None, None) => Interval::ZERO,
        },
        BinaryOp::Atan2 => {
            // atan2(y = a, x = b) jumps by 2π across the negative x axis: no mean-value form
            // holds on a box meeting it (nor at the origin), so the derivative is reported
            // unbounded and the centred form skips the constraint.
            if b.inf() <= 0.0 && a.contains(0.0) {
                return Interval::ENTIRE;
            }
            let num = match (da, db) {
                (Some(da), Some(db)) => b * da - a * db,
                (Some(da), None) => b * da,
                (None, Some(db)) => -(a * db),
                (None, None) => Interval::ZERO,
            };
            num / (a.sqr() + b.sqr())
        }
        BinaryOp::Min | BinaryOp::Max => {
            let (da, db) = (da.unwrap_or(Interval::ZERO), db.unwrap_or(Interval::ZERO));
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square read only by a sum is merged into the sum's step (both terms, when both are
    /// such squares), and the merged step contracts exactly as the separate steps do (compared
    /// with the same constraint where the square is also an output, with an entire target, so
    /// that it is not merged).
    #[test]
    fn merged_sums_of_squares_contract_as_the_two_steps() {
        use crate::{Contractor, CtcTape, test_rng::uniform};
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
        let mut a = CtcTape::new(&[(sum.clone(), y_range)], 3);
        let mut b = CtcTape::new(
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

    /// Outputs applied by their step and outputs revised by the loop (a bare variable, a
    /// second target on a shared slot) together give the intersection of all the targets.
    #[test]
    fn every_target_is_applied_whether_by_its_step_or_by_the_loop() {
        use crate::{Contractor, CtcTape};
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
            let mut c = CtcTape::new(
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

    /// The sparse plan (constant entries computed once, entries grouped in runs, unit products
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
                        Op::Unary(u) => da.map(|da| deriv1(u, unary_factor(u, a, z, None), da)),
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

    /// The two facts [`Tape::backward`] relies on instead of testing every step (see [`Step`]):
    /// narrowings lie inside their operands, and an empty result empties every operand.
    #[test]
    fn reverse_ops_keep_emptiness() {
        let e = Interval::EMPTY;
        let vals = [
            e,
            Interval::ENTIRE,
            Interval::ZERO,
            Interval::new(-2.0, 3.0),
            Interval::new(0.5, 1.5),
            Interval::new(-1.5, -0.25),
            Interval::new(0.0, f64::INFINITY),
            Interval::new(f64::NEG_INFINITY, -1.0),
            Interval::point(1.0),
        ];
        let unary = [
            UnaryOp::Neg,
            UnaryOp::Sqr,
            UnaryOp::Sqrt,
            UnaryOp::Powi(3),
            UnaryOp::Powi(-2),
            UnaryOp::Sin,
            UnaryOp::Cos,
            UnaryOp::Exp,
            UnaryOp::Ln,
            UnaryOp::Abs,
        ];
        let binary = [
            BinaryOp::Add,
            BinaryOp::Sub,
            BinaryOp::Mul,
            BinaryOp::Div,
            BinaryOp::Atan2,
            BinaryOp::Min,
            BinaryOp::Max,
        ];
        let ops = unary
            .iter()
            .map(|&u| Op::Unary(u))
            .chain(binary.iter().map(|&b| Op::Binary(b)));
        for op in ops {
            for &z in &vals {
                for &a in &vals {
                    for &b in &vals {
                        let (a2, b2) = rev(op, z, a, b);
                        assert!(a2.is_subset(a), "{op:?} z={z} a={a} b={b}: {a2}");
                        if matches!(op, Op::Binary(_)) {
                            assert!(b2.is_subset(b), "{op:?} z={z} a={a} b={b}: {b2}");
                        }
                        if z.is_empty() {
                            assert!(a2.is_empty() && b2.is_empty(), "{op:?} a={a} b={b}");
                        }
                    }
                }
            }
        }
    }

    /// Backward with change tracking (steps whose result did not narrow are skipped) gives,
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
