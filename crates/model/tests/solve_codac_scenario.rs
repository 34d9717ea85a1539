//! The single-drone solve on Codac's `scenario.json`: the truth and the verified feasible
//! points of `inner_points.json` must lie in the union of boxes, in both attitude models and
//! both projection forms.

use setloc_model::DomainStatus;
use setloc_model::Scenario;
use setloc_model::csp::{AttitudeModel, ProjectionForm, SolveOptions, solve_drone};

mod common;

/// The verified feasible points of `key` in `inner_points.json`, each cut to its first `dims`
/// coordinates.
fn points(key: &str, dims: usize) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(common::codac("inner_points.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let a = p.as_array().unwrap();
            a[..dims].iter().map(|c| c.as_f64().unwrap()).collect()
        })
        .collect()
}

/// Solves drone 0 and checks the truth and the feasible points of its model: every one of the
/// 318 points in (x, y, ψ) for the paper model; for the tight model the 312 *joint* points, in
/// all six dimensions (x, y, ψ, z, φ, θ): the 6 *relaxed* points use one attitude per landmark,
/// which the physical (tight) set rightly excludes.
fn check(attitude: AttitudeModel, projection: Option<ProjectionForm>, eps: f64) -> [f64; 3] {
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
    let inside = |p: &[f64]| {
        dom.paving
            .iter()
            .any(|b| p.iter().enumerate().all(|(i, c)| b[i].contains(*c)))
    };
    let (pts, n) = match attitude {
        AttitudeModel::Constants => (points("xyz_psi_points", 3), 318),
        AttitudeModel::Shared => (points("joint_points", 6), 312),
    };
    let truth = [t.x, t.y, t.yaw, t.z, t.roll, t.pitch];
    assert!(inside(&truth[..pts[0].len()]), "truth outside the domain");
    assert_eq!(pts.len(), n);
    let missed: Vec<_> = pts.iter().filter(|p| !inside(p)).collect();
    assert!(
        missed.is_empty(),
        "{} of {n} feasible points missed, e.g. {:?}",
        missed.len(),
        missed.first()
    );
    let h = dom.hull3();
    [h[0].wid(), h[1].wid(), h[2].wid()]
}

#[test]
fn paper_model_contains_all_feasible_points() {
    let w = check(AttitudeModel::Constants, None, 0.01);
    // Codac fb_cf at eps 0.01: 0.0996 / 0.1059 / 0.0634 — we must be no wider.
    eprintln!("paper model hull widths at eps 0.01: {w:?}");
    assert!(w[0] <= 0.0996 && w[1] <= 0.1059 && w[2] <= 0.0634, "{w:?}");
}

#[test]
fn tight_model_contains_all_feasible_points() {
    let w = check(AttitudeModel::Shared, None, 0.01);
    eprintln!("tight model hull widths at eps 0.01: {w:?}");
    // The true set is at least 0.0205 / 0.0184 / 0.0115 wide (RESULTS.md); the goal is a hull
    // within 1.5× of that.
    let lower = [0.0205, 0.0184, 0.0115];
    for k in 0..3 {
        assert!(w[k] >= lower[k] && w[k] <= 1.5 * lower[k], "{w:?}");
    }
    let ray = check(AttitudeModel::Shared, Some(ProjectionForm::Ray), 0.01);
    eprintln!("tight model, ray form: {ray:?}");
    // The ray form in tight mode is looser than the pixel form, yet narrower than the paper
    // model's hull.
    let paper = check(AttitudeModel::Constants, None, 0.01);
    assert!(
        (0..3).all(|k| ray[k] >= lower[k] && ray[k] < paper[k]),
        "{ray:?} {paper:?}"
    );
}

#[test]
fn pixel_form_contains_all_feasible_points() {
    for attitude in [AttitudeModel::Constants, AttitudeModel::Shared] {
        let w = check(attitude, Some(ProjectionForm::Pixel), 0.01);
        eprintln!("{attitude:?}, pixel form: hull widths at eps 0.01: {w:?}");
        assert!(w[0] <= 0.0996 && w[1] <= 0.1059 && w[2] <= 0.0634, "{w:?}");
    }
}
