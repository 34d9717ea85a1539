//! The MILUV replay on the slice in `testdata/replay/miluv/` (the first 32 s of a real run).

use setloc_model::csp::MaxOutliers;
use setloc_replay::summary::summarize;
use setloc_replay::{Layout, Replay, ReplayError, ReplayOptions, detect, replay};
use std::path::{Path, PathBuf};

fn slice() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/replay/miluv/cirObstacles_3_random_0")
}

fn run(dir: &Path, cooperation: bool, q: MaxOutliers) -> Replay {
    run_lag(dir, cooperation, q, None)
}

fn run_lag(dir: &Path, cooperation: bool, q: MaxOutliers, lag: Option<f64>) -> Replay {
    let opts = ReplayOptions {
        cooperation,
        max_outliers: q,
        lag,
    };
    replay(dir, &opts, &mut |_, _| {}).unwrap_or_else(|e| panic!("replay: {e}"))
}

/// A copy of the slice in a fresh temporary folder, for tests that edit it.
fn copy_slice(tag: &str) -> PathBuf {
    let root = std::env::temp_dir().join(format!("setloc-miluv-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let src = slice().parent().unwrap().to_path_buf();
    copy_dir(&src, &root);
    root.join("cirObstacles_3_random_0")
}

fn copy_dir(src: &Path, dst: &Path) {
    std::fs::create_dir_all(dst).unwrap();
    for e in std::fs::read_dir(src).unwrap() {
        let e = e.unwrap();
        let to = dst.join(e.file_name());
        if e.path().is_dir() {
            copy_dir(&e.path(), &to);
        } else {
            std::fs::copy(e.path(), to).unwrap();
        }
    }
}

#[test]
fn miluv_slice_is_detected() {
    assert_eq!(detect(&slice()), Some(Layout::Miluv));
    assert_eq!(detect(slice().parent().unwrap()), None);
}

#[test]
fn miluv_boxes_hold_the_truth_at_every_instant() {
    for coop in [true, false] {
        for q in [
            MaxOutliers::Auto,
            MaxOutliers::Fixed(0),
            MaxOutliers::Fixed(1),
        ] {
            let r = run(&slice(), coop, q);
            assert_eq!(r.robots.len(), 3);
            for t in &r.robots {
                assert!(
                    t.points.len() >= 100,
                    "{}: {} instants",
                    t.robot,
                    t.points.len()
                );
                for p in &t.points {
                    assert!(
                        p.position[0].contains(p.truth[0]) && p.position[1].contains(p.truth[1]),
                        "{} at {} s (coop {coop}, q {q}): box {:?} misses the truth {:?}",
                        t.robot,
                        p.t,
                        p.position,
                        p.truth
                    );
                    // Evaluated only after the 20 s calibration segment.
                    assert!(p.t > 20.0);
                }
            }
        }
    }
}

#[test]
fn miluv_smoothed_boxes_hold_the_truth_within_the_causal_ones() {
    for coop in [true, false] {
        let causal = run(&slice(), coop, MaxOutliers::Auto);
        let smoothed = run_lag(&slice(), coop, MaxOutliers::Auto, Some(2.0));
        assert!(
            smoothed
                .bounds
                .iter()
                .any(|b| b.name == "smoothing_lag" && b.hi == 2.0)
        );
        let (mut wc, mut ws) = (0.0, 0.0);
        for (c, s) in causal.robots.iter().zip(&smoothed.robots) {
            assert_eq!(c.points.len(), s.points.len());
            for (pc, ps) in c.points.iter().zip(&s.points) {
                assert_eq!(pc.t, ps.t);
                for d in 0..2 {
                    assert!(
                        ps.position[d].contains(ps.truth[d]),
                        "{} at {} s (coop {coop}): smoothed box {:?} misses the truth {:?}",
                        s.robot,
                        ps.t,
                        ps.position,
                        ps.truth
                    );
                    assert!(ps.position[d].is_subset(pc.position[d]));
                    wc += pc.position[d].wid();
                    ws += ps.position[d].wid();
                }
            }
        }
        // Measured on the slice: 12 % narrower with a 2 s lag.
        assert!(
            ws < 0.95 * wc,
            "coop {coop}: smoothed {ws:.1}, causal {wc:.1}"
        );
    }
}

#[test]
fn miluv_boxes_are_narrower_than_the_flight_volume() {
    let r = run(&slice(), true, MaxOutliers::Auto);
    let prior: Vec<_> = r
        .bounds
        .iter()
        .filter(|b| b.name.starts_with("prior_"))
        .collect();
    assert_eq!(prior.len(), 3);
    let s = summarize(&r, 1.0);
    for t in &s.robots {
        assert!(
            t.mean_width_x < prior[0].hi - prior[0].lo,
            "{}: {}",
            t.robot,
            t.mean_width_x
        );
        assert!(
            t.mean_width_y < prior[1].hi - prior[1].lo,
            "{}: {}",
            t.robot,
            t.mean_width_y
        );
        assert!(t.rmse.is_finite());
    }
}

#[test]
fn miluv_ekf_runs_and_reports() {
    let r = run(&slice(), true, MaxOutliers::Auto);
    let s = summarize(&r, 1.0);
    for t in &s.robots {
        // The EKF converges from the flight volume's centre within the calibration segment.
        assert!(
            t.ekf_rmse.is_finite() && t.ekf_rmse < 3.0,
            "{}: EKF RMSE {}",
            t.robot,
            t.ekf_rmse
        );
        assert!(
            t.ekf_nees.is_finite() && t.ekf_nees > 0.0,
            "{}: NEES {}",
            t.robot,
            t.ekf_nees
        );
    }
    for p in r.robots.iter().flat_map(|t| &t.points) {
        let [[a, b], [c, d]] = p.ekf_cov;
        assert!(a > 0.0 && d > 0.0 && (b - c).abs() < 1e-9 * (a + d) && a * d - b * c > 0.0);
    }
}

#[test]
fn miluv_bounds_are_recorded_with_their_rule() {
    let r = run(&slice(), true, MaxOutliers::Auto);
    let names: Vec<_> = r.bounds.iter().map(|b| b.name.as_str()).collect();
    for n in [
        "anchor_range_error",
        "inter_drone_range_error",
        "height_error",
        "speed_horizontal",
    ] {
        assert!(names.contains(&n), "{n} missing from {names:?}");
    }
    let a = &r.bounds[0];
    assert!(
        a.lo < 0.0 && a.hi > 0.0 && a.hi > -a.lo,
        "NLOS: asymmetric, {a:?}"
    );
    assert!(a.rule.contains("first 20 s"));
}

/// Replaces the columns named by `garble` of every uwb_range.csv under `run` with a value.
fn garble_columns(run: &Path, garble: impl Fn(&str) -> bool) {
    for d in ["ifo001", "ifo002", "ifo003"] {
        let path = run.join(d).join("uwb_range.csv");
        let mut rd = csv::Reader::from_path(&path).unwrap();
        let header = rd.headers().unwrap().clone();
        let mut wr = csv::Writer::from_path(path.with_extension("tmp")).unwrap();
        wr.write_record(&header).unwrap();
        for (k, rec) in rd.records().enumerate() {
            let rec = rec.unwrap();
            let row: Vec<String> = header
                .iter()
                .zip(rec.iter())
                .map(|(h, v)| {
                    if garble(h) {
                        format!("{}", 1e3 * (k as f64 + 0.5))
                    } else {
                        v.to_string()
                    }
                })
                .collect();
            wr.write_record(&row).unwrap();
        }
        wr.flush().unwrap();
        std::fs::rename(path.with_extension("tmp"), path).unwrap();
    }
}

#[test]
fn miluv_truth_columns_never_reach_the_estimators() {
    let dir = copy_slice("truthcols");
    garble_columns(&dir, |h| {
        h == "gt_range" || h == "bias" || h.starts_with("r_iw_a_") || h.starts_with("q_ai_")
    });
    let (a, b) = (
        run(&slice(), true, MaxOutliers::Auto),
        run(&dir, true, MaxOutliers::Auto),
    );
    for (ta, tb) in a.robots.iter().zip(&b.robots) {
        assert_eq!(ta.points.len(), tb.points.len());
        for (p, q) in ta.points.iter().zip(&tb.points) {
            assert_eq!(p.t.to_bits(), q.t.to_bits());
            for k in 0..2 {
                assert_eq!(p.position[k].inf().to_bits(), q.position[k].inf().to_bits());
                assert_eq!(p.position[k].sup().to_bits(), q.position[k].sup().to_bits());
                assert_eq!(p.ekf_mean[k].to_bits(), q.ekf_mean[k].to_bits());
            }
        }
    }
    // The same edit to a column the estimator reads does change the track (the check bites).
    garble_columns(&dir, |h| h == "range");
    let c = run(&dir, true, MaxOutliers::Auto);
    assert!(a.robots.iter().zip(&c.robots).any(|(x, y)| {
        x.points
            .iter()
            .zip(&y.points)
            .any(|(p, q)| p.position != q.position || p.ekf_mean != q.ekf_mean)
    }));
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

/// Replays `dir` and returns the Malformed error's parts.
fn malformed(dir: &Path) -> (PathBuf, usize, String, String) {
    match replay(dir, &ReplayOptions::default(), &mut |_, _| {}) {
        Err(ReplayError::Malformed {
            path,
            line,
            field,
            message,
        }) => (path, line, field, message),
        Err(e) => panic!("expected a Malformed error, got {e}"),
        Ok(_) => panic!("expected a Malformed error, got a replay"),
    }
}

fn edit(path: &Path, f: impl Fn(&str) -> String) {
    let text = std::fs::read_to_string(path).unwrap();
    std::fs::write(path, f(&text)).unwrap();
}

#[test]
fn miluv_malformed_inputs_name_file_line_field_and_value() {
    let dir = copy_slice("malformed");
    let ranges = dir.join("ifo002/uwb_range.csv");
    let original = std::fs::read_to_string(&ranges).unwrap();

    // A range that is not a number, on the third line.
    let mut lines: Vec<String> = original.lines().map(str::to_string).collect();
    lines[2] = lines[2].replacen(&lines[2].split(',').next().unwrap().to_string(), "abc", 1);
    std::fs::write(&ranges, lines.join("\n") + "\n").unwrap();
    let (path, line, field, message) = malformed(&dir);
    assert!(path.ends_with("ifo002/uwb_range.csv"), "{}", path.display());
    assert_eq!((line, field.as_str()), (3, "range"));
    assert!(message.contains("`abc`"), "{message}");

    // A missing column.
    std::fs::write(&ranges, original.replacen("from_id", "from", 1)).unwrap();
    let (_, line, field, _) = malformed(&dir);
    assert_eq!((line, field.as_str()), (1, "from_id"));

    // A tag id that is not an integer.
    std::fs::write(&ranges, &original).unwrap();
    let mut lines: Vec<String> = original.lines().map(str::to_string).collect();
    let cells: Vec<&str> = lines[1].splitn(3, ',').collect();
    lines[1] = format!("{},{},{}", cells[0], "10.5", cells[2]);
    std::fs::write(&ranges, lines.join("\n") + "\n").unwrap();
    let (_, line, field, message) = malformed(&dir);
    assert_eq!((line, field.as_str()), (2, "from_id"));
    assert!(message.contains("10.5"), "{message}");
    std::fs::write(&ranges, &original).unwrap();

    // Heights out of time order.
    let heights = dir.join("ifo001/height.csv");
    edit(&heights, |t| {
        let mut l: Vec<&str> = t.lines().collect();
        l.swap(5, 6);
        l.join("\n") + "\n"
    });
    let (path, line, field, message) = malformed(&dir);
    assert!(path.ends_with("ifo001/height.csv"));
    assert_eq!((line, field.as_str()), (7, "timestamp"));
    assert!(message.contains("time order"), "{message}");

    // An anchor position that is not a vector.
    let config = dir.parent().unwrap().join("config");
    std::fs::copy(slice().join("ifo001/height.csv"), &heights).unwrap();
    edit(&config.join("uwb/anchors.yaml"), |t| {
        t.replacen("[3.273827392578125,", "[3.27x,", 1)
    });
    let (path, line, field, message) = malformed(&dir);
    assert!(path.ends_with("uwb/anchors.yaml"));
    assert_eq!((line, field.as_str()), (3, "0"));
    assert!(message.contains("3.27x"), "{message}");
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

#[test]
fn miluv_unknown_run_and_missing_files_are_errors() {
    let dir = copy_slice("unknown");
    let renamed = dir.with_file_name("someOtherRun");
    std::fs::rename(&dir, &renamed).unwrap();
    let (path, _, field, message) = malformed(&renamed);
    assert!(path.ends_with("experiments.csv"));
    assert_eq!(field, "experiment");
    assert!(message.contains("someOtherRun"), "{message}");
    std::fs::rename(&renamed, &dir).unwrap();
    std::fs::remove_file(dir.join("ifo003/mocap.csv")).unwrap();
    match replay(&dir, &ReplayOptions::default(), &mut |_, _| {}) {
        Err(ReplayError::Io { path, .. }) => assert!(path.ends_with("ifo003/mocap.csv")),
        other => panic!("expected an Io error, got {:?}", other.map(|_| ())),
    }
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

/// Replays a copy of the slice edited by `edit(path relative to the run, text)`; the error.
fn edited_error(tag: &str, file: &str, edit: impl Fn(String) -> String) -> String {
    let dir = copy_slice(tag);
    let p = dir.join(file);
    let text = std::fs::read_to_string(&p).unwrap();
    std::fs::write(&p, edit(text)).unwrap();
    let start = std::time::Instant::now();
    let e = replay(&dir, &ReplayOptions::default(), &mut |_, _| {})
        .err()
        .unwrap_or_else(|| panic!("{tag}: replayed"))
        .to_string();
    assert!(
        start.elapsed().as_secs() < 5,
        "{tag}: took {:?}",
        start.elapsed()
    );
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
    e
}

/// The last line's first field replaced by `t`.
fn last_time(text: String, t: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let last = lines.pop().unwrap();
    let rest = last.split_once(',').unwrap().1;
    lines.push(format!("{t},{rest}"));
    lines.join("\n") + "\n"
}

#[test]
fn a_far_off_timestamp_is_an_error_naming_file_line_and_value() {
    let e = edited_error("late-height", "ifo001/height.csv", |t| last_time(t, "1e9"));
    assert!(
        e.contains("ifo001/height.csv") && e.contains("timestamp") && e.contains("1000000000"),
        "{e}"
    );
    assert!(e.contains("far-off"), "{e}");
    // mocap.csv: the first data row at -1e12 s.
    let e = edited_error("early-mocap", "ifo002/mocap.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(str::to_string).collect();
        let rest = lines[1].split_once(',').unwrap().1.to_string();
        lines[1] = format!("-1e12,{rest}");
        lines.join("\n") + "\n"
    });
    assert!(
        e.contains("ifo002/mocap.csv:2:") && e.contains("far-off"),
        "{e}"
    );
}

#[test]
fn a_range_naming_an_unknown_id_is_an_error_naming_it() {
    let e = edited_error("unknown-id", "ifo002/uwb_range.csv", |t| {
        let mut lines: Vec<String> = t.lines().map(str::to_string).collect();
        let header: Vec<&str> = lines[0].split(',').collect();
        let col = header.iter().position(|h| *h == "to_id").unwrap();
        for l in lines.iter_mut().skip(1) {
            let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
            f[col] = "99".into();
            *l = f.join(",");
        }
        lines.join("\n") + "\n"
    });
    assert!(
        e.contains("ifo002/uwb_range.csv:2:") && e.contains("to_id") && e.contains("99"),
        "{e}"
    );
}

#[test]
fn ranges_to_a_drone_absent_from_the_run_are_counted_and_stated() {
    let dir = copy_slice("absent-drone");
    std::fs::remove_dir_all(dir.join("ifo003")).unwrap();
    let r = replay(&dir, &ReplayOptions::default(), &mut |_, _| {}).unwrap();
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
    assert_eq!(r.robots.len(), 2);
    let note = r
        .notes
        .iter()
        .find(|n| n.contains("ranges skipped"))
        .expect("a note");
    let n: usize = note.split_whitespace().next().unwrap().parse().unwrap();
    assert!(n > 0, "{note}");
}

#[test]
fn a_non_utf8_config_file_is_an_error_naming_line_and_byte() {
    let dir = copy_slice("non-utf8");
    let p = dir.parent().unwrap().join("config/uwb/tags.yaml");
    let mut bytes = std::fs::read(&p).unwrap();
    let at = bytes.iter().position(|&b| b == b'\n').unwrap() + 1;
    bytes.insert(at, 0xff);
    std::fs::write(&p, bytes).unwrap();
    let e = replay(&dir, &ReplayOptions::default(), &mut |_, _| {})
        .err()
        .unwrap()
        .to_string();
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
    assert!(
        e.contains("tags.yaml:2:") && e.contains(&format!("byte {at}")),
        "{e}"
    );
}

#[test]
fn the_loader_keeps_every_row_of_every_file_first_to_last() {
    let run = setloc_replay::miluv::load::Run::read(&slice()).unwrap();
    let rows = |file: &Path| -> Vec<Vec<String>> {
        std::fs::read_to_string(file)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    for (i, d) in run.drones.iter().enumerate() {
        let h = rows(&slice().join(&d.name).join("height.csv"));
        assert_eq!(d.heights.len(), h.len(), "{}: height rows", d.name);
        let t = |r: &Vec<String>| r[0].parse::<f64>().unwrap();
        assert_eq!(d.heights[0].t, t(&h[0]));
        assert_eq!(d.heights.last().unwrap().t, t(h.last().unwrap()));
        let m = rows(&slice().join(&d.name).join("mocap.csv"));
        assert_eq!(run.truth[i].len(), m.len(), "{}: mocap rows", d.name);
        assert_eq!(run.truth[i].last().unwrap().t, t(m.last().unwrap()));
    }
    // Ranges: every row of every file once, inter-drone ranges logged by both drones once.
    let mut all: Vec<(u64, String, String)> = Vec::new();
    for d in &run.drones {
        let f = slice().join(&d.name).join("uwb_range.csv");
        let mut rd = csv::Reader::from_path(&f).unwrap();
        let header = rd.headers().unwrap().clone();
        let col = |n: &str| header.iter().position(|h| h == n).unwrap();
        let (ct, cf, cto) = (col("timestamp"), col("from_id"), col("to_id"));
        for rec in rd.records() {
            let rec = rec.unwrap();
            let t: f64 = rec[ct].parse().unwrap();
            all.push((t.to_bits(), rec[cf].into(), rec[cto].into()));
        }
    }
    all.sort();
    all.dedup();
    assert_eq!(run.ranges.len(), all.len());
    let last = run.ranges.last().unwrap();
    assert_eq!(last.t.to_bits(), all.iter().map(|a| a.0).max().unwrap());
}

#[test]
fn a_one_drone_run_replays_with_its_missing_bound_unused_and_stated() {
    let dir = copy_slice("one-drone");
    for d in ["ifo002", "ifo003"] {
        std::fs::remove_dir_all(dir.join(d)).unwrap();
    }
    let r = replay(&dir, &ReplayOptions::default(), &mut |_, _| {}).unwrap();
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
    assert_eq!(r.robots.len(), 1);
    let inter = r
        .bounds
        .iter()
        .find(|b| b.name == "inter_drone_range_error")
        .unwrap();
    assert!(inter.rule.starts_with("unused"), "{}", inter.rule);
    let s = summarize(&r, 1.0);
    assert_eq!(s.robots[0].containment, 1.0);
    assert!(
        r.notes.iter().any(|n| n.contains("ranges skipped")),
        "{:?}",
        r.notes
    );
}

#[test]
fn a_bound_the_calibration_cannot_choose_comes_from_another_replays_file() {
    use setloc_replay::replay_with_bounds;
    // The full slice's bounds, as `setloc replay` writes them (bounds.json).
    let full = run(&slice(), true, MaxOutliers::Auto);
    let root = std::env::temp_dir().join(format!("setloc-bounds-{}", std::process::id()));
    std::fs::create_dir_all(&root).unwrap();
    let file = root.join("bounds.json");
    std::fs::write(&file, full.bounds_file.as_deref().unwrap()).unwrap();
    // A copy whose calibration segment (the first 20 s) holds no inter-drone range.
    let dir = copy_slice("no-inter-calibration");
    for d in ["ifo001", "ifo002", "ifo003"] {
        let p = dir.join(d).join("uwb_range.csv");
        let mut rd = csv::Reader::from_path(&p).unwrap();
        let header = rd.headers().unwrap().clone();
        let col = |n: &str| header.iter().position(|h| h == n).unwrap();
        let (ct, cto) = (col("timestamp"), col("to_id"));
        let mut w = csv::Writer::from_path(root.join("tmp.csv")).unwrap();
        w.write_record(&header).unwrap();
        for rec in rd.records() {
            let rec = rec.unwrap();
            let t: f64 = rec[ct].parse().unwrap();
            let to: u32 = rec[cto].parse().unwrap();
            if to >= 10 && t < 22.0 {
                continue; // an inter-drone range in the calibration segment
            }
            w.write_record(&rec).unwrap();
        }
        w.flush().unwrap();
        std::fs::copy(root.join("tmp.csv"), &p).unwrap();
    }
    let opts = ReplayOptions::default();
    let e = replay(&dir, &opts, &mut |_, _| {})
        .err()
        .map(|e| e.to_string());
    let e = e.expect("no inter-drone bound without --bounds");
    assert!(
        e.contains("inter-drone ranges") && e.contains("--bounds"),
        "{e}"
    );
    let r = replay_with_bounds(&dir, &opts, Some(&file), &mut |_, _| {}).unwrap();
    let inter = r
        .bounds
        .iter()
        .find(|b| b.name == "inter_drone_range_error")
        .unwrap();
    let theirs = full
        .bounds
        .iter()
        .find(|b| b.name == "inter_drone_range_error")
        .unwrap();
    assert_eq!((inter.lo, inter.hi), (theirs.lo, theirs.hi));
    assert!(
        inter.rule.contains("taken from") && inter.rule.contains("bounds.json"),
        "{}",
        inter.rule
    );
    // A garbled file names itself and the field.
    std::fs::write(
        &file,
        r#"{"schema":"setloc-bounds/1","bounds":[{"name":"x","lo":"a"}]}"#,
    )
    .unwrap();
    let e = replay_with_bounds(&dir, &opts, Some(&file), &mut |_, _| {})
        .err()
        .map(|e| e.to_string())
        .unwrap();
    assert!(
        e.contains("bounds.json") && e.contains("bounds[0].lo"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn the_full_rate_run_replays_and_its_truth_columns_only_evaluate() {
    use setloc_replay::replay_with_bounds;
    let full_rate =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/miluv/default_3_random_0");
    assert_eq!(detect(&full_rate), Some(Layout::Miluv));
    let r = run(&full_rate, true, MaxOutliers::Auto);
    assert_eq!(r.robots.len(), 3);
    let s = summarize(&r, 1.0);
    for rob in &s.robots {
        assert_eq!(rob.containment, 1.0, "{}", rob.robot);
        assert!(rob.mean_width_x < 3.0 && rob.mean_width_y < 3.0, "{rob:?}");
    }
    // Bounds chosen on the other run; then every truth column garbled: the boxes are the same.
    let root = std::env::temp_dir().join(format!("setloc-garble-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let bounds = root.join("bounds.json");
    let other = run(&slice(), true, MaxOutliers::Auto);
    std::fs::write(&bounds, other.bounds_file.as_deref().unwrap()).unwrap();
    // The full rate run lacks heights: the other run's height bound is given but unused.
    let config = full_rate.parent().unwrap().join("config");
    copy_dir(&config, &root.join("config"));
    let dir = root.join("default_3_random_0");
    std::fs::create_dir_all(&dir).unwrap();
    let mut rd = csv::Reader::from_path(full_rate.join("range_data.csv")).unwrap();
    let header = rd.headers().unwrap().clone();
    let mut w = csv::Writer::from_path(dir.join("range_data.csv")).unwrap();
    w.write_record(&header).unwrap();
    for (k, rec) in rd.records().enumerate() {
        let rec = rec.unwrap();
        let row: Vec<String> = header
            .iter()
            .zip(rec.iter())
            .map(|(h, v)| {
                if h.starts_with("r_iw_a_") {
                    format!("[{} 0.5 1]", k % 7)
                } else if h.starts_with("q_ai_") {
                    "[0 0 0.6 0.8]".into()
                } else if h == "gt_range" || h.starts_with("bias") {
                    "1.25".into()
                } else {
                    v.to_string()
                }
            })
            .collect();
        w.write_record(&row).unwrap();
    }
    w.flush().unwrap();
    let opts = ReplayOptions::default();
    let a = replay_with_bounds(&full_rate, &opts, Some(&bounds), &mut |_, _| {}).unwrap();
    let b = replay_with_bounds(&dir, &opts, Some(&bounds), &mut |_, _| {}).unwrap();
    let _ = std::fs::remove_dir_all(&root);
    for (x, y) in a.robots.iter().zip(&b.robots) {
        let bx: Vec<_> = x.points.iter().map(|p| (p.t, p.position)).collect();
        let by: Vec<_> = y.points.iter().map(|p| (p.t, p.position)).collect();
        // Evaluation instants need a truth; the garbled poses exist at the same instants.
        assert_eq!(bx, by, "{}: the truth columns changed the boxes", x.robot);
        assert!(!bx.is_empty());
    }
}
