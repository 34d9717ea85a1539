//! Several base stations (scenario revision 1.1): both forms read to the same scenario, a
//! single-station scenario is still written in revision 1.0's form, several stations round-trip,
//! a second station's range constrains the drone, and every malformed mixture is an error
//! naming the file, the field and the value.

use serde_json::{Value, json};
use setloc_model::Scenario;
use setloc_model::csp::{SolveOptions, solve_drone};

mod common;

fn coop() -> Value {
    let text = std::fs::read_to_string(common::codac("coop_scenario.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The Codac cooperative scenario rewritten in revision 1.1's form: its station as
/// `base_stations[0]` with id `id`, each `base_dist` as a `base_ranges` entry naming it.
fn revision_1_1(id: i64) -> Value {
    let mut v = coop();
    let pos = v["base_station"].take();
    let o = v.as_object_mut().unwrap();
    o.remove("base_station");
    o.insert("base_stations".into(), json!([{"id": id, "pos": pos}]));
    for d in v["drones"].as_array_mut().unwrap() {
        let m = d["meas"].as_object_mut().unwrap();
        let mut r = m.remove("base_dist").unwrap();
        r["station"] = id.into();
        m.insert("base_ranges".into(), json!([r]));
    }
    v
}

/// The true distance from drone `k` of `v` to `pos`, widened by ±`b`.
fn range_to(v: &Value, k: usize, pos: [f64; 3], b: f64) -> (f64, f64) {
    let t = &v["drones"][k]["true_pose"];
    let p = [&t["x"], &t["y"], &t["z"]].map(|c| c.as_f64().unwrap());
    let d = (0..3).map(|a| (p[a] - pos[a]).powi(2)).sum::<f64>().sqrt();
    (d - b, d + b)
}

#[test]
fn both_forms_read_to_the_same_scenario() {
    let old = Scenario::from_json_str(&coop().to_string(), "1.0").unwrap();
    let new = Scenario::from_json_str(&revision_1_1(0).to_string(), "1.1").unwrap();
    assert_eq!(old, new);
    assert_eq!(old.base_stations.len(), 1);
    assert!(old.drones.iter().all(|d| d.base_ranges.len() == 1));
    // One station of id 0: written as revision 1.0, so such files read and write as before.
    let text = new.to_json().unwrap();
    assert!(text.contains("\"base_station\"") && !text.contains("base_stations"));
    assert!(text.contains("\"base_dist\": {") && !text.contains("base_ranges"));
    assert_eq!(Scenario::from_json_str(&text, "again").unwrap(), old);
}

#[test]
fn several_stations_round_trip_and_constrain_the_drone() {
    let mut v = revision_1_1(7);
    let second = [0.2, 3.8, 0.4];
    v["base_stations"]
        .as_array_mut()
        .unwrap()
        .push(json!({"id": 9, "pos": second}));
    // Drone 3 has no image point: its domain is the base-range arc, which a second station cuts.
    let (lo, hi) = range_to(&v, 3, second, 0.05);
    v["drones"][3]["meas"]["base_ranges"]
        .as_array_mut()
        .unwrap()
        .push(json!({"station": 9, "lo": lo, "hi": hi}));
    let two = Scenario::from_json_str(&v.to_string(), "two").unwrap();
    let d3 = &two.drones[3];
    assert_eq!(two.base_stations.len(), 2);
    assert_eq!(
        d3.base_ranges.iter().map(|r| r.station).collect::<Vec<_>>(),
        [0, 1]
    );
    assert_eq!(two.station_pos(&d3.base_ranges[1]), second);
    let text = two.to_json().unwrap();
    assert!(text.contains("base_stations") && text.contains("base_ranges"));
    assert!(!text.contains("\"base_station\"") && !text.contains("\"base_dist\": {"));
    assert_eq!(Scenario::from_json_str(&text, "again").unwrap(), two);

    let one = Scenario::from_json_str(&coop().to_string(), "one").unwrap();
    let opts = SolveOptions {
        eps: 0.05,
        yaw_eps: 0.05,
        ..Default::default()
    };
    let area = |s: &Scenario| {
        let dom = solve_drone(s, &s.drones[3], &opts, &[]).unwrap();
        let t = s.drones[3].true_pose.unwrap();
        assert!(
            dom.boxes3()
                .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw)),
            "the truth is in the domain"
        );
        dom.boxes3().map(|b| b[0].wid() * b[1].wid()).sum::<f64>()
    };
    let (a1, a2) = (area(&one), area(&two));
    assert!(a2 < 0.5 * a1, "a second station cuts the arc: {a2} vs {a1}");
}

#[test]
fn malformed_stations_name_file_field_and_value() {
    let both = {
        let mut v = revision_1_1(7);
        v["base_station"] = json!([1.0, 2.0, 3.0]);
        v
    };
    let neither = {
        let mut v = coop();
        v.as_object_mut().unwrap().remove("base_station");
        v
    };
    let duplicate = {
        let mut v = revision_1_1(7);
        let s = v["base_stations"][0].clone();
        v["base_stations"].as_array_mut().unwrap().push(s);
        v
    };
    let unknown = {
        let mut v = revision_1_1(7);
        v["drones"][2]["meas"]["base_ranges"][0]["station"] = 42.into();
        v
    };
    let negative = {
        let mut v = revision_1_1(7);
        v["drones"][1]["meas"]["base_ranges"][0]["lo"] = (-0.5).into();
        v
    };
    let old_range_in_new_file = {
        let mut v = revision_1_1(7);
        v["drones"][0]["meas"]["base_dist"] = json!({"lo": 1.0, "hi": 2.0});
        v
    };
    let new_range_in_old_file = {
        let mut v = coop();
        v["drones"][0]["meas"]["base_ranges"] = json!([{"station": 0, "lo": 1.0, "hi": 2.0}]);
        v
    };
    #[rustfmt::skip]
    let table: [(Value, &str, &str); 7] = [
        (both, "base_stations", "not both"),
        (neither, "base_station", "(missing)"),
        (duplicate, "base_stations[1].id", "7"),
        (unknown, "drones[2].meas.base_ranges[0].station", "42"),
        (negative, "drones[1].meas.base_ranges[0].lo", "-0.5"),
        (old_range_in_new_file, "drones[0].meas.base_dist", "base_ranges"),
        (new_range_in_old_file, "drones[0].meas.base_ranges", "base_dist"),
    ];
    for (v, path, value) in table {
        let err = Scenario::from_json_str(&v.to_string(), "bad.json").expect_err(path);
        let msg = err.to_string();
        assert!(msg.starts_with("bad.json"), "{msg}");
        assert_eq!(err.path(), Some(path), "{msg}");
        assert!(msg.contains(value), "{path}: {msg}");
    }
}
