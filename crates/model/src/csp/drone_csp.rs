//! [`DroneCsp`]: one drone's constraints compiled into a single tape, with its initial box.

use super::{AttitudeModel, LandmarkObs, PoseExprs, ProjectionForm, RangeToBase};
use crate::{DroneMeas, Scenario};
use setloc_ctc::{Combination, CtcCentred, CtcHc4, CtcJoint, CtcRelaxed, CtcTape, Expr};
use setloc_interval::{Interval, IntervalBox};
use std::ops::Range;

/// The constraint-index ranges of a drone's measurements, one per image point and base range.
type MeasurementGroups = Vec<Range<usize>>;

/// Which measurements enter the CSP.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    /// Image points (projection + front) and the base ranges: the paper's `H_img+base`.
    ImageAndBase,
    /// The base ranges alone (with the altitude): the fallback arc `H_base`.
    BaseOnly,
}

/// How a drone's constraints are written and contracted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct CspForm {
    /// How z, roll and pitch enter.
    pub attitude: AttitudeModel,
    /// Pixel or ray form of the image constraints.
    pub projection: ProjectionForm,
    /// The contractors of the compiled constraints.
    pub contraction: Contraction,
}

/// The contractors a drone's compiled constraints are contracted with, composed in
/// [`Contraction::contractor`]: HC4 first, then optionally the centred form of each
/// constraint, then optionally all linearisations together.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Contraction {
    /// Forward-backward only ([`CtcHc4`]).
    #[default]
    Hc4,
    /// HC4, then the mean-value form of each constraint (`CtcHc4 & CtcCentred`): tighter on
    /// small boxes, about twice the cost.
    Centred,
    /// HC4, the centred step, then all linearisations together by preconditioned
    /// Gauss–Seidel with the given row combinations (`CtcHc4 & CtcCentred & CtcJoint`): sees
    /// how the constraints agree on shared variables.
    Joint(Combination),
}

impl Contraction {
    /// The composed contractor of `constraints` over `n_vars` dimensions.
    pub fn contractor(self, constraints: &[(Expr, Interval)], n_vars: usize) -> CtcTape {
        let hc4 = CtcHc4::new(constraints, n_vars);
        match self {
            Contraction::Hc4 => hc4.into(),
            Contraction::Centred => hc4 & CtcCentred::new(),
            Contraction::Joint(combination) => hc4 & CtcCentred::new() & CtcJoint::new(combination),
        }
    }
}

/// A drone's CSP ready to pave: the contractor and the initial box.
#[derive(Clone, Debug)]
pub struct DroneCsp {
    /// The contractor of all constraints (composed as [`CspForm::contraction`] says).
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
        let (cs, _) = Self::constraints(scn, drone, which, form, extra)?;
        let x0 = Self::initial_box(drone, form.attitude);
        let n = x0.len();
        Some(DroneCsp {
            ctc: form.contraction.contractor(&cs, n),
            x0,
            n_constraints: cs.len(),
        })
    }

    /// As [`DroneCsp::build`], relaxed: the poses consistent with all of the drone's
    /// measurements but at most `q` ([`CtcRelaxed`]). A measurement is one image point (its
    /// u, v and front constraints together) or one base range; `extra` constraints must always
    /// hold. Returns the contractor, the initial box and the number of measurements.
    pub fn build_relaxed(
        scn: &Scenario,
        drone: &DroneMeas,
        which: Which,
        form: CspForm,
        extra: &[(Expr, Interval)],
        q: usize,
    ) -> Option<(CtcRelaxed, IntervalBox, usize)> {
        let (cs, groups) = Self::constraints(scn, drone, which, form, extra)?;
        let x0 = Self::initial_box(drone, form.attitude);
        let m = groups.len();
        let ctc = CtcRelaxed::new(&cs, groups, x0.len(), q, |cs, n| {
            form.contraction.contractor(cs, n)
        });
        Some((ctc, x0, m))
    }

    /// The number of measurements [`DroneCsp::build_relaxed`] counts for `which`.
    pub fn n_measurements(drone: &DroneMeas, which: Which) -> usize {
        let image = if which == Which::ImageAndBase {
            drone.image.len()
        } else {
            0
        };
        image + drone.base_ranges.len()
    }

    /// Every constraint of `which` measurements and `extra`, with the ranges of the
    /// measurements' groups (`extra` is in none); `None` if there is no constraint at all.
    fn constraints(
        scn: &Scenario,
        drone: &DroneMeas,
        which: Which,
        form: CspForm,
        extra: &[(Expr, Interval)],
    ) -> Option<(Vec<(Expr, Interval)>, MeasurementGroups)> {
        let pose = PoseExprs::new(drone, form.attitude);
        let mut cs: Vec<(Expr, Interval)> = Vec::new();
        let mut groups = Vec::new();
        if which == Which::ImageAndBase {
            for g in LandmarkObs::image_constraint_groups(
                form.projection,
                &pose,
                drone,
                &scn.camera,
                &scn.landmarks,
                &drone.image,
            ) {
                let start = cs.len();
                cs.extend(g);
                groups.push(start..cs.len());
            }
        }
        for r in &drone.base_ranges {
            groups.push(cs.len()..cs.len() + 1);
            cs.push(RangeToBase::constraint(&pose, scn.station_pos(r), r.d));
        }
        cs.extend(extra.iter().cloned());
        (!cs.is_empty()).then_some((cs, groups))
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
