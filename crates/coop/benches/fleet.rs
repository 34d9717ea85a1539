#![allow(missing_docs)] // criterion_group! generates undocumented items
//! Drone-level benchmarks on the Codac reference scenarios (same files, same eps as
//! `testdata/codac/RESULTS.md`): one drone at eps 0.01 (paper and tight models), the
//! base-only arc at eps 0.05, and a 4-drone cooperative epoch at eps 0.05.
//! Run: `cargo bench -p setloc-coop --bench fleet`.

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use setloc_coop::{CoopOptions, solve_epoch};
use setloc_interval::Interval;
use setloc_model::InterDist;
use setloc_model::Scenario;
use setloc_model::csp::{AttitudeModel, SolveOptions, solve_drone};
use std::sync::Arc;

fn scenario(name: &str) -> Arc<Scenario> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac")
        .join(name);
    Arc::new(Scenario::from_path(&p).unwrap_or_else(|e| panic!("{e}")))
}

fn bench(c: &mut Criterion) {
    let single = scenario("scenario.json");
    let coop = scenario("coop_scenario.json");
    let d0 = &single.drones[0];
    for (name, attitude, eps) in [
        (
            "drone eps 0.01 (paper model)",
            AttitudeModel::Constants,
            0.01,
        ),
        ("drone eps 0.01 (tight model)", AttitudeModel::Shared, 0.01),
    ] {
        let opts = SolveOptions {
            eps,
            yaw_eps: eps,
            attitude,
            ..Default::default()
        };
        c.bench_function(name, |b| {
            b.iter(|| solve_drone(&single, d0, &opts, &[]).unwrap())
        });
    }
    let opts = SolveOptions {
        eps: 0.05,
        yaw_eps: 0.05,
        ..Default::default()
    };
    c.bench_function("base-only arc eps 0.05", |b| {
        b.iter(|| solve_drone(&coop, &coop.drones[3], &opts, &[]).unwrap())
    });
    let copts = CoopOptions {
        solve: opts,
        ..Default::default()
    };
    c.bench_function("4-drone cooperative epoch eps 0.05", |b| {
        b.iter(|| solve_epoch(&coop, &copts).unwrap())
    });
}

/// `cells` copies of the 4-drone Codac cell on a jittered grid (7 m apart), with a range
/// measurement (true distance ± 5 cm noise) between every pair of drones closer than 5 m: a
/// random geometric communication graph of `4 · cells` drones whose per-drone neighbourhood does
/// not depend on the fleet size. Pixels are translation-invariant (drone and landmarks move
/// together); base ranges are recomputed for the moved drones.
fn tiled(cell: &Scenario, cells: usize, seed: u64) -> Arc<Scenario> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let side = (cells as f64).sqrt().ceil() as usize;
    let mut scn = cell.clone();
    scn.drones.clear();
    scn.landmarks.clear();
    scn.inter_dist.clear();
    let noisy = |rng: &mut ChaCha8Rng, t: f64| {
        Interval::centered(t + rng.random_range(-0.0499..0.0499), 0.05)
    };
    let mut truths = Vec::new();
    for c in 0..cells {
        let (dx, dy) = if c == 0 {
            (0.0, 0.0)
        } else {
            (
                (c % side) as f64 * 7.0 + rng.random_range(-1.0..1.0),
                (c / side) as f64 * 7.0 + rng.random_range(-1.0..1.0),
            )
        };
        let lm0 = scn.landmarks.len();
        for l in &cell.landmarks {
            let mut l = *l;
            l.id += lm0 as i64;
            l.pos[0] = l.pos[0] + dx;
            l.pos[1] = l.pos[1] + dy;
            scn.landmarks.push(l);
        }
        for d in &cell.drones {
            let mut d = d.clone();
            d.id = scn.drones.len() as u32 + 1;
            let mut t = d.true_pose.unwrap();
            t.x += dx;
            t.y += dy;
            d.true_pose = Some(t);
            for o in &mut d.image {
                o.landmark += lm0;
                o.landmark_id += lm0 as i64;
            }
            d.prior.x = d.prior.x + dx;
            d.prior.y = d.prior.y + dy;
            let b = scn.base_stations[0].pos;
            let r = ((t.x - b[0]).powi(2) + (t.y - b[1]).powi(2) + (t.z - b[2]).powi(2)).sqrt();
            d.base_ranges[0].d = noisy(&mut rng, r);
            truths.push((d.id, t));
            scn.drones.push(d);
        }
    }
    for (a, &(i, p)) in truths.iter().enumerate() {
        for &(j, q) in &truths[a + 1..] {
            let r = ((p.x - q.x).powi(2) + (p.y - q.y).powi(2) + (p.z - q.z).powi(2)).sqrt();
            if r < 5.0 {
                scn.inter_dist.push(InterDist {
                    i,
                    j,
                    d: noisy(&mut rng, r) & Interval::POSITIVE,
                    truth: Some(r),
                });
            }
        }
    }
    Arc::new(scn)
}

/// Per-drone cost of a cooperative epoch at 4 and 100 drones (random geometric graph).
fn per_drone(c: &mut Criterion) {
    let cell = scenario("coop_scenario.json");
    let opts = CoopOptions {
        solve: SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut g = c.benchmark_group("per-drone epoch cost (throughput = drones)");
    for cells in [1, 25] {
        let scn = tiled(&cell, cells, 7);
        let r = solve_epoch(&scn, &opts).unwrap();
        let degree = scn.inter_dist.len() as f64 * 2.0 / scn.drones.len() as f64;
        println!(
            "{} drones: mean degree {degree:.1}, {} rounds to the fixed point",
            scn.drones.len(),
            r.outcome.rounds
        );
        g.throughput(criterion::Throughput::Elements(scn.drones.len() as u64));
        g.bench_function(format!("{} drones", scn.drones.len()), |b| {
            b.iter(|| solve_epoch(&scn, &opts).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench, per_drone
}
criterion_main!(benches);
