//! Golden values: every key, token, GID, attachment and payload below was written down from
//! rmw_zenoh's source or from captures of a running rmw_zenoh (ROS 2 Jazzy), never produced by
//! this crate. Where each comes from is said beside it.

use setloc_ros2::attachment::{ATTACHMENT_SIZE, AttachmentError};
use setloc_ros2::cdr::CdrError;
use setloc_ros2::keys::{self, NodeName, PublisherInfo, Qos};
use setloc_ros2::msgs::{ColorRgba, Marker, Point, Pose, Quaternion, Vector3};
use setloc_ros2::{Attachment, Header, MarkerArray, Message, PoseWithCovarianceStamped, Time};
use std::f64::consts::PI;

/// Bytes from space-separated hex chunks.
fn hex(chunks: &[&str]) -> Vec<u8> {
    chunks
        .iter()
        .flat_map(|c| c.split_whitespace())
        .map(|b| u8::from_str_radix(b, 16).expect("hex byte"))
        .collect()
}

/// `std_msgs/msg/String`'s hash, as it appears in rmw_zenoh's docs/design.md tokens.
const STRING_HASH: &str = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18";
const STRING_DDS: &str = "std_msgs::msg::dds_::String_";

#[test]
fn node_token_matches_a_captured_ros2cli_node() {
    // `ros2 topic echo` over rmw_zenoh declares this token (captured, quoted in roslibrust's
    // zenoh example): node id 0, entity id 0, default enclave and root namespace mangled `%`.
    let node = NodeName::new(0, "/", "_ros2cli_1106").unwrap();
    assert_eq!(
        keys::node_token(&node, "22363ddafe5dc19901b95b42cce0393b", 0),
        "@ros2_lv/0/22363ddafe5dc19901b95b42cce0393b/0/0/NN/%/%/_ros2cli_1106"
    );
}

#[test]
fn publisher_token_matches_rmw_zenoh_design_doc() {
    // rmw_zenoh docs/design.md, "talker node's publisher on chatter topic" (domain 2): the
    // demo talker publishes with depth 7, everything else rmw_zenoh's default.
    let node = NodeName::new(2, "/", "talker").unwrap();
    let publisher = PublisherInfo {
        id: 10,
        topic: "/chatter",
        dds_type: STRING_DDS,
        type_hash: STRING_HASH,
        qos: Qos::keep_last(7),
    };
    assert_eq!(
        keys::publisher_token(&node, "8b20917502ee955ac4476e0266340d5c", 0, &publisher),
        "@ros2_lv/2/8b20917502ee955ac4476e0266340d5c/0/10/MP/%/%/talker/%chatter/\
         std_msgs::msg::dds_::String_/\
         RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18/::,7:,:,:,,"
    );
}

#[test]
fn qos_keyexpr_leaves_rmw_zenoh_defaults_empty() {
    // liveliness_utils.cpp qos_to_keyexpr with qos.cpp's defaults (reliable, volatile,
    // keep last 42, infinite durations): a field equal to the default is empty.
    assert_eq!(Qos::keep_last(42).to_keyexpr(), "::,:,:,:,,");
    assert_eq!(Qos::keep_last(10).to_keyexpr(), "::,10:,:,:,,");
    // RMW_QOS_POLICY_RELIABILITY_BEST_EFFORT = 2 (rmw/types.h).
    assert_eq!(
        Qos {
            reliable: false,
            depth: 5
        }
        .to_keyexpr(),
        "2::,5:,:,:,,"
    );
}

#[test]
fn namespaced_tokens_and_topic_keys_mangle_slashes() {
    // TopicInfo: `<domain>/<topic without leading slash>/<type>/<hash>`; Entity: names mangled.
    let node = NodeName::new(5, "/fleet", "drone_3").unwrap();
    let topic = node.private_topic("pose");
    assert_eq!(topic, "/fleet/drone_3/pose");
    assert_eq!(
        keys::topic_key(
            5,
            &topic,
            PoseWithCovarianceStamped::DDS_TYPE_NAME,
            PoseWithCovarianceStamped::TYPE_HASH
        ),
        "5/fleet/drone_3/pose/geometry_msgs::msg::dds_::PoseWithCovarianceStamped_/\
         RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e"
    );
    assert_eq!(
        keys::node_token(&node, "abc", 0),
        "@ros2_lv/5/abc/0/0/NN/%/%fleet/drone_3"
    );
    let p = PublisherInfo {
        id: 2,
        topic: &node.private_topic("subpaving"),
        dds_type: MarkerArray::DDS_TYPE_NAME,
        type_hash: MarkerArray::TYPE_HASH,
        qos: Qos::keep_last(10),
    };
    assert_eq!(
        keys::publisher_token(&node, "abc", 0, &p),
        "@ros2_lv/5/abc/0/2/MP/%/%fleet/drone_3/%fleet%drone_3%subpaving/\
         visualization_msgs::msg::dds_::MarkerArray_/\
         RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf/::,10:,:,:,,"
    );
}

