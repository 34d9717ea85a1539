//! [`LandmarkObs`]: one landmark seen in the image — projection and front constraints, in the
//! pixel form or the (default, equivalent) ray form.

use super::pose_exprs::sparse_dot;
use super::{AttitudeModel, PoseExprs};
use crate::{Camera, DroneMeas, ImageObs, Landmark};
use setloc_ctc::Expr;
use setloc_ctc::internal::Tape;
use setloc_interval::Interval;
use std::sync::{Arc, Mutex};

/// How [`LandmarkObs`] writes the pinhole constraints of one image point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum ProjectionForm {
    /// The camera coordinates `(Xc, Yc, Zc)` of the landmark as expressions of the pose, and
    /// `Xc/Zc ∈ ([u] − u0)/px`, `Yc/Zc ∈ ([v] − v0)/py`, `Zc ≥ 0` (Codac's model).
    Pixel,
    /// The same constraints solved for the ray (see [`LandmarkObs`]): in the yaw frame, the
    /// horizontal offset to the landmark has a known direction and extent. Fewer operations per
    /// contraction, and roll, pitch and z are shared by the u and v constraints of a landmark.
    /// Falls back to [`ProjectionForm::Pixel`] for a ray that is nearly horizontal or vertical.
    #[default]
    Ray,
}

/// The constraints of one image point.
///
/// **Pixel form.** With camera coordinates `(Xc, Yc, Zc)`: `Xc / Zc ∈ ([u] − u0) / px`,
/// `Yc / Zc ∈ ([v] − v0) / py` (the pinhole model `u = px·Xc/Zc + u0` solved for the
/// normalised coordinate, so no constant is re-added at every contraction) and the front
/// constraint `Zc ∈ [0, +∞)`.
///
/// **Ray form.** The landmark `L` is seen at normalised pixel `n = (xn, yn, 1)` with `Zc = t ≥ 0`
/// exactly when `c = t·n`, i.e. in body coordinates `b = t·Rᵀn + T` (mounting `c = R(b − T)`),
/// and in the *yaw frame* `e = Rz(ψ)ᵀ(L − p)`:
/// `e = t·q + h` with `q = Ry(θ)Rx(φ)Rᵀn`, `h = Ry(θ)Rx(φ)T`. The vertical component gives the
/// depth, `t = (Lz − z − h₃)/q₃`, so the horizontal offset obeys, along the dominant axis `a` of
/// `q` and the other axis `o`:
///
/// * `e_a − h_a = t·q_a` (extent; `t ≥ 0` is the front constraint),
/// * `(e_o − h_o)/(e_a − h_a) = q_o/q_a` (direction).
///
/// Only `e₁ = cψ·dx + sψ·dy`, `e₂ = cψ·dy − sψ·dx` (`d = L − p`) involve the unknowns
/// (x, y, ψ); with [`AttitudeModel::Constants`] the right-hand sides depend on measurements
/// only and are enclosed once per solve ([`Tape::enclose`]: natural ∩ mean-value form over
/// `(z, φ, θ, xn, yn, Lz)`, where dependency is second-order). Every pose satisfying the pixel
/// form satisfies the ray form and conversely (u and v of one landmark now share one attitude,
/// which the physical pose does), so the set is the same or tighter, never smaller than the
/// truth. With [`AttitudeModel::Shared`] both sides stay expressions of the box.
pub struct LandmarkObs;

/// The ray of one observation as expressions: `q` (direction in the yaw frame), `h` (camera
/// centre offset in the yaw frame, `None` for a camera at the body origin), depth `t`.
struct RayExprs {
    q: [Expr; 3],
    h: Option<[Expr; 3]>,
    t: Expr,
}

