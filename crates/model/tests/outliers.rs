//! The q-relaxed solve (`SolveOptions::max_outliers`) on Codac's drone with injected outliers:
//! wrong associations (an image point reporting another landmark's pixel), shifted points, and
//! a non-line-of-sight base range. With at most q wrong measurements the truth is inside; q = 0
//! falls back to the base range instead of keeping a wrong domain; `auto` reports a q no larger
//! than the number of outliers injected.

mod common;

use proptest::prelude::*;
use setloc_interval::Interval;
use setloc_model::csp::{AttitudeModel, MaxOutliers, ProjectionForm, SolveOptions, solve_drone};
use setloc_model::{DomainStatus, Scenario};

fn scenario() -> Scenario {
    Scenario::from_path(common::codac("scenario.json")).unwrap()
}

fn truth_inside(scn: &Scenario, dom: &setloc_model::csp::DroneDomain) -> bool {
    let t = scn.drones[0].true_pose.unwrap();
    dom.paving
        .iter()
        .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw))
}

fn opts(q: MaxOutliers) -> SolveOptions {
    SolveOptions {
        max_outliers: q,
        ..Default::default()
    }
}

/// The must-show case: one wrong association in a single-drone scenario.
#[test]
fn one_wrong_association() {
    let mut scn = scenario();
    let img = &mut scn.drones[0].image;
    img[0].u = img[1].u;
    img[0].v = img[1].v;
    let d = scn.drones[0].clone();
    let strict = solve_drone(&scn, &d, &opts(MaxOutliers::Fixed(0)), &[]).unwrap();
    assert_eq!(
        strict.status,
        DomainStatus::BaseOnly,
        "q = 0 must not keep the image domain"
    );
    for q in [MaxOutliers::Fixed(1), MaxOutliers::Auto] {
        let dom = solve_drone(&scn, &d, &opts(q), &[]).unwrap();
        assert_eq!(dom.status, DomainStatus::Ok, "{q}");
        assert_eq!(dom.outliers, 1, "{q}");
        assert!(truth_inside(&scn, &dom), "{q}: truth outside");
        let h = dom.position_hull();
        assert!(
            h[0].wid() < 0.5 && h[1].wid() < 0.5,
            "{q}: position box {h:?}"
        );
    }
}

/// Without outliers, `auto` is the plain solve (q = 0, the same boxes).
#[test]
fn auto_without_outliers_is_the_plain_solve() {
    let scn = scenario();
    let d = scn.drones[0].clone();
    let plain = solve_drone(&scn, &d, &opts(MaxOutliers::Fixed(0)), &[]).unwrap();
    let auto = solve_drone(&scn, &d, &opts(MaxOutliers::Auto), &[]).unwrap();
    assert_eq!(auto.outliers, 0);
    assert_eq!(plain.paving.len(), auto.paving.len());
    assert_eq!(plain.paving.hull(), auto.paving.hull());
}

/// q at least the number of measurements: the domain is the prior box (nothing may be trusted).
#[test]
fn q_at_least_m_keeps_the_prior() {
    let scn = scenario();
    let d = scn.drones[0].clone();
    let m = d.image.len() + 1;
    let dom = solve_drone(
        &scn,
        &d,
        &SolveOptions {
            eps: 0.5,
            yaw_eps: 0.5,
            max_outliers: MaxOutliers::Fixed(m),
            ..Default::default()
        },
        &[],
    )
    .unwrap();
    let h = dom.paving.hull();
    assert_eq!([h[0], h[1], h[2]], [d.prior.x, d.prior.y, d.prior.yaw]);
}

/// How a measurement goes wrong.
#[derive(Clone, Copy, Debug)]
enum Fault {
    /// Image point `k` reports the pixel of point `(k + 1) mod n` (a wrong association).
    Swap,
    /// Image point `k` shifted by `(du, dv)` px.
    Shift(f64, f64),
    /// The base range biased upwards (non-line-of-sight), by metres.
    Nlos(f64),
}

fn fault() -> impl Strategy<Value = Fault> {
    prop_oneof![
        Just(Fault::Swap),
        (prop_oneof![15.0f64..60.0, -60.0f64..-15.0], -40.0f64..40.0)
            .prop_map(|(u, v)| Fault::Shift(u, v)),
        (0.3f64..2.0).prop_map(Fault::Nlos),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]

    /// k ≤ 2 outliers at random measurements, solved with q = k in every model and form: the
    /// truth is inside (status ok). `auto` gives the smallest q with a non-empty domain, that
    /// q's domain, so q ≤ k; the truth is promised only when q = k: with fewer, a wrong pose
    /// can explain the data by fewer outliers (found: a base range 0.3 m long with a point 24 px
    /// off), which no test of one epoch's data can tell from the truth.
    #[test]
    fn at_most_q_outliers_keep_the_truth(
        faults in prop::collection::vec((0usize..6, fault()), 1..=2),
        tight in any::<bool>(),
        pixel in any::<bool>(),
    ) {
        let mut scn = scenario();
        let n = scn.drones[0].image.len();
        let original = scn.drones[0].image.clone();
        let mut wrong = std::collections::BTreeSet::new();
        for &(k, f) in &faults {
            let d = &mut scn.drones[0];
            match f {
                Fault::Nlos(b) => {
                    for r in &mut d.base_ranges {
                        r.d += Interval::from(b);
                    }
                    wrong.insert(n);
                }
                Fault::Swap => {
                    let k = k % n;
                    d.image[k].u = original[(k + 1) % n].u;
                    d.image[k].v = original[(k + 1) % n].v;
                    wrong.insert(k);
                }
                Fault::Shift(du, dv) => {
                    let k = k % n;
                    d.image[k].u += Interval::from(du);
                    d.image[k].v += Interval::from(dv);
                    wrong.insert(k);
                }
            }
        }
        let k = wrong.len();
        let d = scn.drones[0].clone();
        let base = SolveOptions {
            eps: 0.03,
            yaw_eps: 0.03,
            attitude: if tight { AttitudeModel::Shared } else { AttitudeModel::Constants },
            projection: Some(if pixel { ProjectionForm::Pixel } else { ProjectionForm::Ray }),
            ..Default::default()
        };
        let solve = |q| solve_drone(&scn, &d, &SolveOptions { max_outliers: q, ..base.clone() }, &[]).unwrap();
        let fixed = solve(MaxOutliers::Fixed(k));
        prop_assert_eq!(fixed.status, DomainStatus::Ok, "q = {} with {:?}", k, faults);
        prop_assert!(truth_inside(&scn, &fixed), "q = {} with {:?}: truth outside", k, faults);
        let auto = solve(MaxOutliers::Auto);
        prop_assert_eq!(auto.status, DomainStatus::Ok, "auto with {:?}", faults);
        prop_assert!(auto.outliers <= k);
        let at = solve(MaxOutliers::Fixed(auto.outliers));
        prop_assert_eq!(at.paving.boxes(), auto.paving.boxes(), "auto is q = {}'s domain", auto.outliers);
        if auto.outliers > 0 {
            let below = solve(MaxOutliers::Fixed(auto.outliers - 1));
            // no image domain one below: the fallback (base_only), or empty with a wrong base range
            prop_assert_ne!(below.status, DomainStatus::Ok, "q = {} was not the smallest", auto.outliers);
        }
        if auto.outliers == k {
            prop_assert!(truth_inside(&scn, &auto), "auto with {:?}: truth outside", faults);
        }
    }
}
