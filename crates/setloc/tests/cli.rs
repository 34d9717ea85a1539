//! End-to-end tests of the `setloc` binary.

use setloc_model::{DomainStatus, ResultFile, Scenario};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn setloc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_setloc"))
        .args(args)
        .output()
        .expect("run setloc")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn shared(file: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/bench/codac")
        .join(file);
    assert!(
        p.is_file(),
        "missing {} (the shared folder must sit beside the repository)",
        p.display()
    );
    p
}

/// A fresh empty directory under the target dir, named after the test.
fn temp_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn solve_codac_scenario_contains_truth() {
    let scn_path = shared("scenario.json");
    let dir = temp_dir("solve_codac");
    let out = dir.join("result.json");
    let o = setloc(&["solve", s(&scn_path), "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let r = ResultFile::from_json_str(&text, "result.json").unwrap();
    assert_eq!(r.eps, 0.01);
    let scn = Scenario::from_path(&scn_path).unwrap();
    assert_eq!(r.drones.len(), scn.drones.len());
    for (d, m) in r.drones.iter().zip(&scn.drones) {
        assert_eq!(d.id, m.id);
        assert_eq!(d.status, DomainStatus::Ok);
        let t = m.true_pose.unwrap();
        let p = [t.x, t.y, t.yaw];
        let inside = d
            .boxes
            .iter()
            .any(|b| (0..3).all(|k| b[k][0] <= p[k] && p[k] <= b[k][1]));
        assert!(inside, "truth {p:?} outside drone {}", d.id);
    }
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(summary.contains("rounds"), "{summary}");
}

#[test]
fn solve_coop_repeat_to_stdout() {
    let o = setloc(&[
        "solve",
        s(&shared("coop_scenario.json")),
        "--eps",
        "0.05",
        "--repeat",
        "3",
        "--out",
        "-",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = ResultFile::from_json_str(&String::from_utf8_lossy(&o.stdout), "stdout").unwrap();
    assert_eq!(r.drones.len(), 4);
    assert!(r.rounds > 0);
    assert!(stderr(&o).contains("medians of 3 runs"), "{}", stderr(&o));
    // cooperation narrows the blind drone's hull
    let d = &r.drones[3];
    let (a, b) = (d.hull.unwrap(), d.hull_before_coop.unwrap());
    assert!(a[0][1] - a[0][0] < b[0][1] - b[0][0]);

    let o = setloc(&[
        "solve",
        s(&shared("coop_scenario.json")),
        "--eps",
        "0.05",
        "--no-coop",
        "--out",
        "-",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r = ResultFile::from_json_str(&String::from_utf8_lossy(&o.stdout), "stdout").unwrap();
    assert_eq!(r.rounds, 0);
}

/// Writes `scenario.json` edited by `edit` (as JSON text) into a temp dir, runs `solve` on it and
/// checks exit code 2, an error naming `expect` and no result file.
fn bad_input(name: &str, edit: impl FnOnce(String) -> String, expect: &[&str]) {
    let dir = temp_dir(name);
    let text = std::fs::read_to_string(shared("scenario.json")).unwrap();
    let input = dir.join("scenario.json");
    std::fs::write(&input, edit(text)).unwrap();
    let out = dir.join("result.json");
    let o = setloc(&["solve", s(&input), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
    let err = stderr(&o);
    assert!(err.starts_with("error: "), "{name}: {err}");
    assert!(err.contains("scenario.json"), "{name}: {err}");
    for e in expect {
        assert!(err.contains(e), "{name}: {err} lacks {e}");
    }
    assert!(!out.exists(), "{name}: result file written");
}

fn edit_json(f: impl FnOnce(&mut serde_json::Value)) -> impl FnOnce(String) -> String {
    move |text| {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        f(&mut v);
        serde_json::to_string_pretty(&v).unwrap()
    }
}

#[test]
fn bad_inputs_exit_2_and_name_the_field() {
    bad_input("malformed", |t| t[..t.len() / 2].to_string(), &["EOF"]);
    bad_input(
        "nan_token",
        |t| {
            t.replacen("\"px\": 560.0", "\"px\": NaN", 1)
                .replacen("\"px\": 560", "\"px\": NaN", 1)
        },
        &["camera.px"],
    );
    bad_input(
        "lo_gt_hi",
        edit_json(|v| v["drones"][0]["meas"]["z"]["lo"] = 10.0.into()),
        &["drones[0].meas.z", "10"],
    );
    bad_input(
        "unknown_landmark",
        edit_json(|v| v["drones"][0]["meas"]["image"][0]["landmark"] = 99.into()),
        &["drones[0].meas.image[0].landmark", "99"],
    );
    bad_input(
        "negative_distance",
        edit_json(|v| v["drones"][0]["meas"]["base_dist"]["lo"] = (-1.0).into()),
        &["drones[0].meas.base_dist.lo", "-1"],
    );
    bad_input(
        "empty_drones",
        edit_json(|v| v["drones"] = serde_json::json!([])),
        &["drones", "[]"],
    );
}

#[test]
fn bad_flags_exit_2() {
    let o = setloc(&["solve", s(&shared("scenario.json")), "--eps", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--eps = 0"), "{}", stderr(&o));
    let o = setloc(&["solve", "/nonexistent/scenario.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/scenario.json"));
    let o = setloc(&["solve", s(&shared("scenario.json")), "--method", "nope"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn no_subcommand_prints_help_and_version() {
    let o = setloc(&[]);
    assert!(stderr(&o).contains("Usage: setloc"), "{}", stderr(&o));
    let o = setloc(&["--version"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("setloc "));
}
