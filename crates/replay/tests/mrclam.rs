//! The MR.CLAM replay on the 80 s slice of Dataset 7 in `testdata/replay/mrclam/` (60 s of
//! calibration, 20 s evaluated): containment of the truth, the EKF beside it, the truth kept
//! from the estimators, the heading drift and distance bounds narrowing the boxes, and clear
//! errors for malformed files.

use setloc_model::csp::MaxOutliers;
use setloc_replay::mrclam::{self, CALIBRATION_END, MrClamRun};
use setloc_replay::summary::robot_summary;
use setloc_replay::{ReplayError, ReplayOptions, RobotTrack};
use std::path::{Path, PathBuf};

fn slice() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/replay/mrclam")
}

/// A copy of the slice in a fresh temporary directory, with `edit(file name, text)` applied
/// to every file.
struct Copy(PathBuf);

impl Copy {
    fn new(name: &str, edit: impl Fn(&str, String) -> String) -> Copy {
        let dir = std::env::temp_dir().join(format!("setloc-mrclam-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for entry in std::fs::read_dir(slice()).unwrap() {
            let path = entry.unwrap().path();
            let file = path.file_name().unwrap().to_str().unwrap().to_owned();
            if file.ends_with(".dat") {
                let text = std::fs::read_to_string(&path).unwrap();
                std::fs::write(dir.join(&file), edit(&file, text)).unwrap();
            }
        }
        Copy(dir)
    }
}

impl Drop for Copy {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run(dir: &Path, cooperation: bool) -> MrClamRun {
    let opts = ReplayOptions {
        cooperation,
        max_outliers: MaxOutliers::Auto,
        lag: None,
    };
    mrclam::run(dir, &opts, &mut |_, _| {}).unwrap()
}

fn contained(t: &RobotTrack) -> usize {
    t.points
        .iter()
        .filter(|p| p.position[0].contains(p.truth[0]) && p.position[1].contains(p.truth[1]))
        .count()
}

fn mean_width(t: &RobotTrack) -> f64 {
    t.points
        .iter()
        .map(|p| p.position[0].wid().max(p.position[1].wid()))
        .sum::<f64>()
        / t.points.len() as f64
}

#[test]
fn every_robot_box_holds_the_truth_stays_bounded_and_cooperation_narrows_it() {
    let mut widths = Vec::new();
    for cooperation in [true, false] {
        let r = run(&slice(), cooperation);
        assert_eq!(r.replay.robots.len(), 5);
        let mut total = 0.0;
        for t in &r.replay.robots {
            // 20 s at 10 Hz after the calibration segment.
            assert!(
                t.points.len() >= 195,
                "{}: {} points",
                t.robot,
                t.points.len()
            );
            assert!(t.points.iter().all(|p| p.t >= CALIBRATION_END));
            // On this slice the truth is inside every box, for every robot.
            assert_eq!(
                contained(t),
                t.points.len(),
                "{} (cooperation {cooperation})",
                t.robot
            );
            // Bounded: never wider than the arena it started in (the landmarks' extent, 9 m in
            // y, ± the arena margin), while the robot's heading is still ambiguous.
            let w = mean_width(t);
            let arena = 8.99 + 2.0 * mrclam::ARENA_MARGIN;
            assert!(w.is_finite() && w <= arena, "{}: mean width {w}", t.robot);
            total += w;
        }
        // Started with no pose knowledge, the heading sectors of every robot but robot 1 (it
        // sees two landmarks close together for most of the slice) merge into one box within
        // the calibration segment; the converged boxes are narrow.
        for (k, (t, c)) in r.replay.robots.iter().zip(&r.converged_at).enumerate() {
            if k == 0 {
                continue;
            }
            assert!(
                c.is_some_and(|c| c < CALIBRATION_END),
                "{} converged at {c:?} (cooperation {cooperation})",
                t.robot
            );
            let w = mean_width(t);
            assert!(w < 6.0, "{}: mean width {w} after convergence", t.robot);
        }
        widths.push(total);
    }
    assert!(
        widths[0] < widths[1],
        "cooperation: {} m, alone: {} m",
        widths[0],
        widths[1]
    );
}

#[test]
fn the_ekf_runs_beside_it_and_is_reasonable() {
    let r = run(&slice(), true);
    for t in &r.replay.robots {
        let s = robot_summary(t);
        // Started from the tracker's first single box (metres wide), not from the truth: on
        // this slice the centralised filter is 0.04-0.08 m off, NEES 1.5-2.8.
        assert!(s.ekf_rmse < 0.15, "{}: EKF RMSE {}", t.robot, s.ekf_rmse);
        assert!(s.ekf_nees < 6.0, "{}: EKF NEES {}", t.robot, s.ekf_nees);
        for p in &t.points {
            let c = p.ekf_cov;
            assert!(c[0][0] > 0.0 && c[1][1] > 0.0 && c[0][0] * c[1][1] > c[0][1] * c[1][0]);
        }
    }
    // The noise the filter used is recorded for summary.json, value for value.
    let noise = &r.ekf_noise.0;
    let recorded = |name: &str| {
        r.replay
            .ekf_noise
            .iter()
            .find(|n| n.name == name)
            .unwrap_or_else(|| panic!("{name} not recorded"))
            .value
    };
    assert_eq!(recorded("command_delay_s"), noise.delay);
    assert_eq!(recorded("speed_scale"), noise.speed_scale);
    assert_eq!(recorded("yaw_density"), noise.yaw_density);
    assert_eq!(recorded("landmark_range_mean"), noise.landmark_range.mean);
    assert_eq!(
        recorded("robot_bearing_std"),
        noise.robot_bearing.var.sqrt()
    );
}

#[test]
fn bounds_are_recorded_with_their_rule() {
    let r = run(&slice(), false);
    let names: Vec<&str> = r.replay.bounds.iter().map(|b| b.name.as_str()).collect();
    for name in [
        "landmark_range_error",
        "landmark_bearing_error",
        "robot_range_error",
        "robot_bearing_error",
        "velocity_error",
        "yaw_rate_error",
        "heading_drift_hull_0.25s",
        "heading_drift_hull_4s",
        "heading_drift_delayed_0.25s",
        "heading_drift_delayed_4s",
        "distance_along_0.25s",
        "distance_along_4s",
        "distance_across_0.25s",
        "distance_across_4s",
    ] {
        assert!(names.contains(&name), "{name} missing from {names:?}");
    }
    let delayed = r
        .replay
        .bounds
        .iter()
        .find(|b| b.name == "heading_drift_delayed_4s");
    assert!(
        delayed.is_some_and(|b| b.rule.contains("delayed by") && b.rule.contains("at most 4 s")),
        "{delayed:?}"
    );
    for b in &r.replay.bounds {
        assert!(
            b.lo < b.hi && b.rule.contains("calibration segment 0..60 s"),
            "{b:?}"
        );
    }
}

/// Garbage truth after the calibration segment: the same boxes and EKF estimates (only the
/// evaluation's truth changes).
#[test]
fn truth_after_calibration_never_reaches_the_estimators() {
    let garbage = Copy::new("garbage", |file, text| {
        if !file.ends_with("_Groundtruth.dat") {
            return text;
        }
        let t0 = 1248446182.116;
        text.lines()
            .map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                match f.first().and_then(|t| t.parse::<f64>().ok()) {
                    Some(t) if t - t0 >= CALIBRATION_END => format!("{} 57.0 -31.0 2.5", f[0]),
                    _ => l.to_owned(),
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
            + "\n"
    });
    let (a, b) = (run(&slice(), true), run(&garbage.0, true));
    assert_eq!(a.bounds, b.bounds);
    for (ta, tb) in a.replay.robots.iter().zip(&b.replay.robots) {
        assert_eq!(ta.points.len(), tb.points.len());
        for (pa, pb) in ta.points.iter().zip(&tb.points) {
            assert_eq!(pa.position, pb.position);
            assert_eq!(pa.ekf_mean, pb.ekf_mean);
            assert_ne!(pa.truth, pb.truth);
        }
    }
}

/// Replaces field `col` of data row `row` (0-based, after the 4 header lines) of `target`.
fn edit_field(
    target: &'static str,
    row: usize,
    col: usize,
    value: &'static str,
) -> impl Fn(&str, String) -> String {
    move |file, text| {
        if file != target {
            return text;
        }
        let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
        let mut f: Vec<String> = lines[4 + row]
            .split_whitespace()
            .map(str::to_owned)
            .collect();
        f[col] = value.to_owned();
        lines[4 + row] = f.join(" ");
        lines.join("\n") + "\n"
    }
}

fn malformed(dir: &Path) -> (PathBuf, usize, String, String) {
    match mrclam::load::load(dir) {
        Err(ReplayError::Malformed {
            path,
            line,
            field,
            message,
        }) => (path, line, field, message),
        other => panic!("expected a Malformed error, got {other:?}"),
    }
}

#[test]
fn malformed_files_name_file_line_field_and_value() {
    let c = Copy::new(
        "badrange",
        edit_field("Robot2_Measurement.dat", 2, 2, "1.2x"),
    );
    let (path, line, field, message) = malformed(&c.0);
    assert!(path.ends_with("Robot2_Measurement.dat"));
    assert_eq!((line, field.as_str()), (7, "range"));
    assert!(message.contains("\"1.2x\""), "{message}");
    let shown = mrclam::load::load(&c.0).unwrap_err().to_string();
    assert!(
        shown.contains("Robot2_Measurement.dat:7: field `range`"),
        "{shown}"
    );

    let c = Copy::new(
        "negrange",
        edit_field("Robot1_Measurement.dat", 0, 2, "-0.5"),
    );
    let (_, line, field, message) = malformed(&c.0);
    assert_eq!((line, field.as_str()), (5, "range"));
    assert!(message.contains("-0.5"), "{message}");

    let c = Copy::new(
        "badtime",
        edit_field("Robot3_Odometry.dat", 10, 0, "1248446100.0"),
    );
    let (path, line, field, message) = malformed(&c.0);
    assert!(path.ends_with("Robot3_Odometry.dat"));
    assert_eq!((line, field.as_str()), (15, "time"));
    assert!(message.contains("before the previous row"), "{message}");

    let c = Copy::new(
        "badstd",
        edit_field("Landmark_Groundtruth.dat", 3, 4, "-0.1"),
    );
    let (_, line, field, _) = malformed(&c.0);
    assert_eq!((line, field.as_str()), (8, "y_std"));

    let c = Copy::new("badcode", edit_field("Barcodes.dat", 1, 1, "x14"));
    let (path, line, field, message) = malformed(&c.0);
    assert!(path.ends_with("Barcodes.dat"));
    assert_eq!((line, field.as_str()), (6, "barcode"));
    assert!(message.contains("\"x14\""));

    let c = Copy::new("columns", |file, text| {
        if file == "Robot4_Odometry.dat" {
            text.replacen("\n1248446", "\n1248446 0.1\n1248446", 1)
        } else {
            text
        }
    });
    let (_, line, _, message) = malformed(&c.0);
    assert_eq!(line, 5);
    assert!(message.contains("expected 3 columns"), "{message}");

    let c = Copy::new("header", |file, text| {
        if file == "Robot5_Groundtruth.dat" {
            text.replacen("# ", "", 1)
        } else {
            text
        }
    });
    let (_, line, field, _) = malformed(&c.0);
    assert_eq!((line, field.as_str()), (1, "header"));
}

#[test]
fn a_missing_file_is_named() {
    let c = Copy::new("missing", |_, t| t);
    std::fs::remove_file(c.0.join("Robot3_Measurement.dat")).unwrap();
    match mrclam::load::load(&c.0) {
        Err(ReplayError::Io { path, .. }) => assert!(path.ends_with("Robot3_Measurement.dat")),
        other => panic!("expected an Io error, got {other:?}"),
    }
}

#[test]
fn misread_barcodes_are_dropped_and_counted() {
    let clean = mrclam::load::load(&slice()).unwrap();
    let c = Copy::new("misread", edit_field("Robot2_Measurement.dat", 3, 1, "99"));
    let rec = mrclam::load::load(&c.0).unwrap();
    let (a, b) = (&clean.sensors.robots[1], &rec.sensors.robots[1]);
    assert_eq!(b.misreads, a.misreads + 1);
    assert_eq!(b.measurements.len() + 1, a.measurements.len());
    // Robot-to-robot detections are told apart from landmarks by the barcode table.
    let robots = clean
        .sensors
        .robots
        .iter()
        .flat_map(|r| &r.measurements)
        .filter(|m| matches!(m.target, mrclam::load::Target::Robot(_)))
        .count();
    assert!(robots > 0);
}

#[test]
fn the_arena_start_holds_the_truth_before_and_after_convergence() {
    // The tracker alone from t = 0, every 0.1 s: the union of heading sectors (reported as
    // its hull) must hold the truth from the start, not only once it has merged into a box.
    // On the calibration segment the bounds leave 2 % of each error outside by construction,
    // so not every instant: robot 5 loses the truth (by 5 cm in y) for 12 instants from
    // 43.0 s (778 of 790 inside), the others keep it throughout.
    let rec = mrclam::load::load(&slice()).unwrap();
    let bounds = mrclam::calibrate::calibrate(&rec.sensors, &rec.truth, CALIBRATION_END).unwrap();
    let opts = ReplayOptions {
        cooperation: true,
        max_outliers: MaxOutliers::Auto,
        lag: None,
    };
    let cfg = mrclam::config(&opts);
    let eval: Vec<f64> = (1..=790).map(|k| k as f64 * 0.1).collect();
    let out = mrclam::tracker::track(&rec.sensors, &bounds, &cfg, &eval, &mut |_, _| {});
    for (r, snaps) in out.snapshots.iter().enumerate() {
        let (mut inside, mut n) = (0, 0);
        for s in snaps {
            let Some(truth) = rec.truth.at(r, s.t) else {
                continue;
            };
            n += 1;
            if s.pose[0].contains(truth.x) && s.pose[1].contains(truth.y) {
                inside += 1;
            }
        }
        assert!(
            n > 700 && inside as f64 >= 0.98 * n as f64,
            "robot{}: truth inside at {inside} of {n} instants from t = 0",
            r + 1
        );
        // It started knowing nothing: the first box is about the arena's size.
        assert!(
            snaps[0].pose[1].wid() > 8.0,
            "robot{}: {:?}",
            r + 1,
            snaps[0].pose
        );
    }
    assert!(out.converged.iter().skip(1).all(|c| c.is_some()));
}

/// Asserts that every robot's box in `with` holds the truth at every instant and is
/// narrower on average than in `without`; returns the sums of the mean widths of both.
fn narrower_holding_the_truth(with: &MrClamRun, without: &MrClamRun, what: &str) -> (f64, f64) {
    let (mut narrow, mut wide) = (0.0, 0.0);
    for (a, b) in with.replay.robots.iter().zip(&without.replay.robots) {
        assert_eq!(contained(a), a.points.len(), "{} with {what}", a.robot);
        let (wa, wb) = (mean_width(a), mean_width(b));
        assert!(wa < wb, "{}: {wa} m with {what}, {wb} m without", a.robot);
        narrow += wa;
        wide += wb;
    }
    (narrow, wide)
}

#[test]
fn the_heading_drift_bound_narrows_the_boxes_and_keeps_the_truth() {
    let opts = ReplayOptions {
        cooperation: true,
        max_outliers: MaxOutliers::Auto,
        lag: None,
    };
    let with = mrclam::run(&slice(), &opts, &mut |_, _| {}).unwrap();
    assert!(with.config.heading_drift, "on by default");
    let cfg = mrclam::tracker::TrackerConfig {
        heading_drift: false,
        ..mrclam::config(&opts)
    };
    let without = mrclam::run_with(&slice(), &opts, cfg, &mut |_, _| {}).unwrap();
    // On this slice every robot's box is 5-16 % narrower with the drift bound.
    let (narrow, wide) = narrower_holding_the_truth(&with, &without, "the drift");
    assert!(
        narrow < 0.95 * wide,
        "{narrow} m with the drift, {wide} m without"
    );
}

#[test]
fn the_distance_bound_narrows_the_boxes_and_keeps_the_truth() {
    let opts = ReplayOptions {
        cooperation: true,
        max_outliers: MaxOutliers::Auto,
        lag: None,
    };
    let without = mrclam::run(&slice(), &opts, &mut |_, _| {}).unwrap();
    assert!(!without.config.distance, "off by default");
    let cfg = mrclam::tracker::TrackerConfig {
        distance: true,
        ..mrclam::config(&opts)
    };
    let with = mrclam::run_with(&slice(), &opts, cfg, &mut |_, _| {}).unwrap();
    let (narrow, wide) = narrower_holding_the_truth(&with, &without, "the distance bound");
    // On this slice every robot's box is 3-7 % narrower with it, 4.5 % in all.
    assert!(
        narrow < 0.98 * wide,
        "{narrow} m with the distance bound, {wide} m without"
    );
}

#[test]
fn an_odometry_file_with_only_its_header_is_an_error_naming_it() {
    let c = Copy::new("empty-odometry", |file, text| {
        if file == "Robot3_Odometry.dat" {
            text.lines().take(4).map(|l| format!("{l}\n")).collect()
        } else {
            text
        }
    });
    let opts = ReplayOptions::default();
    let Err(e) = mrclam::run(&c.0, &opts, &mut |_, _| {}) else {
        panic!("a recording without odometry replayed");
    };
    let e = e.to_string();
    assert!(
        e.contains("Robot3_Odometry.dat") && e.contains("no data rows"),
        "{e}"
    );
}

#[test]
fn the_loader_keeps_every_row_of_every_file_first_to_last() {
    let rec = mrclam::load::load(&slice()).unwrap();
    let rows = |file: &str| -> Vec<Vec<f64>> {
        std::fs::read_to_string(slice().join(file))
            .unwrap()
            .lines()
            .skip(4)
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
            .collect()
    };
    let t0 = rows("Robot1_Groundtruth.dat")[0][0];
    for r in 0..5 {
        let od = rows(&format!("Robot{}_Odometry.dat", r + 1));
        let got = &rec.sensors.robots[r].odometry;
        assert_eq!(got.len(), od.len(), "robot {}: odometry rows", r + 1);
        assert_eq!(
            got[0].t,
            od[0][0] - t0,
            "robot {}: first odometry time",
            r + 1
        );
        let last = od.last().unwrap();
        let g = got.last().unwrap();
        assert_eq!(
            (g.t, g.v, g.w),
            (last[0] - t0, last[1], last[2]),
            "robot {}",
            r + 1
        );
        let gt = rows(&format!("Robot{}_Groundtruth.dat", r + 1));
        let truth = &rec.truth.robots[r];
        assert_eq!(truth.len(), gt.len(), "robot {}: truth rows", r + 1);
        assert_eq!(truth.last().unwrap().t, gt.last().unwrap()[0] - t0);
        let me = rows(&format!("Robot{}_Measurement.dat", r + 1));
        let kept = &rec.sensors.robots[r];
        assert_eq!(
            kept.measurements.len() + kept.misreads,
            me.len(),
            "robot {}: measurements kept + misread barcodes = rows",
            r + 1
        );
        if let Some(m) = kept.measurements.last() {
            assert!(m.t <= me.last().unwrap()[0] - t0);
        }
    }
}
