//! Pieces the protocol tests share: Codac's scenario, the options they solve with, the
//! communication graph of a fleet.
#![allow(dead_code)] // each test file uses its own subset

use setloc_coop::{CoopOptions, Estimator};
use setloc_model::Scenario;
use setloc_model::csp::SolveOptions;
use std::sync::Arc;

/// Codac's four-drone scenario (testdata/codac).
pub fn codac() -> Arc<Scenario> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    Arc::new(Scenario::from_path(p).unwrap())
}

/// Solve options at eps 0.05, with or without cooperation.
pub fn opts(cooperate: bool) -> CoopOptions {
    CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        cooperate,
        ..Default::default()
    }
}

/// The fleet's ids and, per drone, the ids of its neighbours.
pub fn links(fleet: &[Estimator]) -> (Vec<u32>, Vec<Vec<u32>>) {
    let ids = fleet.iter().map(|e| e.id()).collect();
    let nbrs = fleet
        .iter()
        .map(|e| e.neighbours().iter().map(|n| n.id).collect())
        .collect();
    (ids, nbrs)
}
