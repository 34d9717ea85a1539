//! The benchmark cases of `bench/compare_codac.sh`, timed as medians over repeated runs and
//! printed as JSON (one object per case): the same files and eps as Codac's reference runs.
//! Run: `cargo run --release -p setloc-coop --example bench_cases -- [CODAC_DIR] [REPEATS]` (CODAC_DIR: `testdata/codac`)`.

use setloc_coop::{CoopOptions, solve_epoch};
use setloc_model::csp::{AttitudeModel, SolveOptions, solve_drone};
use setloc_model::{DroneMeas, Scenario};
use std::sync::Arc;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = args
        .get(1)
        .cloned()
        .unwrap_or_else(|| "testdata/codac".into());
    let repeats: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(21);
    let load = |f: &str| {
        let p = format!("{dir}/{f}");
        Arc::new(Scenario::from_path(&p).unwrap_or_else(|e| panic!("{e}")))
    };
    let single = load("scenario.json");
    let coop = load("coop_scenario.json");
    let mut out = Vec::new();
    let mut time_drone = |name: &str, scn: &Scenario, drone: &DroneMeas, opts: SolveOptions| {
        let mut ms = Vec::new();
        let mut last = None;
        for _ in 0..repeats {
            let t = Instant::now();
            last = Some(solve_drone(scn, drone, &opts, &[]).expect("solve"));
            ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let d = last.unwrap();
        let h = d.hull3();
        out.push(format!(
            "{{\"case\": \"{name}\", \"median_ms\": {:.4}, \"boxes\": {}, \"width\": [{:.4}, {:.4}, {:.4}]}}",
            median(ms),
            d.paving.len(),
            h[0].wid(),
            h[1].wid(),
            h[2].wid()
        ));
    };
    let at = |eps: f64, attitude| SolveOptions {
        eps,
        yaw_eps: eps,
        attitude,
        ..Default::default()
    };
    let d0 = &single.drones[0];
    time_drone(
        "full eps=0.01",
        &single,
        d0,
        at(0.01, AttitudeModel::Constants),
    );
    time_drone(
        "full tight eps=0.01",
        &single,
        d0,
        at(0.01, AttitudeModel::Shared),
    );
    // The arc alone: the same drone without its image (Codac's base2d case).
    let blind = DroneMeas {
        image: Vec::new(),
        ..d0.clone()
    };
    time_drone(
        "base2d eps=0.05",
        &single,
        &blind,
        at(0.05, AttitudeModel::Constants),
    );
    let copts = CoopOptions {
        solve: at(0.05, AttitudeModel::Constants),
        ..Default::default()
    };
    let mut ms = Vec::new();
    let mut rounds = 0;
    for _ in 0..repeats {
        let t = Instant::now();
        rounds = solve_epoch(&coop, &copts).expect("epoch").outcome.rounds;
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    out.push(format!(
        "{{\"case\": \"coop contract eps=0.05\", \"median_ms\": {:.4}, \"rounds\": {rounds}}}",
        median(ms)
    ));
    println!("[\n  {}\n]", out.join(",\n  "));
}
