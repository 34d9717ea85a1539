//! The eager protocol (`ProtocolMode::Eager`, `EagerProtocol`) over the in-process bus with
//! 30 % loss, duplicates and reordering, on Codac's scenario and a simulated 16-drone epoch:
//! every drone keeps the truth, every final box lies inside its own-solve box, and the hulls
//! are close to `cooperate`'s; a neighbour that never speaks is reported and the others
//! finish.
//!
//! The bound. Eager refines with whatever boxes have arrived, in arrival order, so nothing
//! makes its fixed point `cooperate`'s bit for bit: the contractor passes and the tolerance (a
//! drone re-publishes only a move above `tol` = 1e-4 m) depend on the order. Measured over
//! seeds 1-8 of this test (`SETLOC_EAGER_MEASURE=1 cargo test --release -p setloc-coop --test
//! eager -- --nocapture`), the largest bound difference to `cooperate`'s hulls was 0 on both
//! scenarios (the contraction reaches the same fixed point). The test allows `BOUND` = 1e-3 m
//! (10 `tol`: a neighbour's last unpublished moves, below `tol` each, may be missing), while a
//! drone that missed a neighbour's box keeps a hull farther than that from `cooperate`'s on
//! these scenarios (checked: the own solves are more than 0.05 m away).

mod common;
use common::*;

use setloc_coop::*;
use setloc_model::Scenario;
use std::sync::Arc;
use std::time::Duration;

/// The largest bound difference allowed to `cooperate`'s hulls (m or rad; see the module doc).
const BOUND: f64 = 1e-3;

/// A simulated epoch without failure episodes (a shifted image leaves the truth outside the
/// own solve, and "keeps the truth" would test the data, not the protocol).
fn simulated(drones: usize) -> Arc<Scenario> {
    let ds = setloc_model::simulate(&setloc_model::SimConfig {
        drones,
        duration_s: 0.2,
        random_failures: setloc_model::RandomFailures {
            per_drone: 0,
            ..setloc_model::SimConfig::default().random_failures
        },
        ..Default::default()
    })
    .unwrap();
    Arc::new(ds.epochs[0].scenario.clone())
}

/// The largest bound difference between the hulls of `a` and `b` (x, y, yaw).
fn hull_distance(a: &Estimator, b: &Estimator) -> f64 {
    a.domain
        .hull3()
        .iter()
        .zip(b.domain.hull3())
        .map(|(p, q)| (p.inf() - q.inf()).abs().max((p.sup() - q.sup()).abs()))
        .fold(0.0, f64::max)
}

fn truth_inside(e: &Estimator, scn: &Scenario, k: usize) -> bool {
    let t = scn.drones[k].true_pose.unwrap();
    e.domain
        .boxes3()
        .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw))
}

fn eager() -> ProtocolConfig {
    ProtocolConfig {
        mode: ProtocolMode::Eager,
        ..Default::default()
    }
}

/// One eager epoch over a bus losing 30 % and duplicating and holding back 20 % of the
/// messages; the fleet and the reports.
fn run_eager(scn: &Arc<Scenario>, seed: u64) -> (Vec<Estimator>, Vec<ProtocolReport>) {
    let mut fleet = solve_epoch(scn, &opts(false)).unwrap().drones;
    let (ids, nbrs) = links(&fleet);
    let faults = Faults {
        loss: 0.0,
        duplicate: 0.2,
        delay: 0.2,
        seed,
    };
    let bus: Vec<Lossy<ChannelBus>> = ChannelBus::fleet(&ids, &nbrs, faults)
        .into_iter()
        .enumerate()
        .map(|(k, b)| Lossy::new(b, 0.3, seed * 100 + k as u64))
        .collect();
    let reports = run_protocol(&mut fleet, bus, 1.5, &eager()).unwrap();
    (fleet, reports)
}

#[test]
fn eager_keeps_the_truth_inside_the_own_solve_and_close_to_cooperate_under_loss() {
    let measure = std::env::var_os("SETLOC_EAGER_MEASURE").is_some();
    let seeds: Vec<u64> = if measure { (1..=8).collect() } else { vec![3] };
    for (name, scn) in [("codac", codac()), ("16 simulated", simulated(16))] {
        let sync = solve_epoch(&scn, &opts(true)).unwrap().drones;
        let alone = solve_epoch(&scn, &opts(false)).unwrap().drones;
        // Missing the cooperation would show: some drone's own-solve hull is farther than
        // BOUND from cooperate's.
        for k in 0..sync.len() {
            assert!(
                truth_inside(&alone[k], &scn, k),
                "{name}: own solve {k} lost the truth"
            );
            assert!(
                truth_inside(&sync[k], &scn, k),
                "{name}: cooperate {k} lost the truth"
            );
        }
        let gain = (0..sync.len())
            .map(|k| hull_distance(&alone[k], &sync[k]))
            .fold(0.0, f64::max);
        assert!(gain > 0.05, "{name}: cooperation moves no hull by 0.05");
        let mut worst = 0.0f64;
        for &seed in &seeds {
            let (fleet, reports) = run_eager(&scn, seed);
            for (k, (e, r)) in fleet.iter().zip(&reports).enumerate() {
                let what = format!("{name}, seed {seed}, drone {}", e.id());
                assert!(truth_inside(e, &scn, k), "{what}: lost the truth");
                let (h, own) = (e.domain.hull3(), alone[k].domain.hull3());
                assert!(
                    h.iter().zip(&own).all(|(a, b)| a.is_subset(*b)),
                    "{what}: {h:?} leaves the own-solve hull {own:?}"
                );
                assert!(r.silent.is_empty() && !r.deadline_hit, "{what}: {r:?}");
                assert!(r.refinements >= 1 && r.received > 0, "{what}: {r:?}");
                worst = worst.max(hull_distance(e, &sync[k]));
            }
            assert!(
                reports.iter().any(|r| r.resent > 0 && r.duplicates > 0),
                "{name}: no loss recovery or duplicate seen"
            );
        }
        if measure {
            eprintln!("{name}: largest bound difference to cooperate {worst:.3e}");
        }
        assert!(worst <= BOUND, "{name}: {worst} from cooperate's hulls");
    }
}

