//! Fault-tolerant cooperation on Codac's four-drone `coop_scenario.json` at eps 0.05: a
//! neighbour with a wrong box, a drone with a shifted image, `auto`, the default unchanged,
//! and the actors equal to the synchronous fixed point.

use setloc_coop::*;
use setloc_ctc::Subpaving;
use setloc_interval::{Interval, IntervalBox};
use setloc_model::csp::SolveOptions;
use setloc_model::{DomainStatus, Scenario};
use std::sync::Arc;
use std::time::Duration;

mod common;
use common::truth_inside;

fn scenario() -> Scenario {
    (*common::codac()).clone()
}

fn opts(faulty: FaultyNeighbours, method: Refinement) -> CoopOptions {
    CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        method,
        max_faulty_neighbours: faulty,
        ..Default::default()
    }
}

/// The drones after their own solves, not yet cooperating, with drone `faulty`'s domain
/// shifted by `dx` m in x: it then sends a box that misses its true position by about `dx`.
fn own_with_wrong_box(
    scn: &Arc<Scenario>,
    o: &CoopOptions,
    faulty: usize,
    dx: f64,
) -> Vec<Estimator> {
    let mut fleet = common::own_solves(scn, o);
    let d = &mut fleet[faulty].domain;
    let shifted: Vec<IntervalBox> = d
        .paving
        .iter()
        .map(|b| {
            let mut b = b.clone();
            b[0] = Interval::new(b[0].inf() + dx, b[0].sup() + dx);
            b
        })
        .collect();
    d.paving = Subpaving::from_boxes(d.paving.hull().len(), shifted, Default::default());
    fleet
}

/// Own solves, drone `faulty` shifted, then the synchronous cooperation.
fn cooperate_with_wrong_box(
    o: &CoopOptions,
    faulty: usize,
    dx: f64,
) -> (Arc<Scenario>, Vec<Estimator>) {
    let scn = Arc::new(scenario());
    let mut fleet = own_with_wrong_box(&scn, o, faulty, dx);
    assert!(
        !truth_inside(&fleet[faulty], &scn, faulty),
        "the shifted box must miss the truth"
    );
    cooperate(&mut fleet, o.max_rounds).unwrap();
    (scn, fleet)
}

fn report(what: &str, scn: &Scenario, fleet: &[Estimator]) {
    for (k, e) in fleet.iter().enumerate() {
        let h = e.domain.hull3();
        eprintln!(
            "{what}: drone {k} {:?} truth {} hull {:.3} x {:.3} suspects {:?} own {} q {}",
            e.domain.status,
            truth_inside(e, scn, k),
            h[0].wid(),
            h[1].wid(),
            e.suspected_neighbours(),
            e.suspects_own_tracker(),
            e.faulty_neighbours_tolerated()
        );
    }
}

/// Drone 2 broadcasts a box 1 m off. Without protection a healthy neighbour loses its truth
/// (the vulnerability); tolerating one wrong neighbour, none does, and drone 2's neighbours
/// report it.
#[test]
fn a_wrong_neighbour_box_is_tolerated_and_reported() {
    for method in [Refinement::Contract, Refinement::Repave] {
        let (scn, plain) =
            cooperate_with_wrong_box(&opts(FaultyNeighbours::Fixed(0), method), 2, 1.0);
        report(&format!("{method:?} q=0"), &scn, &plain);
        let lost: Vec<usize> = [0, 1, 3]
            .into_iter()
            .filter(|&k| !truth_inside(&plain[k], &scn, k))
            .collect();
        assert!(
            !lost.is_empty(),
            "{method:?}: with q = 0 some healthy drone should lose its truth"
        );

        let (scn, robust) =
            cooperate_with_wrong_box(&opts(FaultyNeighbours::Fixed(1), method), 2, 1.0);
        report(&format!("{method:?} q=1"), &scn, &robust);
        for k in [0, 1, 3] {
            assert!(
                truth_inside(&robust[k], &scn, k),
                "{method:?}: healthy drone {k} lost its truth with q = 1"
            );
            assert_eq!(robust[k].faulty_neighbours_tolerated(), 1);
            assert!(!robust[k].suspects_own_tracker(), "{method:?}: drone {k}");
        }
        let reporters: Vec<usize> = [0, 1, 3]
            .into_iter()
            .filter(|&k| robust[k].suspected_neighbours().contains(&2))
            .collect();
        assert!(
            !reporters.is_empty(),
            "{method:?}: no neighbour reported drone 2"
        );
        // No false alarm: only drone 2 is ever suspected by a healthy drone.
        for k in [0, 1, 3] {
            assert!(
                robust[k].suspected_neighbours().iter().all(|&id| id == 2),
                "{method:?}: drone {k} suspects {:?}",
                robust[k].suspected_neighbours()
            );
        }
    }
}

