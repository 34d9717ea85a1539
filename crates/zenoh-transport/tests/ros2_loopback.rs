//! Two Zenoh peers on 127.0.0.1: one runs a [`Ros2Publisher`], the other listens the way an
//! rmw_zenoh subscriber and `ros2 topic list` would (on the topic key expressions and the
//! `@ros2_lv` liveliness space), decodes what arrives and checks it against rmw_zenoh's
//! formats. Keys and tokens are spelled out here, not taken from the publisher.

mod support;

use setloc_interval::Interval;
use setloc_ros2::keys;
use setloc_ros2::msgs::Marker;
use setloc_ros2::{
    Attachment, CubeStyle, Header, MarkerArray, Message, PoseBox, PoseWithCovarianceStamped, Time,
    cube_markers, pose_message,
};
use setloc_zenoh::{Ros2Error, Ros2Publisher, zenoh};
use std::collections::BTreeSet;
use std::time::{Duration, SystemTime, UNIX_EPOCH};
use support::{mesh, until};
use zenoh::Wait;
use zenoh::sample::{Sample, SampleKind};

const LIMIT: Duration = Duration::from_secs(10);
const DOMAIN: u32 = 7;
const STAMP: f64 = 12.5;

const POSE_KEY: &str = "7/fleet_a/drone_2/pose/geometry_msgs::msg::dds_::PoseWithCovarianceStamped_/\
                        RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e";
const BOXES_KEY: &str = "7/fleet_a/drone_2/boxes/visualization_msgs::msg::dds_::MarkerArray_/\
                         RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf";

fn estimate() -> (PoseBox, Vec<[Interval; 3]>) {
    let pose = PoseBox {
        position: [
            Interval::new(1.0, 1.5),
            Interval::new(-0.25, 0.25),
            Interval::new(2.0, 2.125),
        ],
        yaw: Interval::new(0.1, 0.3),
    };
    let boxes = vec![
        [
            Interval::new(1.0, 1.25),
            Interval::new(-0.25, 0.0),
            Interval::new(2.0, 2.125),
        ],
        [
            Interval::new(1.25, 1.5),
            Interval::new(0.0, 0.25),
            Interval::new(2.0, 2.0625),
        ],
        [Interval::EMPTY; 3], // not drawn
    ];
    (pose, boxes)
}

fn now_ns() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_nanos() as i64
}

/// Splits a liveliness token into its `/` parts, checking the fixed ones against
/// liveliness_utils.cpp's layout; returns (node id, entity id, kind, rest after the node name).
fn parse_token(token: &str, zid: &str) -> (u64, u64, String, Vec<String>) {
    let parts: Vec<&str> = token.split('/').collect();
    assert!(parts.len() >= 9, "{token}");
    assert_eq!(&parts[..3], ["@ros2_lv", "7", zid], "{token}");
    // Enclave `/` and namespace `/fleet_a`, mangled; the node name.
    assert_eq!(&parts[6..9], ["%", "%fleet_a", "drone_2"], "{token}");
    (
        parts[3].parse().expect("node id"),
        parts[4].parse().expect("entity id"),
        parts[5].to_owned(),
        parts[9..].iter().map(|s| s.to_string()).collect(),
    )
}

fn bytes_of(sample: &Sample) -> Vec<u8> {
    sample.payload().to_bytes().into_owned()
}

