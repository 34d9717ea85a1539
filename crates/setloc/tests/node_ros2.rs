//! `setloc node --ros2 DOMAIN` end to end: the test is a Zenoh peer on 127.0.0.1 listening the
//! way an rmw_zenoh subscriber and `ros2 node list` would (on `DOMAIN/**` and the
//! `@ros2_lv/DOMAIN/**` liveliness space); real node processes connect to it. For every drone
//! and epoch the pose and the cubes must arrive, decode, and agree with the node's own part
//! file: stamp = epoch time, position = centre of the final hull, covariance = the box bound of
//! docs/ros2.md, cubes containing the part's boxes; attachments numbered 1, 2, ... with the
//! GID of a liveliness token that names the node and topic, withdrawn when the node ends.
//! `setloc fleet --ros2 --connect` likewise.

mod common;
use common::*;

use serde_json::Value;
use setloc_interval::Interval;
use setloc_model::{Dataset, DroneResult, ResultFile, Scenario};
use setloc_zenoh::setloc_ros2::msgs::Marker;
use setloc_zenoh::setloc_ros2::{
    Attachment, Header, MarkerArray, Message, PoseBox, PoseWithCovarianceStamped, keys,
    pose_message,
};
use setloc_zenoh::zenoh::Wait;
use setloc_zenoh::zenoh::handlers::FifoChannelHandler;
use setloc_zenoh::zenoh::pubsub::Subscriber;
use setloc_zenoh::zenoh::sample::{Sample, SampleKind};
use setloc_zenoh::{PeerConfig, free_ports, zenoh};
use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::PI;
use std::io::Read;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Everything (processes, messages) must be done by then; a release run takes about a second.
const LIMIT: Duration = Duration::from_secs(25);
/// The fleet key the nodes of the first test share (any 16 bytes or more).
const KEY: &str = "node-ros2-test-fleet-key-0123456789";

/// The two topics of a drone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Topic {
    Pose,
    Boxes,
}

impl Topic {
    const ALL: [Topic; 2] = [Topic::Pose, Topic::Boxes];

    fn name(self) -> &'static str {
        match self {
            Topic::Pose => "pose",
            Topic::Boxes => "boxes",
        }
    }

    fn dds_type(self) -> (&'static str, &'static str) {
        match self {
            Topic::Pose => (
                PoseWithCovarianceStamped::DDS_TYPE_NAME,
                PoseWithCovarianceStamped::TYPE_HASH,
            ),
            Topic::Boxes => (MarkerArray::DDS_TYPE_NAME, MarkerArray::TYPE_HASH),
        }
    }

    /// The data key of drone `id`'s topic, as rmw_zenoh spells it.
    fn key(self, domain: u32, id: u32) -> String {
        let (ty, hash) = self.dds_type();
        keys::topic_key(
            domain,
            &format!("/setloc/drone_{id}/{}", self.name()),
            ty,
            hash,
        )
    }
}

/// One sample heard: its attachment and payload.
struct Heard {
    attachment: Attachment,
    payload: Vec<u8>,
}

/// The test's Zenoh peer: what it heard on the domain's data keys and liveliness tokens.
struct RosListener {
    domain: u32,
    endpoint: String,
    _session: zenoh::Session,
    data: Subscriber<FifoChannelHandler<Sample>>,
    tokens: Subscriber<FifoChannelHandler<Sample>>,
    heard: BTreeMap<(u32, Topic), Vec<Heard>>,
    declared: BTreeSet<String>,
    withdrawn: BTreeSet<String>,
}

