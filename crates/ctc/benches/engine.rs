//! Engine benchmarks: one HC4 contraction of the ring, the paver on the ring, CtcDist.
//! Run: `cargo bench -p setloc-ctc --bench engine`.

#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use setloc_ctc::*;
use setloc_interval::{Interval, IntervalBox};

fn ring() -> CtcHc4 {
    let (x, y) = (Expr::var(0), Expr::var(1));
    CtcHc4::new(&[(x.sqr() + y.sqr(), Interval::new(1.0, 1.01))], 2)
}

fn bench(c: &mut Criterion) {
    let b0 = IntervalBox::new(&[Interval::new(0.5, 1.5), Interval::new(-0.2, 0.3)]);
    let mut r = ring();
    let rounding = if r.hardware_rounding() {
        "AVX-512"
    } else {
        "portable (no AVX-512 here)"
    };
    println!("HC4 rounding back-end: {rounding}");
    c.bench_function("hc4 ring x²+y²∈[1,1.01] (one contraction)", |b| {
        b.iter(|| {
            let mut x = b0.clone();
            r.contract(black_box(&mut x));
            x
        })
    });
    // The same without the copy of the box (an `IntervalBox` clone and move: 128 bytes).
    c.bench_function("hc4 ring, box copy excluded (one contraction)", |b| {
        b.iter_batched_ref(
            || b0.clone(),
            |x| r.contract(black_box(x)),
            criterion::BatchSize::SmallInput,
        )
    });
    // The same on the portable rounding back-end (what runs on CPUs without AVX-512).
    let mut rp = ring().portable();
    c.bench_function(
        "hc4 ring, portable rounding, box copy excluded (one contraction)",
        |b| {
            b.iter_batched_ref(
                || b0.clone(),
                |x| rp.contract(black_box(x)),
                criterion::BatchSize::SmallInput,
            )
        },
    );
    let mut rcf = ring() & CtcCentred::new();
    c.bench_function("hc4+centred ring (one contraction)", |b| {
        b.iter(|| {
            let mut x = b0.clone();
            rcf.contract(black_box(&mut x));
            x
        })
    });
    let (x0, x1) = (Expr::var(0), Expr::var(1));
    let zero = Term::Const(Interval::ZERO);
    let mut d = CtcDist::new(
        [Term::Dim(0), Term::Dim(1)],
        [zero, zero],
        Term::Const(Interval::new(1.0, 1.01)),
    );
    c.bench_function("CtcDist 2-D (one contraction)", |b| {
        b.iter(|| {
            let mut x = b0.clone();
            d.contract(black_box(&mut x));
            x
        })
    });
    // The same constraint as a tape, for comparison: ‖(x, y) − (0, 0)‖ ∈ [1, 1.01].
    let mut dt = CtcHc4::new(
        &[(
            ((&x0 - Expr::constant(0.0)).sqr() + (&x1 - Expr::constant(0.0)).sqr()).sqrt(),
            Interval::new(1.0, 1.01),
        )],
        2,
    );
    c.bench_function(
        "tape ‖(x, y) − (0, 0)‖ ∈ [1, 1.01] (one contraction)",
        |b| {
            b.iter(|| {
                let mut x = b0.clone();
                dt.contract(black_box(&mut x));
                x
            })
        },
    );
    let sq = IntervalBox::new(&[Interval::new(-2.0, 2.0), Interval::new(-2.0, 2.0)]);
    let n_boxes = pave(&sq, &mut ring(), &Eps::uniform(0.01, 2))
        .unwrap()
        .len();
    println!("ring at eps 0.01: {n_boxes} boxes");
    let mut g = c.benchmark_group("paver");
    g.throughput(criterion::Throughput::Elements(n_boxes as u64));
    g.bench_function("ring eps 0.01 (throughput = result boxes)", |b| {
        b.iter(|| pave(&sq, &mut r, &Eps::uniform(0.01, 2)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
