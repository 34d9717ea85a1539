//! Cooperation keeps what the own solve tolerated: with `--max-outliers 1`, a drone with one
//! wrong image point keeps its truth through the cooperation (plain or fault-tolerant, contract
//! or repave), since its own constraints are re-applied relaxed as they were solved.

use setloc_coop::*;
use setloc_interval::Interval;
use setloc_model::Scenario;
use setloc_model::csp::{MaxOutliers, SolveOptions};
use std::sync::Arc;

fn scenario() -> Scenario {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    Scenario::from_path(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn truth_inside(e: &Estimator, scn: &Scenario, k: usize) -> bool {
    let t = scn.drones[k].true_pose.unwrap();
    e.domain
        .boxes3()
        .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw))
}

#[test]
fn one_wrong_image_point_survives_cooperation_with_one_outlier_allowed() {
    // Drone 1's first image point 60 px off: an outlier.
    let mut scn = scenario();
    let p = &mut scn.drones[1].image[0];
    p.u = Interval::new(p.u.inf() + 60.0, p.u.sup() + 60.0);
    let scn = Arc::new(scn);
    for method in [Refinement::Contract, Refinement::Repave] {
        for faulty in [FaultyNeighbours::Fixed(0), FaultyNeighbours::Fixed(1)] {
            let o = CoopOptions {
                solve: SolveOptions {
                    eps: 0.05,
                    yaw_eps: 0.05,
                    max_outliers: MaxOutliers::Fixed(1),
                    ..Default::default()
                },
                method,
                max_faulty_neighbours: faulty,
                ..Default::default()
            };
            let r = solve_epoch(&scn, &o).unwrap();
            let e = &r.drones[1];
            eprintln!(
                "{method:?} {faulty:?}: drone 1 {:?} q {} hull {:?}",
                e.domain.status,
                e.domain.outliers,
                e.domain.hull3()
            );
            assert_eq!(e.domain.outliers, 1, "{method:?} {faulty:?}");
            for k in 0..4 {
                assert!(
                    truth_inside(&r.drones[k], &scn, k),
                    "{method:?} {faulty:?}: drone {k} lost its truth"
                );
            }
        }
    }
}