#[test]
fn a_ros_peer_discovers_the_node_and_decodes_pose_and_cubes() {
    let cfg = mesh(2);
    let drone = zenoh::open(cfg[0].to_zenoh().unwrap()).wait().unwrap();
    let ros = zenoh::open(cfg[1].to_zenoh().unwrap()).wait().unwrap();
    let zid = drone.zid().to_string();

    let tokens = ros
        .liveliness()
        .declare_subscriber(keys::liveliness_selector(DOMAIN))
        .history(true)
        .wait()
        .unwrap();
    let pose_sub = ros.declare_subscriber(POSE_KEY).wait().unwrap();
    let boxes_sub = ros.declare_subscriber(BOXES_KEY).wait().unwrap();

    let mut publisher = Ros2Publisher::new(&drone, DOMAIN, "/fleet_a", "drone_2", "world").unwrap();
    assert_eq!(publisher.pose_key(), POSE_KEY);
    assert_eq!(publisher.boxes_key(), BOXES_KEY);

    // Discovery: the three tokens reach the other peer.
    let mut seen = BTreeSet::new();
    until(LIMIT, "three liveliness tokens", || {
        while let Ok(Some(s)) = tokens.try_recv() {
            assert_eq!(s.kind(), SampleKind::Put);
            seen.insert(s.key_expr().as_str().to_owned());
        }
        seen.len() == 3
    });
    let expected: BTreeSet<String> = [
        publisher.node_token(),
        publisher.pose_token(),
        publisher.boxes_token(),
    ]
    .map(str::to_owned)
    .into();
    assert_eq!(seen, expected);
    let (node_id, node_entity, kind, rest) = parse_token(publisher.node_token(), &zid);
    assert_eq!((node_entity, kind.as_str(), rest.len()), (node_id, "NN", 0));
    let (pose_node, pose_id, kind, rest) = parse_token(publisher.pose_token(), &zid);
    assert_eq!((pose_node, kind.as_str()), (node_id, "MP"));
    assert_eq!(
        rest,
        [
            "%fleet_a%drone_2%pose",
            "geometry_msgs::msg::dds_::PoseWithCovarianceStamped_",
            "RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e",
            "::,10:,:,:,,",
        ]
    );
    let (boxes_node, boxes_id, kind, rest) = parse_token(publisher.boxes_token(), &zid);
    assert_eq!((boxes_node, kind.as_str()), (node_id, "MP"));
    assert_eq!(rest[0], "%fleet_a%drone_2%boxes");
    assert_eq!(rest[1], "visualization_msgs::msg::dds_::MarkerArray_");
    assert_ne!(pose_id, boxes_id);
    assert!(pose_id != node_id && boxes_id != node_id);

    // Data: publish until both subscriptions have heard (publications made before the peer
    // knows of them are lost).
    let (pose, boxes) = estimate();
    let before = now_ns();
    let (mut poses, mut markers) = (Vec::new(), Vec::new());
    until(LIMIT, "pose and markers heard", || {
        publisher.publish(STAMP, &pose, &boxes).unwrap();
        while let Ok(Some(s)) = pose_sub.try_recv() {
            poses.push(s);
        }
        while let Ok(Some(s)) = boxes_sub.try_recv() {
            markers.push(s);
        }
        !poses.is_empty() && !markers.is_empty()
    });
    let after = now_ns();

    let header = Header {
        stamp: Time {
            sec: 12,
            nanosec: 500_000_000,
        },
        frame_id: "world".into(),
    };
    let want_pose = pose_message(header.clone(), &pose).unwrap();
    let want_markers = cube_markers(&header, &CubeStyle::default(), &boxes);
    assert_eq!(want_markers.markers.len(), 3); // DELETEALL + two cubes
    assert_eq!(want_markers.markers[0].action, Marker::DELETEALL);

    for (samples, token) in [
        (&poses, publisher.pose_token()),
        (&markers, publisher.boxes_token()),
    ] {
        let mut last_seq = 0;
        for s in samples {
            let payload = bytes_of(s);
            assert_eq!(
                &payload[..4],
                [0, 1, 0, 0],
                "CDR little-endian encapsulation"
            );
            let a = Attachment::decode(
                &s.attachment()
                    .expect("rmw_zenoh requires an attachment")
                    .to_bytes(),
            )
            .unwrap();
            assert_eq!(a.gid, keys::gid(token));
            assert!(
                a.sequence_number > last_seq,
                "sequence numbers increase from 1"
            );
            last_seq = a.sequence_number;
            assert!((before..=after).contains(&a.source_timestamp), "{a:?}");
        }
    }
    for s in &poses {
        assert_eq!(
            PoseWithCovarianceStamped::from_cdr(&bytes_of(s)),
            Ok(want_pose.clone())
        );
    }
    for s in &markers {
        assert_eq!(
            MarkerArray::from_cdr(&bytes_of(s)),
            Ok(want_markers.clone())
        );
    }

    // Leaving: dropping the publisher withdraws its three tokens.
    drop(publisher);
    let mut gone = BTreeSet::new();
    until(LIMIT, "three tokens withdrawn", || {
        while let Ok(Some(s)) = tokens.try_recv() {
            if s.kind() == SampleKind::Delete {
                gone.insert(s.key_expr().as_str().to_owned());
            }
        }
        gone == expected
    });
}

#[test]
fn bad_names_frames_stamps_and_empty_boxes_are_errors() {
    let cfg = mesh(1);
    let session = zenoh::open(cfg[0].to_zenoh().unwrap()).wait().unwrap();
    assert!(matches!(
        Ros2Publisher::new(&session, 0, "/", "2drone", "world"),
        Err(Ros2Error::Name(_))
    ));
    assert!(matches!(
        Ros2Publisher::new(&session, 0, "fleet", "d", "world"),
        Err(Ros2Error::Name(_))
    ));
    assert!(matches!(
        Ros2Publisher::new(&session, 0, "/", "d", "my frame"),
        Err(Ros2Error::FrameId(_))
    ));
    let mut p = Ros2Publisher::new(&session, 0, "/", "d", "world").unwrap();
    let (mut pose, boxes) = estimate();
    assert!(matches!(
        p.publish(f64::NAN, &pose, &boxes),
        Err(Ros2Error::Stamp(_))
    ));
    pose.position[2] = Interval::EMPTY;
    assert!(matches!(
        p.publish(STAMP, &pose, &boxes),
        Err(Ros2Error::Estimate(_))
    ));
    // Root namespace: topics directly under the node.
    assert!(p.pose_key().starts_with("0/d/pose/"), "{}", p.pose_key());
}
