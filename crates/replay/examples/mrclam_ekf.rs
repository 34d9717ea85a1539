//! What the joint state and each of the EKF's noise rules change, on one tracker run:
//! `cargo run --release -p setloc-replay --example mrclam_ekf -- DIR [--no-coop]`.
//!
//! Prints the calibration statistics behind the noise ([`mrclam::ekf_noise`]), then per
//! variant (each of the middle rows adds one change to the row above) every robot's EKF
//! RMSE, mean 2-D NEES (2 when consistent) and share of the instants with the truth within
//! 3σ per axis, from 60 s to the end; the mean NEES on the calibration segment (from the
//! robot's start to 60 s, where the rules were chosen); the gated measurements and the
//! filter's wall-clock time.

use setloc_replay::ReplayOptions;
use setloc_replay::mrclam::{self, CALIBRATION_END, ekf, ekf_decentralised, ekf_noise::EkfNoise};
use setloc_replay::summary::{nees, robot_summary};
use std::path::PathBuf;
use std::time::Instant;

type Filter = fn(&mrclam::load::Sensors, &EkfNoise, bool, &[ekf::Start], &[f64]) -> ekf::EkfOutput;

/// Mean 2-D NEES of robot `r`'s estimates from its start to the end of the calibration
/// segment (NaN if it starts after it).
fn calibration_nees(
    out: &ekf::EkfOutput,
    r: usize,
    start: f64,
    truth: &mrclam::load::Truth,
) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for e in out.estimates[r]
        .iter()
        .filter(|e| e.t >= start && e.t < CALIBRATION_END)
    {
        let Some(p) = truth.at(r, e.t) else { continue };
        let c = e.cov;
        sum += nees(
            [e.mean[0], e.mean[1]],
            [[c[0][0], c[0][1]], [c[1][0], c[1][1]]],
            [p.x, p.y],
        );
        n += 1;
    }
    sum / n as f64
}

fn main() {
    let mut dir = PathBuf::from("data/mrclam/MRCLAM_Dataset7");
    let mut opts = ReplayOptions::default();
    for a in std::env::args().skip(1) {
        match a.as_str() {
            "--no-coop" => opts.cooperation = false,
            _ => dir = PathBuf::from(a),
        }
    }
    let fail = |e: &dyn std::fmt::Display| -> ! {
        eprintln!("error: {e}");
        std::process::exit(2)
    };
    let run = mrclam::run(&dir, &opts, &mut |_, _| {}).unwrap_or_else(|e| fail(&e));
    // The truth of the calibration segment only (for its NEES column).
    let truth = mrclam::load::load(&dir)
        .unwrap_or_else(|e| fail(&e))
        .truth
        .before(CALIBRATION_END);
    let (noise, report) = &run.ekf_noise;
    println!(
        "commands delayed by {:.1} s, scaled by {:.4} (speed) and {:.4} (yaw rate)",
        noise.delay, noise.speed_scale, noise.yaw_scale
    );
    for (what, stats) in [("speed", &report.speed), ("yaw", &report.yaw)] {
        for (span, (mean, density)) in mrclam::spans::SPANS.iter().zip(stats.iter()) {
            println!("{what} error over {span:>4} s: mean {mean:+.4}, E[e²]/T {density:.3e}");
        }
    }
    println!(
        "lag-1 correlation of consecutive errors: landmark range {:.2}, bearing {:.2}; robot range {:.2}, bearing {:.2}",
        report.correlation[0], report.correlation[1], report.correlation[2], report.correlation[3]
    );
    let naive = EkfNoise::naive(&run.bounds);
    for (name, n) in [("naive", &naive), ("calibrated", noise)] {
        println!(
            "{name:<10} noise: delay {:.1} s, speed {:.2e} m²/s, yaw {:.2e} rad²/s, landmark σ {:.3} m {:.4} rad, robot σ {:.3} m {:.4} rad",
            n.delay,
            n.speed_density,
            n.yaw_density,
            n.landmark_range.var.sqrt(),
            n.landmark_bearing.var.sqrt(),
            n.robot_range.var.sqrt(),
            n.robot_bearing.var.sqrt()
        );
    }
    let delayed = EkfNoise {
        delay: noise.delay,
        ..naive
    };
    let rates = EkfNoise {
        speed_density: report.unscaled_density[0],
        yaw_density: report.unscaled_density[1],
        ..delayed
    };
    let scaled = EkfNoise {
        speed_scale: noise.speed_scale,
        yaw_scale: noise.yaw_scale,
        speed_density: noise.speed_density,
        yaw_density: noise.yaw_density,
        ..rates
    };
    let joint: Filter = |s, n, c, st, e| ekf::run(s, n, c, st, e).expect("at most five robots");
    let decentralised: Filter = ekf_decentralised::run;
    let variants: [(&str, Filter, &EkfNoise); 7] = [
        ("per-robot, naive noise", decentralised, &naive),
        ("joint, naive noise", joint, &naive),
        ("+ delayed commands", joint, &delayed),
        ("+ rate densities over spans", joint, &rates),
        ("+ command scales", joint, &scaled),
        ("+ measurement correlation", joint, noise),
        ("per-robot, calibrated noise", decentralised, noise),
    ];
    println!(
        "cooperation = {}; per robot: RMSE (m) / NEES / within 3σ (%) from {CALIBRATION_END} s; NEES on the calibration segment",
        opts.cooperation
    );
    for (name, filter, n) in variants {
        let clock = Instant::now();
        let out = filter(&run.sensors, n, opts.cooperation, &run.ekf_start, &run.eval);
        let secs = clock.elapsed().as_secs_f64();
        let cells: Vec<String> = run
            .with_ekf(&out)
            .iter()
            .map(|t| {
                let s = robot_summary(t);
                format!(
                    "{:.3}/{:4.1}/{:3.0}",
                    s.ekf_rmse,
                    s.ekf_nees,
                    100.0 * s.ekf_within_3sigma
                )
            })
            .collect();
        let calib: Vec<String> = (0..run.ekf_start.len())
            .map(|r| {
                format!(
                    "{:.1}",
                    calibration_nees(&out, r, run.ekf_start[r].t, &truth)
                )
            })
            .collect();
        let gated: usize = out.gated.iter().sum();
        println!(
            "{name:<28} {}  calib {}  gated {gated:>4}  {secs:.2} s",
            cells.join("  "),
            calib.join(" ")
        );
    }
}
