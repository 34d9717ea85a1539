//! Replays an MR.CLAM dataset and prints the per-robot table:
//! `cargo run --release -p setloc-replay --example mrclam -- DIR [--no-coop] [--q N] [--no-drift]
//! [--distance]` (`--no-drift`: the heading grows by the per-step rate bound alone;
//! `--distance`: the displacement is bounded over spans too, off by default).
//!
//! The EKF columns are the centralised cooperative EKF's (`ekf_*`: RMSE, mean 2-D NEES, share
//! of the instants within 3σ per axis, wall-clock time); the example `mrclam_ekf` compares it
//! with the per-robot decentralised EKF.

use setloc_model::csp::MaxOutliers;
use setloc_replay::summary::robot_summary;
use setloc_replay::{ReplayOptions, mrclam};
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut dir = PathBuf::from("data/mrclam/MRCLAM_Dataset7");
    let mut opts = ReplayOptions::default();
    let mut drift = true;
    let mut distance = false;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--no-coop" => opts.cooperation = false,
            "--no-drift" => drift = false,
            "--distance" => distance = true,
            "--q" => {
                let q = args.next().and_then(|q| q.parse().ok()).unwrap_or_else(|| {
                    eprintln!("--q needs a number");
                    std::process::exit(2)
                });
                opts.max_outliers = MaxOutliers::Fixed(q);
            }
            _ => dir = PathBuf::from(a),
        }
    }
    let clock = Instant::now();
    let cfg = mrclam::tracker::TrackerConfig {
        heading_drift: drift,
        distance,
        ..mrclam::config(&opts)
    };
    let run = match mrclam::run_with(&dir, &opts, cfg, &mut |_, _| {}) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2)
        }
    };
    let wall = clock.elapsed().as_secs_f64();
    for b in &run.replay.bounds {
        println!(
            "bound {:<24} [{:+.4}, {:+.4}]  {}",
            b.name, b.lo, b.hi, b.rule
        );
    }
    println!(
        "window m = {}, q = {}, cooperation = {}, heading drift = {}, distance = {}; start: arena ± {} m, heading in {} sectors",
        run.config.window,
        run.config.q,
        run.config.cooperation,
        run.config.heading_drift,
        run.config.distance,
        run.config.arena_margin,
        run.config.sectors
    );
    println!(
        "{:<7} {:>6} {:>8} {:>7} {:>7} {:>7} {:>8} {:>8} {:>6} {:>7} {:>7} {:>7} {:>6} {:>9}",
        "robot",
        "epochs",
        "contain",
        "wid_x",
        "wid_y",
        "rmse",
        "ekf_rmse",
        "ekf_nees",
        "ekf_3σ",
        "ekf_cpu",
        "skipped",
        "gated/nf",
        "time",
        "converged"
    );
    let mut all = (0usize, 0usize);
    for (r, track) in run.replay.robots.iter().enumerate() {
        let n = track.points.len();
        let inside = track
            .points
            .iter()
            .filter(|p| p.position[0].contains(p.truth[0]) && p.position[1].contains(p.truth[1]))
            .count();
        all = (all.0 + inside, all.1 + n);
        let mean = |f: &dyn Fn(&setloc_replay::TrackPoint) -> f64| {
            track.points.iter().map(f).sum::<f64>() / n as f64
        };
        let wx = mean(&|p| p.position[0].wid());
        let wy = mean(&|p| p.position[1].wid());
        let rmse = mean(&|p| {
            (p.position[0].mid() - p.truth[0]).powi(2) + (p.position[1].mid() - p.truth[1]).powi(2)
        })
        .sqrt();
        let ekf = robot_summary(track);
        let c = run.corrections[r];
        println!(
            "{:<7} {:>6} {:>7.2}% {:>7.3} {:>7.3} {:>7.3} {:>8.3} {:>8.2} {:>5.1}% {:>7.3} {:>7} {:>7} {:>6.2} {:>9}",
            track.robot,
            n,
            100.0 * inside as f64 / n as f64,
            wx,
            wy,
            rmse,
            ekf.ekf_rmse,
            ekf.ekf_nees,
            100.0 * ekf.ekf_within_3sigma,
            ekf.ekf_seconds,
            format!("{}/{}", c.failed, c.corrections),
            format!("{}/{}", run.ekf_gated[r], run.ekf_skipped[r]),
            track.solve_seconds + track.ekf_seconds,
            run.converged_at[r].map_or("never".to_string(), |t| format!("{t:.1} s"))
        );
    }
    // The instants where the truth is outside the box, as episodes `from..to`.
    for track in &run.replay.robots {
        let mut episodes: Vec<(f64, f64, usize)> = Vec::new();
        for p in &track.points {
            if p.position[0].contains(p.truth[0]) && p.position[1].contains(p.truth[1]) {
                continue;
            }
            match episodes.last_mut() {
                Some(e) if p.t - e.1 < 0.15 => {
                    e.1 = p.t;
                    e.2 += 1;
                }
                _ => episodes.push((p.t, p.t, 1)),
            }
        }
        for (a, b, n) in episodes {
            println!(
                "  {} truth outside: {a:.1}..{b:.1} s ({n} instants)",
                track.robot
            );
        }
    }
    println!(
        "all: containment {:.2}% of {} robot-instants; {:.0} s recorded, wall {:.2} s ({:.0}x real time for 5 robots)",
        100.0 * all.0 as f64 / all.1 as f64,
        all.1,
        run.replay.recording_seconds,
        wall,
        run.replay.recording_seconds / wall
    );
}
