//! Solve drone 0 of a scenario file and print box count, hull widths and time, for each
//! attitude model and centred-form setting.
//! Run: `cargo run --release -p setloc-model --example one_drone -- testdata/codac/scenario.json 0.01`

use setloc_model::Scenario;
use setloc_model::csp::{AttitudeModel, Combination, Contraction, SolveOptions, solve_drone};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map(String::as_str)
        .unwrap_or("testdata/codac/scenario.json");
    let eps: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.01);
    let scn = Scenario::from_path(path).expect("scenario");
    tape_size(&scn);
    if args.get(3).map(String::as_str) == Some("small") {
        small_box(&scn, eps);
        return;
    }
    if args.get(3).map(String::as_str) == Some("attitude") {
        attitude_report(&scn, eps);
        return;
    }
    if let (Some(z), Some(a)) = (
        args.get(3).and_then(|s| s.parse().ok()),
        args.get(4).and_then(|s| s.parse().ok()),
    ) {
        tight_bisected(&scn, eps, z, a);
        return;
    }
    for attitude in [AttitudeModel::Constants, AttitudeModel::Shared] {
        let joint = Contraction::Joint(Combination::LinearPrograms);
        for (contraction, fixpoint_ratio) in [
            (Contraction::Hc4, 0.0),
            (Contraction::Centred, 0.0),
            (Contraction::Centred, 0.05),
            (Contraction::Centred, 0.1),
            (Contraction::Centred, 0.2),
            (joint, 0.0),
            (joint, 0.05),
            (joint, 0.1),
            (joint, 0.2),
        ] {
            let opts = SolveOptions {
                eps,
                yaw_eps: eps,
                attitude,
                contraction,
                fixpoint_ratio,
                projection: Some(projection()),
                ..Default::default()
            };
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..21 {
                let d = solve_drone(&scn, &scn.drones[drone_index()], &opts, &[]).expect("solve");
                times.push(d.solve_ms);
                last = Some(d);
            }
            times.sort_by(f64::total_cmp);
            let d = last.unwrap();
            let h = d.hull3();
            println!(
                "{attitude:?} {contraction:?} fix {fixpoint_ratio}: {:?} {} boxes, {} contractions, widths {:.4} {:.4} {:.4}, median {:.3} ms",
                d.status,
                d.paving.len(),
                d.paving.stats.contractions,
                h[0].wid(),
                h[1].wid(),
                h[2].wid(),
                times[10]
            );
        }
    }
}

fn tape_size(scn: &Scenario) {
    use setloc_model::csp::{CspForm, DroneCsp, Which};
    let csp = DroneCsp::build(
        scn,
        &scn.drones[drone_index()],
        Which::ImageAndBase,
        CspForm {
            attitude: AttitudeModel::Constants,
            contraction: Contraction::Centred,
            ..Default::default()
        },
        &[],
    )
    .unwrap();
    println!(
        "tape: {} instrs, {} slots",
        csp.ctc.tape().instrs().len(),
        csp.ctc.tape().n_slots()
    );
    let mut c = csp.ctc.clone();
    let t = std::time::Instant::now();
    for _ in 0..10000 {
        let mut b = csp.x0.clone();
        setloc_ctc::Contractor::contract(&mut c, &mut b);
    }
    println!(
        "one contraction of the prior box: {:.2} µs",
        t.elapsed().as_secs_f64() * 1e6 / 10000.0
    );
}

/// Tight mode with bisected attitude: `one_drone FILE EPS ZEPS ANGEPS`.
pub fn tight_bisected(scn: &Scenario, eps: f64, zeps: f64, aeps: f64) {
    let opts = SolveOptions {
        eps,
        yaw_eps: eps,
        attitude: AttitudeModel::Shared,
        attitude_eps: [zeps, aeps, aeps],
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let d = solve_drone(scn, &scn.drones[drone_index()], &opts, &[]).expect("solve");
    let h = d.hull3();
    println!(
        "Shared bisected z {zeps} ang {aeps}: {} boxes, widths {:.4} {:.4} {:.4}, {:.1} ms",
        d.paving.len(),
        h[0].wid(),
        h[1].wid(),
        h[2].wid(),
        t.elapsed().as_secs_f64() * 1e3
    );
}

/// Prints the attitude part of tight-mode boxes (how much the shared variables are narrowed).
pub fn attitude_report(scn: &Scenario, eps: f64) {
    let opts = SolveOptions {
        eps,
        yaw_eps: eps,
        attitude: AttitudeModel::Shared,
        ..Default::default()
    };
    let d = solve_drone(scn, &scn.drones[drone_index()], &opts, &[]).expect("solve");
    let m = &scn.drones[drone_index()];
    println!(
        "measured z {:.5} roll {:.6} pitch {:.6}",
        m.z.wid(),
        m.roll.wid(),
        m.pitch.wid()
    );
    let h = d.paving.hull();
    println!(
        "hull     z {:.5} roll {:.6} pitch {:.6}",
        h[3].wid(),
        h[4].wid(),
        h[5].wid()
    );
    let mean = |k: usize| d.paving.iter().map(|b| b[k].wid()).sum::<f64>() / d.paving.len() as f64;
    println!(
        "mean box z {:.5} roll {:.6} pitch {:.6} | x {:.5} y {:.5} yaw {:.5}",
        mean(3),
        mean(4),
        mean(5),
        mean(0),
        mean(1),
        mean(2)
    );
}

/// Contraction power on one small box around the truth, per centred-form variant.
pub fn small_box(scn: &Scenario, r: f64) {
    use setloc_ctc::Contractor;
    use setloc_interval::{Interval, IntervalBox};
    use setloc_model::csp::{CspForm, DroneCsp, Which};
    let d = &scn.drones[drone_index()];
    let t = d.true_pose.unwrap();
    for attitude in [AttitudeModel::Constants, AttitudeModel::Shared] {
        for cf in [
            Contraction::Hc4,
            Contraction::Centred,
            Contraction::Joint(Combination::LeastSquares),
        ] {
            let mut csp = DroneCsp::build(
                scn,
                d,
                Which::ImageAndBase,
                CspForm {
                    attitude,
                    contraction: cf,
                    ..Default::default()
                },
                &[],
            )
            .unwrap();
            let mut b: Vec<Interval> = vec![
                Interval::centered(t.x, r),
                Interval::centered(t.y, r),
                Interval::centered(t.yaw, r),
            ];
            if attitude == AttitudeModel::Shared {
                b.extend([d.z, d.roll, d.pitch]);
            }
            let mut b = IntervalBox::new(&b);
            for _ in 0..20 {
                csp.ctc.contract(&mut b);
            }
            let w: Vec<String> = b.iter().map(|i| format!("{:.5}", i.wid())).collect();
            println!("{attitude:?} {cf:?} r={r}: {}", w.join(" "));
        }
    }
}

/// The drone to solve: `DRONE=k` in the environment (default 0).
fn drone_index() -> usize {
    std::env::var("DRONE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

/// The projection form: `PROJECTION=pixel` in the environment (default: ray).
fn projection() -> setloc_model::csp::ProjectionForm {
    match std::env::var("PROJECTION").as_deref() {
        Ok("pixel") => setloc_model::csp::ProjectionForm::Pixel,
        _ => setloc_model::csp::ProjectionForm::Ray,
    }
}
