//! The guarantee on random drones: random pose, landmarks in view, uniform noise within the
//! bounds — the truth must always lie in the domain (both attitude models, with and without
//! the image, pixel and ray forms, general camera mountings). Noise goes up to 1 − 10⁻⁹ of each
//! bound, a third of the draws exactly there (the truth 5·10⁻¹⁰ px from an edge): close enough to
//! catch rounding-level losses, far enough that the f64 rounding of the simulated "true" pixel
//! (≈1e-13 px) can never push the real one outside its interval.

use proptest::prelude::*;
use setloc_interval::Interval;
use setloc_model::csp::{AttitudeModel, ProjectionForm, SolveOptions, solve_drone};
use setloc_model::frames::{mat_t_vec, mat_vec};
use setloc_model::{
    BaseRange, BaseStation, Bounds, Camera, DomainStatus, DroneMeas, ImageObs, Landmark, Pose,
    Prior, Scenario,
};

const PX: f64 = 0.5;
const RANGE: f64 = 0.05;
/// How close to a bound the truth may be drawn, as a fraction of the half-width.
const EDGE: f64 = 1.0 - 1e-9;

fn noisy(truth: f64, half: f64, u: f64) -> Interval {
    // u ∈ [-1, 1]; the measurement is truth + (1 − 10⁻⁹)·u·half, its interval ± half around it.
    if half == f64::INFINITY {
        return Interval::ENTIRE;
    }
    Interval::centered(truth + EDGE * u * half, half)
}

/// The half-width of every measurement and prior interval of a random drone.
#[derive(Clone, Copy, Debug)]
struct Widths {
    pixel: f64,
    range: f64,
    z: f64,
    roll: f64,
    pitch: f64,
    yaw_prior: f64,
    /// Prior box on x and y: `[-xy_prior, xy_prior]` (the truth is within ±3 m).
    xy_prior: f64,
    /// Landmark position boxes (0: exact landmarks).
    landmark: f64,
}

impl Widths {
    /// The narrow, nominal widths of the paper's setting.
    fn nominal(lm_box: f64) -> Widths {
        let ang = 0.1f64.to_radians();
        Widths {
            pixel: PX,
            range: RANGE,
            z: 0.01,
            roll: ang,
            pitch: ang,
            yaw_prior: 10f64.to_radians(),
            xy_prior: 5.0,
            landmark: lm_box,
        }
    }
}