/// The scenario with every pixel of drone `k` shifted by `(du, dv)` px (a tracker off target).
fn with_shifted_image(k: usize, du: f64, dv: f64) -> Arc<Scenario> {
    let mut scn = scenario();
    for p in &mut scn.drones[k].image {
        p.u = Interval::new(p.u.inf() + du, p.u.sup() + du);
        p.v = Interval::new(p.v.inf() + dv, p.v.sup() + dv);
    }
    Arc::new(scn)
}

/// 30 px, down and to the right.
const DIAGONAL_30: f64 = 30.0 / std::f64::consts::SQRT_2;

/// Drone 2's image shifted 30 px: its own domain is wrong but not empty (status `ok`). Without
/// protection its wrong box takes the truth from a healthy neighbour. Tolerating one wrong
/// neighbour, its two precise neighbours (0 and 1) refute its image: it suspects its own
/// tracker, falls back to base distance plus neighbours and ends with its truth; the healthy
/// drones keep theirs.
#[test]
fn a_shifted_own_image_is_suspected_and_replaced_by_the_fallback() {
    let scn = with_shifted_image(2, DIAGONAL_30, -DIAGONAL_30);
    let o = opts(FaultyNeighbours::Fixed(1), Refinement::Contract);
    let own = common::own_solves(&scn, &o);
    assert_eq!(own[2].domain.status, DomainStatus::Ok);
    assert!(
        !truth_inside(&own[2], &scn, 2),
        "the shifted image must give a wrong domain"
    );

    let plain = solve_epoch(
        &scn,
        &opts(FaultyNeighbours::Fixed(0), Refinement::Contract),
    )
    .unwrap();
    report("shifted image, q=0", &scn, &plain.drones);
    assert!(
        [0, 1, 3]
            .into_iter()
            .any(|k| !truth_inside(&plain.drones[k], &scn, k)),
        "with q = 0 the wrong image should cost a healthy drone its truth"
    );

    for method in [Refinement::Contract, Refinement::Repave] {
        let r = solve_epoch(&scn, &opts(FaultyNeighbours::Fixed(1), method)).unwrap();
        report(&format!("shifted image, {method:?} q=1"), &scn, &r.drones);
        let e = &r.drones[2];
        assert!(e.suspects_own_tracker(), "{method:?}");
        assert_eq!(e.domain.status, DomainStatus::BaseOnly, "{method:?}");
        assert!(
            truth_inside(e, &scn, 2),
            "{method:?}: drone 2 after the fallback"
        );
        // The suspicions judged against the refuted image were dropped with it.
        assert!(e.suspected_neighbours().is_empty(), "{method:?}");
        for k in [0, 1, 3] {
            assert!(truth_inside(&r.drones[k], &scn, k), "{method:?}: drone {k}");
            assert!(!r.drones[k].suspects_own_tracker(), "{method:?}: drone {k}");
        }
        let file = r.to_result(0.05);
        assert!(file.drones[2].suspects_own_tracker);
        assert_eq!(file.drones[2].status, DomainStatus::BaseOnly);
    }
}

