//! The paver on sets whose feasible points are known: every one must be inside the union.

use setloc_ctc::*;
use setloc_interval::{Interval, IntervalBox};

fn ring(lo: f64, hi: f64) -> CtcHc4 {
    let (x, y) = (Expr::var(0), Expr::var(1));
    CtcHc4::new(&[(x.sqr() + y.sqr(), Interval::new(lo, hi))], 2)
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
    let mut c = CtcHc4::new(&[(&x - &y, Interval::new(-1e-6, 1e-6))], 2);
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
    let mut c = CtcHc4::new(&[(x.sqr() + y.sqr(), Interval::new(1.0, 1.1))], 3);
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
fn a_budget_stopped_paving_is_a_flagged_enclosure() {
    // Stopped at 100 boxes of a ring needing thousands: the kept boxes and the ones left to
    // process together still cover every point of the ring, in left-first order.
    let full = pave(&square(2.0), &mut ring(1.0, 1.1), &Eps::uniform(0.01, 2)).unwrap();
    assert!(!full.budget_stopped() && full.stats.contractions > 1000);
    let paver = Paver::new(Eps::uniform(0.01, 2)).max_boxes(100);
    let cut = paver.pave(&square(2.0), &mut ring(1.0, 1.1)).unwrap();
    assert!(cut.budget_stopped());
    assert_eq!(
        cut.stats.contractions, 100,
        "exactly the budget was processed"
    );
    assert!(cut.len() < full.len());
    let mut rng = setloc_testkit::XorShift64::new(7);
    for _ in 0..5000 {
        let (r, t) = (
            rng.uniform(1.0, 1.1).sqrt(),
            rng.uniform(0.0, std::f64::consts::TAU),
        );
        let p = [r * t.cos(), r * t.sin()];
        assert!(
            cut.contains(&p),
            "{p:?} of the ring is outside the stopped paving"
        );
    }
    // The parallel paving stops at the same budget with an enclosure too.
    let par = paver.pave_par(&square(2.0), &ring(1.0, 1.1)).unwrap();
    assert!(par.budget_stopped());
    assert!(full.boxes().iter().all(|b| {
        let c: Vec<f64> = (0..2).map(|d| b[d].mid()).collect();
        par.contains(&c) && cut.contains(&c)
    }));
    let err = Paver::new(Eps::per_dim(&[0.1, -1.0]))
        .pave(&square(2.0), &mut ring(1.0, 1.1))
        .unwrap_err();
    assert!(matches!(err, PaverError::BadEps { dim: 1, .. }));
}

/// Empties every box narrower than `below` in dimension 0 and leaves wider ones alone: a
/// paving under it keeps nothing, however long it runs.
struct DiscardSmall {
    below: f64,
    calls: usize,
}

impl Contractor for DiscardSmall {
    fn contract(&mut self, x: &mut IntervalBox) {
        self.calls += 1;
        if x[0].wid() < self.below {
            x.set_empty();
        }
    }
}

#[test]
fn budget_counts_processed_boxes_so_a_discarding_paving_stops() {
    // 2^50 leaves, all discarded: with a budget on kept boxes this never ended.
    let x0 = IntervalBox::new(&[Interval::new(-1e6, 1e6), Interval::new(-1e6, 1e6)]);
    let mut c = DiscardSmall {
        below: 1e-3,
        calls: 0,
    };
    let paver = Paver::new(Eps::uniform(1e-4, 2)).max_boxes(10_000);
    assert_eq!(paver.budget(), 10_000);
    let sp = paver.pave(&x0, &mut c).unwrap();
    assert!(sp.budget_stopped());
    assert_eq!(c.calls, 10_000, "exactly the budget was processed");
    assert!(
        paver
            .pave_par(&x0, &ring(1.0, 1.1))
            .unwrap()
            .budget_stopped()
    );
    // A budget of exactly what a paving processes is enough; one less is not.
    let sp = pave(&square(2.0), &mut ring(1.0, 1.1), &Eps::uniform(0.05, 2)).unwrap();
    let n = sp.stats.contractions;
    let eps = Eps::uniform(0.05, 2);
    let exact = Paver::new(eps.clone()).max_boxes(n);
    assert_eq!(exact.pave(&square(2.0), &mut ring(1.0, 1.1)).unwrap(), sp);
    assert_eq!(exact.pave_par(&square(2.0), &ring(1.0, 1.1)).unwrap(), sp);
    let short = Paver::new(eps).max_boxes(n - 1);
    assert!(
        short
            .pave(&square(2.0), &mut ring(1.0, 1.1))
            .unwrap()
            .budget_stopped()
    );
    assert!(
        short
            .pave_par(&square(2.0), &ring(1.0, 1.1))
            .unwrap()
            .budget_stopped()
    );
}

#[test]
fn eps_below_the_floating_point_floor_is_an_error_naming_it() {
    // [0, 4]: the ulp of 4 is 8.9e-16, so 1e-16 cannot be reached (it used to loop forever,
    // keeping a degenerate half at each cut).
    let err = pave(&square(4.0), &mut ring(1.0, 1.1), &Eps::uniform(1e-16, 2)).unwrap_err();
    let PaverError::EpsBelowFloor {
        dim,
        eps,
        floor,
        magnitude,
    } = err.clone()
    else {
        panic!("{err}")
    };
    assert!(dim < 2);
    assert_eq!(eps, 1e-16);
    assert!(floor > eps && floor == eps_floor(Interval::new(-magnitude, magnitude)));
    assert!((0.9..=4.0).contains(&magnitude), "{magnitude}");
    let msg = err.to_string();
    assert!(msg.contains("1.000e-16") && msg.contains("floor"), "{msg}");
    // An unbounded box has no floor to reach.
    let (x, y) = (Expr::var(0), Expr::var(1));
    let mut half_plane = CtcHc4::new(&[(&x + &y, Interval::new(0.0, f64::INFINITY))], 2);
    let err = pave(
        &IntervalBox::entire(2),
        &mut half_plane,
        &Eps::uniform(1.0, 2),
    )
    .unwrap_err();
    assert!(
        matches!(err, PaverError::EpsBelowFloor { floor, .. } if floor == f64::INFINITY),
        "{err}"
    );
}

#[test]
fn eps_at_the_floor_is_reached() {
    // A box 64 ulps wide at 1, paved down to the floor (4 ulps): 16 boxes of 4 ulps (32 if
    // the width, rounded upward, is seen as a hair above 4), covering the box.
    let (lo, mut hi) = (1.0f64, 1.0f64);
    for _ in 0..64 {
        hi = hi.next_up();
    }
    let x0 = IntervalBox::new(&[Interval::new(lo, hi)]);
    let floor = eps_floor(x0[0]);
    assert_eq!(floor, 4.0 * f64::EPSILON);
    let mut c = CtcHc4::new(&[(Expr::var(0), Interval::new(0.0, 2.0))], 1);
    let sp = pave(&x0, &mut c, &Eps::uniform(floor, 1)).unwrap();
    assert!([16, 32].contains(&sp.len()), "{}", sp.len());
    assert!(sp.boxes().iter().all(|b| b[0].wid() <= floor));
    assert_eq!(sp.hull()[0], x0[0]);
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
