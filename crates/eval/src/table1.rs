//! Table 1 of the paper from the records: the means per fleet size and drone
//! ([`Table1::from_records`], [`CellStats`]).
//!
//! The guarantee only holds when every bound used holds — after cooperation, the bounds of
//! *every* drone of the fleet, since a neighbour's wrong box contracts the others — so the
//! containment rate counts the epochs where no drone of the fleet has a tracking failure; the
//! others are counted separately.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::record::DroneEpoch;

/// Running sums of one cell of Table 1.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Sums {
    epochs: usize,
    measured: usize,
    width: f64,
    wx: f64,
    wy: f64,
    with_err: usize,
    err: f64,
    own_measured: usize,
    own_width: f64,
    own_with_err: usize,
    own_err: f64,
    checked: usize,
    contained: usize,
    failures: usize,
    failures_contained: usize,
    boxes: usize,
    ms: f64,
    budget_stopped: usize,
}

impl Sums {
    fn add(&mut self, r: &DroneEpoch) {
        self.epochs += 1;
        self.budget_stopped += usize::from(r.budget_stopped);
        self.boxes += r.coop.boxes;
        self.ms += r.own_ms + r.coop_ms;
        if let (Some(w), Some(wx), Some(wy)) = (r.coop.width(), r.coop.wx, r.coop.wy) {
            self.measured += 1;
            self.width += w;
            self.wx += wx;
            self.wy += wy;
        }
        if let Some(e) = r.coop.err {
            self.with_err += 1;
            self.err += e;
        }
        if let Some(w) = r.own.width() {
            self.own_measured += 1;
            self.own_width += w;
        }
        if let Some(e) = r.own.err {
            self.own_with_err += 1;
            self.own_err += e;
        }
        if let Some(c) = r.coop.contains_truth {
            if r.fleet_failure {
                self.failures += 1;
                self.failures_contained += usize::from(c);
            } else {
                self.checked += 1;
                self.contained += usize::from(c);
            }
        }
    }
}

fn mean(sum: f64, n: usize) -> Option<f64> {
    (n > 0).then(|| sum / n as f64)
}

/// Statistics of one drone over a dataset for one fleet size (means over its epochs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellStats {
    /// Fleet size.
    pub fleet: usize,
    /// Drone id.
    pub id: u32,
    /// Epochs evaluated.
    pub epochs: usize,
    /// Epochs whose final domain is empty (excluded from the width and error means).
    pub empty: usize,
    /// Mean of `max(w_x, w_y)` after cooperation (Table 1a, m).
    pub mean_width: Option<f64>,
    /// Mean `w_x` after cooperation (m).
    pub mean_wx: Option<f64>,
    /// Mean `w_y` after cooperation (m).
    pub mean_wy: Option<f64>,
    /// Mean horizontal error of the hull centre after cooperation (Table 1b, m).
    pub mean_err: Option<f64>,
    /// Mean width of the own domain, before cooperation (m).
    pub own_mean_width: Option<f64>,
    /// Mean error of the own domain, before cooperation (m).
    pub own_mean_err: Option<f64>,
    /// Epochs without tracking failure in the fleet (where containment is guaranteed).
    pub checked: usize,
    /// Of those, epochs whose final domain contains the truth.
    pub contained: usize,
    /// `contained / checked`.
    pub containment: Option<f64>,
    /// Epochs with a tracking failure of some drone of the fleet.
    pub failure_epochs: usize,
    /// Of those, epochs whose final domain still contains the truth.
    pub failure_contained: usize,
    /// Mean number of boxes of the final domain.
    pub mean_boxes: f64,
    /// Mean time per epoch of this drone: own solve + its share of the cooperation (ms).
    pub mean_ms: f64,
    /// Epochs in which a paving of this drone stopped at its box budget (sound, coarser).
    #[serde(default)]
    pub budget_stopped: usize,
}

