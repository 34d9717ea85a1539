//! The bytes of one message, field by field as the crate doc lays them out. The tag was
//! computed independently of this crate (Python's `hmac` + `hashlib.sha256` over the body).

use setloc_wire::*;

const KEY: &[u8] = b"0123456789abcdef0123456789abcdef";

fn message() -> Message {
    Message {
        fleet: FleetId::new("demo").unwrap(),
        time: 12.5,
        sender: 3,
        seq: 300,
        report: Report {
            round: 2,
            pos: [(1.0, 1.5), (-0.25, 2.0), (f64::INFINITY, f64::NEG_INFINITY)],
            changed: true,
            last_change: 2,
            latest_change: 200,
            done: false,
        },
    }
}

fn hex(s: &str) -> Vec<u8> {
    let s: String = s.split_whitespace().collect();
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect()
}

const BODY: &str = "
    01                                  version 1
    04 64656d6f                         fleet: length 4, \"demo\"
    0000000000002940                    time 12.5 (f64 LE)
    03                                  sender 3
    ac02                                seq 300 (LEB128)
    02                                  round 2
    000000000000f03f 000000000000f83f   x (1.0, 1.5)
    000000000000d0bf 0000000000000040   y (-0.25, 2.0)
    000000000000f07f 000000000000f0ff   z (+inf, -inf): empty
    01                                  flags: changed
    02                                  last change 2
    c801                                latest change 200 (LEB128)
";
const TAG: &str = "d08cedf8fb15a3d796baa43aa2bf6182b8691b537e8c4636f7e909b2341a0d24";

fn body_bytes() -> Vec<u8> {
    let hexits: String = BODY
        .lines()
        .flat_map(|l| l.trim().split("  ").next().unwrap().split_whitespace())
        .collect();
    hex(&hexits)
}

#[test]
fn one_message_encodes_to_the_documented_bytes() {
    let body = body_bytes();
    assert_eq!(body.len(), 70);
    assert_eq!(message().encode(), body);
    let key = FleetKey::from_bytes(KEY).unwrap();
    let mut frame = body.clone();
    frame.extend(hex(TAG));
    assert_eq!(seal_message(&key, &message()), frame);
    let mut sealer = Sealer::with_first_seq(key, FleetId::new("demo").unwrap(), 3, 300);
    assert_eq!(sealer.seal(12.5, &message().report), frame);
    assert!(frame.len() <= MAX_FRAME);
}

#[test]
fn the_documented_bytes_decode_and_verify_to_the_message() {
    let body = body_bytes();
    assert_eq!(Message::decode(&body).unwrap(), message());
    let mut frame = body;
    frame.extend(hex(TAG));
    let mut v = Verifier::new(
        FleetKey::from_bytes(KEY).unwrap(),
        FleetId::new("demo").unwrap(),
    );
    assert_eq!(v.verify(&frame, 3).unwrap(), message());
    assert_eq!(v.counts().accepted, 1);
}

#[test]
fn the_largest_message_fits_max_frame() {
    let mut m = message();
    m.fleet = FleetId::new(&"f".repeat(32)).unwrap();
    (m.sender, m.seq) = (u32::MAX, u64::MAX);
    m.report.round = u32::MAX;
    m.report.last_change = u32::MAX;
    m.report.latest_change = u32::MAX;
    let key = FleetKey::from_bytes(KEY).unwrap();
    assert_eq!(seal_message(&key, &m).len(), MAX_FRAME);
}
