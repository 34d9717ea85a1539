//! Figures of `setloc replay` (plotters, PNG and SVG like [`crate::figures`]):
//! * `replay_trajectory`: per robot, the truth, the guaranteed box every 5 s (its truth point
//!   marked), the EKF's estimates;
//! * `replay_series`: per robot, the box's width and its centre's error over time beside the
//!   EKF's error and 3σ.

use crate::figures::{SANS, both, draw_err, drone_colour};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use setloc_replay::{Replay, TrackPoint};
use std::path::{Path, PathBuf};

/// A quantity plotted over time.
type Metric = dyn Fn(&TrackPoint) -> f64;

/// Draws both figures into `dir`; returns the files.
pub fn draw(replay: &Replay, dir: &Path) -> Result<Vec<PathBuf>> {
    let n = replay.robots.len().max(1) as u32;
    let mut files = both(
        &dir.join("replay_trajectory"),
        (600 * n.min(3), 620 * n.div_ceil(3)),
        |a| trajectory(a, replay),
        |a| trajectory(a, replay),
    )?;
    let h = 300 * replay.robots.len().max(1) as u32;
    files.extend(both(
        &dir.join("replay_series"),
        (1200, h),
        |a| series(a, replay),
        |a| series(a, replay),
    )?);
    Ok(files)
}

/// The extent of all boxes and truths, with a margin.
fn extent(replay: &Replay) -> ([f64; 2], [f64; 2]) {
    let (mut x, mut y) = (
        [f64::INFINITY, f64::NEG_INFINITY],
        [f64::INFINITY, f64::NEG_INFINITY],
    );
    for p in replay.robots.iter().flat_map(|r| &r.points) {
        for (lim, iv, t) in [
            (&mut x, p.position[0], p.truth[0]),
            (&mut y, p.position[1], p.truth[1]),
        ] {
            for v in [iv.inf(), iv.sup(), t] {
                if v.is_finite() {
                    lim[0] = lim[0].min(v);
                    lim[1] = lim[1].max(v);
                }
            }
        }
    }
    if x[0] > x[1] {
        return ([0.0, 1.0], [0.0, 1.0]);
    }
    (x, y)
}

/// Seconds between the boxes drawn on the trajectory.
const BOX_EVERY: f64 = 5.0;

/// The points about every `dt` seconds.
fn every(points: &[TrackPoint], dt: f64) -> impl Iterator<Item = &TrackPoint> {
    let mut next = f64::NEG_INFINITY;
    points.iter().filter(move |p| {
        let keep = p.t >= next;
        if keep {
            next = p.t + dt;
        }
        keep
    })
}

fn trajectory<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, replay: &Replay) -> Result<()> {
    root.fill(&WHITE).map_err(draw_err)?;
    let (x, y) = extent(replay);
    let n = replay.robots.len().max(1);
    let panels = root.split_evenly((n.div_ceil(3), n.min(3)));
    for (k, (r, area)) in replay.robots.iter().zip(panels.iter()).enumerate() {
        let c = drone_colour(k);
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!(
                    "{}: truth, box every {BOX_EVERY} s (dot: truth then), EKF",
                    r.robot
                ),
                (SANS, 15),
            )
            .margin(12)
            .x_label_area_size(35)
            .y_label_area_size(45)
            .build_cartesian_2d(x[0]..x[1], y[0]..y[1])
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style((SANS, 12))
            .draw()
            .map_err(draw_err)?;
        chart
            .draw_series(
                r.points.iter().map(|p| {
                    Circle::new((p.ekf_mean[0], p.ekf_mean[1]), 1, BLACK.mix(0.4).filled())
                }),
            )
            .map_err(draw_err)?;
        chart
            .draw_series(LineSeries::new(
                r.points.iter().map(|p| (p.truth[0], p.truth[1])),
                c.stroke_width(2),
            ))
            .map_err(draw_err)?;
        for p in every(&r.points, BOX_EVERY) {
            chart
                .draw_series([Rectangle::new(
                    [
                        (p.position[0].inf(), p.position[1].inf()),
                        (p.position[0].sup(), p.position[1].sup()),
                    ],
                    c.mix(0.7).stroke_width(1),
                )])
                .map_err(draw_err)?;
            chart
                .draw_series([Circle::new((p.truth[0], p.truth[1]), 4, c.filled())])
                .map_err(draw_err)?;
        }
    }
    root.present().map_err(draw_err)
}

fn series<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, replay: &Replay) -> Result<()> {
    root.fill(&WHITE).map_err(draw_err)?;
    let panels = root.split_evenly((replay.robots.len().max(1), 1));
    for (k, (r, area)) in replay.robots.iter().zip(panels.iter()).enumerate() {
        let c = drone_colour(k);
        let width = |p: &TrackPoint| p.position[0].wid().max(p.position[1].wid());
        let err = |p: &TrackPoint| {
            (p.position[0].mid() - p.truth[0]).hypot(p.position[1].mid() - p.truth[1])
        };
        let ekf_err =
            |p: &TrackPoint| (p.ekf_mean[0] - p.truth[0]).hypot(p.ekf_mean[1] - p.truth[1]);
        // 3σ of the larger axis of the EKF's horizontal covariance.
        let ekf_3s = |p: &TrackPoint| {
            let [[a, b], [_, d]] = p.ekf_cov;
            let l = 0.5 * (a + d) + (0.25 * (a - d).powi(2) + b * b).sqrt();
            3.0 * l.max(0.0).sqrt()
        };
        let t0 = r.points.first().map_or(0.0, |p| p.t);
        let t1 = r.points.last().map_or(1.0, |p| p.t).max(t0 + 1.0);
        let hi = r
            .points
            .iter()
            .flat_map(|p| [width(p), err(p), ekf_err(p), ekf_3s(p)])
            .filter(|v| v.is_finite())
            .fold(1.0, f64::max);
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("{}: box width, errors, EKF 3σ (m)", r.robot),
                (SANS, 16),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(t0..t1, 0.0..hi * 1.05)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .label_style((SANS, 12))
            .draw()
            .map_err(draw_err)?;
        let lines: [(&str, ShapeStyle, &Metric); 4] = [
            ("max(wx, wy) of the box", c.stroke_width(2), &width),
            ("error of the box centre", c.mix(0.5).stroke_width(1), &err),
            ("EKF error", BLACK.stroke_width(1), &ekf_err),
            (
                "EKF 3σ (larger axis)",
                RGBColor(150, 150, 150).stroke_width(1),
                &ekf_3s,
            ),
        ];
        for (name, style, f) in lines {
            chart
                .draw_series(LineSeries::new(r.points.iter().map(|p| (p.t, f(p))), style))
                .map_err(draw_err)?
                .label(name)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
        }
        chart
            .configure_series_labels()
            .label_font((SANS, 12))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(draw_err)?;
    }
    root.present().map_err(draw_err)
}
