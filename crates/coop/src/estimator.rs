//! [`Estimator`]: one drone's cooperative refinement, as pure logic.
//!
//! The plain method (the paper's) lives here; the fault-tolerant one, with its detections and
//! the fallback on a suspected tracker, in `robust`.

mod own_constraints;
mod relaxed_neighbours;
mod robust;

use own_constraints::OwnConstraints;

use crate::{FaultyNeighbours, NlosRanges};
use setloc_ctc::{Contractor, CtcDist, Expr, PaverError, Subpaving, Term};
use setloc_interval::{Interval, IntervalBox};
use setloc_model::csp::{
    AttitudeModel, Contraction, CspForm, DroneDomain, SolveOptions, Which, dims, pave_relaxed,
};
use setloc_model::{DomainStatus, Scenario};
use std::sync::Arc;

/// How a drone uses its neighbours' boxes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Refinement {
    /// The paper's method: contract every box of the subpaving with the inter-distance
    /// constraints (alternated with the drone's own constraints) and drop the empty ones (no
    /// new bisection). Cheap.
    #[default]
    Contract,
    /// Re-pave from the current hull with all own constraints and the inter-distances, then
    /// contract as `Contract` does (tighter, several times the cost).
    Repave,
}

/// A neighbour and the measured distance to it (both ends' measurements intersected).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbour {
    /// Neighbour id.
    pub id: u32,
    /// `d_kj`.
    pub d: Interval,
}

/// One drone in the cooperation: its current domain and what it knows of its neighbours.
#[derive(Clone, Debug)]
pub struct Estimator {
    /// Current pose domain.
    pub domain: DroneDomain,
    /// Hull over `(x, y, yaw)` after the own solve, before any cooperation.
    pub hull_before: [Interval; 3],
    neighbours: Vec<Neighbour>,
    method: Refinement,
    opts: SolveOptions,
    tol: f64,
    scn: Arc<Scenario>,
    index: usize,
    /// Fault injection: `[dx, dy]` (m) added to every box this drone sends (see
    /// [`Estimator::set_broadcast_offset`]).
    broadcast_offset: Option<[f64; 2]>,
    /// The drone's own constraints, re-applied to every box after the inter-distances (a box
    /// must satisfy both, and each sharpens the other): built on first use for the domain's
    /// measurements and q ([`OwnKey`]), and kept per key, so that a fallback or a restart
    /// does not compile them again.
    own: Vec<(OwnKey, Option<OwnConstraints>)>,
    faulty: FaultyNeighbours,
    nlos: NlosRanges,
    suspected: Vec<u32>,
    suspects_own: bool,
    tolerated: usize,
    rejected: bool,
    /// The own domain and tolerance the cooperation started from (robust modes only).
    start: Option<Box<(DroneDomain, usize)>>,
    /// Per neighbour, the box last used (robust modes only).
    heard: Vec<(u32, [Interval; 3])>,
    /// Restarts so far ([`Estimator::restarts`]).
    restarts: usize,
    /// After a suspected tracker, the own image domain kept beside the fallback (robust modes
    /// only, [`Estimator::keeps_own_image`]): between refinements its boxes are the last of
    /// `domain.paving`; during one they are taken out, so that no neighbour contracts them.
    own_image: Option<Subpaving>,
    /// Some paving of this drone (its own solve or a refinement) stopped at its box budget
    /// ([`Estimator::budget_stopped`]).
    budget_stopped: bool,
}

/// What the own constraints are built for: the domain's measurements and its q.
type OwnKey = (Which, usize);

/// True if a pass shrank the position part `(x, y)` of a box by more than 0.1 % of its width
/// in some dimension: the refine loops stop on this. The distances move the position only; a
/// test on the widest dimension (yaw, in radians wider than the position in metres) saw no
/// change and stopped after the first pass.
pub(crate) fn position_shrank(before: &IntervalBox, after: &IntervalBox) -> bool {
    [dims::X, dims::Y].into_iter().any(|d| {
        let w = before[d].wid();
        w - after[d].wid() > 1e-3 * w
    })
}

