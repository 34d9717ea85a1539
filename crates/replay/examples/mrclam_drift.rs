//! Checks the heading-drift and distance assumptions after the calibration segment: for each
//! robot and span, the share of spans (starting every 0.05 s) whose true heading change lies
//! outside a drift bound, against the integrated command hull and the delayed commands, and
//! whose distance residual lies outside the box the tracker uses (along × across the heading
//! at the span's start; beyond 4 s the composed disc's square):
//! `cargo run --release -p setloc-replay --example mrclam_drift -- DIR`.

use setloc_replay::mrclam::{CALIBRATION_END, calibrate, distance, drift, load};
use std::path::PathBuf;

/// The spans checked: the calibrated ones and longer, composed ones.
const SPANS: [f64; 9] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];
/// The evaluated part of the recording: from the end of the calibration segment.
const FROM: f64 = CALIBRATION_END;

/// Prints one table: a header line, a column per span `width` wide, and per robot the
/// cells `cell(robot, span index)`.
fn table(title: &str, robots: usize, width: usize, cell: impl Fn(usize, usize) -> String) {
    println!("{title}");
    print!("{:<7}", "robot");
    for s in SPANS {
        print!(" {:>width$}", format!("{s} s"));
    }
    println!();
    for r in 0..robots {
        print!("robot{:<2}", r + 1);
        for k in 0..SPANS.len() {
            print!(" {:>width$}", cell(r, k));
        }
        println!();
    }
}

/// The share (%) of `n` spans of which `out` are outside.
fn share(out: usize, n: usize) -> f64 {
    100.0 * out as f64 / n.max(1) as f64
}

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
    let robots = &rec.sensors.robots;
    let segment = (FROM, rec.truth.end());

    let d = bounds.heading_drift;
    let drift: Vec<_> = robots
        .iter()
        .enumerate()
        .map(|(r, s)| {
            drift::SpanErrors::of(&s.odometry, &rec.truth, r, segment, &SPANS, &[d.delay])
        })
        .collect();
    let outside = |errors: &[f64], b: setloc_interval::Interval| {
        share(
            errors.iter().filter(|x| !b.contains(**x)).count(),
            errors.len(),
        )
    };
    table(
        &format!(
            "delay {:.1} s; share of evaluation spans outside the bound (hull / delayed)",
            d.delay
        ),
        robots.len(),
        13,
        |r, k| {
            let h = outside(&drift[r].outside[k], d.hull.over(SPANS[k]));
            let l = outside(&drift[r].off[0][k], d.delayed.over(SPANS[k]));
            format!("{h:>5.2}%/{l:>5.2}%")
        },
    );

    let d = bounds.distance;
    let body = d.residuals(None);
    let residuals: Vec<_> = robots
        .iter()
        .enumerate()
        .map(|(r, s)| {
            distance::SpanResiduals::of(&s.odometry, &rec.truth, r, segment, &SPANS, &[d.delay])
        })
        .collect();
    table(
        &format!(
            "delay {:.1} s; share of evaluation spans whose distance residual is outside the bound",
            d.delay
        ),
        robots.len(),
        7,
        |r, k| {
            let [a, c] = body.over(SPANS[k]);
            let (along, across) = (&residuals[r].along[0][k], &residuals[r].across[0][k]);
            let out = along
                .iter()
                .zip(across)
                .filter(|(x, y)| !a.contains(**x) || !c.contains(**y))
                .count();
            format!("{:.2}%", share(out, along.len()))
        },
    );
}
