//! Evaluation metrics of the paper's Table 1, as pure data and accumulation (no solving, no
//! printing).
//!
//! * [`DomainEval::of`]: one domain (its `(x, y, yaw)` boxes) against the truth — box count,
//!   hull widths, horizontal error of the hull centre, containment of the truth.
//! * [`DroneEpoch`]: one drone in one epoch for one fleet size, before and after cooperation.
//! * [`Table1::from_records`]: the means per fleet size and drone ([`CellStats`]).
//! * [`sub_fleet`], [`pick_snapshots`]: the fleet-size sub-scenarios and the epochs worth a
//!   picture.
//!
//! **Width** of a horizontal domain: the width of its bounding box in the sense of interval
//! analysis, `max(w_x, w_y)` — the box width of the paper's SIVIA (Algorithm 1,
//! `width([x]) > ε`). The means of `w_x` and `w_y` are kept beside it.
//! **Error**: the horizontal distance between the centre of the `(x, y)` bounding box and the
//! true position (the paper's point estimate).
//! **Containment**: the truth `(x, y, yaw)` lies in some box of the domain. The guarantee only
//! holds when every bound used holds — after cooperation, the bounds of *every* drone of the
//! fleet, since a neighbour's wrong box contracts the others — so the containment rate counts
//! the epochs where no drone of the fleet has a tracking failure; the others are counted
//! separately.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use setloc_interval::Interval;

use crate::dataset::Dataset;
use crate::frames::Pose;
use crate::result::DomainStatus;
use crate::scenario::Scenario;

/// Metrics of one horizontal domain against the truth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DomainEval {
    /// Number of boxes of the subpaving.
    pub boxes: usize,
    /// Width of the x-projection of the hull (m); `None` if the domain is empty.
    pub wx: Option<f64>,
    /// Width of the y-projection of the hull (m); `None` if empty.
    pub wy: Option<f64>,
    /// Horizontal distance from the hull centre to the truth (m); `None` if empty or no truth.
    pub err: Option<f64>,
    /// The truth `(x, y, yaw)` lies in a box (yaw also modulo 2π); `None` without truth.
    pub contains_truth: Option<bool>,
}

impl DomainEval {
    /// Evaluates the domain made of `boxes` (over `(x, y, yaw)`) against `truth`.
    pub fn of<I: IntoIterator<Item = [Interval; 3]>>(boxes: I, truth: Option<&Pose>) -> Self {
        let mut n = 0;
        let mut hull = [Interval::EMPTY; 2];
        let mut inside = false;
        for b in boxes {
            if b.iter().any(|i| i.is_empty()) {
                continue;
            }
            n += 1;
            hull[0] = hull[0].convex_hull(b[0]);
            hull[1] = hull[1].convex_hull(b[1]);
            if let Some(t) = truth {
                let yaw = [
                    t.yaw,
                    t.yaw - std::f64::consts::TAU,
                    t.yaw + std::f64::consts::TAU,
                ];
                inside |= b[0].contains(t.x)
                    && b[1].contains(t.y)
                    && yaw.iter().any(|&y| b[2].contains(y));
            }
        }
        let (wx, wy, err) = if n == 0 {
            (None, None, None)
        } else {
            let err = truth.map(|t| (hull[0].mid() - t.x).hypot(hull[1].mid() - t.y));
            (Some(hull[0].wid()), Some(hull[1].wid()), err)
        };
        DomainEval {
            boxes: n,
            wx,
            wy,
            err,
            contains_truth: truth.map(|_| inside),
        }
    }

    /// `max(w_x, w_y)`, the bounding-box width of Table 1 (`None` if empty).
    pub fn width(&self) -> Option<f64> {
        Some(self.wx?.max(self.wy?))
    }
}

/// One drone in one epoch, for one fleet size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DroneEpoch {
    /// Fleet size `k` (the first `k` drones cooperate).
    pub fleet: usize,
    /// Epoch index in the dataset.
    pub epoch: usize,
    /// Epoch time (s).
    pub t: f64,
    /// Drone index in the scenario (`0..k`).
    pub index: usize,
    /// Drone id.
    pub id: u32,
    /// Which CSP gave the own domain.
    pub status: DomainStatus,
    /// Ground truth: the image bounds of this drone are violated in this epoch.
    pub tracking_failure: bool,
    /// Ground truth: some drone of the fleet (this one included) has a tracking failure.
    pub fleet_failure: bool,
    /// No image point at all.
    pub blind: bool,
    /// The own domain (before cooperation).
    pub own: DomainEval,
    /// The domain after cooperation.
    pub coop: DomainEval,
    /// Wall time of the own solve (ms).
    pub own_ms: f64,
    /// This drone's share of the cooperation wall time (fleet time / k, ms).
    pub coop_ms: f64,
    /// Cooperation rounds of the fleet in this epoch.
    pub rounds: u32,
}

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
}

