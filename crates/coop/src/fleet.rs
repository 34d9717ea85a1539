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
pub fn neighbours_of(scn: &Scenario) -> Vec<Vec<Neighbour>> {
    let mut out: Vec<Vec<Neighbour>> = vec![Vec::new(); scn.drones.len()];
    let index = |id: u32| scn.drones.iter().position(|d| d.id == id);
    for m in &scn.inter_dist {
        let (Some(i), Some(j)) = (index(m.i), index(m.j)) else {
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
    let mut changed = vec![true; fleet.len()];
    let mut outcome = FleetOutcome {
        messages: fleet.len(),
        ..Default::default()
    };
    loop {
        if !changed.iter().any(|&c| c) {
            return Ok(outcome);
        }
        if outcome.rounds >= max_rounds {
            outcome.truncated = true;
            return Ok(outcome);
        }
        let boxes: Vec<[Interval; 3]> = fleet.iter().map(|e| e.broadcast()).collect();
        let next: Vec<Result<bool, PaverError>> = fleet
            .par_iter_mut()
            .zip(nbr_index.par_iter())
            .map(|(e, nbrs)| {
                // Refine only if some neighbour moved; then with all neighbours' boxes at once.
                if !nbrs.iter().any(|&j| changed[j]) {
                    return Ok(false);
                }
                let all: Vec<(u32, [Interval; 3])> =
                    nbrs.iter().map(|&j| (ids[j], boxes[j])).collect();
                e.refine(&all)
            })
            .collect();
        let next: Vec<bool> = next.into_iter().collect::<Result<_, _>>()?;
        if next.iter().any(|&c| c) {
            outcome.rounds += 1;
            outcome.messages += next.iter().filter(|&&c| c).count();
        }
        changed = next;
    }
}