fn scenario(
    pose: Pose,
    cams: &[(f64, f64, f64)],
    noise: &[f64],
    base: [f64; 3],
    image: bool,
    widths: Widths,
    mount: Mount,
) -> Scenario {
    let lm_box = widths.landmark;
    let wd = widths;
    let mut camera = Camera::tilted_down(
        560.0,
        560.0,
        320.0,
        180.0,
        640,
        360,
        mount.tilt.to_radians(),
    );
    // A general mounting: the camera also turned about its optical axis, and off the body
    // origin (exercises the ray form's camera-centre offset).
    let (s, c) = mount.spin.sin_cos();
    let r = camera.body_to_camera.rot;
    camera.body_to_camera.rot = [
        std::array::from_fn(|m| c * r[0][m] - s * r[1][m]),
        std::array::from_fn(|m| s * r[0][m] + c * r[1][m]),
        r[2],
    ];
    camera.body_to_camera.trans = mount.trans;
    let r_wb = pose.rot_wb();
    let mut landmarks = Vec::new();
    let mut obs = Vec::new();
    for (k, &(xn, yn, zc)) in cams.iter().enumerate() {
        // A point at normalised image coordinates (xn, yn) and depth zc, back to the world.
        let c = [xn * zc, yn * zc, zc];
        let bc = mat_t_vec(&camera.body_to_camera.rot, c);
        let b: [f64; 3] = std::array::from_fn(|m| bc[m] + mount.trans[m]);
        let w = mat_vec(&r_wb, b);
        let l = [pose.x + w[0], pose.y + w[1], pose.z + w[2]];
        let (u, v) = camera.project(&pose, l).expect("in front");
        // Landmark boxes (uncertain positions) around the true point when lm_box > 0.
        landmarks.push(Landmark {
            id: k as i64,
            pos: l.map(|c| noisy(c, lm_box, noise[(k + 3) % 10])),
        });
        obs.push(ImageObs {
            landmark_id: k as i64,
            landmark: k,
            u: noisy(u, wd.pixel, noise[2 * k]),
            v: noisy(v, wd.pixel, noise[2 * k + 1]),
            true_uv: Some((u, v)),
        });
    }
    let d = ((pose.x - base[0]).powi(2) + (pose.y - base[1]).powi(2) + (pose.z - base[2]).powi(2))
        .sqrt();
    let xy = Interval::new(-wd.xy_prior, wd.xy_prior);
    let drone = DroneMeas {
        id: 1,
        true_pose: Some(pose),
        z: noisy(pose.z, wd.z, noise[10]),
        roll: noisy(pose.roll, wd.roll, noise[11]),
        pitch: noisy(pose.pitch, wd.pitch, noise[12]),
        base_ranges: vec![BaseRange {
            station_id: 0,
            station: 0,
            d: noisy(d, wd.range, noise[13]) & Interval::POSITIVE,
        }],
        image: if image { obs } else { Vec::new() },
        prior: Prior {
            x: xy,
            y: xy,
            yaw: noisy(pose.yaw, wd.yaw_prior, noise[14]),
        },
    };
    let finite = |h: f64| if h.is_finite() { h } else { f64::MAX };
    Scenario {
        camera,
        room: [
            Interval::new(-5.0, 5.0),
            Interval::new(-5.0, 5.0),
            Interval::new(0.0, 3.0),
        ],
        bounds: Bounds {
            pixel: finite(wd.pixel),
            base_dist: finite(wd.range),
            inter_dist: RANGE,
            z: finite(wd.z),
            roll: finite(wd.roll),
            pitch: finite(wd.pitch),
            yaw_prior: finite(wd.yaw_prior),
        },
        base_stations: vec![BaseStation { id: 0, pos: base }],
        landmarks,
        drones: vec![drone],
        inter_dist: Vec::new(),
        seed: None,
        generator: Some("random_drones test".into()),
    }
}

/// Camera mounting of a random drone.
#[derive(Clone, Copy, Debug)]
struct Mount {
    /// Downward tilt (degrees).
    tilt: f64,
    /// Turn about the optical axis (rad).
    spin: f64,
    /// Camera centre in the body frame (m).
    trans: [f64; 3],
}

