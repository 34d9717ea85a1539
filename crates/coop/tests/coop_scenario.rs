//! Cooperation on Codac's four-drone `coop_scenario.json` at eps 0.05.

use setloc_coop::*;
use setloc_model::csp::SolveOptions;
use setloc_model::{DomainStatus, InterDist, Scenario};
use std::sync::Arc;
use std::time::Duration;

fn scenario() -> Arc<Scenario> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    assert!(
        p.is_file(),
        "missing {} (testdata/codac is part of the repository)",
        p.display()
    );
    Arc::new(Scenario::from_path(p).unwrap())
}

fn opts(method: Refinement) -> CoopOptions {
    CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        method,
        ..Default::default()
    }
}

fn truth_inside(e: &Estimator, scn: &Scenario, k: usize) -> bool {
    let t = scn.drones[k].true_pose.unwrap();
    e.domain
        .boxes3()
        .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw))
}

/// Codac's contract-method hull widths (x, y) after cooperation (RESULTS.md, eps 0.05).
const CODAC_CONTRACT: [[f64; 2]; 4] = [
    [0.110, 0.141],
    [0.227, 0.235],
    [0.407, 0.154],
    [0.412, 0.249],
];

#[test]
fn contract_method_keeps_truth_and_beats_codac() {
    let scn = scenario();
    let r = solve_epoch(&scn, &opts(Refinement::Contract)).unwrap();
    assert_eq!(
        r.drones[3].domain.status,
        DomainStatus::BaseOnly,
        "drone 3 sees no landmark"
    );
    for (k, e) in r.drones.iter().enumerate() {
        assert!(truth_inside(e, &scn, k), "drone {k}: truth outside");
        let h = e.domain.hull3();
        eprintln!(
            "drone {k}: before {:.3} x {:.3} -> after {:.3} x {:.3} ({} boxes)",
            e.hull_before[0].wid(),
            e.hull_before[1].wid(),
            h[0].wid(),
            h[1].wid(),
            e.domain.paving.len()
        );
        assert!(
            h[0].wid() <= CODAC_CONTRACT[k][0] + 1e-3 && h[1].wid() <= CODAC_CONTRACT[k][1] + 1e-3,
            "drone {k}: {:?} wider than Codac {:?}",
            [h[0].wid(), h[1].wid()],
            CODAC_CONTRACT[k]
        );
    }
    // The blind drone comes out well located (Codac: 2.88 x 2.88 m -> 0.41 x 0.25 m).
    assert!(r.drones[3].hull_before[0].wid() > 2.0);
    assert!(r.outcome.rounds >= 1);
}

/// Codac's repave-method hull widths (x, y) after cooperation (RESULTS.md, eps 0.05).
const CODAC_REPAVE: [[f64; 2]; 4] = [
    [0.103, 0.128],
    [0.209, 0.151],
    [0.359, 0.157],
    [0.363, 0.237],
];

#[test]
fn repave_method_keeps_truth_and_beats_codac_repave() {
    let scn = scenario();
    let r = solve_epoch(&scn, &opts(Refinement::Repave)).unwrap();
    let contract = solve_epoch(&scn, &opts(Refinement::Contract)).unwrap();
    for (k, e) in r.drones.iter().enumerate() {
        // Re-paving with the inter-distances is never wider than contracting the boxes.
        let (h, c) = (e.domain.hull3(), contract.drones[k].domain.hull3());
        assert!(
            h[0].wid() <= c[0].wid() + 1e-9 && h[1].wid() <= c[1].wid() + 1e-9,
            "drone {k}: repave {:?} wider than contract {:?}",
            [h[0].wid(), h[1].wid()],
            [c[0].wid(), c[1].wid()]
        );
        assert!(truth_inside(e, &scn, k), "drone {k}: truth outside");
        let h = e.domain.hull3();
        eprintln!(
            "repave drone {k}: after {:.3} x {:.3}",
            h[0].wid(),
            h[1].wid()
        );
        assert!(
            h[0].wid() <= CODAC_REPAVE[k][0] + 1e-3 && h[1].wid() <= CODAC_REPAVE[k][1] + 1e-3,
            "drone {k}: {:?} wider than Codac {:?}",
            [h[0].wid(), h[1].wid()],
            CODAC_REPAVE[k]
        );
        assert!(h[0].is_subset(e.hull_before[0]) && h[1].is_subset(e.hull_before[1]));
    }
}