impl Estimator {
    /// The estimator of drone number `index` of `scn`, starting from its own `domain`.
    /// `tol` (m) is the smallest bound movement that counts as a change worth re-sending.
    pub fn new(
        scn: Arc<Scenario>,
        index: usize,
        domain: DroneDomain,
        neighbours: Vec<Neighbour>,
        method: Refinement,
        opts: SolveOptions,
        tol: f64,
    ) -> Self {
        Estimator {
            hull_before: domain.hull3(),
            budget_stopped: domain.paving.budget_stopped(),
            domain,
            neighbours,
            method,
            opts,
            tol,
            scn,
            index,
            own: Vec::new(),
            broadcast_offset: None,
            faulty: FaultyNeighbours::Fixed(0),
            nlos: NlosRanges::Fixed(0),
            suspected: Vec::new(),
            suspects_own: false,
            tolerated: 0,
            rejected: false,
            start: None,
            heard: Vec::new(),
            restarts: 0,
            own_image: None,
        }
    }

    /// Tolerates `f` wrong neighbours (default `Fixed(0)`: the paper's method).
    pub fn with_faulty_neighbours(mut self, f: FaultyNeighbours) -> Self {
        self.faulty = f;
        self.tolerated = f.tolerance(self.neighbours.len()).unwrap_or(0);
        self
    }

    /// The tolerance to wrong neighbours this drone was built with.
    pub fn faulty_neighbours(&self) -> FaultyNeighbours {
        self.faulty
    }

    /// Tolerates `n` too-long (non-line-of-sight) ranges beyond the wrong neighbours (default
    /// `Fixed(0)`: none). With any tolerated the refinement is the fault-tolerant one, even
    /// with `Fixed(0)` wrong neighbours.
    pub fn with_nlos_ranges(mut self, n: NlosRanges) -> Self {
        self.nlos = n;
        self
    }

    /// The tolerance to too-long ranges this drone was built with.
    pub fn nlos_ranges(&self) -> NlosRanges {
        self.nlos
    }

    /// The number of too-long ranges tolerated beyond the wrong neighbours: `n`, or
    /// `⌊p·m/100⌋` of its `m` neighbours.
    pub fn nlos_ranges_tolerated(&self) -> usize {
        self.nlos.tolerance(self.neighbours.len())
    }

    /// True if the refinement is the paper's plain intersection: no wrong neighbour and no
    /// too-long range tolerated.
    pub fn is_plain(&self) -> bool {
        self.faulty.is_plain() && self.nlos.is_none()
    }

    /// Neighbours (ids, ascending) whose box, with the measured distance, was inconsistent with
    /// every box of this drone's domain in some refinement: every pose kept is at a distance
    /// outside the measured range from every point of their box. Only detected when wrong
    /// neighbours or too-long ranges are tolerated (not by the plain method); cleared when the drone suspects its own
    /// tracker (the judgement was made against a domain it no longer trusts).
    pub fn suspected_neighbours(&self) -> &[u32] {
        &self.suspected
    }

    /// True if the drone's own image-based domain (status `ok`) was inconsistent with more of
    /// its neighbours than it tolerates: it then suspected its own tracker and fell back to its
    /// base distance and the neighbours (status `base_only`), keeping its image domain beside
    /// ([`Estimator::keeps_own_image`]).
    pub fn suspects_own_tracker(&self) -> bool {
        self.suspects_own
    }

    /// True if the domain holds, beside the base-distance fallback contracted with the
    /// neighbours, the own image domain the drone suspected: its boxes are the last
    /// [`Estimator::own_image_boxes`] of the paving, never contracted with the neighbours. The
    /// conflict says either the image or more neighbours than tolerated are wrong; the union
    /// keeps the truth in both cases, so a false suspicion does not lose it (nor send the
    /// neighbours a box without it).
    pub fn keeps_own_image(&self) -> bool {
        self.own_image.is_some()
    }

    /// How many of the paving's last boxes are the own image domain kept beside the fallback
    /// (0 if none, [`Estimator::keeps_own_image`]).
    pub fn own_image_boxes(&self) -> usize {
        self.own_image.as_ref().map_or(0, Subpaving::len)
    }

    /// True if, in some refinement, the neighbours' boxes left no pose even after the fallback
    /// (more of them wrong than tolerated): they were dropped and the domain kept as it was.
    /// Only with wrong neighbours tolerated (not with `Fixed(0)`, which ends empty instead).
    pub fn rejected_neighbours(&self) -> bool {
        self.rejected
    }

