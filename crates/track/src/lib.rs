//! # setloc-track — a guaranteed state over time
//!
//! One job: keep a set that holds a body's true position while its measurements arrive one at
//! a time, each at its own instant, with the body moving between them.
//!
//! * [`SpeedBound`]: the motion model — a bound on each velocity component carries a box from
//!   one instant to another, either way in time (`|p(s) − p(t)| ≤ v·|s − t|` per axis). A
//!   neighbour's box stamped at `t_b` is used at `t` grown by this bound over its age `|t − t_b|`
//!   ([`SpeedBound::grow`]): the rule for late boxes.
//! * [`ErrorBound`]: one measurement kind's error interval (measured − true) with the Gaussian
//!   statistics of its calibration errors (for a filter run beside); [`ErrorBound::distance`]
//!   the distance interval of a range with a lever-arm slack.
//! * [`Tracker`]: the box of one body over time. Each measurement is kept as a constraint on
//!   the position at its own time in a short window; a correction carries the window to the
//!   present with the speed bound and takes the q-relaxed intersection (`CtcQInter`) of the
//!   previous box grown since, the latest height and the window's ranges, within the prior
//!   box, which always holds. With at most `q` parts wrong the box holds the truth.
//! * [`Correction`] and [`CorrectionStats`]: what each correction assumed and whether the
//!   assumption failed (the requested `q` emptied the set, so it was raised, or the
//!   correction skipped), counted per track: the one statistics type of every tracker.
//!
//! * [`StateMsg`], [`Inbox`], [`Wait`]: boxes exchanged between trackers, tagged with the
//!   step they hold after, and what a tracker fed by messages waits for.
//!
//! * [`BoxVsTruth`]: a horizontal box against the truth (widths, centre error, inside): the
//!   figures of merit of the epoch evaluation and of a replay, computed in one place.
//!
//! Nothing here knows a dataset layout: adapters turn a recording's rows into
//! [`Measurement`]s.

mod bound;
mod exchange;
mod metrics;
mod motion;
mod stats;
mod tracker;

pub use bound::{ErrorBound, lever_reach};
pub use exchange::{Inbox, Mailbox, StateMsg, Wait};
pub use metrics::BoxVsTruth;
pub use motion::SpeedBound;
pub use stats::{Correction, CorrectionStats};
pub use tracker::{Measurement, Tracker, TrackerOptions};
