//! [`DroneCsp`]: one drone's constraints compiled into a single tape, with its initial box.

use super::{AttitudeModel, LandmarkObs, PoseExprs, ProjectionForm, RangeToBase};
use crate::{DroneMeas, Scenario};
use setloc_ctc::{CenteredForm, CtcTape, Expr};
use setloc_interval::{Interval, IntervalBox};

/// Which measurements enter the CSP.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    /// Image points (projection + front) and the base range: the paper's `H_img+base`.
    ImageAndBase,
    /// The base range alone (with the altitude): the fallback arc `H_base`.
    BaseOnly,
}

/// How a drone's constraints are written and contracted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct CspForm {
    /// How z, roll and pitch enter.
    pub attitude: AttitudeModel,
    /// Pixel or ray form of the image constraints.
    pub projection: ProjectionForm,
    /// Centred-form step of the tape contractor.
    pub centered: CenteredForm,
    /// Linear programs in the joint centred form ([`CtcTape::with_joint_lp`]).
    pub joint_lp: bool,
}

/// A drone's CSP ready to pave: the contractor and the initial box.
#[derive(Clone, Debug)]
pub struct DroneCsp {
    /// Forward-backward contractor of all constraints.
    pub ctc: CtcTape,
    /// Initial box: the prior on `(x, y, yaw)` (+ measured z, roll, pitch in tight mode).
    pub x0: IntervalBox,
    /// Number of constraints compiled.
    pub n_constraints: usize,
}

impl DroneCsp {
    /// Builds the CSP of `drone` from `which` measurements plus `extra` constraints (e.g. the
    /// inter-distances of cooperation, written over the same box). `None` if no constraint at all
    /// applies (no usable measurement).
    pub fn build(
        scn: &Scenario,
        drone: &DroneMeas,
        which: Which,
        form: CspForm,
        extra: &[(Expr, Interval)],
    ) -> Option<DroneCsp> {
        let pose = PoseExprs::new(drone, form.attitude);
        let mut cs: Vec<(Expr, Interval)> = Vec::new();
        if which == Which::ImageAndBase {
            cs.extend(LandmarkObs::image_constraints(
                form.projection,
                &pose,
                drone,
                &scn.camera,
                &scn.landmarks,
                &drone.image,
            ));
        }
        if let Some(d) = drone.base_dist {
            cs.push(RangeToBase::constraint(&pose, scn.base_station, d));
        }
        cs.extend(extra.iter().cloned());
        if cs.is_empty() {
            return None;
        }
        let x0 = Self::initial_box(drone, form.attitude);
        let n = x0.len();
        Some(DroneCsp {
            ctc: CtcTape::new(&cs, n)
                .with_centered_form(form.centered)
                .with_joint_lp(form.joint_lp),
            x0,
            n_constraints: cs.len(),
        })
    }

    /// The prior box of `drone` in the solver's layout.
    pub fn initial_box(drone: &DroneMeas, attitude: AttitudeModel) -> IntervalBox {
        let p = &drone.prior;
        match attitude {
            AttitudeModel::Constants => IntervalBox::new(&[p.x, p.y, p.yaw]),
            AttitudeModel::Shared => {
                IntervalBox::new(&[p.x, p.y, p.yaw, drone.z, drone.roll, drone.pitch])
            }
        }
    }
}
