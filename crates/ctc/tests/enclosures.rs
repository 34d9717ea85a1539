//! The tape's enclosures and contractors against the arbitrary-precision oracle, on random
//! expressions (sin, cos, sums, products, squares, powers, square roots, exp, ln, atan2,
//! quotients, min, max, |·|, shared sub-expressions, point and wide constants) over boxes whose
//! components are drawn from every width class, points to the whole line (see the interval
//! crate's `tests/common/widths.rs`). At points of the box (endpoints, interior points, the
//! doubles next to k·π/2) the exact value, computed by `common::Eval` in big floats:
//!
//! * lies in the natural extension ([`Tape::forward`]), in the mean-value form
//!   `f(m) + ∇f(X)·(X − m)` built from [`Tape::forward_grad_sparse`], and in [`Tape::enclose`]
//!   (their intersection);
//! * is kept by every composition of the tape's contractors (`CtcHc4`, `& CtcCentred`,
//!   `& CtcJoint` by least squares, by linear programs) for targets containing it of every
//!   width class, on the whole box and on the point box.

mod common;
#[allow(dead_code)]
#[path = "../../interval/tests/common/widths.rs"]
mod widths;

use common::{Big, Eval, Point, Verdict, judge};
use setloc_ctc::internal::Tape;
use setloc_ctc::{Combination, Contractor, CtcCentred, CtcHc4, CtcJoint, CtcTape, Expr};
use setloc_interval::{Interval, IntervalBox};
use std::collections::HashMap;
use widths::{ALL_WIDTHS, Coverage, Rng, Width, any_interval, points, widen};

/// Random expressions over `n` variables, reusing earlier sub-expressions (so that variables
/// repeat and the mean-value form differs from the natural extension).
struct Gen<'a> {
    rng: &'a mut Rng,
    n: usize,
    pool: Vec<Expr>,
}

impl Gen<'_> {
    fn leaf(&mut self) -> Expr {
        let r = &mut *self.rng;
        match r.below(10) {
            0..=5 => Expr::var(r.below(self.n as u64) as usize),
            6 | 7 => {
                let u = r.unit() * 10.0 - 5.0;
                Expr::constant(r.pick(&[
                    0.5,
                    2.0,
                    -3.0,
                    1e-3,
                    std::f64::consts::FRAC_PI_2,
                    1e6,
                    1e300,
                    u,
                ]))
            }
            // An unknown quantity in an interval (one per node); half of them [-1, 1], so that
            // distinct nodes with equal bounds are common (as cos φ, sin φ of a wide φ).
            _ if r.next().is_multiple_of(2) => Expr::constant(Interval::new(-1.0, 1.0)),
            _ => {
                let w = r.pick(&[Width::Unit, Width::Wide, Width::Wide, Width::Huge]);
                Expr::constant(widths::interval(r, w))
            }
        }
    }

    /// An expression where a sub-expression `g` occurs several times (the mean-value form's
    /// case: it sees through the dependency, the natural extension does not).
    fn dependent(&mut self) -> Expr {
        let g = self.expr(2);
        let v = Expr::var(self.rng.below(self.n as u64) as usize);
        let c = Expr::constant(self.rng.unit() * 4.0 - 2.0);
        let k = Expr::constant(self.rng.unit() * 2.0 - 1.0); // not dyadic: inexact products
        match self.rng.below(8) {
            // Linear with a cancelling term: the mean-value form is exact up to rounding, the
            // natural extension pays for the cancelled term's width, and the exact values at
            // the corners are not doubles (so a bound rounded to nearest would show).
            6 | 7 => {
                let u = Expr::var(self.rng.below(self.n as u64) as usize);
                let c2 = Expr::constant(self.rng.pick(&[0.5, 2.0, 4.0, -8.0]));
                (&u * &c2 + &v * &k) - &u * &c2
            }
            0 => &g * (&c - &g),
            1 => &g * &g - &g + &v,
            2 => g.sin() * g.cos() + &g,
            3 => (&g + &v) * (&g - &v) - &g * &g,
            4 => (&g * &c + &v) - &g * &c,
            _ => (&g + &v).exp() * (-&g).exp(),
        }
    }

    fn expr(&mut self, depth: u32) -> Expr {
        if depth == 0 || self.rng.below(5) == 0 {
            if !self.pool.is_empty() && self.rng.below(3) == 0 {
                let i = self.rng.below(self.pool.len() as u64) as usize;
                return self.pool[i].clone();
            }
            return self.leaf();
        }
        let a = self.expr(depth - 1);
        let e = match self.rng.below(19) {
            0 | 1 => a.sin(),
            2 | 3 => a.cos(),
            4 => a.sqr(),
            5 => a.sqrt(),
            6 => a.exp(),
            7 => a.ln(),
            8 => a.abs(),
            9 => -&a,
            10 => a.powi(self.rng.pick(&[-3, -2, 2, 3, 4])),
            op => {
                let b = self.expr(depth - 1);
                match op {
                    11 | 12 => &a + &b,
                    13 => &a - &b,
                    14 | 15 => &a * &b,
                    16 => &a / &b,
                    17 => a.atan2(&b),
                    _ => {
                        // Dependency: (a + b) − b, or min / max.
                        match self.rng.below(3) {
                            0 => (&a + &b) - &b,
                            1 => a.min(&b),
                            _ => a.max(&b),
                        }
                    }
                }
            }
        };
        self.pool.push(e.clone());
        e
    }
}