/// A shift the neighbours cannot refute: 30 px along u leaves drone 2 a wrong domain that is
/// still consistent with all three neighbours, so nothing is detected — but with one wrong
/// neighbour tolerated, the healthy drones keep their truth all the same.
#[test]
fn an_unrefutable_shift_is_not_detected_but_does_no_harm() {
    let scn = with_shifted_image(2, 30.0, 0.0);
    let r = solve_epoch(
        &scn,
        &opts(FaultyNeighbours::Fixed(1), Refinement::Contract),
    )
    .unwrap();
    report("u + 30 px, q=1", &scn, &r.drones);
    assert!(!truth_inside(&r.drones[2], &scn, 2));
    assert!(!r.drones[2].suspects_own_tracker());
    for k in [0, 1, 3] {
        assert!(truth_inside(&r.drones[k], &scn, k), "drone {k}");
    }
}

/// `Auto` reports the q it needed: 0 everywhere on consistent data, 1 for the drone whose
/// domain the wrong box of drone 2 would empty (it also reports drone 2).
#[test]
fn auto_reports_the_q_it_used() {
    let scn = Arc::new(scenario());
    let r = solve_epoch(&scn, &opts(FaultyNeighbours::Auto, Refinement::Contract)).unwrap();
    report("clean, auto", &scn, &r.drones);
    for (k, e) in r.drones.iter().enumerate() {
        assert_eq!(e.faulty_neighbours_tolerated(), 0, "drone {k}");
        assert!(e.suspected_neighbours().is_empty() && !e.suspects_own_tracker());
        assert!(truth_inside(e, &scn, k), "drone {k}");
    }
    let file = r.to_result(0.05);
    assert!(
        file.drones
            .iter()
            .all(|d| d.faulty_neighbours_tolerated == Some(0))
    );

    // Drone 2 broadcasts a box 1 m off while its own domain is right: it never retracts it,
    // and drone 0 needs q = 1 to the end.
    let o = opts(FaultyNeighbours::Auto, Refinement::Contract);
    let mut fleet = own_with_wrong_box(&scn, &o, 2, 0.0);
    fleet[2].set_broadcast_offset(Some([1.0, 0.0]));
    cooperate(&mut fleet, o.max_rounds).unwrap();
    report("wrong broadcast, auto", &scn, &fleet);
    assert_eq!(fleet[0].faulty_neighbours_tolerated(), 1);
    assert_eq!(fleet[0].suspected_neighbours(), &[2]);
    assert!(truth_inside(&fleet[0], &scn, 0));

    // Drone 2's own domain is 1 m off: refuted by its neighbours, it suspects its tracker and
    // falls back, which retracts its box; drone 0 starts again from its own domain with the
    // true box and ends needing no tolerance (the q of its final domain), still reporting 2.
    let (scn, fleet) = cooperate_with_wrong_box(&o, 2, 1.0);
    report("wrong box, auto", &scn, &fleet);
    assert!(fleet[2].suspects_own_tracker());
    assert!(fleet[0].restarts() >= 1);
    assert_eq!(fleet[0].faulty_neighbours_tolerated(), 0);
    assert_eq!(fleet[0].suspected_neighbours(), &[2]);
    assert!(truth_inside(&fleet[0], &scn, 0));
}

/// The default is the paper's method: the same boxes as `Fixed(0)` spelled out, nothing
/// suspected, and none of the fault-tolerance fields in the result file.
#[test]
fn the_default_is_the_plain_method() {
    assert_eq!(
        CoopOptions::default().max_faulty_neighbours,
        FaultyNeighbours::Fixed(0)
    );
    let scn = Arc::new(scenario());
    let base = opts(FaultyNeighbours::Fixed(0), Refinement::Contract);
    let default = CoopOptions {
        max_faulty_neighbours: Default::default(),
        ..base.clone()
    };
    let a = solve_epoch(&scn, &default).unwrap();
    let b = solve_epoch(&scn, &base).unwrap();
    for (x, y) in a.drones.iter().zip(&b.drones) {
        assert_eq!(x.domain.paving.boxes(), y.domain.paving.boxes());
        assert!(x.suspected_neighbours().is_empty() && !x.suspects_own_tracker());
    }
    let json = a.to_result(0.05).to_json().unwrap();
    for key in [
        "suspected_neighbours",
        "suspects_own_tracker",
        "faulty_neighbours_tolerated",
    ] {
        assert!(!json.contains(key), "{key} written by the plain method");
    }
}