impl RosListener {
    /// A peer listening on a free port of 127.0.0.1, multicast scouting off, subscribed before
    /// any node starts (so that nothing a node publishes is missed).
    fn open(domain: u32) -> RosListener {
        let port = free_ports(1).expect("a free port on 127.0.0.1")[0];
        let endpoint = format!("tcp/127.0.0.1:{port}");
        let cfg = PeerConfig {
            listen: vec![endpoint.clone()],
            gossip: false,
            ..Default::default()
        };
        let session = zenoh::open(cfg.to_zenoh().unwrap()).wait().unwrap();
        let data = session
            .declare_subscriber(format!("{domain}/**"))
            .wait()
            .unwrap();
        let tokens = session
            .liveliness()
            .declare_subscriber(keys::liveliness_selector(domain))
            .history(true)
            .wait()
            .unwrap();
        RosListener {
            domain,
            endpoint,
            _session: session,
            data,
            tokens,
            heard: BTreeMap::new(),
            declared: BTreeSet::new(),
            withdrawn: BTreeSet::new(),
        }
    }

    /// Takes in what has arrived; a data key that is none of the nodes' topics fails.
    fn poll(&mut self) {
        while let Ok(Some(s)) = self.tokens.try_recv() {
            let key = s.key_expr().as_str().to_owned();
            match s.kind() {
                SampleKind::Put => self.declared.insert(key),
                SampleKind::Delete => self.withdrawn.insert(key),
            };
        }
        while let Ok(Some(s)) = self.data.try_recv() {
            let key = s.key_expr().as_str();
            let (id, topic) = parse_data_key(self.domain, key);
            let attachment = s
                .attachment()
                .unwrap_or_else(|| panic!("{key}: no attachment (rmw_zenoh requires one)"));
            let attachment = Attachment::decode(&attachment.to_bytes())
                .unwrap_or_else(|e| panic!("{key}: attachment: {e}"));
            self.heard.entry((id, topic)).or_default().push(Heard {
                attachment,
                payload: s.payload().to_bytes().into_owned(),
            });
        }
    }

    /// What is still missing of `want` (samples per drone and topic, and the three tokens of
    /// each drone), in words; empty when everything is there.
    fn missing(&self, want: &BTreeMap<u32, usize>) -> Vec<String> {
        let mut m = Vec::new();
        for (&id, &n) in want {
            for topic in Topic::ALL {
                let got = self.heard.get(&(id, topic)).map_or(0, Vec::len);
                if got < n {
                    m.push(format!(
                        "drone {id} ~/{}: {got} of {n} samples",
                        topic.name()
                    ));
                }
            }
            if self.tokens_of(id).is_none() {
                m.push(format!("drone {id}: node and publisher liveliness tokens"));
            }
        }
        m
    }

