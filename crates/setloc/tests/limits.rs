//! Hostile sizes end with exit 2 and a message naming the limit and how to raise it, within
//! bounded time and memory: every run here is killed (and the test failed) after 60 s, and runs
//! with its heap capped (`ulimit -d`), so a run that hangs or balloons fails instead of passing.
//! Budgets are made small where the default would only cost time.

mod common;
use common::*;

use serde_json::{Value, json};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Heap cap of every run (KiB): the default budget's largest paving stays under 70 MB.
const HEAP_KB: u64 = 256 * 1024;
/// A run still going after this is a hang.
const HANG: Duration = Duration::from_secs(60);

/// Runs `setloc args` with its heap capped at `heap_kb` KiB; panics if it is still running
/// after [`HANG`].
fn run_capped(heap_kb: u64, args: &[&str]) -> Output {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -d {heap_kb} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_setloc"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run setloc");
    // Drain the pipes on their own threads: a full pipe must not look like a hang.
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            r.read_to_end(&mut v).unwrap();
            v
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > HANG {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("setloc {args:?} still running after {HANG:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}

fn run(args: &[&str]) -> Output {
    run_capped(HEAP_KB, args)
}

/// Checks exit 2 and a stderr containing every one of `expect`; returns stderr.
fn exit_2(o: &Output, expect: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.starts_with("error: "), "{err}");
    for e in expect {
        assert!(err.contains(e), "{err}\nlacks: {e}");
    }
    err
}

fn codac(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac")
        .join(file)
}

/// `scenario.json` (one drone) edited by `f`, written to a fresh directory.
fn edited_scenario(name: &str, f: impl FnOnce(&mut Value)) -> PathBuf {
    let mut v: Value =
        serde_json::from_str(&std::fs::read_to_string(codac("scenario.json")).unwrap()).unwrap();
    f(&mut v);
    let path = temp_dir(name).join("scenario.json");
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    path
}

#[test]
fn an_unbounded_yaw_prior_is_refused_by_the_eps_floor() {
    // ±1e308: 4 ulps there are 8e292 rad; it used to run for minutes.
    let scn = edited_scenario("yaw_1e308", |v| {
        v["drones"][0]["prior"]["yaw"] = json!([-1e308, 1e308])
    });
    exit_2(
        &run(&["solve", s(&scn)]),
        &[
            "eps 0.01 for dimension 2 cannot be reached",
            "floor 7.983e292",
            "hint: dimension 2 is yaw: use --yaw-eps",
        ],
    );
}

/// The command succeeded (exit 0 or 1: a result, maybe inconsistent) and its result file
/// flags the drones `flagged` (by index) as stopped at the box budget, no other.
fn budget_flagged(o: &std::process::Output, result: &std::path::Path, flagged: &[usize]) {
    let err = String::from_utf8_lossy(&o.stderr);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(matches!(o.status.code(), Some(0 | 1)), "{err}");
    assert!(
        out.contains("box budget reached (--max-boxes) by drone"),
        "{out}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(result).unwrap()).unwrap();
    for (k, d) in v["drones"].as_array().unwrap().iter().enumerate() {
        let stopped = d.get("budget_stopped").and_then(|b| b.as_bool()) == Some(true);
        assert_eq!(stopped, flagged.contains(&k), "drone {k}: {d}");
        if stopped {
            assert!(
                !d["boxes"].as_array().unwrap().is_empty(),
                "a stopped paving keeps its boxes"
            );
        }
    }
}

#[test]
fn a_paving_that_keeps_discarding_stops_at_the_budget_with_a_flagged_enclosure() {
    // ±1e6 rad of yaw: 2e8 slices, nearly all discarded (it took 37 s with the old budget on
    // kept boxes).
    let scn = edited_scenario("yaw_1e6", |v| {
        v["drones"][0]["prior"]["yaw"] = json!([-1e6, 1e6])
    });
    let out = scn.with_extension("result.json");
    let o = run(&[
        "solve",
        s(&scn),
        "--max-boxes",
        "20000",
        "--no-coop",
        "--out",
        s(&out),
    ]);
    budget_flagged(&o, &out, &[0]);
}

#[test]
fn a_huge_altitude_interval_stops_at_the_default_budget() {
    // It took 54 s and 255 MB; with the default budget it stays within the heap cap.
    let scn = edited_scenario("z_hi", |v| v["drones"][0]["meas"]["z"]["hi"] = json!(1e308));
    let out = scn.with_extension("result.json");
    let o = run(&["solve", s(&scn), "--no-coop", "--out", s(&out)]);
    budget_flagged(&o, &out, &[0]);
}

#[test]
fn an_eps_below_the_floor_is_refused_naming_eps_floor_and_dimension() {
    let scn = codac("scenario.json");
    for (flag, eps, dim) in [
        ("--eps", "1e-16", "dimension 1 is y"),
        ("--eps", "1e-20", "dimension 1 is y"),
        ("--yaw-eps", "1e-17", "dimension 2 is yaw"),
    ] {
        let o = run(&["solve", s(&scn), flag, eps]);
        let err = exit_2(&o, &["cannot be reached", "below the floor", dim]);
        let shown = format!("eps {:.3e}", eps.parse::<f64>().unwrap());
        assert!(err.contains(&shown), "{err}");
    }
    exit_2(
        &run(&["solve", s(&scn), "--max-boxes", "0"]),
        &["--max-boxes = 0"],
    );
}

#[test]
fn eval_and_demo_take_the_budget_options_and_go_on_past_it() {
    let dir = temp_dir("eval_budget");
    let ds = dir.join("flight.json");
    let o = run(&["sim", "--duration", "0.4", "--out", s(&ds)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.join("eval");
    exit_2(
        &run(&["eval", s(&ds), "--eps", "1e-20", "-q", "--out", s(&out)]),
        &["below the floor", "hint: dimension"],
    );
    // A budget too small for most pavings: each such drone's domain is its stopped enclosure,
    // flagged, and the evaluation goes on to its tables.
    let o = run(&["eval", s(&ds), "--max-boxes", "50", "-q", "--out", s(&out)]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        text.contains("with a paving stopped at its box budget"),
        "{text}"
    );
    let csv = std::fs::read_to_string(out.join("epochs.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",budget_stopped"));
    let stopped = csv.lines().skip(1).filter(|l| l.ends_with(",true")).count();
    assert!(
        stopped * 2 > csv.lines().count(),
        "most pavings need more than 50 boxes: {csv}"
    );
    let out = dir.join("demo");
    let o = run(&["demo", "--max-boxes", "50", "-q", "--out", s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("with a paving stopped at its box budget"));
}

#[test]
fn solve_repeat_keeps_only_the_last_result() {
    // 200 runs kept 280 MB of pavings; under a 64 MB heap cap they must now pass.
    let dir = temp_dir("repeat");
    let (one, many) = (dir.join("one.json"), dir.join("many.json"));
    let scn = codac("coop_scenario.json");
    let o = run_capped(64 * 1024, &["solve", s(&scn), "--out", s(&one)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run_capped(
        64 * 1024,
        &["solve", s(&scn), "--repeat", "200", "--out", s(&many)],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("medians of 200 runs"));
    let strip = |p: &Path| {
        let mut v: Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("total_ms");
        for d in v["drones"].as_array_mut().unwrap() {
            d.as_object_mut().unwrap().remove("solve_ms");
        }
        v
    };
    assert_eq!(strip(&one), strip(&many));
}

#[test]
fn sim_refuses_a_dataset_over_the_size_limit_before_allocating_it() {
    let dir = temp_dir("sim_size");
    let out = dir.join("flight.json");
    for (args, what) in [
        (
            &["--drones", "4", "--duration", "1e9"][..],
            "5000000000 epochs",
        ),
        (
            &["--rate", "1e9", "--duration", "1"][..],
            "1000000000 epochs",
        ),
        (
            &["--drones", "10000", "--duration", "0.2"][..],
            "up to 49995000 inter-drone ranges",
        ),
    ] {
        let mut a = vec!["sim", "--out", s(&out)];
        a.extend_from_slice(args);
        exit_2(
            &run_capped(64 * 1024, &a),
            &[
                what,
                "would take about",
                "over the limit of 256 MB",
                "hint: raise the limit with --max-output-mb",
            ],
        );
        assert!(!out.exists());
    }
    // Raised, the limit lets a 1000-drone epoch through (114 MB, written streamed).
    let o = run(&[
        "sim",
        "--drones",
        "1000",
        "--duration",
        "0.2",
        "--max-output-mb",
        "1000",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&["sim", "--duration", "0.2", "--max-output-mb", "0.001"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn sim_arguments_are_checked() {
    let out = temp_dir("sim_args").join("flight.json");
    for (args, expect) in [
        (
            &["--duration", "NaN"][..],
            "--duration = NaN: must be finite and > 0",
        ),
        (&["--duration=-1"][..], "--duration = -1"),
        (&["--duration", "0"][..], "--duration = 0"),
        (&["--duration", "inf"][..], "--duration = inf"),
        (&["--duration", "1e-9"][..], "no epoch"),
        (&["--rate=-5"][..], "--rate = -5"),
        (&["--rate", "NaN"][..], "--rate = NaN"),
        (&["--radio-range", "0"][..], "--radio-range = 0"),
        (&["--drones", "0"][..], "`drones` = 0"),
        (
            &["--drones", "20000"][..],
            "`drones` = 20000: at most 10000",
        ),
        (
            &["--landmarks", "5000"][..],
            "`landmarks` = 5000: at most 1000",
        ),
        (&["--max-output-mb", "NaN"][..], "--max-output-mb = NaN"),
    ] {
        let mut a = vec!["sim", "--out", s(&out)];
        a.extend_from_slice(args);
        exit_2(&run(&a), &[expect]);
    }
    // The radio range reaches the dataset: at 1 m most pairs of the demo have no range.
    let o = run(&["sim", "--radio-range", "1", "--out", s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ds = setloc_model::Dataset::from_path(&out).unwrap();
    assert_eq!(ds.config.comm_range_m, 1.0);
    let ranges: usize = ds.epochs.iter().map(|e| e.scenario.inter_dist.len()).sum();
    assert!(ranges < 6 * ds.epochs.len() / 2, "{ranges}");
}

#[test]
fn invalid_utf8_is_reported_with_its_byte_offset() {
    let dir = temp_dir("utf8");
    let mut bytes = std::fs::read(codac("scenario.json")).unwrap();
    let at = bytes.windows(6).position(|w| w == b"sivia_").unwrap();
    bytes[at] = 0xff;
    let scn = dir.join("scenario.json");
    std::fs::write(&scn, &bytes).unwrap();
    exit_2(
        &run(&["solve", s(&scn)]),
        &[&format!("scenario.json: invalid UTF-8 at byte {at}")],
    );
    let ds = dir.join("flight.json");
    let o = run(&["sim", "--duration", "0.4", "--out", s(&ds)]);
    assert!(o.status.success());
    let mut bytes = std::fs::read(&ds).unwrap();
    let at = bytes.len() / 2;
    bytes[at] = 0xc3; // a lead byte followed by ASCII
    if bytes[at + 1] >= 0x80 {
        bytes[at + 1] = b' ';
    }
    std::fs::write(&ds, &bytes).unwrap();
    exit_2(
        &run(&["eval", s(&ds), "-q", "--out", s(&dir.join("eval"))]),
        &[&format!("flight.json: invalid UTF-8 at byte {at}")],
    );
}
