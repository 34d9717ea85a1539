//! [`evaluate_dataset`]: the fleet-size experiment of the paper's Section 4 (Table 1).
//!
//! For every epoch and every fleet size `k`, the first `k` drones cooperate
//! ([`sub_fleet`]: `drones[..k]` and the inter-distances among them). A
//! drone's own solve does not depend on the fleet, so each epoch solves every drone once and
//! runs one cooperation per fleet size from copies of those domains — the same result as
//! [`setloc_coop::solve_epoch`] on each sub-scenario, for a fraction of the cost.
//!
//! Epochs run in parallel (rayon); records come back in epoch order, so every statistic is
//! independent of the thread count (timings aside).

use crate::detections::{OwnFacts, fleet_detections};
use crate::guarantee::{fleet_guarantee, local_guarantee, own_covered};
use crate::record::{DomainEval, DroneEpoch};
use crate::select::sub_fleet;
use crate::truth::fleet_truth;
use rayon::prelude::*;
use setloc_coop::{CoopOptions, cooperate, estimators};
use setloc_ctc::PaverError;
use setloc_model::csp::{DroneDomain, solve_drone};
use setloc_model::result::{Box3, box3};
use setloc_model::{Dataset, DomainStatus, Epoch};
use std::sync::Arc;
use std::time::Instant;

/// Options of a dataset evaluation.
#[derive(Clone, Debug)]
pub struct EvalOptions {
    /// Solver and cooperation options (`cooperate` is ignored: both sides are measured).
    pub coop: CoopOptions,
    /// Fleet sizes `k`; sizes above the dataset's fleet are skipped.
    pub fleet_sizes: Vec<usize>,
    /// Epoch indices whose subpavings are kept ([`Snapshot`]) for pictures.
    pub snapshots: Vec<usize>,
}

/// How many drones of a fleet a [`Snapshot`] keeps (the first ones): a picture of more is
/// unreadable, and keeping every drone's boxes made the memory of a large evaluation grow
/// with the fleet (about 15 MB a drone at 1000 drones).
pub const SNAPSHOT_DRONES: usize = 8;

/// The `(x, y, yaw)` subpavings of one epoch and fleet size, before and after cooperation,
/// for the first [`SNAPSHOT_DRONES`] drones of the fleet.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Epoch index.
    pub epoch: usize,
    /// Epoch time (s).
    pub t: f64,
    /// Fleet size.
    pub fleet: usize,
    /// Per drone of the fleet, the first [`SNAPSHOT_DRONES`]: (id, status, boxes before
    /// cooperation, boxes after).
    pub drones: Vec<SnapshotDrone>,
}

/// One drone of a [`Snapshot`].
#[derive(Clone, Debug, PartialEq)]
pub struct SnapshotDrone {
    /// Drone id.
    pub id: u32,
    /// The status of the final domain (as [`DroneEpoch::status`]).
    pub status: DomainStatus,
    /// The own subpaving (before cooperation).
    pub before: Vec<Box3>,
    /// The subpaving after cooperation.
    pub after: Vec<Box3>,
}

/// The outcome of [`evaluate_dataset`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DatasetEval {
    /// One record per (epoch, fleet size, drone), in that order.
    pub records: Vec<DroneEpoch>,
    /// The kept subpavings, by epoch then fleet size.
    pub snapshots: Vec<Snapshot>,
}

fn boxes_of(d: &DroneDomain) -> Vec<Box3> {
    d.boxes3().filter_map(|b| box3(&b)).collect()
}

