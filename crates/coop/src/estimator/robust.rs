//! Fault-tolerant refinement: the neighbours' distance constraints combined by a q-relaxed
//! intersection (`setloc_ctc::CtcQInter`; with their upper halves counted apart when too-long
//! ranges are tolerated, [`RelaxedNeighbours`]), then the drone's own constraints; detection of the neighbours
//! inconsistent with the domain, and of a drone whose own image domain its neighbours refute
//! (kept beside the fallback: the conflict does not say which side is wrong); a fresh start
//! from the own domain when a neighbour retracts a box it sent.

use super::relaxed_neighbours::{RelaxedNeighbours, upper_half};
use super::{Estimator, Neighbour, OwnConstraints, Refinement, position_shrank};
use setloc_ctc::{Contractor, CtcFixpoint, PaverError};
use setloc_interval::{Interval, IntervalBox};
use setloc_model::DomainStatus;
use setloc_model::csp::{CspForm, Which, pave_which};

impl Estimator {
    /// One refinement tolerating wrong neighbours (as [`Estimator::faulty_neighbours`] says).
    ///
    /// If the relaxed contraction empties a domain that came from the image (status `ok`),
    /// more neighbours disagree with it than are tolerated: the drone suspects its own tracker
    /// and, as on an inconsistent image, falls back to the base distance (re-paved alone, status
    /// `base_only`) and contracts that with the neighbours. Either the image or more neighbours
    /// than tolerated are wrong, so the own image domain is kept beside the fallback, never
    /// contracted with the neighbours ([`Estimator::keeps_own_image`]).
    ///
    /// If the domain is still empty, more neighbours are wrong than tolerated (or the base
    /// range is): their boxes are dropped for this refinement and the domain is left as it
    /// was ([`Estimator::rejected_neighbours`]). That domain is sound under the drone's own
    /// assumption, so a drone whose own measurements hold never ends empty — where the plain
    /// method would report an empty domain, it reports the conflict and keeps what it had.
    pub(super) fn refine_robust(
        &mut self,
        known: &[(Neighbour, [Interval; 3])],
    ) -> Result<(), PaverError> {
        let kept = (
            self.domain.clone(),
            self.suspected.clone(),
            self.suspects_own,
            self.tolerated,
            self.own_image.clone(),
        );
        let m = known.len();
        // A fixed tolerance counts all the drone's neighbours, not only those heard in this
        // refinement: the q stays the same whichever boxes arrive (the actors may deliver a few).
        let flags = match self.faulty.tolerance(self.neighbours.len()) {
            Some(q) => {
                let mut flags = self.relaxed_step(known, q)?;
                if self.domain.paving.is_empty() && self.domain.status == DomainStatus::Ok {
                    self.fall_back()?;
                    flags = self.relaxed_step(known, q)?;
                }
                flags
            }
            None => {
                // Tolerating more than half of the neighbours would let a majority overrule
                // the image: beyond that the image is the suspect.
                let ceiling = if self.domain.status == DomainStatus::Ok {
                    m / 2
                } else {
                    m
                };
                match self.smallest_q(known, ceiling)? {
                    Some((q, flags)) => {
                        self.tolerated = self.tolerated.max(q);
                        flags
                    }
                    None if self.domain.status == DomainStatus::Ok => {
                        self.fall_back()?;
                        let (q, flags) = self.smallest_q(known, m)?.unwrap_or((m, vec![]));
                        self.tolerated = self.tolerated.max(q);
                        flags
                    }
                    None => vec![],
                }
            }
        };
        if self.domain.paving.is_empty() {
            (
                self.domain,
                self.suspected,
                self.suspects_own,
                self.tolerated,
                self.own_image,
            ) = kept;
            self.rejected = true;
            return Ok(());
        }
        for ((n, _), _) in known.iter().zip(&flags).filter(|(_, f)| **f) {
            if let Err(at) = self.suspected.binary_search(&n.id) {
                self.suspected.insert(at, n.id);
            }
        }
        Ok(())
    }

