//! The contractor law, tested on random boxes and random feasible points: no contractor may
//! remove a point that satisfies its constraint.

use proptest::prelude::*;
use setloc_ctc::internal::Tape;
use setloc_ctc::*;
use setloc_interval::{Interval, IntervalBox};

/// `hc4` alone (`cf` 0), with the centred step (1), or also the joint step by least squares (2).
fn composed(hc4: CtcHc4, cf: usize) -> CtcTape {
    match cf {
        0 => hc4.into(),
        1 => hc4 & CtcCentred::new(),
        _ => hc4 & CtcCentred::new() & CtcJoint::new(Combination::LeastSquares),
    }
}

/// A random interval around a random centre.
fn interval() -> impl Strategy<Value = (f64, f64)> {
    (-10.0f64..10.0, 0.0f64..5.0)
}

fn make_box(parts: &[(f64, f64)]) -> IntervalBox {
    parts
        .iter()
        .map(|&(c, r)| Interval::new(c - r, c + r))
        .collect()
}

/// A point of the box, from fractions in [0, 1].
fn point_in(b: &IntervalBox, t: &[f64]) -> Vec<f64> {
    b.iter()
        .zip(t)
        .map(|(i, &s)| (i.inf() + s * (i.sup() - i.inf())).clamp(i.inf(), i.sup()))
        .collect()
}

/// Every expression family the drone model uses, plus the rest of the language.
/// An expression and its f64 reference evaluation.
type Case = (Expr, fn(&[f64]) -> f64);