/// A random case: a box of 1–3 variables (each of a random width class) and 1–3 expressions.
struct Case {
    x: Vec<Interval>,
    classes: Vec<Width>,
    exprs: Vec<Expr>,
}

fn case(rng: &mut Rng) -> Case {
    let n = 1 + rng.below(3) as usize;
    // One case in three on a small box only (narrow, unit or point components), where the
    // mean-value form is tighter than the natural extension and Tape::enclose relies on it.
    let small = rng.below(3) == 0;
    let (classes, x): (Vec<Width>, Vec<Interval>) = (0..n)
        .map(|_| {
            if small {
                let w = rng.pick(&[Width::Point, Width::Narrow, Width::Narrow, Width::Unit]);
                (w, widths::interval(rng, w))
            } else {
                any_interval(rng)
            }
        })
        .unzip();
    let m = 1 + rng.below(3) as usize;
    let mut g = Gen {
        rng,
        n,
        pool: Vec::new(),
    };
    let exprs = (0..m)
        .map(|_| if small { g.dependent() } else { g.expr(4) })
        .collect();
    Case { x, classes, exprs }
}

/// Points of the box: each coordinate one of its component's check points; the first
/// `corners` of them are corners (each coordinate a finite endpoint, where the mean-value
/// form's bounds are attained on linear functions).
fn box_points(rng: &mut Rng, x: &[Interval], count: usize, corners: usize) -> Vec<Vec<f64>> {
    let per: Vec<Vec<f64>> = x.iter().map(|&xi| points(rng, xi)).collect();
    (0..count)
        .map(|k| {
            per.iter()
                .zip(x)
                .map(|(p, xi)| {
                    let ends: Vec<f64> = [xi.inf(), xi.sup()]
                        .into_iter()
                        .filter(|e| e.is_finite())
                        .collect();
                    if k < corners && !ends.is_empty() {
                        rng.pick(&ends)
                    } else {
                        rng.pick(p)
                    }
                })
                .collect()
        })
        .collect()
}

/// The exact values of the case's expressions at `p`, each wide constant at a random value
/// of its interval (an endpoint or an interior point; the same for every expression).
fn exact_at(o: &mut Eval, rng: &mut Rng, exprs: &[Expr], p: &[f64]) -> Vec<Option<Big>> {
    let mut pick = |c: Interval| {
        let ps = points(rng, c);
        rng.pick(&ps)
    };
    let mut pt = Point {
        x: p,
        konst: HashMap::new(),
        pick: &mut pick,
    };
    o.at(exprs, &mut pt)
}

/// The mean-value form `f(m) + Σ gᵢ·(Xᵢ − mᵢ)` of each output, from the tape's sparse
/// gradient (empty where `f(m)` is: the form says nothing then).
fn mean_value(tape: &Tape, x: &[Interval]) -> Vec<Interval> {
    let mut vals = tape.workspace();
    vals.load(x);
    let mut grads = tape.grad_workspace();
    tape.forward_grad_sparse(&mut vals, &mut grads);
    let mut mid = tape.workspace();
    for (i, xi) in x.iter().enumerate() {
        mid.set(i, Interval::point(xi.mid()));
    }
    tape.forward(&mut mid);
    tape.outputs()
        .iter()
        .map(|&o| {
            let (vars, p0) = tape.grad_row(o as usize);
            let mut c = mid.get(o as usize);
            for (k, &v) in vars.iter().enumerate() {
                let v = v as usize;
                c += grads[p0 + k] * (x[v] - x[v].mid());
            }
            c
        })
        .collect()
}