/// `Ry(θ)·Rx(φ)·b`: a body vector in the yaw frame, from the cosines and sines of roll, pitch.
fn tilt(cr: &Expr, sr: &Expr, cp: &Expr, sp: &Expr, b: &[Expr; 3]) -> [Expr; 3] {
    let g2 = cr * &b[1] - sr * &b[2];
    let g3 = sr * &b[1] + cr * &b[2];
    [cp * &b[0] + sp * &g3, g2, cp * &g3 - sp * &b[0]]
}

/// A bound `η ≥ ‖R⁻¹ − Rᵀ‖∞` for a stored rotation `R` (entries rounded to f64, so `RᵀR` is the
/// identity only to ~1e-16), or `None` if `R` is not a rotation to within 1e-9 (then only the
/// pixel form applies). With `E = RᵀR − I`, `R⁻¹ = (I + E)⁻¹Rᵀ` and
/// `‖R⁻¹ − Rᵀ‖∞ ≤ ‖E‖∞/(1 − ‖E‖∞)·‖Rᵀ‖∞`; `‖E‖∞ ≤ 3·max|Eᵢⱼ|`, each `Eᵢⱼ` computed in f64
/// with an error below 2⁻⁴⁸ for entries of magnitude ≤ 1 (three products and three sums).
fn inverse_slack(rot: &[[f64; 3]; 3]) -> Option<f64> {
    if rot.iter().flatten().any(|r| r.is_nan() || r.abs() > 1.0) {
        return None;
    }
    let mut defect = 0.0f64;
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| rot[k][i] * rot[k][j]).sum();
            let e = dot - if i == j { 1.0 } else { 0.0 };
            defect = defect.max(e.abs());
        }
    }
    let e_inf = 3.0 * (defect + 2f64.powi(-48));
    if e_inf > 1e-9 {
        return None;
    }
    // ‖Rᵀ‖∞ ≤ 3; the factor 1.01 covers the rounding of this bound itself.
    Some(1.01 * e_inf / (1.0 - e_inf) * 3.0)
}

impl RayExprs {
    fn new(
        camera: &Camera,
        att: [&Expr; 5], // cos roll, sin roll, cos pitch, sin pitch, z
        xn: &Expr,
        yn: &Expr,
        lz: &Expr,
    ) -> RayExprs {
        let [cr, sr, cp, sp, z] = att;
        let rot = camera.body_to_camera.rot;
        let n = [xn.clone(), yn.clone(), Expr::constant(1.0)];
        // R⁻¹n as Rᵀn (column m of the mounting rotation against n) plus the orthogonality
        // defect of the stored f64 rotation, ‖(R⁻¹ − Rᵀ)n‖∞ ≤ η·(|xn| + |yn| + 1): the pixel
        // form uses R itself, so the ray form must not assume more than R gives.
        let eta = inverse_slack(&rot).expect("checked by RayEnclosure / ray_constraints");
        let slack = Interval::new(-eta, eta) * (xn.abs() + yn.abs() + 1.0);
        let v: [Expr; 3] =
            std::array::from_fn(|m| sparse_dot([rot[0][m], rot[1][m], rot[2][m]], &n) + &slack);
        let q = tilt(cr, sr, cp, sp, &v);
        let trans = camera.body_to_camera.trans;
        let h = (trans != [0.0; 3]).then(|| {
            let tb = trans.map(Expr::constant);
            tilt(cr, sr, cp, sp, &tb)
        });
        let rise = match &h {
            Some(h) => lz - z - &h[2],
            None => lz - z,
        };
        let t = &rise / &q[2];
        RayExprs { q, h, t }
    }
}

/// The ray form's right-hand sides over the measured attitude: `(axis a, t, t·q_a, q_o/q_a,
/// h_a, h_o)`, or `None` where the form does not apply (depth unbounded: a horizontal ray;
/// `q_a` not bounded away from zero).
struct RayBounds {
    axis: usize,
    t: Interval,
    extent: Interval,
    direction: Interval,
    h: Option<[Interval; 2]>,
}

