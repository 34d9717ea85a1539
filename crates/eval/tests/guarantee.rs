//! The guarantee of fault-tolerant cooperation exactly under its stated assumption
//! (`setloc_eval::guarantee`): on simulated flights with wrong associations, NLOS ranges and
//! wrong boxes, every drone-epoch the assumption covers holds its truth after cooperation, in
//! every mode (own q = 0, 1, auto; neighbours 0, 1, a percentage, auto; with and without
//! too-long ranges tolerated, `--max-nlos-ranges`). The assumption is
//! not vacuous (most healthy drone-epochs meet it at these rates) and not loose: without
//! protection, healthy drones lose their truth, each of them outside the assumption.

use setloc_coop::{CoopOptions, FaultyNeighbours, NlosRanges};
use setloc_eval::{DroneEpoch, EvalOptions, evaluate_dataset};
use setloc_model::csp::{MaxOutliers, SolveOptions};
use setloc_model::{Dataset, FaultConfig, SimConfig, simulate};

fn dataset(drones: usize, seed: u64) -> Dataset {
    simulate(&SimConfig {
        drones,
        duration_s: 2.0,
        seed,
        faults: FaultConfig {
            wrong_association_rate: 0.1,
            nlos_rate: 0.1,
            wrong_box_rate: 0.1,
            ..FaultConfig::default()
        },
        ..SimConfig::default()
    })
    .unwrap()
}

fn records(
    ds: &Dataset,
    own: MaxOutliers,
    nbrs: FaultyNeighbours,
    nlos: NlosRanges,
) -> Vec<DroneEpoch> {
    let coop = CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            max_outliers: own,
            ..Default::default()
        },
        max_faulty_neighbours: nbrs,
        max_nlos_ranges: nlos,
        ..Default::default()
    };
    let k = ds.epochs[0].scenario.drones.len();
    let opts = EvalOptions {
        coop,
        fleet_sizes: vec![k],
        snapshots: vec![],
    };
    evaluate_dataset(ds, &opts, &|| ()).unwrap().records
}

#[test]
fn every_guaranteed_drone_epoch_holds_its_truth() {
    use FaultyNeighbours as F;
    let none = NlosRanges::Fixed(0);
    let modes = [
        (MaxOutliers::Fixed(0), F::Fixed(0), none),
        (MaxOutliers::Fixed(1), F::Fixed(1), none),
        (MaxOutliers::Auto, F::Percent(50), none),
        (MaxOutliers::Fixed(1), F::Auto, none),
        // the same with too-long ranges tolerated: modes[k + 4] widens modes[k]'s assumption
        (MaxOutliers::Fixed(0), F::Fixed(0), NlosRanges::Fixed(1)),
        (MaxOutliers::Fixed(1), F::Fixed(1), NlosRanges::Fixed(1)),
        (MaxOutliers::Auto, F::Percent(50), NlosRanges::Percent(34)),
        (MaxOutliers::Fixed(1), F::Auto, NlosRanges::Fixed(1)),
    ];
    let mut covered = [0; 8]; // guaranteed drone-epochs per mode
    let mut covered_local = [0; 8];
    for (drones, seed) in [(4, 1), (4, 2), (4, 3), (10, 4)] {
        let ds = dataset(drones, seed);
        for (m, &(own, nbrs, nlos)) in modes.iter().enumerate() {
            let recs = records(&ds, own, nbrs, nlos);
            let healthy = recs.iter().filter(|r| r.own_bounds_hold == Some(true));
            let guaranteed: Vec<&DroneEpoch> =
                recs.iter().filter(|r| r.guaranteed == Some(true)).collect();
            eprintln!(
                "{drones} drones, seed {seed}, own {own}, nbrs {nbrs}, nlos {nlos}: {} \
                 guaranteed of {} \
                 ({} healthy)",
                guaranteed.len(),
                recs.len(),
                healthy.count()
            );
            let local: Vec<&DroneEpoch> = recs
                .iter()
                .filter(|r| r.guaranteed_local == Some(true))
                .collect();
            eprintln!("  locally guaranteed: {}", local.len());
            for r in local {
                assert_eq!(
                    r.coop.contains_truth,
                    Some(true),
                    "{drones} drones seed {seed} own {own} nbrs {nbrs}: epoch {} drone {} \
                     locally guaranteed but lost its truth",
                    r.epoch,
                    r.id
                );
                covered_local[m] += 1;
            }
            for r in &guaranteed {
                assert_eq!(
                    r.coop.contains_truth,
                    Some(true),
                    "{drones} drones seed {seed} own {own} nbrs {nbrs}: epoch {} drone {} \
                     guaranteed but lost its truth",
                    r.epoch,
                    r.id
                );
            }
            covered[m] += guaranteed.len();
        }
    }
    assert!(
        covered.iter().all(|&n| n >= 10),
        "the assumption covers too little to test: {covered:?}"
    );
    assert!(
        covered_local.iter().zip(&covered).all(|(l, g)| l >= g),
        "the local guarantee covers less than the recursive one: {covered_local:?} {covered:?}"
    );
    // The flights have too-long ranges: tolerating them widens every assumption.
    assert!(
        (0..4).all(|k| covered[k + 4] > covered[k]),
        "too-long ranges tolerated, no more drone-epochs guaranteed: {covered:?}"
    );
}

#[test]
fn without_protection_healthy_drones_lose_their_truth_outside_the_assumption() {
    let (mut lost, mut lost_guaranteed) = (0, 0);
    for seed in 1..=3 {
        let ds = dataset(4, seed);
        for r in records(
            &ds,
            MaxOutliers::Fixed(0),
            FaultyNeighbours::Fixed(0),
            NlosRanges::Fixed(0),
        ) {
            if r.own_bounds_hold == Some(true) && r.coop.contains_truth == Some(false) {
                lost += 1;
                lost_guaranteed += usize::from(r.guaranteed == Some(true));
            }
        }
    }
    assert!(
        lost > 0,
        "no healthy drone lost its truth without protection"
    );
    assert_eq!(lost_guaranteed, 0);
}