/// The actors reach the same fault-tolerant fixed point as `cooperate`: same boxes, same
/// suspicions, same q, with a lossy network.
#[test]
fn actors_reproduce_the_fault_tolerant_fixed_point() {
    let lossy = Faults {
        loss: 0.3,
        duplicate: 0.3,
        delay: 0.3,
        seed: 5,
    };
    for faulty in [FaultyNeighbours::Fixed(1), FaultyNeighbours::Auto] {
        let o = opts(faulty, Refinement::Contract);
        let (_, sync) = cooperate_with_wrong_box(&o, 2, 1.0);
        let scn = Arc::new(scenario());
        let mut fleet = own_with_wrong_box(&scn, &o, 2, 1.0);
        let ids: Vec<u32> = fleet.iter().map(|e| e.id()).collect();
        let nbrs: Vec<Vec<u32>> = fleet
            .iter()
            .map(|e| e.neighbours().iter().map(|n| n.id).collect())
            .collect();
        let bus = ChannelBus::fleet(&ids, &nbrs, lossy);
        run_actors(
            &mut fleet,
            bus,
            o.max_rounds,
            ids.len() as u32,
            Duration::from_secs(30),
        )
        .unwrap();
        for (a, s) in fleet.iter().zip(&sync) {
            assert_eq!(
                a.domain.paving.boxes(),
                s.domain.paving.boxes(),
                "{faulty:?}: drone {}",
                a.id()
            );
            assert_eq!(a.domain.status, s.domain.status);
            assert_eq!(a.suspected_neighbours(), s.suspected_neighbours());
            assert_eq!(a.suspects_own_tracker(), s.suspects_own_tracker());
            assert_eq!(
                a.faulty_neighbours_tolerated(),
                s.faulty_neighbours_tolerated()
            );
        }
        assert!(sync[0].suspected_neighbours().contains(&2), "{faulty:?}");
    }
}

/// Drones 1 and 2 broadcast boxes 3 m off in opposite directions: two wrong neighbours of
/// three for drones 0 and 3, more than the one tolerated, so nothing is promised for them —
/// and indeed they lose their truth (the two lies outvote the image, which is suspected). But
/// no domain ends empty, where the plain method empties all four: a refinement that leaves no
/// pose drops the neighbours' boxes and keeps the domain it had (reported), and drones 1 and 2,
/// whose own domains are right and who meet one wrong box each, keep their truth.
#[test]
fn more_wrong_neighbours_than_tolerated_empty_no_domain() {
    let scn = Arc::new(scenario());
    let run = |faulty| {
        let o = opts(faulty, Refinement::Contract);
        let mut fleet = common::own_solves(&scn, &o);
        fleet[1].set_broadcast_offset(Some([3.0, 0.0]));
        fleet[2].set_broadcast_offset(Some([-3.0, 0.0]));
        cooperate(&mut fleet, o.max_rounds).unwrap();
        report(&format!("two wrong boxes, {faulty}"), &scn, &fleet);
        for e in &fleet {
            eprintln!("  drone {}: rejected {}", e.id(), e.rejected_neighbours());
        }
        fleet
    };
    let plain = run(FaultyNeighbours::Fixed(0));
    assert!(plain.iter().all(|e| e.domain.paving.is_empty()));
    assert!(plain.iter().all(|e| !e.rejected_neighbours()));
    let robust = run(FaultyNeighbours::Fixed(1));
    for (k, e) in robust.iter().enumerate() {
        assert!(!e.domain.paving.is_empty(), "drone {k} empty");
    }
    for k in [1, 2] {
        assert!(
            truth_inside(&robust[k], &scn, k),
            "drone {k} lost its truth"
        );
    }
    assert!(
        robust.iter().any(|e| e.rejected_neighbours()),
        "no refinement was left without a pose"
    );
    // The result file says which drones dropped a round's boxes.
    let flags: Vec<bool> = robust.iter().map(Estimator::rejected_neighbours).collect();
    let file = EpochResult {
        drones: robust,
        outcome: FleetOutcome::default(),
        own_ms: 0.0,
        coop_ms: 0.0,
    }
    .to_result(0.05);
    let written: Vec<bool> = file.drones.iter().map(|d| d.rejected_neighbours).collect();
    assert_eq!(written, flags);
    let json = file.to_json().unwrap();
    assert_eq!(
        json.matches("\"rejected_neighbours\": true").count(),
        flags.iter().filter(|f| **f).count(),
        "{json}"
    );
}

