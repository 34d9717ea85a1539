//! The guarantee when cooperating, at any width: Codac's four-drone scenario with every
//! measurement widened at random (from a hair to beyond the whole circle for the attitude, and
//! unbounded), own solves then cooperation. Widening keeps each true value inside its interval,
//! so every drone's final domain must hold its truth (or the solve hits its box budget, which
//! claims nothing), with plain or fault-tolerant cooperation. `SETLOC_WIDE_CASES` sets the
//! number of cases (default 150).

use proptest::prelude::*;
use setloc_coop::*;
use setloc_interval::Interval;
use setloc_model::Scenario;
use setloc_model::csp::SolveOptions;
use std::sync::Arc;

fn scenario() -> Scenario {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    Scenario::from_path(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// `x` widened by `by` on each side (`by` infinite: the whole line).
fn widen(x: Interval, by: f64) -> Interval {
    if by.is_infinite() {
        Interval::ENTIRE
    } else {
        Interval::new(x.inf() - by, x.sup() + by)
    }
}

/// A widening of class `c ∈ 0..6`: none, a hair, nominal, wide, huge (for angles π..5 rad each
/// side, so widths of 2π and more), unbounded.
fn amount(c: u8, s: f64, nominal: f64, angle: bool) -> f64 {
    match c {
        0 => 0.0,
        1 => 1e-9,
        2 => nominal * (0.5 + s),
        3 => nominal * 10f64.powf(1.0 + 2.0 * s),
        4 if angle => std::f64::consts::PI + s * (5.0 - std::f64::consts::PI),
        4 => nominal * 10f64.powf(3.0 + 3.0 * s),
        _ => f64::INFINITY,
    }
}

#[test]
fn cooperation_keeps_the_truth_at_any_width() {
    let base = scenario();
    let mut runner = setloc_testkit::seeded_runner(150);
    let counts = std::cell::RefCell::new((0usize, 0usize, 0usize, 0f64));
    // Per drone: classes and fractions for z, roll, pitch, base distance, pixels; per
    // inter-distance one class.
    // Classes weighted towards the claims a solve can make within its budget (unbounded and huge
    // intervals on all four drones at once leave little to pave finely).
    let class = || prop::sample::select(vec![0u8, 0, 1, 2, 2, 2, 3, 3, 4, 5]);
    let per_drone = (
        prop::array::uniform5(class()),
        prop::array::uniform5(0.0f64..=1.0),
    );
    let strategy = (
        prop::collection::vec(per_drone, 4),
        prop::collection::vec((class(), 0.0f64..=1.0), 6),
        prop::sample::select(vec![0.05, 0.2, 0.5]),
        any::<bool>(),
        // Plain cooperation, or tolerating wrong neighbours (there are none: every range and
        // box holds, so the relaxed sets must hold the truth as well).
        prop::sample::select(vec![
            FaultyNeighbours::Fixed(0),
            FaultyNeighbours::Fixed(0),
            FaultyNeighbours::Fixed(1),
            FaultyNeighbours::Auto,
        ]),
    );
    runner
        .run(&strategy, |(drones, inter, eps, repave, faulty)| {
            let mut scn = base.clone();
            let mut widest = 0.0f64;
            for (d, (c, s)) in scn.drones.iter_mut().zip(&drones) {
                d.z = widen(d.z, amount(c[0], s[0], 0.01, false));
                d.roll = widen(d.roll, amount(c[1], s[1], 0.002, true));
                d.pitch = widen(d.pitch, amount(c[2], s[2], 0.002, true));
                for a in [d.roll.wid(), d.pitch.wid()] {
                    if a.is_finite() {
                        widest = widest.max(a);
                    }
                }
                for r in &mut d.base_ranges {
                    r.d = widen(r.d, amount(c[3], s[3], 0.05, false)) & Interval::POSITIVE;
                }
                for o in &mut d.image {
                    let by = amount(c[4], s[4], 0.5, false);
                    o.u = widen(o.u, by);
                    o.v = widen(o.v, by);
                }
            }
            for (k, &(c, s)) in scn.inter_dist.iter_mut().zip(&inter) {
                k.d = widen(k.d, amount(c, s, 0.05, false)) & Interval::POSITIVE;
            }
            let scn = Arc::new(scn);
            let opts = CoopOptions {
                solve: SolveOptions {
                    eps,
                    yaw_eps: eps,
                    max_boxes: 10_000,
                    ..Default::default()
                },
                method: if repave {
                    Refinement::Repave
                } else {
                    Refinement::Contract
                },
                max_faulty_neighbours: faulty,
                ..Default::default()
            };
            let mut n = counts.borrow_mut();
            n.0 += 1;
            let Ok(r) = solve_epoch(&scn, &opts) else {
                n.2 += 1;
                return Ok(());
            };
            for (k, e) in r.drones.iter().enumerate() {
                let t = scn.drones[k].true_pose.unwrap();
                let inside = e
                    .domain
                    .boxes3()
                    .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw));
                prop_assert!(
                    inside,
                    "drone {k} ({faulty:?}): truth outside ({:?}), hull {:?}",
                    e.domain.status,
                    e.domain.hull3()
                );
            }
            n.1 += 1;
            n.3 = n.3.max(widest);
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    let (drawn, claims, budget, widest) = counts.into_inner();
    eprintln!(
        "wide fleets: {drawn} cases, {claims} cooperative solves with the truth in all four \
         domains, {budget} hit the box budget; widest finite roll or pitch \
         interval in a claim: {widest:.2} rad"
    );
    assert!(claims * 3 >= drawn, "too few claims: {claims}/{drawn}");
}
