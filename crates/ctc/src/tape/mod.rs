//! [`Tape`]: an expression DAG compiled once into a flat, topologically sorted instruction list.
//!
//! Slots are laid out as `[variables | constants and parameters | instruction results]`. Forward
//! evaluation runs the instructions in order, backward (HC4-revise) in reverse order; a node
//! used by several parents is narrowed by each of them before its own backward step runs, since
//! all of its parents come after it in the order. Structurally equal sub-expressions share one
//! slot (hash-consing), so nothing is evaluated twice.
//!
//! One job a file:
//!
//! * `ops`: **the table of operators** (forward, reverse, derivative of each), from which
//!   `generate` (the `operators!` macro) writes the expression language, the lowered codes,
//!   the step dispatch and the derivatives; its doc says how to add an operator;
//! * `compile`: expressions → instructions (hash-consing, constant folding);
//! * `lower`: instructions → the steps the hot loops run (sinks, targets, padding);
//! * `peephole`: steps fused into one (sums of squares) and how they run;
//! * `hc4`: the forward and backward passes, `workspace` the views they index;
//! * `gradient`: the sparse forward-mode gradient plan and its evaluation;
//! * `mean_value`: [`Tape::enclose`], natural extension ∩ mean-value form.

// First: the macro is used by `ops`.
mod generate;

mod compile;
mod gradient;
mod hc4;
mod lower;
mod mean_value;
mod ops;
mod peephole;
mod workspace;

pub use ops::{BinaryOp, Instr, Op, UnaryOp};

use gradient::GradPlan;
use lower::Step;
use setloc_interval::internal::IntervalVec;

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

impl Tape {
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
}