fn natural(tape: &Tape, x: &[Interval]) -> Vec<Interval> {
    let mut vals = tape.workspace();
    vals.load(x);
    tape.forward(&mut vals);
    tape.outputs()
        .iter()
        .map(|&o| vals.get(o as usize))
        .collect()
}

/// The widest class of the box's components (the label of a case).
fn label(c: &Case) -> String {
    format!(
        "{} vars, widest {:?}",
        c.x.len(),
        c.classes.iter().max().unwrap()
    )
}

#[test]
fn natural_and_mean_value_enclosures_contain_the_exact_values() {
    let mut o = Eval::default();
    let mut rng = Rng(0xe9c1_05e5_0000_0001);
    let mut cov = Coverage::default();
    let (mut defined, mut undecided, mut tighter) = (0, 0, 0);
    for _ in 0..1500 {
        let c = case(&mut rng);
        cov.case(label(&c));
        let tape = Tape::compile(&c.exprs, c.x.len());
        let (nat, mv, enc) = (
            natural(&tape, &c.x),
            mean_value(&tape, &c.x),
            tape.enclose(&c.x),
        );
        // Outputs where the mean-value form is tighter than the natural extension (so that
        // Tape::enclose, their intersection, depends on it).
        tighter += nat
            .iter()
            .zip(&mv)
            .filter(|(n, m)| !m.is_empty() && m.wid() < n.wid())
            .count();
        for p in box_points(&mut rng, &c.x, 8, 3) {
            let vs = exact_at(&mut o, &mut rng, &c.exprs, &p);
            for (k, v) in vs.iter().enumerate() {
                let Some(v) = v else { continue };
                defined += 1;
                let what = |name: &str, r: Interval| {
                    format!(
                        "{name} of {:?} over {:?} = {r:?} misses the exact value at {p:?}, in \
                         [{}, {}]",
                        c.exprs[k], c.x, v.lo, v.hi
                    )
                };
                for (name, r) in [
                    ("natural extension", nat[k]),
                    ("Tape::enclose", enc[k]),
                    ("mean-value form", mv[k]),
                ] {
                    if name == "mean-value form" && r.is_empty() {
                        continue; // f(m) undefined: the form says nothing
                    }
                    match judge(r, v) {
                        Verdict::Inside => cov.check(),
                        Verdict::Outside => panic!("{}", what(name, r)),
                        Verdict::Undecided => undecided += 1,
                    }
                }
            }
        }
    }
    eprintln!(
        "{defined} exact values where the expression is defined; {undecided} comparisons left \
         undecided (a bound inside the oracle's enclosure); {tighter} outputs with a \
         mean-value form tighter than the natural extension"
    );
    assert!(
        undecided * 20 < cov.checks(),
        "too many undecided: {undecided}"
    );
    assert!(
        tighter > 100,
        "the mean-value form was rarely exercised: {tighter}"
    );
    cov.report("natural and mean-value enclosures", &ALL_WIDTHS);
}

