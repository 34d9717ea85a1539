//! `setloc fleet --recording`: one tracking node per robot of a recording (MILUV, MR.CLAM),
//! over Zenoh on loopback, gives the replay's boxes bit for bit (the fleet compares itself with the replay
//! in its process and says so; the test also reads both track files).

mod common;
use common::*;

use std::path::{Path, PathBuf};
use std::process::Command;

fn slice() -> PathBuf {
    testdata("replay/miluv/cirObstacles_3_random_0")
}

fn boxes(track_csv: &Path) -> Vec<(String, String)> {
    // (robot and t, the four bounds), as the text writes them: bit-exact doubles.
    std::fs::read_to_string(track_csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (format!("{} {}", f[0], f[1]), f[2..6].join(","))
        })
        .collect()
}

/// Runs the fleet and the replay on `rec` with `q`; both agree on every box.
fn fleet_matches_replay(rec: &Path, q: &str, name: &str, at_least: usize) {
    let dir = temp_dir(name);
    let fleet_out = dir.join("fleet");
    let o = Command::new(env!("CARGO_BIN_EXE_setloc"))
        .args(["fleet", "--recording", s(rec), "--max-outliers", q])
        .args(["--out-dir", s(&fleet_out)])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let line = stdout
        .lines()
        .find(|l| l.starts_with("boxes identical to"))
        .unwrap_or_else(|| panic!("no comparison line:\n{stdout}"));
    let (same, all) = line
        .rsplit_once(": ")
        .unwrap()
        .1
        .trim_end_matches(" instants")
        .split_once(" of ")
        .unwrap();
    assert_eq!(same, all, "{line}");
    assert!(all.parse::<usize>().unwrap() >= at_least, "{line}");
    // The replay's own files, for the same instants.
    let replay_out = dir.join("replay");
    let r = Command::new(env!("CARGO_BIN_EXE_setloc"))
        .args(["replay", s(rec), "--max-outliers", q, "--quiet"])
        .args(["--out", s(&replay_out)])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (a, b) = (
        boxes(&fleet_out.join("track.csv")),
        boxes(&replay_out.join("track.csv")),
    );
    assert_eq!(a.len(), b.len());
    assert!(
        a == b,
        "the fleet's track.csv boxes differ from the replay's"
    );
}

#[test]
fn a_fleet_of_tracking_nodes_gives_the_replays_boxes_on_miluv() {
    fleet_matches_replay(&slice(), "0", "fleet-miluv", 300);
}

#[test]
fn a_fleet_of_tracking_nodes_gives_the_replays_boxes_on_mrclam() {
    fleet_matches_replay(&testdata("replay/mrclam"), "1", "fleet-mrclam", 900);
}

#[test]
fn a_tracking_node_names_the_drones_of_the_recording() {
    let dir = temp_dir("node-recording");
    let o = Command::new(env!("CARGO_BIN_EXE_setloc"))
        .args(["node", "--recording", s(&slice()), "--id", "7"])
        .args([
            "--listen",
            "tcp/127.0.0.1:0",
            "--out",
            s(&dir.join("7.json")),
        ])
        .env("SETLOC_FLEET_KEY", "00".repeat(32))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--id 7") && err.contains("robots 1 to 3 (ifo001, ifo002, ifo003)"),
        "{err}"
    );
}
