//! Replay of a MILUV run: loader ([`load`], [`config`]), bounds from a calibration segment
//! ([`bounds`]), the guaranteed tracker (`setloc_track::Tracker`), its fixed-lag smoother ([`smoother`],
//! with `lag`) and the EKF beside it ([`ekf`]).
//!
//! Every measurement of the run is replayed once, in time order: a range between a tag and an
//! anchor corrects the tag's drone; a range between two drones' tags corrects both, each with
//! the other's box at that instant (cooperation; ignored with `--no-coop`); a height corrects its
//! drone. The boxes and the EKF are read at 10 Hz evaluation instants after the calibration
//! segment, the motion capture interpolated there.

pub mod bounds;
pub mod combined;
pub mod config;
pub mod drone;
pub mod ekf;
pub mod load;
pub mod schedule;
pub mod smoother;
pub mod truth;

use crate::{
    BoundRecord, Layout, NoiseRecord, Replay, ReplayError, ReplayOptions, RobotTrack, TrackPoint,
};
use bounds::{Bounds, MAX_TRUTH_GAP};
use ekf::{Ekf, EkfParams, Observation};
use load::Run;
use schedule::{Schedule, Step, StepKind};
use setloc_interval::Interval;
use setloc_track::{Measurement, Tracker, TrackerOptions};
use smoother::{Node, RingEnd, Smoother};
use std::path::Path;
use std::time::Instant;

/// Evaluation rate (Hz).
pub const EVAL_HZ: f64 = 10.0;

/// Assumed bound on each horizontal velocity component (m/s): the platform's envelope, not
/// chosen from the calibration segment (the drones fly slower there, 0.4 m/s at most, than
/// later, about 1 m/s); the motion capture's largest speed over the run is reported beside it.
pub const V_HORIZONTAL: f64 = 1.5;
/// Assumed bound on the vertical velocity (m/s) (take-off and landing reach 1.4 m/s).
pub const V_VERTICAL: f64 = 2.0;
/// Window of the relaxed intersection: the last 8 ranges of a drone, none older than 4 s.
pub const WINDOW: usize = 8;
/// See [`WINDOW`].
pub const MAX_AGE: f64 = 4.0;

/// Replays the recording in `dir`; a bound its calibration segment cannot choose comes from
/// `bounds` (a bounds file another replay wrote) if given.
pub fn replay(
    dir: &Path,
    opts: &ReplayOptions,
    bounds: Option<&bounds::BoundsFile>,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<Replay, ReplayError> {
    let run = Run::read(dir)?;
    if run.drones.len() > ekf::MAX_DRONES {
        return Err(ReplayError::Solve(format!(
            "{}: {} drones, the EKF holds at most {}",
            dir.display(),
            run.drones.len(),
            ekf::MAX_DRONES
        )));
    }
    let bounds = Bounds::from_calibration_or(&run, bounds)
        .map_err(|m| ReplayError::Solve(format!("{}: {m}", dir.display())))?;
    Ok(replay_run(&run, &bounds, opts, progress))
}

/// The flight volume: the anchors' horizontal hull, and from 0.5 m below the lowest floor
/// offset to 1 m above the highest anchor (assumed to hold at all times).
pub fn prior_box(run: &Run) -> [Interval; 3] {
    let a = &run.config.anchors;
    let span = |k: usize| {
        let lo = a
            .iter()
            .map(|a| a.position[k])
            .fold(f64::INFINITY, f64::min);
        let hi = a
            .iter()
            .map(|a| a.position[k])
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi)
    };
    let floor = run
        .drones
        .iter()
        .map(|d| d.height_bias)
        .fold(f64::INFINITY, f64::min);
    let ((x0, x1), (y0, y1), (_, z1)) = (span(0), span(1), span(2));
    [
        Interval::new(x0, x1),
        Interval::new(y0, y1),
        Interval::new(floor - 0.5, z1 + 1.0),
    ]
}

