//! The single-drone solve on Codac's `scenario.json`: the truth and all 318 verified feasible
//! points of `inner_points.json` must lie in the union of boxes, in both attitude models.

use setloc_model::DomainStatus;
use setloc_model::Scenario;
use setloc_model::csp::{AttitudeModel, ProjectionForm, SolveOptions, solve_drone};

mod common;

fn inner_points() -> Vec<[f64; 3]> {
    let text = std::fs::read_to_string(common::codac("inner_points.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["xyz_psi_points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let a = p.as_array().unwrap();
            [
                a[0].as_f64().unwrap(),
                a[1].as_f64().unwrap(),
                a[2].as_f64().unwrap(),
            ]
        })
        .collect()
}

fn check(attitude: AttitudeModel, projection: ProjectionForm, eps: f64) -> [f64; 3] {
    let scn = Scenario::from_path(common::codac("scenario.json")).unwrap();
    let drone = &scn.drones[0];
    let opts = SolveOptions {
        eps,
        yaw_eps: eps,
        attitude,
        projection,
        ..Default::default()
    };
    let dom = solve_drone(&scn, drone, &opts, &[]).unwrap();
    assert_eq!(dom.status, DomainStatus::Ok);
    let t = drone.true_pose.unwrap();
    let inside = |p: [f64; 3]| dom.boxes3().any(|b| (0..3).all(|i| b[i].contains(p[i])));
    assert!(inside([t.x, t.y, t.yaw]), "truth outside the domain");
    let pts = inner_points();
    assert_eq!(pts.len(), 318);
    let missed: Vec<_> = pts.iter().filter(|p| !inside(**p)).collect();
    assert!(
        missed.is_empty(),
        "{} of 318 feasible points missed, e.g. {:?}",
        missed.len(),
        missed.first()
    );
    let h = dom.hull3();
    [h[0].wid(), h[1].wid(), h[2].wid()]
}

#[test]
fn paper_model_contains_all_feasible_points() {
    let w = check(AttitudeModel::Constants, ProjectionForm::Ray, 0.01);
    // Codac fb_cf at eps 0.01: 0.0996 / 0.1059 / 0.0634 — we must be no wider.
    eprintln!("paper model hull widths at eps 0.01: {w:?}");
    assert!(w[0] <= 0.0996 && w[1] <= 0.1059 && w[2] <= 0.0634, "{w:?}");
}

#[test]
fn tight_model_contains_all_feasible_points() {
    let w = check(AttitudeModel::Shared, ProjectionForm::Ray, 0.01);
    eprintln!("tight model hull widths at eps 0.01: {w:?}");
    // The true set is at least 0.0205 / 0.0184 / 0.0115 wide.
    assert!(w[0] >= 0.0205 && w[1] >= 0.0184 && w[2] >= 0.0115, "{w:?}");
}

#[test]
fn pixel_form_contains_all_feasible_points() {
    for attitude in [AttitudeModel::Constants, AttitudeModel::Shared] {
        let w = check(attitude, ProjectionForm::Pixel, 0.01);
        eprintln!("{attitude:?}, pixel form: hull widths at eps 0.01: {w:?}");
        assert!(w[0] <= 0.0996 && w[1] <= 0.1059 && w[2] <= 0.0634, "{w:?}");
    }
}
