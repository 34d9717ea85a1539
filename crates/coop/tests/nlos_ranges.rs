//! Too-long (non-line-of-sight) ranges tolerated beyond the faulty neighbours
//! (`CoopOptions::max_nlos_ranges`) on Codac's four-drone `coop_scenario.json` at eps 0.05:
//! two of drone 0's three ranges made too long, one faulty neighbour tolerated.

use setloc_coop::*;
use setloc_interval::Interval;
use setloc_model::{DomainStatus, Scenario};
use std::sync::Arc;

mod common;
use common::truth_inside;

fn scenario() -> Scenario {
    (*common::codac()).clone()
}

fn opts(nlos: NlosRanges, method: Refinement) -> CoopOptions {
    CoopOptions {
        method,
        max_faulty_neighbours: FaultyNeighbours::Fixed(1),
        max_nlos_ranges: nlos,
        ..common::opts(true)
    }
}

/// The scenario with drone 0's ranges to drones 2 and 3 moved `bias` m above their truth
/// (too long by more than their 0.1 m width when `bias > 0`, too short when `bias < 0`).
fn biased(bias: f64) -> Scenario {
    let mut scn = scenario();
    for m in scn.inter_dist.iter_mut() {
        if m.i == 0 && (m.j == 2 || m.j == 3) {
            let d = m.truth.unwrap() + bias;
            m.d = Interval::new(d, d + 0.1);
        }
    }
    scn
}

/// Drone 0 after its own solve refines once with boxes of ±5 cm around its neighbours' true
/// positions (small against the biases, so that a biased range excludes the truth): the step
/// the tolerance decides, whatever the fleet would do next.
fn refine_drone_0(scn: &Arc<Scenario>, o: &CoopOptions) -> Estimator {
    let mut fleet = common::own_solves(scn, o);
    assert!(
        truth_inside(&fleet[0], scn, 0),
        "own domain misses the truth"
    );
    let boxes: Vec<(u32, [Interval; 3])> = scn.drones[1..]
        .iter()
        .map(|d| {
            let t = d.true_pose.unwrap();
            (
                d.id,
                [t.x, t.y, t.z].map(|v| Interval::new(v - 0.05, v + 0.05)),
            )
        })
        .collect();
    let mut e = fleet.swap_remove(0);
    e.refine(&boxes).unwrap();
    e
}

/// Two too-long ranges and one faulty neighbour tolerated: the whole constraints (n = 0) see
/// two wrong neighbours and lose drone 0's image domain (it suspects its own tracker, wrongly,
/// or keeps a domain without its truth); with one NLOS range tolerated the image domain keeps
/// the truth, with status ok, and both long ranges are reported.
#[test]
fn one_nlos_range_keeps_the_truth_that_none_loses() {
    let scn = Arc::new(biased(0.4));
    for method in [Refinement::Contract, Refinement::Repave] {
        let none = refine_drone_0(&scn, &opts(NlosRanges::Fixed(0), method));
        eprintln!(
            "{method:?} n=0: {:?} truth {} suspects {:?} own {} rejected {}",
            none.domain.status,
            truth_inside(&none, &scn, 0),
            none.suspected_neighbours(),
            none.suspects_own_tracker(),
            none.rejected_neighbours()
        );
        assert!(
            !truth_inside(&none, &scn, 0)
                || none.suspects_own_tracker()
                || none.rejected_neighbours(),
            "{method:?}: n = 0 should not use the image domain with the truth"
        );
        let one = refine_drone_0(&scn, &opts(NlosRanges::Fixed(1), method));
        assert!(
            truth_inside(&one, &scn, 0),
            "{method:?}: n = 1 lost the truth"
        );
        assert_eq!(one.domain.status, DomainStatus::Ok);
        assert!(!one.suspects_own_tracker() && !one.rejected_neighbours());
        assert_eq!(one.nlos_ranges_tolerated(), 1);
        assert_eq!(one.suspected_neighbours(), &[2, 3], "{method:?}");
    }
}

/// The same two ranges too short instead: a too-short range counts against the faulty
/// neighbours, so one NLOS range tolerated does not keep the image domain's truth either.
#[test]
fn too_short_ranges_are_not_nlos() {
    let scn = Arc::new(biased(-0.5));
    let one = refine_drone_0(&scn, &opts(NlosRanges::Fixed(1), Refinement::Contract));
    assert!(
        !truth_inside(&one, &scn, 0) || one.suspects_own_tracker() || one.rejected_neighbours(),
        "too-short ranges tolerated as NLOS"
    );
}

/// The default is the plain intersection; `Percent(0)` too, and `Fixed(0)` NLOS ranges with
/// one faulty neighbour gives the very fixed point of `--max-faulty-neighbours 1` alone.
#[test]
fn no_nlos_range_changes_nothing() {
    assert_eq!(CoopOptions::default().max_nlos_ranges, NlosRanges::Fixed(0));
    let scn = Arc::new(biased(0.4));
    let run = |n: NlosRanges| solve_epoch(&scn, &opts(n, Refinement::Contract)).unwrap();
    let (zero, pct) = (run(NlosRanges::Fixed(0)), run(NlosRanges::Percent(0)));
    for (a, b) in zero.drones.iter().zip(&pct.drones) {
        assert_eq!(a.domain.paving.boxes(), b.domain.paving.boxes());
        assert_eq!(a.suspected_neighbours(), b.suspected_neighbours());
    }
    let r = zero.to_result(0.05);
    assert!(r.drones.iter().all(|d| d.nlos_ranges_tolerated.is_none()));
    let one = run(NlosRanges::Fixed(1)).to_result(0.05);
    assert!(
        one.drones
            .iter()
            .all(|d| d.nlos_ranges_tolerated == Some(1))
    );
}

/// NLOS ranges without faulty neighbours (t = 0, n = 1) run the fault-tolerant refinement:
/// one too-long range is tolerated where the plain method loses the truth.
#[test]
fn nlos_ranges_alone_are_fault_tolerant() {
    let mut scn = scenario();
    for m in scn.inter_dist.iter_mut() {
        if m.i == 0 && m.j == 2 {
            let d = m.truth.unwrap() + 0.4;
            m.d = Interval::new(d, d + 0.1);
        }
    }
    let scn = Arc::new(scn);
    let o = |n| CoopOptions {
        max_faulty_neighbours: FaultyNeighbours::Fixed(0),
        ..opts(n, Refinement::Contract)
    };
    let plain = refine_drone_0(&scn, &o(NlosRanges::Fixed(0)));
    assert!(
        !truth_inside(&plain, &scn, 0),
        "the plain method kept the truth"
    );
    let nlos = refine_drone_0(&scn, &o(NlosRanges::Fixed(1)));
    assert!(truth_inside(&nlos, &scn, 0));
    assert_eq!(nlos.suspected_neighbours(), &[2]);
    assert_eq!(nlos.faulty_neighbours_tolerated(), 0);
}
