//! Criterion benchmark: nanoseconds per interval operation.
//!
//! `cargo bench -p setloc-interval -- --warm-up-time 1 --measurement-time 2`

use criterion::{Criterion, black_box, criterion_main};
use setloc_interval::Interval;
use setloc_interval::internal::{Avx512, Rounding, RoundingTask, run_fastest};
use std::time::{Duration, Instant};

/// A fixed set of operand intervals, cycled through so branch prediction sees a mix.
fn operands() -> Vec<Interval> {
    let mut v = Vec::new();
    let mut next = setloc_testkit::xorshift(0x9E37_79B9_7F4A_7C15);
    for _ in 0..64 {
        let s = next();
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

    // The operations of the rounding back-ends, timed by a loop compiled inside each
    // back-end's entry point (so the hardware roundings inline as they do in HC4).
    let hw = Avx512::detect();
    // (`None`: the portable back-end.)
    let backends: Vec<(&str, Option<Avx512>)> = if hw.is_some() {
        vec![("portable", None), ("avx512", hw)]
    } else {
        vec![("portable", None)]
    };
    for (label, hw) in backends {
        for op in [
            Op::Add,
            Op::Mul,
            Op::Div,
            Op::Sqr,
            Op::Sqrt,
            Op::SqrRev,
            Op::AddRev,
        ] {
            c.bench_function(&format!("{op:?} ({label} back-end)"), |b| {
                b.iter_custom(|iters| {
                    run_fastest(
                        hw,
                        Timed {
                            op,
                            iters,
                            xs: &xs,
                            ys: &ys,
                        },
                    )
                })
            });
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Op {
    Add,
    Mul,
    Div,
    Sqr,
    Sqrt,
    SqrRev,
    AddRev,
}

/// `iters` operations on the operand cycle, on one back-end; returns the time taken.
struct Timed<'a> {
    op: Op,
    iters: u64,
    xs: &'a [Interval],
    ys: &'a [Interval],
}

impl RoundingTask for Timed<'_> {
    type Output = Duration;
    #[inline(always)]
    fn run<R: Rounding>(self, r: R) -> Duration {
        let n = self.xs.len();
        let start = Instant::now();
        for k in 0..self.iters as usize {
            let (x, y) = (black_box(self.xs[k % n]), black_box(self.ys[k % n]));
            let z = match self.op {
                Op::Add => r.add(x, y),
                Op::Mul => r.mul(x, y),
                Op::Div => r.div(x, y),
                Op::Sqr => r.sqr(x),
                Op::Sqrt => r.sqrt(x),
                Op::SqrRev => r.sqr_rev(y.abs(), x),
                Op::AddRev => r.add_rev(x + y, x, y).0,
            };
            black_box(z);
        }
        start.elapsed()
    }
}

#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::bench);
}
use group::benches;
criterion_main!(benches);
