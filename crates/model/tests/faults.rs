//! The simulator's injected faults: each kind at its rate (within 4 standard deviations of
//! the binomial count, fixed seeds), only where injected (the noise is the same at any rate),
//! and the ground truth of every measurement right: a measurement said to hold its bound
//! contains the truth recomputed from the true poses and landmarks, one said not to does not.
//! Bad fault settings are errors naming the field.

use setloc_model::bounds_check::{Measurement, violated_bounds};
use setloc_model::{
    Camera, DataError, Dataset, FaultConfig, RandomFailures, SimConfig, read_sim_config, simulate,
};

/// 6 drones, 6 landmarks, 200 epochs, no failure episode: every fault is an injected one.
fn base() -> SimConfig {
    SimConfig {
        drones: 6,
        landmarks: 6,
        seed: 11,
        duration_s: 40.0,
        rate_hz: 5.0,
        failures: Vec::new(),
        random_failures: RandomFailures {
            per_drone: 0,
            ..SimConfig::default().random_failures
        },
        ..SimConfig::default()
    }
}

fn with(faults: FaultConfig) -> Dataset {
    simulate(&SimConfig { faults, ..base() }).unwrap()
}

/// `hits` of `n` trials is within 4 standard deviations of `n p`.
fn assert_rate(what: &str, hits: usize, n: usize, p: f64) {
    let (mean, sd) = (n as f64 * p, (n as f64 * p * (1.0 - p)).sqrt());
    assert!(n > 500, "{what}: only {n} trials");
    assert!(
        (hits as f64 - mean).abs() <= 4.0 * sd,
        "{what}: {hits} of {n}, expected {mean:.0} ± {:.0}",
        4.0 * sd
    );
}

#[test]
fn wrong_associations_at_their_rate_violate_their_bounds_and_nothing_else_changes() {
    let clean = with(FaultConfig::default());
    let p = 0.1;
    let faulty = with(FaultConfig {
        wrong_association_rate: p,
        ..FaultConfig::default()
    });
    let (mut points, mut changed, mut coincident) = (0, 0, 0);
    for (a, b) in clean.epochs.iter().zip(&faulty.epochs) {
        assert_eq!(a.scenario.inter_dist, b.scenario.inter_dist);
        assert!(b.wrong_boxes.is_empty());
        for (k, (da, db)) in a.scenario.drones.iter().zip(&b.scenario.drones).enumerate() {
            assert_eq!(
                (da.z, &da.base_ranges, da.prior),
                (db.z, &db.base_ranges, db.prior)
            );
            assert_eq!(da.image.len(), db.image.len());
            let bad = violated_bounds(&b.scenario, k).unwrap();
            let mut any = false;
            for (n, (oa, ob)) in da.image.iter().zip(&db.image).enumerate() {
                points += 1;
                assert_eq!((oa.landmark, oa.true_uv), (ob.landmark, ob.true_uv));
                let moved = (oa.u, oa.v) != (ob.u, ob.v);
                changed += usize::from(moved);
                let violated = bad.contains(&Measurement::Image(n));
                // an unchanged point holds; a wrong one is another landmark's pixel, which
                // misses this one's truth unless the two project within a pixel (then it holds,
                // and the flag says so)
                assert!(!violated || moved, "t = {}", a.t);
                if moved && !violated {
                    coincident += 1;
                    let (tu, tv) = ob.true_uv.unwrap();
                    assert!(da.image.iter().any(|o| {
                        let (u, v) = o.true_uv.unwrap();
                        o.landmark != ob.landmark && (u - tu).hypot(v - tv) < 2.0
                    }));
                }
                any |= violated;
            }
            assert_eq!(b.tracking_failure[k], any);
            assert!(!a.tracking_failure[k]);
        }
    }
    assert_rate("wrong associations", changed, points, p);
    assert!(
        coincident * 50 < changed,
        "{coincident} of {changed} wrong points hold"
    );
}

