//! Frame conventions — the **one** place where they are written (in `f64`).
//!
//! These are the normative conventions of the Codac reference scripts
//! (`bench/codac/sivia_drone.py`, header):
//!
//! * World frame W: x, y horizontal, **z up**.
//! * Body frame B: **x forward, y left, z up**.
//! * Attitude: `R_WB = Rz(yaw) · Ry(pitch) · Rx(roll)` with
//!   `Rz(a) = [[c,−s,0],[s,c,0],[0,0,1]]`, `Ry(a) = [[c,0,s],[0,1,0],[−s,0,c]]` (pitch > 0 ⇒ nose
//!   down), `Rx(a) = [[1,0,0],[0,c,−s],[0,s,c]]`.
//! * A world point `L` seen from pose `p = (x, y, z)`: `b = R_WBᵀ (L − p)`.
//! * A body point `b` in a sensor frame mounted by a [`RigidTransform`]: `c = rot · (b − trans)`.
//!
//! The contractor-building code (the `csp` module) must express exactly these formulas with
//! intervals; the tests here pin them on numbers.

use serde::{Deserialize, Serialize};

/// A 3×3 rotation matrix, row-major: `m[row][col]`.
pub type Mat3 = [[f64; 3]; 3];

/// Full 6-DoF pose of a drone: position in W (m) and attitude (rad, see [`rot_wb`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// World x (m).
    pub x: f64,
    /// World y (m).
    pub y: f64,
    /// World z, up (m).
    pub z: f64,
    /// Roll φ about body x (rad).
    pub roll: f64,
    /// Pitch θ about body y (rad, > 0 nose down).
    pub pitch: f64,
    /// Yaw ψ about world z (rad, 0 = body x along world x).
    pub yaw: f64,
}

impl Pose {
    /// The position `p = (x, y, z)`.
    pub fn position(&self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }

    /// `R_WB` of this pose (see [`rot_wb`]).
    pub fn rot_wb(&self) -> Mat3 {
        rot_wb(self.roll, self.pitch, self.yaw)
    }

    /// A world point expressed in the body frame: `b = R_WBᵀ (L − p)` (see [`world_to_body`]).
    pub fn world_to_body(&self, landmark: [f64; 3]) -> [f64; 3] {
        world_to_body(self, landmark)
    }

    /// True iff every component is finite.
    pub fn is_finite(&self) -> bool {
        [self.x, self.y, self.z, self.roll, self.pitch, self.yaw]
            .iter()
            .all(|v| v.is_finite())
    }
}

/// `R_WB = Rz(yaw) · Ry(pitch) · Rx(roll)`: maps body coordinates to world coordinates.
///
/// Written out (c· = cos, s· = sin; φ roll, θ pitch, ψ yaw):
/// ```text
/// [ cψ cθ   cψ sθ sφ − sψ cφ   cψ sθ cφ + sψ sφ ]
/// [ sψ cθ   sψ sθ sφ + cψ cφ   sψ sθ cφ − cψ sφ ]
/// [ −sθ     cθ sφ              cθ cφ            ]
/// ```
///
/// ```
/// # use setloc_model::frames::rot_wb;
/// let r = rot_wb(0.0, 0.0, std::f64::consts::FRAC_PI_2);
/// // body x (forward) points along world y when yaw = 90°
/// assert!((r[1][0] - 1.0).abs() < 1e-15 && r[0][0].abs() < 1e-15);
/// ```
pub fn rot_wb(roll: f64, pitch: f64, yaw: f64) -> Mat3 {
    let (sf, cf) = roll.sin_cos();
    let (st, ct) = pitch.sin_cos();
    let (sp, cp) = yaw.sin_cos();
    [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
}

/// World point `L` in the body frame of `pose`: `b = R_WBᵀ (L − p)`.
///
/// Evaluated in the same sequence as the reference script (yaw, then pitch, then roll), with
/// `d = L − p`:
/// `e = Rz(ψ)ᵀ d`, `g = Ry(θ)ᵀ e`, `b = Rx(φ)ᵀ g`.
pub fn world_to_body(pose: &Pose, landmark: [f64; 3]) -> [f64; 3] {
    let d = [
        landmark[0] - pose.x,
        landmark[1] - pose.y,
        landmark[2] - pose.z,
    ];
    mat_t_vec(&pose.rot_wb(), d)
}

/// `m · v`.
pub fn mat_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

/// `mᵀ · v`.
pub fn mat_t_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2])
}

/// A rigid mounting of a sensor on the body: sensor coordinates `c = rot · (b − trans)`.
///
/// `trans` is the sensor's origin expressed in the body frame (m); the rows of `rot` are the
/// sensor axes expressed in the body frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigidTransform {
    /// Rows = sensor axes in body coordinates.
    pub rot: Mat3,
    /// Sensor origin in body coordinates (m).
    pub trans: [f64; 3],
}

impl RigidTransform {
    /// The identity mounting (sensor frame = body frame).
    pub const IDENTITY: RigidTransform = RigidTransform {
        rot: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        trans: [0.0; 3],
    };

    /// Body point → sensor coordinates: `c = rot · (b − trans)`.
    pub fn apply(&self, b: [f64; 3]) -> [f64; 3] {
        let d = [
            b[0] - self.trans[0],
            b[1] - self.trans[1],
            b[2] - self.trans[2],
        ];
        mat_vec(&self.rot, d)
    }

    /// True iff every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.rot
            .iter()
            .flatten()
            .chain(&self.trans)
            .all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12)
    }

    #[test]
    fn rot_is_product_of_elementary_rotations() {
        let (f, t, p) = (0.1_f64, -0.2_f64, 0.7_f64);
        let rx = [
            [1.0, 0.0, 0.0],
            [0.0, f.cos(), -f.sin()],
            [0.0, f.sin(), f.cos()],
        ];
        let ry = [
            [t.cos(), 0.0, t.sin()],
            [0.0, 1.0, 0.0],
            [-t.sin(), 0.0, t.cos()],
        ];
        let rz = [
            [p.cos(), -p.sin(), 0.0],
            [p.sin(), p.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ];
        let mul = |a: &Mat3, b: &Mat3| -> Mat3 {
            std::array::from_fn(|i| {
                std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum())
            })
        };
        let r = mul(&mul(&rz, &ry), &rx);
        let got = rot_wb(f, t, p);
        for i in 0..3 {
            assert!(close(r[i], got[i]));
        }
    }

    #[test]
    fn positive_pitch_is_nose_down() {
        // body forward axis in world coordinates = first column of R_WB
        let r = rot_wb(0.0, 0.3, 0.0);
        assert!(r[2][0] < 0.0);
    }

    #[test]
    fn world_to_body_inverts_body_to_world() {
        let pose = Pose {
            x: 1.0,
            y: 2.0,
            z: 1.5,
            roll: 0.05,
            pitch: -0.03,
            yaw: 2.0,
        };
        let b = [0.7, -0.2, 0.4];
        let w = mat_vec(&pose.rot_wb(), b);
        let l = [w[0] + pose.x, w[1] + pose.y, w[2] + pose.z];
        assert!(close(world_to_body(&pose, l), b));
    }

    #[test]
    fn rigid_transform_subtracts_then_rotates() {
        let t = RigidTransform {
            rot: [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            trans: [0.1, 0.0, 0.0],
        };
        assert!(close(t.apply([1.1, 2.0, 3.0]), [-2.0, 1.0, 3.0]));
        assert_eq!(
            RigidTransform::IDENTITY.apply([1.0, 2.0, 3.0]),
            [1.0, 2.0, 3.0]
        );
    }
}
