//! What a receiving drone rejects, and that it counts each reason.

use setloc_wire::*;

const KEY: &[u8] = b"the fleet key, 28 bytes long";

fn report(round: u32) -> Report {
    Report {
        round,
        pos: [(0.0, 1.0), (2.0, 3.0), (-0.5, 0.5)],
        changed: round == 0,
        last_change: 0,
        latest_change: 0,
        done: false,
    }
}

fn fleet(s: &str) -> FleetId {
    FleetId::new(s).unwrap()
}

fn key() -> FleetKey {
    FleetKey::from_bytes(KEY).unwrap()
}

fn verifier() -> Verifier {
    Verifier::new(key(), fleet("f1"))
}

#[test]
fn fresh_messages_pass_and_replays_are_rejected_per_epoch() {
    let mut v = verifier();
    let mut s = Sealer::with_first_seq(key(), fleet("f1"), 7, 10);
    let a = s.seal(1.0, &report(0));
    let b = s.seal(1.0, &report(1));
    assert_eq!(v.verify(&a, 7).unwrap().seq, 10);
    assert_eq!(v.verify(&b, 7).unwrap().report.round, 1);
    // The same frame again, and an older one after a newer.
    assert_eq!(
        v.verify(&b, 7),
        Err(Reject::Replay {
            sender: 7,
            time: 1.0,
            seq: 11,
            last: Some(11)
        })
    );
    assert!(matches!(
        v.verify(&a, 7),
        Err(Reject::Replay { seq: 10, .. })
    ));
    // A new epoch starts its own count; the old epoch's count stays.
    let c = s.seal(2.0, &report(0));
    assert!(v.verify(&c, 7).is_ok());
    assert!(matches!(v.verify(&b, 7), Err(Reject::Replay { .. })));
    // Another sender has its own count.
    let mut other = Sealer::with_first_seq(key(), fleet("f1"), 8, 0);
    assert!(v.verify(&other.seal(1.0, &report(0)), 8).is_ok());
    let n = v.counts();
    assert_eq!((n.accepted, n.replay, n.rejected()), (4, 3, 3));
}

#[test]
fn epochs_older_than_the_window_are_rejected() {
    let mut v = verifier();
    let mut s = Sealer::with_first_seq(key(), fleet("f1"), 1, 0);
    let old = s.seal(0.0, &report(0));
    let frames: Vec<Vec<u8>> = (1..=EPOCHS_KEPT)
        .map(|t| s.seal(t as f64, &report(0)))
        .collect();
    for f in &frames {
        assert!(v.verify(f, 1).is_ok());
    }
    assert_eq!(
        v.verify(&old, 1),
        Err(Reject::Replay {
            sender: 1,
            time: 0.0,
            seq: 0,
            last: None
        })
    );
    // The newest epochs are still remembered: their replays are caught.
    assert!(matches!(
        v.verify(&frames[EPOCHS_KEPT - 1], 1),
        Err(Reject::Replay { .. })
    ));
    // One more epoch forgets the oldest (t = 1): its frame is now too old.
    assert!(v.verify(&s.seal(9.0, &report(0)), 1).is_ok());
    assert!(matches!(
        v.verify(&frames[0], 1),
        Err(Reject::Replay { last: None, .. })
    ));
    assert_eq!(v.counts().replay, 3);
}

