//! Fault-tolerant refinement: the neighbours' distance constraints combined by a q-relaxed
//! intersection ([`CtcQInter`]), then the drone's own constraints; detection of the neighbours
//! inconsistent with the domain, and of a drone whose own image domain its neighbours refute.

use super::{Estimator, Neighbour, OwnConstraints, Refinement, position_shrank};
use setloc_ctc::{Contractor, CtcFixpoint, CtcQInter, MaxOutliers, PaverError};
use setloc_interval::{Interval, IntervalBox};
use setloc_model::DomainStatus;
use setloc_model::csp::{CspForm, Which, pave_which};

impl Estimator {
    /// One refinement tolerating wrong neighbours (as [`Estimator::faulty_neighbours`] says).
    ///
    /// If the relaxed contraction empties a domain that came from the image (status `ok`),
    /// more neighbours disagree with it than are tolerated: the drone suspects its own tracker
    /// and, as on an inconsistent image, falls back to the base distance (re-paved alone, status
    /// `base_only`) and contracts that with the neighbours.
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
            let fell_back = self.domain.status != kept.0.status;
            (
                self.domain,
                self.suspected,
                self.suspects_own,
                self.tolerated,
            ) = kept;
            if fell_back {
                self.own = None; // built for the base-only fallback: rebuilt for the domain kept
            }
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
        self.suspects_own = true;
        self.suspected.clear();
        self.domain.status = DomainStatus::BaseOnly;
        self.domain.outliers = 0; // as the own solve's fallback: the base range must hold
        self.own = None; // the own constraints are now the base distance only
        let drone = &self.scn.drones[self.index];
        self.domain.paving = pave_which(&self.scn, drone, &self.opts, Which::BaseOnly, &[], None)?;
        Ok(())
    }

    /// The relaxed neighbours (`q` of them may be wrong) over the current boxes.
    fn relaxed_neighbours(&self, known: &[(Neighbour, [Interval; 3])], q: usize) -> CtcQInter {
        CtcQInter::new(
            known
                .iter()
                .map(|(n, p)| Box::new(self.dist_to(n, p)) as Box<dyn Contractor + Send>)
                .collect(),
            MaxOutliers(q),
        )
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
        self.build_own();
        let mut own = self.own.take();
        let mut nbrs = self.relaxed_neighbours(known, q);
        let mut everywhere = vec![true; known.len()];
        let mut hit = vec![false; known.len()];
        let mut before = IntervalBox::default();
        self.domain.paving.retain_mut(|b| {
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
        self.own = own;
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