    /// The number of wrong neighbours the final domain tolerates: `q` with `Fixed(q)`,
    /// `⌊p·m/100⌋` of its `m` neighbours with `Percent(p)`, the largest q any refinement needed
    /// with `Auto`.
    pub fn faulty_neighbours_tolerated(&self) -> usize {
        self.tolerated
    }

    /// How many times the drone started its cooperation again from its own domain because a
    /// neighbour retracted a box (sent one not inside its previous one); robust modes only, at
    /// most once per epoch.
    pub fn restarts(&self) -> usize {
        self.restarts
    }

    /// True if a paving of this drone (its own solve, a fallback or a re-paving) stopped at
    /// its box budget: the domain is still an outer enclosure of the set, with boxes wider
    /// than eps where the work was cut short.
    pub fn budget_stopped(&self) -> bool {
        self.budget_stopped
    }

    /// Drone id.
    pub fn id(&self) -> u32 {
        self.domain.id
    }

    /// The smallest bound movement (m) that counts as a change worth re-sending.
    pub fn tol(&self) -> f64 {
        self.tol
    }

    /// Neighbours with a measured distance.
    pub fn neighbours(&self) -> &[Neighbour] {
        &self.neighbours
    }

    /// The drone's position box `(x, y, z)`: the hull of its domain.
    pub fn position(&self) -> [Interval; 3] {
        self.domain.position_hull()
    }

    /// Fault injection (a simulated faulty drone, e.g. from a dataset's `wrong_boxes`,
    /// `setloc_model::Epoch::broadcast_offset`): every box this drone sends is its position box
    /// moved by `[dx, dy]` (m). Its own domain, and what it does with its neighbours' boxes,
    /// are unchanged; `None` (the default) sends the true box.
    pub fn set_broadcast_offset(&mut self, offset: Option<[f64; 2]>) {
        self.broadcast_offset = offset;
    }

    /// The box `(x, y, z)` this drone sends its neighbours: [`Estimator::position`], moved by
    /// the broadcast offset if one is set (an empty box stays empty).
    pub fn broadcast(&self) -> [Interval; 3] {
        Self::offset_box(self.position(), self.broadcast_offset)
    }

    /// The box `(x, y, z)` moved by `offset` `[dx, dy]` (m) as a faulty drone would send it;
    /// an empty box, or `None`, is returned unchanged. Shared with the evaluation, which must
    /// judge the very box the estimator sends.
    pub fn offset_box(b: [Interval; 3], offset: Option<[f64; 2]>) -> [Interval; 3] {
        let [x, y, z] = b;
        match offset {
            Some([dx, dy]) if !x.is_empty() && !y.is_empty() => {
                [x + Interval::point(dx), y + Interval::point(dy), z]
            }
            _ => [x, y, z],
        }
    }

    /// Contracts the domain with the neighbours' position boxes `(id, box)` (unknown ids and
    /// empty boxes are ignored). Returns true if the position box moved by more than the
    /// tolerance.
    pub fn refine(&mut self, boxes: &[(u32, [Interval; 3])]) -> Result<bool, PaverError> {
        if self.domain.paving.is_empty() {
            return Ok(false);
        }
        let known: Vec<(Neighbour, [Interval; 3])> = self
            .neighbours
            .iter()
            .filter_map(|n| {
                boxes
                    .iter()
                    .find(|(id, b)| *id == n.id && b.iter().all(|i| !i.is_empty()))
                    .map(|(_, b)| (*n, *b))
            })
            .collect();
        if known.is_empty() {
            return Ok(false);
        }
        let before = self.position();
        if !self.is_plain() {
            self.set_own_image_apart();
            self.restart_on_retraction(&known);
            if !self.domain.paving.is_empty() {
                self.refine_robust(&known)?;
            }
            self.put_own_image_back();
        } else {
            match self.method {
                Refinement::Contract => self.contract(&known),
                Refinement::Repave => {
                    // Re-pave, then contract the new boxes as the `Contract` method does: the
                    // new boxes are smaller, so the contraction bites harder.
                    self.repave(&known)?;
                    self.contract(&known);
                }
            }
        }
        if self.domain.paving.is_empty() {
            self.domain.status = DomainStatus::Empty;
        }
        self.budget_stopped |= self.domain.paving.budget_stopped();
        if self.opts.attitude == AttitudeModel::Shared && !self.domain.paving.is_empty() {
            self.domain.z = self.domain.paving.hull()[dims::Z];
        }
        let after = self.position();
        Ok(before.iter().zip(after.iter()).any(|(b, a)| {
            a.is_empty()
                || (a.inf() - b.inf()).abs() > self.tol
                || (b.sup() - a.sup()).abs() > self.tol
        }))
    }

