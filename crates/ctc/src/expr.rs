//! [`Expr`]: symbolic expressions over box variables, built by operator overloading.
//!
//! An `Expr` is a cheap handle (`Rc`) to a DAG node. Building `let s = x.sqr(); s + s` shares the
//! node `s`; compiling (the tape) also merges structurally equal sub-expressions, so each
//! distinct sub-expression is evaluated once, however often it is used.
//!
//! The operations (`sqr`, `sin`, `+`, `atan2`, …) and their builder methods and operator
//! overloads are generated from the table of operators in `tape/ops.rs`.

use crate::tape::{BinaryOp, UnaryOp};
use setloc_interval::Interval;
use std::rc::Rc;

/// A node of the expression DAG.
#[derive(Debug)]
pub enum Node {
    /// The i-th component of the box.
    Var(usize),
    /// A constant interval (known at build time).
    Const(Interval),
    /// A named parameter whose value can be changed after compilation
    /// ([`crate::CtcHc4::set_param`], [`crate::CtcTape::set_param`]), e.g. a neighbour's position.
    Param(usize),
    /// `op(a)`
    Unary(UnaryOp, Expr),
    /// `op(a, b)`
    Binary(BinaryOp, Expr, Expr),
}

/// A symbolic expression (a shared DAG node).
///
/// ```
/// use setloc_ctc::Expr;
/// let (x, y) = (Expr::var(0), Expr::var(1));
/// let f = x.sqr() + y.sqr() - 2.0 * &x;
/// assert_eq!(f.max_var(), Some(1));
/// ```
#[derive(Clone, Debug)]
pub struct Expr(pub(crate) Rc<Node>);

impl Expr {
    /// Variable `i` of the box.
    pub fn var(i: usize) -> Expr {
        Expr(Rc::new(Node::Var(i)))
    }

    /// A constant interval.
    pub fn constant(c: impl Into<Interval>) -> Expr {
        Expr(Rc::new(Node::Const(c.into())))
    }

    /// Parameter `k`, set after compilation.
    pub fn param(k: usize) -> Expr {
        Expr(Rc::new(Node::Param(k)))
    }

    /// The node behind the handle (internal: see `setloc_ctc::internal::Node`).
    #[doc(hidden)]
    pub fn node(&self) -> &Node {
        &self.0
    }

    pub(crate) fn unary(&self, op: UnaryOp) -> Expr {
        Expr(Rc::new(Node::Unary(op, self.clone())))
    }

    pub(crate) fn binary(&self, op: BinaryOp, b: &Expr) -> Expr {
        Expr(Rc::new(Node::Binary(op, self.clone(), b.clone())))
    }

    /// Largest variable index used, if any.
    pub fn max_var(&self) -> Option<usize> {
        match self.node() {
            Node::Var(i) => Some(*i),
            Node::Const(_) | Node::Param(_) => None,
            Node::Unary(_, a) => a.max_var(),
            Node::Binary(_, a, b) => a.max_var().max(b.max_var()),
        }
    }
}

impl From<f64> for Expr {
    fn from(c: f64) -> Expr {
        Expr::constant(c)
    }
}

impl From<Interval> for Expr {
    fn from(c: Interval) -> Expr {
        Expr::constant(c)
    }
}

impl From<&Expr> for Expr {
    fn from(e: &Expr) -> Expr {
        e.clone()
    }
}
