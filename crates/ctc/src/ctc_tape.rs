//! [`CtcTape`]: the contractors of one compiled tape in sequence, composed with `&`.

use crate::ctc_centred::Centred;
use crate::tape::Tape;
use crate::{Contractor, CtcCentred, CtcHc4, CtcJoint};
use setloc_interval::{Interval, IntervalBox};
use std::ops::BitAnd;

/// HC4, then optionally the centred step, then optionally the joint step, on one compiled
/// tape: the result of composing them with `&`, as Codac composes contractors.
///
/// ```
/// use setloc_ctc::{Combination, Contractor, CtcCentred, CtcHc4, CtcJoint, CtcTape, Expr};
/// use setloc_interval::{Interval, IntervalBox};
/// let (x, y) = (Expr::var(0), Expr::var(1));
/// let constraints = [
///     (&x + &y, Interval::new(-0.01, 0.01)),
///     (&x - &y, Interval::new(-0.01, 0.01)),
/// ];
/// let mut c: CtcTape =
///     CtcHc4::new(&constraints, 2) & CtcCentred::new() & CtcJoint::new(Combination::LinearPrograms);
/// let mut b = IntervalBox::new(&[Interval::new(-1.0, 1.0), Interval::new(-1.0, 1.0)]);
/// c.contract(&mut b);
/// assert!(b[0].mag() <= 0.0101 && b[1].mag() <= 0.0101);
/// ```
///
/// The steps share the tape and what each computed: the centred step reads HC4's forward
/// values of the box, the joint step the centred step's gradients and expansion point, and a
/// joint step with linear programs takes over the centred step of the rows it covers (see
/// [`CtcJoint`]). A `CtcTape` of HC4 alone (`CtcTape::from(hc4)`) contracts as [`CtcHc4`].
#[derive(Clone, Debug)]
pub struct CtcTape {
    hc4: CtcHc4,
    centred: Option<CtcCentred>,
    joint: Option<CtcJoint>,
}

impl From<CtcHc4> for CtcTape {
    fn from(hc4: CtcHc4) -> Self {
        CtcTape {
            hc4,
            centred: None,
            joint: None,
        }
    }
}

/// `hc4 & centred`: HC4, then the centred step.
impl BitAnd<CtcCentred> for CtcHc4 {
    type Output = CtcTape;
    fn bitand(self, centred: CtcCentred) -> CtcTape {
        CtcTape::from(self) & centred
    }
}

/// `hc4 & joint`: HC4, the centred step, then the joint step.
impl BitAnd<CtcJoint> for CtcHc4 {
    type Output = CtcTape;
    fn bitand(self, joint: CtcJoint) -> CtcTape {
        CtcTape::from(self) & joint
    }
}

/// Appends (or replaces) the centred step.
impl BitAnd<CtcCentred> for CtcTape {
    type Output = CtcTape;
    fn bitand(mut self, centred: CtcCentred) -> CtcTape {
        self.centred = Some(centred.attach(&self.hc4));
        self
    }
}

/// Appends (or replaces) the joint step, after a centred step (added if absent).
impl BitAnd<CtcJoint> for CtcTape {
    type Output = CtcTape;
    fn bitand(self, joint: CtcJoint) -> CtcTape {
        let mut t = if self.centred.is_some() {
            self
        } else {
            self & CtcCentred::new()
        };
        t.joint = Some(joint.attach(&t.hc4));
        t
    }
}

impl CtcTape {
    /// The HC4 contractor that runs first.
    pub fn hc4(&self) -> &CtcHc4 {
        &self.hc4
    }

    /// True if a centred step follows HC4.
    pub fn has_centred(&self) -> bool {
        self.centred.is_some()
    }

    /// The joint step, if any.
    pub fn joint(&self) -> Option<&CtcJoint> {
        self.joint.as_ref()
    }

    /// The compiled tape.
    #[doc(hidden)] // internal (see `setloc_ctc::internal`)
    pub fn tape(&self) -> &Tape {
        self.hc4.tape()
    }

    /// Sets parameter `k` (see [`crate::Expr::param`]) for every step; a no-op if the
    /// expressions do not use it.
    pub fn set_param(&mut self, k: usize, value: Interval) {
        self.hc4.set_param(k, value);
        if let Some(c) = &mut self.centred {
            c.set_param(&self.hc4, k, value);
        }
    }

    /// Replaces the target interval of constraint `i`.
    pub fn set_target(&mut self, i: usize, y: Interval) {
        self.hc4.set_target(i, y);
    }

    /// HC4 then the centred (and joint) steps. Out of line, so that the plain HC4 path needs
    /// no stack frame of its own (it is a tail call into the back-end's entry point).
    #[inline(never)]
    fn contract_centred(
        hc4: &mut CtcHc4,
        centred: &mut CtcCentred,
        joint: Option<&mut CtcJoint>,
        x: &mut IntervalBox,
    ) {
        if !hc4.contract_keeping_forward(x) {
            return;
        }
        let skip_bounded = joint.as_ref().is_some_and(|j| j.covers_bounded_rows(hc4));
        let feasible = match centred.step(hc4, x, skip_bounded) {
            Centred::Infeasible => false,
            Centred::Holds => true,
            Centred::Linearised => joint.is_none_or(|j| j.step(hc4, centred, x)),
        };
        if !feasible {
            x.set_empty();
        }
    }
}

impl Contractor for CtcTape {
    fn contract(&mut self, x: &mut IntervalBox) {
        match &mut self.centred {
            None => self.hc4.contract(x),
            Some(centred) => Self::contract_centred(&mut self.hc4, centred, self.joint.as_mut(), x),
        }
    }

    fn involves(&self, dim: usize) -> bool {
        self.hc4.involves(dim)
    }
}
