//! [`solve_epoch`]: one scenario, end to end — own solves, then cooperation.

use crate::{
    Estimator, FaultyNeighbours, FleetOutcome, NlosRanges, Refinement, cooperate, neighbours_of,
};
use rayon::prelude::*;
use setloc_ctc::PaverError;
use setloc_model::csp::{DroneDomain, SolveOptions, solve_drone};
use setloc_model::result::box3;
use setloc_model::{DroneResult, ResultFile, Scenario};
use std::sync::Arc;
use std::time::Instant;

/// Options of an epoch (serializable: `setloc fleet` hands them to its node processes whole).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoopOptions {
    /// Options of the own solves (and of re-paving).
    pub solve: SolveOptions,
    /// Whether to cooperate at all.
    pub cooperate: bool,
    /// Refinement method.
    pub method: Refinement,
    /// Smallest bound movement (m) that makes a drone re-send (default 1e-4, as Codac's runs).
    pub tol: f64,
    /// Round cap (default 100).
    pub max_rounds: u32,
    /// Wrong neighbours each drone tolerates (default `Fixed(0)`: the paper's method).
    pub max_faulty_neighbours: FaultyNeighbours,
    /// Too-long ranges each drone tolerates beyond the wrong neighbours (default `Fixed(0)`).
    pub max_nlos_ranges: NlosRanges,
}

/// The wrong neighbours the command line tolerates by default: half of each drone's
/// neighbours, rounded down. A drone whose own measurements hold keeps its truth whenever
/// fewer than half of its neighbours send a wrong box or a wrong range (measured in
/// `bench/faults/`: 100 % of such drone-epochs at 0-20 % injected faults, 4 to 100 drones).
pub const DEFAULT_FAULTY_NEIGHBOURS: FaultyNeighbours = FaultyNeighbours::Percent(50);

impl CoopOptions {
    /// True for the paper's trusting cooperation: no wrong neighbour and no too-long range
    /// tolerated (every own measurement trusted too, or not: see [`Self::guarantee`]).
    pub fn trusts_neighbours(&self) -> bool {
        self.max_faulty_neighbours.is_plain() && self.max_nlos_ranges.is_none()
    }

    /// The assumption under which every drone's final domain holds its true pose, in words
    /// (printed by the commands and written to their outputs).
    pub fn guarantee(&self) -> String {
        use setloc_model::csp::MaxOutliers;
        let own = match self.solve.max_outliers {
            MaxOutliers::Fixed(0) => "the drone's own measurements hold their bounds (an \
                                      inconsistent image: its base range)"
                .to_string(),
            MaxOutliers::Fixed(q) => format!(
                "at most {q} of the drone's image points and base range are wrong, its other \
                 own measurements hold"
            ),
            MaxOutliers::Auto => "the drone's own measurements hold, but for as many as the \
                                  fewest that fit (a data-driven q: no guarantee if more are \
                                  wrong)"
                .to_string(),
        };
        if !self.cooperate {
            return format!("each domain holds the true pose if {own}");
        }
        let nbrs = match self.max_faulty_neighbours {
            FaultyNeighbours::Fixed(0) if self.max_nlos_ranges.is_none() => {
                "every neighbour's box and measured range hold (trusting cooperation, the \
                 paper's)"
                    .to_string()
            }
            FaultyNeighbours::Fixed(t) => {
                format!("at most {t} of its neighbours send a wrong box or have a wrong range")
            }
            FaultyNeighbours::Percent(p) => format!(
                "at most {p} % of its neighbours (rounded down) send a wrong box or have a \
                 wrong range"
            ),
            FaultyNeighbours::Auto => "its neighbours are right wherever they agree with it \
                                       (a data-driven count: no guarantee)"
                .to_string(),
        };
        let nlos = if self.max_nlos_ranges.is_none() {
            String::new()
        } else {
            format!(
                ", with {} more ranges allowed too long",
                self.max_nlos_ranges
            )
        };
        format!("each domain holds the true pose if {own} and {nbrs}{nlos}")
    }
}

