//! Bytes from the network never panic the decoder or the verifier, whatever they are: random,
//! or a valid frame truncated, extended or with bytes changed — before the tag is checked
//! (what anyone can send) and after (re-tagged, so the body parser itself is exercised).

use proptest::prelude::*;
use setloc_wire::*;

const KEY: &[u8] = b"fuzzing fleet key, 32 bytes long";

fn key() -> FleetKey {
    FleetKey::from_bytes(KEY).unwrap()
}

fn valid_frame(seq: u64, time: f64, pos: [(f64, f64); 3]) -> (Message, Vec<u8>) {
    let m = Message {
        fleet: FleetId::new("fz").unwrap(),
        time,
        sender: 9,
        seq,
        report: Report {
            round: 3,
            pos,
            changed: true,
            last_change: 2,
            latest_change: 3,
            done: false,
        },
    };
    let f = seal_message(&key(), &m);
    (m, f)
}

/// A decoded message satisfies every documented invariant.
fn well_formed(m: &Message) -> bool {
    m.time.is_finite()
        && m.report.pos.iter().all(|&(lo, hi)| {
            (lo <= hi && lo != f64::INFINITY && hi != f64::NEG_INFINITY)
                || (lo == f64::INFINITY && hi == f64::NEG_INFINITY)
        })
}

fn interval() -> impl Strategy<Value = (f64, f64)> {
    (-1e6f64..1e6, 0f64..1e3).prop_map(|(lo, w)| (lo, lo + w))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_bytes_are_rejected_without_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        let mut v = Verifier::new(key(), FleetId::new("fz").unwrap());
        prop_assert!(v.verify(&bytes, 9).is_err());
        prop_assert_eq!(v.counts().rejected(), 1);
        if let Ok(m) = Message::decode(&bytes) {
            prop_assert!(well_formed(&m));
        }
    }

    #[test]
    fn mutated_frames_are_rejected_or_unchanged(
        seq in any::<u64>(),
        time in -1e9f64..1e9,
        pos in [interval(), interval(), interval()],
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..6),
        cut in any::<usize>(),
        tail in proptest::collection::vec(any::<u8>(), 0..4),
        retag in any::<bool>(),
    ) {
        let (m, frame) = valid_frame(seq, time, pos);
        let mut body = frame[..frame.len() - TAG_LEN].to_vec();
        for &(i, x) in &edits {
            let n = body.len();
            body[i % n] ^= x;
        }
        body.truncate(body.len() - cut % 8);
        body.extend(&tail);
        // Decoding the raw body never panics, and what decodes is well formed.
        let decoded = Message::decode(&body);
        if let Ok(d) = &decoded {
            prop_assert!(well_formed(d));
        }
        let mut f = body.clone();
        if retag {
            f.extend(key().tag(&body));
        } else {
            f.extend(&frame[frame.len() - TAG_LEN..]);
        }
        let mut v = Verifier::new(key(), FleetId::new("fz").unwrap());
        let got = v.verify(&f, 9);
        let unchanged = body == frame[..frame.len() - TAG_LEN];
        match got {
            Ok(g) => {
                // Without re-tagging only the untouched frame can pass; re-tagged, exactly
                // what decodes (and is of this fleet and sender) passes.
                prop_assert!(retag || unchanged);
                prop_assert!(well_formed(&g));
                prop_assert_eq!(Ok(g.clone()), decoded);
                if unchanged {
                    prop_assert_eq!(g, m);
                }
            }
            Err(e) => {
                prop_assert!(!unchanged || matches!(e, Reject::Replay { .. }), "{e}");
                if retag && decoded.is_err() && body.first() == Some(&VERSION) && f.len() > TAG_LEN {
                    prop_assert!(matches!(e, Reject::Malformed(_)), "{e}");
                }
            }
        }
    }

    #[test]
    fn valid_messages_round_trip(
        seq in any::<u64>(),
        time in -1e9f64..1e9,
        pos in [interval(), interval(), interval()],
    ) {
        let (m, frame) = valid_frame(seq, time, pos);
        prop_assert!(frame.len() <= MAX_FRAME);
        let mut v = Verifier::new(key(), FleetId::new("fz").unwrap());
        prop_assert_eq!(v.verify(&frame, 9), Ok(m));
    }
}
