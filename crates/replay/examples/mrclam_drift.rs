//! Checks the heading-drift and distance assumptions after the calibration segment: for each
//! robot and span, the share of spans (starting every 0.05 s) whose true heading change lies
//! outside a drift bound, against the integrated command hull and the delayed commands, and
//! whose distance residual lies outside the box the tracker uses (along × across the heading
//! at the span's start; beyond 4 s the composed disc's square):
//! `cargo run --release -p setloc-replay --example mrclam_drift -- DIR`.

use setloc_replay::mrclam::{CALIBRATION_END, calibrate, distance, drift, load};
use std::path::PathBuf;

fn main() {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "data/mrclam/MRCLAM_Dataset7".into()),
    );
    let rec = load::load(&dir).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    let bounds =
        calibrate::calibrate(&rec.sensors, &rec.truth, CALIBRATION_END).unwrap_or_else(|e| {
            eprintln!("error: {e}");
            std::process::exit(2)
        });
    let d = bounds.heading_drift;
    let spans = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];
    println!(
        "delay {:.1} s; share of evaluation spans outside the bound (hull / delayed)",
        d.delay
    );
    print!("{:<7}", "robot");
    for s in spans {
        print!(" {:>13}", format!("{s} s"));
    }
    println!();
    for (r, s) in rec.sensors.robots.iter().enumerate() {
        let e = drift::SpanErrors::of(
            &s.odometry,
            &rec.truth,
            r,
            (CALIBRATION_END, rec.truth.end()),
            &spans,
            &[d.delay],
        );
        print!("robot{:<2}", r + 1);
        for (k, &span) in spans.iter().enumerate() {
            let share = |errors: &[f64], b: setloc_interval::Interval| {
                let out = errors.iter().filter(|x| !b.contains(**x)).count();
                100.0 * out as f64 / errors.len().max(1) as f64
            };
            let h = share(&e.outside[k], d.hull.over(span));
            let l = share(&e.off[0][k], d.delayed.over(span));
            print!(" {:>5.2}%/{:>5.2}%", h, l);
        }
        println!();
    }
    let d = bounds.distance;
    let body = d.residuals(None);
    println!(
        "delay {:.1} s; share of evaluation spans whose distance residual is outside the bound",
        d.delay
    );
    print!("{:<7}", "robot");
    for s in spans {
        print!(" {:>7}", format!("{s} s"));
    }
    println!();
    for (r, s) in rec.sensors.robots.iter().enumerate() {
        let e = distance::SpanResiduals::of(
            &s.odometry,
            &rec.truth,
            r,
            (CALIBRATION_END, rec.truth.end()),
            &spans,
            &[d.delay],
        );
        print!("robot{:<2}", r + 1);
        for (k, &span) in spans.iter().enumerate() {
            let [a, c] = body.over(span);
            let (along, across) = (&e.along[0][k], &e.across[0][k]);
            let out = along
                .iter()
                .zip(across)
                .filter(|(x, y)| !a.contains(**x) || !c.contains(**y))
                .count();
            print!(" {:>6.2}%", 100.0 * out as f64 / along.len().max(1) as f64);
        }
        println!();
    }
}
