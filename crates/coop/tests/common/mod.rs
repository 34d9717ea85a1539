//! Pieces the coop tests share: Codac's scenario, the options they solve with, whether a
//! domain holds the truth, the communication graph of a fleet, a fleet driven drone by drone to
//! the end of its epoch.
#![allow(dead_code)] // each test file uses its own subset

use setloc_coop::{CoopOptions, EpochProtocol, Estimator, ProtocolReport, Transport, drive};
use setloc_model::Scenario;
use setloc_model::csp::SolveOptions;
use std::sync::Arc;
use std::time::Instant;

/// Codac's four-drone scenario (testdata/codac).
pub fn codac() -> Arc<Scenario> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    Arc::new(Scenario::from_path(p).unwrap())
}

/// Solve options at eps 0.05, with or without cooperation.
pub fn opts(cooperate: bool) -> CoopOptions {
    CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        cooperate,
        ..Default::default()
    }
}

/// True if drone `k`'s domain holds its true pose `(x, y, yaw)`.
pub fn truth_inside(e: &Estimator, scn: &Scenario, k: usize) -> bool {
    let t = scn.drones[k].true_pose.unwrap();
    e.domain
        .boxes3()
        .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw))
}

/// The fleet's ids and, per drone, the ids of its neighbours.
pub fn links(fleet: &[Estimator]) -> (Vec<u32>, Vec<Vec<u32>>) {
    let ids = fleet.iter().map(|e| e.id()).collect();
    let nbrs = fleet
        .iter()
        .map(|e| e.neighbours().iter().map(|n| n.id).collect())
        .collect();
    (ids, nbrs)
}

/// Drives each drone of `fleet` on its own thread over its transport until its epoch ends
/// (`Phase::Finished`), with the protocol `make(estimator, neighbour ids)` builds; the reports,
/// in fleet order.
pub fn drive_each<T, P>(
    fleet: &mut [Estimator],
    transports: Vec<T>,
    make: impl Fn(&Estimator, &[u32]) -> P + Sync,
) -> Vec<ProtocolReport>
where
    T: Transport,
    P: EpochProtocol,
{
    let start = Instant::now();
    std::thread::scope(|s| {
        let hs: Vec<_> = fleet
            .iter_mut()
            .zip(transports)
            .map(|(e, mut t)| {
                let make = &make;
                s.spawn(move || {
                    let n: Vec<u32> = e.neighbours().iter().map(|n| n.id).collect();
                    let mut p = make(e, &n);
                    drive(e, &mut t, &mut p, start).unwrap();
                    p.report().clone()
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// The drones of `scn` after their own solves with `o`, not yet cooperating.
pub fn own_solves(scn: &Arc<Scenario>, o: &CoopOptions) -> Vec<Estimator> {
    setloc_coop::solve_epoch(
        scn,
        &CoopOptions {
            cooperate: false,
            ..o.clone()
        },
    )
    .unwrap()
    .drones
}