    /// A neighbour whose box is not inside the one it sent before has retracted it (it
    /// suspected its own tracker, or restarted itself): what this drone contracted with the
    /// old box may hold damage, so it starts again from its own domain with the boxes it has
    /// now, at most [`MAX_RESTARTS`] times an epoch.
    pub(super) fn restart_on_retraction(&mut self, known: &[(Neighbour, [Interval; 3])]) {
        if self.start.is_none() {
            self.start = Some(Box::new((self.domain.clone(), self.tolerated)));
        }
        let mut grew = false;
        for (n, b) in known {
            match self.heard.iter_mut().find(|(id, _)| *id == n.id) {
                Some((_, prev)) => {
                    grew |= b
                        .iter()
                        .zip(prev.iter())
                        .any(|(new, old)| !new.is_subset(*old));
                    *prev = *b;
                }
                None => self.heard.push((n.id, *b)),
            }
        }
        if grew && self.restarts < MAX_RESTARTS {
            self.restarts += 1;
            let (domain, tolerated) = self.start.as_deref().expect("kept above").clone();
            self.domain = domain;
            self.tolerated = tolerated;
            self.suspects_own = false;
            self.own_image = None;
        }
    }

    /// Takes the kept own image domain out of the paving for a refinement (the neighbours
    /// must not contract it: the conflict that set it apart says they may be wrong).
    pub(super) fn set_own_image_apart(&mut self) {
        if let Some(image) = &self.own_image {
            let len = self.domain.paving.len().saturating_sub(image.len());
            self.domain.paving.truncate(len);
        }
    }

    /// Puts the kept own image domain back at the end of the paving after a refinement.
    pub(super) fn put_own_image_back(&mut self) {
        if let Some(image) = &self.own_image {
            self.domain.paving.append(image);
        }
    }

    /// The smallest `q ≤ ceiling` whose relaxed step leaves the domain non-empty, with that
    /// step's flags (the domain is then that step's result); `None` (domain empty) if none.
    /// The relaxed set grows with q, so the search gallops (0, 1, 2, 4, …) to a q that keeps
    /// the domain, then bisects back: a few steps even when most neighbours disagree.
    fn smallest_q(
        &mut self,
        known: &[(Neighbour, [Interval; 3])],
        ceiling: usize,
    ) -> Result<Option<(usize, Vec<bool>)>, PaverError> {
        let start = self.domain.paving.clone();
        let mut emptied: Option<usize> = None; // the largest q known to empty the domain
        let mut q = 0;
        let mut kept = loop {
            self.domain.paving.clone_from(&start);
            let flags = self.relaxed_step(known, q)?;
            if !self.domain.paving.is_empty() {
                break (q, self.domain.paving.clone(), flags);
            }
            emptied = Some(q);
            if q >= ceiling {
                return Ok(None);
            }
            q = (2 * q).clamp(1, ceiling);
        };
        if let Some(mut lo) = emptied {
            while kept.0 - lo > 1 {
                let mid = lo + (kept.0 - lo) / 2;
                self.domain.paving.clone_from(&start);
                let flags = self.relaxed_step(known, mid)?;
                if self.domain.paving.is_empty() {
                    lo = mid;
                } else {
                    kept = (mid, self.domain.paving.clone(), flags);
                }
            }
        }
        let (q, paving, flags) = kept;
        self.domain.paving = paving;
        Ok(Some((q, flags)))
    }

    /// The own image is refuted by the neighbours: rebuild the domain from the base distance
    /// alone (the paper's fallback on an inconsistent image).
    fn fall_back(&mut self) -> Result<(), PaverError> {
        // The image domain as the own solve left it, before any neighbour contracted it: the
        // conflict may be the neighbours' fault, so it is kept beside the fallback.
        self.own_image = self.start.as_ref().map(|s| s.0.paving.clone());
        self.suspects_own = true;
        self.suspected.clear();
        self.domain.status = DomainStatus::BaseOnly;
        self.domain.outliers = 0; // as the own solve's fallback: the base range must hold
        let drone = &self.scn.drones[self.index];
        self.domain.paving = pave_which(&self.scn, drone, &self.opts, Which::BaseOnly, &[], None)?;
        Ok(())
    }

