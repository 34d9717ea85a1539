//! The fault-injection hook of the cooperation: a drone with a broadcast offset sends a moved
//! box (neighbours' inputs change, and with them their domains: the truth is lost) while its
//! own domain is computed as before; the actors send the same moved box as [`cooperate`].
//! And the truth a simulated scenario carries is never read: stripped, the result is the same.

use setloc_coop::*;
use setloc_model::csp::SolveOptions;
use setloc_model::{FaultConfig, RandomFailures, Scenario, SimConfig, simulate};
use std::sync::Arc;
use std::time::Duration;

fn opts() -> CoopOptions {
    CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// A clean 4-drone epoch (no failure episode, no fault).
fn scenario() -> Arc<Scenario> {
    let ds = simulate(&SimConfig {
        duration_s: 0.2,
        failures: Vec::new(),
        random_failures: RandomFailures {
            per_drone: 0,
            ..SimConfig::default().random_failures
        },
        ..SimConfig::default()
    })
    .unwrap();
    Arc::new(ds.epochs[0].scenario.clone())
}

/// The own solves of `scn`, as estimators, with drone 0 broadcasting `offset`.
fn fleet(scn: &Arc<Scenario>, offset: Option<[f64; 2]>) -> Vec<Estimator> {
    let own = solve_epoch(
        scn,
        &CoopOptions {
            cooperate: false,
            ..opts()
        },
    )
    .unwrap();
    let mut fleet = own.drones;
    fleet[0].set_broadcast_offset(offset);
    fleet
}

fn truth_inside(e: &Estimator, scn: &Scenario, k: usize) -> bool {
    let t = scn.drones[k].true_pose.unwrap();
    e.domain
        .boxes3()
        .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw))
}

const OFFSET: [f64; 2] = [1.5, -1.0];

#[test]
fn the_offset_moves_the_box_sent_not_the_position() {
    let scn = scenario();
    let clean = fleet(&scn, None);
    let faulty = fleet(&scn, Some(OFFSET));
    let (p, b) = (faulty[0].position(), faulty[0].broadcast());
    assert_eq!(p, clean[0].position());
    assert_eq!(clean[0].broadcast(), clean[0].position());
    for a in 0..2 {
        assert!(b[a].contains(p[a].inf() + OFFSET[a]) && b[a].contains(p[a].sup() + OFFSET[a]));
        assert!((b[a].wid() - p[a].wid()).abs() < 1e-9);
    }
    assert_eq!(b[2], p[2]);
}

/// Round 1 uses the boxes of round 0: the faulty drone refines with its neighbours' true boxes
/// (its domain is the clean run's), each neighbour with the moved box (theirs differ).
#[test]
fn after_one_round_only_the_neighbours_domains_differ() {
    let scn = scenario();
    let (mut clean, mut faulty) = (fleet(&scn, None), fleet(&scn, Some(OFFSET)));
    cooperate(&mut clean, 1).unwrap();
    cooperate(&mut faulty, 1).unwrap();
    assert_eq!(faulty[0].domain.paving, clean[0].domain.paving);
    for k in 1..4 {
        assert_ne!(faulty[k].domain.paving, clean[k].domain.paving, "drone {k}");
    }
}

/// Without protection, a 1.8 m wrong box loses the truth of healthy neighbours (the damage
/// the fault-tolerant cooperation must prevent); the clean fleet keeps it everywhere.
#[test]
fn a_wrong_box_loses_the_truth_of_healthy_neighbours() {
    let scn = scenario();
    let (mut clean, mut faulty) = (fleet(&scn, None), fleet(&scn, Some(OFFSET)));
    cooperate(&mut clean, 100).unwrap();
    cooperate(&mut faulty, 100).unwrap();
    assert!((0..4).all(|k| truth_inside(&clean[k], &scn, k)));
    let lost: Vec<usize> = (1..4)
        .filter(|&k| !truth_inside(&faulty[k], &scn, k))
        .collect();
    assert!(!lost.is_empty(), "no neighbour lost the truth");
}

#[test]
fn actors_send_the_moved_box_as_cooperate_does() {
    let scn = scenario();
    let mut expected = fleet(&scn, Some(OFFSET));
    let o = cooperate(&mut expected, 100).unwrap();
    let mut actors = fleet(&scn, Some(OFFSET));
    let ids: Vec<u32> = actors.iter().map(|e| e.id()).collect();
    let nbrs: Vec<Vec<u32>> = actors
        .iter()
        .map(|e| e.neighbours().iter().map(|n| n.id).collect())
        .collect();
    // every pair is in range in the 4 x 4 m room: the graph's diameter is 1
    assert!(nbrs.iter().all(|n| n.len() == 3));
    let bus = ChannelBus::fleet(&ids, &nbrs, Faults::NONE);
    let a = run_actors(&mut actors, bus, 100, 1, Duration::from_secs(30)).unwrap();
    assert_eq!(a.rounds, o.rounds);
    for (x, y) in actors.iter().zip(&expected) {
        assert_eq!(x.domain.paving, y.domain.paving, "drone {}", x.id());
    }
}

/// Every truth field of a faulty simulated epoch removed (true pose, true pixels, true
/// distances): own solves and cooperation give the same boxes.
#[test]
fn the_solve_never_reads_the_truth() {
    let ds = simulate(&SimConfig {
        duration_s: 1.0,
        faults: FaultConfig {
            wrong_association_rate: 0.2,
            nlos_rate: 0.2,
            ..FaultConfig::default()
        },
        ..SimConfig::default()
    })
    .unwrap();
    let mut compared = 0;
    for e in &ds.epochs {
        let full = Arc::new(e.scenario.clone());
        let mut bare = e.scenario.clone();
        for d in &mut bare.drones {
            d.true_pose = None;
            for o in &mut d.image {
                o.true_uv = None;
            }
        }
        for m in &mut bare.inter_dist {
            m.truth = None;
        }
        let bare = Arc::new(bare);
        let (a, b) = (
            solve_epoch(&full, &opts()).unwrap(),
            solve_epoch(&bare, &opts()).unwrap(),
        );
        assert_eq!(a.outcome, b.outcome);
        for (x, y) in a.drones.iter().zip(&b.drones) {
            assert_eq!(x.domain.paving, y.domain.paving);
            assert_eq!(x.domain.status, y.domain.status);
            assert_eq!(x.hull_before, y.hull_before);
        }
        compared += 1;
    }
    assert_eq!(compared, 5);
}
