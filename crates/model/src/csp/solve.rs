//! [`solve_drone`]: pave one drone's CSP, with the paper's inconsistency management.

use super::{AttitudeModel, Contraction, CspForm, DroneCsp, ProjectionForm, Which, dims};
use crate::{DomainStatus, DroneMeas, Scenario};
use setloc_ctc::{Combination, Contractor, CtcFixpoint, Eps, Expr, Paver, PaverError, Subpaving};
use setloc_interval::{Interval, IntervalBox};
use std::time::Instant;

/// Options of a single-drone solve.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolveOptions {
    /// Paver precision on x and y (m). Default 0.01.
    pub eps: f64,
    /// Paver precision on yaw (rad). Default: numerically equal to `eps` (a 1 cm arc at 1 m),
    /// as in the Codac reference runs.
    pub yaw_eps: f64,
    /// Paper model or tight mode.
    pub attitude: AttitudeModel,
    /// Pixel or ray form of the image constraints. `None` (default): the ray form in the
    /// paper model (faster and narrower there), the pixel form in tight mode (with the linear
    /// programs it is the tighter of the two there; figures in `bench/RESULTS.md`).
    pub projection: Option<ProjectionForm>,
    /// The contractors of every contraction. Default
    /// `Joint(Combination::LinearPrograms)`: HC4, the per-constraint mean-value forms, then
    /// all of them together, each variable bounded both ways by the row combination a linear
    /// program finds best (the tightest of the choices; `bench/RESULTS.md` has the figures).
    pub contraction: Contraction,
    /// Precision on (z, roll, pitch) in tight mode; infinite (default) never bisects them.
    #[serde(with = "crate::serde_ext::extended_f64s")]
    pub attitude_eps: [f64; 3],
    /// Box budget of each paving.
    pub max_boxes: usize,
    /// Repeat each contraction while a component shrinks by more than this fraction of its
    /// width (0: a single pass per box). Default 0.3: on Codac's drone as tight as 0.2 and
    /// cheaper, where 0.5 widens the three-landmark drone of the four-drone scenario and 0
    /// widens the hull with more boxes (figures in `bench/RESULTS.md`).
    pub fixpoint_ratio: f64,
    /// How many of the drone's own measurements (image points and the base range) may be
    /// wrong. Default `Fixed(0)`: all must hold (the paper's CSP).
    pub max_outliers: MaxOutliers,
}

/// How many of a drone's measurements may be outliers (outside their bounds), see
/// [`DroneCsp::build_relaxed`] for what counts as one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum MaxOutliers {
    /// At most this many: the domain holds the truth whenever at most `q` measurements are
    /// wrong.
    Fixed(usize),
    /// The smallest `q` for which the domain is non-empty (GOMNE, Jaulin's guaranteed
    /// outlier minimal number estimator), reported in [`DroneDomain::outliers`]: the domain
    /// holds the truth whenever at most that many measurements are wrong.
    Auto,
}

impl Default for MaxOutliers {
    fn default() -> Self {
        MaxOutliers::Fixed(0)
    }
}

impl std::str::FromStr for MaxOutliers {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "auto" {
            return Ok(MaxOutliers::Auto);
        }
        s.parse::<usize>().map(MaxOutliers::Fixed).map_err(|_| {
            format!("`{s}` is not a number of outliers: give a non-negative integer or `auto`")
        })
    }
}

impl std::fmt::Display for MaxOutliers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MaxOutliers::Fixed(q) => write!(f, "{q}"),
            MaxOutliers::Auto => f.write_str("auto"),
        }
    }
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            eps: 0.01,
            yaw_eps: 0.01,
            attitude: AttitudeModel::Constants,
            projection: None,
            contraction: Contraction::Joint(Combination::LinearPrograms),
            attitude_eps: [f64::INFINITY; 3],
            max_boxes: setloc_ctc::DEFAULT_MAX_BOXES,
            fixpoint_ratio: 0.3,
            max_outliers: MaxOutliers::default(),
        }
    }
}

impl SolveOptions {
    /// The per-dimension precision for the solver's box layout.
    pub fn eps_vec(&self) -> Eps {
        match self.attitude {
            AttitudeModel::Constants => Eps::per_dim(&[self.eps, self.eps, self.yaw_eps]),
            AttitudeModel::Shared => {
                let [z, r, p] = self.attitude_eps;
                Eps::per_dim(&[self.eps, self.eps, self.yaw_eps, z, r, p])
            }
        }
    }