/// Every neighbour of drone 0 sends a box 50 m off, each in its own direction: no two of them
/// can hold together, so no pose survives with one tolerated, even after the base-only
/// fallback. The refinement must then leave the domain exactly as it was (no wrong box
/// narrows it) and keep its status and the own tracker's standing, whichever the method.
#[test]
fn a_refinement_leaving_no_pose_leaves_the_domain_untouched() {
    let scn = Arc::new(scenario());
    for method in [Refinement::Contract, Refinement::Repave] {
        let o = opts(FaultyNeighbours::Fixed(1), method);
        let mut fleet = common::own_solves(&scn, &o);
        let shifts = [[50.0, 0.0], [-50.0, 0.0], [0.0, 50.0], [0.0, -50.0]];
        let lies: Vec<(u32, [Interval; 3])> = fleet[0]
            .neighbours()
            .iter()
            .zip(shifts.iter().cycle())
            .map(|(n, &[dx, dy])| {
                let e = fleet.iter().find(|e| e.id() == n.id).unwrap();
                (n.id, Estimator::offset_box(e.position(), Some([dx, dy])))
            })
            .collect();
        assert!(lies.len() >= 2, "drone 0 has {} neighbours", lies.len());
        let before = fleet[0].domain.clone();
        fleet[0].refine(&lies).unwrap();
        let e = &fleet[0];
        assert!(e.rejected_neighbours(), "{method:?}: the lies were used");
        assert_eq!(e.domain.status, before.status, "{method:?}");
        assert_eq!(
            e.domain.paving.boxes(),
            before.paving.boxes(),
            "{method:?}: the domain changed"
        );
        assert!(!e.suspects_own_tracker(), "{method:?}");
        assert!(e.suspected_neighbours().is_empty(), "{method:?}");
        assert!(truth_inside(e, &scn, 0), "{method:?}");
    }
}

/// Two neighbours first send boxes 0.6 m off, then their true boxes (as a drone does when it
/// suspects its own tracker and falls back): the drone that contracted with the wrong ones
/// starts again from its own domain, and ends where a drone that only heard the true boxes
/// ends. Boxes inside the ones sent before do not restart it.
#[test]
fn a_retracted_box_restarts_the_cooperation_from_the_own_domain() {
    let scn = Arc::new(scenario());
    let o = opts(FaultyNeighbours::Fixed(1), Refinement::Contract);
    let own = common::own_solves(&scn, &o);
    let shift =
        |b: [Interval; 3], dx: f64| [Interval::new(b[0].inf() + dx, b[0].sup() + dx), b[1], b[2]];
    let right: Vec<(u32, [Interval; 3])> =
        own[1..].iter().map(|e| (e.id(), e.broadcast())).collect();
    let wrong: Vec<(u32, [Interval; 3])> = right
        .iter()
        .enumerate()
        .map(|(k, &(id, b))| (id, if k < 2 { shift(b, 0.6) } else { b }))
        .collect();
    let mut fresh = own[0].clone();
    fresh.refine(&right).unwrap();
    assert!(truth_inside(&fresh, &scn, 0));
    let mut misled = own[0].clone();
    misled.refine(&wrong).unwrap();
    assert!(
        !truth_inside(&misled, &scn, 0),
        "two wrong boxes of three should mislead drone 0 at q = 1"
    );
    assert_eq!(misled.restarts(), 0);
    misled.refine(&right).unwrap();
    assert_eq!(misled.restarts(), 1);
    assert!(
        truth_inside(&misled, &scn, 0),
        "the restart kept the damage"
    );
    assert_eq!(misled.position(), fresh.position());
    // The same boxes again (inside the last ones): no restart, and nothing to undo.
    misled.refine(&right).unwrap();
    assert_eq!(misled.restarts(), 1);
    // The paper's method never restarts (its boxes only shrink).
    let mut plain = own[0]
        .clone()
        .with_faulty_neighbours(FaultyNeighbours::Fixed(0));
    plain.refine(&wrong).unwrap();
    plain.refine(&right).unwrap();
    assert_eq!(plain.restarts(), 0);
}