    /// The relaxed neighbours over the current boxes: `q` of them may be wrong, and with
    /// too-long ranges tolerated ([`Estimator::nlos_ranges_tolerated`], `n`) `q + n` whole
    /// constraints may fail as long as at most `q` upper halves do (with `n = 0` the whole
    /// constraints alone, as before the option existed).
    fn relaxed_neighbours(
        &self,
        known: &[(Neighbour, [Interval; 3])],
        q: usize,
    ) -> RelaxedNeighbours {
        let whole = || {
            known
                .iter()
                .map(|(nb, p)| Box::new(self.dist_to(nb, p)) as Box<dyn Contractor + Send>)
                .collect()
        };
        let n = self.nlos_ranges_tolerated();
        if n == 0 {
            return RelaxedNeighbours::whole(whole(), q);
        }
        let upper = known
            .iter()
            .map(|(nb, p)| {
                Box::new(self.dist_within(p, upper_half(nb.d))) as Box<dyn Contractor + Send>
            })
            .collect();
        RelaxedNeighbours::split(upper, whole(), q, n)
    }

    /// One relaxed refinement with `q` tolerated, by the estimator's method; returns per
    /// neighbour whether its constraint was violated on every box left (all true if none left).
    fn relaxed_step(
        &mut self,
        known: &[(Neighbour, [Interval; 3])],
        q: usize,
    ) -> Result<Vec<bool>, PaverError> {
        if self.method == Refinement::Repave {
            self.repave_relaxed(known, q)?;
        }
        Ok(self.contract_relaxed(known, q))
    }

    /// As the plain contraction, with the neighbours relaxed: per box, a few passes of the
    /// q-relaxed intersection of the distances then the own constraints.
    fn contract_relaxed(&mut self, known: &[(Neighbour, [Interval; 3])], q: usize) -> Vec<bool> {
        let (key, mut own) = self.take_own();
        let mut nbrs = self.relaxed_neighbours(known, q);
        let mut everywhere = vec![true; known.len()];
        let mut hit = vec![false; known.len()];
        let mut before = IntervalBox::default();
        let doomed = doomed_runs(self.domain.paving.boxes(), &mut nbrs);
        let hulls = focus_hulls(self.domain.paving.boxes());
        let mut index = 0;
        // More than q parts violated on the hull of the current focus chunk: all its boxes go.
        let mut chunk_doomed = false;
        self.domain.paving.retain_mut(|b| {
            let k = index;
            index += 1;
            if doomed.get(k / RUN).copied().unwrap_or(false) {
                return false;
            }
            if k % FOCUS == 0
                && let Some(hull) = hulls.get(k / FOCUS)
            {
                chunk_doomed = !nbrs.focus(hull);
            }
            if chunk_doomed {
                return false;
            }
            hit.iter_mut().for_each(|h| *h = false);
            for _ in 0..4 {
                before.clone_from(b);
                nbrs.contract(b);
                // Violated on a box holding everything kept of this one: violated on all of it.
                for (h, v) in hit.iter_mut().zip(nbrs.last_violated()) {
                    *h |= *v;
                }
                if let Some(o) = own.as_mut() {
                    o.contract(b);
                }
                if b.is_empty() || !position_shrank(&before, b) {
                    break;
                }
            }
            let keep = !b.is_empty();
            if keep {
                for (e, h) in everywhere.iter_mut().zip(&hit) {
                    *e &= *h;
                }
            }
            keep
        });
        self.put_own((key, own));
        everywhere
    }

