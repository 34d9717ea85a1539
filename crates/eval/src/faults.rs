//! Table 2, the fault summary ([`FaultSummary::from_records`]): per fleet size, the drone-epochs
//! whose own measurements all hold their bounds (*healthy*, [`DroneEpoch::own_bounds_hold`])
//! apart from the others (*faulty*), after cooperation.
//!
//! The guarantee promises the truth inside every healthy drone's domain only if every
//! neighbour is healthy too and sends its true box; Table 2 shows what is left of it when they
//! are not: healthy containment below 100 % is damage done by the neighbours. The width cost
//! of robustness is the healthy mean width against the own solves' (before cooperation).
//!
//! The detections of fault-tolerant cooperation are counted against the injected truth
//! ([`crate::detections`]): suspicions of neighbours whose constraint is wrong (true alarms) or
//! holds the truth (false alarms), wrong neighbours not suspected (missed), and likewise for a
//! drone's suspicion of its own tracker. A drone-epoch without a truth
//! (`own_bounds_hold = None`) is counted in neither group.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::record::DroneEpoch;

/// One row of Table 2: one fleet size, all its drones and epochs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FaultRow {
    /// Fleet size.
    pub fleet: usize,
    /// Drone-epochs whose own measurements all hold their bounds.
    pub healthy: usize,
    /// Of those, final domains containing the truth.
    pub healthy_contained: usize,
    /// `healthy_contained / healthy`.
    pub healthy_containment: Option<f64>,
    /// Of those, empty final domains.
    pub healthy_empty: usize,
    /// Healthy drone-epochs whose inter-drone ranges hold their bounds too: all the drone's
    /// own measurements, its UWB ranges to the neighbours included.
    pub healthy_ranges: usize,
    /// Of those, final domains containing the truth.
    pub healthy_ranges_contained: usize,
    /// Mean width `max(wx, wy)` of the healthy non-empty final domains (m).
    pub healthy_mean_width: Option<f64>,
    /// Mean width of the same drone-epochs' own domains, before cooperation (m).
    pub healthy_own_mean_width: Option<f64>,
    /// Drone-epochs with some measurement outside its bound.
    pub faulty: usize,
    /// Of those, final domains containing the truth.
    pub faulty_contained: usize,
    /// `faulty_contained / faulty`.
    pub faulty_containment: Option<f64>,
    /// Of those, empty final domains.
    pub faulty_empty: usize,
    /// Drone-epochs that broadcast a wrong box (healthy or not).
    pub sent_wrong_box: usize,
    /// Mean time per drone and epoch: own solve + share of the cooperation (ms).
    pub mean_ms: f64,
    /// Suspicions of a neighbour whose constraint (box and distance) is wrong.
    pub true_alarms: usize,
    /// Suspicions of a neighbour whose constraint holds the truth.
    pub false_alarms: usize,
    /// Wrong neighbour constraints not suspected.
    pub missed_alarms: usize,
    /// Suspicions of the own tracker by a drone whose own measurements do not all hold.
    pub own_true_alarms: usize,
    /// Suspicions of the own tracker by a healthy drone.
    pub own_false_alarms: usize,
    /// Wrong non-empty own domains kept without suspicion.
    pub own_missed: usize,
    /// Drone-epochs for which the stated assumption of the guarantee holds
    /// ([`crate::guarantee`]).
    pub guaranteed: usize,
    /// Of those, final domains containing the truth (all of them, by the guarantee).
    pub guaranteed_contained: usize,
    /// Drone-epochs under the local guarantee (covered, at most the tolerated number of
    /// wrong constraints received).
    pub guaranteed_local: usize,
    /// Of those, final domains containing the truth (all of them).
    pub guaranteed_local_contained: usize,
    /// Healthy drone-epochs outside the assumption (too many untrusted neighbours, or an own
    /// solve that fell back or used too small a q).
    pub healthy_unguaranteed: usize,
    /// Drone-epochs in which a paving stopped at its box budget (sound, coarser sets).
    #[serde(default)]
    pub budget_stopped: usize,
}

#[derive(Default)]
struct Sums {
    row: FaultRow,
    width: (f64, usize),
    own_width: (f64, usize),
    ms: (f64, usize),
}

impl Sums {
    fn add(&mut self, r: &DroneEpoch) {
        let row = &mut self.row;
        self.ms = (self.ms.0 + r.own_ms + r.coop_ms, self.ms.1 + 1);
        row.sent_wrong_box += usize::from(r.sent_wrong_box);
        row.budget_stopped += usize::from(r.budget_stopped);
        row.true_alarms += r.true_alarms.unwrap_or(0);
        row.false_alarms += r.false_alarms.unwrap_or(0);
        row.missed_alarms += r.missed_alarms.unwrap_or(0);
        row.own_true_alarms += usize::from(r.own_alarm_true == Some(true));
        row.own_false_alarms += usize::from(r.own_alarm_true == Some(false));
        row.own_missed += usize::from(r.own_missed == Some(true));
        if r.guaranteed == Some(true) {
            row.guaranteed += 1;
            row.guaranteed_contained += usize::from(r.coop.contains_truth == Some(true));
        }
        if r.guaranteed_local == Some(true) {
            row.guaranteed_local += 1;
            row.guaranteed_local_contained += usize::from(r.coop.contains_truth == Some(true));
        }
        row.healthy_unguaranteed +=
            usize::from(r.own_bounds_hold == Some(true) && r.guaranteed != Some(true));
        let contained = usize::from(r.coop.contains_truth == Some(true));
        let empty = usize::from(r.coop.boxes == 0);
        match r.own_bounds_hold {
            Some(true) => {
                row.healthy += 1;
                row.healthy_contained += contained;
                row.healthy_empty += empty;
                if r.n_bad_ranges == Some(0) {
                    row.healthy_ranges += 1;
                    row.healthy_ranges_contained += contained;
                }
                if let Some(w) = r.coop.width() {
                    self.width = (self.width.0 + w, self.width.1 + 1);
                }
                if let Some(w) = r.own.width() {
                    self.own_width = (self.own_width.0 + w, self.own_width.1 + 1);
                }
            }
            Some(false) => {
                row.faulty += 1;
                row.faulty_contained += contained;
                row.faulty_empty += empty;
            }
            None => {}
        }
    }

