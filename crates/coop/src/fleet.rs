//! [`cooperate`]: the synchronous cooperative fixed point, deterministic.

use crate::{Estimator, Neighbour};
use rayon::prelude::*;
use setloc_ctc::PaverError;
use setloc_interval::Interval;
use setloc_model::Scenario;
use std::collections::HashMap;

/// How a cooperation ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FleetOutcome {
    /// Rounds in which some drone's box moved (the last round, where none moved, not counted).
    pub rounds: u32,
    /// Position boxes sent (one per drone per round in which it changed, plus the initial ones).
    pub messages: usize,
    /// True if `max_rounds` stopped the iteration before the fixed point.
    pub truncated: bool,
}

/// The neighbours of each drone (by index in `scn.drones`), from the measured inter-distances.
/// A pair measured by both ends (`(i, j)` and `(j, i)`, or repeated) gets the intersection.
/// Linear in the number of ranges (ids looked up once each), whatever the fleet size.
pub fn neighbours_of(scn: &Scenario) -> Vec<Vec<Neighbour>> {
    let mut out: Vec<Vec<Neighbour>> = vec![Vec::new(); scn.drones.len()];
    let mut index: HashMap<u32, usize> = HashMap::with_capacity(scn.drones.len());
    for (k, d) in scn.drones.iter().enumerate() {
        // The first drone of an id, as a search from the front finds it.
        index.entry(d.id).or_insert(k);
    }
    for m in &scn.inter_dist {
        let (Some(&i), Some(&j)) = (index.get(&m.i), index.get(&m.j)) else {
            continue;
        };
        for (a, b) in [(i, j), (j, i)] {
            let other = scn.drones[b].id;
            match out[a].iter_mut().find(|n| n.id == other) {
                Some(n) => n.d = n.d & m.d,
                None => out[a].push(Neighbour { id: other, d: m.d }),
            }
        }
    }
    out
}

/// Iterates the fleet to its fixed point: in round `r`, each drone with a neighbour that changed
/// in round `r − 1` refines with the boxes of round `r − 1`; stop after a round where no box
/// moved by more than its tolerance (or after `max_rounds`). Drones run in parallel within a
/// round; the result does not depend on the thread count.
///
/// A round costs the refinements of the drones it wakes (those with a neighbour that moved),
/// each with its own neighbours' boxes, plus a few operations per woken drone: the sent boxes
/// are kept and recomputed only for the drones that refined, so a fleet's epoch costs its
/// drones' neighbourhoods, not its size squared.
pub fn cooperate(fleet: &mut [Estimator], max_rounds: u32) -> Result<FleetOutcome, PaverError> {
    let ids: Vec<u32> = fleet.iter().map(|e| e.id()).collect();
    let index: HashMap<u32, usize> = ids.iter().enumerate().map(|(k, &id)| (id, k)).collect();
    let nbr_index: Vec<Vec<usize>> = fleet
        .iter()
        .map(|e| {
            e.neighbours()
                .iter()
                .filter_map(|n| index.get(&n.id).copied())
                .collect()
        })
        .collect();
    // listeners[j]: the drones that refine with j's box.
    let mut listeners: Vec<Vec<usize>> = vec![Vec::new(); fleet.len()];
    for (k, nbrs) in nbr_index.iter().enumerate() {
        for &j in nbrs {
            listeners[j].push(k);
        }
    }
    // The box each drone sends, as of the end of the last round (only a drone that refined
    // can have a new one).
    let mut sent: Vec<[Interval; 3]> = fleet.iter().map(|e| e.broadcast()).collect();
    let mut changed: Vec<usize> = (0..fleet.len()).collect();
    let mut woken = vec![false; fleet.len()];
    let mut outcome = FleetOutcome {
        messages: fleet.len(),
        ..Default::default()
    };
    loop {
        if changed.is_empty() {
            return Ok(outcome);
        }
        if outcome.rounds >= max_rounds {
            outcome.truncated = true;
            return Ok(outcome);
        }
        let mut active: Vec<usize> = Vec::new();
        for &j in &changed {
            for &k in &listeners[j] {
                if !std::mem::replace(&mut woken[k], true) {
                    active.push(k);
                }
            }
        }
        active.sort_unstable();
        let mut work = disjoint_mut(fleet, &active);
        let moved: Vec<Result<bool, PaverError>> = work
            .par_iter_mut()
            .map(|(k, e)| {
                // With all neighbours' boxes at once.
                let all: Vec<(u32, [Interval; 3])> =
                    nbr_index[*k].iter().map(|&j| (ids[j], sent[j])).collect();
                e.refine(&all)
            })
            .collect();
        let mut next = Vec::new();
        for ((k, e), m) in work.iter().zip(moved) {
            woken[*k] = false;
            sent[*k] = e.broadcast();
            if m? {
                next.push(*k);
            }
        }
        if !next.is_empty() {
            outcome.rounds += 1;
            outcome.messages += next.len();
        }
        changed = next;
    }
}

/// `(k, &mut fleet[k])` for each `k` of `sorted` (strictly ascending), borrowed disjointly.
fn disjoint_mut<'a>(
    fleet: &'a mut [Estimator],
    sorted: &[usize],
) -> Vec<(usize, &'a mut Estimator)> {
    let mut out = Vec::with_capacity(sorted.len());
    let mut rest = fleet;
    let mut start = 0;
    for &k in sorted {
        let (e, tail) = std::mem::take(&mut rest)[k - start..]
            .split_first_mut()
            .expect("indices within the fleet");
        out.push((k, e));
        rest = tail;
        start = k + 1;
    }
    out
}
