//! A table of malformed scenarios: each error names the file, the field path and the value.

use serde_json::{Value, json};
use setloc_model::{DataError, Scenario};

mod common;

use common::codac as data;

fn base(name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(data(name)).unwrap()).unwrap()
}

/// Sets (or, with `None`, removes) the field at a `/`-separated JSON pointer.
fn edit(mut v: Value, pointer: &str, new: Option<Value>) -> Value {
    let (parent, key) = pointer.rsplit_once('/').unwrap();
    let p = v.pointer_mut(parent).unwrap();
    match (p, new) {
        (Value::Object(m), Some(n)) => drop(m.insert(key.to_string(), n)),
        (Value::Object(m), None) => drop(m.remove(key)),
        (Value::Array(a), Some(n)) => a[key.parse::<usize>().unwrap()] = n,
        (Value::Array(a), None) => drop(a.remove(key.parse::<usize>().unwrap())),
        _ => panic!("bad pointer {pointer}"),
    }
    v
}

fn check(file: &str, pointer: &str, new: Option<Value>, path: &str, value: &str) {
    let text = edit(base(file), pointer, new).to_string();
    let err = Scenario::from_json_str(&text, "bad.json").expect_err(pointer);
    let msg = err.to_string();
    assert!(msg.starts_with("bad.json"), "{msg}");
    assert_eq!(err.path(), Some(path), "{msg}");
    assert!(
        msg.contains(path) && msg.contains(value),
        "{pointer}: {msg}"
    );
}

#[test]
fn malformed_inputs_name_path_and_value() {
    let s = "scenario.json";
    let c = "coop_scenario.json";
    #[rustfmt::skip]
    let table: &[(&str, &str, Option<Value>, &str, &str)] = &[
        (s, "/drones/0/meas/image/0/u/lo", Some(json!(200.0)), "drones[0].meas.image[0].u", "200"),
        (s, "/drones/0/meas/z/hi", None, "drones[0].meas.z", "missing field `hi`"),
        (s, "/drones/0/meas/roll/lo", Some(json!("abc")), "drones[0].meas.roll.lo", "\"abc\""),
        (s, "/drones/0/meas/base_dist/lo", Some(json!(-0.25)), "drones[0].meas.base_dist.lo", "-0.25"),
        (s, "/drones/0/meas/image/1/landmark", Some(json!(99)), "drones[0].meas.image[1].landmark", "99"),
        (s, "/drones/0/prior/yaw", Some(json!([1.0, 0.5])), "drones[0].prior.yaw", "[1, 0.5]"),
        (s, "/drones/0/prior/x", Some(json!([1.0])), "drones[0].prior.x", "invalid length 1"),
        (s, "/drones", Some(json!([])), "drones", "at least one drone"),
        (s, "/landmarks/0/pos/1", Some(json!([2.0, 1.0])), "landmarks[0].pos[1]", "[2, 1]"),
        (s, "/landmarks/0/pos/1", Some(json!("x")), "landmarks[0].pos[1]", "\"x\""),
        (s, "/landmarks/1/id", Some(json!(0)), "landmarks[1].id", "duplicate"),
        (s, "/schema_version", Some(json!(2)), "schema_version", "2"),
        (s, "/camera/px", Some(json!(0.0)), "camera.px", "0"),
        (s, "/camera/width", Some(json!(-5)), "camera.width", "-5"),
        (s, "/bounds/pixel", Some(json!(-0.5)), "bounds.pixel", "-0.5"),
        (s, "/room/z", Some(json!([3.0, 0.0])), "room.z", "[3, 0]"),
        (s, "/drones/0/id", Some(json!(-1)), "drones[0].id", "-1"),
        (c, "/drones/1/id", Some(json!(0)), "drones[1].id", "duplicate drone id"),
        (c, "/inter_dist/2/j", Some(json!(7)), "inter_dist[2].j", "7"),
        (c, "/inter_dist/0/j", Some(json!(0)), "inter_dist[0].j", "i == j"),
        (c, "/inter_dist/1/lo", Some(json!(-0.01)), "inter_dist[1].lo", "-0.01"),
        (c, "/inter_dist/1/hi", Some(json!(-0.5)), "inter_dist[1]", "-0.5"),
    ];
    for (file, pointer, new, path, value) in table {
        check(file, pointer, new.clone(), path, value);
    }
}

#[test]
fn optional_fields_may_be_absent() {
    let v = edit(base("coop_scenario.json"), "/drones/2/meas/base_dist", None);
    let v = edit(v, "/drones/0/meas/image", None);
    let v = edit(v, "/inter_dist", None);
    let v = edit(v, "/drones/1/true_pose", None);
    let s = Scenario::from_json_str(&v.to_string(), "opt").unwrap();
    assert!(s.drones[2].base_ranges.is_empty());
    assert!(s.drones[0].image.is_empty() && s.inter_dist.is_empty());
    assert_eq!(s.drones[1].true_pose, None);
}

#[test]
fn python_nan_token_names_file_line_and_column() {
    let text = std::fs::read_to_string(data("scenario.json"))
        .unwrap()
        .replace("1.4550011257515512", "NaN");
    let err = Scenario::from_json_str(&text, "nan.json").unwrap_err();
    let DataError::Syntax {
        line,
        column,
        ref path,
        ..
    } = err
    else {
        panic!("{err}")
    };
    let want = text.lines().position(|l| l.contains("NaN")).unwrap() + 1;
    assert_eq!(line, want);
    assert!(column > 0);
    assert_eq!(path, "drones[0].meas.z.lo");
    assert!(
        err.to_string().starts_with(&format!("nan.json:{want}:")),
        "{err}"
    );
}

#[test]
fn overflowing_number_is_rejected() {
    let text = std::fs::read_to_string(data("scenario.json"))
        .unwrap()
        .replace("1.4550011257515512", "1e999");
    let err = Scenario::from_json_str(&text, "big.json").unwrap_err();
    assert!(err.to_string().contains("drones[0].meas.z.lo"), "{err}");
}

#[test]
fn missing_file_names_it() {
    let err = Scenario::from_path("/nonexistent/x.json").unwrap_err();
    assert!(err.to_string().contains("/nonexistent/x.json"), "{err}");
}
