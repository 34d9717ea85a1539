//! The guarantee of fault-tolerant cooperation and the assumption it rests on, checked against
//! the injected truth ([`fleet_guarantee`]): which drone-epochs are *guaranteed* to hold the
//! truth after cooperation.
//!
//! **Own domain.** A drone's own domain holds the truth when the measurements no solve relaxes
//! (z, roll, pitch, priors) hold and at most `q` of the relaxed ones (image points, base
//! range) are wrong, `q` being the q its own solve used (`--max-outliers`: the fixed q, or
//! the one `auto` found); after a base-only fallback, when the base range holds. Such a drone
//! is *covered*.
//!
//! **Neighbours.** A neighbour's constraint (its box and the measured distance) is *trusted*
//! when the distance holds its bound and the neighbour is a trusted sender: covered, sending
//! its true box (no injected offset), and itself guaranteed. A drone tolerating `t` wrong
//! neighbours ([`FaultyNeighbours::guaranteed`] of its neighbour count) is **guaranteed** when
//! it is covered and at most `t` of its neighbours' constraints are untrusted. The trusted
//! senders are the largest set closed under this rule (computed by removing drones until none
//! changes): by induction over the rounds, every trusted sender's box holds its truth in every
//! round, so a guaranteed drone meets at most `t` wrong constraints, which the q-relaxed
//! intersection tolerates, and keeps its truth. The assumption is on the data (measurements
//! and injected boxes), not on the outcome; `epochs.csv` records it per drone-epoch
//! (`guaranteed`) and Table 2 counts the guaranteed drone-epochs holding the truth (all of
//! them, or the implementation is wrong) and the healthy ones outside the assumption.
//!
//! **Locally** ([`local_guarantee`]): a covered drone that received at most `t` wrong
//! neighbour constraints (counted against the truth, [`crate::detections`]: the boxes its
//! neighbours actually sent, and the distances) keeps its truth — the relaxed intersection's
//! own promise. It needs no assumption about why a neighbour's box was right, so it covers
//! the drones the recursive rule leaves out when many neighbours are not covered by their own
//! solves but send right boxes all the same (a relaxed or fallback domain often still holds
//! the truth).

use setloc_coop::{Estimator, FaultyNeighbours};
use setloc_model::csp::DroneDomain;
use setloc_model::{DomainStatus, Scenario};

use crate::detections::Detections;
use crate::truth::DroneTruth;

/// The local guarantee of a drone with `m` neighbours tolerating `faulty`: covered, and at
/// most its tolerated number of wrong constraints received (`det`: true alarms + misses +
/// unclear senders).
pub fn local_guarantee(
    covered: Option<bool>,
    det: &Detections,
    faulty: FaultyNeighbours,
    m: usize,
) -> Option<bool> {
    // unclear senders may have sent a wrong box between their first and last
    let wrong = det.true_alarms? + det.missed? + det.unclear?;
    Some(covered? && wrong <= faulty.guaranteed(m))
}

/// Whether drone `own`'s own domain is covered by its own solve's assumption (`None`: some
/// truth is missing).
pub fn own_covered(own: &DroneDomain, t: &DroneTruth) -> Option<bool> {
    let fixed_ok = t.bad_fixed? == 0;
    Some(
        fixed_ok
            && match own.status {
                DomainStatus::Ok => t.bad_own? <= own.outliers,
                DomainStatus::BaseOnly => !t.bad_base?,
                DomainStatus::Empty => false,
            },
    )
}

/// Per drone of `fleet` (cooperating on `sub`, tolerating `faulty`): guaranteed to hold its
/// truth after cooperation? `covered[i]`: [`own_covered`]; `wrong_box[i]`: an injected
/// broadcast offset. `None` where some truth is missing (it then counts as untrusted for its
/// neighbours).
pub fn fleet_guarantee(
    sub: &Scenario,
    fleet: &[Estimator],
    faulty: FaultyNeighbours,
    covered: &[Option<bool>],
    wrong_box: &[bool],
) -> Vec<Option<bool>> {
    let truth = crate::truth::true_positions(sub);
    let index = |id: u32| fleet.iter().position(|e| e.id() == id);
    // Per drone: its neighbours' indices, and whether their distance holds its bound.
    let links: Vec<Option<Vec<(usize, bool)>>> = fleet
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let me = truth[i]?;
            e.neighbours()
                .iter()
                .map(|n| {
                    let j = index(n.id)?;
                    let other = truth[j]?;
                    let d = crate::truth::distance(me, other);
                    Some((j, n.d.contains(d)))
                })
                .collect()
        })
        .collect();
    let tol: Vec<usize> = fleet
        .iter()
        .map(|e| faulty.guaranteed(e.neighbours().len()))
        .collect();
    let guaranteed_by = |sender: &[bool], i: usize| -> Option<bool> {
        let links = links[i].as_ref()?;
        let untrusted = links
            .iter()
            .filter(|&&(j, range_ok)| !range_ok || !sender[j])
            .count();
        Some(covered[i]? && untrusted <= tol[i])
    };
    let mut sender: Vec<bool> = (0..fleet.len())
        .map(|i| covered[i] == Some(true) && !wrong_box[i])
        .collect();
    loop {
        let next: Vec<bool> = (0..fleet.len())
            .map(|i| sender[i] && guaranteed_by(&sender, i) == Some(true))
            .collect();
        if next == sender {
            break;
        }
        sender = next;
    }
    (0..fleet.len())
        .map(|i| guaranteed_by(&sender, i))
        .collect()
}
