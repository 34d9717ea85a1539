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
    Bounds, Camera, DomainStatus, DroneMeas, ImageObs, Landmark, Pose, Prior, Scenario,
};

const PX: f64 = 0.5;
const RANGE: f64 = 0.05;
/// How close to a bound the truth may be drawn, as a fraction of the half-width.
const EDGE: f64 = 1.0 - 1e-9;

fn noisy(truth: f64, half: f64, u: f64) -> Interval {
    // u ∈ [-1, 1]; the measurement is truth + (1 − 10⁻⁹)·u·half, its interval ± half around it.
    Interval::centered(truth + EDGE * u * half, half)
}

fn scenario(
    pose: Pose,
    cams: &[(f64, f64, f64)],
    noise: &[f64],
    base: [f64; 3],
    image: bool,
    lm_box: f64,
    mount: Mount,
) -> Scenario {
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
            pos: l.map(|c| Interval::centered(c + EDGE * lm_box * noise[(k + 3) % 10], lm_box)),
        });
        obs.push(ImageObs {
            landmark_id: k as i64,
            landmark: k,
            u: noisy(u, PX, noise[2 * k]),
            v: noisy(v, PX, noise[2 * k + 1]),
            true_uv: Some((u, v)),
        });
    }
    let d = ((pose.x - base[0]).powi(2) + (pose.y - base[1]).powi(2) + (pose.z - base[2]).powi(2))
        .sqrt();
    let ang = 0.1f64.to_radians();
    let drone = DroneMeas {
        id: 1,
        true_pose: Some(pose),
        z: noisy(pose.z, 0.01, noise[10]),
        roll: noisy(pose.roll, ang, noise[11]),
        pitch: noisy(pose.pitch, ang, noise[12]),
        base_dist: Some(noisy(d, RANGE, noise[13]) & Interval::POSITIVE),
        image: if image { obs } else { Vec::new() },
        prior: Prior {
            x: Interval::new(-5.0, 5.0),
            y: Interval::new(-5.0, 5.0),
            yaw: noisy(pose.yaw, 10f64.to_radians(), noise[14]),
        },
    };
    Scenario {
        camera,
        room: [
            Interval::new(-5.0, 5.0),
            Interval::new(-5.0, 5.0),
            Interval::new(0.0, 3.0),
        ],
        bounds: Bounds {
            pixel: PX,
            base_dist: RANGE,
            inter_dist: RANGE,
            z: 0.01,
            roll: ang,
            pitch: ang,
            yaw_prior: 10f64.to_radians(),
        },
        base_station: base,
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
        let scn = scenario(pose, &cams, &noise, [base.0, base.1, base.2], image, lm_box, mount);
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