#[test]
fn a_neighbour_that_never_speaks_is_reported_and_the_others_finish_with_the_truth() {
    let scn = codac();
    let mut fleet = solve_epoch(&scn, &opts(false)).unwrap().drones;
    let (ids, nbrs) = links(&fleet);
    let dead = ids[3];
    assert!(nbrs[0].contains(&dead), "drone 0 must hear the dead one");
    let mut bus = ChannelBus::fleet(&ids, &nbrs, Faults::NONE);
    bus.truncate(3);
    let cfg = ProtocolConfig {
        silence: Duration::from_millis(300),
        join: Duration::from_millis(300),
        ..eager()
    };
    let reports = drive_each(&mut fleet[..3], bus, |e, n| {
        EagerProtocol::new(e.id(), n, 0.0, cfg)
    });
    let alone = solve_epoch(&scn, &opts(false)).unwrap().drones;
    for (k, r) in reports.iter().enumerate() {
        assert_eq!(r.silent.contains(&dead), nbrs[k].contains(&dead), "{r:?}");
        assert!(!r.deadline_hit, "{r:?}");
        assert!(
            r.finished_at >= cfg.join,
            "{r:?}: finished before giving up on {dead}"
        );
        assert!(truth_inside(&fleet[k], &scn, k), "drone {k} lost the truth");
    }
    // Without the dead drone's box the others still cooperated: narrower than alone.
    let area = |e: &Estimator| {
        let h = e.domain.hull3();
        h[0].wid() * h[1].wid()
    };
    assert!((0..3).any(|k| area(&fleet[k]) < area(&alone[k])));
}

#[test]
fn older_duplicated_and_other_epoch_boxes_change_nothing() {
    let scn = codac();
    let mut fleet = solve_epoch(&scn, &opts(false)).unwrap().drones;
    let boxes: Vec<PositionMsg> = fleet
        .iter()
        .map(|e| PositionMsg {
            from: e.id(),
            time: 2.0,
            round: 0,
            pos: e.broadcast(),
            changed: true,
            last_change: 0,
            latest_change: 0,
            done: false,
        })
        .collect();
    // A drone that cooperation moves.
    let sync = solve_epoch(&scn, &opts(true)).unwrap().drones;
    let k = (0..fleet.len())
        .find(|&k| hull_distance(&fleet[k], &sync[k]) > 0.05)
        .expect("cooperation moves some drone");
    let others: Vec<PositionMsg> = boxes
        .iter()
        .filter(|m| m.from != fleet[k].id())
        .copied()
        .collect();
    let boxes = others;
    let e = &mut fleet[k];
    let nbrs: Vec<u32> = e.neighbours().iter().map(|n| n.id).collect();
    let mut p = EagerProtocol::new(e.id(), &nbrs, 2.0, eager());
    let (mut out, now) = (Vec::new(), Duration::ZERO);
    assert_eq!(p.poll(e, now, &mut out).unwrap(), Phase::Running);
    assert!(out.len() == 1 && out[0].round == 0 && !out[0].done);
    // A point box of an earlier epoch would empty or move the domain if it were used.
    let before = e.domain.hull3();
    for m in &boxes {
        let point = m.pos.map(|i| setloc_interval::Interval::point(i.mid()));
        p.receive(
            &PositionMsg {
                time: 1.9,
                pos: point,
                ..*m
            },
            now,
        );
    }
    out.clear();
    p.poll(e, now, &mut out).unwrap();
    assert_eq!(e.domain.hull3(), before, "an earlier epoch's box was used");
    assert_eq!(p.report().refinements, 0);
    // The neighbours' boxes refine once; the same boxes again, and older wider copies
    // (round 0 after a round-1 message), change nothing and refine nothing.
    for m in &boxes {
        p.receive(&PositionMsg { round: 1, ..*m }, now);
    }
    p.poll(e, now, &mut out).unwrap();
    let (after, refined) = (e.domain.hull3(), p.report().refinements);
    assert_eq!(refined, 1);
    assert_ne!(after, before, "the neighbours' boxes did not refine");
    for m in &boxes {
        let wider = m.pos.map(|i| i + setloc_interval::Interval::new(-1.0, 1.0));
        p.receive(m, now);
        p.receive(&PositionMsg { pos: wider, ..*m }, now);
        p.receive(&PositionMsg { round: 1, ..*m }, now);
    }
    p.poll(e, now, &mut out).unwrap();
    assert_eq!((e.domain.hull3(), p.report().refinements), (after, refined));
    assert_eq!(p.report().duplicates, 3 * (boxes.len()));
    assert_eq!(p.report().stale, boxes.len());
}
