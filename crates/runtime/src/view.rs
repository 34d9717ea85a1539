//! What one drone knows of an epoch, and its own solve as an estimator ready to cooperate.

use anyhow::{Context, Result, bail};
use setloc_coop::{CoopOptions, EpochResult, Estimator, FleetOutcome, Neighbour};
use setloc_model::csp::solve_drone;
use setloc_model::{DroneResult, Scenario};
use std::sync::Arc;

/// What drone `id` knows of `scn`: the shared world (camera, room, landmarks, base station),
/// its own measurements, and the ranges it took part in, with the neighbours in the order
/// [`setloc_coop::neighbours_of`] gives them (the order of the contractions). `None` if `id`
/// is no drone of `scn`.
pub fn own_view(scn: &Scenario, id: u32) -> Option<(Arc<Scenario>, Vec<Neighbour>)> {
    let index = scn.drones.iter().position(|d| d.id == id)?;
    let member = |j: u32| scn.drones.iter().any(|d| d.id == j);
    let mut view = scn.clone();
    view.drones = vec![scn.drones[index].clone()];
    view.inter_dist
        .retain(|m| (m.i == id && member(m.j)) || (m.j == id && member(m.i)));
    let nbrs = setloc_coop::neighbours_of(scn).swap_remove(index);
    Some((Arc::new(view), nbrs))
}

/// Drone `id`'s own solve on `scn`, as an estimator ready to cooperate; `offset` moves the
/// boxes it sends (an injected fault).
pub fn own_estimator(
    scn: &Scenario,
    id: u32,
    opts: &CoopOptions,
    offset: Option<[f64; 2]>,
) -> Result<Estimator> {
    let Some((view, nbrs)) = own_view(scn, id) else {
        bail!("--id {id}: no drone with this id in the input");
    };
    let dom = solve_drone(&view, &view.drones[0], &opts.solve, &[])
        .with_context(|| format!("drone {id}: own solve"))?;
    let mut e = Estimator::new(
        view,
        0,
        dom,
        nbrs,
        opts.method,
        opts.solve.clone(),
        opts.tol,
    )
    .with_faulty_neighbours(opts.max_faulty_neighbours)
    .with_nlos_ranges(opts.max_nlos_ranges);
    e.set_broadcast_offset(offset);
    Ok(e)
}

/// The drone's entry of the interchange result.
pub fn drone_result(e: Estimator, eps: f64) -> DroneResult {
    let r = EpochResult {
        drones: vec![e],
        outcome: FleetOutcome::default(),
        own_ms: 0.0,
        coop_ms: 0.0,
    };
    r.to_result(eps).drones.remove(0)
}
