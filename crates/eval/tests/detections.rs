//! Detections against the truth (`fleet_detections`) on Codac's four-drone scenario at eps
//! 0.05: drone 2 broadcasts a box 1 m off (the injection path of the datasets,
//! `Estimator::set_broadcast_offset`), or its image is shifted 30 px. The alarms counted must
//! be those the injected fault explains: a suspicion of drone 2 is a true alarm, a healthy
//! drone raises no false one, an undetected wrong box is a miss, and the shifted tracker's own
//! suspicion is a true alarm (missed without protection).

use setloc_coop::{CoopOptions, Estimator, FaultyNeighbours, cooperate, estimators};
use setloc_eval::{Detections, OwnFacts, fleet_detections};
use setloc_interval::Interval;
use setloc_model::Scenario;
use setloc_model::csp::{SolveOptions, solve_drone};
use std::sync::Arc;

fn scenario() -> Scenario {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    Scenario::from_path(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn opts(faulty: FaultyNeighbours) -> CoopOptions {
    CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        max_faulty_neighbours: faulty,
        ..Default::default()
    }
}

/// Own solves, drone 2's broadcast moved by `offset`, cooperation; the fleet and its
/// detections given which drones' own measurements hold (`own_hold`).
fn run(
    scn: Scenario,
    faulty: FaultyNeighbours,
    offset: Option<[f64; 2]>,
    own_hold: [bool; 4],
) -> (Vec<Estimator>, Vec<Detections>) {
    let scn = Arc::new(scn);
    let o = opts(faulty);
    let own: Vec<_> = scn
        .drones
        .iter()
        .map(|d| solve_drone(&scn, d, &o.solve, &[]).unwrap())
        .collect();
    let facts: Vec<OwnFacts> = (0..4)
        .map(|i| {
            let at = if i == 2 { offset } else { None };
            OwnFacts::of(
                &own[i],
                scn.drones[i].true_pose.as_ref(),
                at,
                Some(own_hold[i]),
            )
        })
        .collect();
    let mut fleet = estimators(&scn, own, &o);
    fleet[2].set_broadcast_offset(offset);
    cooperate(&mut fleet, o.max_rounds).unwrap();
    let det = fleet_detections(&scn, &fleet, &facts);
    for (k, (e, d)) in fleet.iter().zip(&det).enumerate() {
        eprintln!(
            "{faulty}: drone {k} suspects {:?} own {} {d:?}",
            e.suspected_neighbours(),
            e.suspects_own_tracker()
        );
    }
    (fleet, det)
}

const HEALTHY: [bool; 4] = [true; 4];

#[test]
fn a_wrong_box_is_a_true_alarm_when_suspected_and_a_miss_otherwise() {
    let (_, plain) = run(
        scenario(),
        FaultyNeighbours::Fixed(0),
        Some([1.0, 0.0]),
        HEALTHY,
    );
    for k in [0, 1, 3] {
        let d = plain[k];
        // the plain method suspects nothing: every wrong neighbour (drone 2, and any whose
        // box its damage made wrong) is a miss
        assert_eq!((d.true_alarms, d.false_alarms), (Some(0), Some(0)), "{k}");
        assert!(
            d.missed.unwrap() >= 1,
            "drone {k}: drone 2's box not missed"
        );
    }

    let (fleet, robust) = run(
        scenario(),
        FaultyNeighbours::Fixed(1),
        Some([1.0, 0.0]),
        HEALTHY,
    );
    let mut true_alarms = 0;
    for k in [0, 1, 3] {
        let d = robust[k];
        let suspects_2 = fleet[k].suspected_neighbours().contains(&2);
        assert_eq!(d.false_alarms, Some(0), "drone {k}");
        assert_eq!(d.true_alarms, Some(usize::from(suspects_2)), "drone {k}");
        // drone 2 is the only wrong neighbour: suspected or missed, once
        assert_eq!(d.missed, Some(usize::from(!suspects_2)), "drone {k}");
        assert_eq!((d.own_alarm_true, d.own_missed), (None, Some(false)));
        true_alarms += d.true_alarms.unwrap();
    }
    assert!(true_alarms >= 1, "no neighbour reported drone 2");
}

/// Every pixel of drone 2 shifted 30 px diagonally: its own domain is wrong, not empty.
#[test]
fn a_refuted_own_tracker_is_a_true_alarm_and_a_miss_without_protection() {
    let mut scn = scenario();
    let s = 30.0 / std::f64::consts::SQRT_2;
    for p in &mut scn.drones[2].image {
        p.u = Interval::new(p.u.inf() + s, p.u.sup() + s);
        p.v = Interval::new(p.v.inf() - s, p.v.sup() - s);
    }
    let hold = [true, true, false, true];
    let (_, plain) = run(scn.clone(), FaultyNeighbours::Fixed(0), None, hold);
    assert_eq!(plain[2].own_alarm_true, None);
    assert_eq!(
        plain[2].own_missed,
        Some(true),
        "the wrong own domain was kept"
    );

    let (fleet, robust) = run(scn, FaultyNeighbours::Fixed(1), None, hold);
    assert!(fleet[2].suspects_own_tracker());
    assert_eq!(robust[2].own_alarm_true, Some(true));
    assert_eq!(robust[2].own_missed, Some(false));
    for k in [0, 1, 3] {
        assert_eq!(robust[k].own_alarm_true, None, "drone {k}");
        // drones 0 and 1 suspected drone 2's first (image) box, which missed its truth
        assert_eq!(robust[k].false_alarms, Some(0), "drone {k}");
        assert_eq!(
            robust[k].true_alarms,
            Some(usize::from(fleet[k].suspected_neighbours().contains(&2))),
            "drone {k}"
        );
    }
    assert!(robust.iter().map(|d| d.true_alarms.unwrap()).sum::<usize>() >= 1);
    // Declaring drone 2 healthy turns the same suspicion into a false alarm.
    let mut scn2 = scenario();
    for p in &mut scn2.drones[2].image {
        p.u = Interval::new(p.u.inf() + s, p.u.sup() + s);
        p.v = Interval::new(p.v.inf() - s, p.v.sup() - s);
    }
    let (_, lied) = run(scn2, FaultyNeighbours::Fixed(1), None, HEALTHY);
    assert_eq!(lied[2].own_alarm_true, Some(false));
}