    /// As the plain re-paving, with the neighbours relaxed: the paver's contractor is the
    /// q-relaxed intersection of the distances then the own constraints, repeated to a fixed
    /// point as in the own solve.
    fn repave_relaxed(
        &mut self,
        known: &[(Neighbour, [Interval; 3])],
        q: usize,
    ) -> Result<(), PaverError> {
        let hull = self.domain.paving.hull().clone();
        if hull.is_empty() {
            return Ok(());
        }
        let nbrs = self.relaxed_neighbours(known, q);
        let drone = &self.scn.drones[self.index];
        let form: CspForm = self.opts.csp_form();
        let paver = self.opts.paver();
        let ratio = self.opts.fixpoint_ratio;
        let own = OwnConstraints::build(&self.scn, drone, self.which(), form, self.domain.outliers);
        self.domain.paving = match own {
            Some(own) => {
                let mut ctc = nbrs.and(own);
                if ratio > 0.0 {
                    paver.pave(&hull, &mut CtcFixpoint::new(&mut ctc, ratio).max_iter(8))?
                } else {
                    paver.pave(&hull, &mut ctc)?
                }
            }
            None => {
                let mut nbrs = nbrs;
                paver.pave(&hull, &mut nbrs)?
            }
        };
        Ok(())
    }
}

/// Restarts of one drone's cooperation an epoch ([`Estimator::restart_on_retraction`]).
/// Measured on the fault table's 4-drone rows at 20 %, 10 seeds: one restart lifts healthy
/// containment from 91.8 to 92.4 % at 1.1 ms per drone; one per neighbour gives the same
/// 92.4 % at 1.4 ms, unbounded 93.7 % at 1.9 ms (plain: 0.5 ms).
const MAX_RESTARTS: usize = 1;

/// Consecutive boxes tested together by [`doomed_runs`]: the paver emits boxes in depth-first
/// order, so a run of consecutive boxes is a small neighbourhood. Measured on 100 drones in
/// one room (99 neighbours, robust 50 %): runs of 32 cut the cooperation time by a third, 16
/// by a quarter; 8, or nested runs (64, 16, 4), cost more tests than they save.
const RUN: usize = 32;

/// Consecutive boxes whose tests are focused on their hull (`CtcQInter::focus`). Measured
/// as [`RUN`]: 8 boxes leave fewer distances undecided than 32 for one classification per 8
/// boxes (the cooperation 15 % faster than focusing on runs of 32; 4 is slower again).
const FOCUS: usize = 8;

// A focus chunk lies within one run, so that a doomed run's boxes are never tested under
// another chunk's focus (whose decisions hold only inside that chunk's hull).
const _: () = assert!(RUN.is_multiple_of(FOCUS));

/// Per run of [`RUN`] consecutive boxes, true if the relaxed intersection empties the run's
/// hull: then more than q neighbours exclude every point of the run, so of each of its boxes
/// (the relaxed intersection is monotone), and they can go without their own test. A box
/// meets more than q distances before the relaxed intersection can drop it, so one test per
/// run instead of per box saves most among many neighbours. None below two runs' worth.
fn doomed_runs(boxes: &[IntervalBox], nbrs: &mut RelaxedNeighbours) -> Vec<bool> {
    if boxes.len() < 2 * RUN {
        return Vec::new();
    }
    let doomed = boxes
        .chunks(RUN)
        .map(|run| {
            let mut hull = hull_of(run);
            // Focused on itself, the test decides most distances once, as the boxes' do.
            !nbrs.focus(&hull) || {
                nbrs.contract(&mut hull);
                hull.is_empty()
            }
        })
        .collect();
    nbrs.unfocus();
    doomed
}

/// The hull of each [`FOCUS`] consecutive boxes (none below two of them): the boxes' tests
/// are focused on it, so that a distance holding or failing on all of them is decided once.
fn focus_hulls(boxes: &[IntervalBox]) -> Vec<IntervalBox> {
    if boxes.len() < 2 * FOCUS {
        return Vec::new();
    }
    boxes.chunks(FOCUS).map(hull_of).collect()
}

