//! `setloc sim` with injected faults, then `setloc eval`: Table 2 printed and written; bad
//! fault flags and config files exit 2 naming the flag or field and the value; without fault
//! flags the dataset is the one without faults, byte for byte.

mod common;
use common::*;

#[test]
fn sim_with_faults_then_eval_prints_and_writes_table_2() {
    let dir = temp_dir("faults_eval");
    let ds = dir.join("ds.json");
    let o = setloc(&[
        "sim",
        "--drones",
        "3",
        "--duration",
        "2",
        "--outlier-rate",
        "0.2",
        "--wrong-box-rate",
        "0.2",
        "--out",
        s(&ds),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&ds).unwrap();
    assert!(text.contains("\"nlos_rate\": 0.2") && text.contains("\"wrong_boxes\""));
    let out = dir.join("eval");
    let o = setloc(&[
        "eval",
        s(&ds),
        "--eps",
        "0.1",
        "--figures-at",
        "0",
        "--quiet",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("Table 1:") && stdout.contains("Table 2: fault summary"));
    let csv = std::fs::read_to_string(out.join("faults.csv")).unwrap();
    assert!(csv.starts_with("fleet,healthy,healthy_contained,healthy_containment,healthy_empty"));
    assert_eq!(csv.lines().count(), 1 + 3, "{csv}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("faults.json")).unwrap()).unwrap();
    assert_eq!(json["schema"], "setloc-faults/1");
    let r = &json["rows"][2];
    assert_eq!(r["fleet"], 3);
    let n = r["healthy"].as_u64().unwrap() + r["faulty"].as_u64().unwrap();
    assert_eq!(n, 10 * 3);
    assert!(r["faulty"].as_u64().unwrap() > 0 && r["sent_wrong_box"].as_u64().unwrap() > 0);
    let epochs = std::fs::read_to_string(out.join("epochs.csv")).unwrap();
    let header = epochs.lines().next().unwrap();
    assert!(header.ends_with(
        ",rounds,own_bounds_hold,n_bad_meas,n_bad_ranges,n_faulty_neighbours,sent_wrong_box,\
         n_suspected,n_true_alarms,n_false_alarms,n_missed_alarms,n_unclear,suspects_own_tracker,\
         own_alarm_true,own_missed,own_covered,guaranteed,guaranteed_local,rejected_neighbours,\
         budget_stopped"
    ));
    assert!(json["assumption"].as_str().unwrap().contains("guaranteed"));
    // The default is fault-tolerant, and says so.
    assert_eq!(json["max_faulty_neighbours"], "50%");
    assert!(json["guarantee"].as_str().unwrap().contains("at most 50 %"));
    assert!(
        stdout.contains("guarantee: each domain holds the true pose if"),
        "{stdout}"
    );

    // Another tolerance from the command line: the modes are recorded, the guarantee holds.
    let out = dir.join("eval-robust");
    let o = setloc(&[
        "eval",
        s(&ds),
        "--eps",
        "0.1",
        "--figures-at",
        "0",
        "--quiet",
        "--max-outliers",
        "1",
        "--max-faulty-neighbours",
        "1",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("faults.json")).unwrap()).unwrap();
    assert_eq!(
        (&json["max_outliers"], &json["max_faulty_neighbours"]),
        (&"1".into(), &"1".into())
    );
    for r in json["rows"].as_array().unwrap() {
        assert_eq!(r["guaranteed_contained"], r["guaranteed"], "{r}");
        assert_eq!(
            r["guaranteed_local_contained"], r["guaranteed_local"],
            "{r}"
        );
    }
}

#[test]
fn no_fault_flag_and_zero_rates_give_the_dataset_without_faults() {
    let dir = temp_dir("faults_default");
    let (a, b) = (dir.join("a.json"), dir.join("b.json"));
    let o = setloc(&["sim", "--duration", "2", "--out", s(&a)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = setloc(&[
        "sim",
        "--duration",
        "2",
        "--outlier-rate",
        "0",
        "--shift-rate",
        "0",
        "--wrong-box-rate",
        "0",
        "--out",
        s(&b),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn bad_fault_flags_and_config_files_exit_2_naming_them() {
    let dir = temp_dir("faults_bad");
    let out = dir.join("x.json");
    for (flags, expect) in [
        (&["--nlos-rate", "NaN"][..], "--nlos-rate = NaN"),
        (&["--shift-rate", "-0.1"][..], "--shift-rate = -0.1"),
        (&["--wrong-box-rate", "1.5"][..], "--wrong-box-rate = 1.5"),
        (&["--outlier-rate", "inf"][..], "--outlier-rate = inf"),
        (
            &["--wrong-association-rate", "2"][..],
            "--wrong-association-rate = 2",
        ),
        (&["--nlos-bias", "1:0.5"][..], "--nlos-bias = 1:0.5"),
        (
            &["--wrong-box-offset", "-1:2"][..],
            "--wrong-box-offset = -1:2",
        ),
        (&["--nlos-bias", "0.5"][..], "--nlos-bias"),
        (
            &["--outlier-rate", "0.1", "--nlos-rate", "0.1"][..],
            "cannot be used with",
        ),
    ] {
        let mut args = vec!["sim", "--out", s(&out)];
        args.extend_from_slice(flags);
        let o = setloc(&args);
        assert_eq!(o.status.code(), Some(2), "{flags:?}");
        assert!(stderr(&o).contains(expect), "{flags:?}: {}", stderr(&o));
    }
    for (text, expect) in [
        (
            r#"{"faults": {"nlos_rate": -1}}"#,
            "`faults.nlos_rate` = -1",
        ),
        (r#"{"faults": {"nlos_rat": 0.1}}"#, "`faults.nlos_rat`"),
        (
            r#"{"faults": {"wrong_box_offset_m": [2, 1]}}"#,
            "`faults.wrong_box_offset_m` = [2, 1]",
        ),
        (r#"{"faults": "#, "cfg.json:1:"),
    ] {
        let cfg = dir.join("cfg.json");
        std::fs::write(&cfg, text).unwrap();
        let o = setloc(&["sim", "--config", s(&cfg), "--out", s(&out)]);
        assert_eq!(o.status.code(), Some(2), "{text}");
        let e = stderr(&o);
        assert!(e.contains(s(&cfg)) && e.contains(expect), "{text}: {e}");
    }
    assert!(!out.exists());
}

/// `--max-outliers` takes a non-negative integer (`auto` keeps no guarantee and is refused
/// too): anything else exits 2 on every
/// command that solves, naming the flag and the value (negative numbers reach the parser's
/// message rather than being taken for a flag).
#[test]
fn bad_max_outliers_exit_2_and_name_the_value() {
    let scn = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    assert_bad_flag_values(
        &[vec!["solve", s(&scn)], vec!["eval", "/nonexistent/ds.json"]],
        "--max-outliers",
        &["x", "-1", "1.5", "", "Auto1", "auto"],
    );
}