    /// The constraint form these options select (defaults resolved per attitude model).
    pub fn csp_form(&self) -> CspForm {
        let tight = self.attitude == AttitudeModel::Shared;
        CspForm {
            attitude: self.attitude,
            projection: self.projection.unwrap_or(if tight {
                ProjectionForm::Pixel
            } else {
                ProjectionForm::Ray
            }),
            contraction: self.contraction,
        }
    }

    /// A paver with these options.
    pub fn paver(&self) -> Paver {
        Paver::new(self.eps_vec()).max_boxes(self.max_boxes)
    }
}

/// A drone's pose domain.
#[derive(Clone, Debug)]
pub struct DroneDomain {
    /// Drone id.
    pub id: u32,
    /// Which CSP produced the domain.
    pub status: DomainStatus,
    /// The outer subpaving, in the solver's box layout.
    pub paving: Subpaving,
    /// Altitude enclosure (the measurement, or its contraction in tight mode).
    pub z: Interval,
    /// Wall time of the solve (ms).
    pub solve_ms: f64,
    /// How many of the drone's measurements the domain allows to be wrong (the `q` of
    /// [`MaxOutliers`] used; with `Auto`, the smallest that gave a non-empty domain). 0 for a
    /// base-only fallback.
    pub outliers: usize,
}

impl DroneDomain {
    /// Bounding box of the position `(x, y, z)` (empty intervals if the domain is empty).
    pub fn position_hull(&self) -> [Interval; 3] {
        let h = self.paving.hull();
        let z = if h.len() > dims::Z {
            h[dims::Z]
        } else if self.paving.is_empty() {
            Interval::EMPTY
        } else {
            self.z
        };
        [h[dims::X], h[dims::Y], z]
    }

    /// Hull over `(x, y, yaw)`.
    pub fn hull3(&self) -> [Interval; 3] {
        let h = self.paving.hull();
        [h[dims::X], h[dims::Y], h[dims::YAW]]
    }

    /// The boxes projected on `(x, y, yaw)`.
    pub fn boxes3(&self) -> impl Iterator<Item = [Interval; 3]> + '_ {
        self.paving
            .iter()
            .map(|b| [b[dims::X], b[dims::Y], b[dims::YAW]])
    }
}

/// Solves one drone: image + base range; if that set is empty (image bounds violated), the
/// base range alone (`base_only`); if that is empty too, `empty`. A drone without image points
/// goes straight to `base_only`; without any usable measurement its domain is its prior box
/// (`base_only`, nothing contracted). `extra` constraints (cooperation) join every CSP.
pub fn solve_drone(
    scn: &Scenario,
    drone: &DroneMeas,
    opts: &SolveOptions,
    extra: &[(Expr, Interval)],
) -> Result<DroneDomain, PaverError> {
    let start = Instant::now();
    let which = if drone.image.is_empty() {
        Which::BaseOnly
    } else {
        Which::ImageAndBase
    };
    let (mut sp, mut q) = match opts.max_outliers {
        MaxOutliers::Fixed(q) => (pave_relaxed(scn, drone, opts, which, extra, None, q)?, q),
        MaxOutliers::Auto => pave_smallest_q(scn, drone, opts, which, extra)?,
    };
    let mut status = if which == Which::ImageAndBase {
        DomainStatus::Ok
    } else {
        DomainStatus::BaseOnly
    };
    if sp.is_empty() && which == Which::ImageAndBase {
        // More wrong measurements than allowed: the paper's fallback, the base range alone.
        sp = pave_which(scn, drone, opts, Which::BaseOnly, extra, None)?;
        status = DomainStatus::BaseOnly;
        q = 0;
    }
    let paving = sp;
    let status = if paving.is_empty() {
        DomainStatus::Empty
    } else {
        status
    };
    let z = if opts.attitude == AttitudeModel::Shared {
        paving.hull()[dims::Z]
    } else {
        drone.z
    };
    Ok(DroneDomain {
        id: drone.id,
        status,
        paving,
        z,
        solve_ms: start.elapsed().as_secs_f64() * 1e3,
        outliers: q,
    })
}

