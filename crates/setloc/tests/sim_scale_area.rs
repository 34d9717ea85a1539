//! `setloc sim --scale-area`: the tiled world (one tile per 4 drones, each with its landmarks and
//! base station), its ranges, and --radio-range over it; without the flag, the room.

use setloc_model::{Dataset, Layout, TILED_BASE_RANGE_M, TILED_RADIO_RANGE_M};
use std::process::Command;

fn sim(dir: &std::path::Path, name: &str, extra: &[&str]) -> Dataset {
    let out = dir.join(name);
    let o = Command::new(env!("CARGO_BIN_EXE_setloc"))
        .args(["sim", "--drones", "40", "--duration", "0.4", "--out"])
        .arg(&out)
        .args(extra)
        .output()
        .expect("run setloc");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    Dataset::from_path(&out).unwrap()
}

#[test]
fn scale_area_tiles_the_room_and_radio_range_overrides_it() {
    let dir = std::env::temp_dir().join(format!("setloc-scale-area-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tiled = sim(&dir, "tiled.json", &["--scale-area"]);
    let c = &tiled.config;
    assert_eq!(c.layout, Layout::Tiles);
    assert_eq!(
        (c.comm_range_m, c.base_range_m),
        (TILED_RADIO_RANGE_M, Some(TILED_BASE_RANGE_M))
    );
    let s = &tiled.epochs[0].scenario;
    // 40 drones: 10 tiles of 4 on a 4 × 3 grid of 4 m tiles.
    assert_eq!((s.base_stations.len(), s.landmarks.len()), (10, 50));
    assert_eq!([s.room[0].sup(), s.room[1].sup()], [16.0, 12.0]);
    assert!(s.drones.iter().all(|d| d.base_ranges.len() == 1));
    let near = sim(&dir, "near.json", &["--scale-area", "--radio-range", "2"]);
    assert_eq!(near.config.comm_range_m, 2.0);
    let n = near.epochs[0].scenario.inter_dist.len();
    assert!(0 < n && n < s.inter_dist.len(), "{n}");
    let room = sim(&dir, "room.json", &[]);
    assert_eq!(room.config.layout, Layout::Room);
    assert_eq!(room.epochs[0].scenario.base_stations.len(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}