#[test]
fn tape_contractors_keep_every_feasible_point_in_every_centred_form() {
    let mut o = Eval::default();
    let mut rng = Rng(0xe9c1_05e5_0000_0002);
    let mut cov = Coverage::default();
    let joint = |c: Combination| move |h: CtcHc4| h & CtcCentred::new() & CtcJoint::new(c);
    let forms: [(&str, &dyn Fn(CtcHc4) -> CtcTape); 4] = [
        ("HC4", &|h: CtcHc4| h.into()),
        ("HC4 & centred", &|h: CtcHc4| h & CtcCentred::new()),
        ("HC4 & centred & joint", &joint(Combination::LeastSquares)),
        (
            "HC4 & centred & joint (LP)",
            &joint(Combination::LinearPrograms),
        ),
    ];
    for _ in 0..1200 {
        let c = case(&mut rng);
        let n = c.x.len();
        let p = box_points(&mut rng, &c.x, 1, 0).remove(0);
        let vs = exact_at(&mut o, &mut rng, &c.exprs, &p);
        // The constraints defined at p, with targets containing their exact values there:
        // the forward value at the point (checked), widened to a random class.
        let at_p: Vec<Interval> = p.iter().map(|&t| Interval::point(t)).collect();
        let z0 = Tape::compile(&c.exprs, n).enclose(&at_p);
        let mut constraints = Vec::new();
        for ((e, v), z0) in c.exprs.iter().zip(&vs).zip(z0) {
            let Some(v) = v else { continue };
            match judge(z0, v) {
                Verdict::Inside => {}
                Verdict::Outside => {
                    panic!("{e:?} at the point {p:?}: {z0:?} misses the exact value")
                }
                Verdict::Undecided => continue, // the point may not satisfy the constraint
            }
            let w = rng.pick(&ALL_WIDTHS);
            cov.target(w);
            constraints.push((e.clone(), widen(&mut rng, z0, w)));
        }
        if constraints.is_empty() {
            continue;
        }
        cov.case(label(&c));
        for (form, compose) in forms {
            let mut ctc = compose(CtcHc4::new(&constraints, n));
            for start in [&c.x[..], &at_p[..]] {
                let mut b = IntervalBox::new(start);
                for _ in 0..2 {
                    ctc.contract(&mut b);
                }
                cov.check();
                assert!(
                    b.contains(&p),
                    "{form} removed the feasible {p:?}: {start:?} -> {b:?}; \
                     constraints {constraints:?}"
                );
            }
        }
    }
    cov.report("tape contractors", &ALL_WIDTHS);
}

/// Where the mean-value form alone decides [`Tape::enclose`]'s bounds: `(u·c + v·k) − u·c`
/// over a wide `u` centred on 0 (the natural extension pays twice its width, the mean-value
/// form sees through the cancellation) and a `v` centred near 0, with `k` not dyadic (the exact
/// values at the corners `v = ±r` are not doubles): the corner values must be inside. (A term
/// `gᵢ·(Xᵢ − mᵢ)` rounded to nearest instead of outward is still covered here by the outward
/// rounding of the gradient itself, one ulp of `k` times `r`: that plant passes, see the
/// commit message.)
#[test]
fn the_mean_value_form_alone_contains_the_corner_values() {
    let mut o = Eval::default();
    let mut rng = Rng(0xe9c1_05e5_0000_0003);
    let (mut checked, mut undecided) = (0, 0);
    for _ in 0..3000 {
        let (u, v) = (Expr::var(0), Expr::var(1));
        let c = Expr::constant(rng.pick(&[0.5, 2.0, 4.0, -8.0]));
        let k = Expr::constant(rng.unit() * 2.0 - 1.0);
        let f = (&u * &c + &v * &k) - &u * &c;
        let r = 10f64.powf(rng.unit() * 20.0 - 10.0);
        let skew = 1.0 + rng.unit() * 1e-6;
        let wu = rng_pick_wide(&mut rng);
        let w = widths::interval(&mut rng, wu).mag().min(1e300);
        let ub = Interval::new(-w, w); // u's midpoint is 0: f(m) is tiny
        let x = [ub, Interval::new(-r, r * skew)];
        let tape = Tape::compile(std::slice::from_ref(&f), 2);
        let enc = tape.enclose(&x)[0];
        for vv in [-r, r * skew] {
            let pus = points(&mut rng, ub);
            let pu = rng.pick(&pus);
            let p = [pu, vv];
            let Some(val) = exact_at(&mut o, &mut rng, std::slice::from_ref(&f), &p).remove(0)
            else {
                continue;
            };
            match judge(enc, &val) {
                Verdict::Inside => checked += 1,
                Verdict::Outside => panic!(
                    "Tape::enclose of {f:?} over {x:?} = {enc:?} misses the exact value at \
                     {p:?}, in [{}, {}]",
                    val.lo, val.hi
                ),
                Verdict::Undecided => undecided += 1,
            }
        }
    }
    eprintln!("mean-value form's rounding: {checked} corner values checked, {undecided} undecided");
    assert!(checked > 5000 && undecided * 20 < checked);
}

/// A wide class for `u` (the natural extension must be the looser enclosure).
fn rng_pick_wide(rng: &mut Rng) -> Width {
    rng.pick(&[Width::Unit, Width::Wide, Width::Huge])
}