/// Two of drone 0's three neighbours send boxes 2 m off in x, which refute its (right) image
/// domain at q = 1: it suspects its own tracker, and the base-distance fallback contracted
/// with the two wrong boxes misses its truth. The image domain kept beside the fallback holds
/// it: the last boxes of the paving are the own domain's, untouched; the drone's box still
/// holds its truth, so it sends none without it. When the true boxes come, the restart drops
/// the kept image with the fallback.
#[test]
fn a_refuted_image_is_kept_beside_the_fallback() {
    let scn = Arc::new(scenario());
    let o = opts(FaultyNeighbours::Fixed(1), Refinement::Contract);
    let own = common::own_solves(&scn, &o);
    assert_eq!(own[0].domain.status, DomainStatus::Ok);
    assert!(truth_inside(&own[0], &scn, 0));
    let shift = |b: [Interval; 3]| {
        [
            Interval::new(b[0].inf() + 2.0, b[0].sup() + 2.0),
            b[1],
            b[2],
        ]
    };
    let right: Vec<(u32, [Interval; 3])> =
        own[1..].iter().map(|e| (e.id(), e.broadcast())).collect();
    let wrong: Vec<(u32, [Interval; 3])> = right
        .iter()
        .enumerate()
        .map(|(k, &(id, b))| (id, if k < 2 { shift(b) } else { b }))
        .collect();
    let mut e = own[0].clone();
    assert!(!e.keeps_own_image());
    e.refine(&wrong).unwrap();
    assert!(e.suspects_own_tracker() && e.keeps_own_image());
    assert_eq!(e.domain.status, DomainStatus::BaseOnly);
    let boxes = e.domain.paving.boxes();
    let (fallback, image) = boxes.split_at(boxes.len() - e.own_image_boxes());
    let t = scn.drones[0].true_pose.unwrap();
    let holds = |b: &IntervalBox| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw);
    assert!(
        !fallback.is_empty() && !fallback.iter().any(holds),
        "the fallback should be misled by the two wrong boxes"
    );
    assert_eq!(
        image,
        own[0].domain.paving.boxes(),
        "the image domain kept, untouched"
    );
    assert!(truth_inside(&e, &scn, 0));
    let [x, y, _] = e.position();
    assert!(
        x.contains(t.x) && y.contains(t.y),
        "the box sent holds the truth"
    );
    // The wrong boxes again: the image stays apart, never contracted by them.
    e.refine(&wrong).unwrap();
    let boxes = e.domain.paving.boxes();
    assert_eq!(
        &boxes[boxes.len() - e.own_image_boxes()..],
        own[0].domain.paving.boxes()
    );
    // The true boxes: a retraction, so a restart from the own domain, the image no longer apart.
    let mut fresh = own[0].clone();
    fresh.refine(&right).unwrap();
    e.refine(&right).unwrap();
    assert_eq!(e.restarts(), 1);
    assert!(!e.keeps_own_image() && !e.suspects_own_tracker());
    assert_eq!(e.position(), fresh.position());
}
