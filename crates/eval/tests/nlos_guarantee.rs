//! The guarantee with too-long (NLOS) ranges tolerated (`--max-nlos-ranges`) on Codac's
//! four-drone scenario at eps 0.05: drone 0's ranges to drones 2 and 3 moved off their truth,
//! too long or too short. A too-long range from a trusted sender counts in `L` (tolerated by
//! `t + n`), a too-short one in `W` (tolerated by `t` only): the recursive and the local
//! guarantee must both tell them apart, and a guaranteed drone must keep its truth.

use setloc_coop::{CoopOptions, Estimator, FaultyNeighbours, NlosRanges, cooperate, estimators};
use setloc_eval::guarantee::local_guarantee;
use setloc_eval::{Detections, OwnFacts, fleet_detections, fleet_guarantee};
use setloc_interval::Interval;
use setloc_model::Scenario;
use setloc_model::csp::{SolveOptions, solve_drone};
use std::sync::Arc;

/// The scenario with drone 0's ranges to drones 2 and 3 at `bias` m from their truth.
fn biased(bias: f64) -> Arc<Scenario> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    let mut scn = Scenario::from_path(&p).unwrap_or_else(|e| panic!("{e}"));
    for m in scn.inter_dist.iter_mut() {
        if m.i == 0 && (m.j == 2 || m.j == 3) {
            let d = m.truth.unwrap() + bias;
            m.d = Interval::new(d, d + 0.1);
        }
    }
    Arc::new(scn)
}

fn opts(t: usize, n: usize) -> CoopOptions {
    CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        max_faulty_neighbours: FaultyNeighbours::Fixed(t),
        max_nlos_ranges: NlosRanges::Fixed(n),
        ..Default::default()
    }
}

/// Own solves (each holds its truth), cooperation; the fleet, its recursive guarantee and its
/// detections.
fn run(scn: &Arc<Scenario>, o: &CoopOptions) -> (Vec<Estimator>, Vec<bool>, Vec<Detections>) {
    let own: Vec<_> = scn
        .drones
        .iter()
        .map(|d| solve_drone(scn, d, &o.solve, &[]).unwrap())
        .collect();
    let facts: Vec<OwnFacts> = (0..4)
        .map(|i| OwnFacts::of(&own[i], scn.drones[i].true_pose.as_ref(), None, Some(true)))
        .collect();
    assert!(facts.iter().all(|f| f.own_misses == Some(false)));
    let mut fleet = estimators(scn, own, o);
    let guaranteed = fleet_guarantee(
        scn,
        &fleet,
        o.max_faulty_neighbours,
        o.max_nlos_ranges,
        &[Some(true); 4],
        &[false; 4],
    );
    cooperate(&mut fleet, o.max_rounds).unwrap();
    let det = fleet_detections(scn, &fleet, &facts);
    let guaranteed = guaranteed.into_iter().map(|g| g.unwrap()).collect();
    (fleet, guaranteed, det)
}

fn truth_inside(e: &Estimator, scn: &Scenario, k: usize) -> bool {
    let t = scn.drones[k].true_pose.unwrap();
    e.domain
        .boxes3()
        .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw))
}

/// Guaranteed drones keep their truth; the local guarantee promises nothing more.
fn check(scn: &Scenario, o: &CoopOptions, fleet: &[Estimator], g: &[bool], det: &[Detections]) {
    for (k, e) in fleet.iter().enumerate() {
        let local = local_guarantee(
            Some(true),
            &det[k],
            o.max_faulty_neighbours,
            o.max_nlos_ranges,
            e.neighbours().len(),
        )
        .unwrap();
        eprintln!(
            "drone {k}: guaranteed {} local {local} truth {} {:?}",
            g[k],
            truth_inside(e, scn, k),
            det[k]
        );
        if g[k] || local {
            assert!(truth_inside(e, scn, k), "drone {k} guaranteed, truth lost");
        }
    }
}

#[test]
fn too_long_ranges_are_tolerated_by_n_too_short_ones_by_t_only() {
    let long = biased(0.4);
    // t = 1, n = 0: drone 0 meets two wrong constraints, more than tolerated.
    let o = opts(1, 0);
    let (fleet, g, det) = run(&long, &o);
    check(&long, &o, &fleet, &g, &det);
    assert!(!g[0]);
    // t = 1, n = 1: the two long ranges come from trusted senders (L = 2 <= t + n): guaranteed,
    // and the detections count both as too long.
    let o = opts(1, 1);
    let (fleet, g, det) = run(&long, &o);
    check(&long, &o, &fleet, &g, &det);
    assert_eq!(g, [true; 4]);
    assert_eq!(det[0].too_long, Some(2));
    assert_eq!(det[0].true_alarms.unwrap() + det[0].missed.unwrap(), 2);
    // Too short: W = 2 > t = 1 whatever n; t = 2 covers them.
    let short = biased(-0.5);
    let o = opts(1, 2);
    let (fleet, g, det) = run(&short, &o);
    check(&short, &o, &fleet, &g, &det);
    assert!(!g[0]);
    assert_eq!(det[0].too_long, Some(0));
    let o = opts(2, 0);
    let (fleet, g, det) = run(&short, &o);
    check(&short, &o, &fleet, &g, &det);
    assert!(g[0]);
}

#[test]
fn the_local_guarantee_counts_too_long_ranges_against_t_plus_n() {
    let det = |wrong: usize, long: usize| Detections {
        true_alarms: Some(wrong),
        false_alarms: Some(0),
        missed: Some(0),
        unclear: Some(0),
        too_long: Some(long),
        ..Default::default()
    };
    let (t1, n1) = (FaultyNeighbours::Fixed(1), NlosRanges::Fixed(1));
    let g = |d: &Detections, n: NlosRanges| local_guarantee(Some(true), d, t1, n, 3).unwrap();
    assert!(g(&det(2, 2), n1) && g(&det(2, 1), n1)); // W = 0 or 1 <= 1, W + L = 2 <= 2
    assert!(!g(&det(2, 0), n1)); // W = 2 > 1
    assert!(!g(&det(3, 3), n1)); // W + L = 3 > 2
    assert!(!g(&det(2, 2), NlosRanges::Fixed(0)));
    assert!(g(&det(3, 2), NlosRanges::Percent(67))); // n = 2 of 3 neighbours
    assert_eq!(
        local_guarantee(Some(false), &det(0, 0), t1, n1, 3),
        Some(false)
    );
}