    fn finish(mut self, fleet: usize) -> FaultRow {
        let mean = |(sum, n): (f64, usize)| (n > 0).then(|| sum / n as f64);
        let r = &mut self.row;
        r.fleet = fleet;
        r.healthy_containment = mean((r.healthy_contained as f64, r.healthy));
        r.faulty_containment = mean((r.faulty_contained as f64, r.faulty));
        r.healthy_mean_width = mean(self.width);
        r.healthy_own_mean_width = mean(self.own_width);
        r.mean_ms = mean(self.ms).unwrap_or(0.0);
        self.row
    }
}

/// Table 2: one row per fleet size, by increasing size.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FaultSummary {
    /// The rows.
    pub rows: Vec<FaultRow>,
}

impl FaultSummary {
    /// Accumulates `records` (in the given order).
    pub fn from_records<'a, I: IntoIterator<Item = &'a DroneEpoch>>(records: I) -> Self {
        let mut sums: BTreeMap<usize, Sums> = BTreeMap::new();
        for r in records {
            sums.entry(r.fleet).or_default().add(r);
        }
        FaultSummary {
            rows: sums.into_iter().map(|(k, s)| s.finish(k)).collect(),
        }
    }

    /// The row of fleet size `fleet`.
    pub fn row(&self, fleet: usize) -> Option<&FaultRow> {
        self.rows.iter().find(|r| r.fleet == fleet)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::DomainEval;
    use setloc_model::DomainStatus;

    fn record(fleet: usize, holds: Option<bool>, width: Option<f64>, inside: bool) -> DroneEpoch {
        let d = DomainEval {
            boxes: usize::from(width.is_some()),
            wx: width,
            wy: width.map(|w| w / 2.0),
            err: width.map(|_| 0.0),
            contains_truth: Some(inside),
        };
        DroneEpoch {
            fleet,
            epoch: 0,
            t: 0.0,
            index: 0,
            id: 1,
            status: if width.is_some() {
                DomainStatus::Ok
            } else {
                DomainStatus::Empty
            },
            tracking_failure: false,
            fleet_failure: false,
            own_bounds_hold: holds,
            n_bad_meas: holds.map(|h| usize::from(!h)),
            n_bad_ranges: Some(0),
            n_faulty_neighbours: Some(0),
            sent_wrong_box: holds == Some(true) && !inside,
            suspected_neighbours: Vec::new(),
            suspects_own_tracker: holds == Some(false),
            true_alarms: Some(2),
            false_alarms: Some(1),
            missed_alarms: Some(usize::from(!inside)),
            unclear_neighbours: Some(0),
            own_alarm_true: (holds == Some(false)).then_some(true),
            own_missed: Some(holds == Some(true) && width.is_none()),
            own_covered: holds,
            guaranteed: holds.map(|h| h && inside),
            guaranteed_local: holds,
            rejected_neighbours: false,
            budget_stopped: false,
            blind: false,
            own: DomainEval {
                wx: Some(1.0),
                wy: Some(1.0),
                ..d
            },
            coop: d,
            own_ms: 1.0,
            coop_ms: 0.5,
            rounds: 1,
        }
    }

    #[test]
    fn healthy_and_faulty_counted_apart() {
        let with_bad_range = |mut r: DroneEpoch| {
            r.n_bad_ranges = Some(1);
            r
        };
        let recs = [
            record(4, Some(true), Some(0.2), true),
            record(4, Some(true), Some(0.4), false),
            with_bad_range(record(4, Some(true), None, false)),
            record(4, Some(false), Some(3.0), true),
            record(4, Some(false), None, false),
            record(4, None, Some(9.0), true),
            record(1, Some(false), Some(1.0), false),
        ];
        let t = FaultSummary::from_records(&recs);
        assert_eq!(t.rows.iter().map(|r| r.fleet).collect::<Vec<_>>(), [1, 4]);
        let r = t.row(4).unwrap();
        assert_eq!((r.healthy, r.healthy_contained, r.healthy_empty), (3, 1, 1));
        // The first two healthy records' ranges hold, the third has a bad one.
        assert_eq!((r.healthy_ranges, r.healthy_ranges_contained), (2, 1));
        assert_eq!((r.faulty, r.faulty_contained, r.faulty_empty), (2, 1, 1));
        assert_eq!(r.healthy_containment, Some(1.0 / 3.0));
        assert_eq!(r.faulty_containment, Some(0.5));
        assert!((r.healthy_mean_width.unwrap() - 0.3).abs() < 1e-12);
        assert_eq!(r.healthy_own_mean_width, Some(1.0));
        assert_eq!((r.sent_wrong_box, r.mean_ms), (2, 1.5));
        assert_eq!((r.true_alarms, r.false_alarms, r.missed_alarms), (12, 6, 3));
        assert_eq!(
            (r.own_true_alarms, r.own_false_alarms, r.own_missed),
            (2, 0, 1)
        );
        let r = t.row(1).unwrap();
        assert_eq!((r.healthy, r.healthy_containment, r.faulty), (0, None, 1));
    }
}
