//! The simulator: reproducible, truthful where it claims to be, visibility and range consistent.

use setloc_model::sim::{SimLimits, estimated_bytes, simulate_within};
use setloc_model::{DataError, Dataset, FailureKind, SimConfig, sim, simulate};

fn small() -> SimConfig {
    SimConfig {
        duration_s: 20.0,
        rate_hz: 2.0,
        ..SimConfig::default()
    }
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let a = simulate(&small()).unwrap().to_json().unwrap();
    let b = simulate(&small()).unwrap().to_json().unwrap();
    assert_eq!(a, b);
    let c = simulate(&SimConfig { seed: 2, ..small() })
        .unwrap()
        .to_json()
        .unwrap();
    assert_ne!(a, c);
}

#[test]
fn truth_is_inside_every_interval_unless_tracking_failed() {
    let ds = simulate(&SimConfig::default()).unwrap();
    assert_eq!(ds.epochs.len(), 100);
    for e in &ds.epochs {
        let s = &e.scenario;
        assert_eq!(e.tracking_failure.len(), 4);
        for (d, &failed) in s.drones.iter().zip(&e.tracking_failure) {
            let p = d.true_pose.unwrap();
            assert!(d.z.contains(p.z) && d.roll.contains(p.roll) && d.pitch.contains(p.pitch));
            assert!(
                d.prior.x.contains(p.x) && d.prior.y.contains(p.y) && d.prior.yaw.contains(p.yaw)
            );
            let base = p.position();
            assert!(!d.base_ranges.is_empty());
            for r in &d.base_ranges {
                let bd = (0..3)
                    .map(|k| (base[k] - s.station_pos(r)[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(r.d.contains(bd));
            }
            let inside = d.image.iter().all(|o| {
                let (tu, tv) = o.true_uv.unwrap();
                o.u.contains(tu) && o.v.contains(tv)
            });
            assert_eq!(inside, !failed, "t = {}, drone {}", e.t, d.id);
        }
        for m in &s.inter_dist {
            assert!(m.d.contains(m.truth.unwrap()) && m.d.inf() >= 0.0);
        }
    }
}

#[test]
fn observed_landmarks_are_visible_and_ranges_within_comm_range() {
    let cfg = SimConfig {
        comm_range_m: 2.6,
        ..small()
    };
    let ds = simulate(&cfg).unwrap();
    let mut pairs = 0;
    for e in &ds.epochs {
        let s = &e.scenario;
        for d in &s.drones {
            let pose = d.true_pose.unwrap();
            for o in &d.image {
                let l = s.landmarks[o.landmark].pos.map(|c| c.mid());
                let c = s.camera.camera_coords(&pose, l);
                assert!(c[2] > cfg.min_depth_m);
                let (u, v) = s.camera.project(&pose, l).unwrap();
                assert!(s.camera.in_image(u, v));
                assert_eq!(o.true_uv, Some((u, v)));
                assert_eq!(sim::sees(&cfg, &s.camera, &pose, l), Some((u, v)));
            }
        }
        for m in &s.inter_dist {
            assert!(m.truth.unwrap() <= cfg.comm_range_m && m.i != m.j);
        }
        pairs += s.inter_dist.len();
    }
    // some pairs are out of range, some in range
    assert!(pairs > 0 && pairs < 6 * ds.epochs.len());
}

#[test]
fn default_run_is_paper_like() {
    let ds = simulate(&SimConfig::default()).unwrap();
    let n = ds.epochs.len() as f64;
    let mean: Vec<f64> = (0..4)
        .map(|k| {
            ds.epochs
                .iter()
                .map(|e| e.scenario.drones[k].image.len() as f64)
                .sum::<f64>()
                / n
        })
        .collect();
    println!("landmarks seen on average per drone: {mean:?}");
    let r1_bad = ds
        .epochs
        .iter()
        .filter(|e| e.scenario.drones[0].image.is_empty() || e.tracking_failure[0])
        .count();
    assert!(
        (0.4..=0.6).contains(&(r1_bad as f64 / n)),
        "R1 failed in {r1_bad} epochs"
    );
    assert!(
        ds.epochs
            .iter()
            .all(|e| e.scenario.drones.iter().map(|d| d.id).eq(1..=4))
    );
    assert!(mean[1..].iter().all(|m| *m >= 2.0), "{mean:?}");
    assert!(ds.epochs.iter().all(|e| e.scenario.inter_dist.len() == 6));
    assert!(
        ds.config
            .failures
            .iter()
            .any(|f| f.kind == FailureKind::Shift)
    );
}

#[test]
fn dataset_round_trips_through_a_file() {
    let ds = simulate(&small()).unwrap();
    let path = std::env::temp_dir().join(format!("setloc-model-ds-{}.json", std::process::id()));
    ds.write(&path).unwrap();
    let back = Dataset::from_path(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    let (a, b) = (back.to_json().unwrap(), ds.to_json().unwrap());
    if let Some(n) = a.lines().zip(b.lines()).position(|(x, y)| x != y) {
        panic!("line {n}: {:?} vs {:?}", a.lines().nth(n), b.lines().nth(n));
    }
    assert_eq!(back.epochs.len(), ds.epochs.len());
    assert_eq!(
        back.epochs[3].tracking_failure,
        ds.epochs[3].tracking_failure
    );
}

#[test]
fn dataset_errors_are_prefixed_by_the_epoch() {
    let text = simulate(&SimConfig {
        duration_s: 2.0,
        ..small()
    })
    .unwrap()
    .to_json()
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["epochs"][2]["scenario"]["drones"][1]["prior"]["x"] = serde_json::json!([3.0, 1.0]);
    let err = Dataset::from_json_str(&v.to_string(), "ds.json").unwrap_err();
    assert_eq!(
        err.path(),
        Some("epochs[2].scenario.drones[1].prior.x"),
        "{err}"
    );
    v["epochs"][2]["scenario"]["drones"][1]["meas"]["z"]["lo"] = serde_json::json!("low");
    let err = Dataset::from_json_str(&v.to_string(), "ds.json").unwrap_err();
    assert_eq!(
        err.path(),
        Some("epochs[2].scenario.drones[1].meas.z.lo"),
        "{err}"
    );
    assert!(err.to_string().contains("\"low\""), "{err}");
}

#[test]
fn bad_config_is_rejected() {
    let err = simulate(&SimConfig {
        rate_hz: 0.0,
        ..small()
    })
    .unwrap_err();
    assert_eq!(err.path(), Some("rate_hz"));
    let mut cfg = small();
    cfg.failures[1].drone = 9;
    let err = simulate(&cfg).unwrap_err();
    assert_eq!(err.path(), Some("failures[1].drone"), "{err}");
}

#[test]
fn every_config_field_is_checked_for_nan_negative_zero_and_absurd_values() {
    type Edit = fn(&mut SimConfig);
    let cases: &[(&str, Edit)] = &[
        ("drones", |c| c.drones = 0),
        ("drones", |c| c.drones = 10_001),
        ("landmarks", |c| c.landmarks = usize::MAX),
        ("duration_s", |c| c.duration_s = f64::NAN),
        ("duration_s", |c| c.duration_s = -1.0),
        ("duration_s", |c| c.duration_s = f64::INFINITY),
        ("duration_s", |c| c.duration_s = 1e-9),
        ("rate_hz", |c| c.rate_hz = f64::NAN),
        ("rate_hz", |c| c.rate_hz = 0.0),
        ("comm_range_m", |c| c.comm_range_m = -2.0),
        ("comm_range_m", |c| c.comm_range_m = f64::NAN),
        ("max_view_m", |c| c.max_view_m = 0.0),
        ("min_depth_m", |c| c.min_depth_m = -0.1),
        ("min_depth_m", |c| c.min_depth_m = f64::NAN),
        ("camera.px", |c| c.camera.px = 0.0),
        ("camera.py", |c| c.camera.py = f64::INFINITY),
        ("camera.u0", |c| c.camera.u0 = f64::NAN),
        ("camera.v0", |c| c.camera.v0 = f64::NEG_INFINITY),
        ("camera.tilt_down_rad", |c| {
            c.camera.tilt_down_rad = f64::NAN
        }),
        ("camera.width", |c| c.camera.width = 0),
        ("camera.height", |c| c.camera.height = 0),
        ("room[0]", |c| c.room[0] = [f64::NAN, 4.0]),
        ("room[1]", |c| c.room[1] = [4.0, 0.0]),
        ("room[2]", |c| c.room[2] = [0.0, 0.1]),
        ("room[0][1]", |c| c.room[0] = [0.0, 1e300]),
        ("base_station[1]", |c| c.base_station[1] = f64::NAN),
        ("base_station[2]", |c| c.base_station[2] = -1e9),
        ("bounds.pixel", |c| c.bounds.pixel = -0.5),
        ("bounds.yaw_prior", |c| c.bounds.yaw_prior = f64::NAN),
        ("no_base_dist[0]", |c| c.no_base_dist = vec![4]),
        ("shift_px", |c| c.shift_px = [40.0, 15.0]),
        ("failures[0]", |c| c.failures[0].end_s = f64::NAN),
        ("failures[1]", |c| c.failures[1].start_s = 16.0),
        ("failures[0].drone", |c| c.failures[0].drone = 4),
        ("random_failures", |c| c.random_failures.min_s = -1.0),
        ("random_failures.per_drone", |c| {
            c.random_failures.per_drone = usize::MAX
        }),
    ];
    for (path, edit) in cases {
        let mut cfg = SimConfig::default();
        edit(&mut cfg);
        let err = simulate(&cfg).unwrap_err();
        assert_eq!(err.path(), Some(*path), "{err}");
        assert!(err.to_string().starts_with("<sim config>: "), "{err}");
        // The same rules hold for the config of a dataset file.
        assert_eq!(cfg.check("f.json").unwrap_err().path(), Some(*path));
    }
    SimConfig::default().check("default").unwrap();
}

#[test]
fn a_dataset_over_the_size_limit_is_refused_before_it_is_simulated() {
    // 5e9 epochs (an allocation of 2 TB) and 10 000 drones (5e7 ranges per epoch, 7.6 GB):
    // refused at once, with the estimate and the limit.
    for (cfg, what) in [
        (
            SimConfig {
                duration_s: 1e9,
                ..SimConfig::default()
            },
            "5000000000 epochs of 4 drones",
        ),
        (
            SimConfig {
                rate_hz: 1e9,
                duration_s: 1.0,
                ..SimConfig::default()
            },
            "1000000000 epochs",
        ),
        (
            SimConfig {
                drones: 10_000,
                duration_s: 0.2,
                failures: Vec::new(),
                ..SimConfig::default()
            },
            "up to 49995000 inter-drone ranges",
        ),
    ] {
        let err = simulate(&cfg).unwrap_err();
        let DataError::TooLarge {
            estimate, limit, ..
        } = err
        else {
            panic!("{err}")
        };
        assert_eq!(limit, sim::DEFAULT_MAX_DATASET_BYTES);
        assert!(estimate > limit);
        let msg = err.to_string();
        assert!(
            msg.contains(what) && msg.contains("over the limit of 256 MB"),
            "{msg}"
        );
    }
    // A raised limit lets a large fleet through.
    let cfg = SimConfig {
        drones: 300,
        duration_s: 0.2,
        failures: Vec::new(),
        ..SimConfig::default()
    };
    assert!(
        simulate_within(
            &cfg,
            &SimLimits {
                max_bytes: 1_000_000
            }
        )
        .is_err()
    );
    let ds = simulate_within(
        &cfg,
        &SimLimits {
            max_bytes: 100_000_000,
        },
    )
    .unwrap();
    assert_eq!(ds.epochs[0].scenario.inter_dist.len(), 300 * 299 / 2);
}

#[test]
fn the_size_estimate_bounds_the_file_closely() {
    for cfg in [
        SimConfig::default(),
        SimConfig {
            drones: 12,
            landmarks: 9,
            comm_range_m: 2.0,
            ..small()
        },
    ] {
        let ds = simulate(&cfg).unwrap();
        let bytes = ds.to_json().unwrap().len() as f64;
        let ranges = ds.epochs.iter().map(|e| e.scenario.inter_dist.len()).max();
        let estimate = estimated_bytes(&cfg, ranges.unwrap());
        assert!(
            bytes <= estimate && estimate < 2.0 * bytes,
            "{bytes} vs {estimate}"
        );
    }
}

#[test]
fn ranges_are_measured_between_exactly_the_drones_in_radio_range() {
    // A 20 m room, 30 drones, 6 m of radio range: most pairs out of range, some in.
    let cfg = SimConfig {
        drones: 30,
        room: [[0.0, 20.0], [0.0, 20.0], [0.0, 2.5]],
        base_station: [19.0, 1.0, 0.4],
        comm_range_m: 6.0,
        max_view_m: 30.0,
        duration_s: 4.0,
        ..small()
    };
    let ds = simulate(&cfg).unwrap();
    let mut seen = 0;
    for e in &ds.epochs {
        let s = &e.scenario;
        let mut expected = Vec::new();
        for (a, da) in s.drones.iter().enumerate() {
            for db in &s.drones[a + 1..] {
                let (p, q) = (da.true_pose.unwrap(), db.true_pose.unwrap());
                let d = (0..3)
                    .map(|k| (p.position()[k] - q.position()[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                if d <= cfg.comm_range_m {
                    expected.push((da.id, db.id));
                }
            }
        }
        let got: Vec<(u32, u32)> = s.inter_dist.iter().map(|m| (m.i, m.j)).collect();
        assert_eq!(got, expected, "t = {}", e.t);
        seen += got.len();
    }
    let all = 30 * 29 / 2 * ds.epochs.len();
    assert!(seen > 0 && seen < all / 2, "{seen} of {all}");
}

/// The share of drone-epochs in a random failure episode (blind or tracking on wrong points).
fn episode_share(ds: &Dataset) -> f64 {
    let (mut in_episode, mut all) = (0usize, 0usize);
    for e in &ds.epochs {
        for (d, &failed) in e.scenario.drones.iter().zip(&e.tracking_failure) {
            all += 1;
            in_episode += usize::from(failed || d.image.is_empty());
        }
    }
    in_episode as f64 / all as f64
}

#[test]
fn a_short_flight_is_the_start_of_a_default_length_window_of_episodes() {
    // One random episode of 0.6-2 s a drone: in a 1 s flight it once covered most of every
    // drone's flight. Placed in a 20 s window, the expected share is about 1.3 s / 20 s.
    let short = |drones, duration_s| SimConfig {
        drones,
        duration_s,
        failures: Vec::new(),
        ..SimConfig::default().tiled()
    };
    let one_s = simulate(&short(200, 1.0)).unwrap();
    let share = episode_share(&one_s);
    assert!(
        share < 0.2,
        "1 s flight: {share:.3} of the drone-epochs in an episode"
    );
    let long = simulate(&SimConfig {
        rate_hz: 1.0,
        ..short(200, 20.0)
    })
    .unwrap();
    let long_share = episode_share(&long);
    assert!(
        (0.02..0.2).contains(&long_share) && share < 3.0 * long_share,
        "1 s: {share:.3}, 20 s: {long_share:.3}"
    );
}
