//! The ray form's enclosure (`RayEnclosure`: natural ∩ mean-value form of the ray's
//! right-hand sides over the measured z, roll, pitch and pixel) through the public API: a
//! one-landmark drone whose measurement intervals — z, roll, pitch, u, v — are drawn from every
//! width class (a point or a hair up to 10 rad, 2π and 6 exactly among them, huge, half-lines,
//! the whole line), each containing the truth (at an endpoint or inside). The ray-form CSP
//! (`DroneCsp::build` with `ProjectionForm::Ray`, both attitude models, every centred form)
//! contracted on the true pose's point box, on a small box around it and on the prior box must
//! keep the true pose. Where the ray form does not apply (a ray not bounded away from the
//! horizontal over the attitude box) the CSP falls back to the pixel form, which is then the
//! one tested; the test counts both.

use setloc_ctc::Contractor;
use setloc_interval::{Interval, IntervalBox};
use setloc_model::csp::{
    AttitudeModel, Combination, Contraction, CspForm, DroneCsp, ProjectionForm, Which,
};
use setloc_model::frames::{mat_t_vec, mat_vec};
use setloc_model::{Bounds, Camera, DroneMeas, ImageObs, Landmark, Pose, Prior, Scenario};
use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[(self.next() % xs.len() as u64) as usize]
    }
}

/// Width classes of a measurement interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Width {
    Point,
    Narrow,
    Unit,
    Wide,
    Huge,
    HalfLine,
    Entire,
}

const WIDTHS: [Width; 7] = [
    Width::Point,
    Width::Narrow,
    Width::Unit,
    Width::Wide,
    Width::Huge,
    Width::HalfLine,
    Width::Entire,
];

/// An interval of class `w` containing `truth` with at least `margin` on each finite side
/// (the truth at an endpoint when `margin` is 0, one draw in three).
fn around(rng: &mut Rng, truth: f64, w: Width, margin: f64) -> Interval {
    let width = match w {
        Width::Point => 0.0,
        Width::Narrow => 10f64.powf(rng.range(-9.0, -3.0)),
        Width::Unit => 10f64.powf(rng.range(-2.0, 0.0)),
        Width::Wide => {
            let any = 1.0 + 9.0 * rng.unit();
            rng.pick(&[
                any,
                6.0,
                6f64.next_down(),
                TAU,
                TAU.next_up(),
                TAU.next_down(),
                PI,
                10.0,
            ])
        }
        Width::Huge => 10f64.powf(rng.range(6.0, 300.0)),
        Width::HalfLine => {
            return if rng.next().is_multiple_of(2) {
                Interval::new(truth - margin, f64::INFINITY)
            } else {
                Interval::new(f64::NEG_INFINITY, truth + margin)
            };
        }
        Width::Entire => return Interval::ENTIRE,
    };
    let width = width.max(2.0 * margin);
    let t = match rng.next() % 3 {
        0 if margin == 0.0 => rng.pick(&[0.0, 1.0]),
        _ => rng.unit(),
    };
    let lo = (truth - width * t).min(truth - margin);
    let hi = (lo + width).max(truth + margin);
    Interval::new(lo, hi)
}

/// The measured attitude angles: mostly near level (where the ray form applies), also any
/// angle (the interval then holds it wherever it is).
fn angle(rng: &mut Rng) -> f64 {
    match rng.next() % 4 {
        0 => rng.range(-PI, PI),
        _ => rng.range(-0.4, 0.4),
    }
}

/// A one-landmark scenario for `pose`, the landmark in view at normalised `(xn, yn)` and depth
/// `depth`, with measurement intervals `z, roll, pitch, u, v` (the last two around the true
/// pixel).
fn scenario(rng: &mut Rng, pose: Pose, classes: &[Width; 5]) -> Scenario {
    let mut camera = Camera::tilted_down(
        560.0,
        560.0,
        320.0,
        180.0,
        640,
        360,
        rng.range(0.0, 45.0).to_radians(),
    );
    if rng.next().is_multiple_of(2) {
        camera.body_to_camera.trans = [rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), 0.05];
    }
    let (xn, yn, depth) = (
        rng.range(-0.5, 0.5),
        rng.range(-0.3, 0.3),
        rng.range(1.0, 6.0),
    );
    let c = [xn * depth, yn * depth, depth];
    let bc = mat_t_vec(&camera.body_to_camera.rot, c);
    let t = camera.body_to_camera.trans;
    let w = mat_vec(&pose.rot_wb(), [bc[0] + t[0], bc[1] + t[1], bc[2] + t[2]]);
    let l = [pose.x + w[0], pose.y + w[1], pose.z + w[2]];
    let (u, v) = camera.project(&pose, l).expect("in front by construction");
    // The f64 pixel is within ~1e-12 px of the real projection of the (exact) pose and
    // landmark: a margin of 1e-9 px keeps the real one inside.
    let px = 1e-9;
    let drone = DroneMeas {
        id: 1,
        true_pose: Some(pose),
        z: around(rng, pose.z, classes[0], 0.0),
        roll: around(rng, pose.roll, classes[1], 0.0),
        pitch: around(rng, pose.pitch, classes[2], 0.0),
        base_ranges: Vec::new(),
        image: vec![ImageObs {
            landmark_id: 0,
            landmark: 0,
            u: around(rng, u, classes[3].max(Width::Narrow), px),
            v: around(rng, v, classes[4].max(Width::Narrow), px),
            true_uv: Some((u, v)),
        }],
        prior: Prior {
            x: Interval::new(pose.x - rng.range(0.0, 5.0), pose.x + rng.range(0.0, 5.0)),
            y: Interval::new(pose.y - rng.range(0.0, 5.0), pose.y + rng.range(0.0, 5.0)),
            yaw: Interval::new(
                pose.yaw - rng.range(0.0, 3.5),
                pose.yaw + rng.range(0.0, 3.5),
            ),
        },
    };
    let ang = 0.1f64.to_radians();
    Scenario {
        camera,
        room: [
            Interval::new(-10.0, 10.0),
            Interval::new(-10.0, 10.0),
            Interval::new(0.0, 3.0),
        ],
        bounds: Bounds {
            pixel: 0.5,
            base_dist: 0.05,
            inter_dist: 0.05,
            z: 0.01,
            roll: ang,
            pitch: ang,
            yaw_prior: 0.2,
        },
        base_stations: Vec::new(),
        landmarks: vec![Landmark {
            id: 0,
            pos: l.map(Interval::point),
        }],
        drones: vec![drone],
        inter_dist: Vec::new(),
        seed: None,
        generator: Some("ray_enclosure test".into()),
    }
}

