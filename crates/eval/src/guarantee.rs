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
//! its true box (no injected offset), and itself guaranteed. A trusted sender whose distance is
//! too *long* (the true distance below its bound, as a non-line-of-sight range errs) is in `L`;
//! every other untrusted neighbour (not a trusted sender, or a too-short distance) is in `W`. A
//! drone tolerating `t` wrong neighbours ([`FaultyNeighbours::guaranteed`] of its neighbour
//! count) and `n` too-long ranges ([`NlosRanges::tolerance`]) is **guaranteed** when it is
//! covered, `|W| ≤ t` and `|W| + |L| ≤ t + n`: at its truth only the upper half `dist ≤ hi`
//! of a neighbour of `W` can fail, and the lower half `dist ≥ lo` only of one of `W ∪ L`,
//! which is what the split relaxed intersection tolerates (with `n = 0`: at most `t`
//! untrusted). The trusted senders are the largest set closed under this rule (computed by
//! removing drones until none changes): by induction over the rounds, every trusted sender's
//! box holds its truth in every round, so a guaranteed drone keeps its truth. The assumption
//! is on the data (measurements and injected boxes), not on the outcome; `epochs.csv` records
//! it per drone-epoch (`guaranteed`) and Table 2 counts the guaranteed drone-epochs holding the
//! truth (all of them, or the implementation is wrong) and the healthy ones outside the
//! assumption.
//!
//! **Locally** ([`local_guarantee`]): a covered drone that received at most `t + n` wrong
//! neighbour constraints, at most `t` of them other than a right box with a too-long distance
//! (counted against the truth, [`crate::detections`]: the boxes its neighbours actually sent,
//! and the distances) keeps its truth — the relaxed intersection's
//! own promise. It needs no assumption about why a neighbour's box was right, so it covers
//! the drones the recursive rule leaves out when many neighbours are not covered by their own
//! solves but send right boxes all the same (a relaxed or fallback domain often still holds
//! the truth).

use setloc_coop::{Estimator, FaultyNeighbours, NlosRanges};
use setloc_model::csp::DroneDomain;
use setloc_model::{DomainStatus, Scenario};

use crate::detections::Detections;
use crate::truth::DroneTruth;

/// The local guarantee of a drone with `m` neighbours tolerating `faulty` and `nlos`: covered,
/// at most its tolerated `t + n` wrong constraints received (`det`: true alarms + misses +
/// unclear senders), and at most `t` of them other than a right box with a too-long distance.
pub fn local_guarantee(
    covered: Option<bool>,
    det: &Detections,
    faulty: FaultyNeighbours,
    nlos: NlosRanges,
    m: usize,
) -> Option<bool> {
    // unclear senders may have sent a wrong box between their first and last
    let wrong = det.true_alarms? + det.missed? + det.unclear?;
    let long = det.too_long?;
    let (t, n) = (faulty.guaranteed(m), nlos.tolerance(m));
    Some(covered? && wrong - long <= t && wrong <= t + n)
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

/// A measured distance against the true one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Range {
    /// The true distance is inside the bound.
    Holds,
    /// The true distance is below the bound: the range is too long (non-line-of-sight).
    TooLong,
    /// Too short, or an empty bound: its upper half fails.
    Other,
}

/// Whether the measured bound `d` holds the true distance, is too long, or otherwise wrong.
pub(crate) fn judge_range(d: setloc_interval::Interval, truth: f64) -> Range {
    if d.contains(truth) {
        Range::Holds
    } else if !d.is_empty() && truth < d.inf() {
        Range::TooLong
    } else {
        Range::Other
    }
}

/// Per drone of `fleet` (cooperating on `sub`, tolerating `faulty` and `nlos`): guaranteed to
/// hold its truth after cooperation? `covered[i]`: [`own_covered`]; `wrong_box[i]`: an
/// injected broadcast offset. `None` where some truth is missing (it then counts as untrusted
/// for its neighbours).
pub fn fleet_guarantee(
    sub: &Scenario,
    fleet: &[Estimator],
    faulty: FaultyNeighbours,
    nlos: NlosRanges,
    covered: &[Option<bool>],
    wrong_box: &[bool],
) -> Vec<Option<bool>> {
    let truth = crate::truth::true_positions(sub);
    let index = |id: u32| fleet.iter().position(|e| e.id() == id);
    // Per drone: its neighbours' indices, and their distance against the true one.
    let links: Vec<Option<Vec<(usize, Range)>>> = fleet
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
                    Some((j, judge_range(n.d, d)))
                })
                .collect()
        })
        .collect();
    let tol: Vec<(usize, usize)> = fleet
        .iter()
        .map(|e| {
            let m = e.neighbours().len();
            (faulty.guaranteed(m), nlos.tolerance(m))
        })
        .collect();
    let guaranteed_by = |sender: &[bool], i: usize| -> Option<bool> {
        let links = links[i].as_ref()?;
        let (mut w, mut l) = (0, 0);
        for &(j, range) in links {
            match (sender[j], range) {
                (true, Range::Holds) => {}
                (true, Range::TooLong) => l += 1,
                _ => w += 1,
            }
        }
        let (t, n) = tol[i];
        Some(covered[i]? && w <= t && w + l <= t + n)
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
