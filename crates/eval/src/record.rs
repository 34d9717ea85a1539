//! The per-drone-epoch record of the evaluation: one domain against the truth
//! ([`DomainEval::of`]), and one drone in one epoch for one fleet size, before and after
//! cooperation ([`DroneEpoch`]).
//!
//! **Width** of a horizontal domain: the width of its bounding box in the sense of interval
//! analysis, `max(w_x, w_y)` — the box width of the paper's SIVIA (Algorithm 1,
//! `width([x]) > ε`). The means of `w_x` and `w_y` are kept beside it.
//! **Error**: the horizontal distance between the centre of the `(x, y)` bounding box and the
//! true position (the paper's point estimate).
//! **Containment**: the truth `(x, y, yaw)` lies in some box of the domain.

use serde::{Deserialize, Serialize};
use setloc_interval::Interval;
use setloc_model::{DomainStatus, Pose};
use setloc_track::BoxVsTruth;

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
            let err = truth.map(|t| BoxVsTruth::of(hull, [t.x, t.y]).err);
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
    /// The final domain's status: `Empty` whenever it is empty (own solve or cooperation),
    /// otherwise which CSP gave the own domain (`Ok` or `BaseOnly`).
    pub status: DomainStatus,
    /// Ground truth: the image bounds of this drone are violated in this epoch.
    pub tracking_failure: bool,
    /// Ground truth: some drone of the fleet (this one included) has a tracking failure.
    pub fleet_failure: bool,
    /// Ground truth: every one of this drone's own measurements holds its bound — those of
    /// its own solve: z, roll, pitch, the priors, the base range, each image point
    /// ([`crate::truth`]); `None` if some truth is missing.
    pub own_bounds_hold: Option<bool>,
    /// Ground truth: how many of those measurements violate their bounds (`None` as above).
    pub n_bad_meas: Option<usize>,
    /// Ground truth: how many of its ranges to drones of the fleet violate their bounds.
    pub n_bad_ranges: Option<usize>,
    /// Ground truth: neighbours in the fleet whose range or box it cannot trust (a bad range,
    /// a neighbour whose own bounds do not hold, or one that sends a wrong box).
    pub n_faulty_neighbours: Option<usize>,
    /// Injected fault: this drone broadcast a wrong position box (its own domain unaffected).
    pub sent_wrong_box: bool,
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
    /// Ids of the neighbours this drone found inconsistent with its domain (fault-tolerant
    /// cooperation only, `setloc_coop::Estimator::suspected_neighbours`).
    pub suspected_neighbours: Vec<u32>,
    /// This drone's image domain was refuted by its neighbours: it fell back to base distance
    /// plus neighbours (`setloc_coop::Estimator::suspects_own_tracker`).
    pub suspects_own_tracker: bool,
    /// Detections against the injected truth ([`crate::detections`]): suspected neighbours
    /// whose constraint (box and distance) is wrong; `None` without truth.
    pub true_alarms: Option<usize>,
    /// Suspected neighbours whose constraint holds the truth.
    pub false_alarms: Option<usize>,
    /// Neighbours with a wrong constraint that were not suspected.
    pub missed_alarms: Option<usize>,
    /// Neighbours whose boxes cannot be judged (ended empty or fell back).
    pub unclear_neighbours: Option<usize>,
    /// With `suspects_own_tracker`: whether its own measurements really fail (`None` if it did
    /// not suspect its tracker).
    pub own_alarm_true: Option<bool>,
    /// A wrong non-empty own domain kept without suspecting the tracker.
    pub own_missed: Option<bool>,
    /// The own domain is covered by its solve's assumption: the unrelaxed measurements hold
    /// and at most the q it used of the others are wrong ([`crate::guarantee`]).
    pub own_covered: Option<bool>,
    /// The stated assumption of the cooperation's guarantee holds for this drone-epoch
    /// ([`crate::guarantee`]): its final domain must then hold the truth.
    pub guaranteed: Option<bool>,
    /// Covered, and at most the tolerated number of the neighbour constraints it received
    /// were wrong ([`crate::guarantee::local_guarantee`]): its final domain must hold the
    /// truth.
    pub guaranteed_local: Option<bool>,
    /// In some refinement its neighbours left no pose, so their boxes were dropped
    /// (`setloc_coop::Estimator::rejected_neighbours`).
    pub rejected_neighbours: bool,
    /// A paving of this drone (own solve or cooperation) stopped at its box budget: the
    /// domain is still an outer enclosure, coarser where the work was cut short
    /// (`setloc_coop::Estimator::budget_stopped`).
    #[serde(default)]
    pub budget_stopped: bool,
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

    #[test]
    fn a_truth_on_a_bound_is_inside_and_one_ulp_out_is_not() {
        // Bounds are closed: a truth exactly on any face of a box is in it (also yaw
        // through its 2π copies), and the next float beyond any face is out of it.
        let (x, y, w) = (iv(1.0, 2.0), iv(-0.5, 0.25), iv(-0.3, 0.4));
        let boxes = [[x, y, w]];
        let mid = [x.mid(), y.mid(), w.mid()];
        let inside = |p: [f64; 3]| {
            DomainEval::of(boxes, Some(&pose(p[0], p[1], p[2])))
                .contains_truth
                .unwrap()
        };
        for d in 0..3 {
            let b = [x, y, w][d];
            for (edge, beyond) in [(b.inf(), b.inf().next_down()), (b.sup(), b.sup().next_up())] {
                let mut p = mid;
                p[d] = edge;
                assert!(inside(p), "dimension {d} at its bound {edge}");
                p[d] = beyond;
                assert!(!inside(p), "dimension {d} one ulp beyond, at {beyond}");
            }
        }
        // yaw on a bound through its copy a turn away
        let tau = std::f64::consts::TAU;
        let yaw_box = [[x, y, iv(tau - 0.5, tau)]];
        let at = |yaw: f64| {
            DomainEval::of(yaw_box, Some(&pose(mid[0], mid[1], yaw)))
                .contains_truth
                .unwrap()
        };
        assert!(at(0.0), "yaw 0 is the box's upper bound 2π");
        assert!(at(-0.5), "yaw −0.5 is its lower bound 2π − 0.5");
        assert!(!at(1e-9), "just past 2π");
    }
}
