//! One module per command; [`dispatch`] runs the parsed one.

mod demo;
mod eval;
pub mod fleet;
pub mod node;
mod replay;
mod sim;
mod solve;

use crate::cli::{Args, Command, Method, Projection, SolverArgs};
use anyhow::{Result, bail};
use setloc_coop::{CoopOptions, FaultyNeighbours, NlosRanges, Refinement};
use setloc_model::csp::{
    AttitudeModel, Combination, Contraction, MaxOutliers, ProjectionForm, SolveOptions,
};

/// What a successful command found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Every domain is non-empty (exit 0).
    Solved,
    /// Some drone's domain is empty: the data are inconsistent (exit 1).
    Inconsistent,
}

/// Runs the command of `args`.
pub fn dispatch(args: Args) -> Result<Outcome> {
    match args.command {
        Command::Solve(a) => solve::run(&a),
        Command::Sim(a) => sim::run(&a),
        Command::Eval(a) => eval::run(&a),
        Command::Demo(a) => demo::run(&a),
        Command::Replay(a) => replay::run(&a),
        Command::Node(a) => node::run(&a),
        Command::Fleet(a) => fleet::run(&a),
    }
}

/// Checks the solver flags and turns them into the cooperation options.
pub fn coop_options(s: &SolverArgs, cooperate: bool) -> Result<CoopOptions> {
    let yaw_eps = s.yaw_eps.unwrap_or(s.eps);
    for (flag, v) in [("--eps", s.eps), ("--yaw-eps", yaw_eps)] {
        if !(v.is_finite() && v > 0.0) {
            bail!("{flag} = {v}: must be finite and > 0");
        }
    }
    if !(0.0..1.0).contains(&s.fixpoint) {
        bail!("--fixpoint = {}: must be in [0, 1)", s.fixpoint);
    }
    if s.max_boxes == 0 {
        bail!("--max-boxes = 0: must be at least 1");
    }
    Ok(CoopOptions {
        solve: SolveOptions {
            eps: s.eps,
            yaw_eps,
            attitude: if s.tight {
                AttitudeModel::Shared
            } else {
                AttitudeModel::Constants
            },
            projection: s.projection.map(|p| match p {
                Projection::Ray => ProjectionForm::Ray,
                Projection::Pixel => ProjectionForm::Pixel,
            }),
            contraction: Contraction::Joint(if s.no_lp {
                Combination::LeastSquares
            } else {
                Combination::LinearPrograms
            }),
            fixpoint_ratio: s.fixpoint,
            max_boxes: s.max_boxes,
            max_outliers: if s.paper {
                MaxOutliers::Fixed(0)
            } else {
                s.max_outliers
            },
            ..Default::default()
        },
        cooperate,
        method: match s.method {
            Method::Contract => Refinement::Contract,
            Method::Repave => Refinement::Repave,
        },
        max_faulty_neighbours: if s.paper {
            FaultyNeighbours::Fixed(0)
        } else {
            s.max_faulty_neighbours
        },
        max_nlos_ranges: if s.paper {
            NlosRanges::Fixed(0)
        } else {
            s.max_nlos_ranges
        },
        ..Default::default()
    })
}

/// The median of `xs` (mean of the two middle values for an even count; 0 if empty).
pub fn median(mut xs: Vec<f64>) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    if n % 2 == 1 {
        xs[n / 2]
    } else {
        (xs[n / 2 - 1] + xs[n / 2]) / 2.0
    }
}
