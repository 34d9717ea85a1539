//! Criterion benchmark: nanoseconds per interval operation.
//!
//! `cargo bench -p setloc-interval -- --warm-up-time 1 --measurement-time 2`

use criterion::{Criterion, black_box, criterion_main};
use setloc_interval::Interval;

/// A fixed set of operand intervals, cycled through so branch prediction sees a mix.
fn operands() -> Vec<Interval> {
    let mut v = Vec::new();
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..64 {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let a = (s % 20_000) as f64 / 1000.0 - 10.0;
        let w = ((s >> 20) % 3000) as f64 / 1000.0;
        v.push(Interval::new(a, a + w));
    }
    v
}

fn bench(c: &mut Criterion) {
    let xs = operands();
    let ys: Vec<Interval> = xs.iter().rev().copied().collect();
    let n = xs.len();
    macro_rules! bin {
        ($name:literal, $f:expr) => {
            c.bench_function($name, |b| {
                let mut i = 0;
                b.iter(|| {
                    i = (i + 1) % n;
                    let f = $f;
                    f(black_box(xs[i]), black_box(ys[i]))
                })
            });
        };
    }
    macro_rules! un {
        ($name:literal, $f:expr) => {
            c.bench_function($name, |b| {
                let mut i = 0;
                b.iter(|| {
                    i = (i + 1) % n;
                    let f = $f;
                    f(black_box(xs[i]))
                })
            });
        };
    }
    bin!("add", |a: Interval, b: Interval| a + b);
    bin!("mul", |a: Interval, b: Interval| a * b);
    bin!("div", |a: Interval, b: Interval| a / b);
    un!("sqr", Interval::sqr);
    un!("sqrt", Interval::sqrt);
    un!("sin", Interval::sin);
    un!("cos", Interval::cos);
    un!("exp", Interval::exp);
    un!("sin_large", |a: Interval| (a + 1.0e9).sin());
}

#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::bench);
}
use group::benches;
criterion_main!(benches);