#[test]
fn names_rmw_would_refuse_are_refused() {
    for (ns, name) in [
        ("/", "3drone"),
        ("/", "dro ne"),
        ("/", ""),
        ("fleet", "a"),
        ("/a/", "b"),
        ("/a//b", "c"),
        ("/*", "a"),
    ] {
        let e = NodeName::new(0, ns, name).unwrap_err();
        assert!(e.value == ns || e.value == name, "{e}");
    }
}

#[test]
fn gid_matches_gids_captured_from_rmw_zenoh_attachments() {
    // Two captures of the Jazzy demo talker's /chatter publisher (rmw_zenoh_cpp 0.2.x): the
    // token and the GID found in the attachment of one of its samples.
    let token_87 = "@ros2_lv/87/78cf7f7f723020cd89f943acf3eb2710/0/11/MP/%/%/talker/%chatter/\
                    std_msgs::msg::dds_::String_/\
                    RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18/::,7:,:,:,,";
    assert_eq!(
        keys::gid(token_87).to_vec(),
        hex(&["31 b1 bb 10 e2 fd a6 8e 3b 70 18 e2 16 54 07 48"])
    );
    let token_0 = "@ros2_lv/0/6eeb7dddf6026d46786c8f11706568af/0/11/MP/%/%/talker/%chatter/\
                   std_msgs::msg::dds_::String_/\
                   RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18/::,7:,:,:,,";
    assert_eq!(
        keys::gid(token_0).to_vec(),
        hex(&["2a af d1 f8 df ec e2 28 8c b9 8d 1f 04 ed 0d 66"])
    );
    // XXH3-128 of the empty input (xxHash's reference vector 99aa06d3014798d8_6001c324468d497f),
    // low half first.
    assert_eq!(
        keys::gid("").to_vec(),
        hex(&["7f 49 8d 46 24 c3 01 60 d8 98 47 01 d3 06 aa 99"])
    );
}

#[test]
fn attachment_is_zenoh_ext_serialization_of_seq_time_gid() {
    // attachment_helpers.cpp: Serializer << int64 sequence_number << int64 source_timestamp
    // << std::array<uint8_t, 16> gid; zenoh-cpp writes the array as LEB128 length + bytes.
    let gid: [u8; 16] = core::array::from_fn(|k| 0xa0 + k as u8);
    let a = Attachment {
        sequence_number: 1,
        source_timestamp: 1_700_000_000_123_456_789,
        gid,
    };
    let expected = hex(&[
        "01 00 00 00 00 00 00 00",                         // int64 1
        "15 cd 85 3d fe 9c 97 17",                         // int64 0x17979cfe3d85cd15
        "10",                                              // LEB128 16
        "a0 a1 a2 a3 a4 a5 a6 a7 a8 a9 aa ab ac ad ae af", // the GID
    ]);
    assert_eq!(a.encode().to_vec(), expected);
    assert_eq!(Attachment::decode(&expected), Ok(a));
    assert_eq!(
        Attachment::decode(&expected[..32]),
        Err(AttachmentError::Size(32))
    );
    let mut bad = expected.clone();
    bad[16] = 0x11;
    assert_eq!(
        Attachment::decode(&bad),
        Err(AttachmentError::GidLength(0x11))
    );
    assert_eq!(ATTACHMENT_SIZE, expected.len());
}