/// `MaxOutliers::Auto`: the paving at the smallest q that leaves it non-empty, and that q
/// (an empty paving and 0 if none does). q = m keeps the prior box (or the extra constraints'
/// set), so the search ends. The tapes are compiled once: q = 0 paves with the full contractor
/// alone (the plain CSP), each q > 0 with a fresh clone of the relaxed one — the pavings of
/// [`pave_relaxed`] at each q, bit for bit.
fn pave_smallest_q(
    scn: &Scenario,
    drone: &DroneMeas,
    opts: &SolveOptions,
    which: Which,
    extra: &[(Expr, Interval)],
) -> Result<(Subpaving, usize), PaverError> {
    let (form, fixpoint_ratio) = paving_form(opts, which, extra);
    let Some((relaxed, x0, m)) = DroneCsp::build_relaxed(scn, drone, which, form, extra, 0) else {
        // no constraint at all: the prior box, at q = 0
        return Ok((pave_relaxed(scn, drone, opts, which, extra, None, 0)?, 0));
    };
    for q in 0..=m {
        let sp = if q == 0 {
            pave_with(opts, &x0, &mut relaxed.full(), fixpoint_ratio)?
        } else {
            let mut ctc = relaxed.clone();
            ctc.set_max_violated(q);
            pave_with(opts, &x0, &mut ctc, fixpoint_ratio)?
        };
        if !sp.is_empty() {
            return Ok((sp, q));
        }
    }
    Ok((
        Subpaving::from_boxes(x0.len(), Vec::new(), Default::default()),
        0,
    ))
}

/// The CSP form and fixpoint ratio a paving of `which` (+ `extra`) uses. The arc alone is a
/// thin 2-D set paved by many small boxes: there the centred form and the fixpoint cost more
/// than they save (same boxes, twice the time), so plain HC4 is used.
fn paving_form(opts: &SolveOptions, which: Which, extra: &[(Expr, Interval)]) -> (CspForm, f64) {
    let arc_only = which == Which::BaseOnly && extra.is_empty();
    let (contraction, fixpoint_ratio) = if arc_only {
        (Contraction::Hc4, 0.0)
    } else {
        (opts.contraction, opts.fixpoint_ratio)
    };
    let form = CspForm {
        contraction,
        ..opts.csp_form()
    };
    (form, fixpoint_ratio)
}

/// Paves the CSP of `which` measurements (+ `extra`) from `x0` (default: the prior box). With no
/// constraint at all the result is `x0` itself.
pub fn pave_which(
    scn: &Scenario,
    drone: &DroneMeas,
    opts: &SolveOptions,
    which: Which,
    extra: &[(Expr, Interval)],
    x0: Option<&IntervalBox>,
) -> Result<Subpaving, PaverError> {
    pave_relaxed(scn, drone, opts, which, extra, x0, 0)
}

/// As [`pave_which`], allowing `q` of the drone's measurements to be wrong
/// ([`DroneCsp::build_relaxed`]); `q = 0` is [`pave_which`] itself.
pub fn pave_relaxed(
    scn: &Scenario,
    drone: &DroneMeas,
    opts: &SolveOptions,
    which: Which,
    extra: &[(Expr, Interval)],
    x0: Option<&IntervalBox>,
    q: usize,
) -> Result<Subpaving, PaverError> {
    let (form, fixpoint_ratio) = paving_form(opts, which, extra);
    let unconstrained = || {
        let x0 = x0
            .cloned()
            .unwrap_or_else(|| DroneCsp::initial_box(drone, opts.attitude));
        Ok(Subpaving::from_boxes(
            x0.len(),
            vec![x0],
            Default::default(),
        ))
    };
    if q > 0 {
        return match DroneCsp::build_relaxed(scn, drone, which, form, extra, q) {
            Some((mut ctc, b0, _)) => pave_with(opts, x0.unwrap_or(&b0), &mut ctc, fixpoint_ratio),
            None => unconstrained(),
        };
    }
    match DroneCsp::build(scn, drone, which, form, extra) {
        Some(mut csp) => pave_with(opts, x0.unwrap_or(&csp.x0), &mut csp.ctc, fixpoint_ratio),
        None => unconstrained(),
    }
}

/// Paves `x0` with `ctc`, wrapped in the fixpoint when `fixpoint_ratio > 0`.
fn pave_with(
    opts: &SolveOptions,
    x0: &IntervalBox,
    ctc: &mut impl Contractor,
    fixpoint_ratio: f64,
) -> Result<Subpaving, PaverError> {
    if fixpoint_ratio > 0.0 {
        let mut ctc = CtcFixpoint::new(ctc, fixpoint_ratio).max_iter(8);
        opts.paver().pave(x0, &mut ctc)
    } else {
        opts.paver().pave(x0, ctc)
    }
}