impl Sums {
    fn add(&mut self, r: &DroneEpoch) {
        self.epochs += 1;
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

/// The scenario of the first `k` drones: `drones[..k]` and the inter-distances among them.
pub fn sub_fleet(scn: &Scenario, k: usize) -> Scenario {
    let drones = scn.drones[..k.min(scn.drones.len())].to_vec();
    let inter_dist = scn
        .inter_dist
        .iter()
        .filter(|m| drones.iter().any(|d| d.id == m.i) && drones.iter().any(|d| d.id == m.j))
        .copied()
        .collect();
    Scenario {
        drones,
        inter_dist,
        ..scn.clone()
    }
}

/// Up to `n` epoch indices worth a picture, in time order: the first epoch where every drone
/// sees landmarks and tracks them correctly, the worst epoch (most drones blind or with a
/// tracking failure) among those where the first drone is blind (the paper's Figure 6), then the
/// other worst epochs, spread in time (at least a tenth of the flight apart when possible).
pub fn pick_snapshots(ds: &Dataset, n: usize) -> Vec<usize> {
    let len = ds.epochs.len();
    if len == 0 || n == 0 {
        return Vec::new();
    }
    let n = n.min(len);
    let troubled = |k: usize| {
        let e = &ds.epochs[k];
        e.scenario
            .drones
            .iter()
            .enumerate()
            .filter(|(i, d)| d.image.is_empty() || e.tracking_failure.get(*i) == Some(&true))
            .count()
    };
    let first_blind = |k: usize| {
        ds.epochs[k]
            .scenario
            .drones
            .first()
            .is_some_and(|d| d.image.is_empty())
    };
    let mut picked = vec![(0..len).find(|&k| troubled(k) == 0).unwrap_or(0)];
    let mut worst: Vec<usize> = (0..len).collect();
    worst.sort_by_key(|&k| (std::cmp::Reverse(troubled(k)), k));
    if n > 1
        && let Some(&k) = worst
            .iter()
            .find(|&&k| first_blind(k) && !picked.contains(&k))
    {
        picked.push(k);
    }
    let gap = (len / 10).max(1);
    for (min_gap, any) in [(gap, false), (1, false), (1, true)] {
        for &k in &worst {
            if picked.len() >= n {
                break;
            }
            if (any || troubled(k) > 0) && picked.iter().all(|&p| p.abs_diff(k) >= min_gap) {
                picked.push(k);
            }
        }
    }
    picked.sort_unstable();
    picked
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iv(lo: f64, hi: f64) -> Interval {
        Interval::new(lo, hi)
    }

    fn pose(x: f64, y: f64, yaw: f64) -> Pose {
        Pose {
            x,
            y,
            z: 1.0,
            roll: 0.0,
            pitch: 0.0,
            yaw,
        }
    }

    #[test]
    fn domain_metrics() {
        let boxes = [
            [iv(0.0, 1.0), iv(0.0, 0.5), iv(0.0, 0.1)],
            [iv(1.0, 2.0), iv(0.0, 0.5), iv(0.0, 0.1)],
        ];
        let e = DomainEval::of(boxes, Some(&pose(1.5, 0.25, 0.05)));
        assert_eq!(e.boxes, 2);
        let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-12;
        assert!(close(e.wx, 2.0) && close(e.wy, 0.5) && close(e.width(), 2.0));
        assert!(close(e.err, 0.5));
        assert_eq!(e.contains_truth, Some(true));
        let e = DomainEval::of(boxes, Some(&pose(1.5, 0.25, 0.2)));
        assert_eq!(e.contains_truth, Some(false));
        let e = DomainEval::of([], Some(&pose(0.0, 0.0, 0.0)));
        assert_eq!((e.boxes, e.width(), e.err), (0, None, None));
        assert_eq!(e.contains_truth, Some(false));
    }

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
            blind: false,
            own: d,
            coop: d,
            own_ms: 2.0,
            coop_ms: 1.0,
            rounds: 1,
        }
    }

    #[test]
    fn snapshots_include_a_blind_first_drone() {
        let ds = crate::simulate(&crate::SimConfig {
            duration_s: 8.0,
            ..Default::default()
        })
        .unwrap();
        let p = pick_snapshots(&ds, 4);
        assert_eq!(p.len(), 4);
        assert!(p.windows(2).all(|w| w[0] < w[1]));
        assert!(
            p.iter()
                .any(|&k| ds.epochs[k].scenario.drones[0].image.is_empty())
        );
        assert!(
            ds.epochs[p[0]]
                .scenario
                .drones
                .iter()
                .all(|d| !d.image.is_empty())
        );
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