fn exprs() -> Vec<Case> {
    let (x, y, z) = (Expr::var(0), Expr::var(1), Expr::var(2));
    vec![
        (x.sqr() + y.sqr(), |p| p[0] * p[0] + p[1] * p[1]),
        (&x * &y - &z, |p| p[0] * p[1] - p[2]),
        (&x / (y.sqr() + 1.0), |p| p[0] / (p[1] * p[1] + 1.0)),
        (x.cos() * &y + z.sin() * &x, |p| {
            p[0].cos() * p[1] + p[2].sin() * p[0]
        }),
        ((x.sqr() + y.sqr() + z.sqr()).sqrt(), |p| {
            (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt()
        }),
        (x.exp() - y.abs(), |p| p[0].exp() - p[1].abs()),
        (x.powi(3) + y.min(&z), |p| p[0].powi(3) + p[1].min(p[2])),
        (y.atan2(&x) + z.max(&x), |p| {
            p[1].atan2(p[0]) + p[2].max(p[0])
        }),
        (-(&x * &x) + 2.0 * &x, |p| -(p[0] * p[0]) + 2.0 * p[0]),
    ]
}

/// Expression `which`, a box from `parts`, a point `p` of it (fractions `t`) and a target that
/// contains the expression's value at `p` (with a margin far above f64 error); `None` where
/// that value is not finite.
fn feasible_case(
    parts: &[(f64, f64)],
    t: &[f64],
    which: usize,
    slack: f64,
) -> Option<(Expr, Interval, IntervalBox, Vec<f64>)> {
    let (e, f) = exprs().swap_remove(which);
    let b = make_box(parts);
    let p = point_in(&b, t);
    let v = f(&p);
    v.is_finite().then(|| {
        let m = 1e-6 * v.abs() + 1e-9;
        (e, Interval::new(v - slack - m, v + slack * 0.5 + m), b, p)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn tape_keeps_feasible_points(
        parts in prop::collection::vec(interval(), 3),
        t in prop::collection::vec(0.0f64..=1.0, 3),
        which in 0usize..9,
        slack in 0.0f64..1.0,
        cf in 0usize..3,
    ) {
        let case = feasible_case(&parts, &t, which, slack);
        prop_assume!(case.is_some());
        let (e, y, b, p) = case.unwrap();
        let mut c = composed(CtcHc4::new(&[(e, y)], 3), cf);
        let mut x = b.clone();
        c.contract(&mut x);
        prop_assert!(x.contains(&p), "removed {:?} from {:?} -> {:?}", p, b, x);
        prop_assert!(x.is_subset(&b));
    }

    /// Hardware rounding (where the CPU has it) keeps every feasible point, and on plain HC4
    /// (inclusion-monotone, each operation at least as tight) gives a subset of the portable
    /// result. Without AVX-512 both contractors round portably and the sets are equal.
    #[test]
    fn hardware_rounding_keeps_points_and_is_within_portable(
        parts in prop::collection::vec(interval(), 3),
        t in prop::collection::vec(0.0f64..=1.0, 3),
        which in 0usize..9,
        slack in 0.0f64..1.0,
        centred in any::<bool>(),
    ) {
        let case = feasible_case(&parts, &t, which, slack);
        prop_assume!(case.is_some());
        let (e, y, b, p) = case.unwrap();
        let cf = usize::from(centred);
        let mut hw = composed(CtcHc4::new(&[(e.clone(), y)], 3), cf);
        let mut portable = composed(CtcHc4::new(&[(e, y)], 3).portable(), cf);
        prop_assert!(!portable.hc4().hardware_rounding());
        let (mut xh, mut xp) = (b.clone(), b.clone());
        hw.contract(&mut xh);
        portable.contract(&mut xp);
        prop_assert!(xh.contains(&p), "removed {:?} from {:?} -> {:?}", p, b, xh);
        if !centred {
            prop_assert!(xh.is_subset(&xp), "{:?} not within {:?}", xh, xp);
        }
    }

    #[test]
    fn joint_systems_keep_feasible_points(
        parts in prop::collection::vec(interval(), 3),
        t in prop::collection::vec(0.0f64..=1.0, 3),
        which in prop::collection::vec(0usize..9, 2..=4),
        slack in prop::collection::vec(0.0f64..0.1, 4),
        lp in any::<bool>(),
    ) {
        // Several constraints through one point: the joint step (least squares, and the linear
        // programs when `lp`) must keep it.
        let b = make_box(&parts);
        let p = point_in(&b, &t);
        let all = exprs();
        let mut cs = Vec::new();
        for (k, &w) in which.iter().enumerate() {
            let (e, f) = all[w].clone();
            let v = f(&p);
            prop_assume!(v.is_finite());
            let m = slack[k] + 1e-6 * v.abs() + 1e-9;
            cs.push((e, Interval::new(v - m, v + 0.5 * m)));
        }
        let combination = if lp { Combination::LinearPrograms } else { Combination::LeastSquares };
        let mut c = CtcHc4::new(&cs, 3) & CtcCentred::new() & CtcJoint::new(combination);
        let mut x = b.clone();
        c.contract(&mut x);
        prop_assert!(x.contains(&p), "removed {:?} from {:?} -> {:?}", p, b, x);
        prop_assert!(x.is_subset(&b));
    }

    #[test]
    fn dist_keeps_feasible_points(
        parts in prop::collection::vec(interval(), 7),
        t in prop::collection::vec(0.0f64..=1.0, 7),
        slack in 0.0f64..0.5,
    ) {
        // Box (ax, ay, az, bx, by, bz, d); d's interval replaced to contain the true distance.
        let mut b = make_box(&parts);
        let p = point_in(&b, &t);
        let d = ((p[0]-p[3]).powi(2) + (p[1]-p[4]).powi(2) + (p[2]-p[5]).powi(2)).sqrt();
        b[6] = Interval::new(d - slack - 1e-9, d + slack + 1e-9);
        let mut p = p;
        p[6] = d;
        let mut c = CtcDist::new(
            [Term::Dim(0), Term::Dim(1), Term::Dim(2)],
            [Term::Dim(3), Term::Dim(4), Term::Dim(5)],
            Term::Dim(6),
        );
        let mut x = b.clone();
        c.contract(&mut x);
        prop_assert!(x.contains(&p), "removed {:?} -> {:?}", p, x);
        // The portable back-end keeps the point too, and is never tighter (each operation of
        // the hardware one is at least as tight, and this forward-backward is monotone).
        let mut portable = c.clone().portable();
        let mut xp = b.clone();
        portable.contract(&mut xp);
        prop_assert!(xp.contains(&p), "portable removed {:?} -> {:?}", p, xp);
        prop_assert!(x.is_subset(&xp), "{:?} not within {:?}", x, xp);
    }

    #[test]
    fn combinators_keep_feasible_points(
        parts in prop::collection::vec(interval(), 2),
        t in prop::collection::vec(0.0f64..=1.0, 2),
        r in 0.5f64..3.0,
    ) {
        let b = make_box(&parts);
        let p = point_in(&b, &t);
        let (x, y) = (Expr::var(0), Expr::var(1));
        let n2 = p[0] * p[0] + p[1] * p[1];
        let ring = |lo: f64, hi: f64| CtcHc4::new(&[(x.sqr() + y.sqr(), Interval::new(lo, hi))], 2);
        let line = CtcHc4::new(&[(&x - &y, Interval::centered(p[0] - p[1], 1e-9))], 2);
        // p satisfies ring(n2 ± r) and line, maybe not the far ring.
        let far = ring(n2 + 10.0 + r, n2 + 11.0 + r);
        let mut inter = ring(n2 - r, n2 + r).and(line.clone()).fixpoint(0.001);
        let mut union = far.or(ring(n2 - r, n2 + 1e-9));
        let mut sub = CtcSubset::new(ring(n2 - r, n2 + r), &[0, 1]);
        let mut q = CtcQInter::new(vec![
            Box::new(ring(n2 - r, n2 + r)),
            Box::new(line),
            Box::new(ring(n2 + 10.0 + r, n2 + 11.0 + r)), // the outlier
        ], 1);
        for c in [&mut inter as &mut dyn Contractor, &mut union, &mut sub, &mut q] {
            let mut xb = b.clone();
            c.contract(&mut xb);
            prop_assert!(xb.contains(&p), "removed {:?} -> {:?}", p, xb);
        }
    }
}

#[test]
fn empty_box_is_a_state_not_an_error() {
    let x = Expr::var(0);
    let mut c = CtcHc4::new(&[(x.sqr(), Interval::new(-2.0, -1.0))], 1);
    let mut b = IntervalBox::new(&[Interval::new(-1.0, 1.0)]);
    c.contract(&mut b);
    assert!(b.is_empty());
    // Contracting an empty box leaves it empty.
    c.contract(&mut b);
    assert!(b.is_empty());
}

#[test]
fn shared_subexpressions_are_evaluated_once() {
    let (x, y) = (Expr::var(0), Expr::var(1));
    let s = (x.sqr() + y.sqr()).sqrt();
    let e = &s + &s * &s + s.sin();
    let tape = Tape::compile(&[e], 2);
    // sqr x, sqr y, add, sqrt, mul, add, sin, add = 8 instructions, s computed once.
    assert_eq!(tape.instrs().len(), 8);
    // Structurally equal expressions built separately are merged too.
    let e1 = x.sqr() + y.sqr();
    let e2 = x.sqr() + y.sqr();
    let tape = Tape::compile(&[e1, e2], 2);
    assert_eq!(tape.instrs().len(), 3);
}

#[test]
fn params_can_change_between_calls() {
    let x = Expr::var(0);
    let mut c = CtcHc4::new(&[(&x - Expr::param(0), Interval::ZERO)], 1);
    c.set_param(0, Interval::new(1.0, 2.0));
    let mut b = IntervalBox::new(&[Interval::new(0.0, 10.0)]);
    c.contract(&mut b);
    assert!(b[0].inf() >= 0.99 && b[0].sup() <= 2.01);
    c.set_param(0, Interval::new(5.0, 6.0));
    let mut b = IntervalBox::new(&[Interval::new(0.0, 10.0)]);
    c.contract(&mut b);
    assert!(b[0].inf() >= 4.99 && b[0].sup() <= 6.01);
}

#[test]
fn centered_form_tightens_near_linear_constraints() {
    // x + y − x·y² ∈ [0.5, 0.6] on a small box: the natural form loses to dependency.
    let (x, y) = (Expr::var(0), Expr::var(1));
    let e = &x + &y - &x * y.sqr() + x.sqr() - 2.0 * &x * &y;
    let target = Interval::new(0.700, 0.705);
    let b0 = IntervalBox::new(&[Interval::new(0.5, 0.6), Interval::new(0.3, 0.4)]);
    let mut plain = CtcHc4::new(&[(e.clone(), target)], 2);
    let mut cf = CtcHc4::new(&[(e, target)], 2) & CtcCentred::new();
    let (mut a, mut b) = (b0.clone(), b0.clone());
    plain.contract(&mut a);
    cf.contract(&mut b);
    assert!(b.is_subset(&a));
    assert!(b.volume() < a.volume(), "cf {b:?} vs plain {a:?}");
}