impl CellStats {
    fn from_sums(fleet: usize, id: u32, s: &Sums) -> Self {
        CellStats {
            fleet,
            id,
            epochs: s.epochs,
            empty: s.epochs - s.measured,
            mean_width: mean(s.width, s.measured),
            mean_wx: mean(s.wx, s.measured),
            mean_wy: mean(s.wy, s.measured),
            mean_err: mean(s.err, s.with_err),
            own_mean_width: mean(s.own_width, s.own_measured),
            own_mean_err: mean(s.own_err, s.own_with_err),
            checked: s.checked,
            contained: s.contained,
            containment: mean(s.contained as f64, s.checked),
            failure_epochs: s.failures,
            failure_contained: s.failures_contained,
            mean_boxes: mean(s.boxes as f64, s.epochs).unwrap_or(0.0),
            mean_ms: mean(s.ms, s.epochs).unwrap_or(0.0),
            budget_stopped: s.budget_stopped,
        }
    }
}

/// Table 1: one row per fleet size, one cell per drone of that fleet.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table1 {
    /// Rows: `(fleet size, cells of drones 0..k)`, by increasing fleet size.
    pub rows: Vec<(usize, Vec<CellStats>)>,
}

impl Table1 {
    /// Accumulates `records` (in the given order, so the sums do not depend on how they were
    /// computed).
    pub fn from_records<'a, I: IntoIterator<Item = &'a DroneEpoch>>(records: I) -> Self {
        let mut cells: BTreeMap<(usize, usize), (u32, Sums)> = BTreeMap::new();
        for r in records {
            cells
                .entry((r.fleet, r.index))
                .or_insert((r.id, Sums::default()))
                .1
                .add(r);
        }
        let mut rows: Vec<(usize, Vec<CellStats>)> = Vec::new();
        for ((fleet, _), (id, s)) in &cells {
            let cell = CellStats::from_sums(*fleet, *id, s);
            match rows.last_mut() {
                Some((k, v)) if k == fleet => v.push(cell),
                _ => rows.push((*fleet, vec![cell])),
            }
        }
        Table1 { rows }
    }

    /// The cell of fleet size `fleet`, drone index `index`.
    pub fn cell(&self, fleet: usize, index: usize) -> Option<&CellStats> {
        self.rows
            .iter()
            .find(|(k, _)| *k == fleet)
            .and_then(|(_, v)| v.get(index))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::DomainEval;
    use setloc_model::DomainStatus;

    fn record(fleet: usize, index: usize, w: f64, failure: bool, inside: bool) -> DroneEpoch {
        let d = DomainEval {
            boxes: 4,
            wx: Some(w),
            wy: Some(w / 2.0),
            err: Some(w / 10.0),
            contains_truth: Some(inside),
        };
        DroneEpoch {
            fleet,
            epoch: 0,
            t: 0.0,
            index,
            id: index as u32 + 1,
            status: DomainStatus::Ok,
            tracking_failure: failure,
            fleet_failure: failure,
            own_bounds_hold: Some(!failure),
            n_bad_meas: Some(usize::from(failure)),
            n_bad_ranges: Some(0),
            n_faulty_neighbours: Some(0),
            sent_wrong_box: false,
            blind: false,
            own: d,
            coop: d,
            own_ms: 2.0,
            coop_ms: 1.0,
            rounds: 1,
            suspected_neighbours: vec![],
            suspects_own_tracker: false,
            true_alarms: None,
            false_alarms: None,
            missed_alarms: None,
            unclear_neighbours: None,
            own_alarm_true: None,
            own_missed: None,
            own_covered: None,
            guaranteed: None,
            guaranteed_local: None,
            rejected_neighbours: false,
            budget_stopped: false,
        }
    }

    #[test]
    fn table_means_and_containment() {
        let recs = [
            record(1, 0, 1.0, false, true),
            record(1, 0, 3.0, true, false),
            record(2, 0, 0.5, false, true),
            record(2, 1, 0.2, false, false),
        ];
        let t = Table1::from_records(&recs);
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.rows[1].1.len(), 2);
        let c = t.cell(1, 0).unwrap();
        assert_eq!(c.mean_width, Some(2.0));
        assert_eq!(c.mean_wy, Some(1.0));
        assert_eq!((c.checked, c.contained, c.containment), (1, 1, Some(1.0)));
        assert_eq!((c.failure_epochs, c.failure_contained), (1, 0));
        assert_eq!((c.mean_boxes, c.mean_ms), (4.0, 3.0));
        assert_eq!(t.cell(2, 1).unwrap().containment, Some(0.0));
        assert!(t.cell(3, 0).is_none());
    }
}
