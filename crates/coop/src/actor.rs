//! The runtime of either protocol mode ([`EpochProtocol`]): [`drive`] one drone over its
//! transport (a thread, a process), [`run_protocol`] a whole fleet on threads ([`run_fleet`]
//! with any protocol), [`run_actors`] the older interface.

use crate::{
    AnyProtocol, EpochProtocol, Estimator, FleetOutcome, Phase, PositionMsg, ProtocolConfig,
    ProtocolReport, Transport,
};
use setloc_ctc::PaverError;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Why an actor run failed.
#[derive(Debug, thiserror::Error)]
pub enum ActorError {
    /// A drone's refinement failed.
    #[error("drone {id}: {source}")]
    Paver {
        /// Drone id.
        id: u32,
        /// Cause.
        source: PaverError,
    },
    /// The fleet did not reach its fixed point in time (e.g. a link that loses everything).
    #[error(
        "drone {id} still waiting for round {round} after {secs:.1} s (network too lossy or a neighbour died)"
    )]
    Timeout {
        /// Drone id.
        id: u32,
        /// Round it waited for.
        round: u32,
        /// Time waited.
        secs: f64,
    },
}

/// Polling pause of an idle drone: it doubles while nothing happens, so that a fleet of
/// threads waiting on a network does not take the CPU from the network stack's own threads
/// (16 drones polling every 50 us made each Zenoh delivery cost milliseconds).
const IDLE_MIN: Duration = Duration::from_micros(50);
const IDLE_MAX: Duration = Duration::from_millis(1);

/// Runs `proto` for drone `est` over `t` until the epoch ends for it. `start` is the epoch's
/// start on the caller's clock (the protocol's times are measured from it).
pub fn drive<T: Transport + ?Sized, P: EpochProtocol + ?Sized>(
    est: &mut Estimator,
    t: &mut T,
    proto: &mut P,
    start: Instant,
) -> Result<(), PaverError> {
    drive_until(est, t, proto, start, |p| p == Phase::Finished)
}

/// [`drive`], stopping at the first phase for which `stop` holds.
fn drive_until<T: Transport + ?Sized, P: EpochProtocol + ?Sized>(
    est: &mut Estimator,
    t: &mut T,
    proto: &mut P,
    start: Instant,
    mut stop: impl FnMut(Phase) -> bool,
) -> Result<(), PaverError> {
    let (mut inbox, mut outbox): (Vec<PositionMsg>, Vec<PositionMsg>) = (Vec::new(), Vec::new());
    let mut idle = IDLE_MIN;
    loop {
        inbox.clear();
        t.drain(&mut inbox);
        let now = start.elapsed();
        for m in &inbox {
            proto.receive(m, now);
        }
        outbox.clear();
        let phase = proto.poll(est, now, &mut outbox)?;
        for m in &outbox {
            t.publish(m);
        }
        if stop(phase) {
            return Ok(());
        }
        if inbox.is_empty() && outbox.is_empty() {
            std::thread::sleep(idle);
            idle = (idle * 2).min(IDLE_MAX);
        } else {
            idle = IDLE_MIN;
        }
    }
}

/// Runs `fleet[k]` on its own thread over `transports[k]`, each with its own protocol for
/// the epoch at `time` in `cfg.mode` ([`AnyProtocol`]); returns each drone's report (in fleet
/// order). A drone whose domain is final keeps answering until every drone's is (all in one
/// process, that is known: no `linger` needed).
pub fn run_protocol<T: Transport>(
    fleet: &mut [Estimator],
    transports: Vec<T>,
    time: f64,
    cfg: &ProtocolConfig,
) -> Result<Vec<ProtocolReport>, ActorError> {
    run_fleet(fleet, transports, |e: &Estimator, nbrs: &[u32]| {
        AnyProtocol::new(e.id(), nbrs, time, *cfg)
    })
}

/// [`run_protocol`] with the protocol `make(estimator, neighbour ids)` builds for each drone
/// (e.g. one wrapped to simulate a slow drone). The fleet stops once every drone is past
/// [`Phase::Running`] at the same time (an eager drone may go back to running when a box
/// still moves it) or has finished.
pub fn run_fleet<T, P, F>(
    fleet: &mut [Estimator],
    transports: Vec<T>,
    make: F,
) -> Result<Vec<ProtocolReport>, ActorError>
where
    T: Transport,
    P: EpochProtocol + Send,
    F: Fn(&Estimator, &[u32]) -> P + Sync,
{
    let start = Instant::now();
    let n = fleet.len();
    let converged = AtomicUsize::new(0);
    let results: Vec<Result<ProtocolReport, ActorError>> = std::thread::scope(|s| {
        let handles: Vec<_> = fleet
            .iter_mut()
            .zip(transports)
            .map(|(est, mut t)| {
                let (converged, make) = (&converged, &make);
                s.spawn(move || {
                    let id = est.id();
                    let nbrs: Vec<u32> = est.neighbours().iter().map(|n| n.id).collect();
                    let mut proto = make(est, &nbrs);
                    let mut counted = false;
                    let r = drive_until(est, &mut t, &mut proto, start, |p| {
                        let past = p != Phase::Running;
                        if past != counted {
                            counted = past;
                            if past {
                                converged.fetch_add(1, Ordering::SeqCst);
                            } else {
                                converged.fetch_sub(1, Ordering::SeqCst);
                            }
                        }
                        p == Phase::Finished || (counted && converged.load(Ordering::SeqCst) == n)
                    });
                    if !counted {
                        // Failed, or finished while running: the others must not wait for it.
                        converged.fetch_add(1, Ordering::SeqCst);
                    }
                    r.map_err(|source| ActorError::Paver { id, source })?;
                    Ok(proto.report().clone())
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("actor thread panicked"))
            .collect()
    });
    results.into_iter().collect()
}

/// Runs `fleet[k]` as an actor on its own thread, talking only through `transports[k]`: the
/// [`crate::Protocol`] (round mode) with `max_rounds`, `diameter` (a bound on the communication graph's diameter;
/// the fleet size always is one) and `timeout` as the deadline, no neighbour dropped before
/// it. The result equals [`crate::cooperate`]'s, whatever the loss, duplication or
/// reordering of the transport; a deadline reached is an error. The epoch time is 0: give it
/// fresh transports per epoch, or use [`run_protocol`] with each epoch's time (a persistent
/// link still carries the previous epoch's messages).
pub fn run_actors<T: Transport>(
    fleet: &mut [Estimator],
    transports: Vec<T>,
    max_rounds: u32,
    diameter: u32,
    timeout: Duration,
) -> Result<FleetOutcome, ActorError> {
    let cfg = ProtocolConfig {
        max_rounds,
        diameter,
        silence: timeout,
        join: timeout,
        deadline: timeout,
        ..ProtocolConfig::default()
    };
    let reports = run_protocol(fleet, transports, 0.0, &cfg)?;
    let mut out = FleetOutcome::default();
    for (e, r) in fleet.iter().zip(&reports) {
        if r.deadline_hit {
            return Err(ActorError::Timeout {
                id: e.id(),
                round: r.rounds + 1,
                secs: r.converged_at.as_secs_f64(),
            });
        }
        out.rounds = out.rounds.max(r.rounds);
        out.messages += r.published;
        out.truncated |= r.truncated;
    }
    Ok(out)
}
