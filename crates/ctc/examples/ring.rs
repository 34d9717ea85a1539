//! SIVIA on a ring in a dozen lines: `cargo run --release -p setloc-ctc --example ring`.

use setloc_ctc::{CtcCentred, CtcHc4, Eps, Expr, pave};
use setloc_interval::{Interval, IntervalBox};

fn main() {
    let (x, y) = (Expr::var(0), Expr::var(1));
    let mut ring =
        CtcHc4::new(&[(x.sqr() + y.sqr(), Interval::new(1.0, 1.1))], 2) & CtcCentred::new();
    let x0 = IntervalBox::new(&[Interval::new(-2.0, 2.0), Interval::new(-2.0, 2.0)]);
    let paving = pave(&x0, &mut ring, &Eps::uniform(0.02, 2)).expect("within the box budget");
    println!(
        "{} boxes, hull {:?}, {} contractions",
        paving.len(),
        paving.hull(),
        paving.stats.contractions
    );
    assert!(paving.contains(&[1.02, 0.0]) && !paving.contains(&[0.0, 0.0]));
}
