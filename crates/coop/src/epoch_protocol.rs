//! [`EpochProtocol`]: the driving interface both protocol modes share, [`ProtocolMode`] to
//! choose one, and [`AnyProtocol`], the one a [`crate::ProtocolConfig`] asks for.

use crate::ProtocolReport;
use crate::{EagerProtocol, Estimator, Phase, PositionMsg, Protocol, ProtocolConfig};
use setloc_ctc::PaverError;
use std::time::Duration;

/// How the drones of a fleet cooperate. Every drone of a fleet must use the same mode (the
/// messages' `round` means a round in one, a sequence number in the other).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ProtocolMode {
    /// Rounds tagged on every box ([`Protocol`]): the result equals [`crate::cooperate`]'s,
    /// but every drone waits for its slowest live neighbour at every round.
    #[default]
    Rounds,
    /// Refine on each arrival ([`EagerProtocol`]): nobody waits for anybody; the result is
    /// as guaranteed but depends on the arrival order.
    Eager,
}

impl ProtocolMode {
    /// The mode's name on command lines and in reports (`rounds`, `eager`).
    pub fn name(self) -> &'static str {
        match self {
            ProtocolMode::Rounds => "rounds",
            ProtocolMode::Eager => "eager",
        }
    }
}

/// One drone's side of the cooperation for one epoch, as an I/O-free state machine: the
/// runtime ([`crate::drive`]) feeds it what arrived and the time, and publishes what it says.
pub trait EpochProtocol {
    /// Takes in one received message (any epoch, any sender, any order, any number of times).
    fn receive(&mut self, m: &PositionMsg, now: Duration);

    /// Advances as far as the messages received allow at time `now` (since the epoch
    /// started), refining `est` and appending what to publish to `out`.
    fn poll(
        &mut self,
        est: &mut Estimator,
        now: Duration,
        out: &mut Vec<PositionMsg>,
    ) -> Result<Phase, PaverError>;

    /// The report so far.
    fn report(&self) -> &ProtocolReport;
}

/// The protocol of either mode.
#[derive(Debug)]
pub enum AnyProtocol {
    /// Round mode.
    Rounds(Protocol),
    /// Eager mode.
    Eager(EagerProtocol),
}

impl AnyProtocol {
    /// Drone `id`'s protocol in `cfg.mode`, with these neighbours, for the epoch at `time`.
    pub fn new(id: u32, neighbours: &[u32], time: f64, cfg: ProtocolConfig) -> AnyProtocol {
        match cfg.mode {
            ProtocolMode::Rounds => AnyProtocol::Rounds(Protocol::new(id, neighbours, time, cfg)),
            ProtocolMode::Eager => {
                AnyProtocol::Eager(EagerProtocol::new(id, neighbours, time, cfg))
            }
        }
    }

    /// The report, at the end.
    pub fn into_report(self) -> ProtocolReport {
        match self {
            AnyProtocol::Rounds(p) => p.into_report(),
            AnyProtocol::Eager(p) => p.into_report(),
        }
    }

    fn inner(&mut self) -> &mut dyn EpochProtocol {
        match self {
            AnyProtocol::Rounds(p) => p,
            AnyProtocol::Eager(p) => p,
        }
    }
}

impl EpochProtocol for AnyProtocol {
    fn receive(&mut self, m: &PositionMsg, now: Duration) {
        self.inner().receive(m, now)
    }

    fn poll(
        &mut self,
        est: &mut Estimator,
        now: Duration,
        out: &mut Vec<PositionMsg>,
    ) -> Result<Phase, PaverError> {
        self.inner().poll(est, now, out)
    }

    fn report(&self) -> &ProtocolReport {
        match self {
            AnyProtocol::Rounds(p) => p.report(),
            AnyProtocol::Eager(p) => p.report(),
        }
    }
}
