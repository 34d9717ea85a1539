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
//! A neighbour whose domain ended empty (it lost the truth on the way) or fell back, with a
//! right first and last box, sent boxes in between that cannot be judged: it is *unclear*,
//! neither alarm nor miss (and counts as wrong for [`crate::guarantee::local_guarantee`]). A
//! neighbour that never sent a non-empty box is neither suspected nor missed.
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
    /// Neighbours whose boxes cannot be judged from the first and last (suspected or not).
    pub unclear: Option<usize>,
    /// Of the wrong neighbours (alarms or misses), those whose boxes were all right and whose
    /// distance is too long (the true distance below its bound, as a non-line-of-sight range):
    /// they break only the lower half of their constraint.
    pub too_long: Option<usize>,
    /// The drone suspected its own tracker and its own measurements do not all hold (`true`)
    /// or do (`false`); `None` if it did not suspect it (or without truth).
    pub own_alarm_true: Option<bool>,
    /// A non-empty own domain without the truth, kept without suspecting the tracker.
    pub own_missed: Option<bool>,
}

fn contains(b: &[Interval; 3], p: [f64; 3]) -> bool {
    b.iter().zip(p).all(|(i, x)| i.contains(x))
}

fn is_empty(b: &[Interval; 3]) -> bool {
    b.iter().any(|i| i.is_empty())
}

/// What a drone's boxes over the rounds were, judged from the first and the last.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sent {
    /// Nothing usable (an empty own domain).
    Nothing,
    /// Every box held the truth: the first and the last did, and the domain only shrank
    /// in between (no fallback).
    Right,
    /// A box sent (the first or the last) missed the truth.
    Wrong,
    /// The first box held the truth and the boxes in between are unknown: the domain ended
    /// empty (it lost the truth on the way) or was replaced by a fallback.
    Unclear,
}

fn judge(first: &[Interval; 3], last: &[Interval; 3], fell_back: bool, t: [f64; 3]) -> Sent {
    if is_empty(first) {
        return Sent::Nothing; // a domain never grows back from empty
    }
    if !contains(first, t) || (!is_empty(last) && !contains(last, t)) {
        return Sent::Wrong;
    }
    if is_empty(last) || fell_back {
        Sent::Unclear
    } else {
        Sent::Right
    }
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
        let first_box = Estimator::offset_box(own.position_hull(), offset);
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
    let truth = crate::truth::true_positions(sub);
    let sent: Vec<Option<Sent>> = fleet
        .iter()
        .zip(&truth)
        .zip(facts)
        .map(|((e, t), f)| {
            Some(judge(
                &f.first_box,
                &e.broadcast(),
                e.suspects_own_tracker(),
                (*t)?,
            ))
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
                let (mut t, mut f, mut m, mut u, mut long) = (0, 0, 0, 0, 0);
                for n in e.neighbours() {
                    let j = index(n.id)?;
                    let other = truth[j]?;
                    let d = crate::truth::distance(me, other);
                    let state = match sent[j]? {
                        Sent::Nothing => continue,
                        s if !n.d.contains(d) => {
                            // too long as the guarantee judges it: an empty bound is not
                            // (its upper half fails too)
                            long += usize::from(
                                s == Sent::Right
                                    && crate::guarantee::judge_range(n.d, d)
                                        == crate::guarantee::Range::TooLong,
                            );
                            Sent::Wrong
                        }
                        s => s,
                    };
                    match (suspected.contains(&n.id), state) {
                        (true, Sent::Wrong) => t += 1,
                        (true, Sent::Right) => f += 1,
                        (false, Sent::Wrong) => m += 1,
                        (_, Sent::Unclear) => u += 1,
                        _ => {}
                    }
                }
                Some((t, f, m, u, long))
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
                unclear: neighbours.map(|n| n.3),
                too_long: neighbours.map(|n| n.4),
                own_alarm_true,
                own_missed: facts[i].own_misses.map(|m| m && !e.suspects_own_tracker()),
            }
        })
        .collect()
}