#[test]
fn nlos_ranges_at_their_rate_carry_a_positive_bias_beyond_the_bound() {
    let clean = with(FaultConfig::default());
    let p = 0.15;
    let faulty = with(FaultConfig {
        nlos_rate: p,
        nlos_bias_m: [0.2, 1.0],
        ..FaultConfig::default()
    });
    let (mut ranges, mut biased) = (0, 0);
    let mut check = |a: setloc_interval::Interval, b: setloc_interval::Interval, truth: f64| {
        ranges += 1;
        if a == b {
            assert!(b.contains(truth));
        } else {
            biased += 1;
            let bias = b.mid() - a.mid();
            assert!((0.2 - 1e-9..=1.0 + 1e-9).contains(&bias), "bias {bias}");
            assert!(!b.contains(truth) && b.inf() > truth);
        }
    };
    for (a, b) in clean.epochs.iter().zip(&faulty.epochs) {
        assert_eq!(a.tracking_failure, b.tracking_failure);
        for (k, (da, db)) in a.scenario.drones.iter().zip(&b.scenario.drones).enumerate() {
            assert_eq!(da.image, db.image);
            let bad = violated_bounds(&b.scenario, k).unwrap();
            for (n, (ra, rb)) in da.base_ranges.iter().zip(&db.base_ranges).enumerate() {
                let truth = dist(db.true_pose.unwrap().position(), b.scenario.station_pos(rb));
                check(ra.d, rb.d, truth);
                let base_bad = ra.d != rb.d;
                assert_eq!(base_bad, bad.contains(&Measurement::BaseRange(n)));
            }
        }
        assert_eq!(a.scenario.inter_dist.len(), b.scenario.inter_dist.len());
        for (ma, mb) in a.scenario.inter_dist.iter().zip(&b.scenario.inter_dist) {
            check(ma.d, mb.d, mb.truth.unwrap());
        }
    }
    assert_rate("NLOS ranges", biased, ranges, p);
}

#[test]
fn shifted_images_and_wrong_boxes_at_their_rates() {
    let clean = with(FaultConfig::default());
    let p = 0.1;
    let faulty = with(FaultConfig {
        shift_rate: p,
        wrong_box_rate: p,
        wrong_box_offset_m: [0.5, 2.0],
        ..FaultConfig::default()
    });
    let (mut seeing, mut shifted, mut drone_epochs, mut wrong) = (0, 0, 0, 0);
    for (a, b) in clean.epochs.iter().zip(&faulty.epochs) {
        assert_eq!(a.scenario.inter_dist, b.scenario.inter_dist);
        for (k, (da, db)) in a.scenario.drones.iter().zip(&b.scenario.drones).enumerate() {
            drone_epochs += 1;
            if let Some([dx, dy]) = b.broadcast_offset(k) {
                wrong += 1;
                let len = dx.hypot(dy);
                assert!((0.5 - 1e-12..=2.0 + 1e-12).contains(&len), "offset {len}");
            }
            if da.image.is_empty() {
                continue;
            }
            seeing += 1;
            let moved = da.image != db.image;
            shifted += usize::from(moved);
            let bad = violated_bounds(&b.scenario, k).unwrap();
            // every reported point of a shifted image misses its truth by 15 px or more
            assert_eq!(b.tracking_failure[k], moved && !db.image.is_empty());
            assert_eq!(
                bad.len(),
                if moved { db.image.len() } else { 0 },
                "t = {}, drone {k}",
                b.t
            );
        }
    }
    assert_rate("shifted images", shifted, seeing, p);
    assert_rate("wrong boxes", wrong, drone_epochs, p);
}

