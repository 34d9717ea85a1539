//! Fuzz properties of the file parsers and the solve: valid scenario and dataset files, mutated
//! (numbers of any magnitude and sign, NaN and infinities, intervals widened by any width or
//! moved anywhere, fields deleted, duplicated or of the wrong type, elements duplicated,
//! truncated bytes, random bytes), are parsed from a file and, when they parse, solved with a
//! small box budget in a random solver form, cooperating or not.
//!
//! * Never a panic, never a hang (each case is timed out).
//! * Bad input is an error naming the file; a non-finite or wrong-typed number names its field.
//! * When every measurement interval of the mutated file still holds the truth (the drones'
//!   `true_pose`), a solve that ends without error has the truth in every domain.
//!
//! Cases per property: `PROPTEST_CASES` or the default below (a few seconds each in release).
//! With `SETLOC_FUZZ_STATS` set, each case prints its outcome (`fuzz-case: parse-error`,
//! `solve-error`, `solved`, `checked`) to stderr, to count how many reach the containment check
//! (`--nocapture`).

use proptest::prelude::*;
use proptest::test_runner::{FileFailurePersistence, TestCaseError};
use serde_json::Value;
use setloc_coop::{CoopOptions, solve_epoch};
use setloc_interval::Interval;
use setloc_model::csp::{AttitudeModel, ProjectionForm, SolveOptions};
use setloc_model::{
    DataError, Dataset, FailureEpisode, FailureKind, RandomFailures, Scenario, SimConfig, simulate,
};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// Boxes each paving may process: enough for the unmutated files at the eps drawn here (the
/// largest needs about 2 000), small enough that a runaway case costs milliseconds.
const BUDGET: usize = 5_000;

/// Default cases of each property (`PROPTEST_CASES` overrides): 3 × 1000 cases in about 10 s
/// in release; of the 2000 mutated files about 350 parse, hold the truth and solve, and are
/// checked for containment.
const CASES: u32 = 1000;

fn config(default_cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default_cases);
    ProptestConfig {
        cases,
        // A case still running after this is a hang: the property fails (the cases run in a
        // child process, killed at the timeout).
        timeout: 30_000,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    }
}

fn codac(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata/codac")
        .join(file)
}

/// The valid files the mutations start from: the two Codac scenarios and a small simulated
/// dataset (3 epochs of 4 drones; in the second, drone 0's image is shifted).
struct Originals {
    scenarios: Vec<(String, Scenario)>,
    dataset: (String, Dataset),
}

fn originals() -> &'static Originals {
    static O: OnceLock<Originals> = OnceLock::new();
    O.get_or_init(|| {
        let scenarios = ["scenario.json", "coop_scenario.json"]
            .iter()
            .map(|f| {
                let text = std::fs::read_to_string(codac(f)).unwrap();
                let scn = Scenario::from_json_str(&text, f).unwrap();
                (text, scn)
            })
            .collect();
        let ds = simulate(&SimConfig {
            duration_s: 0.6,
            failures: vec![FailureEpisode {
                drone: 0,
                start_s: 0.1,
                end_s: 0.3,
                kind: FailureKind::Shift,
            }],
            random_failures: RandomFailures {
                per_drone: 0,
                ..SimConfig::default().random_failures
            },
            ..SimConfig::default()
        })
        .unwrap();
        Originals {
            scenarios,
            dataset: (ds.to_json().unwrap(), ds),
        }
    })
}

// ---------------------------------------------------------------------------------------
// The JSON tree: leaves, intervals, keys and arrays, with serde_path_to_error's paths.

