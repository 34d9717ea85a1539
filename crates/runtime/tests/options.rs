//! A node's options survive the file a launcher hands it, whole.

use setloc_coop::{CoopOptions, FaultyNeighbours, NlosRanges, ProtocolMode, Refinement};
use setloc_model::csp::MaxOutliers;
use setloc_runtime::{Input, NetOptions, NodeOptions};
use std::time::Duration;

fn options() -> NodeOptions {
    let mut coop = CoopOptions {
        method: Refinement::Repave,
        max_faulty_neighbours: FaultyNeighbours::Percent(34),
        max_nlos_ranges: NlosRanges::Fixed(2),
        ..Default::default()
    };
    coop.solve.eps = 0.05;
    coop.solve.max_outliers = MaxOutliers::Fixed(1);
    coop.solve.max_boxes = 1234;
    NodeOptions {
        id: 7,
        input: Input::Dataset("flight.json".into()),
        listen: "tcp/127.0.0.1:7447".into(),
        connect: vec!["tcp/127.0.0.1:7448".into()],
        fleet: "f".into(),
        key_file: None,
        out: "7.json".into(),
        ros2: Some(3),
        coop,
        net: NetOptions {
            drop: 0.25,
            silence: Duration::from_millis(150),
            deadline: Duration::from_secs(9),
            protocol: ProtocolMode::Eager,
        },
        stdin_lifeline: true,
        quiet: true,
        exit_after_round: Some(2),
    }
}

#[test]
fn node_options_round_trip_through_their_file() {
    let dir = std::env::temp_dir().join(format!("setloc-options-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("node.json");
    let o = options();
    o.write(&p).unwrap();
    let back = NodeOptions::read(&p).unwrap();
    assert_eq!(back, o);
    // The default solve has infinite attitude precisions: they must come back infinite.
    assert!(back.coop.solve.attitude_eps.iter().all(|e| e.is_infinite()));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_garbled_options_file_is_an_error_naming_it() {
    let dir = std::env::temp_dir().join(format!("setloc-options-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("node.json");
    let text = serde_json::to_string(&options())
        .unwrap()
        .replace("\"Eager\"", "\"Sometimes\"");
    std::fs::write(&p, text).unwrap();
    let err = format!("{:#}", NodeOptions::read(&p).unwrap_err());
    assert!(
        err.contains("node.json") && err.contains("Sometimes"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
