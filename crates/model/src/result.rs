//! The result format `setloc-result/1` (`docs/interchange.md` §2).
//!
//! One epoch's outcome for every drone: status, hull before and after cooperation, the outer
//! subpaving and timings. Coordinates follow `dims` (always `["x", "y", "yaw"]` here).
//!
//! **No infinities, NaN or empty intervals in the file.** An empty domain is written as
//! `status: "empty"`, `hull: []`, `boxes: []` (and `hull_before_coop: []` if it was already
//! empty before cooperation): an absent hull is `None` in [`DroneResult`], `[]` in JSON. A
//! non-finite bound anywhere is a [`DataError::Invalid`] at write time, never clamped: a solver
//! whose domain is unbounded must intersect it with the prior first.

use std::path::Path;

use serde::{Deserialize, Serialize};
use setloc_interval::Interval;

use crate::error::{Ctx, DataError};

/// The `schema` tag of a result file.
pub const RESULT_SCHEMA: &str = "setloc-result/1";

/// A box over `(x, y, yaw)`: one `[lo, hi]` per dimension, in `dims` order.
pub type Box3 = [[f64; 2]; 3];

/// What became of a drone's domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DomainStatus {
    /// Solved with all of its own constraints.
    Ok,
    /// Image constraints inconsistent: solved with the base-distance fallback.
    BaseOnly,
    /// Empty even with the fallback (the data are inconsistent).
    Empty,
}

impl DomainStatus {
    /// The name written in files and tables (the JSON spelling): `ok`, `base_only`, `empty`.
    pub fn name(self) -> &'static str {
        match self {
            DomainStatus::Ok => "ok",
            DomainStatus::BaseOnly => "base_only",
            DomainStatus::Empty => "empty",
        }
    }
}

/// One drone's entry in a result file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DroneResult {
    /// Drone id, as in the scenario.
    pub id: u32,
    /// `Empty` whenever the final domain is empty (own solve or cooperation), otherwise which
    /// CSP gave the own domain.
    pub status: DomainStatus,
    /// Bounding box of the final domain (`None` ⇔ empty ⇔ `[]` in JSON).
    #[serde(with = "opt_box")]
    pub hull: Option<Box3>,
    /// Bounding box before cooperation (`None` ⇔ empty).
    #[serde(with = "opt_box")]
    pub hull_before_coop: Option<Box3>,
    /// The final outer subpaving: the union contains every feasible pose.
    pub boxes: Vec<Box3>,
    /// Median wall time of this drone's own solve (ms).
    pub solve_ms: f64,
    /// How many of the drone's own measurements the domain allows to be wrong (the q of
    /// `--max-outliers`; with `auto`, the smallest that gave a non-empty domain). Result
    /// revision 1.1; absent in older files (read as 0).
    #[serde(default)]
    pub max_outliers: usize,
    /// Revision 1.1: ids of the neighbours whose box, with the measured distance, was
    /// inconsistent with this drone's domain (fault-tolerant cooperation only). Written only
    /// when non-empty; absent reads as empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub suspected_neighbours: Vec<u32>,
    /// Revision 1.1: the drone's image-based domain was inconsistent with more neighbours than
    /// tolerated, so it fell back to base distance plus neighbours. Written only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub suspects_own_tracker: bool,
    /// Revision 1.1: the number of wrong neighbours the final domain tolerates (written only
    /// when fault-tolerant cooperation ran).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub faulty_neighbours_tolerated: Option<usize>,
    /// Revision 1.1: the number of too-long (non-line-of-sight) ranges tolerated beyond the
    /// wrong neighbours (written only when `--max-nlos-ranges` asked for some).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nlos_ranges_tolerated: Option<usize>,
    /// Revision 1.1: in some cooperation round the neighbours' boxes left no pose even after
    /// the fallback (more of them wrong than tolerated), so that round's boxes were dropped and
    /// the domain kept as it was. Written only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub rejected_neighbours: bool,
    /// Revision 1.2: a paving of this drone (own solve or cooperation) stopped at its box
    /// budget; `boxes` still enclose every feasible pose, coarser than eps where the work was
    /// cut short. Written only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub budget_stopped: bool,
}