#[derive(Default)]
struct Sites {
    numbers: Vec<String>,
    /// `(path, is_object)`: `{lo, hi}` objects and `[lo, hi]` pairs.
    intervals: Vec<(String, bool)>,
    keys: Vec<String>,
    arrays: Vec<String>,
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn sites(v: &Value, path: &str, out: &mut Sites) {
    match v {
        Value::Number(_) => out.numbers.push(path.to_string()),
        Value::Object(m) => {
            if m.get("lo").is_some_and(Value::is_number)
                && m.get("hi").is_some_and(Value::is_number)
            {
                out.intervals.push((path.to_string(), true));
            }
            for (k, c) in m {
                let p = join(path, k);
                out.keys.push(p.clone());
                sites(c, &p, out);
            }
        }
        Value::Array(a) => {
            if a.len() == 2 && a.iter().all(Value::is_number) {
                out.intervals.push((path.to_string(), false));
            }
            if !a.is_empty() {
                out.arrays.push(path.to_string());
            }
            for (k, c) in a.iter().enumerate() {
                sites(c, &format!("{path}[{k}]"), out);
            }
        }
        _ => {}
    }
}

/// Splits `drones[0].meas.z.lo` into keys and indices.
enum Step {
    Key(String),
    Index(usize),
}

fn steps(path: &str) -> Vec<Step> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, rest) = part.split_once('[').unwrap_or((part, ""));
        if !key.is_empty() {
            out.push(Step::Key(key.to_string()));
        }
        for idx in rest.split('[').filter(|s| !s.is_empty()) {
            out.push(Step::Index(idx.trim_end_matches(']').parse().unwrap()));
        }
    }
    out
}

fn at<'a>(v: &'a mut Value, path: &str) -> Option<&'a mut Value> {
    let mut cur = v;
    for s in steps(path) {
        cur = match s {
            Step::Key(k) => cur.get_mut(&k)?,
            Step::Index(i) => cur.get_mut(i)?,
        };
    }
    Some(cur)
}

/// The parent container of `path` and the last step.
fn parent<'a>(v: &'a mut Value, path: &str) -> Option<(&'a mut Value, Step)> {
    let mut s = steps(path);
    let last = s.pop()?;
    let mut cur = v;
    for st in s {
        cur = match st {
            Step::Key(k) => cur.get_mut(&k)?,
            Step::Index(i) => cur.get_mut(i)?,
        };
    }
    Some((cur, last))
}

// ---------------------------------------------------------------------------------------
// Mutations.

/// A number to put in a file: finite (any magnitude and sign) or a token JSON does not allow.
#[derive(Clone, Debug)]
enum Num {
    Finite(f64),
    Token(&'static str),
}

fn num() -> impl Strategy<Value = Num> {
    prop_oneof![
        3 => any::<f64>().prop_map(|x| if x.is_finite() {
            Num::Finite(x)
        } else {
            Num::Finite(0.0)
        }),
        3 => (-320.0..308.0f64, any::<bool>())
            .prop_map(|(e, neg)| Num::Finite(if neg { -1.0 } else { 1.0 } * 10f64.powf(e))),
        2 => prop::sample::select(vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            4.0,
            1e6,
            -1e6,
            1e16,
            1e308,
            -1e308,
            f64::MAX,
            f64::MIN,
            5e-324,
            std::f64::consts::TAU,
            1e300,
            4294967296.0,
        ])
        .prop_map(Num::Finite),
        1 => (-100i64..100).prop_map(|k| Num::Finite(k as f64)),
        1 => prop::sample::select(vec!["NaN", "Infinity", "-Infinity", "1e999", "-1e999", "nan"])
            .prop_map(Num::Token),
    ]
}

/// A width to widen an interval by: zero, any magnitude, or the 0–10 rad of attitudes.
fn width() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        3 => (-12.0..308.3f64).prop_map(|e| 10f64.powf(e).min(f64::MAX)),
        2 => 0.0..10.0f64,
        1 => Just(f64::MAX),
    ]
}

/// A value of the wrong type.
fn wrong() -> impl Strategy<Value = Value> {
    prop::sample::select(vec![
        Value::Null,
        Value::Bool(true),
        Value::String("1.0".into()),
        serde_json::json!([]),
        serde_json::json!({}),
        serde_json::json!([1.0, 2.0, 3.0]),
        serde_json::json!({"lo": 0.0}),
    ])
}

