//! The simulator: reproducible, truthful where it claims to be, visibility and range consistent.

use setloc_model::{Dataset, FailureKind, SimConfig, sim, simulate};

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
            let bd = (0..3)
                .map(|k| (base[k] - s.base_station[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(d.base_dist.unwrap().contains(bd));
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