#[test]
fn the_true_pose_survives_the_ray_form_at_every_measurement_width() {
    let mut rng = Rng(0x0a1e_5e1f_0000_0001);
    let forms = [
        Contraction::Hc4,
        Contraction::Centred,
        Contraction::Joint(Combination::LeastSquares),
    ];
    let mut cases: BTreeMap<String, usize> = BTreeMap::new();
    let (mut ray, mut fallback, mut checks) = (0, 0, 0);
    for _ in 0..8000 {
        let pose = Pose {
            x: rng.range(-3.0, 3.0),
            y: rng.range(-3.0, 3.0),
            z: rng.range(0.5, 2.5),
            roll: angle(&mut rng),
            pitch: angle(&mut rng),
            yaw: rng.range(-3.1, 3.1),
        };
        // Half the drones with every interval of any class; half where the ray form can
        // apply (z and the pixel bounded, one attitude angle of any class up to 10 rad and
        // the other up to unit width).
        let classes: [Width; 5] = if rng.next().is_multiple_of(2) {
            std::array::from_fn(|_| rng.pick(&WIDTHS))
        } else {
            let bounded = [Width::Point, Width::Narrow, Width::Unit];
            let (a, b) = (rng.pick(&WIDTHS[..4]), rng.pick(&bounded));
            let (roll, pitch) = if rng.next().is_multiple_of(2) {
                (a, b)
            } else {
                (b, a)
            };
            [
                rng.pick(&bounded),
                roll,
                pitch,
                rng.pick(&WIDTHS[1..4]),
                rng.pick(&WIDTHS[1..4]),
            ]
        };
        let scn = scenario(&mut rng, pose, &classes);
        let drone = &scn.drones[0];
        let attitude = rng.pick(&[AttitudeModel::Constants, AttitudeModel::Shared]);
        // A joint step half the time with the linear programs (one draw each, as before).
        let (contraction, lp) = (rng.pick(&forms), rng.next().is_multiple_of(2));
        let contraction = match contraction {
            Contraction::Joint(_) if lp => Contraction::Joint(Combination::LinearPrograms),
            c => c,
        };
        let form = CspForm {
            attitude,
            projection: ProjectionForm::Ray,
            contraction,
        };
        let mut csp = DroneCsp::build(&scn, drone, Which::ImageAndBase, form, &[])
            .expect("one landmark seen: constraints");
        // With Constants, the ray form writes 2 constraints per image point, the pixel form 3.
        let is_ray = attitude == AttitudeModel::Constants && csp.n_constraints == 2;
        if attitude == AttitudeModel::Constants {
            if is_ray { ray += 1 } else { fallback += 1 }
        }
        let widest_att = classes[1].max(classes[2]);
        let key = format!(
            "roll/pitch widest {widest_att:?}{}",
            if is_ray { ", ray form" } else { "" }
        );
        *cases.entry(key).or_default() += 1;
        let truth: Vec<f64> = match attitude {
            AttitudeModel::Constants => vec![pose.x, pose.y, pose.yaw],
            AttitudeModel::Shared => {
                vec![pose.x, pose.y, pose.yaw, pose.z, pose.roll, pose.pitch]
            }
        };
        let point: Vec<Interval> = truth.iter().map(|&t| Interval::point(t)).collect();
        let small: Vec<Interval> = truth
            .iter()
            .map(|&t| Interval::new(t - 1e-3, t + 1e-3))
            .collect();
        for (name, start) in [
            ("point box", IntervalBox::new(&point)),
            ("small box", IntervalBox::new(&small)),
            ("prior box", csp.x0.clone()),
        ] {
            let mut b = start.clone();
            for _ in 0..2 {
                csp.ctc.contract(&mut b);
            }
            checks += 1;
            assert!(
                b.contains(&truth),
                "{name}: the true pose {pose:?} was removed ({form:?}, ray form {is_ray}): \
                 {start:?} -> {b:?}\nmeasurements z {:?} roll {:?} pitch {:?} u {:?} v {:?}",
                drone.z,
                drone.roll,
                drone.pitch,
                drone.image[0].u,
                drone.image[0].v
            );
        }
    }
    eprintln!(
        "ray enclosure: {} drones, {checks} contractions kept the truth; with constant \
         attitude, ray form {ray}, pixel fallback {fallback}; cases {cases:?}",
        cases.values().sum::<usize>()
    );
    assert!(ray > 200, "the ray form applied in only {ray} cases");
    for w in [Width::Unit, Width::Wide] {
        assert!(
            cases
                .keys()
                .any(|k| k.contains(&format!("{w:?}, ray form"))),
            "no ray-form case with a {w:?} attitude interval"
        );
    }
}
