//! `setloc fleet` on loopback: one `setloc node` process per drone over Zenoh (and the
//! in-process transport) gives the in-process `solve`'s hulls within 1e-9 — on Codac's
//! scenario, with 30 % of the messages lost, and on a simulated dataset; a node killed
//! mid-run leaves the others finishing with the truth and naming it; Ctrl-C on the launcher
//! leaves no node running. With `--protocol eager` the zenoh fleet keeps the truth and comes
//! within 1e-3 m of `solve`'s hulls (the bound of `crates/coop/tests/eager.rs`, where eager
//! over a lossy, reordering bus measured 0 difference to `cooperate`).

mod common;
use common::*;

use serde_json::Value;
use setloc_model::{Dataset, ResultFile, Scenario};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn setloc(args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_setloc"))
        .args(args)
        .output()
        .expect("run setloc");
    assert!(
        o.status.success(),
        "setloc {args:?}: {}\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn codac() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/codac/coop_scenario.json")
}

/// The in-process `setloc solve` of `scenario` at eps 0.05.
fn solve(scenario: &Path, out: &Path) -> ResultFile {
    setloc(&["solve", s(scenario), "--eps", "0.05", "--out", s(out)]);
    ResultFile::from_json_str(&std::fs::read_to_string(out).unwrap(), s(out)).unwrap()
}

fn assert_same_hulls(a: &ResultFile, b: &ResultFile, what: &str) {
    assert_eq!(a.drones.len(), b.drones.len(), "{what}");
    assert!(a.rounds >= 1, "{what}: no cooperation to compare");
    assert_eq!(a.rounds, b.rounds, "{what}: rounds");
    for (x, y) in a.drones.iter().zip(&b.drones) {
        assert_eq!((x.id, x.status), (y.id, y.status), "{what}");
        for (h, g) in [
            (&x.hull, &y.hull),
            (&x.hull_before_coop, &y.hull_before_coop),
        ] {
            let (h, g) = (h.unwrap(), g.unwrap());
            for (p, q) in h.iter().zip(&g) {
                assert!(
                    (p[0] - q[0]).abs() <= 1e-9 && (p[1] - q[1]).abs() <= 1e-9,
                    "{what}: drone {}: {h:?} vs {g:?}",
                    x.id
                );
            }
        }
    }
}

