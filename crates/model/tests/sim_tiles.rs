//! The tiled world (`layout: "tiles"`): one tile is the room, a large fleet's drones keep a
//! bounded neighbourhood and the local world of the room (their own tile's landmarks and
//! prior, a station in range), every interval holds its truth, and the config reads and
//! checks its new fields.

use setloc_model::{
    Dataset, Layout, SimConfig, TILED_BASE_RANGE_M, TILED_RADIO_RANGE_M,
    simconfig_file::sim_config_from_json_str, simulate,
};

/// The distance as the simulator computes it (same formula, same bits).
fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn one_tile_is_the_room() {
    // Same ranges as the room's default: only the layout differs, and one tile is the room.
    let room = simulate(&SimConfig::default()).unwrap();
    let tiles = simulate(&SimConfig {
        layout: Layout::Tiles,
        ..SimConfig::default()
    })
    .unwrap();
    assert_eq!(room.epochs, tiles.epochs);
}

#[test]
fn a_large_tiled_fleet_keeps_the_local_world_of_the_room() {
    let n = 400;
    let cfg = SimConfig {
        drones: n,
        duration_s: 1.0,
        ..SimConfig::default().tiled()
    };
    let ds = simulate(&cfg).unwrap();
    // 100 tiles of 4 drones on a 10 × 10 grid of 4 m tiles, 5 landmarks and one station each.
    let s0 = &ds.epochs[0].scenario;
    assert_eq!((s0.landmarks.len(), s0.base_stations.len()), (500, 100));
    assert_eq!([s0.room[0].sup(), s0.room[1].sup()], [40.0, 40.0]);
    let mut degree = vec![0usize; n];
    for e in &ds.epochs {
        let s = &e.scenario;
        for m in &s.inter_dist {
            let t = m.truth.unwrap();
            assert!(t <= TILED_RADIO_RANGE_M && m.d.contains(t));
            degree[m.i as usize - 1] += 1;
            degree[m.j as usize - 1] += 1;
        }
        for (k, d) in s.drones.iter().enumerate() {
            let tile = k / 4;
            let p = d.true_pose.unwrap();
            // The prior is the drone's own tile (10 columns of 4 m).
            let (x0, y0) = ((tile % 10) as f64 * 4.0, (tile / 10) as f64 * 4.0);
            assert_eq!([d.prior.x.inf(), d.prior.y.inf()], [x0, y0]);
            assert!(d.prior.x.contains(p.x) && d.prior.y.contains(p.y));
            // Its own tile's landmarks only, and one range, to the nearest station.
            assert!(d.image.iter().all(|o| o.landmark / 5 == tile), "drone {k}");
            let [r] = d.base_ranges[..] else {
                panic!("drone {k}: {:?}", d.base_ranges)
            };
            let truth = dist3(p.position(), s.station_pos(&r));
            assert!(truth <= TILED_BASE_RANGE_M && r.d.contains(truth));
            let nearest = (s.base_stations.iter())
                .map(|b| dist3(p.position(), b.pos))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(truth, nearest);
            for o in d.image.iter().filter(|_| !e.tracking_failure[k]) {
                let (tu, tv) = o.true_uv.unwrap();
                assert!(o.u.contains(tu) && o.v.contains(tv));
            }
        }
    }
    let per_epoch: Vec<f64> = (degree.iter())
        .map(|&d| d as f64 / ds.epochs.len() as f64)
        .collect();
    let mean = per_epoch.iter().sum::<f64>() / n as f64;
    let max = per_epoch.iter().cloned().fold(0.0, f64::max);
    assert!((6.5..=9.0).contains(&mean) && max <= 12.0, "{mean} {max}");
    assert!(per_epoch.iter().all(|&d| d >= 2.0));
    // The dataset (several stations: revision 1.1) reads back as written.
    let again = Dataset::from_json_str(&ds.to_json().unwrap(), "tiles.json").unwrap();
    assert_eq!(again, ds);
}

#[test]
fn the_tiled_camera_range_keeps_every_landmark_of_the_tile_and_no_other() {
    // Without failure episodes, so that the image depends on the geometry alone.
    let cfg = SimConfig {
        drones: 36,
        duration_s: 4.0,
        failures: Vec::new(),
        random_failures: setloc_model::RandomFailures {
            per_drone: 0,
            ..SimConfig::default().random_failures
        },
        ..SimConfig::default().tiled()
    };
    let near = simulate(&cfg).unwrap();
    let far = simulate(&SimConfig {
        max_view_m: SimConfig::default().max_view_m,
        ..cfg.clone()
    })
    .unwrap();
    let (mut own, mut others) = (0, 0);
    for (a, b) in near.epochs.iter().zip(&far.epochs) {
        assert_eq!(a.scenario.landmarks, b.scenario.landmarks);
        for (k, (da, db)) in a.scenario.drones.iter().zip(&b.scenario.drones).enumerate() {
            let ids = |d: &setloc_model::DroneMeas, own: bool| -> Vec<usize> {
                (d.image.iter())
                    .map(|o| o.landmark)
                    .filter(|&l| (l / 5 == k / 4) == own)
                    .collect()
            };
            assert_eq!(ids(da, true), ids(db, true), "drone {k}");
            assert!(ids(da, false).is_empty());
            own += ids(db, true).len();
            others += ids(db, false).len();
        }
    }
    // At the room's 8 m the drones would also see other tiles' landmarks.
    assert!(own > 0 && others > 0, "{own} {others}");
}

#[test]
fn the_config_file_reads_and_checks_the_layout_fields() {
    let cfg = sim_config_from_json_str(
        r#"{"layout": "tiles", "tile_drones": 3, "base_range_m": 4.5, "max_base_ranges": 2}"#,
        "c.json",
    )
    .unwrap();
    assert_eq!((cfg.layout, cfg.tile_drones), (Layout::Tiles, 3));
    assert_eq!(
        (cfg.base_range_m, cfg.max_base_ranges),
        (Some(4.5), Some(2))
    );
    let default = sim_config_from_json_str("{}", "c.json").unwrap();
    assert_eq!(default, SimConfig::default());
    for (text, path, value) in [
        (r#"{"layout": "hexagons"}"#, "layout", "hexagons"),
        (r#"{"tile_drones": 0}"#, "tile_drones", "0"),
        (r#"{"base_range_m": -1}"#, "base_range_m", "-1"),
        (r#"{"max_base_ranges": 0}"#, "max_base_ranges", "0"),
    ] {
        let err = sim_config_from_json_str(text, "c.json").unwrap_err();
        assert_eq!(err.path(), Some(path), "{err}");
        let msg = err.to_string();
        assert!(msg.starts_with("c.json") && msg.contains(value), "{msg}");
    }
}
