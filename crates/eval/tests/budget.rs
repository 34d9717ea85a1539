//! A drone whose paving runs out of its box budget does not stop the evaluation: its domain is
//! the stopped paving's enclosure (kept and unprocessed boxes), flagged in the record, the
//! tables and `epochs.csv`; the other drones are solved as with any budget.

use setloc_coop::CoopOptions;
use setloc_eval::{EvalOptions, FaultSummary, Table1, evaluate_epoch, report};
use setloc_model::csp::SolveOptions;
use setloc_model::{SimConfig, simulate};

fn options(max_boxes: usize) -> EvalOptions {
    EvalOptions {
        coop: CoopOptions {
            solve: SolveOptions {
                max_boxes,
                ..Default::default()
            },
            ..Default::default()
        },
        fleet_sizes: vec![4],
        snapshots: vec![0],
    }
}

#[test]
fn a_budget_stopped_drone_is_flagged_sound_and_alone() {
    // The default flight at t = 6 s: R1 is blind (5-10 s), so its own domain is the
    // base-distance arc, some 27 000 boxes processed at eps 0.01; the others need far fewer.
    let ds = simulate(&SimConfig {
        duration_s: 6.2,
        ..SimConfig::default()
    })
    .unwrap();
    let epoch = ds.epochs.iter().find(|e| e.t >= 6.0).unwrap();
    assert!(epoch.scenario.drones[0].image.is_empty(), "R1 blind");
    let full = evaluate_epoch(epoch, 0, &options(500_000)).unwrap();
    let cut = evaluate_epoch(epoch, 0, &options(3_000)).unwrap();
    assert!(full.records.iter().all(|r| !r.budget_stopped));
    let (r1, others) = cut.records.split_first().unwrap();
    assert!(r1.budget_stopped, "R1's arc needs more than 3000 boxes");
    assert_eq!(r1.own.contains_truth, Some(true));
    assert_eq!(r1.coop.contains_truth, Some(true));
    for (c, f) in others.iter().zip(&full.records[1..]) {
        assert!(!c.budget_stopped, "R{}", c.id);
        assert_eq!(c.own, f.own, "R{}: own solve unchanged", c.id);
        assert_eq!(c.coop.contains_truth, Some(true), "R{}", c.id);
    }
    // The stopped own paving encloses the full one: every full box's centre is inside it.
    let before = |ev: &setloc_eval::DatasetEval| ev.snapshots[0].drones[0].before.clone();
    let (coarse, fine) = (before(&cut), before(&full));
    assert!(coarse.len() < fine.len());
    for b in &fine {
        let c = [0, 1, 2].map(|d| (b[d][0] + b[d][1]) / 2.0);
        assert!(
            coarse
                .iter()
                .any(|k| (0..3).all(|d| k[d][0] <= c[d] && c[d] <= k[d][1])),
            "{c:?} of the full arc is outside the stopped one"
        );
    }
    // Flagged in both tables and in epochs.csv.
    let t1 = Table1::from_records(&cut.records);
    assert_eq!(t1.cell(4, 0).unwrap().budget_stopped, 1);
    assert!(
        report::table1_text(&t1, 1, &options(3_000).coop)
            .contains("1 drone-epochs with a paving stopped")
    );
    let t2 = FaultSummary::from_records(&cut.records);
    assert_eq!(t2.rows[0].budget_stopped, 1);
    let dir = std::env::temp_dir().join(format!("setloc-budget-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv =
        std::fs::read_to_string(report::write_epochs_csv(&dir, &cut.records).unwrap()).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "budget_stopped").unwrap();
    let flags: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(col).unwrap())
        .collect();
    assert_eq!(flags, ["true", "false", "false", "false"]);
    std::fs::remove_dir_all(&dir).ok();
}
