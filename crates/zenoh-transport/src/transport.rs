//! [`ZenohTransport`]: one drone's authenticated link to its neighbours over Zenoh.

use crate::{ConfigError, PeerConfig, box_key, from_report, parse_box_key, to_report};
use setloc_coop::{PositionMsg, Transport};
use setloc_wire::{Counts, FleetId, FleetKey, MAX_FRAME, Reject, Sealer, Verifier};
use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use zenoh::Session;
use zenoh::Wait;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::sample::Locality;

/// Frames queued between Zenoh's callback and `drain`; more are dropped (and counted), so
/// that a flood cannot grow memory or block Zenoh's runtime.
const QUEUE: usize = 4096;

/// Rejections kept for the report (the counts keep the rest).
const RECENT: usize = 16;

/// Why a link could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum ZenohError {
    /// The peer configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Zenoh failed to open a session, or to declare the publisher or a subscriber.
    #[error("zenoh: {what}: {reason}")]
    Zenoh {
        /// What was being done.
        what: String,
        /// Zenoh's message.
        reason: String,
    },
}

fn zerr(what: impl Into<String>) -> impl FnOnce(zenoh::Error) -> ZenohError {
    let what = what.into();
    move |e| ZenohError::Zenoh {
        what,
        reason: e.to_string(),
    }
}

/// What went through one link, for the per-epoch report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Traffic {
    /// Frames published.
    pub sent: u64,
    /// Bytes published (frames, without Zenoh's framing).
    pub sent_bytes: u64,
    /// Frames received (before verification).
    pub received: u64,
    /// Bytes received.
    pub received_bytes: u64,
    /// Verified frames of another epoch time than the link's (delivered: the protocol drops
    /// earlier ones and learns from later ones that their sender has moved on).
    pub other_epoch: u64,
    /// Frames dropped because the queue to `drain` was full.
    pub overflow: u64,
    /// Samples on a key that is no drone's box key of this fleet.
    pub bad_key: u64,
    /// Publications Zenoh refused.
    pub publish_errors: u64,
}

/// Counters the Zenoh callback updates (it runs on Zenoh's threads).
#[derive(Default)]
struct Shared {
    overflow: AtomicU64,
    bad_key: AtomicU64,
}

/// One drone's link: publishes on `setloc/<fleet>/<id>/box`, receives from its neighbours'
/// keys, verifies everything it receives.
///
/// Every verified message is delivered with its epoch time (the protocol decides what a box
/// of another epoch is worth); those of another time than [`set_time`](Self::set_time)'s are
/// counted.
pub struct ZenohTransport {
    session: Session,
    owns_session: bool,
    publisher: Publisher<'static>,
    _subscribers: Vec<Subscriber<()>>,
    rx: Receiver<(u32, Vec<u8>)>,
    shared: Arc<Shared>,
    sealer: Sealer,
    verifier: Verifier,
    time: f64,
    frame: Vec<u8>,
    traffic: Traffic,
    recent: VecDeque<(u32, Reject)>,
}

impl ZenohTransport {
    /// Opens a Zenoh session with `peer` and the link of drone `id` on it. `neighbours`: the
    /// drones to hear (None: every drone of the fleet).
    pub fn open(
        peer: &PeerConfig,
        fleet: FleetId,
        id: u32,
        key: FleetKey,
        neighbours: Option<&[u32]>,
    ) -> Result<ZenohTransport, ZenohError> {
        let config = peer.to_zenoh()?;
        let session = zenoh::open(config)
            .wait()
            .map_err(zerr(format!("opening drone {id}'s session")))?;
        let mut t = ZenohTransport::on_session(session, fleet, id, key, neighbours)?;
        t.owns_session = true;
        Ok(t)
    }

