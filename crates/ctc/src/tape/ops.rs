//! The operators of the tape: **the one table** from which the expression language, the
//! lowered code, the forward and backward steps and the derivatives are generated (by
//! `operators!`, in `generate.rs`), and the tape's [`Op`] and [`Instr`].
//!
//! # Adding an operator
//!
//! Add one entry to the table below (in `unary { … }` or `binary { … }`), with, in this order:
//!
//! * its doc comment and name (`Tanh`); with a payload, `Powi(n: i32) samples [3, -2]`: the
//!   payload's name and type, and values for the tests that run every operator;
//! * how expressions are written: `method: tanh,` (an [`Expr`](crate::Expr) method) and/or
//!   `operator: Neg::neg,` (a `std::ops` trait and its method), or neither;
//! * binary only, `commutative: true,` if `op(a, b) = op(b, a)` (the compiler then orders the
//!   operands, so that `a + b` and `b + a` share a slot);
//! * `forward: |r, a| …` (binary `|r, a, b|`): an outward-rounded enclosure of the image,
//!   where `r` is the [`Rounding`](setloc_interval::internal::Rounding) back-end
//!   (`r.add(a, b)`, `r.sqr(a)`: the hot loops instantiate it per back-end; operations without
//!   a back-end method use [`Interval`]'s, `a.tanh()`);
//! * `reverse: |r, z, a| …` (binary `|r, z, a, b|`, returning both narrowings): the operands
//!   narrowed given the result `z`. It must keep every point `a` (`b`) with `f(a) ∈ z` and
//!   return a subset of its operands, empty ones when `z` is empty (`ops::tests` checks it
//!   for every entry);
//! * `derivative: |a, z, partner| …`: an enclosure of `f'` over `a` (`z = f(a)`; `partner`
//!   is the value of the `partner:` operation on the same operand if the tape has it, else
//!   `None`), and optionally `chain: |f, da| …` when `∂z = f · ∂a` is not the product to use
//!   (`da / f` for `√`); binary: `derivative: |z, a, b, da, db| …` with `da`, `db` the
//!   operands' derivatives, `None` where structurally zero (never both);
//! * optional facts: `partner: Cos,`; `product: true,` (binary: the derivative with respect to
//!   each operand is the other operand); `constant_derivative: true,` (the derivative does not
//!   read the operands' values, so it is computed once at compile time where the operands'
//!   derivatives are constant).
//!
//! Nothing else changes: `Code`, the forward and backward steps, the portable evaluation, the
//! gradient and the builders are generated from the entry, and the tests that go over every
//! operator (reverse operations keep emptiness; the sparse gradient equals the dense one, if
//! the new operator is added to its expressions) pick it up.

use super::generate::operators;
use super::gradient::twice;
use setloc_interval::internal::Rounding as _;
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