/// A whole `setloc-result/1` file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultFile {
    /// Always [`RESULT_SCHEMA`].
    pub schema: String,
    /// Paver precision actually used.
    pub eps: f64,
    /// Order of the box coordinates: `["x", "y", "yaw"]`.
    pub dims: Vec<String>,
    /// Cooperation rounds to the fixed point (0 without cooperation).
    pub rounds: u32,
    /// One entry per drone.
    pub drones: Vec<DroneResult>,
    /// Median wall time of the whole epoch (ms).
    pub total_ms: f64,
    /// Revision 1.2: the assumption under which every drone's domain holds its true pose, in
    /// words (the settings that produced the result). Absent in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guarantee: Option<String>,
}

/// Converts an interval box to [`Box3`]; `None` if any component is empty.
pub fn box3(b: &[Interval; 3]) -> Option<Box3> {
    b.iter()
        .all(|i| !i.is_empty())
        .then(|| b.map(|i| [i.inf(), i.sup()]))
}

impl ResultFile {
    /// An empty result with the standard `schema` and `dims`.
    pub fn new(eps: f64, rounds: u32) -> Self {
        ResultFile {
            schema: RESULT_SCHEMA.to_string(),
            eps,
            dims: ["x", "y", "yaw"].map(String::from).to_vec(),
            rounds,
            drones: Vec::new(),
            total_ms: 0.0,
            guarantee: None,
        }
    }

    /// Checks the no-NaN/no-infinity rule and `lo <= hi` everywhere.
    pub fn check(&self, file: &str) -> Result<(), DataError> {
        let ctx = Ctx::new(file);
        let num = |path: String, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(ctx.invalid(path, x, "must be finite"))
            }
        };
        let bx = |path: String, b: &Box3| -> Result<(), DataError> {
            for (k, [lo, hi]) in b.iter().enumerate() {
                num(format!("{path}[{k}][0]"), *lo)?;
                num(format!("{path}[{k}][1]"), *hi)?;
                if lo > hi {
                    return Err(ctx.invalid(
                        format!("{path}[{k}]"),
                        format!("[{lo}, {hi}]"),
                        "lo > hi",
                    ));
                }
            }
            Ok(())
        };
        if self.schema != RESULT_SCHEMA {
            return Err(ctx.invalid("schema", &self.schema, format!("expected {RESULT_SCHEMA}")));
        }
        num("eps".into(), self.eps)?;
        num("total_ms".into(), self.total_ms)?;
        for (k, d) in self.drones.iter().enumerate() {
            num(format!("drones[{k}].solve_ms"), d.solve_ms)?;
            if let Some(h) = &d.hull {
                bx(format!("drones[{k}].hull"), h)?;
            }
            if let Some(h) = &d.hull_before_coop {
                bx(format!("drones[{k}].hull_before_coop"), h)?;
            }
            for (n, b) in d.boxes.iter().enumerate() {
                bx(format!("drones[{k}].boxes[{n}]"), b)?;
            }
        }
        Ok(())
    }

    /// Pretty JSON after [`ResultFile::check`].
    pub fn to_json(&self) -> Result<String, DataError> {
        self.check("<result>")?;
        Ok(serde_json::to_string_pretty(self).expect("result serializes"))
    }

    /// Checks and writes to `path`.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), DataError> {
        let file = path.as_ref().display().to_string();
        self.check(&file)?;
        let text = serde_json::to_string_pretty(self).expect("result serializes");
        std::fs::write(path, text + "\n").map_err(|source| DataError::Io { file, source })
    }

    /// Parses and checks result JSON; `origin` names the source in errors.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Self, DataError> {
        let r: ResultFile = DataError::parse(text, origin)?;
        r.check(origin)?;
        Ok(r)
    }
}

