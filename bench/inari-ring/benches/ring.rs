//! inari's HC4 of the ring, timed exactly like setloc's "hc4 ring, box copy excluded (one
//! contraction)" in `crates/ctc/benches/engine.rs`. Run through `bench/compare_inari.sh`
//! (needs `RUSTFLAGS=-Ctarget-cpu=native`, or haswell or newer).

#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{BatchSize, Criterion, black_box, criterion_group, criterion_main};
use inari_ring::{BOX, hc4_ring};

fn bench(c: &mut Criterion) {
    c.bench_function("inari hc4 ring, box copy excluded (one contraction)", |b| {
        b.iter_batched_ref(|| BOX, |x| hc4_ring(black_box(x)), BatchSize::SmallInput)
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