    /// Polls until `want` is all heard; fails naming what is missing at `deadline`.
    fn wait_for(&mut self, want: &BTreeMap<u32, usize>, deadline: Instant, what: &str) {
        loop {
            self.poll();
            let missing = self.missing(want);
            if missing.is_empty() {
                return;
            }
            assert!(
                Instant::now() < deadline,
                "timed out after {LIMIT:?} ({what}), never heard: {}",
                missing.join("; ")
            );
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    /// Polls until every token of drones `ids` is withdrawn (ROS tools see the nodes leave);
    /// fails naming those still there at `deadline`.
    fn wait_withdrawn(&mut self, ids: &[u32], deadline: Instant) {
        loop {
            self.poll();
            let left: Vec<String> = ids
                .iter()
                .filter_map(|&id| self.tokens_of(id))
                .flat_map(|(node, [pose, boxes])| [node, pose, boxes])
                .filter(|t| !self.withdrawn.contains(t))
                .collect();
            if left.is_empty() {
                return;
            }
            assert!(
                Instant::now() < deadline,
                "timed out after {LIMIT:?}: tokens of ended nodes still declared: {}",
                left.join(" ")
            );
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    /// Drone `id`'s node token and its two publisher tokens (pose, boxes), checked against
    /// rmw_zenoh's layout: one session id and node id, node /setloc/drone_<id>, the topic, its
    /// type and hash, QoS keep-last 10. `None` until all three are declared.
    fn tokens_of(&self, id: u32) -> Option<(String, [String; 2])> {
        let name = format!("drone_{id}");
        let parts = |t: &String| -> Vec<String> { t.split('/').map(str::to_owned).collect() };
        let mine: Vec<Vec<String>> = self
            .declared
            .iter()
            .map(parts)
            .filter(|p| p.len() >= 9 && p[6..9] == ["%", "%setloc", name.as_str()])
            .collect();
        let node = mine.iter().find(|p| p[5] == "NN")?;
        assert_eq!(node.len(), 9, "node token {}", node.join("/"));
        assert_eq!(node[..2], ["@ros2_lv".to_owned(), self.domain.to_string()]);
        assert_eq!(node[3], node[4], "a node token's entity id is its node id");
        let publisher = |topic: Topic| -> Option<String> {
            let (ty, hash) = topic.dds_type();
            let rest = [
                format!("%setloc%{name}%{}", topic.name()),
                ty.to_owned(),
                hash.to_owned(),
                "::,10:,:,:,,".to_owned(),
            ];
            let p = mine
                .iter()
                .find(|p| p[5] == "MP" && p.get(9) == rest.first())?;
            assert_eq!(p[9..], rest, "publisher token {}", p.join("/"));
            // Same session (zid) and node id as the node token, its own entity id.
            assert_eq!(p[..4], node[..4], "publisher token {}", p.join("/"));
            assert_ne!(p[4], node[4], "publisher token {}", p.join("/"));
            Some(p.join("/"))
        };
        Some((
            node.join("/"),
            [publisher(Topic::Pose)?, publisher(Topic::Boxes)?],
        ))
    }
}

/// `(drone id, topic)` of data key `<domain>/setloc/drone_<id>/<topic>/<type>/<hash>`.
fn parse_data_key(domain: u32, key: &str) -> (u32, Topic) {
    let id = key
        .strip_prefix(&format!("{domain}/setloc/drone_"))
        .and_then(|r| r.split('/').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{key}: not a topic of a setloc node"));
    let topic = Topic::ALL
        .into_iter()
        .find(|t| t.key(domain, id) == key)
        .unwrap_or_else(|| panic!("{key}: not drone {id}'s pose or boxes key"));
    (id, topic)
}

/// One epoch of one drone as its result says: time, final domain, altitude enclosure.
struct Expected {
    t: f64,
    drone: DroneResult,
    z: Interval,
}

fn iv(b: [f64; 2]) -> Interval {
    Interval::new(b[0], b[1])
}

/// `a - b` for `f32` values, which is exact when their exponents are close (as here: cube
/// coordinates and sizes of a room); checked, so that the enclosure test below is exact.
fn exact_sub(a: f64, b: f64) -> f64 {
    let s = a - b;
    let bv = s - a;
    let err = (a - (s - bv)) + (-b - bv);
    assert_eq!(err, 0.0, "{a} - {b} is not exact in f64");
    s
}

/// Checks drone `id`'s samples against its results, epoch by epoch: one pose and one
/// MarkerArray each, in order, attachments 1, 2, ... carrying the GID of the topic's token,
/// stamped by the wall clock within `[t0, t1]`.
fn check_drone(l: &RosListener, id: u32, want: &[Expected], (t0, t1): (i64, i64)) {
    let (_, publishers) = l.tokens_of(id).expect("tokens checked before");
    for (topic, token) in Topic::ALL.into_iter().zip(&publishers) {
        let heard = &l.heard[&(id, topic)];
        assert_eq!(
            heard.len(),
            want.len(),
            "drone {id} ~/{}: one sample per epoch",
            topic.name()
        );
        for (k, (h, e)) in heard.iter().zip(want).enumerate() {
            let what = format!("drone {id} ~/{} t = {}", topic.name(), e.t);
            let a = &h.attachment;
            assert_eq!(a.sequence_number, k as i64 + 1, "{what}: sequence number");
            assert_eq!(a.gid, keys::gid(token), "{what}: GID of {token}");
            assert!(
                (t0..=t1).contains(&a.source_timestamp),
                "{what}: source timestamp {} outside the run [{t0}, {t1}]",
                a.source_timestamp
            );
            assert_eq!(&h.payload[..4], [0, 1, 0, 0], "{what}: CDR LE header");
            let header = match topic {
                Topic::Pose => check_pose(&h.payload, e, &what),
                Topic::Boxes => check_boxes(&h.payload, e, &what),
            };
            assert_eq!(header.frame_id, "world", "{what}");
            let stamp = f64::from(header.stamp.sec) + f64::from(header.stamp.nanosec) * 1e-9;
            assert!(
                f64::from(header.stamp.sec) == e.t.floor() && (stamp - e.t).abs() < 2e-9,
                "{what}: stamp {:?} is not the epoch time",
                header.stamp
            );
        }
    }
}

fn check_pose(payload: &[u8], e: &Expected, what: &str) -> Header {
    let m = PoseWithCovarianceStamped::from_cdr(payload)
        .unwrap_or_else(|err| panic!("{what}: {err:?}"));
    let hull = e.drone.hull.expect("published epochs have a domain");
    let (x, y, yaw) = (iv(hull[0]), iv(hull[1]), iv(hull[2]));
    let p = m.pose.position;
    assert_eq!(
        [p.x, p.y, p.z],
        [x.mid(), y.mid(), e.z.mid()],
        "{what}: centre of the final hull"
    );
    let half = 0.5 * yaw.mid();
    let q = m.pose.orientation;
    assert!(
        q.x == 0.0
            && q.y == 0.0
            && (q.z - half.sin()).abs() < 1e-15
            && (q.w - half.cos()).abs() < 1e-15,
        "{what}: orientation {q:?} is not the yaw centre {}",
        yaw.mid()
    );
    // docs/ros2.md: diagonal σ² = r², the largest distance from the centre to a face, rounded
    // up (a bound: never below, and only by rounding above); π² for roll and pitch; the
    // yaw's own bound, at most π².
    let c = &m.covariance;
    let bound = |v: f64, iv: Interval, centre: f64, axis: &str| {
        let r = (centre - iv.inf()).max(iv.sup() - centre);
        assert!(
            v.sqrt() >= r && v <= r * r * (1.0 + 1e-12) + 1e-300,
            "{what}: {axis} variance {v} is not the bound {r}² of {iv:?}"
        );
    };
    bound(c[0], x, p.x, "x");
    bound(c[7], y, p.y, "y");
    bound(c[14], e.z, p.z, "z");
    for (v, axis) in [(c[21], "roll"), (c[28], "pitch")] {
        assert!(
            (PI * PI..=PI * PI * (1.0 + 1e-12)).contains(&v),
            "{what}: {axis} variance {v}"
        );
    }
    let r = (yaw.mid() - yaw.inf()).max(yaw.sup() - yaw.mid());
    assert!(
        c[35].sqrt() >= r.min(PI) && c[35] <= PI * PI * (1.0 + 1e-12),
        "{what}: yaw variance {} for a yaw radius {r}",
        c[35]
    );
    for (k, v) in c.iter().enumerate() {
        assert!(k % 7 == 0 || *v == 0.0, "{what}: covariance[{k}] = {v}");
    }
    // And bit for bit what setloc-ros2 makes of that box (its rounding rules are tested there).
    let pose = PoseBox {
        position: [x, y, e.z],
        yaw,
    };
    assert_eq!(
        Ok(&m),
        pose_message(m.header.clone(), &pose).as_ref(),
        "{what}"
    );
    m.header
}

fn check_boxes(payload: &[u8], e: &Expected, what: &str) -> Header {
    let m = MarkerArray::from_cdr(payload).unwrap_or_else(|err| panic!("{what}: {err:?}"));
    let boxes = &e.drone.boxes;
    assert!(!boxes.is_empty(), "{what}: the result has boxes");
    assert_eq!(
        m.markers.len(),
        boxes.len() + 1,
        "{what}: DELETEALL + a cube per box"
    );
    let clear = &m.markers[0];
    assert_eq!(
        (clear.action, clear.ns.as_str()),
        (Marker::DELETEALL, "setloc_boxes"),
        "{what}"
    );
    for (k, (cube, b)) in m.markers[1..].iter().zip(boxes).enumerate() {
        assert_eq!(
            (cube.id, cube.kind, cube.action, cube.ns.as_str()),
            (k as i32, Marker::CUBE, Marker::ADD, "setloc_boxes"),
            "{what}: cube {k}"
        );
        assert_eq!(cube.header, clear.header, "{what}: cube {k}");
        let (c, s) = (cube.pose.position, cube.scale);
        for (axis, centre, size, side) in [
            ("x", c.x, s.x, iv(b[0])),
            ("y", c.y, s.y, iv(b[1])),
            ("z", c.z, s.z, e.z),
        ] {
            // Exact in real arithmetic: centre and size are f32 values, halving is exact.
            let (lo, hi) = (
                exact_sub(centre, size / 2.0),
                exact_sub(centre, -size / 2.0),
            );
            assert!(
                lo <= side.inf() && side.sup() <= hi,
                "{what}: cube {k} {axis} [{lo}, {hi}] does not contain {side:?}"
            );
            // And is no wider than f32 rounding needs (a few f32 ulps of the coordinates).
            assert!(
                side.inf() - lo < 1e-6 && hi - side.sup() < 1e-6,
                "{what}: cube {k} {axis} [{lo}, {hi}] is loose about {side:?}"
            );
        }
    }
    clear.header.clone()
}

/// Nodes started by a test; killed if the test fails first.
struct Nodes(Vec<(u32, Child)>);

impl Drop for Nodes {
    fn drop(&mut self) {
        for (_, c) in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn now_ns() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_nanos() as i64
}

fn sim(dir: &Path) -> std::path::PathBuf {
    let p = dir.join("ds.json");
    let o = setloc(&[
        "sim",
        "--drones",
        "4",
        "--duration",
        "0.5",
        "--seed",
        "7",
        "--out",
        s(&p),
    ]);
    assert!(o.status.success(), "setloc sim: {}", stderr(&o));
    p
}

#[test]
fn every_node_publishes_each_epochs_pose_and_cubes_as_its_part_file_says() {
    const DOMAIN: u32 = 17;
    let dir = temp_dir("node_ros2");
    let ds_path = sim(&dir);
    let ds = Dataset::from_path(&ds_path).unwrap();
    assert!(ds.epochs.len() >= 3, "{} epochs", ds.epochs.len());
    let ids: Vec<u32> = ds.epochs[0].scenario.drones.iter().map(|d| d.id).collect();

    let mut ros = RosListener::open(DOMAIN);
    let deadline = Instant::now() + LIMIT;
    let t0 = now_ns();
    // As `setloc fleet` launches them (key in the environment, a full mesh, each node
    // connecting to those before it), every node also connecting to the ROS peer.
    let ports = free_ports(ids.len()).expect("free ports on 127.0.0.1");
    let ep = |p: u16| format!("tcp/127.0.0.1:{p}");
    let mut nodes = Nodes(Vec::new());
    for (k, &id) in ids.iter().enumerate() {
        let mut c = Command::new(env!("CARGO_BIN_EXE_setloc"));
        c.args(["node", "--id", &id.to_string(), "--dataset", s(&ds_path)])
            .args(["--listen", &ep(ports[k]), "--eps", "0.05"])
            .args(["--ros2", &DOMAIN.to_string(), "--stdin-lifeline"])
            .arg("--out")
            .arg(dir.join(format!("{id}.json")))
            .arg("--connect")
            .arg(&ros.endpoint)
            .args(ports[..k].iter().map(|&p| ep(p)))
            .env("SETLOC_FLEET_KEY", KEY)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        nodes.0.push((id, c.spawn().expect("start setloc node")));
    }
    // Every node ends, successfully, within the limit.
    let mut running: Vec<usize> = (0..ids.len()).collect();
    while !running.is_empty() {
        ros.poll();
        running.retain(|&k| {
            let (id, c) = &mut nodes.0[k];
            let Some(st) = c.try_wait().unwrap() else {
                return true;
            };
            let mut err = String::new();
            let _ = c.stderr.take().unwrap().read_to_string(&mut err);
            assert!(st.success(), "node {id}: {st}\n{err}");
            false
        });
        let waiting: Vec<u32> = running.iter().map(|&k| ids[k]).collect();
        assert!(
            Instant::now() < deadline,
            "timed out after {LIMIT:?}: nodes {waiting:?} still running"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let t1 = now_ns();

    let mut want = BTreeMap::new();
    let mut expected = BTreeMap::new();
    for &id in &ids {
        let p = dir.join(format!("{id}.json"));
        let part: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        let epochs = part["epochs"].as_array().unwrap();
        assert_eq!(epochs.len(), ds.epochs.len(), "{}", p.display());
        let mine: Vec<Expected> = epochs
            .iter()
            .zip(&ds.epochs)
            .map(|(e, d)| {
                let drone: DroneResult = serde_json::from_value(e["drone"].clone()).unwrap();
                assert_eq!(e["t"].as_f64(), Some(d.t), "{}", p.display());
                let meas = d.scenario.drones.iter().find(|m| m.id == id).unwrap();
                Expected {
                    t: d.t,
                    drone,
                    z: meas.z,
                }
            })
            // An empty domain publishes nothing.
            .filter(|e| e.drone.hull.is_some())
            .collect();
        assert_eq!(mine.len(), ds.epochs.len(), "drone {id}: empty domains");
        want.insert(id, mine.len());
        expected.insert(id, mine);
    }
    ros.wait_for(&want, deadline, "samples of finished nodes");
    for (&id, e) in &expected {
        check_drone(&ros, id, e, (t0, t1));
    }
    ros.wait_withdrawn(&ids, deadline);
}

#[test]
fn fleet_passes_ros2_to_every_node_and_connects_them_to_the_ros_peer() {
    const DOMAIN: u32 = 18;
    let dir = temp_dir("fleet_ros2");
    let scenario = testdata("codac/coop_scenario.json");
    let mut ros = RosListener::open(DOMAIN);
    let deadline = Instant::now() + LIMIT;
    let out = dir.join("r.json");
    let t0 = now_ns();
    let o = setloc(&[
        "fleet",
        "--scenario",
        s(&scenario),
        "--eps",
        "0.05",
        "--ros2",
        &DOMAIN.to_string(),
        "--connect",
        &ros.endpoint,
        "--timeout-s",
        &LIMIT.as_secs().to_string(),
        "--out",
        s(&out),
    ]);
    let t1 = now_ns();
    assert!(o.status.success(), "setloc fleet: {}", stderr(&o));
    let result =
        ResultFile::from_json_str(&std::fs::read_to_string(&out).unwrap(), s(&out)).unwrap();
    let scn = Scenario::from_path(&scenario).unwrap();
    assert_eq!(result.drones.len(), scn.drones.len());
    let want: BTreeMap<u32, usize> = result.drones.iter().map(|d| (d.id, 1)).collect();
    ros.wait_for(&want, deadline, "samples of the fleet's nodes");
    for (drone, meas) in result.drones.iter().zip(&scn.drones) {
        let e = Expected {
            t: 0.0,
            drone: drone.clone(),
            z: meas.z,
        };
        check_drone(&ros, drone.id, &[e], (t0, t1));
    }
}
