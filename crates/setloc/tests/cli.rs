//! End-to-end tests of the `setloc` binary.

mod common;
use common::*;

use setloc_model::{DomainStatus, ResultFile, Scenario};
use std::path::{Path, PathBuf};
use std::process::Command;

fn shared(file: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac")
        .join(file);
    assert!(
        p.is_file(),
        "missing {} (testdata/codac is part of the repository)",
        p.display()
    );
    p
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

/// Hull width in x of drone 0 of `scenario.json` solved with `flags`.
fn hull_x(flags: &[&str], name: &str) -> f64 {
    let dir = temp_dir(name);
    let out = dir.join("result.json");
    let mut args = vec!["solve", "--no-coop", "--out", s(&out)];
    let scn = shared("scenario.json");
    args.push(s(&scn));
    args.extend_from_slice(flags);
    let o = setloc(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let r = ResultFile::from_json_str(&text, "result.json").unwrap();
    let xs = r.drones[0].boxes.iter().map(|b| b[0]);
    let lo = xs.clone().map(|x| x[0]).fold(f64::INFINITY, f64::min);
    let hi = xs.map(|x| x[1]).fold(f64::NEG_INFINITY, f64::max);
    hi - lo
}

#[test]
fn solver_flags_change_the_set_as_documented() {
    // Codac fb_cf at eps 0.01: 0.0996 in x. Every form is no wider; the LP narrows the set,
    // tight mode narrows it most (the true set is at least 0.0205 wide).
    let default = hull_x(&[], "flags_default");
    let no_lp = hull_x(&["--no-lp"], "flags_no_lp");
    let pixel = hull_x(&["--projection", "pixel"], "flags_pixel");
    let tight = hull_x(&["--tight"], "flags_tight");
    let one_pass = hull_x(&["--fixpoint", "0"], "flags_one_pass");
    for w in [default, no_lp, pixel, tight, one_pass] {
        assert!(
            (0.0205..=0.0996).contains(&w),
            "{default} {no_lp} {pixel} {tight} {one_pass}"
        );
    }
    assert!(
        default < no_lp && default < pixel && tight < default && default < one_pass,
        "{default} {no_lp} {pixel} {tight} {one_pass}"
    );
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

/// Codac's four-drone scenario edited by `edit`, written to `dir/name`.
fn edited_coop_scenario(
    dir: &Path,
    name: &str,
    edit: impl FnOnce(&mut serde_json::Value),
) -> PathBuf {
    let text = std::fs::read_to_string(shared("coop_scenario.json")).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, edit_json(edit)(text)).unwrap();
    path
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
    let o = setloc(&["solve", s(&shared("scenario.json")), "--fixpoint", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--fixpoint = 1"), "{}", stderr(&o));
}

#[test]
fn no_subcommand_prints_help_and_version() {
    let o = setloc(&[]);
    assert!(stderr(&o).contains("Usage: setloc"), "{}", stderr(&o));
    let o = setloc(&["--version"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("setloc "));
}

fn assert_figure(dir: &Path, name: &str) {
    let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "{name}.png");
    assert!(png.len() > 20_000, "{name}.png is only {} bytes", png.len());
    let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
    assert!(svg.contains("<svg") && svg.contains("<text"), "{name}.svg");
    assert!(
        svg.contains("@font-face") && svg.contains("font-family=\"setloc DejaVu Sans"),
        "{name}.svg does not embed its font"
    );
}

#[test]
fn sim_then_eval_writes_tables_and_figures() {
    let dir = temp_dir("sim_eval");
    let ds = dir.join("ds.json");
    let o = setloc(&["sim", "--drones", "2", "--duration", "2", "--out", s(&ds)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.join("eval");
    let o = setloc(&[
        "eval",
        s(&ds),
        "--eps",
        "0.05",
        "--fleet-sizes",
        "1,2",
        "--figures-at",
        "0,1.2",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("(a) Mean width"), "{stdout}");
    assert!(stdout.contains("2 UAVs"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("table1.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 1 + 2, "{csv}");
    assert!(csv.starts_with("fleet,id,epochs,empty,mean_width,mean_wx,mean_wy,mean_err"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("table1.json")).unwrap()).unwrap();
    assert_eq!(json["rows"][1]["fleet"], 2);
    let cell = &json["rows"][1]["drones"][0];
    assert_eq!(cell["epochs"], 10);
    // the simulated truth is inside every interval outside failure episodes
    assert_eq!(cell["contained"], cell["checked"]);
    let epochs = std::fs::read_to_string(out.join("epochs.csv")).unwrap();
    assert_eq!(epochs.lines().count(), 1 + 10 * 3);
    for f in ["subpavings", "fleet_sizes", "timeseries"] {
        assert_figure(&out, f);
    }

    // bad evaluation flags and data: exit 2, nothing solved
    let o = setloc(&["eval", s(&ds), "--fleet-sizes", "3", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--fleet-sizes: 3"), "{}", stderr(&o));
    let o = setloc(&["eval", s(&ds), "--figures-at", "99", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2));
    let bad = dir.join("bad.json");
    let text = std::fs::read_to_string(&ds).unwrap();
    std::fs::write(&bad, text.replacen("\"t\": 0.2", "\"t\": -5.0", 1)).unwrap();
    let o = setloc(&["eval", s(&bad), "--out", s(&dir.join("bad"))]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("epochs[1].t"), "{}", stderr(&o));
    assert!(!dir.join("bad").exists());
}

#[test]
fn demo_writes_everything() {
    let dir = temp_dir("demo");
    let o = setloc(&["demo", "--eps", "0.05", "--duration", "2", "--out", s(&dir)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("4 UAVs"), "{stdout}");
    for f in ["dataset.json", "table1.csv", "table1.json", "epochs.csv"] {
        assert!(dir.join(f).is_file(), "{f} missing");
        assert!(stdout.contains(f), "{f} not listed");
    }
    for f in ["subpavings", "fleet_sizes", "timeseries"] {
        assert_figure(&dir, f);
    }
    let ds = setloc_model::Dataset::from_path(dir.join("dataset.json")).unwrap();
    assert_eq!(ds.epochs.len(), 10);
}

/// The "interval rounding:" line of a short demo, run with `SETLOC_PORTABLE_ROUNDING` set to
/// `value`, or unset.
fn demo_rounding_line(value: Option<&str>) -> String {
    let dir = temp_dir("demo_rounding");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_setloc"));
    cmd.args([
        "demo",
        "--eps",
        "0.05",
        "--duration",
        "1",
        "--quiet",
        "--out",
    ])
    .arg(&dir);
    match value {
        Some(v) => cmd.env("SETLOC_PORTABLE_ROUNDING", v),
        None => cmd.env_remove("SETLOC_PORTABLE_ROUNDING"),
    };
    let o = cmd.output().expect("run setloc");
    assert!(o.status.success(), "{}", stderr(&o));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .find(|l| l.starts_with("interval rounding: "))
        .map(str::to_string)
        .expect("a rounding line")
}

/// The demo says which rounding back-end it uses: hardware exactly where the CPU has
/// AVX-512F, and `SETLOC_PORTABLE_ROUNDING=1` turns it off on any CPU ("0" does not).
#[test]
fn demo_reports_the_rounding_back_end_and_the_variable_forces_portable() {
    let hw = setloc_interval::internal::Avx512::detect().is_some();
    let default = demo_rounding_line(None);
    assert_eq!(default.contains("hardware"), hw, "{default}");
    let forced = demo_rounding_line(Some("1"));
    assert!(
        forced.starts_with("interval rounding: portable ("),
        "{forced}"
    );
    let zero = demo_rounding_line(Some("0"));
    assert_eq!(zero, default);
}

#[test]
fn inconsistent_data_exit_1_with_result() {
    let dir = temp_dir("inconsistent");
    let input = edited_coop_scenario(&dir, "scenario.json", |v| {
        v["drones"][1]["meas"]["base_dist"] =
            serde_json::json!({"value": 50.05, "lo": 50.0, "hi": 50.1});
    });
    let out = dir.join("result.json");
    let o = setloc(&["solve", s(&input), "--eps", "0.05", "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("inconsistent data"), "{}", stderr(&o));
    let r = ResultFile::from_json_str(&std::fs::read_to_string(&out).unwrap(), "r").unwrap();
    assert_eq!(r.drones[1].status, DomainStatus::Empty);
    assert!(r.drones[1].boxes.is_empty() && r.drones[1].hull.is_none());
}

#[test]
fn bad_max_faulty_neighbours_exit_2_and_name_the_value() {
    let scn = shared("coop_scenario.json");
    assert_bad_flag_values(
        &[
            vec!["solve", s(&scn)],
            vec!["eval", "/nonexistent/ds.json"],
            vec!["node", "--scenario", s(&scn), "--id", "0"],
        ],
        "--max-faulty-neighbours",
        &["x", "-1", "1.5", "", "auto", "101%", "-5%", "0.3%"],
    );
}

/// `auto` (the fewest wrong measurements or neighbours that fit) keeps no guarantee: it is
/// refused with the reason, and the paper's settings are one flag that the fault options
/// cannot be mixed with. The demo is the paper's experiment and takes none of them.
#[test]
fn auto_is_refused_with_its_reason_and_paper_excludes_the_fault_flags() {
    let scn = shared("coop_scenario.json");
    for flag in ["--max-outliers", "--max-faulty-neighbours"] {
        let o = setloc(&["solve", s(&scn), flag, "auto"]);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains("keeps no guarantee"), "{}", stderr(&o));
        let o = setloc(&["solve", s(&scn), "--paper", flag, "1"]);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains("--paper"), "{}", stderr(&o));
        let o = setloc(&["demo", flag, "1"]);
        assert_eq!(o.status.code(), Some(2), "demo {flag}");
    }
    // The default and --paper state their assumptions in the summary and the result.
    let dir = temp_dir("guarantee");
    let out = dir.join("r.json");
    for (extra, says) in [
        (None, "at most 50 % of its neighbours"),
        (Some("--paper"), "trusting cooperation"),
    ] {
        let mut args = vec!["solve", s(&scn), "--eps", "0.05", "--out", s(&out)];
        args.extend(extra);
        let o = setloc(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            stdout.contains("guarantee: ") && stdout.contains(says),
            "{stdout}"
        );
        let r = ResultFile::from_json_str(&std::fs::read_to_string(&out).unwrap(), "r").unwrap();
        assert!(r.guarantee.unwrap().contains(says));
    }
}

#[test]
fn bad_max_nlos_ranges_exit_2_and_name_the_value() {
    let scn = shared("coop_scenario.json");
    assert_bad_flag_values(
        &[
            vec!["solve", s(&scn)],
            vec!["eval", "/nonexistent/ds.json"],
            vec![
                "fleet",
                "--scenario",
                s(&scn),
                "--out",
                "/nonexistent/r.json",
            ],
            vec!["node", "--scenario", s(&scn), "--id", "0"],
        ],
        "--max-nlos-ranges",
        &["x", "-1", "1.5", "", "auto", "101%", "-5%", "0.3%"],
    );
}

/// Two of drone 0's ranges too long by 0.4 m (more than the neighbours' boxes are wide after
/// cooperation), one wrong neighbour tolerated: with one NLOS range tolerated too, the solve
/// reports it per drone and drone 0 keeps its image domain; the result file records `n`.
#[test]
fn solve_with_nlos_ranges_records_them() {
    let dir = temp_dir("solve_nlos");
    let scn = edited_coop_scenario(&dir, "long.json", |v| {
        for m in v["inter_dist"].as_array_mut().unwrap() {
            if m["i"] == 0 && (m["j"] == 2 || m["j"] == 3) {
                let d = m["true"].as_f64().unwrap() + 0.4;
                m["value"] = serde_json::json!(d + 0.05);
                m["lo"] = serde_json::json!(d);
                m["hi"] = serde_json::json!(d + 0.1);
            }
        }
    });
    let out = dir.join("result.json");
    let o = setloc(&[
        "solve",
        s(&scn),
        "--eps",
        "0.05",
        "--max-faulty-neighbours",
        "1",
        "--max-nlos-ranges",
        "34%",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("too-long ranges tolerated beyond them: n=1 for 4 drones (ids 0, 1, 2, 3)"),
        "{stdout}"
    );
    let r = ResultFile::from_json_str(&std::fs::read_to_string(&out).unwrap(), "r").unwrap();
    assert!(r.drones.iter().all(|d| d.nlos_ranges_tolerated == Some(1)));
    assert_eq!(r.drones[0].status, DomainStatus::Ok);
    assert!(!r.drones[0].suspects_own_tracker);
    // Without it the file says nothing about NLOS ranges.
    let o = setloc(&[
        "solve",
        s(&scn),
        "--eps",
        "0.05",
        "--max-faulty-neighbours",
        "1",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("too-long"));
    assert!(
        !std::fs::read_to_string(&out)
            .unwrap()
            .contains("nlos_ranges_tolerated")
    );
}

/// Fault-tolerant cooperation from the command line: drone 2's pixels all shifted by 30 px,
/// one wrong neighbour tolerated. The summary says drone 2 suspects its own tracker and which
/// drones found it inconsistent; the result file carries the revision 1.1 fields.
#[test]
fn solve_with_faulty_neighbours_reports_suspicions() {
    let dir = temp_dir("solve_faulty");
    let shift = 30.0 / std::f64::consts::SQRT_2;
    let scn = edited_coop_scenario(&dir, "shifted.json", |v| {
        for p in v["drones"][2]["meas"]["image"].as_array_mut().unwrap() {
            for (axis, by) in [("u", shift), ("v", -shift)] {
                for key in ["value", "lo", "hi"] {
                    let x = p[axis][key].as_f64().unwrap();
                    p[axis][key] = serde_json::json!(x + by);
                }
            }
        }
    });
    let out = dir.join("result.json");
    let o = setloc(&[
        "solve",
        s(&scn),
        "--eps",
        "0.05",
        "--max-faulty-neighbours",
        "1",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("drone 2 suspects its own tracker"),
        "{stdout}"
    );
    assert!(stdout.contains("inconsistent with its domain"), "{stdout}");
    assert!(
        stdout.contains("wrong neighbours tolerated: q=1 for 4 drones (ids 0, 1, 2, 3)"),
        "{stdout}"
    );
    let r = ResultFile::from_json_str(&std::fs::read_to_string(&out).unwrap(), "r").unwrap();
    assert!(r.drones[2].suspects_own_tracker);
    assert_eq!(r.drones[2].status, DomainStatus::BaseOnly);
    assert!(r.drones.iter().any(|d| d.suspected_neighbours == [2]));
    assert!(
        r.drones
            .iter()
            .all(|d| d.faulty_neighbours_tolerated == Some(1))
    );

    // The same file with the paper's trusting cooperation: nothing suspected, nothing
    // written about it.
    let o = setloc(&[
        "solve",
        s(&scn),
        "--eps",
        "0.05",
        "--paper",
        "--out",
        s(&out),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        !stdout.contains("suspects") && !stdout.contains("tolerated"),
        "{stdout}"
    );
    let json = std::fs::read_to_string(&out).unwrap();
    assert!(!json.contains("faulty_neighbours_tolerated"));
}

#[test]
fn a_closed_stdout_ends_the_command_quietly() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    // About 1 MB of result JSON: far more than a pipe holds, so the writer sees the pipe close.
    let mut child = Command::new(env!("CARGO_BIN_EXE_setloc"))
        .args(["solve", s(&testdata("codac/coop_scenario.json"))])
        .args(["--eps", "0.01", "--out", "-"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The read end is dropped here, as `| head -c 16` would.
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(141), "{err}");
}

#[test]
fn quiet_commands_write_their_files_and_print_nothing() {
    let dir = temp_dir("quiet");
    let ds = dir.join("f.json");
    let o = setloc(&["sim", "--duration", "1", "--out", s(&ds), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty() && ds.is_file());
    let r = dir.join("r.json");
    let o = setloc(&[
        "solve",
        s(&testdata("codac/scenario.json")),
        "--eps",
        "0.05",
        "--out",
        s(&r),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty() && r.is_file(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let f = dir.join("fleet.json");
    let o = setloc(&[
        "fleet",
        "--transport",
        "local",
        "--scenario",
        s(&testdata("codac/coop_scenario.json")),
        "--eps",
        "0.05",
        "--out",
        s(&f),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty() && f.is_file(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

#[test]
fn a_quiet_fleet_on_a_recording_prints_nothing() {
    let dir = temp_dir("quiet-recording");
    let out = dir.join("out");
    let o = setloc(&[
        "fleet",
        "--recording",
        s(&testdata("replay/miluv/cirObstacles_3_random_0")),
        "--out-dir",
        s(&out),
        "-q",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(out.join("track.csv").is_file());
}