#[test]
fn faults_of_a_lower_rate_are_among_those_of_a_higher_one() {
    let at = |p: f64| {
        with(FaultConfig {
            wrong_association_rate: p,
            nlos_rate: p,
            wrong_box_rate: p,
            ..FaultConfig::default()
        })
    };
    let (lo, hi) = (at(0.05), at(0.2));
    let (mut n_lo, mut n_hi) = (0, 0);
    for (a, b) in lo.epochs.iter().zip(&hi.epochs) {
        for k in 0..a.scenario.drones.len() {
            let (ba, bb) = (
                violated_bounds(&a.scenario, k).unwrap(),
                violated_bounds(&b.scenario, k).unwrap(),
            );
            assert!(
                ba.iter().all(|m| bb.contains(m)),
                "t = {}: {ba:?} ⊄ {bb:?}",
                a.t
            );
            (n_lo, n_hi) = (n_lo + ba.len(), n_hi + bb.len());
            if let Some(o) = a.broadcast_offset(k) {
                assert_eq!(b.broadcast_offset(k), Some(o));
            }
        }
    }
    assert!(n_lo > 0 && n_hi > 2 * n_lo, "{n_lo} then {n_hi}");
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

/// Every flag against the truth recomputed from the poses and landmarks (not the `true`
/// fields the check reads): a measurement held contains it, one violated misses it. Margins
/// of 1e-6 px / 1e-9 m keep the recomputation's rounding out of the comparison.
#[test]
fn every_flag_agrees_with_the_truth_recomputed_from_the_poses() {
    let ds = simulate(&SimConfig {
        faults: FaultConfig {
            wrong_association_rate: 0.1,
            shift_rate: 0.05,
            nlos_rate: 0.1,
            nlos_bias_m: [0.0, 0.2], // some biased ranges still hold: the flag must say so
            wrong_box_rate: 0.1,
            ..FaultConfig::default()
        },
        ..base()
    })
    .unwrap();
    let c = &ds.config.camera;
    let cam = Camera::tilted_down(c.px, c.py, c.u0, c.v0, c.width, c.height, c.tilt_down_rad);
    let (mut held, mut violated) = (0, 0);
    let mut agree = |iv: setloc_interval::Interval, truth: f64, tol: f64, bad: bool| {
        if bad {
            violated += 1;
            assert!(truth < iv.inf() - tol || truth > iv.sup() + tol);
        } else {
            held += 1;
            assert!(iv.inf() <= truth + tol && truth - tol <= iv.sup());
        }
    };
    for e in &ds.epochs {
        let s = &e.scenario;
        for (k, d) in s.drones.iter().enumerate() {
            let p = d.true_pose.unwrap();
            let bad = violated_bounds(s, k).unwrap();
            let is_bad = |m| bad.contains(&m);
            agree(d.z, p.z, 0.0, is_bad(Measurement::Z));
            agree(d.prior.yaw, p.yaw, 0.0, is_bad(Measurement::Yaw));
            for (n, r) in d.base_ranges.iter().enumerate() {
                let base = dist(p.position(), s.station_pos(r));
                agree(r.d, base, 1e-9, is_bad(Measurement::BaseRange(n)));
            }
            for (n, o) in d.image.iter().enumerate() {
                let l = s.landmarks[o.landmark].pos.map(|i| i.mid());
                let (tu, tv) = cam.project(&p, l).unwrap();
                let b = is_bad(Measurement::Image(n));
                let out = |iv: setloc_interval::Interval, t: f64| t < iv.inf() || t > iv.sup();
                if b {
                    // u or v off: the pair is one violated measurement
                    assert!(out(o.u, tu) || out(o.v, tv));
                    agree(setloc_interval::Interval::EMPTY, 0.0, 0.0, true);
                } else {
                    agree(o.u, tu, 1e-6, false);
                    agree(o.v, tv, 1e-6, false);
                }
            }
            for (n, m) in s.inter_dist.iter().enumerate() {
                if m.i != d.id && m.j != d.id {
                    continue;
                }
                let other = s.drone(if m.i == d.id { m.j } else { m.i }).unwrap();
                let truth = dist(p.position(), other.true_pose.unwrap().position());
                agree(m.d, truth, 1e-9, is_bad(Measurement::InterDist(n)));
            }
        }
    }
    assert!(
        violated > 500 && held > 10 * violated,
        "{held} held, {violated} violated"
    );
}

#[test]
fn defaults_write_no_fault_field_and_faults_round_trip() {
    let text = simulate(&base()).unwrap().to_json().unwrap();
    assert!(!text.contains("\"faults\"") && !text.contains("wrong_boxes"));
    let faulty = with(FaultConfig {
        wrong_box_rate: 0.3,
        nlos_rate: 0.2,
        ..FaultConfig::default()
    });
    let text = faulty.to_json().unwrap();
    assert!(text.contains("\"faults\"") && text.contains("\"wrong_boxes\""));
    let back = Dataset::from_json_str(&text, "f.json").unwrap();
    assert_eq!(back, faulty);
}

fn invalid(r: Result<impl std::fmt::Debug, DataError>) -> (String, String) {
    match r {
        Err(DataError::Invalid { path, value, .. }) => (path, value),
        other => panic!("expected an Invalid error, got {other:?}"),
    }
}

#[test]
fn bad_fault_settings_are_errors_naming_the_field_and_value() {
    let check = |f: FaultConfig| {
        invalid(simulate(&SimConfig {
            faults: f,
            ..base()
        }))
    };
    let d = FaultConfig::default();
    for (f, path, value) in [
        (
            FaultConfig {
                nlos_rate: f64::NAN,
                ..d
            },
            "faults.nlos_rate",
            "NaN",
        ),
        (
            FaultConfig {
                shift_rate: -0.1,
                ..d
            },
            "faults.shift_rate",
            "-0.1",
        ),
        (
            FaultConfig {
                wrong_box_rate: 1.5,
                ..d
            },
            "faults.wrong_box_rate",
            "1.5",
        ),
        (
            FaultConfig {
                wrong_association_rate: f64::INFINITY,
                ..d
            },
            "faults.wrong_association_rate",
            "inf",
        ),
        (
            FaultConfig {
                nlos_bias_m: [1.0, 0.5],
                ..d
            },
            "faults.nlos_bias_m",
            "[1, 0.5]",
        ),
        (
            FaultConfig {
                wrong_box_offset_m: [-1.0, 0.5],
                ..d
            },
            "faults.wrong_box_offset_m",
            "[-1, 0.5]",
        ),
    ] {
        assert_eq!(check(f), (path.to_string(), value.to_string()));
    }
}

#[test]
fn bad_fault_data_in_files_are_errors_naming_the_field() {
    let dir = std::env::temp_dir().join(format!("setloc-faults-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    // a config file: partial, fields merged over the defaults, unknown ones refused
    let p = write("ok.json", r#"{"drones": 3, "faults": {"nlos_rate": 0.25}}"#);
    let cfg = read_sim_config(&p).unwrap();
    assert_eq!((cfg.drones, cfg.faults.nlos_rate), (3, 0.25));
    assert_eq!(cfg.faults.nlos_bias_m, FaultConfig::default().nlos_bias_m);
    for (text, path, value) in [
        (
            r#"{"faults": {"nlos_rat": 0.1}}"#,
            "faults.nlos_rat",
            "(a field)",
        ),
        (r#"{"faults": {"nlos_rate": 2}}"#, "faults.nlos_rate", "2"),
        (
            r#"{"faults": {"shift_rate": "x"}}"#,
            "faults.shift_rate",
            "\"x\"",
        ),
        (r#"{"faults": 0.1}"#, "faults", "0.1"),
    ] {
        let p = write("bad.json", text);
        let err = read_sim_config(&p).unwrap_err();
        assert!(err.to_string().contains(&p.display().to_string()), "{err}");
        assert_eq!(
            invalid(Err::<(), _>(err)),
            (path.into(), value.into()),
            "{text}"
        );
    }
    // a dataset's wrong boxes: a known drone, once, a finite offset
    let ds = with(FaultConfig {
        wrong_box_rate: 1.0,
        ..FaultConfig::default()
    });
    let text = ds.to_json().unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["epochs"][2]["wrong_boxes"][1]["drone"] = 99.into();
    let err = Dataset::from_json_str(&v.to_string(), "d.json").unwrap_err();
    assert_eq!(
        invalid(Err::<(), _>(err)),
        ("epochs[2].wrong_boxes[1].drone".into(), "99".into())
    );
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["epochs"][0]["wrong_boxes"][3]["drone"] = 1.into();
    let err = Dataset::from_json_str(&v.to_string(), "d.json").unwrap_err();
    assert_eq!(
        invalid(Err::<(), _>(err)).0,
        "epochs[0].wrong_boxes[3].drone"
    );
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["epochs"][0]["wrong_boxes"][0]["offset"][0] = 1e300.into();
    let err = Dataset::from_json_str(&v.to_string(), "d.json").unwrap_err();
    assert_eq!(
        invalid(Err::<(), _>(err)).0,
        "epochs[0].wrong_boxes[0].offset"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
