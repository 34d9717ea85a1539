//! The fault columns of `epochs.csv` (`own_bounds_hold`, `n_bad_meas`, `n_bad_ranges`,
//! `n_faulty_neighbours`, `sent_wrong_box`) against the dataset's truth, checked here
//! measurement by measurement without the model's `bounds_check`; Table 2 (`faults.csv`)
//! against the rows of `epochs.csv`.

use setloc_coop::CoopOptions;
use setloc_eval::{EvalOptions, FaultSummary, evaluate_dataset, report};
use setloc_model::csp::SolveOptions;
use setloc_model::{Dataset, Epoch, FaultConfig, Scenario, SimConfig, simulate};
use std::collections::HashMap;

fn faulty_dataset() -> Dataset {
    simulate(&SimConfig {
        drones: 4,
        duration_s: 3.0,
        seed: 5,
        faults: FaultConfig {
            wrong_association_rate: 0.1,
            shift_rate: 0.05,
            nlos_rate: 0.1,
            wrong_box_rate: 0.1,
            ..FaultConfig::default()
        },
        ..SimConfig::default()
    })
    .unwrap()
}

/// The number of drone `k`'s own measurements (those of its own solve) outside their bounds.
fn bad_own(s: &Scenario, k: usize) -> usize {
    let d = &s.drones[k];
    let p = d.true_pose.unwrap();
    let mut bad = [
        d.z.contains(p.z),
        d.roll.contains(p.roll),
        d.pitch.contains(p.pitch),
        d.prior.x.contains(p.x),
        d.prior.y.contains(p.y),
        d.prior.yaw.contains(p.yaw),
    ]
    .iter()
    .filter(|&&held| !held)
    .count();
    let q = p.position();
    for r in &d.base_ranges {
        let base = (0..3)
            .map(|a| (q[a] - s.station_pos(r)[a]).powi(2))
            .sum::<f64>()
            .sqrt();
        bad += usize::from(!r.d.contains(base));
    }
    for o in &d.image {
        let (tu, tv) = o.true_uv.unwrap();
        bad += usize::from(!(o.u.contains(tu) && o.v.contains(tv)));
    }
    bad
}

/// Drone `k`'s bad ranges and faulty neighbours when the first `fleet` drones cooperate (a
/// drone beyond the fleet is no neighbour): a neighbour is faulty for it if their range is
/// bad, its own measurements are not all within their bounds, or it sends a wrong box.
fn neighbours(e: &Epoch, k: usize, fleet: usize) -> (usize, usize) {
    let s = &e.scenario;
    let id = s.drones[k].id;
    let (mut bad, mut faulty) = (0, Vec::new());
    for m in &s.inter_dist {
        let other = match (m.i == id, m.j == id) {
            (true, _) => m.j,
            (_, true) => m.i,
            _ => continue,
        };
        let Some(j) = s.drones[..fleet].iter().position(|d| d.id == other) else {
            continue;
        };
        let range_bad = !m.d.contains(m.truth.unwrap());
        bad += usize::from(range_bad);
        let wrong_box = e.wrong_boxes.iter().any(|w| w.drone == other);
        if (range_bad || bad_own(s, j) > 0 || wrong_box) && !faulty.contains(&j) {
            faulty.push(j);
        }
    }
    (bad, faulty.len())
}

