//! [`PoseExprs`]: the drone's pose as expressions, and the world → body → camera chain.

use super::{AttitudeModel, dims};
use crate::{Camera, DroneMeas};
use setloc_ctc::Expr;
use setloc_interval::Interval;

/// The pose as expressions over the solver's box, with the trigonometric terms built once so
/// that every constraint shares them (the tape then evaluates each once per contraction).
///
/// With [`AttitudeModel::Constants`] (the paper's model) z, roll and pitch are interval
/// constants; with [`AttitudeModel::Shared`] they are box variables (dims 3, 4, 5).
pub struct PoseExprs {
    model: AttitudeModel,
    x: Expr,
    y: Expr,
    z: Expr,
    cos_yaw: Expr,
    sin_yaw: Expr,
    cos_pitch: Expr,
    sin_pitch: Expr,
    cos_roll: Expr,
    sin_roll: Expr,
}

impl PoseExprs {
    /// The pose of `drone` under `model`.
    pub fn new(drone: &DroneMeas, model: AttitudeModel) -> Self {
        let yaw = Expr::var(dims::YAW);
        let (z, cos_pitch, sin_pitch, cos_roll, sin_roll) = match model {
            AttitudeModel::Constants => (
                Expr::constant(drone.z),
                Expr::constant(drone.pitch.cos()),
                Expr::constant(drone.pitch.sin()),
                Expr::constant(drone.roll.cos()),
                Expr::constant(drone.roll.sin()),
            ),
            AttitudeModel::Shared => {
                let (pitch, roll) = (Expr::var(dims::PITCH), Expr::var(dims::ROLL));
                (
                    Expr::var(dims::Z),
                    pitch.cos(),
                    pitch.sin(),
                    roll.cos(),
                    roll.sin(),
                )
            }
        };
        PoseExprs {
            model,
            x: Expr::var(dims::X),
            y: Expr::var(dims::Y),
            z,
            cos_yaw: yaw.cos(),
            sin_yaw: yaw.sin(),
            cos_pitch,
            sin_pitch,
            cos_roll,
            sin_roll,
        }
    }

    /// The position `(x, y, z)`.
    pub fn position(&self) -> [Expr; 3] {
        [self.x.clone(), self.y.clone(), self.z.clone()]
    }

    /// How z, roll and pitch enter.
    pub fn attitude(&self) -> AttitudeModel {
        self.model
    }

    /// `[cos φ, sin φ, cos θ, sin θ, z]`: constants or expressions of the box, per the model.
    pub fn attitude_exprs(&self) -> [Expr; 5] {
        [
            self.cos_roll.clone(),
            self.sin_roll.clone(),
            self.cos_pitch.clone(),
            self.sin_pitch.clone(),
            self.z.clone(),
        ]
    }

    /// The horizontal offset to a world point in the yaw frame, `Rz(ψ)ᵀ (L − p)` (x and y):
    /// `e₁ = cψ·dx + sψ·dy`, `e₂ = cψ·dy − sψ·dx` with `d = L − p`.
    pub fn yaw_frame_offset(&self, l: [Interval; 3]) -> [Expr; 2] {
        let dx = Expr::constant(l[0]) - &self.x;
        let dy = Expr::constant(l[1]) - &self.y;
        let e1 = &self.cos_yaw * &dx + &self.sin_yaw * &dy;
        let e2 = &self.cos_yaw * &dy - &self.sin_yaw * &dx;
        [e1, e2]
    }

    /// Body coordinates of a world point (possibly a box): `b = R_WBᵀ (L − p)`, in the order of
    /// [`crate::frames::world_to_body`]: `e = Rz(ψ)ᵀ d`, `g = Ry(θ)ᵀ e`, `b = Rx(φ)ᵀ g`.
    pub fn world_to_body(&self, l: [Interval; 3]) -> [Expr; 3] {
        let [e1, e2] = self.yaw_frame_offset(l);
        let dz = Expr::constant(l[2]) - &self.z;
        let g1 = &self.cos_pitch * &e1 - &self.sin_pitch * &dz;
        let g3 = &self.sin_pitch * &e1 + &self.cos_pitch * &dz;
        let b2 = &self.cos_roll * &e2 + &self.sin_roll * &g3;
        let b3 = &self.cos_roll * &g3 - &self.sin_roll * &e2;
        [g1, b2, b3]
    }

    /// Camera coordinates `c = rot · (b − trans)` of a world point; zero entries of the mounting
    /// rotation are skipped so that a tilt-only camera costs no more than the formula in the spec.
    pub fn camera_coords(&self, camera: &Camera, l: [Interval; 3]) -> [Expr; 3] {
        let b = self.world_to_body(l);
        let t = camera.body_to_camera.trans;
        let bt: [Expr; 3] = std::array::from_fn(|m| {
            if t[m] == 0.0 {
                b[m].clone()
            } else {
                &b[m] - t[m]
            }
        });
        let rot = camera.body_to_camera.rot;
        std::array::from_fn(|k| sparse_dot(rot[k], &bt))
    }
}

/// `Σₘ cₘ·vₘ` for a row of a fixed matrix (a mounting rotation), skipping zero coefficients and
/// writing ±1 as the operand or its negation, so that a tilt-only camera costs no more than
/// the formula in the spec.
pub(crate) fn sparse_dot(c: [f64; 3], v: &[Expr; 3]) -> Expr {
    let mut acc: Option<Expr> = None;
    for (&r, vm) in c.iter().zip(v) {
        if r == 0.0 {
            continue;
        }
        let term = if r == 1.0 {
            vm.clone()
        } else if r == -1.0 {
            -vm
        } else {
            r * vm
        };
        acc = Some(match acc {
            None => term,
            Some(a) => a + term,
        });
    }
    acc.unwrap_or_else(|| Expr::constant(0.0))
}
