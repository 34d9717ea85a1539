//! The paver on sets whose feasible points are known: every one must be inside the union.

use setloc_ctc::*;
use setloc_interval::{Interval, IntervalBox};

fn ring(lo: f64, hi: f64) -> CtcTape {
    let (x, y) = (Expr::var(0), Expr::var(1));
    CtcTape::new(&[(x.sqr() + y.sqr(), Interval::new(lo, hi))], 2)
}

fn square(r: f64) -> IntervalBox {
    IntervalBox::new(&[Interval::new(-r, r), Interval::new(-r, r)])
}

#[test]
fn ring_paving_contains_every_ring_point_and_no_far_point() {
    let mut c = ring(1.0, 1.01);
    let sp = pave(&square(2.0), &mut c, &Eps::uniform(0.01, 2)).unwrap();
    for k in 0..10_000 {
        let a = k as f64 * std::f64::consts::TAU / 10_000.0;
        for r in [1.0, 1.0025, 1.004987] {
            let p = [r * a.cos(), r * a.sin()];
            assert!(sp.contains(&p), "ring point {p:?} missing");
        }
    }
    // Outer but not absurd: nothing farther than eps·√2 from the ring.
    for b in sp.boxes() {
        let (lo, hi) = (b[0].mig().hypot(b[1].mig()), b[0].mag().hypot(b[1].mag()));
        assert!(
            lo <= 1.005 + 0.02 && hi >= 1.0 - 0.02,
            "box {b:?} far from the ring"
        );
        assert!(b.max_wid() <= 0.01);
    }
    assert!((sp.hull()[0].sup() - 1.005).abs() < 0.01);
}

#[test]
fn thin_sliver_is_kept() {
    // |x − y| ≤ 1e-6 and x ∈ [0, 1]: a sliver much thinner than eps.
    let (x, y) = (Expr::var(0), Expr::var(1));
    let mut c = CtcTape::new(&[(&x - &y, Interval::new(-1e-6, 1e-6))], 2);
    let sp = pave(&square(1.0), &mut c, &Eps::uniform(0.05, 2)).unwrap();
    for k in 0..=1000 {
        let t = -0.999 + 1.998 * k as f64 / 1000.0;
        assert!(sp.contains(&[t, t + 5e-7]), "sliver point at {t} missing");
    }
}

#[test]
fn unconstrained_dimensions_are_never_bisected() {
    // 3-D box, the constraint only on (x, y): z must stay whole in every box.
    let (x, y) = (Expr::var(0), Expr::var(1));
    let mut c = CtcTape::new(&[(x.sqr() + y.sqr(), Interval::new(1.0, 1.1))], 3);
    let x0 = IntervalBox::new(&[
        Interval::new(-2.0, 2.0),
        Interval::new(-2.0, 2.0),
        Interval::new(-3.0, 3.0),
    ]);
    let sp = pave(&x0, &mut c, &Eps::uniform(0.05, 3)).unwrap();
    assert!(sp.boxes().iter().all(|b| b[2] == x0[2]));
    let sp2 = pave(&square(2.0), &mut ring(1.0, 1.1), &Eps::uniform(0.05, 2)).unwrap();
    assert_eq!(sp.len(), sp2.len());
}

#[test]
fn parallel_paving_returns_the_same_boxes() {
    let c = ring(1.0, 1.05);
    let paver = Paver::new(Eps::per_dim(&[0.01, 0.02]));
    let seq = paver.pave(&square(2.0), &mut c.clone()).unwrap();
    let par = paver.pave_par(&square(2.0), &c).unwrap();
    assert_eq!(seq.boxes(), par.boxes());
    assert_eq!(seq.stats, par.stats);
}

#[test]
fn budget_is_a_clear_error() {
    let err = Paver::new(Eps::uniform(0.001, 2))
        .max_boxes(100)
        .pave(&square(2.0), &mut ring(1.0, 1.1))
        .unwrap_err();
    assert_eq!(err, PaverError::BudgetExceeded { limit: 100 });
    assert!(err.to_string().contains("100"));
    let err = Paver::new(Eps::per_dim(&[0.1, -1.0]))
        .pave(&square(2.0), &mut ring(1.0, 1.1))
        .unwrap_err();
    assert!(matches!(err, PaverError::BadEps { dim: 1, .. }));
}

#[test]
fn projection_and_empty_results() {
    let sp = pave(&square(0.5), &mut ring(1.0, 1.1), &Eps::uniform(0.05, 2)).unwrap();
    assert!(sp.is_empty() && sp.hull().is_empty());
    let sp = pave(&square(2.0), &mut ring(1.0, 1.1), &Eps::uniform(0.05, 2)).unwrap();
    let px = sp.project(&[0]);
    assert_eq!(px.len(), sp.len());
    assert_eq!(px.hull()[0], sp.hull()[0]);
}
