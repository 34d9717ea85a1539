//! [`Expr`]: symbolic expressions over box variables, built by operator overloading.
//!
//! An `Expr` is a cheap handle (`Rc`) to a DAG node. Building `let s = x.sqr(); s + s` shares the
//! node `s`; [`crate::Tape::compile`] also merges structurally equal sub-expressions, so each
//! distinct sub-expression is evaluated once, however often it is used.

use setloc_interval::Interval;
use std::ops::{Add, Div, Mul, Neg, Sub};
use std::rc::Rc;

/// Unary operations of the expression language.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `−a`
    Neg,
    /// `a²`
    Sqr,
    /// `√a`
    Sqrt,
    /// `aⁿ`
    Powi(i32),
    /// `sin a`
    Sin,
    /// `cos a`
    Cos,
    /// `eᵃ`
    Exp,
    /// `ln a`
    Ln,
    /// `|a|`
    Abs,
}

/// Binary operations of the expression language.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `a + b`
    Add,
    /// `a − b`
    Sub,
    /// `a · b`
    Mul,
    /// `a / b`
    Div,
    /// `atan2(a, b)` (a = y, b = x)
    Atan2,
    /// `min(a, b)`
    Min,
    /// `max(a, b)`
    Max,
}

/// A node of the expression DAG.
#[derive(Debug)]
pub enum Node {
    /// The i-th component of the box.
    Var(usize),
    /// A constant interval (known at build time).
    Const(Interval),
    /// A named parameter whose value can be changed after compilation
    /// ([`crate::CtcTape::set_param`]), e.g. a neighbour's position.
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

    /// The node behind the handle.
    pub fn node(&self) -> &Node {
        &self.0
    }

    fn unary(&self, op: UnaryOp) -> Expr {
        Expr(Rc::new(Node::Unary(op, self.clone())))
    }

    fn binary(&self, op: BinaryOp, b: &Expr) -> Expr {
        Expr(Rc::new(Node::Binary(op, self.clone(), b.clone())))
    }

    /// `self²`
    pub fn sqr(&self) -> Expr {
        self.unary(UnaryOp::Sqr)
    }
    /// `√self`
    pub fn sqrt(&self) -> Expr {
        self.unary(UnaryOp::Sqrt)
    }
    /// `selfⁿ`
    pub fn powi(&self, n: i32) -> Expr {
        self.unary(UnaryOp::Powi(n))
    }
    /// `sin self`
    pub fn sin(&self) -> Expr {
        self.unary(UnaryOp::Sin)
    }
    /// `cos self`
    pub fn cos(&self) -> Expr {
        self.unary(UnaryOp::Cos)
    }
    /// `e^self`
    pub fn exp(&self) -> Expr {
        self.unary(UnaryOp::Exp)
    }
    /// `ln self`
    pub fn ln(&self) -> Expr {
        self.unary(UnaryOp::Ln)
    }
    /// `|self|`
    pub fn abs(&self) -> Expr {
        self.unary(UnaryOp::Abs)
    }
    /// `atan2(self, x)` (self is the ordinate).
    pub fn atan2(&self, x: &Expr) -> Expr {
        self.binary(BinaryOp::Atan2, x)
    }
    /// `min(self, b)`
    pub fn min(&self, b: &Expr) -> Expr {
        self.binary(BinaryOp::Min, b)
    }
    /// `max(self, b)`
    pub fn max(&self, b: &Expr) -> Expr {
        self.binary(BinaryOp::Max, b)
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

macro_rules! expr_binop {
    ($tr:ident, $m:ident, $op:expr) => {
        impl<R: Into<Expr>> $tr<R> for Expr {
            type Output = Expr;
            fn $m(self, rhs: R) -> Expr {
                self.binary($op, &rhs.into())
            }
        }
        impl<R: Into<Expr>> $tr<R> for &Expr {
            type Output = Expr;
            fn $m(self, rhs: R) -> Expr {
                self.binary($op, &rhs.into())
            }
        }
        impl $tr<Expr> for f64 {
            type Output = Expr;
            fn $m(self, rhs: Expr) -> Expr {
                Expr::constant(self).binary($op, &rhs)
            }
        }
        impl $tr<&Expr> for f64 {
            type Output = Expr;
            fn $m(self, rhs: &Expr) -> Expr {
                Expr::constant(self).binary($op, rhs)
            }
        }
        impl $tr<Expr> for Interval {
            type Output = Expr;
            fn $m(self, rhs: Expr) -> Expr {
                Expr::constant(self).binary($op, &rhs)
            }
        }
        impl $tr<&Expr> for Interval {
            type Output = Expr;
            fn $m(self, rhs: &Expr) -> Expr {
                Expr::constant(self).binary($op, rhs)
            }
        }
    };
}

expr_binop!(Add, add, BinaryOp::Add);
expr_binop!(Sub, sub, BinaryOp::Sub);
expr_binop!(Mul, mul, BinaryOp::Mul);
expr_binop!(Div, div, BinaryOp::Div);

impl Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.unary(UnaryOp::Neg)
    }
}

impl Neg for &Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.unary(UnaryOp::Neg)
    }
}
