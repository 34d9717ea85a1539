//! The oracle for expressions: an [`Expr`] evaluated at a point in arbitrary precision
//! (astro-float, correctly rounded in the directed modes), as an interval `[lo, hi]` of big
//! floats certainly containing the exact real value. Each operation rounds its bounds outward;
//! sin, cos and atan2 add their Lipschitz bound times the argument's (tiny) width, so the result
//! is rigorous whatever the argument's enclosure. `None` where the value is undefined, or might
//! be (a square root of an enclosure straddling 0, a quotient by one containing 0, atan2 on or
//! next to its cut): such points are not checked.
//!
//! A constant of positive width is one unknown quantity per node: its value at a point is
//! chosen once per node (see [`Point`]), as the tape must treat it.

#![allow(dead_code)]

use astro_float::{BigFloat, Consts, RoundingMode as Rm};
use setloc_ctc::Expr;
use setloc_ctc::internal::{BinaryOp, Node, UnaryOp};
use setloc_interval::Interval;
use std::collections::HashMap;

/// Working precision (bits): rigorous at any precision, and ample against f64 bounds.
pub const P: usize = 128;

/// An enclosure of an exact real value.
#[derive(Clone, Debug)]
pub struct Big {
    pub lo: BigFloat,
    pub hi: BigFloat,
}

/// Exact conversion of a double (astro-float mis-converts subnormals: scaled first).
pub fn big(x: f64) -> BigFloat {
    if x != 0.0 && x.is_finite() && x.abs() < f64::MIN_POSITIVE {
        let scaled = BigFloat::from_f64(x * 2f64.powi(600), P);
        scaled.mul(&BigFloat::from_f64(2f64.powi(-600), P), P, Rm::None)
    } else {
        BigFloat::from_f64(x, P)
    }
}

fn le(x: f64, b: &BigFloat) -> bool {
    x == f64::NEG_INFINITY || x != f64::INFINITY && matches!(big(x).cmp(b), Some(c) if c <= 0)
}

fn ge(x: f64, b: &BigFloat) -> bool {
    x == f64::INFINITY || x != f64::NEG_INFINITY && matches!(big(x).cmp(b), Some(c) if c >= 0)
}

/// What the oracle says of an `f64` interval `i` meant to contain the exact value in `v`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// `i ⊇ [v.lo, v.hi]`: the exact value is inside.
    Inside,
    /// `i` misses the exact value: it is disjoint from `[v.lo, v.hi]`.
    Outside,
    /// A bound of `i` lies inside `[v.lo, v.hi]` (the oracle is not precise enough there, e.g.
    /// after a loss of all precision, or at a bound tight to a value like `1 − e^(−10¹⁹)`):
    /// not checked, counted.
    Undecided,
}

pub fn judge(i: Interval, v: &Big) -> Verdict {
    if i.is_empty() {
        return Verdict::Outside;
    }
    if le(i.inf(), &v.lo) && ge(i.sup(), &v.hi) {
        return Verdict::Inside;
    }
    if !le(i.inf(), &v.hi) || !ge(i.sup(), &v.lo) {
        return Verdict::Outside;
    }
    // Partial overlap: a bound of i lies inside [v.lo, v.hi], where the oracle cannot tell
    // on which side of it the exact value is.
    Verdict::Undecided
}

/// True if `i` certainly contains the exact value enclosed by `v`.
pub fn encloses(i: Interval, v: &Big) -> bool {
    judge(i, v) == Verdict::Inside
}

fn point(x: BigFloat) -> Big {
    Big {
        lo: x.clone(),
        hi: x,
    }
}

fn is_neg(x: &BigFloat) -> bool {
    x.is_negative() && !x.is_zero()
}

fn is_pos(x: &BigFloat) -> bool {
    x.is_positive() && !x.is_zero()
}

/// The smaller of `a`, `b`; NaN if either is (an undefined bound stays undefined).
fn bmin(a: &BigFloat, b: &BigFloat) -> BigFloat {
    if a.is_nan() || a.cmp(b).is_some_and(|c| c <= 0) {
        a.clone()
    } else {
        b.clone()
    }
}

