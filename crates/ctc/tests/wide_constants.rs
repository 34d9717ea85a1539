//! Constants of positive width are unknown quantities, one per node: two constants with equal
//! bounds (cos φ and sin φ of a wide φ are both `[-1, 1]`) must not be merged into one slot by
//! the tape's hash-consing, or HC4 narrows one by the constraints on the other and removes
//! feasible points. Point constants are numbers and may be merged freely.

use proptest::prelude::*;
use setloc_ctc::internal::Tape;
use setloc_ctc::*;
use setloc_interval::{Interval, IntervalBox};

/// The contractors of `constraints` compared: HC4 alone, with the centred step, and also with
/// the joint step (least squares).
const FORMS: [&str; 3] = ["HC4", "HC4 & centred", "HC4 & centred & joint"];

fn composed(constraints: &[(Expr, Interval)], cf: usize) -> CtcTape {
    let hc4 = CtcHc4::new(constraints, 2);
    match cf {
        0 => hc4.into(),
        1 => hc4 & CtcCentred::new(),
        _ => hc4 & CtcCentred::new() & CtcJoint::new(Combination::LeastSquares),
    }
}

/// The paper model's rotation pattern in miniature: `c·x + s·y` and `c·y − s·x` with `c`, `s`
/// two *different* unknowns that share the bounds `[-1, 1]`. At the feasible point
/// `(x, y) = (1, 0.5)`, `(c, s) = (0.9, -0.2)` all constraints hold; merged into one slot,
/// `c·x` would be narrowed by the second constraint as if it were `s·x`.
#[test]
fn equal_wide_constants_stay_two_quantities() {
    let (x, y) = (Expr::var(0), Expr::var(1));
    let c = Expr::constant(Interval::new(-1.0, 1.0));
    let s = Expr::constant(Interval::new(-1.0, 1.0));
    let (px, py, pc, ps) = (1.0, 0.5, 0.9, -0.2);
    let f1 = &c * &x + &s * &y;
    let f2 = &c * &y - &s * &x;
    // Merged, `c·x` and `s·x` would be one slot with the targets 0.9 and −0.2: empty.
    let f3 = &c * &x;
    let f4 = &s * &x;
    // `c·s·y` is a product of two unknowns, not a square: its range reaches negative values.
    let f5 = &c * &s * &y;
    let at = |v: f64| Interval::new(v - 1e-9, v + 1e-9);
    let constraints = [
        (f1, at(pc * px + ps * py)),
        (f2, at(pc * py - ps * px)),
        (f3, at(pc * px)),
        (f4, at(ps * px)),
        (f5, at(pc * ps * py)),
    ];
    for (cf, form) in FORMS.iter().enumerate() {
        let mut ctc = composed(&constraints, cf);
        let mut b = IntervalBox::new(&[Interval::new(0.5, 2.0), Interval::new(0.0, 1.0)]);
        ctc.contract(&mut b);
        assert!(
            b.contains(&[px, py]),
            "{form}: the feasible point (1, 0.5) was removed: {b:?}"
        );
    }
}

/// The same node twice is one quantity: `c·x` written twice with one node `c` is one slot
/// (hash-consed), while the same product with a second node of equal bounds is another slot.
#[test]
fn one_wide_constant_node_is_one_quantity() {
    let x = Expr::var(0);
    let c = Expr::constant(Interval::new(-1.0, 1.0));
    let d = Expr::constant(Interval::new(-1.0, 1.0));
    let same = Tape::compile(&[&c * &x + &c * &x], 1);
    let other = Tape::compile(&[&c * &x + &d * &x], 1);
    assert_eq!(
        same.instrs().len(),
        2,
        "c·x once, then the sum (same operands)"
    );
    assert_eq!(other.instrs().len(), 3, "c·x, d·x, then the sum");
}

/// Equal point constants are one number: sharing them is sound, and the tape does share them
/// (one leaf slot for `2` however many times it is written).
#[test]
fn equal_point_constants_share_a_slot() {
    let x = Expr::var(0);
    let f = 2.0 * &x + 2.0 * &x.sqr() + Expr::constant(2.0) * x.exp();
    let one = Tape::compile(&[f], 1);
    let g = Expr::constant(2.0) * &x;
    let single = Tape::compile(&[g], 1);
    // Variables, then leaves: a single leaf for all the 2s in both tapes.
    assert_eq!(one.n_slots() - one.instrs().len(), 2);
    assert_eq!(single.n_slots() - single.instrs().len(), 2);
}

/// A few expressions over two variables and three unknown constants `k0, k1, k2`, each with its
/// f64 reference.
type Case = (
    fn(&[Expr; 2], &[Expr; 3]) -> Expr,
    fn(&[f64; 2], &[f64; 3]) -> f64,
);

fn cases() -> Vec<Case> {
    vec![
        (
            |v, k| &k[0] * &v[0] + &k[1] * &v[1],
            |p, c| c[0] * p[0] + c[1] * p[1],
        ),
        (
            |v, k| &k[0] * &v[1] - &k[1] * &v[0],
            |p, c| c[0] * p[1] - c[1] * p[0],
        ),
        (|_, k| &k[0] * &k[1] + &k[2], |_, c| c[0] * c[1] + c[2]),
        (
            |v, k| (&k[1] * &v[0]).sqr() + &k[2] * &v[1],
            |p, c| (c[1] * p[0]).powi(2) + c[2] * p[1],
        ),
        (|v, k| (&k[0] - &k[1]) * &v[0], |p, c| (c[0] - c[1]) * p[0]),
        (
            |v, k| (&k[2] * 2.0 + &k[0] * 2.0) * &v[1],
            |p, c| (c[2] * 2.0 + c[0] * 2.0) * p[1],
        ),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Random systems of three constraints over unknown constants whose bounds are drawn from a
    /// set of two (so that equal bounds are frequent), with random true values inside them: the
    /// feasible point survives every centred form.
    #[test]
    fn unknown_constants_with_equal_bounds_keep_feasible_points(
        bounds in prop::collection::vec(0usize..2, 3),
        fracs in prop::collection::vec(0.0f64..=1.0, 3),
        point in prop::collection::vec(-2.0f64..2.0, 2),
        which in prop::collection::vec(0usize..6, 3),
        cf in 0usize..3,
    ) {
        let choices = [Interval::new(-1.0, 1.0), Interval::new(-0.5, 3.0)];
        let ks: [Interval; 3] = std::array::from_fn(|i| choices[bounds[i]]);
        let kv: [f64; 3] = std::array::from_fn(|i| ks[i].inf() + fracs[i] * (ks[i].sup() - ks[i].inf()));
        let k: [Expr; 3] = std::array::from_fn(|i| Expr::constant(ks[i]));
        let v = [Expr::var(0), Expr::var(1)];
        let p = [point[0], point[1]];
        let all = cases();
        let constraints: Vec<(Expr, Interval)> = which
            .iter()
            .map(|&w| {
                let (e, f) = all[w];
                let y = f(&p, &kv);
                let m = 1e-9 * (1.0 + y.abs());
                (e(&v, &k), Interval::new(y - m, y + m))
            })
            .collect();
        let mut ctc = composed(&constraints, cf);
        let b = IntervalBox::new(&[Interval::new(-2.0, 2.0), Interval::new(-2.0, 2.0)]);
        let mut x = b.clone();
        ctc.contract(&mut x);
        prop_assert!(x.contains(&p), "{} removed {p:?}: {b:?} -> {x:?} (k = {kv:?})", FORMS[cf]);
    }
}