#[test]
fn fault_columns_match_the_truth_and_table_2_matches_the_rows() {
    let ds = faulty_dataset();
    let coop = CoopOptions {
        solve: SolveOptions {
            eps: 0.1,
            yaw_eps: 0.1,
            ..Default::default()
        },
        ..Default::default()
    };
    let opts = EvalOptions {
        coop: coop.clone(),
        fleet_sizes: vec![1, 4],
        snapshots: vec![],
    };
    let ev = evaluate_dataset(&ds, &opts, &|| ()).unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fault_columns");
    std::fs::create_dir_all(&dir).unwrap();
    let csv =
        std::fs::read_to_string(report::write_epochs_csv(&dir, &ev.records).unwrap()).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (fleet, epoch, drone) = (col("fleet"), col("epoch"), col("drone"));
    let (holds, n_bad, wrong) = (
        col("own_bounds_hold"),
        col("n_bad_meas"),
        col("sent_wrong_box"),
    );
    let (n_ranges, n_nbrs) = (col("n_bad_ranges"), col("n_faulty_neighbours"));
    let contains = col("contains_truth");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), ds.epochs.len() * 5);
    // per fleet: (healthy, healthy contained, faulty, faulty contained, wrong boxes)
    let mut counts: HashMap<usize, [usize; 7]> = HashMap::new();
    let (mut faulty_rows, mut faulty_nbrs) = (0, 0);
    for r in &rows {
        let k: usize = r[fleet].parse().unwrap();
        let e = &ds.epochs[r[epoch].parse::<usize>().unwrap()];
        let id: u32 = r[drone].parse().unwrap();
        let i = e.scenario.drones.iter().position(|d| d.id == id).unwrap();
        let bad = bad_own(&e.scenario, i);
        assert_eq!(
            r[n_bad],
            bad.to_string(),
            "fleet {k}, t = {}, drone {id}",
            e.t
        );
        assert_eq!(r[holds], (bad == 0).to_string());
        let sent = e.wrong_boxes.iter().any(|w| w.drone == id);
        assert_eq!(r[wrong], sent.to_string());
        let (bad_ranges, faulty) = neighbours(e, i, k);
        assert_eq!(r[n_ranges], bad_ranges.to_string());
        assert_eq!(r[n_nbrs], faulty.to_string());
        faulty_nbrs += usize::from(faulty > 0 && bad_ranges > 0);
        faulty_rows += usize::from(bad > 0);
        let c = counts.entry(k).or_default();
        let inside = usize::from(r[contains] == "true");
        if bad == 0 {
            c[0] += 1;
            c[1] += inside;
            if bad_ranges == 0 {
                c[5] += 1;
                c[6] += inside;
            }
        } else {
            c[2] += 1;
            c[3] += inside;
        }
        c[4] += usize::from(sent);
    }
    assert!(
        faulty_rows > 10 && faulty_nbrs > 10,
        "{faulty_rows} faulty, {faulty_nbrs} with bad ranges"
    );
    let t2 = FaultSummary::from_records(&ev.records);
    for r in &t2.rows {
        let c = counts[&r.fleet];
        assert_eq!(
            [
                r.healthy,
                r.healthy_contained,
                r.faulty,
                r.faulty_contained,
                r.sent_wrong_box,
                r.healthy_ranges,
                r.healthy_ranges_contained
            ],
            c,
            "fleet {}",
            r.fleet
        );
    }
    let files = report::write_faults(&dir, &t2, ds.epochs.len(), &coop).unwrap();
    let faults_csv = std::fs::read_to_string(&files[0]).unwrap();
    assert_eq!(faults_csv.lines().count(), 1 + 2);
    let text = report::faults_text(&t2, ds.epochs.len());
    assert!(text.starts_with("Table 2: fault summary"), "{text}");
    assert!(text.contains("h+ranges: truth inside"), "{text}");
    // Not vacuous: some healthy drone-epochs have a bad range of their own, some none.
    assert!(
        t2.rows
            .iter()
            .any(|r| r.healthy_ranges > 0 && r.healthy_ranges < r.healthy),
        "{:?}",
        t2.rows
    );
}

/// With one wrong neighbour tolerated, the detection columns of `epochs.csv` split the
/// suspicions into true and false alarms (beside the unclear neighbours), and Table 2 sums them.
#[test]
fn detection_columns_split_the_suspicions_and_table_2_sums_them() {
    let ds = faulty_dataset();
    let coop = CoopOptions {
        solve: SolveOptions {
            eps: 0.1,
            yaw_eps: 0.1,
            ..Default::default()
        },
        max_faulty_neighbours: setloc_coop::FaultyNeighbours::Fixed(1),
        ..Default::default()
    };
    let opts = EvalOptions {
        coop,
        fleet_sizes: vec![4],
        snapshots: vec![],
    };
    let ev = evaluate_dataset(&ds, &opts, &|| ()).unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("detection_columns");
    std::fs::create_dir_all(&dir).unwrap();
    let csv =
        std::fs::read_to_string(report::write_epochs_csv(&dir, &ev.records).unwrap()).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let num = |r: &[&str], c: &str| r[col(c)].parse::<usize>().unwrap();
    let mut sums = [0usize; 4]; // suspected, true, false, missed
    for l in lines {
        let r: Vec<&str> = l.split(',').collect();
        let (s, t, f) = (
            num(&r, "n_suspected"),
            num(&r, "n_true_alarms"),
            num(&r, "n_false_alarms"),
        );
        // the rest of the suspicions are of neighbours whose boxes cannot be judged
        assert!(t + f <= s && s <= t + f + num(&r, "n_unclear"), "{l}");
        for (sum, v) in sums.iter_mut().zip([s, t, f, num(&r, "n_missed_alarms")]) {
            *sum += v;
        }
    }
    assert!(sums[1] > 0, "no true alarm in a faulty flight: {sums:?}");
    let row = FaultSummary::from_records(&ev.records).rows[0].clone();
    assert_eq!(
        [row.true_alarms, row.false_alarms, row.missed_alarms],
        [sums[1], sums[2], sums[3]]
    );
}
