//! [`OwnConstraints`]: a drone's own constraints as cooperation re-applies them — all of them,
//! or all but the `q` outliers its own solve allowed (`--max-outliers`): cooperation must not
//! take back what the own solve tolerated.

use setloc_ctc::{Contractor, CtcRelaxed, CtcTape};
use setloc_interval::IntervalBox;
use setloc_model::csp::{CspForm, DroneCsp, Which};
use setloc_model::{DroneMeas, Scenario};

/// The own constraints of one drone, plain or relaxed.
#[derive(Clone, Debug)]
pub(super) enum OwnConstraints {
    /// Every measurement must hold.
    All(CtcTape),
    /// All but at most the own solve's q measurements.
    Relaxed(CtcRelaxed),
}

impl OwnConstraints {
    /// The constraints of `which` measurements of `drone` in `form`, `outliers` of them
    /// allowed to be wrong; `None` without any constraint.
    pub(super) fn build(
        scn: &Scenario,
        drone: &DroneMeas,
        which: Which,
        form: CspForm,
        outliers: usize,
    ) -> Option<Self> {
        if outliers == 0 {
            DroneCsp::build(scn, drone, which, form, &[]).map(|c| OwnConstraints::All(c.ctc))
        } else {
            DroneCsp::build_relaxed(scn, drone, which, form, &[], outliers)
                .map(|(c, _, _)| OwnConstraints::Relaxed(c))
        }
    }
}

impl Contractor for OwnConstraints {
    fn contract(&mut self, x: &mut IntervalBox) {
        match self {
            OwnConstraints::All(c) => c.contract(x),
            OwnConstraints::Relaxed(c) => c.contract(x),
        }
    }

    fn involves(&self, dim: usize) -> bool {
        match self {
            OwnConstraints::All(c) => c.involves(dim),
            OwnConstraints::Relaxed(c) => c.involves(dim),
        }
    }
}