fn mounts() -> impl Strategy<Value = Mount> {
    prop_oneof![
        Just(Mount {
            tilt: 20.0,
            spin: 0.0,
            trans: [0.0; 3]
        }),
        (
            0.0f64..45.0,
            -0.3f64..0.3,
            prop::array::uniform3(-0.1f64..0.1)
        )
            .prop_map(|(tilt, spin, trans)| Mount { tilt, spin, trans }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn truth_is_always_in_the_domain(
        (x, y, z) in (-3.0f64..3.0, -3.0f64..3.0, 0.5f64..2.5),
        (roll, pitch, yaw) in (-0.1f64..0.1, -0.1f64..0.1, -3.1f64..3.1),
        cams in prop::collection::vec((-0.5f64..0.5, -0.3f64..0.3, 1.5f64..5.0), 1..=5),
        noise in prop::collection::vec(prop_oneof![Just(-1.0), Just(1.0), -1.0f64..=1.0], 15),
        base in (-4.0f64..4.0, -4.0f64..4.0, 0.0f64..1.0),
        tight in any::<bool>(),
        image in prop::bool::weighted(0.85),
        lm_box in prop::sample::select(vec![0.0, 0.0, 0.02]),
        mount in mounts(),
        pixel_form in prop::bool::weighted(0.25),
    ) {
        let pose = Pose { x, y, z, roll, pitch, yaw };
        let scn = scenario(pose, &cams, &noise, [base.0, base.1, base.2], image, Widths::nominal(lm_box), mount);
        let attitude = if tight { AttitudeModel::Shared } else { AttitudeModel::Constants };
        let projection = if pixel_form { ProjectionForm::Pixel } else { ProjectionForm::Ray };
        let opts = SolveOptions {
            eps: 0.05,
            yaw_eps: 0.05,
            attitude,
            projection: Some(projection),
            ..Default::default()
        };
        let dom = solve_drone(&scn, &scn.drones[0], &opts, &[]).unwrap();
        let expected = if image { DomainStatus::Ok } else { DomainStatus::BaseOnly };
        prop_assert_eq!(dom.status, expected);
        let inside = dom.paving.iter().any(|b| {
            b[0].contains(x) && b[1].contains(y) && b[2].contains(yaw)
                && (!tight || (b[3].contains(z) && b[4].contains(roll) && b[5].contains(pitch)))
        });
        prop_assert!(inside, "truth {:?} outside {} boxes, hull {:?}", pose, dom.paving.len(), dom.paving.hull());
    }
}

/// Width classes of a half-width: an exact point (only for the pose's own numbers, which the
/// measurement can state exactly), a hair, narrow, nominal, wide, huge, unbounded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Class {
    Point,
    Hair,
    Narrow,
    Nominal,
    Wide,
    Huge,
    Unbounded,
}

const CLASSES: [Class; 7] = [
    Class::Point,
    Class::Hair,
    Class::Narrow,
    Class::Nominal,
    Class::Wide,
    Class::Huge,
    Class::Unbounded,
];

/// A half-width of class `c` for a quantity of nominal half-width `nominal`, `s ∈ [0, 1]`
/// choosing within the class. Angles (`angle`) are huge from π to 5 rad (a width of 2π to
/// 10 rad: beyond the whole circle), other quantities from 10³ to 10⁶ times nominal. Derived
/// quantities (`exact_ok` false: pixels, ranges, landmarks, whose "true" value is computed in
/// f64) never get an exact point, only a hair of 10⁻⁷.
fn half_width(c: Class, nominal: f64, s: f64, angle: bool, exact_ok: bool) -> f64 {
    match c {
        Class::Point if exact_ok => 0.0,
        Class::Point | Class::Hair => 1e-7,
        Class::Narrow => nominal * 10f64.powf(-3.0 + 3.0 * s),
        Class::Nominal => nominal * (0.5 + 1.5 * s),
        Class::Wide => nominal * 10f64.powf(1.0 + 2.0 * s),
        Class::Huge if angle => std::f64::consts::PI + s * (5.0 - std::f64::consts::PI),
        Class::Huge => nominal * 10f64.powf(3.0 + 3.0 * s),
        Class::Unbounded => f64::INFINITY,
    }
}

fn class() -> impl Strategy<Value = Class> {
    prop::sample::select(CLASSES.to_vec())
}

fn widths() -> impl Strategy<Value = ([Class; 8], [f64; 8])> {
    (
        prop::array::uniform8(class()),
        prop::array::uniform8(0.0f64..=1.0),
    )
}

/// What the wide-width property saw: cases drawn, solves that made a claim (the others hit the
/// box budget, which claims nothing), and per measurement the classes that made claims.
#[derive(Default)]
struct Coverage {
    cases: usize,
    claims: usize,
    budget: usize,
    claimed: std::collections::BTreeMap<&'static str, std::collections::BTreeSet<Class>>,
    widest_attitude: f64,
}

/// The guarantee at any width: every measurement and prior interval drawn from a point to the
/// whole circle and beyond (attitudes of width 2π–10 rad, unbounded intervals), in both
/// projection forms and both attitude models. A solve either hits its box budget (an error,
/// no claim) or its domain holds the truth. `SETLOC_WIDE_CASES` sets the number of cases
/// (default 1500).
#[test]
fn truth_is_in_the_domain_at_any_width() {
    let mut runner = setloc_testkit::seeded_runner(1500);
    let seen = std::cell::RefCell::new(Coverage::default());
    let strategy = (
        (
            (-3.0f64..3.0, -3.0f64..3.0, 0.5f64..2.5),
            (-0.1f64..0.1, -0.1f64..0.1, -3.1f64..3.1),
            prop::collection::vec((-0.5f64..0.5, -0.3f64..0.3, 1.5f64..5.0), 1..=4),
            prop::collection::vec(prop_oneof![Just(-1.0), Just(1.0), -1.0f64..=1.0], 15),
            (-4.0f64..4.0, -4.0f64..4.0, 0.0f64..1.0),
        ),
        (
            widths(),
            any::<bool>(),
            prop::bool::weighted(0.85),
            mounts(),
            any::<bool>(),
            prop::sample::select(vec![0.05, 0.3, 1.0]),
        ),
    );
    runner
        .run(&strategy, |(geo, form)| {
            let ((x, y, z), (roll, pitch, yaw), cams, noise, base) = geo;
            let ((classes, s), tight, image, mount, pixel_form, eps) = form;
            let nominal = Widths::nominal(0.02);
            let w = Widths {
                pixel: half_width(classes[0], nominal.pixel, s[0], false, false),
                range: half_width(classes[1], nominal.range, s[1], false, false),
                z: half_width(classes[2], nominal.z, s[2], false, true),
                roll: half_width(classes[3], nominal.roll, s[3], true, true),
                pitch: half_width(classes[4], nominal.pitch, s[4], true, true),
                yaw_prior: half_width(classes[5], nominal.yaw_prior, s[5], true, true),
                // The truth lies within ±3 m: the prior is at least that wide.
                xy_prior: 3.0 + half_width(classes[6], 2.0, s[6], false, true),
                landmark: half_width(classes[7], nominal.landmark, s[7], false, false),
            };
            let pose = Pose {
                x,
                y,
                z,
                roll,
                pitch,
                yaw,
            };
            let scn = scenario(
                pose,
                &cams,
                &noise,
                [base.0, base.1, base.2],
                image,
                w,
                mount,
            );
            let attitude = if tight {
                AttitudeModel::Shared
            } else {
                AttitudeModel::Constants
            };
            let projection = if pixel_form {
                ProjectionForm::Pixel
            } else {
                ProjectionForm::Ray
            };
            let opts = SolveOptions {
                eps,
                yaw_eps: eps,
                attitude,
                projection: Some(projection),
                max_boxes: 3000,
                ..Default::default()
            };
            let mut seen = seen.borrow_mut();
            seen.cases += 1;
            let Ok(dom) = solve_drone(&scn, &scn.drones[0], &opts, &[]) else {
                seen.budget += 1;
                return Ok(());
            };
            let inside = dom.paving.iter().any(|b| {
                b[0].contains(x)
                    && b[1].contains(y)
                    && b[2].contains(yaw)
                    && (!tight || (b[3].contains(z) && b[4].contains(roll) && b[5].contains(pitch)))
            });
            prop_assert!(
                inside,
                "truth {:?} outside {} boxes (status {:?}), hull {:?}, widths {:?}, {:?}, {:?}",
                pose,
                dom.paving.len(),
                dom.status,
                dom.paving.hull(),
                w,
                attitude,
                projection
            );
            seen.claims += 1;
            let names = [
                "pixel",
                "range",
                "z",
                "roll",
                "pitch",
                "yaw_prior",
                "xy_prior",
                "landmark",
            ];
            let exact_ok = [false, false, true, true, true, true, true, false];
            for ((name, c), exact) in names.iter().zip(classes).zip(exact_ok) {
                // Derived quantities never get an exact point: count what was drawn.
                let c = if c == Class::Point && !exact {
                    Class::Hair
                } else {
                    c
                };
                seen.claimed.entry(name).or_default().insert(c);
            }
            for h in [w.roll, w.pitch] {
                if h.is_finite() {
                    seen.widest_attitude = seen.widest_attitude.max(2.0 * h);
                }
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    let seen = seen.into_inner();
    eprintln!(
        "any-width drones: {} cases, {} claims (truth inside every one), {} hit the box budget; \
         widest finite attitude interval with a claim: {:.2} rad",
        seen.cases, seen.claims, seen.budget, seen.widest_attitude
    );
    for (name, classes) in &seen.claimed {
        eprintln!("  {name:>9}: claims at widths {classes:?}");
    }
    // The property means something only if most draws make a claim, at every width class of
    // the attitude (the bug this test was written for lost the truth at roll widths ≥ 6).
    assert!(
        seen.claims * 2 >= seen.cases,
        "too few claims: {}/{}",
        seen.claims,
        seen.cases
    );
    for name in ["roll", "pitch"] {
        assert_eq!(
            seen.claimed[name].len(),
            CLASSES.len(),
            "{name}: claims only at {:?}",
            seen.claimed[name]
        );
    }
}