/// The ray form's right-hand sides as one compiled tape over `(z, φ, θ, xn, yn, Lz)`: the same
/// expressions for every landmark seen by a camera, so it is compiled once per camera mounting
/// ([`RayEnclosure::for_camera`]) and enclosed once per landmark.
struct RayEnclosure {
    tape: Tape,
}

impl RayEnclosure {
    /// The enclosure of `camera`'s mounting, compiled once per mounting (the tape depends on
    /// nothing else, and compiling it cost a third of building a drone's CSP): a process-wide
    /// cache of the last few mountings met, keyed by their exact bits.
    fn for_camera(camera: &Camera) -> Arc<RayEnclosure> {
        const KEPT: usize = 16;
        type Key = [u64; 12];
        static CACHE: Mutex<Vec<(Key, Arc<RayEnclosure>)>> = Mutex::new(Vec::new());
        let m = &camera.body_to_camera;
        let mut key = [0u64; 12];
        for (k, v) in key.iter_mut().zip(m.rot.iter().flatten().chain(&m.trans)) {
            *k = v.to_bits();
        }
        // A panic while holding the lock cannot leave the list inconsistent (each update is
        // one push or remove), so a poisoned lock is used as it is.
        let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, r)) = cache.iter().find(|(k, _)| *k == key) {
            return Arc::clone(r);
        }
        let r = Arc::new(RayEnclosure::new(camera));
        if cache.len() == KEPT {
            cache.remove(0);
        }
        cache.push((key, Arc::clone(&r)));
        r
    }

    fn new(camera: &Camera) -> Self {
        let vars: Vec<Expr> = (0..6).map(Expr::var).collect();
        let (z, roll, pitch) = (&vars[0], &vars[1], &vars[2]);
        let (cr, sr, cp, sp) = (roll.cos(), roll.sin(), pitch.cos(), pitch.sin());
        let ray = RayExprs::new(
            camera,
            [&cr, &sr, &cp, &sp, z],
            &vars[3],
            &vars[4],
            &vars[5],
        );
        let mut outs = vec![
            ray.t.clone(),
            &ray.t * &ray.q[0],
            &ray.t * &ray.q[1],
            &ray.q[1] / &ray.q[0],
            &ray.q[0] / &ray.q[1],
            ray.q[0].clone(),
            ray.q[1].clone(),
        ];
        if let Some(h) = &ray.h {
            outs.push(h[0].clone());
            outs.push(h[1].clone());
        }
        RayEnclosure {
            tape: Tape::compile(&outs, 6),
        }
    }

    fn bounds(
        &self,
        drone: &DroneMeas,
        l: &Landmark,
        xn: Interval,
        yn: Interval,
    ) -> Option<RayBounds> {
        let at = [drone.z, drone.roll, drone.pitch, xn, yn, l.pos[2]];
        let r = self.tape.enclose(&at);
        let t = r[0];
        let axis = if r[5].mag() >= r[6].mag() { 0 } else { 1 };
        let qa = r[5 + axis];
        if !t.is_bounded() || t.is_empty() || qa.contains(0.0) || !qa.is_bounded() {
            return None;
        }
        let front = t & Interval::POSITIVE;
        let extent = r[1 + axis] & (front * qa);
        let direction = r[3 + axis];
        let h = (r.len() > 7).then(|| {
            if axis == 0 {
                [r[7], r[8]]
            } else {
                [r[8], r[7]]
            }
        });
        Some(RayBounds {
            axis,
            t,
            extent,
            direction,
            h,
        })
    }
}

impl LandmarkObs {
    /// `(expression, target)` pairs for observation `obs` of `landmark` in the pixel form.
    pub fn constraints(
        pose: &PoseExprs,
        camera: &Camera,
        landmark: &Landmark,
        obs: &ImageObs,
    ) -> [(Expr, Interval); 3] {
        let [xc, yc, zc] = pose.camera_coords(camera, landmark.pos);
        let (xn, yn) = Self::normalised(camera, obs);
        [(&xc / &zc, xn), (&yc / &zc, yn), (zc, Interval::POSITIVE)]
    }