#[test]
fn a_wrong_key_a_wrong_fleet_a_wrong_channel_and_a_wrong_version_are_told_apart() {
    let mut v = verifier();
    let mut stranger = Sealer::with_first_seq(
        FleetKey::from_bytes(b"not the fleet key at all").unwrap(),
        fleet("f1"),
        2,
        0,
    );
    assert_eq!(
        v.verify(&stranger.seal(1.0, &report(0)), 2),
        Err(Reject::BadMac)
    );

    let mut neighbour_fleet = Sealer::with_first_seq(key(), fleet("f2"), 2, 0);
    assert_eq!(
        v.verify(&neighbour_fleet.seal(1.0, &report(0)), 2),
        Err(Reject::WrongFleet {
            got: "f2".into(),
            want: "f1".into()
        })
    );

    // Drone 2 (it has the key) publishes a message in drone 5's name on its own channel.
    let mut liar = Sealer::with_first_seq(key(), fleet("f1"), 5, 0);
    assert_eq!(
        v.verify(&liar.seal(1.0, &report(0)), 2),
        Err(Reject::Spoofed {
            claimed: 5,
            channel: 2
        })
    );
    // The spoof did not consume drone 5's sequence numbers: its genuine message passes.
    let mut five = Sealer::with_first_seq(key(), fleet("f1"), 5, 0);
    assert!(v.verify(&five.seal(1.0, &report(0)), 5).is_ok());

    let mut future = Sealer::with_first_seq(key(), fleet("f1"), 2, 0).seal(1.0, &report(0));
    future[0] = 2;
    assert_eq!(v.verify(&future, 2), Err(Reject::WrongVersion { got: 2 }));

    // An altered byte anywhere breaks the tag.
    let good = Sealer::with_first_seq(key(), fleet("f1"), 2, 100).seal(1.0, &report(0));
    for i in 1..good.len() {
        let mut bad = good.clone();
        bad[i] ^= 0x10;
        assert_eq!(v.verify(&bad, 2), Err(Reject::BadMac), "byte {i}");
    }
    assert!(v.verify(&good, 2).is_ok());
    assert_eq!(
        v.verify(&good[..TAG_LEN], 2),
        Err(Reject::Malformed(DecodeError::TooShort { len: TAG_LEN }))
    );

    let n = v.counts();
    assert_eq!(
        n,
        Counts {
            accepted: 2,
            malformed: 1,
            wrong_version: 1,
            bad_mac: 1 + good.len() as u64 - 1,
            wrong_fleet: 1,
            spoofed: 1,
            replay: 0,
        }
    );
}

/// A keyed sender with a bug: the tag is right but the content is not a valid message. Each
/// is rejected as malformed with the reason.
#[test]
fn authenticated_garbage_is_malformed_with_its_reason() {
    let mut v = verifier();
    // Encodes `m`, applies `edit` to the body, tags the result with the fleet key.
    let seal = |m: Message, edit: &dyn Fn(&mut Vec<u8>)| {
        let mut body = m.encode();
        edit(&mut body);
        let tag = key().tag(&body);
        body.extend(tag);
        body
    };
    let base = Message {
        fleet: fleet("f1"),
        time: 1.0,
        sender: 4,
        seq: 1,
        report: report(0),
    };
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (
            seal(base.clone(), &|b| b.push(0)),
            "1 bytes after the last field",
        ),
        (
            seal(base.clone(), &|b| b.truncate(b.len() - 3)),
            "malformed body",
        ),
        (
            seal(base.clone(), &|b| {
                let n = b.len();
                b[n - 3] = 0x80;
            }),
            "unknown flag bits 0x80",
        ),
        (
            seal(
                Message {
                    time: f64::NAN,
                    ..base.clone()
                },
                &|_| {},
            ),
            "epoch time NaN is not finite",
        ),
        (
            seal(
                Message {
                    report: Report {
                        pos: [(0.0, 1.0), (3.0, 2.0), (0.0, 0.0)],
                        ..report(0)
                    },
                    ..base.clone()
                },
                &|_| {},
            ),
            "position y: (3, 2) is not an interval",
        ),
        (
            seal(
                Message {
                    report: Report {
                        pos: [(0.0, 1.0), (0.0, 0.0), (f64::NAN, 0.0)],
                        ..report(0)
                    },
                    ..base.clone()
                },
                &|_| {},
            ),
            "position z: (NaN, 0) is not an interval",
        ),
        (
            seal(
                Message {
                    report: Report {
                        pos: [(f64::INFINITY, f64::INFINITY), (0.0, 0.0), (0.0, 0.0)],
                        ..report(0)
                    },
                    ..base.clone()
                },
                &|_| {},
            ),
            "position x: (inf, inf) is not an interval",
        ),
        (
            seal(base.clone(), &|b| b[2] = b'/'),
            "character '/' is not one of",
        ),
    ];
    for (frame, want) in &cases {
        let e = v.verify(frame, 4).unwrap_err();
        assert!(matches!(e, Reject::Malformed(_)), "{want}: {e}");
        assert!(e.to_string().contains(want), "{e:?} should say {want:?}");
    }
    assert_eq!(v.counts().malformed, cases.len() as u64);
    assert_eq!(v.counts().rejected(), cases.len() as u64);
}