fn fleet(args: &[&str]) -> String {
    let o = setloc(&[&["fleet", "--eps", "0.05"], args].concat());
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn report(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn a_zenoh_fleet_gives_solves_hulls_with_and_without_loss_and_so_does_the_local_one() {
    let d = temp_dir("fleet_codac");
    let want = solve(&codac(), &d.join("solve.json"));
    for (transport, drop) in [("zenoh", "0"), ("zenoh", "0.3"), ("local", "0.3")] {
        let (out, rep) = (d.join("fleet.json"), d.join("report.json"));
        let summary = fleet(&[
            "--transport",
            transport,
            "--scenario",
            s(&codac()),
            "--drop",
            drop,
            "--out",
            s(&out),
            "--report",
            s(&rep),
        ]);
        let got = ResultFile::from_json_str(&std::fs::read_to_string(&out).unwrap(), "").unwrap();
        let what = format!("{transport}, drop {drop}");
        assert_same_hulls(&got, &want, &what);
        let r = report(&rep);
        let drones = r["drones"].as_array().unwrap();
        assert_eq!(drones.len(), 4, "{what}");
        for dr in drones {
            let e = &dr["epochs"][0];
            assert!(e["published"].as_u64().unwrap() >= 2, "{what}: {e}");
            assert!(
                e["missing_neighbours"].as_array().unwrap().is_empty(),
                "{what}"
            );
            assert_eq!(e["rejected"], 0, "{what}");
            if transport == "zenoh" {
                assert!(e["bytes_sent"].as_u64().unwrap() > 0, "{what}: {e}");
                assert!(e["frames_received"].as_u64().unwrap() > 0, "{what}: {e}");
            }
            if drop != "0" {
                assert!(e["dropped"].as_u64().unwrap() > 0, "{what}: {e}");
            }
        }
        eprintln!("{what}:\n{summary}");
    }
}

#[test]
fn a_zenoh_fleet_on_a_simulated_dataset_gives_solves_hulls_every_epoch() {
    let d = temp_dir("fleet_dataset");
    let ds_path = d.join("ds.json");
    // Two drones blind all flight, so that cooperation has work in every epoch.
    let cfg = d.join("blind.json");
    let blind =
        |k: usize| serde_json::json!({"drone": k, "start_s": 0.0, "end_s": 1.0, "kind": "blind"});
    std::fs::write(
        &cfg,
        serde_json::json!({"failures": [blind(0), blind(2)]}).to_string(),
    )
    .unwrap();
    setloc(&[
        "sim",
        "--config",
        s(&cfg),
        "--drones",
        "4",
        "--duration",
        "0.6",
        "--seed",
        "3",
        "--out",
        s(&ds_path),
    ]);
    let ds = Dataset::from_path(&ds_path).unwrap();
    assert!(ds.epochs.len() >= 3);
    let out = d.join("fleet.json");
    fleet(&["--dataset", s(&ds_path), "--out", s(&out)]);
    let got = report(&out);
    let epochs = got["epochs"].as_array().unwrap();
    assert_eq!(epochs.len(), ds.epochs.len());
    let mut cooperated = 0;
    for (k, (e, g)) in ds.epochs.iter().zip(epochs).enumerate() {
        let scn_path = d.join(format!("epoch{k}.json"));
        e.scenario.write(&scn_path).unwrap();
        let want = solve(&scn_path, &d.join(format!("solve{k}.json")));
        let g: ResultFile = serde_json::from_value(g["result"].clone()).unwrap();
        if want.rounds >= 1 {
            cooperated += 1;
            assert_same_hulls(&g, &want, &format!("epoch {k}"));
        }
    }
    assert!(cooperated >= 2, "too few epochs with cooperation");
}

#[test]
fn a_node_killed_mid_run_leaves_the_others_finishing_with_the_truth_and_naming_it() {
    let d = temp_dir("fleet_killed");
    let (out, rep) = (d.join("fleet.json"), d.join("report.json"));
    let summary = fleet(&[
        "--scenario",
        s(&codac()),
        "--fail-node",
        "3:1",
        "--silence-ms",
        "500",
        "--out",
        s(&out),
        "--report",
        s(&rep),
    ]);
    assert!(summary.contains("node 3: no result"), "{summary}");
    let got = ResultFile::from_json_str(&std::fs::read_to_string(&out).unwrap(), "").unwrap();
    let scn = Scenario::from_path(codac()).unwrap();
    assert_eq!(
        got.drones.iter().map(|d| d.id).collect::<Vec<_>>(),
        [0, 1, 2]
    );
    for dr in &got.drones {
        let t = scn.drone(dr.id).unwrap().true_pose.unwrap();
        let inside = dr.boxes.iter().any(|b| {
            (b[0][0]..=b[0][1]).contains(&t.x)
                && (b[1][0]..=b[1][1]).contains(&t.y)
                && (b[2][0]..=b[2][1]).contains(&t.yaw)
        });
        assert!(inside, "drone {} lost the truth", dr.id);
    }
    for dr in report(&rep)["drones"].as_array().unwrap() {
        let e = &dr["epochs"][0];
        assert_eq!(e["missing_neighbours"], serde_json::json!([3]), "{dr}");
        assert_eq!(e["deadline_hit"], false, "{dr}");
    }
}

#[test]
fn an_eager_zenoh_fleet_keeps_the_truth_close_to_solves_hulls() {
    let d = temp_dir("fleet_eager");
    let want = solve(&codac(), &d.join("solve.json"));
    let (out, rep) = (d.join("fleet.json"), d.join("report.json"));
    let summary = fleet(&[
        "--transport",
        "zenoh",
        "--protocol",
        "eager",
        "--scenario",
        s(&codac()),
        "--out",
        s(&out),
        "--report",
        s(&rep),
    ]);
    let got = ResultFile::from_json_str(&std::fs::read_to_string(&out).unwrap(), "").unwrap();
    let scn = Scenario::from_path(codac()).unwrap();
    assert_eq!(got.drones.len(), want.drones.len());
    for (dr, w) in got.drones.iter().zip(&want.drones) {
        assert_eq!((dr.id, dr.status), (w.id, w.status));
        let t = scn.drone(dr.id).unwrap().true_pose.unwrap();
        let inside = dr.boxes.iter().any(|b| {
            (b[0][0]..=b[0][1]).contains(&t.x)
                && (b[1][0]..=b[1][1]).contains(&t.y)
                && (b[2][0]..=b[2][1]).contains(&t.yaw)
        });
        assert!(inside, "drone {} lost the truth", dr.id);
        let (h, g) = (dr.hull.unwrap(), w.hull.unwrap());
        for (p, q) in h.iter().zip(&g) {
            assert!(
                (p[0] - q[0]).abs() <= 1e-3 && (p[1] - q[1]).abs() <= 1e-3,
                "drone {}: {h:?} vs solve's {g:?}",
                dr.id
            );
        }
    }
    // Cooperation happened: some hull is narrower than before it.
    assert!(got.drones.iter().any(|dr| dr.hull != dr.hull_before_coop));
    let r = report(&rep);
    assert_eq!(r["protocol"], "eager", "{r}");
    for dr in r["drones"].as_array().unwrap() {
        let e = &dr["epochs"][0];
        assert!(
            e["missing_neighbours"].as_array().unwrap().is_empty(),
            "{dr}"
        );
        assert_eq!(e["deadline_hit"], false, "{dr}");
    }
    eprintln!("eager:\n{summary}");
}

#[test]
fn fleet_flags_are_checked() {
    for (args, want) in [
        (vec!["--drop", "1.5"], "--drop = 1.5"),
        (vec!["--fail-node", "9:1"], "--fail-node 9"),
        (vec!["--fail-node", "x"], "expected ID:ROUND"),
        (
            vec!["--transport", "local", "--fail-node", "1:1"],
            "needs --transport zenoh",
        ),
        (
            vec!["--transport", "local", "--ros2", "0"],
            "--ros2 0: needs --transport zenoh",
        ),
        (
            vec!["--transport", "local", "--connect", "tcp/127.0.0.1:7447"],
            "--connect: needs --transport zenoh",
        ),
        (vec!["--connect", "udp/127.0.0.1:7447"], "tcp only"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_setloc"))
            .args(["fleet", "--scenario", s(&codac()), "--out", "/dev/null"])
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

/// The pids of the live processes whose parent is `parent` (from /proc; zombies count as
/// gone).
#[cfg(target_os = "linux")]
fn children_of(parent: u32) -> Vec<u32> {
    let mut kids = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Some(pid) = e.file_name().to_str().and_then(|n| n.parse::<u32>().ok()) else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
            continue;
        };
        // "pid (comm) state ppid ...": comm may hold spaces, so split after its ')'.
        let rest: Vec<&str> = stat[stat.rfind(')').unwrap() + 1..]
            .split_whitespace()
            .collect();
        if rest[0] != "Z" && rest[1] == parent.to_string() {
            kids.push(pid);
        }
    }
    kids
}

#[cfg(target_os = "linux")]
fn alive(pid: u32) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|st| {
        !st[st.rfind(')').unwrap() + 1..]
            .trim_start()
            .starts_with('Z')
    })
}

/// True if this process ignores SIGINT (`SigIgn` of /proc/self/status, bit 1 for signal 2):
/// its children then start ignoring it too.
#[cfg(target_os = "linux")]
fn sigint_ignored() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|st| {
            let mask = st.lines().find_map(|l| l.strip_prefix("SigIgn:"))?;
            u64::from_str_radix(mask.trim(), 16).ok()
        })
        .is_some_and(|m| m & (1 << (2 - 1)) != 0)
}

