//! # setloc-coop — cooperative localisation by position-box exchange
//!
//! The paper's second step (Section 3.2): each drone contracts its own pose domain with the
//! inter-drone distances `d_kj = ‖p_k − p_j‖`, using the position boxes `[p_j]` its neighbours
//! send; a drone whose box shrank re-sends it; the fleet iterates to a fixed point.
//!
//! * [`Estimator`]: one drone's pure logic — its domain, its measured ranges to neighbours,
//!   [`Estimator::refine`] with a neighbour's box. No I/O, no clock. What it sends is
//!   [`Estimator::broadcast`]: its position box, moved by an offset when a simulated fault is
//!   injected ([`Estimator::set_broadcast_offset`], from a dataset's `wrong_boxes`); its own
//!   domain never sees the offset.
//! * [`cooperate`]: the synchronous, deterministic fixed point over a fleet (round `r` uses the
//!   boxes of round `r − 1`), used by `setloc solve` and the evaluation (`setloc-eval`).
//! * [`Protocol`]: one drone's side of the asynchronous cooperation as a state machine (no I/O,
//!   no clock): messages and the time in, refinements and messages to publish out; silent
//!   neighbours dropped and reported, boxes of earlier epochs dropped, re-publication against
//!   loss, end at quiescence or deadline. Boxes carry their round, so it reproduces
//!   [`cooperate`] exactly whatever the loss, duplication or reordering.
//! * [`EagerProtocol`]: the same interface ([`EpochProtocol`]) without rounds — refine on
//!   each arrival with the intersection of every box each neighbour sent, publish when the
//!   own box moved, finish at quiescence; nobody waits for a slow neighbour, and the result,
//!   as guaranteed, depends on the arrival order. [`ProtocolMode`] in [`ProtocolConfig`]
//!   chooses ([`AnyProtocol`]); rounds are the default.
//! * [`Transport`], [`drive`], [`run_protocol`], [`run_actors`]: the protocol over any
//!   transport — one drone ([`drive`]: a `setloc node` process over Zenoh) or a fleet on
//!   threads. [`ChannelBus`] is the in-process transport, with injectable loss, duplication,
//!   reordering and delay ([`Faults`]); [`Lossy`] loses a share of any transport's messages.
//! * [`solve_epoch`]: own solves (in parallel) then cooperation, for one scenario.
//! * [`FaultyNeighbours`] (`CoopOptions::max_faulty_neighbours`): fault-tolerant
//!   cooperation. Each neighbour's box with its measured distance is one constraint; with `q`
//!   tolerated, a drone combines them by a q-relaxed intersection (`setloc_ctc::CtcQInter`,
//!   also inside the re-paving), so up to `q` wrong neighbours neither empty nor corrupt its
//!   domain, and a healthy drone does not pass their damage on. The estimator reports the
//!   neighbours inconsistent with its domain, and suspects its own tracker (falling back to
//!   base distance plus neighbours, the image domain kept beside: the conflict may be the
//!   neighbours' fault) when its image domain is inconsistent with more than `q`.
//! * [`NlosRanges`] (`CoopOptions::max_nlos_ranges`): too-long (non-line-of-sight) ranges
//!   tolerated beyond the wrong neighbours. A range that errs long breaks only the lower half
//!   `dist ≥ lo` of its constraint: a drone keeps the poses at which at most `q` upper halves
//!   `dist ≤ hi` and at most `q + n` constraints in all fail.
//!
//! Per-drone cost depends on the number of neighbours, never on the fleet size.

mod actor;
mod bus;
mod eager;
mod epoch;
mod epoch_protocol;
mod estimator;
mod faulty;
mod fleet;
mod liveness;
mod lossy;
mod message;
mod nlos;
mod protocol;
mod republish;
mod transport;

pub use actor::{ActorError, drive, run_actors, run_fleet, run_protocol};
pub use bus::{ChannelBus, Faults};
pub use eager::EagerProtocol;
pub use epoch::{CoopOptions, DEFAULT_FAULTY_NEIGHBOURS, EpochResult, estimators, solve_epoch};
pub use epoch_protocol::{AnyProtocol, EpochProtocol, ProtocolMode};
pub use estimator::{Estimator, Neighbour, Refinement};
pub use faulty::FaultyNeighbours;
pub use fleet::{FleetOutcome, cooperate, neighbours_of};
pub use lossy::Lossy;
pub use message::PositionMsg;
pub use nlos::NlosRanges;
pub use protocol::{Phase, Protocol, ProtocolConfig, ProtocolReport};
pub use republish::Republisher;
pub use transport::Transport;
