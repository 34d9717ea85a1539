//! The per-drone constraint satisfaction problem (the paper's CSP (8)) and its solution.
//!
//! Each sensor turns its measurement into `(expression, target)` pairs over the solver's box
//! ([`LandmarkObs`], [`RangeToBase`]); [`DroneCsp`] compiles them into one tape, and
//! [`solve_drone`] paves it, falling back to the base range alone when the image is
//! inconsistent (the paper's inconsistency management).
//!
//! Box layout ([`dims`]): `(x, y, yaw)` and, with [`AttitudeModel::Shared`], `(z, roll, pitch)`
//! as dimensions 3–5.

mod drone_csp;
mod landmark_obs;
mod pose_exprs;
mod range_to_base;
mod solve;

pub use drone_csp::{Contraction, CspForm, DroneCsp, Which};
pub use landmark_obs::{LandmarkObs, ProjectionForm};
pub use pose_exprs::PoseExprs;
pub use range_to_base::RangeToBase;
/// How [`Contraction::Joint`] chooses its row combinations (from `setloc-ctc`).
pub use setloc_ctc::Combination;
pub use solve::{DroneDomain, MaxOutliers, SolveOptions, pave_relaxed, pave_which, solve_drone};

/// Indices of the pose components in the solver's box.
pub mod dims {
    /// World x (m).
    pub const X: usize = 0;
    /// World y (m).
    pub const Y: usize = 1;
    /// Yaw ψ (rad).
    pub const YAW: usize = 2;
    /// World z (m), a box dimension only with [`super::AttitudeModel::Shared`].
    pub const Z: usize = 3;
    /// Roll φ (rad), idem.
    pub const ROLL: usize = 4;
    /// Pitch θ (rad), idem.
    pub const PITCH: usize = 5;
    /// Names of the first three dimensions, as in the result format.
    pub const NAMES: [&str; 3] = ["x", "y", "yaw"];
}

/// How the precisely measured z, roll and pitch enter the constraints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum AttitudeModel {
    /// The paper's (and Codac's) model: interval constants in every constraint. Each constraint
    /// may then pick its own value inside the intervals, which widens the set.
    #[default]
    Constants,
    /// Tight mode: z, roll and pitch are shared box variables (dims 3–5), contracted by all
    /// constraints together, so one attitude serves every landmark.
    Shared,
}