#[test]
#[cfg(target_os = "linux")]
fn ctrl_c_on_the_fleet_leaves_no_node_running() {
    use std::time::{Duration, Instant};
    if sigint_ignored() {
        // A shell without job control starts background commands with SIGINT ignored, and
        // the launcher inherits that: no Ctrl-C could reach it, so there is nothing to test.
        println!(
            "SKIPPED ctrl_c_on_the_fleet_leaves_no_node_running: SIGINT is ignored in this \
             process (started in the background by a shell without job control)"
        );
        return;
    }
    let d = temp_dir("fleet_sigint");
    let ds_path = d.join("ds.json");
    // 600 epochs: the whole run takes about 40 s here, four times the wait below.
    setloc(&[
        "sim",
        "--drones",
        "4",
        "--duration",
        "120",
        "--seed",
        "5",
        "--out",
        s(&ds_path),
    ]);
    let mut fleet = Command::new(env!("CARGO_BIN_EXE_setloc"))
        .args(["fleet", "--dataset", s(&ds_path), "--out"])
        .arg(d.join("fleet.json"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let nodes = loop {
        let kids = children_of(fleet.id());
        if kids.len() == 4 {
            break kids;
        }
        assert!(
            fleet.try_wait().unwrap().is_none(),
            "the fleet ended before its 4 nodes were seen running"
        );
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "4 nodes never ran at once: {kids:?}"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    std::thread::sleep(Duration::from_millis(500));
    // What Ctrl-C does to the launcher alone (a terminal would signal the nodes too).
    let k = Command::new("kill")
        .args(["-INT", &fleet.id().to_string()])
        .status()
        .unwrap();
    assert!(k.success());
    let status = fleet.wait().unwrap();
    assert!(!status.success(), "an interrupted fleet reported success");
    let t = Instant::now();
    while nodes.iter().any(|&p| alive(p)) && t.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let orphans: Vec<u32> = nodes.into_iter().filter(|&p| alive(p)).collect();
    for p in &orphans {
        let _ = Command::new("kill")
            .args(["-KILL", &p.to_string()])
            .status();
    }
    assert!(
        orphans.is_empty(),
        "nodes still running 10 s after Ctrl-C: {orphans:?}"
    );
    assert!(
        !d.join("fleet.json").exists(),
        "an interrupted fleet wrote a result file"
    );
}

/// A node whose paving reaches its box budget goes on: it publishes and reports its stopped
/// (sound, coarser) set, flagged, and the other nodes' results are the in-process solve's.
/// On Codac's file at eps 0.05, 150 boxes stop drone 3's base-distance arc only.
#[test]
fn a_node_stopped_by_its_box_budget_keeps_publishing_a_flagged_sound_set() {
    let d = temp_dir("fleet_budget");
    let out = d.join("fleet.json");
    fleet(&[
        "--scenario",
        s(&codac()),
        "--max-boxes",
        "150",
        "--out",
        s(&out),
    ]);
    let got = ResultFile::from_json_str(&std::fs::read_to_string(&out).unwrap(), "").unwrap();
    let want_path = d.join("solve.json");
    setloc(&[
        "solve",
        s(&codac()),
        "--eps",
        "0.05",
        "--max-boxes",
        "150",
        "--out",
        s(&want_path),
    ]);
    let want =
        ResultFile::from_json_str(&std::fs::read_to_string(&want_path).unwrap(), "").unwrap();
    assert_same_hulls(&got, &want, "budget 150");
    let scn = setloc_model::Scenario::from_path(codac()).unwrap();
    for (r, dr) in got.drones.iter().zip(&scn.drones) {
        assert_eq!(r.budget_stopped, r.id == 3, "drone {}", r.id);
        let t = dr.true_pose.unwrap();
        let inside = r
            .boxes
            .iter()
            .any(|b| b[0][0] <= t.x && t.x <= b[0][1] && b[1][0] <= t.y && t.y <= b[1][1]);
        assert!(inside, "drone {}: truth outside its published set", r.id);
    }
}
