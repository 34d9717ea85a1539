#![allow(missing_docs)] // criterion_group! generates undocumented items
//! Drone-level benchmarks on the Codac reference scenarios (same files, same eps as
//! `shared/bench/codac/RESULTS.md`): one drone at eps 0.01 (paper and tight models), the
//! base-only arc at eps 0.05, and a 4-drone cooperative epoch at eps 0.05.
//! Run: `cargo bench -p setloc-coop --bench fleet`.

use criterion::{Criterion, criterion_group, criterion_main};
use setloc_coop::{CoopOptions, solve_epoch};
use setloc_model::Scenario;
use setloc_model::csp::{AttitudeModel, SolveOptions, solve_drone};
use std::sync::Arc;

fn scenario(name: &str) -> Arc<Scenario> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/bench/codac").join(name);
    Arc::new(Scenario::from_path(&p).unwrap_or_else(|e| panic!("{e}")))
}

fn bench(c: &mut Criterion) {
    let single = scenario("scenario.json");
    let coop = scenario("coop_scenario.json");
    let d0 = &single.drones[0];
    for (name, attitude, eps) in [
        ("drone eps 0.01 (paper model)", AttitudeModel::Constants, 0.01),
        ("drone eps 0.01 (tight model)", AttitudeModel::Shared, 0.01),
    ] {
        let opts = SolveOptions { eps, yaw_eps: eps, attitude, ..Default::default() };
        c.bench_function(name, |b| b.iter(|| solve_drone(&single, d0, &opts, &[]).unwrap()));
    }
    let opts = SolveOptions { eps: 0.05, yaw_eps: 0.05, ..Default::default() };
    c.bench_function("base-only arc eps 0.05", |b| b.iter(|| solve_drone(&coop, &coop.drones[3], &opts, &[]).unwrap()));
    let copts = CoopOptions { solve: opts, ..Default::default() };
    c.bench_function("4-drone cooperative epoch eps 0.05", |b| b.iter(|| solve_epoch(&coop, &copts).unwrap()));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
