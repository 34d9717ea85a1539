//! The two Codac reference scenarios parse, project as the Python script does, and round-trip.

use setloc_model::Scenario;

mod common;

use common::codac as data;

#[test]
fn single_drone_scenario_parses() {
    let s = Scenario::from_path(data("scenario.json")).unwrap();
    assert_eq!(
        (s.drones.len(), s.landmarks.len(), s.inter_dist.len()),
        (1, 5, 0)
    );
    assert_eq!(s.seed, Some(20240501));
    assert_eq!(s.generator.as_deref(), Some("sivia_drone.py"));
    let d = &s.drones[0];
    assert_eq!(d.image.len(), 5);
    // lo/hi are taken verbatim from the file
    assert_eq!(d.z.inf(), 1.4550011257515512);
    assert_eq!(d.z.sup(), 1.475001125751551);
    assert_eq!(d.image[0].u.inf(), 135.69844170389507);
    assert_eq!(s.room[0].sup(), 4.0);
    assert!(
        s.landmarks
            .iter()
            .all(|l| l.pos.iter().all(|c| c.wid() == 0.0))
    );
}

#[test]
fn coop_scenario_parses() {
    let s = Scenario::from_path(data("coop_scenario.json")).unwrap();
    assert_eq!(
        (s.drones.len(), s.landmarks.len(), s.inter_dist.len()),
        (4, 9, 6)
    );
    let seen: Vec<usize> = s.drones.iter().map(|d| d.image.len()).collect();
    assert_eq!(seen, [5, 3, 1, 0]);
    assert!(s.drones.iter().all(|d| d.base_ranges.len() == 1));
    for m in &s.inter_dist {
        assert!(m.d.contains(m.truth.unwrap()));
    }
}

#[test]
fn camera_reproduces_the_true_pixels() {
    for file in ["scenario.json", "coop_scenario.json"] {
        let s = Scenario::from_path(data(file)).unwrap();
        let mut n = 0;
        for d in &s.drones {
            let pose = d.true_pose.unwrap();
            for o in &d.image {
                let l = s.landmarks[o.landmark].pos.map(|c| c.mid());
                let (u, v) = s.camera.project(&pose, l).unwrap();
                let (tu, tv) = o.true_uv.unwrap();
                assert!(
                    (u - tu).abs() < 1e-9 && (v - tv).abs() < 1e-9,
                    "{file}: {u} {v} vs {tu} {tv}"
                );
                assert!(s.camera.in_image(u, v));
                n += 1;
            }
        }
        assert!(n > 0);
    }
}

#[test]
fn round_trip_through_json() {
    for file in ["scenario.json", "coop_scenario.json"] {
        let s = Scenario::from_path(data(file)).unwrap();
        let text = s.to_json().unwrap();
        let mut back = Scenario::from_json_str(&text, "roundtrip").unwrap();
        let (r0, r1) = (s.camera.body_to_camera.rot, back.camera.body_to_camera.rot);
        assert!(
            r0.iter()
                .flatten()
                .zip(r1.iter().flatten())
                .all(|(a, b)| (a - b).abs() < 1e-15)
        );
        back.camera = s.camera;
        assert_eq!(back, s, "{file}");
        // and the text is a fixed point after one trip
        assert_eq!(back.to_json().unwrap(), text);
    }
}

#[test]
fn landmark_boxes_round_trip() {
    let text = std::fs::read_to_string(data("scenario.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["landmarks"][0]["pos"][2] = serde_json::json!([0.9, 1.1]);
    let s = Scenario::from_json_str(&v.to_string(), "boxes").unwrap();
    assert_eq!(
        (s.landmarks[0].pos[2].inf(), s.landmarks[0].pos[2].sup()),
        (0.9, 1.1)
    );
    let back = Scenario::from_json_str(&s.to_json().unwrap(), "boxes2").unwrap();
    assert_eq!(back.landmarks, s.landmarks);
}

/// Every `lo`/`hi` literal of the file, parsed by `str::parse` (correctly rounded), equals the
/// corresponding bound of the native scenario bit for bit.
#[test]
fn bounds_are_read_bit_for_bit() {
    let text = std::fs::read_to_string(data("coop_scenario.json")).unwrap();
    let mut literal: Vec<u64> = Vec::new();
    for key in ["\"lo\":", "\"hi\":"] {
        for piece in text.split(key).skip(1) {
            let tok: String = piece
                .trim_start()
                .chars()
                .take_while(|c| !matches!(c, ',' | '}' | '\n'))
                .collect();
            literal.push(tok.trim().parse::<f64>().unwrap().to_bits());
        }
    }
    let s = Scenario::from_json_str(&text, "coop").unwrap();
    let mut native: Vec<u64> = Vec::new();
    let mut push =
        |i: setloc_interval::Interval| native.extend([i.inf().to_bits(), i.sup().to_bits()]);
    for d in &s.drones {
        [d.z, d.roll, d.pitch, d.base_ranges[0].d]
            .into_iter()
            .for_each(&mut push);
        d.image
            .iter()
            .for_each(|o| [o.u, o.v].into_iter().for_each(&mut push));
    }
    s.inter_dist.iter().for_each(|m| push(m.d));
    literal.sort_unstable();
    native.sort_unstable();
    assert_eq!(literal.len(), native.len());
    assert_eq!(literal, native);
}