/// The larger of `a`, `b`; NaN if either is.
fn bmax(a: &BigFloat, b: &BigFloat) -> BigFloat {
    if a.is_nan() || a.cmp(b).is_some_and(|c| c >= 0) {
        a.clone()
    } else {
        b.clone()
    }
}

/// A point of the box together with the values chosen for the wide constants.
pub struct Point<'a> {
    pub x: &'a [f64],
    /// Value of each wide constant node met so far (keyed by node address).
    pub konst: HashMap<*const Node, f64>,
    /// Picks a value of a wide constant interval.
    pub pick: &'a mut dyn FnMut(Interval) -> f64,
}

/// The evaluator (a constants cache, and a memo per point so that shared nodes are
/// evaluated once).
pub struct Eval {
    cc: Consts,
    memo: HashMap<*const Node, Option<Big>>,
}

impl Default for Eval {
    fn default() -> Self {
        Eval {
            cc: Consts::new().expect("astro-float constants"),
            memo: HashMap::new(),
        }
    }
}

impl Eval {
    /// The exact values of `exprs` at `pt` (same constant values for all of them).
    pub fn at(&mut self, exprs: &[Expr], pt: &mut Point<'_>) -> Vec<Option<Big>> {
        self.memo.clear();
        exprs.iter().map(|e| self.eval(e, pt)).collect()
    }

    fn eval(&mut self, e: &Expr, pt: &mut Point<'_>) -> Option<Big> {
        let key = e.node() as *const Node;
        if let Some(v) = self.memo.get(&key) {
            return v.clone();
        }
        let v = self
            .eval_node(e, pt)
            .filter(|v| !v.lo.is_nan() && !v.hi.is_nan());
        self.memo.insert(key, v.clone());
        v
    }

    fn eval_node(&mut self, e: &Expr, pt: &mut Point<'_>) -> Option<Big> {
        Some(match e.node() {
            Node::Var(i) => point(big(pt.x[*i])),
            Node::Const(c) => {
                if c.inf() == c.sup() {
                    point(big(c.inf()))
                } else {
                    let key = e.node() as *const Node;
                    let v = match pt.konst.get(&key) {
                        Some(&v) => v,
                        None => {
                            let v = (pt.pick)(*c);
                            pt.konst.insert(key, v);
                            v
                        }
                    };
                    point(big(v))
                }
            }
            Node::Param(_) => return None,
            Node::Unary(op, a) => {
                let a = self.eval(a, pt)?;
                self.unary(*op, a)?
            }
            Node::Binary(op, a, b) => {
                let a = self.eval(a, pt)?;
                let b = self.eval(b, pt)?;
                self.binary(*op, a, b)?
            }
        })
    }