/// `|v|` in plain f64: for the EKF's variances only (statistics, not a bound).
fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The largest horizontal speed component of the motion capture over the run (evaluation
/// only: reported beside the assumed bound), from positions 0.1 s apart.
fn truth_max_speed(run: &Run) -> f64 {
    let mut v: f64 = 0.0;
    for poses in &run.truth {
        let step = 10;
        for w in poses.windows(step + 1) {
            let (a, b) = (&w[0], &w[step]);
            let dt = b.t - a.t;
            if dt > 0.0 && dt < 0.2 {
                v = v
                    .max(((b.p[0] - a.p[0]) / dt).abs())
                    .max(((b.p[1] - a.p[1]) / dt).abs());
            }
        }
    }
    v
}

/// The EKF's noise as records for `summary.json`.
fn ekf_noise_records(b: &Bounds, p: &EkfParams) -> Vec<NoiseRecord> {
    let seg = format!(
        "the calibration segment (the first {:.0} s after the first range)",
        bounds::CALIBRATION_SECONDS
    );
    let mut out = vec![NoiseRecord::new(
        "accel_psd",
        p.accel_psd,
        format!(
            "white acceleration spectral density (m²/s³): variance of the truth's horizontal acceleration on {seg} × 1 s"
        ),
    )];
    for (name, e, extra) in [
        (
            "anchor_range",
            &b.anchor,
            " (each range adds |l|²/3 to the variance for a lever arm l)",
        ),
        (
            "inter_range",
            &b.inter,
            " (each range adds |l|²/3 to the variance per lever arm l)",
        ),
        ("height", &b.height, ""),
    ] {
        out.push(NoiseRecord::new(
            &format!("{name}_mean"),
            e.mean,
            format!("mean of the errors on {seg}"),
        ));
        out.push(NoiseRecord::new(
            &format!("{name}_std"),
            e.std,
            format!("standard deviation of the errors on {seg}{extra}"),
        ));
    }
    out.push(NoiseRecord::new("gate_sigmas", p.gate_sigmas, "innovation gate (σ), from the end of the calibration segment on (the filter converges before it)"));
    out
}

/// Acceleration spectral density for the EKF from the calibration segment's motion capture:
/// the variance of its horizontal acceleration (second differences 0.1 s apart) times 1 s.
fn calibration_accel_psd(run: &Run, t1: f64) -> f64 {
    let mut acc = Vec::new();
    for poses in &run.truth {
        let mut t = poses.first().map_or(0.0, |p| p.t);
        while t + 0.2 < t1 {
            let p: Vec<_> = [t, t + 0.1, t + 0.2]
                .iter()
                .filter_map(|&s| truth::pose_at(poses, s, MAX_TRUTH_GAP))
                .collect();
            if p.len() == 3 {
                for k in 0..2 {
                    acc.push((p[2].p[k] - 2.0 * p[1].p[k] + p[0].p[k]) / 0.01);
                }
            }
            t += 0.1;
        }
    }
    let n = acc.len().max(1) as f64;
    (acc.iter().map(|a| a * a).sum::<f64>() / n).max(1e-4)
}

/// Replaces each track point's box by the fixed-lag smoothed one (same instants), adding the
/// time taken to the drones' solve time (shared equally).
fn smooth_tracks(
    tracks: &mut [RobotTrack],
    nodes: &[Vec<Node>],
    params: &TrackerOptions,
    lag: f64,
    cooperation: bool,
) {
    let started = Instant::now();
    let mut smoother = Smoother::default();
    let mut boxes = Vec::with_capacity(nodes.len());
    let mut next = vec![0usize; tracks.len()];
    let mut times: Vec<f64> = tracks
        .iter()
        .flat_map(|tr| tr.points.iter().map(|p| p.t))
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    for &t in &times {
        smoother.boxes_at(nodes, params, t, lag, cooperation, &mut boxes);
        for (i, tr) in tracks.iter_mut().enumerate() {
            if let Some(p) = tr.points.get_mut(next[i]).filter(|p| p.t == t) {
                p.position = [boxes[i][0], boxes[i][1]];
                next[i] += 1;
            }
        }
    }
    let share = started.elapsed().as_secs_f64() / tracks.len().max(1) as f64;
    for tr in tracks {
        tr.solve_seconds += share;
    }
}

/// Replays a loaded run with the given bounds.
///
/// # Panics
/// With more than [`ekf::MAX_DRONES`] drones ([`replay`] reports it as an error).
pub fn replay_run(
    run: &Run,
    bounds: &Bounds,
    opts: &ReplayOptions,
    progress: &mut dyn FnMut(f64, f64),
) -> Replay {
    let n = run.drones.len();
    let schedule = Schedule::of(run, bounds, opts.cooperation);
    let (params, t0, t_end) = (schedule.params, schedule.t0, schedule.t_end);
    let prior = params.prior;
    let mut trackers: Vec<Tracker> = (0..n).map(|_| Tracker::new(params, t0)).collect();
    let centre = prior.map(|i| i.mid());
    let half = prior.map(|i| i.rad());
    let ekf_params = EkfParams {
        accel_psd: calibration_accel_psd(run, bounds.calibration_end),
        gate_sigmas: 3.0,
        gate_from: bounds.calibration_end,
    };
    let mut ekf = Ekf::new(&vec![centre; n], half, 0.5, t0, ekf_params);
    let mut tracks: Vec<RobotTrack> = run
        .drones
        .iter()
        .map(|d| RobotTrack {
            robot: d.name.clone(),
            points: Vec::new(),
            solve_seconds: 0.0,
            ekf_seconds: 0.0,
            assumption: Default::default(),
        })
        .collect();
    // Every correction of every drone, for the smoother.
    let mut nodes: Vec<Vec<Node>> = vec![Vec::new(); n];
    let node = |tr: &Tracker, ring: Option<(RingEnd, Interval)>, q: usize| Node {
        t: tr.time(),
        state: tr.state(),
        ring: ring.filter(|_| q == 0),
    };
    let mut t_eval = schedule.eval_start;
    let mut last_progress = t0;
    let end = Step {
        t: f64::INFINITY,
        kind: StepKind::Height {
            i: usize::MAX,
            z: Interval::EMPTY,
            value: 0.0,
        },
    };
    for &Step { t, kind } in schedule.steps.iter().chain(std::iter::once(&end)) {
        // Evaluation instants before this step read the state of the last correction.
        while t_eval <= t.min(t_end) {
            for (i, tr) in tracks.iter_mut().enumerate() {
                let Some(truth) = truth::pose_at(&run.truth[i], t_eval, MAX_TRUTH_GAP) else {
                    continue;
                };
                let b = trackers[i].predict(t_eval);
                let (ekf_mean, ekf_cov) = ekf.horizontal_at(i, t_eval);
                tr.points.push(TrackPoint {
                    t: t_eval,
                    position: [b[0], b[1]],
                    truth: [truth.p[0], truth.p[1]],
                    ekf_mean,
                    ekf_cov,
                });
            }
            t_eval = Schedule::next_eval(t_eval);
        }
        if !t.is_finite() {
            break;
        }
        if t - last_progress >= 1.0 {
            progress(t - t0, t_end - t0);
            last_progress = t;
        }
        let started = Instant::now();
        let ekf_time;
        let i = match kind {
            StepKind::Height { i, z, value } => {
                let s = trackers[i].correct(Measurement::Height { t, z }, opts.max_outliers);
                tracks[i].assumption.record(&s);
                nodes[i].push(node(&trackers[i], None, s.q));
                let e = Instant::now();
                ekf.predict(t);
                ekf.update(
                    Observation::Height { i },
                    value,
                    bounds.height.mean,
                    bounds.height.std.powi(2),
                );
                ekf_time = e.elapsed().as_secs_f64();
                i
            }
            StepKind::Anchor {
                i,
                a,
                rho,
                range,
                lever,
            } => {
                let s = trackers[i].correct(
                    Measurement::Range {
                        t,
                        centre: a.map(Interval::point),
                        rho,
                    },
                    opts.max_outliers,
                );
                tracks[i].assumption.record(&s);
                nodes[i].push(node(&trackers[i], Some((RingEnd::Anchor(a), rho)), s.q));
                let e = Instant::now();
                ekf.predict(t);
                let var = bounds.anchor.std.powi(2) + norm(lever).powi(2) / 3.0;
                ekf.update(Observation::Anchor { i, a }, range, bounds.anchor.mean, var);
                ekf_time = e.elapsed().as_secs_f64();
                i
            }
            StepKind::Inter {
                i,
                j,
                rho,
                range,
                li,
                lj,
            } => {
                // Each end is corrected with the other's box at this instant.
                let bj = trackers[j].predict(t);
                let s = trackers[i]
                    .correct(Measurement::Range { t, centre: bj, rho }, opts.max_outliers);
                tracks[i].assumption.record(&s);
                let (ki, kj) = (nodes[i].len(), nodes[j].len());
                let ring = Some((RingEnd::Drone { j, k: kj }, rho));
                nodes[i].push(node(&trackers[i], ring, s.q));
                let bi = trackers[i].predict(t);
                let s = trackers[j]
                    .correct(Measurement::Range { t, centre: bi, rho }, opts.max_outliers);
                tracks[j].assumption.record(&s);
                let ring = Some((RingEnd::Drone { j: i, k: ki }, rho));
                nodes[j].push(node(&trackers[j], ring, s.q));
                let e = Instant::now();
                ekf.predict(t);
                let var = bounds.inter.std.powi(2) + (norm(li).powi(2) + norm(lj).powi(2)) / 3.0;
                ekf.update(Observation::Inter { i, j }, range, bounds.inter.mean, var);
                ekf_time = e.elapsed().as_secs_f64();
                i
            }
        };
        let all = started.elapsed().as_secs_f64();
        tracks[i].solve_seconds += all - ekf_time;
        tracks[i].ekf_seconds += ekf_time;
    }
    if let Some(lag) = opts.lag {
        smooth_tracks(&mut tracks, &nodes, &params, lag, opts.cooperation);
    }
    progress(t_end - t0, t_end - t0);
    let mut records = bounds.records();
    records.push(BoundRecord {
        name: "speed_horizontal".into(),
        lo: -V_HORIZONTAL,
        hi: V_HORIZONTAL,
        rule: format!(
            "assumed per axis (the platform's envelope); the motion capture's largest over the run is {:.2} m/s (checked, evaluation only)",
            truth_max_speed(run)
        ),
    });
    records.push(BoundRecord {
        name: "speed_vertical".into(),
        lo: -V_VERTICAL,
        hi: V_VERTICAL,
        rule: "assumed (take-off and landing reach about 1.4 m/s)".into(),
    });
    if let Some(lag) = opts.lag {
        records.push(BoundRecord {
            name: "smoothing_lag".into(),
            lo: 0.0,
            hi: lag,
            rule: "fixed-lag smoother (non-causal): each box also uses the measurements up to this many seconds later, carried back by the speed bound".into(),
        });
    }
    for (k, name) in ["prior_x", "prior_y", "prior_z"].into_iter().enumerate() {
        records.push(BoundRecord {
            name: name.into(),
            lo: prior[k].inf(),
            hi: prior[k].sup(),
            rule: "flight volume assumed: the anchors' horizontal hull; z from 0.5 m below the floor to 1 m above the highest anchor".into(),
        });
    }
    Replay {
        layout: Layout::Miluv,
        options: *opts,
        recording_seconds: t_end - t0,
        robots: tracks,
        bounds: records,
        ekf_noise: ekf_noise_records(bounds, &ekf_params),
        notes: skip_notes(run),
        bounds_file: serde_json::to_string_pretty(&bounds.to_file_json()).ok(),
    }
}

/// What the replay left out of the run, stated.
pub fn skip_notes(run: &Run) -> Vec<String> {
    let mut notes = Vec::new();
    if run.absent_drone_ranges > 0 {
        notes.push(format!(
            "{} ranges skipped: one end is a tag of a drone tags.yaml lists but the run does not hold",
            run.absent_drone_ranges
        ));
    }
    notes
}