#[test]
fn actors_reproduce_the_synchronous_fixed_point_under_faults() {
    let scn = scenario();
    let o = opts(Refinement::Contract);
    let sync = solve_epoch(&scn, &o).unwrap();
    for faults in [
        Faults::NONE,
        Faults {
            loss: 0.3,
            duplicate: 0.3,
            delay: 0.3,
            seed: 7,
        },
    ] {
        let mut own = solve_epoch(
            &scn,
            &CoopOptions {
                cooperate: false,
                ..o.clone()
            },
        )
        .unwrap();
        let ids: Vec<u32> = own.drones.iter().map(|e| e.id()).collect();
        let nbrs: Vec<Vec<u32>> = own
            .drones
            .iter()
            .map(|e| e.neighbours().iter().map(|n| n.id).collect())
            .collect();
        let bus = ChannelBus::fleet(&ids, &nbrs, faults);
        let out = run_actors(
            &mut own.drones,
            bus,
            100,
            ids.len() as u32,
            Duration::from_secs(30),
        )
        .unwrap();
        assert_eq!(out.rounds, sync.outcome.rounds, "{faults:?}");
        for (a, s) in own.drones.iter().zip(&sync.drones) {
            assert_eq!(
                a.domain.paving.boxes(),
                s.domain.paving.boxes(),
                "drone {} differs under {faults:?}",
                a.id()
            );
        }
    }
}

#[test]
fn ranges_measured_by_both_ends_are_intersected() {
    let mut scn = (*scenario()).clone();
    let first = scn.inter_dist[0];
    // The same pair measured from the other end, narrower on one side.
    let mut back = first;
    std::mem::swap(&mut back.i, &mut back.j);
    back.d = setloc_interval::Interval::new(first.d.inf() + 0.01, first.d.sup() + 0.5);
    scn.inter_dist.push(back);
    let n = neighbours_of(&scn);
    let i = scn.drones.iter().position(|d| d.id == first.i).unwrap();
    let j = scn.drones.iter().position(|d| d.id == first.j).unwrap();
    let want = first.d & back.d;
    assert_eq!(n[i].iter().filter(|x| x.id == first.j).count(), 1);
    assert_eq!(n[i].iter().find(|x| x.id == first.j).unwrap().d, want);
    assert_eq!(n[j].iter().find(|x| x.id == first.i).unwrap().d, want);
}

/// A range no two points of the room are apart (20 m in a 4 m × 4 m room) between drones 0
/// and 1: each own solve holds, the cooperation empties both ends, and their results say
/// `empty` (status, hull, boxes), synchronously and with actors.
#[test]
fn an_inconsistent_range_empties_both_ends_and_they_say_empty() {
    let mut scn = (*scenario()).clone();
    let m = scn
        .inter_dist
        .iter_mut()
        .find(|m| (m.i, m.j) == (0, 1))
        .unwrap();
    m.d = setloc_interval::Interval::new(19.95, 20.05);
    let scn = Arc::new(scn);
    let o = opts(Refinement::Contract);
    let r = solve_epoch(&scn, &o).unwrap();
    let file = r.to_result(o.solve.eps);
    for k in [0, 1] {
        assert!(r.drones[k].hull_before.iter().all(|i| !i.is_empty()));
        let d = &file.drones[k];
        assert_eq!(d.status, DomainStatus::Empty, "drone {k}");
        assert!(d.hull.is_none() && d.boxes.is_empty(), "drone {k}");
        assert!(d.hull_before_coop.is_some(), "drone {k}");
    }
    let json: serde_json::Value = serde_json::from_str(&file.to_json().unwrap()).unwrap();
    assert_eq!(json["drones"][0]["status"], "empty");
    assert_eq!(json["drones"][1]["status"], "empty");
    assert_ne!(json["drones"][2]["status"], "empty");

    let own = solve_epoch(
        &scn,
        &CoopOptions {
            cooperate: false,
            ..o.clone()
        },
    )
    .unwrap();
    let mut fleet = own.drones;
    let ids: Vec<u32> = fleet.iter().map(|e| e.id()).collect();
    let nbrs: Vec<Vec<u32>> = fleet
        .iter()
        .map(|e| e.neighbours().iter().map(|n| n.id).collect())
        .collect();
    let bus = ChannelBus::fleet(&ids, &nbrs, Faults::NONE);
    run_actors(
        &mut fleet,
        bus,
        o.max_rounds,
        ids.len() as u32,
        Duration::from_secs(30),
    )
    .unwrap();
    for k in [0, 1] {
        assert_eq!(fleet[k].domain.status, DomainStatus::Empty, "actor {k}");
        assert!(fleet[k].domain.paving.is_empty(), "actor {k}");
    }
}