    fn unary(&mut self, op: UnaryOp, a: Big) -> Option<Big> {
        let cc = &mut self.cc;
        Some(match op {
            UnaryOp::Neg => Big {
                lo: a.hi.neg(),
                hi: a.lo.neg(),
            },
            UnaryOp::Abs => abs(a),
            UnaryOp::Sqr => powi_pos(&a, 2),
            UnaryOp::Powi(n) => {
                if n == 0 {
                    point(big(1.0))
                } else if n > 0 {
                    powi_pos(&a, n.unsigned_abs() as usize)
                } else {
                    if !is_pos(&a.lo) && !is_neg(&a.hi) {
                        return None; // might be 0
                    }
                    let m = powi_pos(&a, n.unsigned_abs() as usize);
                    let one = big(1.0);
                    Big {
                        lo: one.div(&m.hi, P, Rm::Down),
                        hi: one.div(&m.lo, P, Rm::Up),
                    }
                }
            }
            UnaryOp::Sqrt => {
                if a.lo.is_negative() && !a.lo.is_zero() {
                    return None;
                }
                Big {
                    lo: a.lo.sqrt(P, Rm::Down),
                    hi: a.hi.sqrt(P, Rm::Up),
                }
            }
            UnaryOp::Exp => {
                let huge = BigFloat::from_f64(1e9, P);
                if a.lo.cmp(&huge).is_some_and(|c| c > 0) {
                    // e^(>10⁹) > MAX: +∞ is the only f64 upper bound, MAX a valid lower one.
                    Big {
                        lo: big(f64::MAX),
                        hi: astro_float::INF_POS,
                    }
                } else if a.hi.cmp(&huge.neg()).is_some_and(|c| c < 0) {
                    Big {
                        lo: big(0.0),
                        hi: big(5e-324),
                    }
                } else {
                    Big {
                        lo: a.lo.exp(P, Rm::Down, cc),
                        hi: a.hi.exp(P, Rm::Up, cc),
                    }
                }
            }
            UnaryOp::Ln => {
                if !is_pos(&a.lo) {
                    return None;
                }
                Big {
                    lo: a.lo.ln(P, Rm::Down, cc),
                    hi: a.hi.ln(P, Rm::Up, cc),
                }
            }
            UnaryOp::Sin | UnaryOp::Cos => {
                // f(t) ∈ f(lo) ± (hi − lo): sin and cos are 1-Lipschitz.
                let e = a.hi.sub(&a.lo, P, Rm::Up);
                let one = big(1.0);
                let exp =
                    a.lo.exponent()
                        .unwrap_or(0)
                        .max(a.hi.exponent().unwrap_or(0));
                if a.lo.is_inf()
                    || a.hi.is_inf()
                    || exp > 4096
                    || e.cmp(&one).is_some_and(|c| c > 0)
                {
                    return Some(Big {
                        lo: one.neg(),
                        hi: one,
                    });
                }
                // Precision covering the argument's magnitude (exact argument reduction).
                let p = P + exp.max(0) as usize + 64;
                let (l, h) = if op == UnaryOp::Sin {
                    (a.lo.sin(p, Rm::Down, cc), a.lo.sin(p, Rm::Up, cc))
                } else {
                    (a.lo.cos(p, Rm::Down, cc), a.lo.cos(p, Rm::Up, cc))
                };
                Big {
                    lo: bmax(&l.sub(&e, P, Rm::Down), &one.neg()),
                    hi: bmin(&h.add(&e, P, Rm::Up), &one),
                }
            }
        })
    }

    fn binary(&mut self, op: BinaryOp, a: Big, b: Big) -> Option<Big> {
        Some(match op {
            BinaryOp::Add => Big {
                lo: a.lo.add(&b.lo, P, Rm::Down),
                hi: a.hi.add(&b.hi, P, Rm::Up),
            },
            BinaryOp::Sub => Big {
                lo: a.lo.sub(&b.hi, P, Rm::Down),
                hi: a.hi.sub(&b.lo, P, Rm::Up),
            },
            BinaryOp::Mul => corners(&a, &b, |x, y, rm| x.mul(y, P, rm)),
            BinaryOp::Div => {
                if !is_pos(&b.lo) && !is_neg(&b.hi) {
                    return None; // the divisor might be 0
                }
                corners(&a, &b, |x, y, rm| x.div(y, P, rm))
            }
            BinaryOp::Min => Big {
                lo: bmin(&a.lo, &b.lo),
                hi: bmin(&a.hi, &b.hi),
            },
            BinaryOp::Max => Big {
                lo: bmax(&a.lo, &b.lo),
                hi: bmax(&a.hi, &b.hi),
            },
            BinaryOp::Atan2 => self.atan2(a, b)?,
        })
    }