    /// The link of drone `id` on an open session (which the caller may use for other topics;
    /// it is not closed with the link).
    pub fn on_session(
        session: Session,
        fleet: FleetId,
        id: u32,
        key: FleetKey,
        neighbours: Option<&[u32]>,
    ) -> Result<ZenohTransport, ZenohError> {
        let own = box_key(&fleet, id);
        let publisher = session
            .declare_publisher(own.clone())
            // Small frames, latency-bound rounds: send each at once rather than batching.
            .express(true)
            .wait()
            .map_err(zerr(format!("declaring publisher {own}")))?;
        let (tx, rx) = sync_channel(QUEUE);
        let shared = Arc::new(Shared::default());
        let selectors: Vec<String> = match neighbours {
            Some(ids) => ids.iter().map(|&j| box_key(&fleet, j)).collect(),
            None => vec![crate::fleet_selector(&fleet)],
        };
        let mut subscribers = Vec::with_capacity(selectors.len());
        for sel in selectors {
            let cb = callback(fleet.clone(), tx.clone(), shared.clone());
            let sub = session
                .declare_subscriber(sel.clone())
                .allowed_origin(Locality::Remote)
                .callback(cb)
                .wait()
                .map_err(zerr(format!("declaring subscriber {sel}")))?;
            subscribers.push(sub);
        }
        Ok(ZenohTransport {
            session,
            owns_session: false,
            publisher,
            _subscribers: subscribers,
            rx,
            shared,
            sealer: Sealer::new(key.clone(), fleet.clone(), id),
            verifier: Verifier::new(key, fleet),
            time: 0.0,
            frame: Vec::with_capacity(MAX_FRAME),
            traffic: Traffic::default(),
            recent: VecDeque::new(),
        })
    }

    /// Sets the current epoch time (messages are sealed with their own time; this one only
    /// sorts what arrives into this epoch's and other epochs').
    pub fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    /// The epoch time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// This drone's id.
    pub fn id(&self) -> u32 {
        self.sealer.sender()
    }

    /// The Zenoh session (for other topics, liveliness, diagnostics).
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// Frames accepted and rejected per reason (frames still queued are not counted yet).
    pub fn rejections(&self) -> Counts {
        self.verifier.counts()
    }

    /// The latest rejections (at most 16): the id of the key each arrived on, and why.
    pub fn recent_rejections(&self) -> impl Iterator<Item = &(u32, Reject)> {
        self.recent.iter()
    }

    /// Traffic so far.
    pub fn traffic(&self) -> Traffic {
        Traffic {
            overflow: self.shared.overflow.load(Ordering::Relaxed),
            bad_key: self.shared.bad_key.load(Ordering::Relaxed),
            ..self.traffic
        }
    }

    /// Publishes a frame as it is (tests and tools that replay or forge traffic; the drone's
    /// own messages go through [`Transport::publish`]).
    pub fn publish_raw(&mut self, frame: &[u8]) -> Result<(), ZenohError> {
        self.publisher
            .put(frame)
            .wait()
            .map_err(zerr(format!("publishing on {}", self.publisher.key_expr())))
    }
}

/// The subscriber callback: queue the frame with the id of the key it came on.
fn callback(
    fleet: FleetId,
    tx: SyncSender<(u32, Vec<u8>)>,
    shared: Arc<Shared>,
) -> impl Fn(zenoh::sample::Sample) + Send + Sync + 'static {
    move |sample| {
        let Some(channel) = parse_box_key(&fleet, sample.key_expr().as_str()) else {
            shared.bad_key.fetch_add(1, Ordering::Relaxed);
            return;
        };
        let bytes = sample.payload().to_bytes();
        // No valid frame is longer: keep one byte more, so that the verifier still rejects it.
        let frame = bytes[..bytes.len().min(MAX_FRAME + 1)].to_vec();
        if let Err(TrySendError::Full(_)) = tx.try_send((channel, frame)) {
            shared.overflow.fetch_add(1, Ordering::Relaxed);
        }
    }
}

impl Transport for ZenohTransport {
    fn publish(&mut self, msg: &PositionMsg) {
        self.sealer
            .seal_into(msg.time, &to_report(msg), &mut self.frame);
        match self.publisher.put(self.frame.as_slice()).wait() {
            Ok(()) => {
                self.traffic.sent += 1;
                self.traffic.sent_bytes += self.frame.len() as u64;
            }
            Err(_) => self.traffic.publish_errors += 1,
        }
    }

    fn drain(&mut self, out: &mut Vec<PositionMsg>) {
        while let Ok((channel, frame)) = self.rx.try_recv() {
            self.traffic.received += 1;
            self.traffic.received_bytes += frame.len() as u64;
            match self.verifier.verify(&frame, channel) {
                Ok(m) => {
                    if m.time != self.time {
                        self.traffic.other_epoch += 1;
                    }
                    out.push(from_report(m.sender, m.time, &m.report));
                }
                Err(e) => {
                    if self.recent.len() == RECENT {
                        self.recent.pop_front();
                    }
                    self.recent.push_back((channel, e));
                }
            }
        }
    }
}

impl Drop for ZenohTransport {
    fn drop(&mut self) {
        if self.owns_session {
            // Closing says goodbye to the peers at once instead of letting their leases expire.
            let _ = self.session.close().wait();
        }
    }
}
