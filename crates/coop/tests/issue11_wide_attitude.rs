//! The three cases of issue 11 §1, exactly as reported: an attitude interval wider than the
//! whole circle (still holding the truth) must keep the truth inside every domain, in both
//! projection forms, with and without cooperation. Before the fix (wide constants merged by
//! value in the tape) the first lost the truth with status ok and the third exited 1 with three
//! drones empty.

use setloc_coop::*;
use setloc_interval::Interval;
use setloc_model::csp::{ProjectionForm, SolveOptions};
use setloc_model::{DomainStatus, Scenario};
use std::sync::Arc;

fn codac(name: &str) -> Scenario {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac")
        .join(name);
    Scenario::from_path(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn check(scn: Scenario, what: &str) {
    let scn = Arc::new(scn);
    for projection in [ProjectionForm::Ray, ProjectionForm::Pixel] {
        for cooperate in [false, true] {
            let opts = CoopOptions {
                solve: SolveOptions {
                    eps: 0.05,
                    yaw_eps: 0.05,
                    projection: Some(projection),
                    ..Default::default()
                },
                cooperate,
                ..Default::default()
            };
            let r = solve_epoch(&scn, &opts).unwrap();
            for (k, e) in r.drones.iter().enumerate() {
                let t = scn.drones[k].true_pose.unwrap();
                assert_ne!(
                    e.domain.status,
                    DomainStatus::Empty,
                    "{what}, {projection:?}: drone {k} empty"
                );
                assert!(
                    e.domain
                        .boxes3()
                        .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw)),
                    "{what}, {projection:?}, cooperate {cooperate}: drone {k} lost the truth"
                );
            }
        }
    }
}

#[test]
fn roll_of_width_six_on_the_single_drone() {
    let mut scn = codac("scenario.json");
    scn.drones[0].roll = Interval::new(-3.0, 3.0);
    check(scn, "scenario.json, roll ±3");
}

#[test]
fn pitch_of_width_six_point_four_on_drone_one_of_four() {
    let mut scn = codac("coop_scenario.json");
    scn.drones[1].pitch = Interval::new(-3.2, 3.2);
    check(scn, "coop_scenario.json, drone 1 pitch ±3.2");
}

#[test]
fn roll_of_width_six_on_drone_zero_of_four() {
    let mut scn = codac("coop_scenario.json");
    scn.drones[0].roll = Interval::new(-3.0, 3.0);
    check(scn, "coop_scenario.json, drone 0 roll ±3");
}