    /// `atan2(y, x)`: at the corner `(y.lo, x.lo)`, plus `(wid y + wid x) / r` with `r` a
    /// lower bound of the distance to the origin (|∇atan2| = 1/r). Undefined or ambiguous
    /// where the enclosure meets the negative x axis or the origin, except exactly on it.
    fn atan2(&mut self, y: Big, x: Big) -> Option<Big> {
        let cc = &mut self.cc;
        let pi_lo = cc.pi(P, Rm::Down);
        let pi_hi = cc.pi(P, Rm::Up);
        let y_zero = y.lo.is_zero() && y.hi.is_zero();
        let y_meets_0 = !is_pos(&y.lo) && !is_neg(&y.hi);
        if y_meets_0 && !is_pos(&x.lo) {
            // On the negative x axis exactly: π (IEEE 1788: atan2(0, x < 0) = π).
            if y_zero && is_neg(&x.hi) {
                return Some(Big {
                    lo: pi_lo,
                    hi: pi_hi,
                });
            }
            return None;
        }
        if y_zero {
            return Some(point(big(0.0))); // x > 0
        }
        let mig = |v: &Big| {
            if is_pos(&v.lo) {
                v.lo.clone()
            } else if is_neg(&v.hi) {
                v.hi.neg()
            } else {
                big(0.0)
            }
        };
        let (my, mx) = (mig(&y), mig(&x));
        let r2 = my
            .mul(&my, P, Rm::Down)
            .add(&mx.mul(&mx, P, Rm::Down), P, Rm::Down);
        if !is_pos(&r2) {
            return None;
        }
        let r = r2.sqrt(P, Rm::Down);
        let w =
            y.hi.sub(&y.lo, P, Rm::Up)
                .add(&x.hi.sub(&x.lo, P, Rm::Up), P, Rm::Up);
        let e = w.div(&r, P, Rm::Up);
        let (yv, xv) = (&y.lo, &x.lo);
        let v = if xv.is_zero() {
            let half = big(0.5);
            let (l, h) = (pi_lo.mul(&half, P, Rm::Down), pi_hi.mul(&half, P, Rm::Up));
            if is_pos(yv) {
                Big { lo: l, hi: h }
            } else {
                Big {
                    lo: h.neg(),
                    hi: l.neg(),
                }
            }
        } else {
            let ql = yv.div(xv, P, Rm::Down);
            let qh = yv.div(xv, P, Rm::Up);
            let al = ql.atan(P, Rm::Down, cc);
            let ah = qh.atan(P, Rm::Up, cc);
            if is_pos(xv) {
                Big { lo: al, hi: ah }
            } else if is_pos(yv) {
                Big {
                    lo: al.add(&pi_lo, P, Rm::Down),
                    hi: ah.add(&pi_hi, P, Rm::Up),
                }
            } else {
                Big {
                    lo: al.sub(&pi_hi, P, Rm::Down),
                    hi: ah.sub(&pi_lo, P, Rm::Up),
                }
            }
        };
        // atan2 ∈ [−π, π]: a loose Lipschitz term cannot take it beyond.
        Some(Big {
            lo: bmax(&v.lo.sub(&e, P, Rm::Down), &pi_hi.neg()),
            hi: bmin(&v.hi.add(&e, P, Rm::Up), &pi_hi),
        })
    }
}

fn abs(a: Big) -> Big {
    if !is_neg(&a.lo) {
        a
    } else if !is_pos(&a.hi) {
        Big {
            lo: a.hi.neg(),
            hi: a.lo.neg(),
        }
    } else {
        Big {
            lo: big(0.0),
            hi: bmax(&a.lo.neg(), &a.hi),
        }
    }
}

/// `aⁿ` for `n ≥ 1`: monotone for odd `n`; for even `n`, of `|a|`.
fn powi_pos(a: &Big, n: usize) -> Big {
    let a = if n.is_multiple_of(2) {
        abs(a.clone())
    } else {
        a.clone()
    };
    Big {
        lo: a.lo.powi(n, P, Rm::Down),
        hi: a.hi.powi(n, P, Rm::Up),
    }
}

/// Hull of `f` at the four corners, rounded down and up.
fn corners(a: &Big, b: &Big, f: impl Fn(&BigFloat, &BigFloat, Rm) -> BigFloat) -> Big {
    let ps = [
        (&a.lo, &b.lo),
        (&a.lo, &b.hi),
        (&a.hi, &b.lo),
        (&a.hi, &b.hi),
    ];
    let mut lo = f(ps[0].0, ps[0].1, Rm::Down);
    let mut hi = f(ps[0].0, ps[0].1, Rm::Up);
    for (x, y) in &ps[1..] {
        lo = bmin(&lo, &f(x, y, Rm::Down));
        hi = bmax(&hi, &f(x, y, Rm::Up));
    }
    Big { lo, hi }
}
