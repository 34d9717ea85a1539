//! The asynchronous protocol (`Protocol`, `run_protocol`, `drive`): the fixed point of
//! `cooperate` on Codac's scenario and a simulated one, with and without loss; a neighbour
//! that never speaks is dropped and reported while the others finish with the truth; boxes of
//! other epochs are not used.

mod common;
use common::*;

use setloc_coop::*;
use setloc_interval::Interval;
use setloc_model::Scenario;
use std::sync::Arc;
use std::time::Duration;

fn simulated() -> Arc<Scenario> {
    let ds = setloc_model::simulate(&setloc_model::SimConfig {
        drones: 5,
        duration_s: 0.2,
        ..Default::default()
    })
    .unwrap();
    Arc::new(ds.epochs[0].scenario.clone())
}

fn same_hulls(a: &[Estimator], b: &[Estimator]) -> bool {
    a.iter().zip(b).all(|(x, y)| {
        x.domain.hull3().iter().zip(y.domain.hull3()).all(|(p, q)| {
            (p.is_empty() && q.is_empty())
                || ((p.inf() - q.inf()).abs() <= 1e-9 && (p.sup() - q.sup()).abs() <= 1e-9)
        })
    })
}

fn truth_inside(e: &Estimator, scn: &Scenario, k: usize) -> bool {
    let t = scn.drones[k].true_pose.unwrap();
    e.domain
        .boxes3()
        .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw))
}

#[test]
fn the_protocol_reaches_cooperates_fixed_point_with_and_without_loss() {
    for (name, scn) in [("codac", codac()), ("simulated", simulated())] {
        let sync = solve_epoch(&scn, &opts(true)).unwrap();
        assert!(sync.outcome.rounds >= 1, "{name}: nothing to cooperate on");
        // The fleet size bounds the diameter; the graph's own diameter is the tightest bound.
        for (drop, tight) in [(0.0, false), (0.3, false), (0.0, true), (0.3, true)] {
            let mut fleet = solve_epoch(&scn, &opts(false)).unwrap().drones;
            let (ids, nbrs) = links(&fleet);
            let diameter = if tight {
                ProtocolConfig::hop_diameter(&ids, &nbrs)
            } else {
                ids.len() as u32
            };
            let bus: Vec<Lossy<ChannelBus>> = ChannelBus::fleet(&ids, &nbrs, Faults::NONE)
                .into_iter()
                .enumerate()
                .map(|(k, b)| Lossy::new(b, drop, 11 + k as u64))
                .collect();
            let cfg = ProtocolConfig {
                diameter,
                ..Default::default()
            };
            let reports = run_protocol(&mut fleet, bus, 1.5, &cfg).unwrap();
            let name = format!("{name}, diameter {diameter}");
            assert!(
                same_hulls(&fleet, &sync.drones),
                "{name}, drop {drop}: hulls differ from cooperate"
            );
            for r in &reports {
                assert_eq!(r.rounds, sync.outcome.rounds, "{name}, drop {drop}");
                assert!(r.silent.is_empty() && !r.deadline_hit, "{name}: {r:?}");
                assert_eq!(r.stale + r.later + r.strangers, 0, "{name}: {r:?}");
            }
            // Re-sending is timed: a drone whose copies all got through before its backoff ran
            // out need not re-send (one in a dozen runs on a loaded machine), but the fleet
            // recovered its losses only by re-sending.
            if drop > 0.0 {
                let resent: usize = reports.iter().map(|r| r.resent).sum();
                assert!(resent > 0, "{name}, drop {drop}: no drone re-sent");
            }
        }
    }
}

#[test]
fn a_neighbour_that_never_speaks_is_dropped_reported_and_the_others_keep_the_truth() {
    let scn = codac();
    let mut fleet = solve_epoch(&scn, &opts(false)).unwrap().drones;
    let (ids, nbrs) = links(&fleet);
    let dead = ids[3];
    assert!(nbrs[0].contains(&dead), "drone 0 must hear the dead one");
    let mut bus = ChannelBus::fleet(&ids, &nbrs, Faults::NONE);
    bus.truncate(3);
    let cfg = ProtocolConfig {
        diameter: 4,
        silence: Duration::from_millis(300),
        join: Duration::from_millis(300),
        ..Default::default()
    };
    let reports = drive_each(&mut fleet[..3], bus, |e, n| {
        Protocol::new(e.id(), n, 0.0, cfg)
    });
    for (k, r) in reports.iter().enumerate() {
        assert_eq!(r.silent.contains(&dead), nbrs[k].contains(&dead), "{r:?}");
        assert!(!r.deadline_hit, "{r:?}");
        assert!(truth_inside(&fleet[k], &scn, k), "drone {k} lost the truth");
    }
    // Without the dead drone's box the others still cooperated: narrower than alone.
    let alone = solve_epoch(&scn, &opts(false)).unwrap().drones;
    let area = |e: &Estimator| {
        let h = e.domain.hull3();
        h[0].wid() * h[1].wid()
    };
    assert!((0..3).any(|k| area(&fleet[k]) < area(&alone[k])));
}

#[test]
fn boxes_of_other_epochs_are_not_used_and_a_later_one_means_the_sender_moved_on() {
    let scn = codac();
    let mut fleet = solve_epoch(&scn, &opts(false)).unwrap().drones;
    let e = &mut fleet[0];
    let nbrs: Vec<u32> = e.neighbours().iter().map(|n| n.id).collect();
    let cfg = ProtocolConfig {
        diameter: 4,
        ..Default::default()
    };
    let mut p = Protocol::new(e.id(), &nbrs, 2.0, cfg);
    let mut out = Vec::new();
    let now = Duration::ZERO;
    assert_eq!(p.poll(e, now, &mut out).unwrap(), Phase::Running);
    assert_eq!(out.len(), 1, "round 0 published");
    assert!(out[0].time == 2.0 && out[0].round == 0 && !out[0].done);
    let before = e.domain.hull3();
    // A very narrow (wrong) box from an earlier epoch would change the domain if it were used.
    let tiny = |from: u32, time: f64| PositionMsg {
        from,
        time,
        round: 0,
        pos: [
            Interval::point(0.0),
            Interval::point(0.0),
            Interval::point(0.0),
        ],
        changed: true,
        last_change: 0,
        latest_change: 0,
        done: true,
    };
    for &j in &nbrs {
        p.receive(&tiny(j, 1.9), now);
    }
    p.receive(&tiny(99, 2.0), now);
    out.clear();
    assert_eq!(p.poll(e, now, &mut out).unwrap(), Phase::Running);
    assert_eq!(e.domain.hull3(), before, "an earlier epoch's box was used");
    assert_eq!((p.report().stale, p.report().strangers), (nbrs.len(), 1));
    // Later-epoch messages: their senders have finished this epoch; without their boxes of
    // this one the drone goes on alone, reports them, and finishes.
    for &j in &nbrs {
        p.receive(&tiny(j, 2.1), now);
    }
    let later = Duration::from_millis(100);
    out.clear();
    let phase = p.poll(e, later, &mut out).unwrap();
    assert_eq!(e.domain.hull3(), before);
    assert_ne!(phase, Phase::Running);
    assert_eq!(p.report().silent, {
        let mut s = nbrs.clone();
        s.sort();
        s
    });
    assert!(out.iter().any(|m| m.done && m.pos == e.broadcast()));
}