/// Evaluates epoch number `index` for every fleet size of `opts`.
pub fn evaluate_epoch(
    epoch: &Epoch,
    index: usize,
    opts: &EvalOptions,
) -> Result<DatasetEval, PaverError> {
    let scn = &epoch.scenario;
    let own: Vec<DroneDomain> = scn
        .drones
        .iter()
        .map(|d| solve_drone(scn, d, &opts.coop.solve, &[]))
        .collect::<Result<_, _>>()?;
    let keep = opts.snapshots.contains(&index);
    let mut out = DatasetEval::default();
    for &k in opts.fleet_sizes.iter().filter(|&&k| k >= 1) {
        if k > scn.drones.len() {
            continue;
        }
        let sub = Arc::new(sub_fleet(scn, k));
        let mut fleet = estimators(&sub, own[..k].to_vec(), &opts.coop);
        // an injected wrong broadcast box: moves what the drone sends, not its domain
        for (i, e) in fleet.iter_mut().enumerate() {
            e.set_broadcast_offset(epoch.broadcast_offset(i));
        }
        let start = Instant::now();
        let outcome = cooperate(&mut fleet, opts.coop.max_rounds)?;
        let coop_ms = start.elapsed().as_secs_f64() * 1e3;
        let failed = |i: usize| epoch.tracking_failure.get(i).copied().unwrap_or(false);
        let fleet_failure = (0..k).any(failed);
        // the ranges of the sub-fleet only: a drone outside it is no neighbour here
        let truths = fleet_truth(epoch, &sub);
        let facts: Vec<OwnFacts> = (0..k)
            .map(|i| {
                let truth = sub.drones[i].true_pose.as_ref();
                let hold = truths[i].bad_own.map(|n| n == 0);
                OwnFacts::of(&own[i], truth, epoch.broadcast_offset(i), hold)
            })
            .collect();
        let detections = fleet_detections(&sub, &fleet, &facts);
        let covered: Vec<Option<bool>> = (0..k).map(|i| own_covered(&own[i], &truths[i])).collect();
        let wrong_box: Vec<bool> = truths.iter().map(|t| t.sent_wrong_box).collect();
        let guaranteed = fleet_guarantee(
            &sub,
            &fleet,
            opts.coop.max_faulty_neighbours,
            opts.coop.max_nlos_ranges,
            &covered,
            &wrong_box,
        );
        for (i, (e, d)) in fleet.iter().zip(&own).enumerate() {
            let truth = sub.drones[i].true_pose.as_ref();
            let faults = truths[i];
            let det = detections[i];
            out.records.push(DroneEpoch {
                fleet: k,
                epoch: index,
                t: epoch.t,
                index: i,
                id: e.id(),
                status: e.domain.status,
                tracking_failure: failed(i),
                fleet_failure,
                own_bounds_hold: faults.bad_own.map(|n| n == 0),
                n_bad_meas: faults.bad_own,
                n_bad_ranges: faults.bad_ranges,
                n_faulty_neighbours: faults.faulty_neighbours,
                sent_wrong_box: faults.sent_wrong_box,
                blind: sub.drones[i].image.is_empty(),
                own: DomainEval::of(d.boxes3(), truth),
                coop: DomainEval::of(e.domain.boxes3(), truth),
                own_ms: d.solve_ms,
                coop_ms: coop_ms / k as f64,
                rounds: outcome.rounds,
                suspected_neighbours: e.suspected_neighbours().to_vec(),
                suspects_own_tracker: e.suspects_own_tracker(),
                true_alarms: det.true_alarms,
                false_alarms: det.false_alarms,
                missed_alarms: det.missed,
                unclear_neighbours: det.unclear,
                own_alarm_true: det.own_alarm_true,
                own_missed: det.own_missed,
                own_covered: covered[i],
                guaranteed: guaranteed[i],
                guaranteed_local: local_guarantee(
                    covered[i],
                    &det,
                    opts.coop.max_faulty_neighbours,
                    opts.coop.max_nlos_ranges,
                    e.neighbours().len(),
                ),
                rejected_neighbours: e.rejected_neighbours(),
                budget_stopped: e.budget_stopped(),
            });
        }
        if keep {
            out.snapshots.push(Snapshot {
                epoch: index,
                t: epoch.t,
                fleet: k,
                drones: fleet
                    .iter()
                    .zip(&own)
                    .take(SNAPSHOT_DRONES)
                    .map(|(e, d)| SnapshotDrone {
                        id: e.id(),
                        status: e.domain.status,
                        before: boxes_of(d),
                        after: boxes_of(&e.domain),
                    })
                    .collect(),
            });
        }
    }
    Ok(out)
}

/// Evaluates every epoch of `ds` (in parallel); `progress` is called once per finished epoch.
pub fn evaluate_dataset(
    ds: &Dataset,
    opts: &EvalOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<DatasetEval, PaverError> {
    let parts: Vec<DatasetEval> = ds
        .epochs
        .par_iter()
        .enumerate()
        .map(|(k, e)| {
            let r = evaluate_epoch(e, k, opts);
            progress();
            r
        })
        .collect::<Result<_, _>>()?;
    let mut out = DatasetEval::default();
    for p in parts {
        out.records.extend(p.records);
        out.snapshots.extend(p.snapshots);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use setloc_coop::solve_epoch;
    use setloc_model::csp::SolveOptions;
    use setloc_model::{SimConfig, simulate};

    #[test]
    fn matches_solve_epoch_on_sub_fleets() {
        let cfg = SimConfig {
            drones: 3,
            duration_s: 0.4,
            ..Default::default()
        };
        let ds = simulate(&cfg).unwrap();
        let coop = CoopOptions {
            solve: SolveOptions {
                eps: 0.05,
                yaw_eps: 0.05,
                ..Default::default()
            },
            ..Default::default()
        };
        let opts = EvalOptions {
            coop: coop.clone(),
            fleet_sizes: vec![1, 2, 3, 7],
            snapshots: vec![1],
        };
        let ev = evaluate_dataset(&ds, &opts, &|| ()).unwrap();
        assert_eq!(ev.records.len(), ds.epochs.len() * (1 + 2 + 3));
        assert_eq!(ev.snapshots.len(), 3);
        let e = &ds.epochs[1];
        for k in 1..=3 {
            let sub = Arc::new(sub_fleet(&e.scenario, k));
            let r = solve_epoch(&sub, &coop).unwrap();
            let snap = ev.snapshots.iter().find(|s| s.fleet == k).unwrap();
            for (est, s) in r.drones.iter().zip(&snap.drones) {
                assert_eq!(boxes_of(&est.domain), s.after);
            }
        }
    }
}
