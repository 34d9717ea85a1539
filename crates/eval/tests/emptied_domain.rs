//! A domain the cooperation empties says `empty` everywhere: the record, `epochs.csv`, the
//! Table 1 count and the snapshot — not the status of the (non-empty) own solve.

use setloc_coop::CoopOptions;
use setloc_eval::{EvalOptions, Table1, evaluate_epoch, report};
use setloc_model::csp::SolveOptions;
use setloc_model::{DomainStatus, Epoch, Scenario};

/// Codac's four-drone scenario with the range between drones 0 and 1 set to 20 m, which no
/// two points of the 4 m × 4 m room are apart: each drone's own measurements hold, the
/// cooperation must empty both ends.
fn inconsistent_range() -> Epoch {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac/coop_scenario.json");
    let mut scn = Scenario::from_path(&p).unwrap();
    let m = scn
        .inter_dist
        .iter_mut()
        .find(|m| (m.i, m.j) == (0, 1))
        .expect("a 0-1 range");
    m.d = setloc_interval::Interval::new(19.95, 20.05);
    Epoch {
        t: 0.0,
        tracking_failure: vec![false; scn.drones.len()],
        wrong_boxes: Vec::new(),
        scenario: scn,
    }
}

#[test]
fn emptied_domains_say_empty_in_records_csv_and_table() {
    let epoch = inconsistent_range();
    let opts = EvalOptions {
        coop: CoopOptions {
            solve: SolveOptions {
                eps: 0.05,
                yaw_eps: 0.05,
                ..Default::default()
            },
            ..Default::default()
        },
        fleet_sizes: vec![1, 2],
        snapshots: vec![0],
    };
    let ev = evaluate_epoch(&epoch, 0, &opts).unwrap();
    assert_eq!(ev.records.len(), 1 + 2);
    // Alone, drone 0 is fine.
    let alone = &ev.records[0];
    assert_eq!((alone.fleet, alone.status), (1, DomainStatus::Ok));
    assert!(alone.coop.boxes > 0);
    // With drone 1, both own domains are non-empty and both final ones empty.
    for r in &ev.records[1..] {
        assert_eq!(r.fleet, 2);
        assert!(r.own.boxes > 0, "drone {}: own domain empty", r.id);
        assert_eq!(r.coop.boxes, 0, "drone {}: not emptied", r.id);
        assert_eq!(r.status, DomainStatus::Empty, "drone {}", r.id);
    }
    let snap = ev.snapshots.iter().find(|s| s.fleet == 2).unwrap();
    assert!(snap.drones.iter().all(|d| d.status == DomainStatus::Empty));
    assert!(snap.drones.iter().all(|d| d.after.is_empty()));

    let t1 = Table1::from_records(&ev.records);
    assert_eq!(t1.cell(1, 0).unwrap().empty, 0);
    assert_eq!(t1.cell(2, 0).unwrap().empty, 1);
    assert_eq!(t1.cell(2, 1).unwrap().empty, 1);
    let text = report::table1_text(&t1, 1, &opts.coop);
    assert!(text.contains("2 empty final domains"), "{text}");

    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("emptied_domain");
    std::fs::create_dir_all(&dir).unwrap();
    let csv =
        std::fs::read_to_string(report::write_epochs_csv(&dir, &ev.records).unwrap()).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (fleet, status, boxes) = (col("fleet"), col("status"), col("boxes"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3);
    for r in &rows {
        let expected = if r[fleet] == "1" { "ok" } else { "empty" };
        assert_eq!(r[status], expected, "{r:?}");
        assert_eq!(r[boxes] == "0", expected == "empty", "{r:?}");
    }
}
