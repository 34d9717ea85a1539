//! [`LandmarkObs`]: one landmark seen in the image — projection and front constraints.

use super::PoseExprs;
use crate::{Camera, ImageObs, Landmark};
use setloc_ctc::Expr;
use setloc_interval::Interval;

/// The constraints of one image point: with camera coordinates `(Xc, Yc, Zc)`,
/// `Xc / Zc ∈ ([u] − u0) / px`, `Yc / Zc ∈ ([v] − v0) / py` (the pinhole model
/// `u = px·Xc/Zc + u0` solved for the normalised coordinate, so no constant is re-added at
/// every contraction) and the front constraint `Zc ∈ [0, +∞)`.
pub struct LandmarkObs;

impl LandmarkObs {
    /// `(expression, target)` pairs for observation `obs` of `landmark`.
    pub fn constraints(
        pose: &PoseExprs,
        camera: &Camera,
        landmark: &Landmark,
        obs: &ImageObs,
    ) -> [(Expr, Interval); 3] {
        let [xc, yc, zc] = pose.camera_coords(camera, landmark.pos);
        let xn = (obs.u - camera.u0) / camera.px;
        let yn = (obs.v - camera.v0) / camera.py;
        [(&xc / &zc, xn), (&yc / &zc, yn), (zc, Interval::POSITIVE)]
    }
}