/// One refinement with given neighbour boxes goes (nearly) to its fixed point: refining again
/// with the same boxes moves the position much less than the first time. With one box per
/// drone (eps larger than the room), the blind drone's box is the hull of its base-station arc
/// (metres wide) and each pass of the neighbour distances and its own constraints narrows what
/// the previous pass left, so a contraction cut short leaves a second refinement much to do.
#[test]
fn a_refinement_with_the_same_boxes_is_near_its_fixed_point() {
    let scn = scenario();
    let coarse = CoopOptions {
        solve: SolveOptions {
            eps: 10.0,
            yaw_eps: 10.0,
            ..Default::default()
        },
        cooperate: false,
        ..Default::default()
    };
    let own = solve_epoch(&scn, &coarse).unwrap();
    let boxes: Vec<(u32, [setloc_interval::Interval; 3])> =
        own.drones.iter().map(|e| (e.id(), e.position())).collect();
    let mut e = own.drones[3].clone();
    assert_eq!(e.domain.paving.len(), 1);
    let p0 = e.position();
    e.refine(&boxes).unwrap();
    let p1 = e.position();
    e.refine(&boxes).unwrap();
    let p2 = e.position();
    let moved = |a: &[setloc_interval::Interval; 3], b: &[setloc_interval::Interval; 3]| {
        (0..2)
            .map(|d| (b[d].inf() - a[d].inf()).max(a[d].sup() - b[d].sup()))
            .fold(0.0, f64::max)
    };
    let (first, second) = (moved(&p0, &p1), moved(&p1, &p2));
    eprintln!("first {first:e} second {second:e}: {p0:?} -> {p1:?} -> {p2:?}");
    assert!(
        first > 0.1,
        "the neighbours should narrow the blind drone: {first}"
    );
    assert!(
        second < first / 10.0,
        "first refinement moved {first} m, the second {second} m"
    );
}

/// `scn` with inter-drone ranges on the links `(a, b)` (drone indices) only: the true distance
/// ± 5 cm, so that the graph does not depend on which pairs the file or the simulator measured.
fn with_links(scn: &Scenario, pairs: &[(usize, usize)]) -> Arc<Scenario> {
    let mut out = scn.clone();
    out.inter_dist = pairs
        .iter()
        .map(|&(a, b)| {
            let (p, q) = (
                scn.drones[a].true_pose.unwrap(),
                scn.drones[b].true_pose.unwrap(),
            );
            let t = ((p.x - q.x).powi(2) + (p.y - q.y).powi(2) + (p.z - q.z).powi(2)).sqrt();
            InterDist {
                i: scn.drones[a].id,
                j: scn.drones[b].id,
                d: setloc_interval::Interval::new(t - 0.05, t + 0.05),
                truth: Some(t),
            }
        })
        .collect();
    Arc::new(out)
}

/// Runs the actors over the communication graph of `scn`'s ranges, telling them `diameter`;
/// returns their outcome and whether every drone ends with `sync`'s boxes.
fn run_graph(
    scn: &Arc<Scenario>,
    sync: &EpochResult,
    diameter: u32,
    faults: Faults,
) -> (FleetOutcome, bool) {
    let o = opts(Refinement::Contract);
    let mut own = solve_epoch(
        scn,
        &CoopOptions {
            cooperate: false,
            ..o.clone()
        },
    )
    .unwrap();
    let ids: Vec<u32> = own.drones.iter().map(|e| e.id()).collect();
    let nbrs: Vec<Vec<u32>> = own
        .drones
        .iter()
        .map(|e| e.neighbours().iter().map(|n| n.id).collect())
        .collect();
    let bus = ChannelBus::fleet(&ids, &nbrs, faults);
    let out = run_actors(
        &mut own.drones,
        bus,
        o.max_rounds,
        diameter,
        Duration::from_secs(30),
    )
    .unwrap();
    let same = own
        .drones
        .iter()
        .zip(&sync.drones)
        .all(|(a, s)| a.domain.paving.boxes() == s.domain.paving.boxes());
    (out, same)
}

