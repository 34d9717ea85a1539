//! The detections of fault-tolerant cooperation against the injected truth
//! ([`fleet_detections`]): per drone, which of its suspicions are true alarms, which are false
//! ones, and which wrong neighbours it missed.
//!
//! A neighbour's constraint is its broadcast box with the measured distance; it is **wrong**
//! when a box it sent misses its true position or the distance misses the true distance
//! (either makes the constraint exclude the truth). The boxes judged are the first one it sent
//! (its own domain's, before cooperation) and its final one: a domain only shrinks, except
//! when a drone suspects its own tracker and restarts from its base range — then its first
//! box may be wrong and its final one right, and a suspicion of the first is a true alarm.
//! (A box that shrinks from right to wrong and is then replaced by a right one again would
//! turn a true alarm into a false one: not seen in the tests.) A neighbour that never sent a
//! non-empty box (both empty) is neither suspected nor missed.
//!
//! A drone's suspicion of its **own** tracker is a true alarm when its own measurements do not
//! all hold their bounds, a false one when they do; it is *missed* when the drone kept a
//! non-empty own domain that does not contain the truth without suspecting it.

use setloc_coop::Estimator;
use setloc_interval::Interval;
use setloc_model::Scenario;

/// The detections of one drone (`None` fields: some truth is missing).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Detections {
    /// Suspected neighbours whose constraint is wrong.
    pub true_alarms: Option<usize>,
    /// Suspected neighbours whose constraint holds the truth.
    pub false_alarms: Option<usize>,
    /// Neighbours with a wrong constraint that were not suspected.
    pub missed: Option<usize>,
    /// The drone suspected its own tracker and its own measurements do not all hold (`true`)
    /// or do (`false`); `None` if it did not suspect it (or without truth).
    pub own_alarm_true: Option<bool>,
    /// A non-empty own domain without the truth, kept without suspecting the tracker.
    pub own_missed: Option<bool>,
}

fn contains(b: &[Interval; 3], p: [f64; 3]) -> bool {
    b.iter().zip(p).all(|(i, x)| i.contains(x))
}

/// What is known of one drone before cooperation, for [`fleet_detections`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OwnFacts {
    /// Its own measurements all hold their bounds (`None`: truth missing).
    pub own_hold: Option<bool>,
    /// Its own domain is non-empty and misses the truth (`None`: no truth).
    pub own_misses: Option<bool>,
    /// The first box it sent: its own domain's position hull, moved by any injected
    /// broadcast offset.
    pub first_box: [Interval; 3],
}

impl OwnFacts {
    /// The facts of a drone whose own solve gave `own`, against its truth `truth`, sending
    /// with `offset` (the dataset's `Epoch::broadcast_offset`) and `own_hold` from the truth.
    pub fn of(
        own: &setloc_model::csp::DroneDomain,
        truth: Option<&setloc_model::Pose>,
        offset: Option<[f64; 2]>,
        own_hold: Option<bool>,
    ) -> Self {
        let e = crate::DomainEval::of(own.boxes3(), truth);
        let [x, y, z] = own.position_hull();
        let first_box = match offset {
            Some([dx, dy]) if !x.is_empty() && !y.is_empty() => {
                [x + Interval::point(dx), y + Interval::point(dy), z]
            }
            _ => [x, y, z],
        };
        OwnFacts {
            own_hold,
            own_misses: e.contains_truth.map(|c| !c && e.boxes > 0),
            first_box,
        }
    }
}

/// The detections of every drone of `fleet` after cooperation on `sub`, with `facts[i]` of
/// drone `i` from before cooperation.
pub fn fleet_detections(
    sub: &Scenario,
    fleet: &[Estimator],
    facts: &[OwnFacts],
) -> Vec<Detections> {
    let truth: Vec<Option<[f64; 3]>> = sub
        .drones
        .iter()
        .map(|d| d.true_pose.map(|p| p.position()))
        .collect();
    // Per drone: did every box it sent hold its true position? `None`: it never sent a
    // non-empty box (both empty), or no truth.
    let box_holds: Vec<Option<bool>> = fleet
        .iter()
        .zip(&truth)
        .zip(facts)
        .map(|((e, t), f)| {
            let sent: Vec<[Interval; 3]> = [f.first_box, e.broadcast()]
                .into_iter()
                .filter(|b| b.iter().all(|i| !i.is_empty()))
                .collect();
            if sent.is_empty() {
                return None;
            }
            t.map(|t| sent.iter().all(|b| contains(b, t)))
        })
        .collect();
    let index = |id: u32| fleet.iter().position(|e| e.id() == id);
    fleet
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let suspected = e.suspected_neighbours();
            let neighbours = (|| {
                let me = truth[i]?;
                let (mut t, mut f, mut m) = (0, 0, 0);
                for n in e.neighbours() {
                    let j = index(n.id)?;
                    let other = truth[j]?;
                    let Some(holds) = box_holds[j] else {
                        continue; // nothing usable was sent
                    };
                    let d = (0..3)
                        .map(|a| (me[a] - other[a]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    let wrong = !holds || !n.d.contains(d);
                    match (suspected.contains(&n.id), wrong) {
                        (true, true) => t += 1,
                        (true, false) => f += 1,
                        (false, true) => m += 1,
                        (false, false) => {}
                    }
                }
                Some((t, f, m))
            })();
            let own_alarm_true = if e.suspects_own_tracker() {
                facts[i].own_hold.map(|h| !h)
            } else {
                None
            };
            Detections {
                true_alarms: neighbours.map(|n| n.0),
                false_alarms: neighbours.map(|n| n.1),
                missed: neighbours.map(|n| n.2),
                own_alarm_true,
                own_missed: facts[i].own_misses.map(|m| m && !e.suspects_own_tracker()),
            }
        })
        .collect()
}
