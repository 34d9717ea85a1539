//! The pinhole camera: intrinsics, mounting on the body, projection of a world landmark.

use crate::frames::{Pose, RigidTransform};

/// A pinhole camera rigidly mounted on the drone.
///
/// Camera axes: `Xc` right, `Yc` down, `Zc` along the optical axis. A body point `b` has camera
/// coordinates `c = body_to_camera.rot · (b − body_to_camera.trans)` and projects to
/// `u = px·Xc/Zc + u0`, `v = py·Yc/Zc + v0` when `Zc > 0` (front constraint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Focal length along u (px).
    pub px: f64,
    /// Focal length along v (px).
    pub py: f64,
    /// Principal point u (px).
    pub u0: f64,
    /// Principal point v (px).
    pub v0: f64,
    /// Image width (px); valid u in `[0, width]`.
    pub width: u32,
    /// Image height (px); valid v in `[0, height]`.
    pub height: u32,
    /// Mounting: body → camera coordinates.
    pub body_to_camera: RigidTransform,
}

impl Camera {
    /// A forward camera at the body origin, tilted down by `tilt_down_rad` about body y (the
    /// interchange format's mounting):
    /// `Xc = −b2`, `Yc = −sin(a)·b1 − cos(a)·b3`, `Zc = cos(a)·b1 − sin(a)·b3`.
    ///
    /// ```
    /// # use setloc_model::Camera;
    /// let cam = Camera::tilted_down(560.0, 560.0, 320.0, 180.0, 640, 360, 0.0);
    /// // tilt 0: the optical axis is body x
    /// assert_eq!(cam.body_to_camera.rot[2], [1.0, 0.0, -0.0]);
    /// ```
    pub fn tilted_down(
        px: f64,
        py: f64,
        u0: f64,
        v0: f64,
        width: u32,
        height: u32,
        tilt_down_rad: f64,
    ) -> Self {
        let (s, c) = tilt_down_rad.sin_cos();
        let rot = [[0.0, -1.0, 0.0], [-s, 0.0, -c], [c, 0.0, -s]];
        Camera {
            px,
            py,
            u0,
            v0,
            width,
            height,
            body_to_camera: RigidTransform {
                rot,
                trans: [0.0; 3],
            },
        }
    }

    /// The tilt `a` if this camera is a [`Camera::tilted_down`] mounting (at the body origin, with
    /// exactly that rotation structure), else `None`. Recovered as `atan2(−rot[2][2], rot[2][0])`.
    pub fn tilt_down_rad(&self) -> Option<f64> {
        let r = &self.body_to_camera.rot;
        let a = (-r[2][2]).atan2(r[2][0]);
        let rebuilt = Camera::tilted_down(
            self.px,
            self.py,
            self.u0,
            self.v0,
            self.width,
            self.height,
            a,
        );
        let same = (0..3)
            .all(|i| (0..3).all(|j| (rebuilt.body_to_camera.rot[i][j] - r[i][j]).abs() <= 1e-12));
        (same && self.body_to_camera.trans == [0.0; 3]).then_some(a)
    }

    /// Camera coordinates `(Xc, Yc, Zc)` of a world landmark seen from `pose`:
    /// `c = rot · (R_WBᵀ (L − p) − trans)`.
    pub fn camera_coords(&self, pose: &Pose, landmark: [f64; 3]) -> [f64; 3] {
        self.body_to_camera.apply(pose.world_to_body(landmark))
    }

    /// Pixel `(u, v)` of a world landmark, or `None` when it is not in front (`Zc <= 0`).
    /// The pixel may lie outside the image: see [`Camera::in_image`].
    pub fn project(&self, pose: &Pose, landmark: [f64; 3]) -> Option<(f64, f64)> {
        let [xc, yc, zc] = self.camera_coords(pose, landmark);
        (zc > 0.0).then(|| (self.px * xc / zc + self.u0, self.py * yc / zc + self.v0))
    }

    /// True iff `(u, v)` lies in the image rectangle `[0, width] × [0, height]`.
    pub fn in_image(&self, u: f64, v: f64) -> bool {
        (0.0..=f64::from(self.width)).contains(&u) && (0.0..=f64::from(self.height)).contains(&v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tilt_axes_match_the_spec() {
        let a = 0.3_f64;
        let cam = Camera::tilted_down(1.0, 1.0, 0.0, 0.0, 10, 10, a);
        let b = [0.5, -0.7, 0.2];
        let c = cam.body_to_camera.apply(b);
        assert!((c[0] - (-b[1])).abs() < 1e-15);
        assert!((c[1] - (-a.sin() * b[0] - a.cos() * b[2])).abs() < 1e-15);
        assert!((c[2] - (a.cos() * b[0] - a.sin() * b[2])).abs() < 1e-15);
        assert!((cam.tilt_down_rad().unwrap() - a).abs() < 1e-15);
    }

    #[test]
    fn behind_is_none_and_image_bounds() {
        let cam = Camera::tilted_down(560.0, 560.0, 320.0, 180.0, 640, 360, 0.0);
        let pose = Pose {
            x: 0.0,
            y: 0.0,
            z: 1.0,
            roll: 0.0,
            pitch: 0.0,
            yaw: 0.0,
        };
        assert_eq!(cam.project(&pose, [-1.0, 0.0, 1.0]), None);
        let (u, v) = cam.project(&pose, [2.0, 0.0, 1.0]).unwrap();
        assert_eq!((u, v), (320.0, 180.0));
        assert!(cam.in_image(u, v) && !cam.in_image(-0.1, 10.0) && !cam.in_image(10.0, 360.5));
    }

    #[test]
    fn non_tilt_mounting_has_no_tilt() {
        let mut cam = Camera::tilted_down(1.0, 1.0, 0.0, 0.0, 10, 10, 0.2);
        cam.body_to_camera.trans = [0.05, 0.0, 0.0];
        assert_eq!(cam.tilt_down_rad(), None);
        cam.body_to_camera = RigidTransform::IDENTITY;
        assert_eq!(cam.tilt_down_rad(), None);
    }
}
