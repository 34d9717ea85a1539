//! [`Verifier`]: what one receiving drone accepts, and the count of what it rejected.

use crate::{DecodeError, FleetId, FleetKey, Message, TAG_LEN, VERSION};
use std::collections::{HashMap, VecDeque};

/// Epochs remembered per sender for replay detection. A message from an epoch older than all
/// of them is rejected: nothing remembered proves it fresh.
pub const EPOCHS_KEPT: usize = 4;

/// Why a frame was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Reject {
    /// Bytes that are no valid message (checked before the tag when the version is wrong or the
    /// frame is too short, after it otherwise).
    #[error("malformed: {0}")]
    Malformed(DecodeError),
    /// A format version this node does not speak.
    #[error("format version {got}, expected {VERSION}")]
    WrongVersion {
        /// Version byte found.
        got: u8,
    },
    /// The tag does not match: the sender lacks the fleet key, or the bytes were altered.
    #[error("bad HMAC tag (sender without the fleet key, or altered bytes)")]
    BadMac,
    /// Authenticated, but for another fleet sharing the key.
    #[error("message of fleet {got:?}, this node is in fleet {want:?}")]
    WrongFleet {
        /// Fleet found.
        got: String,
        /// This node's fleet.
        want: String,
    },
    /// The message names a sender other than the one whose channel carried it.
    #[error("message claims sender {claimed} but arrived on drone {channel}'s channel")]
    Spoofed {
        /// Sender id in the message.
        claimed: u32,
        /// Id of the channel (key expression) it arrived on.
        channel: u32,
    },
    /// Sequence number not above the last accepted from that sender in that epoch, or an epoch
    /// older than every remembered one.
    #[error("replay from drone {sender}: seq {seq} at t = {time} (last accepted: {last:?})")]
    Replay {
        /// Sender id.
        sender: u32,
        /// Epoch time.
        time: f64,
        /// Sequence number found.
        seq: u64,
        /// Last sequence number accepted from that sender in that epoch (None: epoch too old).
        last: Option<u64>,
    },
}

/// Frames accepted and rejected per reason, since the verifier was made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Accepted.
    pub accepted: u64,
    /// [`Reject::Malformed`].
    pub malformed: u64,
    /// [`Reject::WrongVersion`].
    pub wrong_version: u64,
    /// [`Reject::BadMac`].
    pub bad_mac: u64,
    /// [`Reject::WrongFleet`].
    pub wrong_fleet: u64,
    /// [`Reject::Spoofed`].
    pub spoofed: u64,
    /// [`Reject::Replay`].
    pub replay: u64,
}

impl Counts {
    /// All rejections.
    pub fn rejected(&self) -> u64 {
        self.malformed
            + self.wrong_version
            + self.bad_mac
            + self.wrong_fleet
            + self.spoofed
            + self.replay
    }

    fn count(&mut self, r: &Reject) {
        *match r {
            Reject::Malformed(_) => &mut self.malformed,
            Reject::WrongVersion { .. } => &mut self.wrong_version,
            Reject::BadMac => &mut self.bad_mac,
            Reject::WrongFleet { .. } => &mut self.wrong_fleet,
            Reject::Spoofed { .. } => &mut self.spoofed,
            Reject::Replay { .. } => &mut self.replay,
        } += 1;
    }
}

/// One receiving drone's checks. Order: size and version (cheap, no key), tag, then the body
/// is parsed — so bytes from a node without the key never reach the parser — then fleet,
/// sender against channel, freshness.
#[derive(Debug)]
pub struct Verifier {
    key: FleetKey,
    fleet: FleetId,
    /// Per sender, at most [`EPOCHS_KEPT`] `(epoch time, last accepted seq)`.
    last: HashMap<u32, VecDeque<(f64, u64)>>,
    counts: Counts,
}

impl Verifier {
    /// A verifier for messages of `fleet` keyed with `key`.
    pub fn new(key: FleetKey, fleet: FleetId) -> Verifier {
        Verifier {
            key,
            fleet,
            last: HashMap::new(),
            counts: Counts::default(),
        }
    }

    /// Checks `frame`, received on drone `channel`'s channel (the id of the key expression it
    /// was published on), and returns its message if accepted. Counts the outcome.
    pub fn verify(&mut self, frame: &[u8], channel: u32) -> Result<Message, Reject> {
        let r = self.check(frame, channel);
        match &r {
            Ok(_) => self.counts.accepted += 1,
            Err(e) => self.counts.count(e),
        }
        r
    }

    /// Counts so far.
    pub fn counts(&self) -> Counts {
        self.counts
    }

    fn check(&mut self, frame: &[u8], channel: u32) -> Result<Message, Reject> {
        if frame.len() <= TAG_LEN {
            return Err(Reject::Malformed(DecodeError::TooShort {
                len: frame.len(),
            }));
        }
        if frame[0] != VERSION {
            return Err(Reject::WrongVersion { got: frame[0] });
        }
        let (body, tag) = frame.split_at(frame.len() - TAG_LEN);
        if !self.key.check(body, tag) {
            return Err(Reject::BadMac);
        }
        let msg = Message::decode(body).map_err(Reject::Malformed)?;
        if msg.fleet != self.fleet {
            return Err(Reject::WrongFleet {
                got: msg.fleet.as_str().to_owned(),
                want: self.fleet.as_str().to_owned(),
            });
        }
        if msg.sender != channel {
            return Err(Reject::Spoofed {
                claimed: msg.sender,
                channel,
            });
        }
        self.fresh(&msg)?;
        Ok(msg)
    }

    /// Accepts `msg`'s sequence number if it is above the last one of its sender and epoch.
    fn fresh(&mut self, msg: &Message) -> Result<(), Reject> {
        let replay = |last| Reject::Replay {
            sender: msg.sender,
            time: msg.time,
            seq: msg.seq,
            last,
        };
        let epochs = self.last.entry(msg.sender).or_default();
        if let Some(e) = epochs.iter_mut().find(|e| e.0 == msg.time) {
            if msg.seq <= e.1 {
                return Err(replay(Some(e.1)));
            }
            e.1 = msg.seq;
            return Ok(());
        }
        if epochs.len() == EPOCHS_KEPT {
            if epochs.iter().all(|e| msg.time < e.0) {
                return Err(replay(None));
            }
            // Forget the oldest epoch.
            let oldest = (0..epochs.len())
                .min_by(|&a, &b| epochs[a].0.total_cmp(&epochs[b].0))
                .expect("window is full");
            epochs.remove(oldest);
        }
        epochs.push_back((msg.time, msg.seq));
        Ok(())
    }
}