/// The actors, told the graph's exact `diameter`, reach `cooperate`'s fixed point: the same
/// boxes, the same number of rounds.
fn actors_match_cooperate(scn: &Arc<Scenario>, diameter: u32, faults: Faults, what: &str) {
    let sync = solve_epoch(scn, &opts(Refinement::Contract)).unwrap();
    assert!(
        sync.outcome.rounds >= 2,
        "{what}: too easy ({} rounds)",
        sync.outcome.rounds
    );
    let (out, same) = run_graph(scn, &sync, diameter, faults);
    eprintln!(
        "{what}: {} rounds synchronously, {} with actors",
        sync.outcome.rounds, out.rounds
    );
    assert!(
        same,
        "{what}: the actors' boxes differ from cooperate's under {faults:?}"
    );
    assert_eq!(out.rounds, sync.outcome.rounds, "{what} under {faults:?}");
}

const LOSSY: Faults = Faults {
    loss: 0.3,
    duplicate: 0.3,
    delay: 0.3,
    seed: 11,
};

/// A chain 0 – 1 – 2 – 3 (diameter 3) and a ring 0 – 1 – 2 – 3 – 0 (diameter 2) over
/// Codac's four drones: what the blind drone 3 learns must travel through the others.
#[test]
fn actors_reach_cooperates_fixed_point_on_a_chain_and_a_ring() {
    let scn = scenario();
    let chain = with_links(&scn, &[(0, 1), (1, 2), (2, 3)]);
    let ring = with_links(&scn, &[(0, 1), (1, 2), (2, 3), (3, 0)]);
    for faults in [Faults::NONE, LOSSY] {
        actors_match_cooperate(&chain, 3, faults, "chain of 4");
        actors_match_cooperate(&ring, 2, faults, "ring of 4");
    }
}

/// Longer graphs from the simulator: a chain of 7 drones (diameter 6) and a ring of 7
/// (diameter 3), where a change at one end takes many rounds to reach the other.
#[test]
fn actors_reach_cooperates_fixed_point_on_long_chains_and_rings() {
    // All but the middle drone blind (their base arcs alone), so that what one learns travels
    // far.
    let blind = |drone| setloc_model::FailureEpisode {
        drone,
        start_s: 0.0,
        end_s: 1.0,
        kind: setloc_model::FailureKind::Blind,
    };
    let ds = setloc_model::simulate(&setloc_model::SimConfig {
        drones: 7,
        duration_s: 0.2,
        failures: [0, 1, 2, 4, 5, 6].map(blind).to_vec(),
        ..Default::default()
    })
    .unwrap();
    let scn = &ds.epochs[0].scenario;
    let chain: Vec<(usize, usize)> = (0..6).map(|k| (k, k + 1)).collect();
    let mut ring = chain.clone();
    ring.push((6, 0));
    for faults in [Faults::NONE, LOSSY] {
        actors_match_cooperate(&with_links(scn, &chain), 6, faults, "chain of 7");
        actors_match_cooperate(&with_links(scn, &ring), 3, faults, "ring of 7");
    }
}

/// Fully connected fleets told their exact diameter, 1: the actors stop exactly when no box
/// can move any more. The margin of the stop rule is needed — on some of these epochs one
/// round less (diameter 0) stops an actor before the fixed point — so a stop rule shortened
/// by one round fails here.
#[test]
fn actors_told_the_exact_diameter_of_a_full_fleet_reach_the_fixed_point() {
    let mut tight = 0;
    for drones in [4, 5] {
        let ds = setloc_model::simulate(&setloc_model::SimConfig {
            drones,
            duration_s: 1.0,
            ..Default::default()
        })
        .unwrap();
        for (k, e) in ds.epochs.iter().enumerate() {
            let all: Vec<(usize, usize)> = (0..drones)
                .flat_map(|a| (a + 1..drones).map(move |b| (a, b)))
                .collect();
            let scn = with_links(&e.scenario, &all);
            let sync = solve_epoch(&scn, &opts(Refinement::Contract)).unwrap();
            let (out, same) = run_graph(&scn, &sync, 1, Faults::NONE);
            assert!(
                same,
                "{drones} drones, epoch {k}: boxes differ from cooperate"
            );
            assert_eq!(
                out.rounds, sync.outcome.rounds,
                "{drones} drones, epoch {k}"
            );
            let (_, same_one_less) = run_graph(&scn, &sync, 0, Faults::NONE);
            tight += usize::from(!same_one_less);
        }
    }
    eprintln!("{tight} epochs where one round less would stop too early");
    assert!(
        tight >= 1,
        "no epoch needs the stop rule's last round: the test would not catch a shortened rule"
    );
}
