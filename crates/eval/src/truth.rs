//! The ground truth of the faults of one fleet in one epoch ([`fleet_truth`]), for the
//! records: which drones' own measurements hold their bounds, which ranges do not, and which
//! neighbours send something a receiver cannot trust.
//!
//! A drone's **own** measurements are those of its own solve: altimeter, IMU, priors, the
//! range to the base, its image points. An inter-drone range is a measurement of the pair and
//! enters with the neighbour's box, so it is counted with the neighbours: a neighbour is
//! *faulty* for a drone when their range violates its bound, the neighbour's own measurements
//! do not all hold theirs (its box is then not guaranteed), or it broadcasts a wrong box.

use setloc_model::bounds_check::{Measurement, violated_bounds};
use setloc_model::{Epoch, Scenario};

/// The fault truth of one drone of a fleet (`None` fields: some truth is missing).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DroneTruth {
    /// Own measurements outside their bounds.
    pub bad_own: Option<usize>,
    /// Of those, the ones no solve relaxes (z, roll, pitch, the priors: the initial box).
    pub bad_fixed: Option<usize>,
    /// The range to the base is outside its bound.
    pub bad_base: Option<bool>,
    /// Its ranges to drones of the fleet outside their bounds.
    pub bad_ranges: Option<usize>,
    /// Neighbours in the fleet (with a measured range) that are faulty for it.
    pub faulty_neighbours: Option<usize>,
    /// It broadcasts a wrong box.
    pub sent_wrong_box: bool,
}

/// The truth of every drone of `sub` (the first drones of `epoch`'s scenario, with the ranges
/// among them).
pub fn fleet_truth(epoch: &Epoch, sub: &Scenario) -> Vec<DroneTruth> {
    let bad: Vec<Option<Vec<Measurement>>> = (0..sub.drones.len())
        .map(|i| violated_bounds(sub, i))
        .collect();
    let is_range = |m: &Measurement| matches!(m, Measurement::InterDist(_));
    let own_ok: Vec<Option<bool>> = bad
        .iter()
        .map(|b| b.as_ref().map(|b| b.iter().all(is_range)))
        .collect();
    let wrong_box: Vec<bool> = (0..sub.drones.len())
        .map(|i| epoch.broadcast_offset(i).is_some())
        .collect();
    let index = |id: u32| sub.drones.iter().position(|d| d.id == id);
    bad.iter()
        .enumerate()
        .map(|(i, b)| {
            let id = sub.drones[i].id;
            let faulty_neighbours = b.as_ref().and_then(|b| {
                let mut faulty: Vec<usize> = Vec::new();
                for (n, m) in sub.inter_dist.iter().enumerate() {
                    let other = match (m.i == id, m.j == id) {
                        (true, false) => m.j,
                        (false, true) => m.i,
                        _ => continue,
                    };
                    let j = index(other)?;
                    let range_bad = b.contains(&Measurement::InterDist(n));
                    if range_bad || !own_ok[j]? || wrong_box[j] {
                        faulty.push(j);
                    }
                }
                faulty.sort_unstable();
                faulty.dedup();
                Some(faulty.len())
            });
            let fixed = |m: &&Measurement| {
                !matches!(
                    m,
                    Measurement::InterDist(_) | Measurement::Image(_) | Measurement::BaseRange(_)
                )
            };
            DroneTruth {
                bad_own: b
                    .as_ref()
                    .map(|b| b.iter().filter(|m| !is_range(m)).count()),
                bad_fixed: b.as_ref().map(|b| b.iter().filter(fixed).count()),
                bad_base: b
                    .as_ref()
                    .map(|b| b.iter().any(|m| matches!(m, Measurement::BaseRange(_)))),
                bad_ranges: b.as_ref().map(|b| b.iter().filter(|m| is_range(m)).count()),
                faulty_neighbours,
                sent_wrong_box: wrong_box[i],
            }
        })
        .collect()
}

/// The true position of every drone of `sub` (`None` without a true pose).
pub(crate) fn true_positions(sub: &Scenario) -> Vec<Option<[f64; 3]>> {
    sub.drones
        .iter()
        .map(|d| d.true_pose.map(|p| p.position()))
        .collect()
}

/// The Euclidean distance between two true positions: the value a range's bound must hold
/// (a judgement of the data, not an enclosure).
pub(crate) fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}