/// `Option<Box3>` as a box or `[]`.
mod opt_box {
    use super::Box3;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(b: &Option<Box3>, s: S) -> Result<S::Ok, S::Error> {
        match b {
            Some(b) => b.serialize(s),
            None => <[f64; 0]>::default().serialize(s),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Box3>, D::Error> {
        let v: Vec<[f64; 2]> = Vec::deserialize(d)?;
        match v.len() {
            0 => Ok(None),
            3 => Ok(Some([v[0], v[1], v[2]])),
            n => Err(serde::de::Error::invalid_length(
                n,
                &"0 or 3 [lo, hi] pairs",
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> ResultFile {
        let mut r = ResultFile::new(0.01, 2);
        let b = box3(&[
            Interval::new(1.0, 1.1),
            Interval::new(0.9, 1.0),
            Interval::new(0.8, 0.9),
        ]);
        r.drones.push(DroneResult {
            id: 0,
            status: DomainStatus::Ok,
            hull: b,
            hull_before_coop: b,
            boxes: vec![b.unwrap()],
            solve_ms: 3.5,
            max_outliers: 1,
            suspected_neighbours: vec![],
            suspects_own_tracker: false,
            faulty_neighbours_tolerated: None,
            nlos_ranges_tolerated: None,
            rejected_neighbours: false,
            budget_stopped: false,
        });
        r.drones.push(DroneResult {
            id: 1,
            status: DomainStatus::Empty,
            hull: None,
            hull_before_coop: None,
            boxes: vec![],
            solve_ms: 0.1,
            max_outliers: 0,
            suspected_neighbours: vec![3],
            suspects_own_tracker: true,
            faulty_neighbours_tolerated: Some(1),
            nlos_ranges_tolerated: Some(2),
            rejected_neighbours: true,
            budget_stopped: true,
        });
        r
    }

    #[test]
    fn round_trip_and_shape() {
        let r = sample();
        let text = r.to_json().unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["drones"][0]["status"], "ok");
        assert_eq!(v["drones"][1]["status"], "empty");
        assert_eq!(v["drones"][1]["hull"], serde_json::json!([]));
        assert_eq!(v["drones"][0]["hull"][2], serde_json::json!([0.8, 0.9]));
        assert_eq!(v["dims"], serde_json::json!(["x", "y", "yaw"]));
        // Revision 1.1 fields: absent when they say nothing, present otherwise.
        for key in [
            "suspected_neighbours",
            "suspects_own_tracker",
            "faulty_neighbours_tolerated",
            "nlos_ranges_tolerated",
            "rejected_neighbours",
            "budget_stopped",
        ] {
            assert!(v["drones"][0].get(key).is_none(), "{key}");
        }
        assert_eq!(
            v["drones"][1]["suspected_neighbours"],
            serde_json::json!([3])
        );
        assert_eq!(v["drones"][1]["suspects_own_tracker"], true);
        assert_eq!(v["drones"][1]["faulty_neighbours_tolerated"], 1);
        assert_eq!(v["drones"][1]["nlos_ranges_tolerated"], 2);
        assert_eq!(v["drones"][1]["rejected_neighbours"], true);
        assert_eq!(v["drones"][1]["budget_stopped"], true);
        assert_eq!(ResultFile::from_json_str(&text, "r").unwrap(), r);
        for st in [
            DomainStatus::Ok,
            DomainStatus::BaseOnly,
            DomainStatus::Empty,
        ] {
            assert_eq!(serde_json::to_value(st).unwrap(), st.name());
        }
    }

    #[test]
    fn infinite_bounds_are_an_error() {
        let mut r = sample();
        r.drones[0].boxes[0][1][1] = f64::INFINITY;
        let e = r.to_json().unwrap_err();
        assert_eq!(e.path(), Some("drones[0].boxes[0][1][1]"));
        assert_eq!(
            box3(&[Interval::EMPTY, Interval::ZERO, Interval::ZERO]),
            None
        );
    }
}