impl Default for CoopOptions {
    fn default() -> Self {
        CoopOptions {
            solve: SolveOptions::default(),
            cooperate: true,
            method: Refinement::Contract,
            tol: 1e-4,
            max_rounds: 100,
            max_faulty_neighbours: FaultyNeighbours::Fixed(0),
            max_nlos_ranges: NlosRanges::Fixed(0),
        }
    }
}

/// The outcome of an epoch.
#[derive(Clone, Debug)]
pub struct EpochResult {
    /// One estimator per drone, in scenario order (domain after cooperation, hull before).
    pub drones: Vec<Estimator>,
    /// Cooperation statistics.
    pub outcome: FleetOutcome,
    /// Wall time of the own solves (ms, all drones, in parallel).
    pub own_ms: f64,
    /// Wall time of the cooperation (ms).
    pub coop_ms: f64,
}

impl EpochResult {
    /// Total wall time (ms).
    pub fn total_ms(&self) -> f64 {
        self.own_ms + self.coop_ms
    }

    /// The interchange result (`setloc-result/1`).
    pub fn to_result(&self, eps: f64) -> ResultFile {
        let mut r = ResultFile::new(eps, self.outcome.rounds);
        r.total_ms = self.total_ms();
        r.drones = self
            .drones
            .iter()
            .map(|e| DroneResult {
                id: e.id(),
                status: e.domain.status,
                hull: box3(&e.domain.hull3()),
                hull_before_coop: box3(&e.hull_before),
                boxes: e.domain.boxes3().filter_map(|b| box3(&b)).collect(),
                solve_ms: e.domain.solve_ms,
                max_outliers: e.domain.outliers,
                suspected_neighbours: e.suspected_neighbours().to_vec(),
                suspects_own_tracker: e.suspects_own_tracker(),
                faulty_neighbours_tolerated: (!e.is_plain())
                    .then(|| e.faulty_neighbours_tolerated()),
                nlos_ranges_tolerated: (!e.nlos_ranges().is_none())
                    .then(|| e.nlos_ranges_tolerated()),
                rejected_neighbours: e.rejected_neighbours(),
                budget_stopped: e.budget_stopped(),
            })
            .collect();
        r
    }
}

/// One estimator per drone of `scn` (in order), starting from its own `domains`, with the
/// neighbours and ranges of `scn`'s inter-distances.
pub fn estimators(
    scn: &Arc<Scenario>,
    domains: Vec<DroneDomain>,
    opts: &CoopOptions,
) -> Vec<Estimator> {
    domains
        .into_iter()
        .zip(neighbours_of(scn))
        .enumerate()
        .map(|(k, (dom, n))| {
            Estimator::new(
                scn.clone(),
                k,
                dom,
                n,
                opts.method,
                opts.solve.clone(),
                opts.tol,
            )
            .with_faulty_neighbours(opts.max_faulty_neighbours)
            .with_nlos_ranges(opts.max_nlos_ranges)
        })
        .collect()
}

/// Solves every drone of `scn` (in parallel), then runs the cooperative fixed point.
pub fn solve_epoch(scn: &Arc<Scenario>, opts: &CoopOptions) -> Result<EpochResult, PaverError> {
    let start = Instant::now();
    let domains: Vec<_> = scn
        .drones
        .par_iter()
        .map(|d| solve_drone(scn, d, &opts.solve, &[]))
        .collect::<Result<_, _>>()?;
    let own_ms = start.elapsed().as_secs_f64() * 1e3;
    let mut fleet = estimators(scn, domains, opts);
    let start = Instant::now();
    let outcome = if opts.cooperate {
        cooperate(&mut fleet, opts.max_rounds)?
    } else {
        FleetOutcome::default()
    };
    let coop_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(EpochResult {
        drones: fleet,
        outcome,
        own_ms,
        coop_ms,
    })
}