operators! {
    unary {
        /// `−a`
        Neg {
            operator: Neg::neg,
            forward: |_, a| -a,
            reverse: |_, z, a| iv::neg_rev(z, a),
            derivative: |_, _, _| Interval::point(-1.0),
            chain: |_, da| -da,
            constant_derivative: true,
        }
        /// `a²`
        Sqr {
            method: sqr,
            forward: |r, a| r.sqr(a),
            reverse: |r, z, a| r.sqr_rev(z, a),
            derivative: |a, _, _| twice(a),
        }
        /// `√a`
        Sqrt {
            method: sqrt,
            forward: |r, a| r.sqrt(a),
            reverse: |r, z, a| r.sqrt_rev(z, a),
            derivative: |_, z, _| twice(z),
            chain: |f, da| da / f,
        }
        /// `aⁿ`
        Powi(n: i32) samples [3, -2] {
            method: powi,
            forward: |_, a| a.powi(n),
            reverse: |_, z, a| iv::powi_rev(z, a, n),
            derivative: |a, _, _| f64::from(n) * a.powi(n - 1),
        }
        /// `sin a`
        Sin {
            method: sin,
            forward: |_, a| a.sin(),
            reverse: |_, z, a| iv::sin_rev(z, a),
            derivative: |a, _, cos| cos.unwrap_or_else(|| a.cos()),
            partner: Cos,
        }
        /// `cos a`
        Cos {
            method: cos,
            forward: |_, a| a.cos(),
            reverse: |_, z, a| iv::cos_rev(z, a),
            derivative: |a, _, sin| -sin.unwrap_or_else(|| a.sin()),
            partner: Sin,
        }
        /// `eᵃ`
        Exp {
            method: exp,
            forward: |_, a| a.exp(),
            reverse: |_, z, a| iv::exp_rev(z, a),
            derivative: |_, z, _| z,
        }
        /// `ln a`
        Ln {
            method: ln,
            forward: |_, a| a.ln(),
            reverse: |_, z, a| iv::ln_rev(z, a),
            derivative: |a, _, _| a,
            chain: |f, da| da / f,
        }
        /// `|a|`
        Abs {
            method: abs,
            forward: |_, a| a.abs(),
            reverse: |_, z, a| iv::abs_rev(z, a),
            derivative: |a, _, _| {
                if a.inf() >= 0.0 {
                    Interval::point(1.0)
                } else if a.sup() <= 0.0 {
                    Interval::point(-1.0)
                } else {
                    Interval::new(-1.0, 1.0)
                }
            },
            // ±1 exactly: a sign change, not a rounded product.
            chain: |f, da| {
                if f.inf() == f.sup() {
                    if f.inf() > 0.0 { da } else { -da }
                } else {
                    f * da
                }
            },
        }
    }
    binary {
        /// `a + b`
        Add {
            operator: Add::add,
            commutative: true,
            forward: |r, a, b| r.add(a, b),
            reverse: |r, z, a, b| r.add_rev(z, a, b),
            derivative: |_, _, _, da, db| match (da, db) {
                (Some(da), Some(db)) => da + db,
                (Some(d), None) | (None, Some(d)) => d,
                (None, None) => Interval::ZERO,
            },
            constant_derivative: true,
        }
        /// `a − b`
        Sub {
            operator: Sub::sub,
            forward: |r, a, b| r.sub(a, b),
            reverse: |r, z, a, b| r.sub_rev(z, a, b),
            derivative: |_, _, _, da, db| match (da, db) {
                (Some(da), Some(db)) => da - db,
                (Some(da), None) => da,
                (None, Some(db)) => -db,
                (None, None) => Interval::ZERO,
            },
            constant_derivative: true,
        }
        /// `a · b`
        Mul {
            operator: Mul::mul,
            commutative: true,
            forward: |r, a, b| r.mul(a, b),
            reverse: |r, z, a, b| r.mul_rev(z, a, b),
            derivative: |_, a, b, da, db| match (da, db) {
                (Some(da), Some(db)) => da * b + a * db,
                (Some(da), None) => da * b,
                (None, Some(db)) => a * db,
                (None, None) => Interval::ZERO,
            },
            product: true,
        }
        /// `a / b`
        Div {
            operator: Div::div,
            forward: |r, a, b| r.div(a, b),
            reverse: |r, z, a, b| r.div_rev(z, a, b),
            derivative: |z, _, b, da, db| match (da, db) {
                (Some(da), Some(db)) => (da - z * db) / b,
                (Some(da), None) => da / b,
                (None, Some(db)) => -(z * db) / b,
                (None, None) => Interval::ZERO,
            },
        }
        /// `atan2(a, b)` (a = y, b = x)
        Atan2 {
            method: atan2,
            forward: |_, a, b| a.atan2(b),
            reverse: |_, z, a, b| iv::atan2_rev(z, a, b),
            // atan2(y = a, x = b) jumps by 2π across the negative x axis: no mean-value form
            // holds on a box meeting it (nor at the origin), so the derivative is reported
            // unbounded and the centred form skips the constraint.
            derivative: |_, a, b, da, db| {
                if b.inf() <= 0.0 && a.contains(0.0) {
                    Interval::ENTIRE
                } else {
                    let num = match (da, db) {
                        (Some(da), Some(db)) => b * da - a * db,
                        (Some(da), None) => b * da,
                        (None, Some(db)) => -(a * db),
                        (None, None) => Interval::ZERO,
                    };
                    num / (a.sqr() + b.sqr())
                }
            },
        }
        /// `min(a, b)`
        Min {
            method: min,
            commutative: true,
            forward: |_, a, b| a.min(b),
            reverse: |_, z, a, b| iv::min_rev(z, a, b),
            // Where the choice of operand is ambiguous, the derivative is in their hull.
            derivative: |_, a, b, da, db| {
                let (da, db) = (da.unwrap_or(Interval::ZERO), db.unwrap_or(Interval::ZERO));
                if a.sup() < b.inf() {
                    da
                } else if b.sup() < a.inf() {
                    db
                } else {
                    da | db
                }
            },
        }
        /// `max(a, b)`
        Max {
            method: max,
            commutative: true,
            forward: |_, a, b| a.max(b),
            reverse: |_, z, a, b| iv::max_rev(z, a, b),
            derivative: |_, a, b, da, db| {
                let (da, db) = (da.unwrap_or(Interval::ZERO), db.unwrap_or(Interval::ZERO));
                if a.inf() > b.sup() {
                    da
                } else if b.inf() > a.sup() {
                    db
                } else {
                    da | db
                }
            },
        }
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
        // Every operator of the table (with its sample payloads).
        let (unary, binary) = (UnaryOp::samples(), BinaryOp::all());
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