fn hull_of(boxes: &[IntervalBox]) -> IntervalBox {
    let mut hull = boxes[0].clone();
    for b in &boxes[1..] {
        hull.hull_with(b);
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use setloc_ctc::{CtcDist, Term};

    /// `m` neighbours at `centres` with distance bands `[r, r + 0.1]`, `q` of them tolerated
    /// and `n` more too long (the split form when `n > 0`).
    fn relaxed(centres: &[(f64, f64, f64)], q: usize, n: usize) -> RelaxedNeighbours {
        let parts = |upper: bool| {
            centres
                .iter()
                .map(|&(cx, cy, r)| {
                    let d = Interval::new(r, r + 0.1);
                    Box::new(CtcDist::new(
                        [Term::Dim(0), Term::Dim(1)],
                        [
                            Term::Const(Interval::point(cx)),
                            Term::Const(Interval::point(cy)),
                        ],
                        Term::Const(if upper { upper_half(d) } else { d }),
                    )) as Box<dyn Contractor + Send>
                })
                .collect()
        };
        if n == 0 {
            RelaxedNeighbours::whole(parts(false), q)
        } else {
            RelaxedNeighbours::split(parts(true), parts(false), q, n)
        }
    }

    proptest! {
        /// A doomed box is one the relaxed intersection empties on its own, so dropping it
        /// untested removes no point the per-box test would keep; and a box's test focused
        /// on its neighbourhood is the unfocused one, bit for bit (the boxes tile a 4 x 4 m
        /// square, the bands are thin: runs and boxes of every kind), with too-long ranges
        /// tolerated or not.
        #[test]
        fn a_doomed_box_is_one_the_relaxed_intersection_empties(
            centres in prop::collection::vec((-3.0..3.0f64, -3.0..3.0f64, 0.5..3.0f64), 3..12),
            q in 0usize..3,
            n in 0usize..2,
            cells in 8usize..20,
        ) {
            let mut nbrs = relaxed(&centres, q, n);
            let side = 4.0 / cells as f64;
            // Depth-first-like order: row by row of a grid.
            let boxes: Vec<IntervalBox> = (0..cells * cells)
                .map(|k| {
                    let (i, j) = ((k / cells) as f64, (k % cells) as f64);
                    IntervalBox::new(&[
                        Interval::new(-2.0 + i * side, -2.0 + (i + 1.0) * side),
                        Interval::new(-2.0 + j * side, -2.0 + (j + 1.0) * side),
                    ])
                })
                .collect();
            let doomed = doomed_runs(&boxes, &mut nbrs);
            prop_assert_eq!(doomed.len(), boxes.len().div_ceil(RUN));
            let hulls = focus_hulls(&boxes);
            for (k, b) in boxes.iter().enumerate() {
                let mut c = b.clone();
                nbrs.contract(&mut c);
                if doomed[k / RUN] {
                    prop_assert!(c.is_empty(), "doomed box {:?} keeps {:?}", b, c);
                }
                // Focused on its boxes' hull, a box's test is the unfocused one, bit for bit.
                let mut f = b.clone();
                nbrs.focus(&hulls[k / FOCUS]);
                nbrs.contract(&mut f);
                nbrs.unfocus();
                prop_assert_eq!(&f, &c);
            }
        }
    }

    #[test]
    fn far_neighbours_doom_every_run_and_near_ones_none() {
        let boxes: Vec<IntervalBox> = (0..100)
            .map(|k| {
                let x = k as f64 * 0.01;
                IntervalBox::new(&[Interval::new(x, x + 0.01), Interval::new(0.0, 0.01)])
            })
            .collect();
        // Every band 10 m away: every box violates all three, q = 1.
        let mut far = relaxed(
            &[(20.0, 0.0, 10.0), (-20.0, 0.0, 10.0), (0.0, 20.0, 10.0)],
            1,
            0,
        );
        let doomed = doomed_runs(&boxes, &mut far);
        assert!(doomed.iter().all(|&d| d), "{doomed:?}");
        // Two of three bands hold every box (radius 10, centres 10 m below and above): with
        // one tolerated, nothing is doomed.
        let mut near = relaxed(
            &[(0.5, -10.0, 9.99), (0.5, 10.01, 9.99), (-30.0, 0.0, 1.0)],
            1,
            0,
        );
        assert!(doomed_runs(&boxes, &mut near).iter().all(|&d| !d));
    }
}