    /// The normalised image coordinates `(([u] − u0)/px, ([v] − v0)/py)`.
    pub fn normalised(camera: &Camera, obs: &ImageObs) -> (Interval, Interval) {
        (
            (obs.u - camera.u0) / camera.px,
            (obs.v - camera.v0) / camera.py,
        )
    }

    /// The constraints of every observation in `image` (indices into `landmarks`) in `form`;
    /// the ray form falls back to the pixel form where it does not apply, see
    /// [`ProjectionForm::Ray`].
    pub fn image_constraints(
        form: ProjectionForm,
        pose: &PoseExprs,
        drone: &DroneMeas,
        camera: &Camera,
        landmarks: &[Landmark],
        image: &[ImageObs],
    ) -> Vec<(Expr, Interval)> {
        Self::image_constraint_groups(form, pose, drone, camera, landmarks, image)
            .into_iter()
            .flatten()
            .collect()
    }

    /// As [`LandmarkObs::image_constraints`], one group per observation: the constraints a
    /// wrong image point (a tracker on the wrong landmark) violates together (u, v and the
    /// front constraint count as one measurement).
    pub fn image_constraint_groups(
        form: ProjectionForm,
        pose: &PoseExprs,
        drone: &DroneMeas,
        camera: &Camera,
        landmarks: &[Landmark],
        image: &[ImageObs],
    ) -> Vec<Vec<(Expr, Interval)>> {
        let ray = (form == ProjectionForm::Ray
            && !image.is_empty()
            && inverse_slack(&camera.body_to_camera.rot).is_some())
        .then(|| RayEnclosure::for_camera(camera));
        image
            .iter()
            .map(|obs| {
                let landmark = &landmarks[obs.landmark];
                let (xn, yn) = Self::normalised(camera, obs);
                match ray.as_ref().and_then(|r| r.bounds(drone, landmark, xn, yn)) {
                    Some(rb) => Self::ray_constraints(pose, camera, landmark, xn, yn, rb),
                    None => Self::constraints(pose, camera, landmark, obs).into(),
                }
            })
            .collect()
    }

    /// The ray-form constraints of one observation, given its enclosed right-hand sides.
    fn ray_constraints(
        pose: &PoseExprs,
        camera: &Camera,
        landmark: &Landmark,
        xn: Interval,
        yn: Interval,
        rb: RayBounds,
    ) -> Vec<(Expr, Interval)> {
        let e = pose.yaw_frame_offset(landmark.pos);
        let (a, o) = (rb.axis, 1 - rb.axis);
        match pose.attitude() {
            AttitudeModel::Constants => {
                let (wa, wo) = match rb.h {
                    Some([ha, ho]) => (&e[a] - ha, &e[o] - ho),
                    None => (e[a].clone(), e[o].clone()),
                };
                vec![(&wo / &wa, rb.direction), (wa, rb.extent)]
            }
            AttitudeModel::Shared => {
                let [cr, sr, cp, sp, z] = pose.attitude_exprs();
                let (xn, yn, lz) = (
                    Expr::constant(xn),
                    Expr::constant(yn),
                    Expr::constant(landmark.pos[2]),
                );
                let ray = RayExprs::new(camera, [&cr, &sr, &cp, &sp, &z], &xn, &yn, &lz);
                let (wa, wo) = match &ray.h {
                    Some(h) => (&e[a] - &h[a], &e[o] - &h[o]),
                    None => (e[a].clone(), e[o].clone()),
                };
                let zero = Interval::ZERO;
                vec![
                    (&wo / &wa - &ray.q[o] / &ray.q[a], zero),
                    (&wa - &ray.t * &ray.q[a], zero),
                    (ray.t.clone(), rb.t & Interval::POSITIVE),
                ]
            }
        }
    }
}
