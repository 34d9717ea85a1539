//! The operations of the tape: [`Op`], [`Instr`], and each operation's forward and reverse
//! evaluation on the portable rounding back-end.

use crate::expr::{BinaryOp, UnaryOp};
use setloc_interval::{self as iv, Interval};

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
pub(super) fn rev(op: Op, z: Interval, a: Interval, b: Interval) -> (Interval, Interval) {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