    fn z_term(&self) -> Term {
        match self.opts.attitude {
            AttitudeModel::Constants => Term::Const(self.domain.z),
            AttitudeModel::Shared => Term::Dim(dims::Z),
        }
    }

    fn which(&self) -> Which {
        if self.domain.status == DomainStatus::Ok {
            Which::ImageAndBase
        } else {
            Which::BaseOnly
        }
    }

    /// The drone's own constraints for its current domain (relaxed as its own solve was),
    /// taken out of the cache for a contraction ([`Estimator::put_own`] puts them back); built
    /// on first use for this key.
    fn take_own(&mut self) -> (OwnKey, Option<OwnConstraints>) {
        let key = (self.which(), self.domain.outliers);
        if let Some(at) = self.own.iter().position(|(k, _)| *k == key) {
            return self.own.swap_remove(at);
        }
        let drone = &self.scn.drones[self.index];
        let form = CspForm {
            // Forward-backward only: cheap per box; the centred form already ran at paving.
            contraction: Contraction::Hc4,
            ..self.opts.csp_form()
        };
        let built = OwnConstraints::build(&self.scn, drone, key.0, form, key.1);
        (key, built)
    }

    /// Returns the own constraints [`Estimator::take_own`] took to the cache.
    fn put_own(&mut self, own: (OwnKey, Option<OwnConstraints>)) {
        self.own.push(own);
    }

    /// `‖p − p_j‖ ∈ d_kj` for a neighbour `j` whose position box is `p`.
    fn dist_to(&self, n: &Neighbour, p: &[Interval; 3]) -> CtcDist<3> {
        self.dist_within(p, n.d)
    }

    /// `‖p − p_j‖ ∈ d` for a neighbour whose position box is `p`.
    fn dist_within(&self, p: &[Interval; 3], d: Interval) -> CtcDist<3> {
        CtcDist::new(
            [Term::Dim(dims::X), Term::Dim(dims::Y), self.z_term()],
            [Term::Const(p[0]), Term::Const(p[1]), Term::Const(p[2])],
            Term::Const(d),
        )
    }

    fn contract(&mut self, known: &[(Neighbour, [Interval; 3])]) {
        let (key, mut own) = self.take_own();
        let mut ctcs: Vec<CtcDist<3>> = known.iter().map(|(n, p)| self.dist_to(n, p)).collect();
        let mut before = IntervalBox::default();
        self.domain.paving.retain_mut(|b| {
            // A few passes over the neighbours: each distance can sharpen the others' effect.
            for _ in 0..4 {
                before.clone_from(b);
                for c in ctcs.iter_mut() {
                    c.contract(b);
                }
                if let Some(o) = own.as_mut() {
                    o.contract(b);
                }
                if b.is_empty() || !position_shrank(&before, b) {
                    break;
                }
            }
            !b.is_empty()
        });
        self.put_own((key, own));
    }

    fn repave(&mut self, known: &[(Neighbour, [Interval; 3])]) -> Result<(), PaverError> {
        let [x, y] = [Expr::var(dims::X), Expr::var(dims::Y)];
        let z = match self.opts.attitude {
            AttitudeModel::Constants => Expr::constant(self.domain.z),
            AttitudeModel::Shared => Expr::var(dims::Z),
        };
        let extra: Vec<(Expr, Interval)> = known
            .iter()
            .map(|(n, p)| {
                (
                    (&x - p[0]).sqr() + (&y - p[1]).sqr() + (&z - p[2]).sqr(),
                    (n.d & Interval::POSITIVE).sqr(),
                )
            })
            .collect();
        let which = self.which();
        let hull = self.domain.paving.hull().clone();
        let drone = &self.scn.drones[self.index];
        self.domain.paving = pave_relaxed(
            &self.scn,
            drone,
            &self.opts,
            which,
            &extra,
            Some(&hull),
            self.domain.outliers,
        )?;
        Ok(())
    }
}