#[derive(Clone, Debug)]
enum Mutation {
    /// The `k`-th number becomes `Num`.
    Number(usize, Num),
    /// The `k`-th interval grows by `a` below and `b` above (the truth stays inside).
    Widen(usize, f64, f64),
    /// The `k`-th roll or pitch interval grows by `a` below and `b` above: attitudes from a
    /// point to the whole circle and beyond (issue 11 §1).
    WidenAttitude(usize, f64, f64),
    /// The `k`-th interval becomes `[lo, hi]` (in either order).
    Move(usize, f64, f64),
    /// The `k`-th object key is deleted.
    Delete(usize),
    /// The `k`-th key's value becomes a value of the wrong type.
    Retype(usize, Value),
    /// The `k`-th array gets its `j`-th element repeated at its end.
    Duplicate(usize, usize),
    /// Text: the `k`-th `"key": scalar` line is written twice (a duplicated field).
    DuplicateKey(usize),
    /// Text: cut at this fraction of the bytes.
    Truncate(f64),
    /// Text: these bytes (at fractions of the length) are overwritten.
    Bytes(Vec<(f64, u8)>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let k = any::<usize>();
    prop_oneof![
        4 => (k, num()).prop_map(|(k, n)| Mutation::Number(k, n)),
        6 => (k, width(), width()).prop_map(|(k, a, b)| Mutation::Widen(k, a, b)),
        2 => (k, 0.0..6.0f64, 0.0..6.0f64).prop_map(|(k, a, b)| Mutation::WidenAttitude(k, a, b)),
        2 => (k, num(), num()).prop_map(|(k, a, b)| {
            let f = |n: Num| match n {
                Num::Finite(x) => x,
                Num::Token(_) => 0.0,
            };
            Mutation::Move(k, f(a), f(b))
        }),
        2 => k.prop_map(Mutation::Delete),
        2 => (k, wrong()).prop_map(|(k, v)| Mutation::Retype(k, v)),
        2 => (k, any::<usize>()).prop_map(|(k, j)| Mutation::Duplicate(k, j)),
        1 => k.prop_map(Mutation::DuplicateKey),
        1 => (0.0..1.0f64).prop_map(Mutation::Truncate),
        1 => prop::collection::vec((0.0..1.0f64, any::<u8>()), 1..8).prop_map(Mutation::Bytes),
    ]
}

/// Marker strings replaced by the tokens JSON does not allow, after serialization.
const TOKEN_MARK: &str = "@@token:";

/// Applies `ms` to the JSON `text`; the structural mutations first, then the textual ones.
fn mutate(text: &str, ms: &[Mutation]) -> Vec<u8> {
    let mut v: Value = serde_json::from_str(text).unwrap();
    for m in ms {
        let mut s = Sites::default();
        sites(&v, "", &mut s);
        match m {
            Mutation::Number(k, n) => {
                let p = &s.numbers[k % s.numbers.len()];
                *at(&mut v, p).unwrap() = match n {
                    Num::Finite(x) => (*x).into(),
                    Num::Token(t) => Value::String(format!("{TOKEN_MARK}{t}")),
                };
            }
            Mutation::Widen(k, a, b)
            | Mutation::Move(k, a, b)
            | Mutation::WidenAttitude(k, a, b) => {
                let attitudes: Vec<&(String, bool)> = s
                    .intervals
                    .iter()
                    .filter(|(p, _)| p.ends_with("meas.roll") || p.ends_with("meas.pitch"))
                    .collect();
                let (p, obj) = match m {
                    Mutation::WidenAttitude(..) if !attitudes.is_empty() => {
                        attitudes[k % attitudes.len()]
                    }
                    _ => &s.intervals[k % s.intervals.len()],
                };
                let node = at(&mut v, p).unwrap();
                let (lo, hi) = if *obj {
                    (node["lo"].as_f64().unwrap(), node["hi"].as_f64().unwrap())
                } else {
                    (node[0].as_f64().unwrap(), node[1].as_f64().unwrap())
                };
                let (lo, hi) = match m {
                    // Rounding to nearest is monotone: lo − a <= lo, hi + b >= hi.
                    Mutation::Widen(..) | Mutation::WidenAttitude(..) => {
                        ((lo - a).max(f64::MIN), (hi + b).min(f64::MAX))
                    }
                    _ => (*a, *b),
                };
                if *obj {
                    node["lo"] = lo.into();
                    node["hi"] = hi.into();
                } else {
                    *node = serde_json::json!([lo, hi]);
                }
            }
            Mutation::Delete(k) => {
                let p = &s.keys[k % s.keys.len()];
                if let Some((Value::Object(m), Step::Key(key))) = parent(&mut v, p) {
                    m.remove(&key);
                }
            }
            Mutation::Retype(k, w) => {
                let p = &s.keys[k % s.keys.len()];
                *at(&mut v, p).unwrap() = w.clone();
            }
            Mutation::Duplicate(k, j) => {
                let p = &s.arrays[k % s.arrays.len()];
                if let Some(Value::Array(a)) = at(&mut v, p) {
                    let e = a[j % a.len()].clone();
                    a.push(e);
                }
            }
            _ => {}
        }
    }
    let mut text = serde_json::to_string_pretty(&v).unwrap();
    while let Some(i) = text.find(&format!("\"{TOKEN_MARK}")) {
        let end = i + 1 + text[i + 1..].find('"').unwrap();
        let token = text[i + 1 + TOKEN_MARK.len()..end].to_string();
        text.replace_range(i..=end, &token);
    }
    let mut bytes = text.into_bytes();
    for m in ms {
        match m {
            Mutation::DuplicateKey(k) => {
                let text = String::from_utf8_lossy(&bytes).into_owned();
                let lines: Vec<&str> = text.lines().collect();
                let fields: Vec<usize> = (0..lines.len())
                    .filter(|&i| {
                        let l = lines[i].trim();
                        l.starts_with('"') && l.ends_with(',') && !l.ends_with("{,")
                    })
                    .collect();
                if !fields.is_empty() {
                    let i = fields[k % fields.len()];
                    let mut out = lines[..=i].join("\n");
                    out.push('\n');
                    out.push_str(&lines[i..].join("\n"));
                    bytes = out.into_bytes();
                }
            }
            Mutation::Truncate(f) => bytes.truncate((*f * bytes.len() as f64) as usize),
            Mutation::Bytes(bs) => {
                for (f, b) in bs {
                    if !bytes.is_empty() {
                        let i = ((*f * bytes.len() as f64) as usize).min(bytes.len() - 1);
                        bytes[i] = *b;
                    }
                }
            }
            _ => {}
        }
    }
    bytes
}

// ---------------------------------------------------------------------------------------
// The truth, and whether the measurements still hold it.

/// `x` inside `i` with a margin for the rounding of the check itself (the solver's intervals
/// are rigorous; this check is in plain doubles).
fn holds(i: Interval, x: f64) -> bool {
    let tol = 1e-9 * (1.0 + x.abs());
    i.inf() <= x - tol && x + tol <= i.sup()
}

/// Whether the point (true poses, true landmark positions) satisfies every measurement of
/// `scn`: the priors, z, roll, pitch, base and inter-drone ranges, and every image point
/// (in front of the camera, pixel inside `[u] × [v]`, true landmark inside its box).
/// `landmarks` are the true landmark positions, by id. `Err` says which does not.
fn truth_holds(scn: &Scenario, landmarks: &[(i64, [f64; 3])]) -> Result<(), String> {
    let check = |ok: bool, what: &dyn Fn() -> String| if ok { Ok(()) } else { Err(what()) };
    for d in &scn.drones {
        let Some(t) = d.true_pose else {
            return Err(format!("drone {}: no truth", d.id));
        };
        let p = t.position();
        let base = |r: &setloc_model::BaseRange| {
            (0..3)
                .map(|k| (p[k] - scn.station_pos(r)[k]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        for r in &d.base_ranges {
            check(holds(r.d, base(r)), &|| {
                format!("drone {}: base range {:?} misses {}", d.id, r.d, base(r))
            })?;
        }
        for (name, i, x) in [
            ("prior.x", d.prior.x, t.x),
            ("prior.y", d.prior.y, t.y),
            ("prior.yaw", d.prior.yaw, t.yaw),
            ("z", d.z, t.z),
            ("roll", d.roll, t.roll),
            ("pitch", d.pitch, t.pitch),
        ] {
            check(holds(i, x), &|| {
                format!("drone {}: {name} {i:?} misses {x}", d.id)
            })?;
        }
        for (k, o) in d.image.iter().enumerate() {
            let lm = &scn.landmarks[o.landmark];
            let Some((_, l)) = landmarks.iter().find(|(id, _)| *id == lm.id) else {
                return Err(format!("drone {}: image[{k}]: unknown landmark", d.id));
            };
            let what = || format!("drone {}: image[{k}]", d.id);
            // Exact: a landmark is a point of the file (degenerate intervals), used as is.
            check((0..3).all(|c| lm.pos[c].contains(l[c])), &|| {
                format!("{}: landmark box misses it", what())
            })?;
            let zc = scn.camera.camera_coords(&t, *l)[2];
            check(zc > 1e-6, &|| format!("{}: behind, zc = {zc}", what()))?;
            let (u, v) = scn.camera.project(&t, *l).unwrap();
            check(holds(o.u, u) && holds(o.v, v), &|| {
                format!("{}: ({u}, {v}) outside {:?} x {:?}", what(), o.u, o.v)
            })?;
        }
    }
    for m in &scn.inter_dist {
        let (Some(a), Some(b)) = (
            scn.drone(m.i).and_then(|d| d.true_pose),
            scn.drone(m.j).and_then(|d| d.true_pose),
        ) else {
            return Err(format!("inter_dist {}-{}: no truth", m.i, m.j));
        };
        let (a, b) = (a.position(), b.position());
        let d = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
        check(holds(m.d, d), &|| {
            format!("inter_dist {}-{}: {:?} misses {d}", m.i, m.j, m.d)
        })?;
    }
    Ok(())
}

fn true_landmarks(scn: &Scenario) -> Vec<(i64, [f64; 3])> {
    scn.landmarks
        .iter()
        .map(|l| (l.id, l.pos.map(|c| c.mid())))
        .collect()
}

// ---------------------------------------------------------------------------------------
// The solve.

#[derive(Clone, Debug)]
struct Form {
    eps: f64,
    tight: bool,
    pixel: bool,
    cooperate: bool,
}

fn form() -> impl Strategy<Value = Form> {
    (
        prop::sample::select(vec![0.02, 0.05, 0.2]),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(eps, tight, pixel, cooperate)| Form {
            eps,
            tight,
            pixel,
            cooperate,
        })
}

/// Solves `scn` in `form` with the small budget. Without error, and when the truth holds in
/// every measurement, every domain must contain the true (x, y, yaw).
fn solve_and_check(
    scn: Scenario,
    landmarks: &[(i64, [f64; 3])],
    form: &Form,
) -> Result<(), TestCaseError> {
    let truth = truth_holds(&scn, landmarks).is_ok();
    let opts = CoopOptions {
        solve: SolveOptions {
            eps: form.eps,
            yaw_eps: form.eps,
            attitude: if form.tight {
                AttitudeModel::Shared
            } else {
                AttitudeModel::Constants
            },
            projection: Some(if form.pixel {
                ProjectionForm::Pixel
            } else {
                ProjectionForm::Ray
            }),
            max_boxes: BUDGET,
            ..SolveOptions::default()
        },
        cooperate: form.cooperate,
        ..CoopOptions::default()
    };
    let scn = Arc::new(scn);
    let result = match solve_epoch(&scn, &opts) {
        Ok(r) => r,
        Err(e) => {
            stat("solve-error");
            prop_assert!(!e.to_string().is_empty());
            return Ok(());
        }
    };
    stat(if truth { "checked" } else { "solved" });
    if truth {
        for (est, d) in result.drones.iter().zip(&scn.drones) {
            let t = d.true_pose.unwrap();
            let inside = est
                .domain
                .boxes3()
                .any(|b| b[0].contains(t.x) && b[1].contains(t.y) && b[2].contains(t.yaw));
            prop_assert!(
                inside,
                "drone {}: truth ({}, {}, {}) outside its {:?} domain (hull {:?})",
                d.id,
                t.x,
                t.y,
                t.yaw,
                est.domain.status,
                est.domain.hull3()
            );
        }
    }
    Ok(())
}

/// Reports a case's outcome when `SETLOC_FUZZ_STATS` is set.
fn stat(outcome: &str) {
    if std::env::var_os("SETLOC_FUZZ_STATS").is_some() {
        eprintln!("fuzz-case: {outcome}");
    }
}

/// A parse error must name the file and, for a syntax or validation error, a field.
fn check_error(e: &DataError, file: &str) -> Result<(), TestCaseError> {
    stat("parse-error");
    let msg = e.to_string();
    prop_assert!(msg.starts_with(file), "{msg}");
    match e {
        DataError::Syntax { path, .. } | DataError::Invalid { path, .. } => {
            prop_assert!(!path.is_empty(), "{msg}")
        }
        DataError::Utf8 { .. } | DataError::Io { .. } | DataError::TooLarge { .. } => {}
    }
    Ok(())
}

/// A fresh file for one case (cases of a property may run one after the other only).
fn case_file(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn the_unmutated_files_hold_the_truth_and_solve_with_it_inside() {
    // The containment property is not vacuous: the starting files pass the truth check and
    // solve within the fuzz budget in every form.
    let o = originals();
    let mut files: Vec<Scenario> = o.scenarios.iter().map(|(_, s)| s.clone()).collect();
    let ds = &o.dataset.1;
    let clean = ds
        .epochs
        .iter()
        .find(|e| !e.tracking_failure.iter().any(|&f| f))
        .unwrap();
    files.push(clean.scenario.clone());
    for scn in files {
        truth_holds(&scn, &true_landmarks(&scn)).unwrap();
        for (tight, pixel, cooperate) in [(false, false, true), (true, true, false)] {
            let form = Form {
                eps: 0.05,
                tight,
                pixel,
                cooperate,
            };
            solve_and_check(scn.clone(), &true_landmarks(&scn), &form).unwrap();
            let opts = CoopOptions {
                solve: SolveOptions {
                    eps: 0.05,
                    yaw_eps: 0.05,
                    max_boxes: BUDGET,
                    ..SolveOptions::default()
                },
                ..CoopOptions::default()
            };
            assert!(solve_epoch(&Arc::new(scn.clone()), &opts).is_ok());
        }
    }
    // A shifted image does not hold the truth.
    let shifted = &ds.epochs[1];
    assert!(shifted.tracking_failure[0]);
    assert!(truth_holds(&shifted.scenario, &true_landmarks(&shifted.scenario)).is_err());
}

proptest! {
    #![proptest_config(config(CASES))]

    /// Mutated scenario files: parsed from a file, solved when they parse.
    #[test]
    fn mutated_scenarios_parse_or_fail_clearly_and_solve_soundly(
        which in 0..2usize,
        ms in prop::collection::vec(mutation(), 1..4),
        form in form(),
    ) {
        let o = originals();
        let (text, original) = &o.scenarios[which];
        let path = case_file("scenario.json", &mutate(text, &ms));
        let file = path.display().to_string();
        match Scenario::from_path(&path) {
            Err(e) => check_error(&e, &file)?,
            Ok(scn) => solve_and_check(scn, &true_landmarks(original), &form)?,
        }
    }

    /// Mutated dataset files: parsed from a file; one epoch solved when they parse.
    #[test]
    fn mutated_datasets_parse_or_fail_clearly_and_solve_soundly(
        ms in prop::collection::vec(mutation(), 1..4),
        epoch in any::<usize>(),
        form in form(),
    ) {
        let o = originals();
        let (text, original) = &o.dataset;
        let path = case_file("dataset.json", &mutate(text, &ms));
        let file = path.display().to_string();
        match Dataset::from_path(&path) {
            Err(e) => check_error(&e, &file)?,
            Ok(ds) if ds.epochs.is_empty() => {}
            Ok(ds) => {
                let k = epoch % ds.epochs.len();
                let truth = true_landmarks(&original.epochs[0].scenario);
                solve_and_check(ds.epochs[k].scenario.clone(), &truth, &form)?;
            }
        }
    }

    /// A number made non-finite or of the wrong type is an error naming exactly that field.
    #[test]
    fn a_bad_number_is_an_error_naming_its_field(
        which in 0..3usize,
        k in any::<usize>(),
        bad in prop_oneof![
            prop::sample::select(vec!["NaN", "Infinity", "-Infinity", "1e999"])
                .prop_map(|t| Value::String(format!("{TOKEN_MARK}{t}"))),
            // (Not null: an optional number may be null, meaning absent.)
            prop::sample::select(vec![
                Value::String("1.0".into()),
                Value::Bool(false),
                serde_json::json!({}),
                serde_json::json!([]),
            ]),
        ],
    ) {
        let o = originals();
        let text = if which < 2 { &o.scenarios[which].0 } else { &o.dataset.0 };
        let mut v: Value = serde_json::from_str(text).unwrap();
        let mut s = Sites::default();
        sites(&v, "", &mut s);
        let p = s.numbers[k % s.numbers.len()].clone();
        *at(&mut v, &p).unwrap() = bad;
        let bytes = mutate(&serde_json::to_string(&v).unwrap(), &[]);
        let path = case_file("bad_number.json", &bytes);
        let e = if which < 2 {
            Scenario::from_path(&path).map(|_| ()).unwrap_err()
        } else {
            Dataset::from_path(&path).map(|_| ()).unwrap_err()
        };
        check_error(&e, &path.display().to_string())?;
        prop_assert_eq!(e.path(), Some(p.as_str()), "{}", e);
    }
}
