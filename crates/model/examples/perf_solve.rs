//! Deterministic workload for instruction-count profiling (`valgrind --tool=callgrind`):
//! `perf_solve <scenario> <mode> <reps>` with mode `solve` (the default paper solve:
//! `SolveOptions::default()`), `shared` (same in tight mode) or `ctc` (contractions of the
//! prior box, centred form, no fixpoint); `off` is the paper solve with HC4 only (no centred
//! form, no fixpoint); `ring` is the engine benchmark's HC4 of `x² + y² ∈ [1, 1.01]` (the
//! scenario is loaded but unused), `ringport` the same on the portable rounding back-end.
//! valgrind does not emulate AVX-512, so under callgrind both rings round portably (the
//! hardware back-end's gain shows in wall time only: `bench/` and `cargo bench`).

use setloc_ctc::Contractor;
use setloc_model::Scenario;
use setloc_model::csp::{
    AttitudeModel, Contraction, CspForm, DroneCsp, SolveOptions, Which, solve_drone,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scn = Scenario::from_path(&args[1]).expect("scenario");
    let mode = args.get(2).map(String::as_str).unwrap_or("solve");
    let reps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    match mode {
        "ring" | "ringport" => {
            use setloc_ctc::{CtcHc4, Expr};
            use setloc_interval::{Interval, IntervalBox};
            let (x, y) = (Expr::var(0), Expr::var(1));
            let mut r = CtcHc4::new(&[(x.sqr() + y.sqr(), Interval::new(1.0, 1.01))], 2);
            if mode == "ringport" {
                r = r.portable();
            }
            let b0 = IntervalBox::new(&[Interval::new(0.5, 1.5), Interval::new(-0.2, 0.3)]);
            let mut w = 0.0;
            for _ in 0..reps {
                let mut b = b0.clone();
                r.contract(std::hint::black_box(&mut b));
                w += b[0].wid();
            }
            println!("{w}");
        }
        "ctc" => {
            let csp = DroneCsp::build(
                &scn,
                &scn.drones[0],
                Which::ImageAndBase,
                CspForm {
                    attitude: AttitudeModel::Constants,
                    contraction: Contraction::Centred,
                    ..Default::default()
                },
                &[],
            )
            .unwrap();
            let mut c = csp.ctc.clone();
            let mut w = 0.0;
            for _ in 0..reps {
                let mut b = csp.x0.clone();
                c.contract(&mut b);
                w += b[0].wid();
            }
            println!("{w}");
        }
        _ => {
            let attitude = if mode == "shared" {
                AttitudeModel::Shared
            } else {
                AttitudeModel::Constants
            };
            let mut opts = SolveOptions {
                attitude,
                ..Default::default()
            };
            if let Some(r) = std::env::var("FIXPOINT").ok().and_then(|v| v.parse().ok()) {
                opts.fixpoint_ratio = r; // measuring other fixpoint ratios
            }
            if mode == "off" {
                opts.contraction = Contraction::Hc4;
                opts.fixpoint_ratio = 0.0;
            }
            for _ in 0..reps {
                let d = solve_drone(&scn, &scn.drones[0], &opts, &[]).expect("solve");
                let h = d.hull3();
                println!(
                    "{} boxes {} contractions {:.4} {:.4} {:.4}",
                    d.paving.len(),
                    d.paving.stats.contractions,
                    h[0].wid(),
                    h[1].wid(),
                    h[2].wid()
                );
            }
        }
    }
}
