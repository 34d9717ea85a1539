//! `setloc replay` end to end on the MILUV slice in `testdata/replay/miluv/`.

mod common;
use common::*;

use std::path::{Path, PathBuf};

fn slice_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/replay/miluv")
}

#[test]
fn replay_writes_summary_track_and_figures() {
    let out = temp_dir("replay_files");
    let run = slice_root().join("cirObstacles_3_random_0");
    let o = setloc(&["replay", s(&run), "--out", s(&out), "--quiet"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for robot in ["ifo001", "ifo002", "ifo003"] {
        assert!(stdout.contains(robot), "{stdout}");
    }
    assert!(stdout.contains("real time"), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["layout"], "miluv");
    assert_eq!(summary["cooperation"], true);
    assert_eq!(summary["max_outliers"], "auto");
    let robots = summary["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 3);
    for r in robots {
        for key in [
            "robot",
            "epochs",
            "containment",
            "mean_width_x",
            "mean_width_y",
            "rmse",
            "ekf_rmse",
            "ekf_nees",
            "q_max",
        ] {
            assert!(!r[key].is_null(), "{key} missing in {r}");
        }
        assert_eq!(r["containment"].as_f64(), Some(1.0), "{r}");
    }
    let bounds = summary["bounds"].as_array().unwrap();
    assert!(
        bounds.iter().any(|b| b["name"] == "anchor_range_error"
            && b["rule"].as_str().unwrap().contains("percentile"))
    );
    // The EKF's noise is recorded, with its rule, as the bounds are.
    assert!(stdout.contains("EKF noise:"), "{stdout}");
    let noise = summary["ekf_noise"].as_array().unwrap();
    for name in [
        "accel_psd",
        "anchor_range_std",
        "inter_range_std",
        "height_std",
    ] {
        let n = noise
            .iter()
            .find(|n| n["name"] == name)
            .unwrap_or_else(|| panic!("{name} missing in {noise:?}"));
        let v = n["value"].as_f64().unwrap();
        assert!(v.is_finite() && v > 0.0, "{name}: {v}");
        assert!(
            n["rule"].as_str().unwrap().contains("calibration segment"),
            "{n}"
        );
    }
    let csv = std::fs::read_to_string(out.join("track.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    let epochs: u64 = robots.iter().map(|r| r["epochs"].as_u64().unwrap()).sum();
    assert_eq!(rows as u64, epochs);
    assert!(csv.starts_with("robot,t,x_lo,x_hi,y_lo,y_hi,truth_x,truth_y,ekf_x,ekf_y"));
    for f in [
        "replay_trajectory.png",
        "replay_trajectory.svg",
        "replay_series.png",
        "replay_series.svg",
    ] {
        let len = std::fs::metadata(out.join(f)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{f}: {len} bytes");
    }
}

#[test]
fn replay_no_coop_and_fixed_q_are_recorded() {
    let out = temp_dir("replay_nocoop");
    let run = slice_root().join("cirObstacles_3_random_0");
    let o = setloc(&[
        "replay",
        s(&run),
        "--no-coop",
        "--max-outliers",
        "1",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["cooperation"], false);
    assert_eq!(summary["max_outliers"], "1");
}

#[test]
fn replay_bad_input_exits_2_naming_the_file() {
    let out = temp_dir("replay_bad");
    // Not a recording.
    let o = setloc(&["replay", s(&out), "--out", s(&out.join("o"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a recording"));
    // A malformed range file.
    let root = out.join("copy");
    let run = root.join("cirObstacles_3_random_0");
    for d in [
        "config/uwb",
        "config/height",
        "cirObstacles_3_random_0/ifo001",
    ] {
        std::fs::create_dir_all(root.join(d)).unwrap();
    }
    for f in [
        "config/experiments.csv",
        "config/uwb/anchors.yaml",
        "config/uwb/tags.yaml",
        "config/height/bias.yaml",
    ] {
        std::fs::copy(slice_root().join(f), root.join(f)).unwrap();
    }
    std::fs::write(
        run.join("ifo001/uwb_range.csv"),
        "timestamp,range,from_id,to_id\n1.0,nan?,10,2\n",
    )
    .unwrap();
    let o = setloc(&["replay", s(&run), "--out", s(&out.join("o"))]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("uwb_range.csv:2: field `range`") && err.contains("nan?"),
        "{err}"
    );
    // A bad --max-outliers.
    let o = setloc(&["replay", s(&run), "--max-outliers", "-1"]);
    assert_eq!(o.status.code(), Some(2));
}
