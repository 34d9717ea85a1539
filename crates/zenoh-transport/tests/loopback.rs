//! Two Zenoh peers on 127.0.0.1 exchange boxes; frames without the key, replayed, or claiming
//! another drone's id are rejected, counted, and never delivered.

mod support;

use setloc_coop::{PositionMsg, Transport};
use setloc_interval::Interval;
use setloc_wire::{FleetId, FleetKey, Reject, Sealer};
use setloc_zenoh::{ZenohTransport, box_key, to_report, zenoh};
use std::time::Duration;
use support::{mesh, until};
use zenoh::Wait;

const LIMIT: Duration = Duration::from_secs(10);
const TIME: f64 = 3.5;

fn fleet() -> FleetId {
    FleetId::new("loop").unwrap()
}

fn key() -> FleetKey {
    FleetKey::from_bytes(b"loopback fleet key, 32 bytes ok").unwrap()
}

fn msg(from: u32, round: u32, x: f64) -> PositionMsg {
    PositionMsg {
        from,
        time: TIME,
        round,
        pos: [
            Interval::new(x, x + 0.25),
            Interval::new(1.0, 2.0),
            Interval::new(-0.5, 0.5),
        ],
        changed: true,
        last_change: round,
        latest_change: round,
        done: false,
    }
}

/// Drains `t` into `got` until some message satisfies `want`.
fn hear(t: &mut ZenohTransport, got: &mut Vec<PositionMsg>, want: impl Fn(&PositionMsg) -> bool) {
    until(LIMIT, "expected message", || {
        t.drain(got);
        got.iter().any(&want)
    });
}

#[test]
fn two_peers_exchange_boxes_exactly() {
    let cfg = mesh(2);
    let mut a = ZenohTransport::open(&cfg[0], fleet(), 1, key(), Some(&[2])).unwrap();
    let mut b = ZenohTransport::open(&cfg[1], fleet(), 2, key(), Some(&[1])).unwrap();
    a.set_time(TIME);
    b.set_time(TIME);
    let (mut at_a, mut at_b) = (Vec::new(), Vec::new());
    // Publications before the subscriptions are known are lost: repeat until heard.
    until(LIMIT, "a and b hear each other", || {
        a.publish(&msg(1, 0, 0.1));
        b.publish(&msg(2, 0, 0.2));
        a.drain(&mut at_a);
        b.drain(&mut at_b);
        !at_a.is_empty() && !at_b.is_empty()
    });
    assert!(at_b.iter().all(|m| *m == msg(1, 0, 0.1)), "{at_b:?}");
    assert!(at_a.iter().all(|m| *m == msg(2, 0, 0.2)), "{at_a:?}");
    // Empty boxes (a drone with inconsistent constraints) cross as they are.
    let mut empty = msg(1, 1, 0.0);
    empty.pos = [Interval::EMPTY; 3];
    a.publish(&empty);
    hear(&mut b, &mut at_b, |m| m.round == 1);
    assert!(at_b.iter().filter(|m| m.round == 1).all(|m| *m == empty));
    // A message of another epoch is verified, counted, and delivered with its own time (the
    // protocol decides what it is worth).
    let mut later = msg(1, 2, 0.3);
    later.time = TIME + 1.0;
    a.publish(&later);
    until(LIMIT, "other epoch counted", || {
        b.drain(&mut at_b);
        b.traffic().other_epoch == 1
    });
    assert!(at_b.iter().filter(|m| m.round == 2).all(|m| *m == later));
    let (ta, tb) = (a.traffic(), b.traffic());
    assert_eq!(b.rejections().rejected(), 0);
    assert_eq!(b.rejections().accepted, tb.received);
    assert!(ta.sent >= tb.received && tb.received >= 3, "{ta:?} {tb:?}");
    eprintln!("a: {ta:?}\nb: {tb:?}");
}

#[test]
fn forged_replayed_and_spoofed_frames_are_rejected_and_counted() {
    let cfg = mesh(4);
    // Drone 1 (honest), drone 2 (the receiver, hears everyone), an eavesdropper without the
    // key, and drone 3 (has the key, lies about who it is).
    let mut one = ZenohTransport::open(&cfg[0], fleet(), 1, key(), Some(&[])).unwrap();
    let mut two = ZenohTransport::open(&cfg[1], fleet(), 2, key(), None).unwrap();
    let stranger_key = FleetKey::from_bytes(b"a key that is not the fleet's").unwrap();
    let mut stranger = ZenohTransport::open(&cfg[2], fleet(), 1, stranger_key, Some(&[])).unwrap();
    let mut three = ZenohTransport::open(&cfg[3], fleet(), 3, key(), Some(&[])).unwrap();
    for t in [&mut one, &mut two, &mut stranger, &mut three] {
        t.set_time(TIME);
    }
    // The eavesdropper also records drone 1's frames (plain Zenoh, no key needed to listen).
    let tap = stranger
        .session()
        .declare_subscriber(box_key(&fleet(), 1))
        .wait()
        .unwrap();

    let mut got = Vec::new();
    let mut recorded = None;
    until(LIMIT, "drone 2 and the tap hear drone 1", || {
        one.publish(&msg(1, 0, 0.1));
        two.drain(&mut got);
        if let Ok(Some(s)) = tap.try_recv() {
            recorded = Some(s.payload().to_bytes().into_owned());
        }
        !got.is_empty() && recorded.is_some()
    });
    let recorded = recorded.unwrap();
    // Let every frame drone 1 sent reach drone 2 before counting.
    std::thread::sleep(Duration::from_millis(50));
    two.drain(&mut got);
    let accepted_honest = two.rejections().accepted;

    // 1. A node without the key publishes in drone 1's name, on drone 1's key.
    until(LIMIT, "forgery counted", || {
        stranger.publish(&msg(1, 0, 100.0));
        two.drain(&mut got);
        two.rejections().bad_mac >= 1
    });
    // 2. The recorded genuine frame, replayed on drone 1's key.
    stranger.publish_raw(&recorded).unwrap();
    until(LIMIT, "replay counted", || {
        two.drain(&mut got);
        two.rejections().replay >= 1
    });
    // 3. Drone 3 (keyed) publishes a frame in drone 1's name on its own key.
    let mut liar = Sealer::new(key(), fleet(), 1);
    until(LIMIT, "spoof counted", || {
        three
            .publish_raw(&liar.seal(TIME, &to_report(&msg(1, 0, 200.0))))
            .unwrap();
        two.drain(&mut got);
        two.rejections().spoofed >= 1
    });

    let n = two.rejections();
    eprintln!("drone 2: {n:?}, {:?}", two.traffic());
    assert_eq!(n.accepted, accepted_honest, "nothing forged was accepted");
    assert_eq!(
        (n.replay, n.malformed, n.wrong_fleet, n.wrong_version),
        (1, 0, 0, 0)
    );
    assert!(n.bad_mac >= 1 && n.spoofed >= 1);
    assert!(
        got.iter().all(|m| *m == msg(1, 0, 0.1)),
        "a forged box was delivered: {got:?}"
    );
    let reasons: Vec<&(u32, Reject)> = two.recent_rejections().collect();
    assert!(
        reasons
            .iter()
            .any(|(ch, r)| *ch == 1 && *r == Reject::BadMac)
    );
    assert!(
        reasons
            .iter()
            .any(|(ch, r)| *ch == 1 && matches!(r, Reject::Replay { sender: 1, .. }))
    );
    assert!(reasons.iter().any(|(ch, r)| *ch == 3
        && *r
            == Reject::Spoofed {
                claimed: 1,
                channel: 3
            }));
}