fn fixed_pose() -> PoseWithCovarianceStamped {
    let mut covariance = [0.0; 36];
    for (k, v) in [1.0, 0.25, 0.015625, PI * PI, PI * PI, 0.25]
        .into_iter()
        .enumerate()
    {
        covariance[7 * k] = v;
    }
    PoseWithCovarianceStamped {
        header: Header {
            stamp: Time {
                sec: 1,
                nanosec: 500_000_000,
            },
            frame_id: "world".into(),
        },
        pose: Pose {
            position: Point {
                x: 2.0,
                y: -1.5,
                z: 0.625,
            },
            orientation: Quaternion::default(),
        },
        covariance,
    }
}

/// Offsets count from the end of the encapsulation header (Fast-CDR's alignment origin).
const POSE_CDR: &[&str] = &[
    "00 01 00 00",             // encapsulation: CDR_LE, options 0
    "01 00 00 00",             //   0: header.stamp.sec = 1
    "00 65 cd 1d",             //   4: header.stamp.nanosec = 500000000
    "06 00 00 00",             //   8: header.frame_id: length 6 (NUL counted)
    "77 6f 72 6c 64 00",       //  12: "world" NUL
    "00 00 00 00 00 00",       //  18: padding to 8 for the float64s
    "00 00 00 00 00 00 00 40", //  24: position.x = 2.0
    "00 00 00 00 00 00 f8 bf", //  32: position.y = -1.5
    "00 00 00 00 00 00 e4 3f", //  40: position.z = 0.625
    "00 00 00 00 00 00 00 00", //  48: orientation.x = 0
    "00 00 00 00 00 00 00 00", //  56: orientation.y = 0
    "00 00 00 00 00 00 00 00", //  64: orientation.z = 0
    "00 00 00 00 00 00 f0 3f", //  72: orientation.w = 1
    // float64[36]: a fixed array, so no count; row-major.
    "00 00 00 00 00 00 f0 3f 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00", //  80: row 0: 1.0
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 d0 3f 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00", // 128: row 1: 0.25
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 90 3f 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00", // 176: row 2: 0.015625
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 de 45 be c9 3c bd 23 40 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00", // 224: row 3: π²
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 de 45 be c9 3c bd 23 40 00 00 00 00 00 00 00 00", // 272: row 4: π²
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 d0 3f", // 320: row 5: 0.25
];

#[test]
fn pose_cdr_bytes() {
    let expected = hex(POSE_CDR);
    assert_eq!(expected.len(), 4 + 368);
    assert_eq!(fixed_pose().to_cdr(), expected);
    assert_eq!(
        PoseWithCovarianceStamped::from_cdr(&expected),
        Ok(fixed_pose())
    );
}

fn fixed_markers() -> MarkerArray {
    MarkerArray {
        markers: vec![Marker {
            header: Header {
                stamp: Time { sec: 7, nanosec: 0 },
                frame_id: "world".into(),
            },
            ns: "b".into(),
            id: 4,
            kind: Marker::CUBE,
            action: Marker::ADD,
            pose: Pose {
                position: Point {
                    x: 0.5,
                    y: 1.0,
                    z: -2.0,
                },
                orientation: Quaternion::default(),
            },
            scale: Vector3 {
                x: 0.25,
                y: 0.5,
                z: 2.0,
            },
            color: ColorRgba {
                r: 1.0,
                g: 0.5,
                b: 0.0,
                a: 0.25,
            },
            mesh_use_embedded_materials: true,
            ..Marker::default()
        }],
    }
}

