#![allow(missing_docs)] // criterion_group! generates undocumented items
//! The MILUV replay on the 32 s slice in `testdata/replay/miluv/` (loaded once): both
//! estimators over the whole slice, with and without cooperation, causal and with the 2 s
//! fixed-lag smoother. The real-time factor is the
//! slice's 31.9 s over the time per iteration.
//! Run: `cargo bench -p setloc-replay --bench replay`.

use criterion::{Criterion, criterion_group, criterion_main};
use setloc_model::csp::MaxOutliers;
use setloc_replay::ReplayOptions;
use setloc_replay::miluv::bounds::Bounds;
use setloc_replay::miluv::load::Run;
use setloc_replay::miluv::replay_run;

fn bench(c: &mut Criterion) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/replay/miluv/cirObstacles_3_random_0");
    let run = Run::read(&dir).unwrap_or_else(|e| panic!("{e}"));
    let bounds = Bounds::from_calibration(&run).unwrap_or_else(|e| panic!("{e}"));
    for lag in [None, Some(2.0)] {
        for cooperation in [true, false] {
            let opts = ReplayOptions {
                cooperation,
                max_outliers: MaxOutliers::Auto,
                lag,
            };
            let name = match lag {
                None => format!("miluv slice 31.9 s (coop {cooperation})"),
                Some(l) => format!("miluv slice 31.9 s (coop {cooperation}, lag {l} s)"),
            };
            c.bench_function(&name, |b| {
                b.iter(|| replay_run(&run, &bounds, &opts, &mut |_, _| {}))
            });
        }
    }
    c.bench_function("miluv slice: load", |b| b.iter(|| Run::read(&dir).unwrap()));
}

criterion_group!(benches, bench);
criterion_main!(benches);
