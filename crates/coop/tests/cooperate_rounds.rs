//! `cooperate` wakes only the drones with a neighbour that moved and keeps the sent boxes: the
//! same fixed point, box for box and bit for bit, as the plain round-based iteration over the
//! whole fleet (written out below, as `cooperate` was before), on the Codac fleet and on
//! simulated room and tiled fleets, plain and fault-tolerant.

use rayon::prelude::*;
use setloc_coop::*;
use setloc_ctc::PaverError;
use setloc_interval::Interval;
use setloc_model::csp::{SolveOptions, solve_drone};
use setloc_model::{Scenario, SimConfig, simulate};
use std::sync::Arc;

/// The reference: every round, every drone's box recomputed, every drone with a neighbour that
/// changed refined with all its neighbours' boxes.
fn cooperate_by_rounds(
    fleet: &mut [Estimator],
    max_rounds: u32,
) -> Result<FleetOutcome, PaverError> {
    let ids: Vec<u32> = fleet.iter().map(|e| e.id()).collect();
    let nbr_index: Vec<Vec<usize>> = fleet
        .iter()
        .map(|e| {
            e.neighbours()
                .iter()
                .filter_map(|n| ids.iter().position(|&id| id == n.id))
                .collect()
        })
        .collect();
    let mut changed = vec![true; fleet.len()];
    let mut outcome = FleetOutcome {
        messages: fleet.len(),
        ..Default::default()
    };
    loop {
        if !changed.iter().any(|&c| c) {
            return Ok(outcome);
        }
        if outcome.rounds >= max_rounds {
            outcome.truncated = true;
            return Ok(outcome);
        }
        let boxes: Vec<[Interval; 3]> = fleet.iter().map(|e| e.broadcast()).collect();
        let next: Vec<bool> = fleet
            .par_iter_mut()
            .zip(nbr_index.par_iter())
            .map(|(e, nbrs)| {
                if !nbrs.iter().any(|&j| changed[j]) {
                    return Ok(false);
                }
                let all: Vec<(u32, [Interval; 3])> =
                    nbrs.iter().map(|&j| (ids[j], boxes[j])).collect();
                e.refine(&all)
            })
            .collect::<Result<_, _>>()?;
        if next.iter().any(|&c| c) {
            outcome.rounds += 1;
            outcome.messages += next.iter().filter(|&&c| c).count();
        }
        changed = next;
    }
}

fn bits(e: &Estimator) -> Vec<u64> {
    e.domain
        .boxes3()
        .flatten()
        .flat_map(|i| [i.inf().to_bits(), i.sup().to_bits()])
        .collect()
}

/// Runs both on the own solves of `scn` and asserts the same outcome and domains.
fn same_fixed_point(scn: &Arc<Scenario>, opts: &CoopOptions, max_rounds: u32) {
    let domains: Vec<_> = (scn.drones.iter())
        .map(|d| solve_drone(scn, d, &opts.solve, &[]).unwrap())
        .collect();
    let mut a = estimators(scn, domains.clone(), opts);
    let mut b = estimators(scn, domains, opts);
    let oa = cooperate(&mut a, max_rounds).unwrap();
    let ob = cooperate_by_rounds(&mut b, max_rounds).unwrap();
    assert_eq!(oa, ob);
    assert!(oa.rounds > 0, "the cooperation did something");
    for (ea, eb) in a.iter().zip(&b) {
        assert_eq!(ea.domain.status, eb.domain.status, "drone {}", ea.id());
        assert_eq!(bits(ea), bits(eb), "drone {}", ea.id());
        assert_eq!(ea.suspected_neighbours(), eb.suspected_neighbours());
    }
}

fn options(faulty: FaultyNeighbours) -> CoopOptions {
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

fn epoch(cfg: SimConfig, k: usize) -> Arc<Scenario> {
    let ds = simulate(&SimConfig {
        duration_s: (k + 1) as f64 / cfg.rate_hz,
        ..cfg
    })
    .unwrap();
    Arc::new(ds.epochs[k].scenario.clone())
}

#[test]
fn the_codac_fleet_reaches_the_same_fixed_point() {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    let scn = Arc::new(Scenario::from_path(p).unwrap());
    same_fixed_point(&scn, &options(FaultyNeighbours::Fixed(0)), 100);
    same_fixed_point(&scn, &options(FaultyNeighbours::Fixed(1)), 100);
    // Truncated after one round: the same partial state too.
    same_fixed_point(&scn, &options(FaultyNeighbours::Fixed(0)), 1);
}

#[test]
fn simulated_room_and_tiled_fleets_reach_the_same_fixed_point() {
    let room = SimConfig {
        drones: 10,
        comm_range_m: 2.6,
        ..SimConfig::default()
    };
    // Epoch 30 (t = 6 s): drone R1 blind, on its base range and neighbours.
    same_fixed_point(&epoch(room, 30), &options(FaultyNeighbours::Fixed(0)), 100);
    let tiled = SimConfig {
        drones: 36,
        ..SimConfig::default().tiled()
    };
    same_fixed_point(
        &epoch(tiled.clone(), 30),
        &options(FaultyNeighbours::Fixed(0)),
        100,
    );
    same_fixed_point(&epoch(tiled, 3), &options(FaultyNeighbours::Auto), 100);
}