/// Every field of the Jazzy `Marker`, in order, the empty ones included.
const MARKERS_CDR: &[&str] = &[
    "00 01 00 00",             // encapsulation
    "01 00 00 00",             //   0: markers: count 1
    "07 00 00 00",             //   4: header.stamp.sec = 7
    "00 00 00 00",             //   8: header.stamp.nanosec = 0
    "06 00 00 00",             //  12: header.frame_id: length 6
    "77 6f 72 6c 64 00",       //  16: "world" NUL
    "00 00",                   //  22: padding to 4
    "02 00 00 00",             //  24: ns: length 2
    "62 00",                   //  28: "b" NUL
    "00 00",                   //  30: padding to 4
    "04 00 00 00",             //  32: id = 4
    "01 00 00 00",             //  36: type = CUBE
    "00 00 00 00",             //  40: action = ADD
    "00 00 00 00",             //  44: padding to 8
    "00 00 00 00 00 00 e0 3f", //  48: pose.position.x = 0.5
    "00 00 00 00 00 00 f0 3f", //  56: pose.position.y = 1
    "00 00 00 00 00 00 00 c0", //  64: pose.position.z = -2
    "00 00 00 00 00 00 00 00", //  72: orientation.x
    "00 00 00 00 00 00 00 00", //  80: orientation.y
    "00 00 00 00 00 00 00 00", //  88: orientation.z
    "00 00 00 00 00 00 f0 3f", //  96: orientation.w = 1
    "00 00 00 00 00 00 d0 3f", // 104: scale.x = 0.25
    "00 00 00 00 00 00 e0 3f", // 112: scale.y = 0.5
    "00 00 00 00 00 00 00 40", // 120: scale.z = 2
    "00 00 80 3f",             // 128: color.r = 1 (float32)
    "00 00 00 3f",             // 132: color.g = 0.5
    "00 00 00 00",             // 136: color.b = 0
    "00 00 80 3e",             // 140: color.a = 0.25
    "00 00 00 00 00 00 00 00", // 144: lifetime = 0 s 0 ns
    "00",                      // 152: frame_locked = false
    "00 00 00",                // 153: padding to 4
    "00 00 00 00",             // 156: points: count 0
    "00 00 00 00",             // 160: colors: count 0
    "01 00 00 00 00",          // 164: texture_resource: length 1, NUL
    "00 00 00",                // 169: padding to 4
    "00 00 00 00 00 00 00 00", // 172: texture.header.stamp
    "01 00 00 00 00",          // 180: texture.header.frame_id: ""
    "00 00 00",                // 185: padding
    "01 00 00 00 00",          // 188: texture.format: ""
    "00 00 00",                // 193: padding
    "00 00 00 00",             // 196: texture.data: count 0
    "00 00 00 00",             // 200: uv_coordinates: count 0
    "01 00 00 00 00",          // 204: text: ""
    "00 00 00",                // 209: padding
    "01 00 00 00 00",          // 212: mesh_resource: ""
    "00 00 00",                // 217: padding
    "01 00 00 00 00",          // 220: mesh_file.filename: ""
    "00 00 00",                // 225: padding
    "00 00 00 00",             // 228: mesh_file.data: count 0
    "01",                      // 232: mesh_use_embedded_materials = true
];

#[test]
fn marker_array_cdr_bytes() {
    let expected = hex(MARKERS_CDR);
    assert_eq!(expected.len(), 4 + 233);
    assert_eq!(fixed_markers().to_cdr(), expected);
    assert_eq!(MarkerArray::from_cdr(&expected), Ok(fixed_markers()));
}

#[test]
fn malformed_payloads_are_errors() {
    let pose = hex(POSE_CDR);
    // Every truncation fails cleanly.
    for n in 0..pose.len() {
        assert!(
            PoseWithCovarianceStamped::from_cdr(&pose[..n]).is_err(),
            "prefix of {n} bytes"
        );
    }
    // Big-endian encapsulation (00 00) is not what rmw_zenoh sends.
    let mut be = pose.clone();
    be[1] = 0x00;
    assert_eq!(
        PoseWithCovarianceStamped::from_cdr(&be),
        Err(CdrError::Encapsulation([0, 0, 0, 0]))
    );
    let mut long = pose.clone();
    long.push(0);
    assert_eq!(
        PoseWithCovarianceStamped::from_cdr(&long),
        Err(CdrError::Trailing(1))
    );
    // A frame_id without its NUL.
    let mut no_nul = pose.clone();
    no_nul[4 + 17] = b'!';
    assert!(matches!(
        PoseWithCovarianceStamped::from_cdr(&no_nul),
        Err(CdrError::BadString {
            field: "Header.frame_id",
            ..
        })
    ));
    // A marker count no payload of this size can hold is refused before allocating.
    let mut huge = hex(MARKERS_CDR);
    huge[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(
        MarkerArray::from_cdr(&huge),
        Err(CdrError::Truncated { .. })
    ));
    // A bool byte of 2.
    let mut bool2 = hex(MARKERS_CDR);
    *bool2.last_mut().unwrap() = 2;
    assert!(matches!(
        MarkerArray::from_cdr(&bool2),
        Err(CdrError::BadBool { value: 2, .. })
    ));
}
