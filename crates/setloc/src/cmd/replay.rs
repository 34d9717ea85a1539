//! `setloc replay`: replays a real recording (`setloc-replay`), prints the per-robot table and
//! writes `summary.json`, `track.csv` and the figures. This file wires the flags, shows the
//! progress and prints.

use super::Outcome;
use crate::cli::ReplayArgs;
use crate::replay_figures;
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use setloc_replay::summary::{Summary, summarize};
use setloc_replay::{Replay, ReplayOptions};
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Runs `setloc replay`.
pub fn run(a: &ReplayArgs) -> Result<Outcome> {
    let opts = ReplayOptions {
        cooperation: !a.no_coop,
        max_outliers: a.max_outliers,
        lag: a.lag,
    };
    let bar = if a.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template("{spinner} recording {bar:40} {msg} [{elapsed}]")
                .expect("valid template"),
        );
        b
    };
    let start = Instant::now();
    let replay = setloc_replay::replay_with_bounds(
        &a.dir,
        &opts,
        a.bounds.as_deref(),
        &mut |done, total| {
            if total > 0.0 {
                bar.set_position((done / total * 1000.0) as u64);
                bar.set_message(format!("{done:.0}/{total:.0} s"));
            }
        },
    )?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let summary = summarize(&replay, wall);
    print!("{}", table_text(&summary));
    std::fs::create_dir_all(&a.out_dir)
        .with_context(|| format!("{}: cannot create", a.out_dir.display()))?;
    let mut files = vec![
        write_summary(&a.out_dir, &summary)?,
        write_track_csv(&a.out_dir, &replay)?,
    ];
    if let Some(json) = &replay.bounds_file {
        let p = a.out_dir.join("bounds.json");
        std::fs::write(&p, json).with_context(|| format!("writing {}", p.display()))?;
        files.push(p);
    }
    files.extend(replay_figures::draw(&replay, &a.out_dir)?);
    super::eval::print_files(&files);
    Ok(Outcome::Solved)
}

/// The per-robot table, the bounds and the timing, as printed.
pub fn table_text(s: &Summary) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} replay, cooperation {}, max outliers {}: {:.1} s of recording in {:.3} s ({:.0}x real time)",
        s.layout,
        if s.cooperation { "on" } else { "off" },
        s.max_outliers,
        s.recording_seconds,
        s.wall_seconds,
        s.real_time_factor
    );
    let _ = writeln!(
        out,
        "{:<8} {:>6} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}",
        "robot",
        "epochs",
        "contain",
        "width x",
        "width y",
        "rmse",
        "ekf rmse",
        "ekf nees",
        "q raised",
        "time s"
    );
    for r in &s.robots {
        let _ = writeln!(
            out,
            "{:<8} {:>6} {:>7.2}% {:>8.3} {:>8.3} {:>8.3} {:>8.3} {:>8.2} {:>8} {:>8.3}",
            r.robot,
            r.epochs,
            100.0 * r.containment,
            r.mean_width_x,
            r.mean_width_y,
            r.rmse,
            r.ekf_rmse,
            r.ekf_nees,
            r.q_raised,
            r.solve_seconds + r.ekf_seconds
        );
    }
    let _ = writeln!(out, "bounds:");
    for b in &s.bounds {
        let _ = writeln!(
            out,
            "  {:<24} [{:.3}, {:.3}]  {}",
            b.name, b.lo, b.hi, b.rule
        );
    }
    for n in &s.notes {
        let _ = writeln!(out, "note: {n}");
    }
    let _ = writeln!(out, "EKF noise:");
    for n in &s.ekf_noise {
        let _ = writeln!(out, "  {:<24} {:<16.4}  {}", n.name, n.value, n.rule);
    }
    out
}

pub(crate) fn write_summary(dir: &Path, s: &Summary) -> Result<PathBuf> {
    let path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(s).context("encoding summary.json")?;
    std::fs::write(&path, text + "\n").with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// One row per robot and evaluation instant: the box, the truth, the EKF.
pub(crate) fn write_track_csv(dir: &Path, replay: &Replay) -> Result<PathBuf> {
    let path = dir.join("track.csv");
    let mut text = String::from(
        "robot,t,x_lo,x_hi,y_lo,y_hi,truth_x,truth_y,ekf_x,ekf_y,ekf_var_x,ekf_cov_xy,ekf_var_y,contained\n",
    );
    for r in &replay.robots {
        for p in &r.points {
            let inside = setloc_track::BoxVsTruth::of(p.position, p.truth).inside;
            let _ = writeln!(
                text,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.robot,
                p.t,
                p.position[0].inf(),
                p.position[0].sup(),
                p.position[1].inf(),
                p.position[1].sup(),
                p.truth[0],
                p.truth[1],
                p.ekf_mean[0],
                p.ekf_mean[1],
                p.ekf_cov[0][0],
                p.ekf_cov[0][1],
                p.ekf_cov[1][1],
                u8::from(inside)
            );
        }
    }
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}
