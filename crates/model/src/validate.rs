//! Raw interchange types → validated [`Scenario`]: every rule of the format, checked once.
//!
//! Rules: `schema_version == 1`; every number finite; every `[lo, hi]` with `lo <= hi`; camera
//! focal lengths and image size positive; bounds non-negative; landmark ids unique; at least one
//! drone, drone ids unique; image observations name known landmarks; distance intervals
//! (`base_dist`, `inter_dist`) have `lo >= 0` (a range is never negative: a producer whose
//! `value − b` falls below 0 must clamp `lo` to 0, which keeps the truth inside);
//! `inter_dist` names two different known drones. Base stations: exactly one of
//! `base_station` (revision 1.0, with per-drone `meas.base_dist`) and `base_stations`
//! (revision 1.1, ids unique, with per-drone `meas.base_ranges` naming known station ids);
//! a range of one form in a file of the other is an error.

use std::collections::HashMap;

use setloc_interval::Interval;

use crate::camera::Camera;
use crate::error::{Ctx, DataError};
use crate::interchange::{Coord, RawDrone, RawScenario, RawValue};
use crate::scenario::{
    BaseRange, BaseStation, DroneMeas, ImageObs, InterDist, Landmark, Prior, Scenario,
};

type R<T> = Result<T, DataError>;

impl Ctx<'_> {
    fn finite(&self, path: &str, x: f64) -> R<f64> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.invalid(path, x, "must be a finite number"))
        }
    }

    fn interval(&self, path: &str, lo_path: &str, hi_path: &str, lo: f64, hi: f64) -> R<Interval> {
        self.finite(lo_path, lo)?;
        self.finite(hi_path, hi)?;
        if lo > hi {
            return Err(self.invalid(path, format!("[{lo}, {hi}]"), "lo > hi"));
        }
        Ok(Interval::new(lo, hi))
    }

    fn pair(&self, path: &str, p: [f64; 2]) -> R<Interval> {
        self.interval(
            path,
            &format!("{path}[0]"),
            &format!("{path}[1]"),
            p[0],
            p[1],
        )
    }

    fn meas(&self, path: &str, m: &RawValue) -> R<Interval> {
        if let Some(t) = m.truth {
            self.finite(&format!("{path}.true"), t)?;
        }
        if let Some(v) = m.value {
            self.finite(&format!("{path}.value"), v)?;
        }
        self.interval(
            path,
            &format!("{path}.lo"),
            &format!("{path}.hi"),
            m.lo,
            m.hi,
        )
    }

    fn distance(&self, path: &str, m: &RawValue) -> R<Interval> {
        let d = self.meas(path, m)?;
        if m.lo < 0.0 {
            return Err(self.invalid(
                format!("{path}.lo"),
                m.lo,
                "a distance interval needs lo >= 0",
            ));
        }
        Ok(d)
    }

    fn positive(&self, path: &str, x: f64) -> R<f64> {
        if self.finite(path, x)? > 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(path, x, "must be > 0"))
        }
    }
}

/// Validates `raw` into a [`Scenario`]; errors name `ctx.file` and `ctx.prefix + path`.
pub(crate) fn validate(raw: &RawScenario, ctx: &Ctx) -> R<Scenario> {
    if raw.schema_version != 1 {
        return Err(ctx.invalid(
            "schema_version",
            raw.schema_version,
            "only schema_version 1 is supported",
        ));
    }
    let c = &raw.camera;
    for (name, v) in [("px", c.px), ("py", c.py)] {
        ctx.positive(&format!("camera.{name}"), v)?;
    }
    for (name, v) in [
        ("u0", c.u0),
        ("v0", c.v0),
        ("tilt_down_rad", c.tilt_down_rad),
    ] {
        ctx.finite(&format!("camera.{name}"), v)?;
    }
    for (name, v) in [("width", c.width), ("height", c.height)] {
        ctx.positive(&format!("camera.{name}"), f64::from(v))?;
    }
    let camera = Camera::tilted_down(c.px, c.py, c.u0, c.v0, c.width, c.height, c.tilt_down_rad);
    let room = [
        ctx.pair("room.x", raw.room.x)?,
        ctx.pair("room.y", raw.room.y)?,
        ctx.pair("room.z", raw.room.z)?,
    ];
    for (name, v) in raw.bounds.named() {
        if ctx.finite(&format!("bounds.{name}"), v)? < 0.0 {
            return Err(ctx.invalid(format!("bounds.{name}"), v, "a half-width must be >= 0"));
        }
    }
    let base_stations = stations(raw, ctx)?;
    let station_index: Option<HashMap<i64, usize>> = raw.base_stations.as_ref().map(|_| {
        (base_stations.iter().enumerate())
            .map(|(k, s)| (s.id, k))
            .collect()
    });
    let mut landmark_index = HashMap::new();
    let mut landmarks = Vec::with_capacity(raw.landmarks.len());
    for (k, l) in raw.landmarks.iter().enumerate() {
        if landmark_index.insert(l.id, k).is_some() {
            return Err(ctx.invalid(format!("landmarks[{k}].id"), l.id, "duplicate landmark id"));
        }
        let pos =
            std::array::from_fn(|a| coord(ctx, &format!("landmarks[{k}].pos[{a}]"), l.pos[a]));
        let [x, y, z] = pos;
        landmarks.push(Landmark {
            id: l.id,
            pos: [x?, y?, z?],
        });
    }
    if raw.drones.is_empty() {
        return Err(ctx.invalid("drones", "[]", "a scenario needs at least one drone"));
    }
    let mut drones: Vec<DroneMeas> = Vec::with_capacity(raw.drones.len());
    for (k, d) in raw.drones.iter().enumerate() {
        if drones.iter().any(|o| o.id == d.id) {
            return Err(ctx.invalid(format!("drones[{k}].id"), d.id, "duplicate drone id"));
        }
        drones.push(drone(ctx, k, d, &landmark_index, station_index.as_ref())?);
    }
    let mut inter_dist = Vec::with_capacity(raw.inter_dist.len());
    for (k, m) in raw.inter_dist.iter().enumerate() {
        let path = format!("inter_dist[{k}]");
        for (name, id) in [("i", m.i), ("j", m.j)] {
            if !drones.iter().any(|d| d.id == id) {
                return Err(ctx.invalid(format!("{path}.{name}"), id, "no drone has this id"));
            }
        }
        if m.i == m.j {
            return Err(ctx.invalid(format!("{path}.j"), m.j, "i == j"));
        }
        let rv = RawValue {
            truth: m.truth,
            value: m.value,
            lo: m.lo,
            hi: m.hi,
        };
        let d = ctx.distance(&path, &rv)?;
        inter_dist.push(InterDist {
            i: m.i,
            j: m.j,
            d,
            truth: m.truth,
        });
    }
    Ok(Scenario {
        camera,
        room,
        bounds: raw.bounds,
        base_stations,
        landmarks,
        drones,
        inter_dist,
        seed: raw.seed,
        generator: raw.generator.clone(),
    })
}

/// The stations of either form: `base_station` is the station of id 0.
fn stations(raw: &RawScenario, ctx: &Ctx) -> R<Vec<BaseStation>> {
    let finite_pos = |path: &str, pos: [f64; 3]| -> R<[f64; 3]> {
        for (a, v) in pos.iter().enumerate() {
            ctx.finite(&format!("{path}[{a}]"), *v)?;
        }
        Ok(pos)
    };
    match (&raw.base_station, &raw.base_stations) {
        (Some(_), Some(_)) => Err(ctx.invalid(
            "base_stations",
            "(a list)",
            "give base_station (revision 1.0) or base_stations (1.1), not both",
        )),
        (None, None) => Err(ctx.invalid(
            "base_station",
            "(missing)",
            "a scenario needs base_station or base_stations (possibly [])",
        )),
        (Some(pos), None) => Ok(vec![BaseStation {
            id: 0,
            pos: finite_pos("base_station", *pos)?,
        }]),
        (None, Some(list)) => {
            let mut out: Vec<BaseStation> = Vec::with_capacity(list.len());
            for (k, s) in list.iter().enumerate() {
                if out.iter().any(|o| o.id == s.id) {
                    return Err(ctx.invalid(
                        format!("base_stations[{k}].id"),
                        s.id,
                        "duplicate base station id",
                    ));
                }
                out.push(BaseStation {
                    id: s.id,
                    pos: finite_pos(&format!("base_stations[{k}].pos"), s.pos)?,
                });
            }
            Ok(out)
        }
    }
}

/// The drone's base ranges: `base_dist` (to station 0) in a revision 1.0 file,
/// `base_ranges` in a 1.1 file (`station_index`: the 1.1 stations' ids).
fn base_ranges(
    ctx: &Ctx,
    p: &str,
    d: &RawDrone,
    station_index: Option<&HashMap<i64, usize>>,
) -> R<Vec<BaseRange>> {
    let m = &d.meas;
    let Some(index) = station_index else {
        if !m.base_ranges.is_empty() {
            return Err(ctx.invalid(
                format!("{p}.meas.base_ranges"),
                "(a list)",
                "base_ranges name stations of base_stations; this file has base_station: use base_dist",
            ));
        }
        return match &m.base_dist {
            Some(b) => Ok(vec![BaseRange {
                station_id: 0,
                station: 0,
                d: ctx.distance(&format!("{p}.meas.base_dist"), b)?,
            }]),
            None => Ok(Vec::new()),
        };
    };
    if m.base_dist.is_some() {
        return Err(ctx.invalid(
            format!("{p}.meas.base_dist"),
            "(a range)",
            "this file has base_stations: name the station in base_ranges",
        ));
    }
    let mut out = Vec::with_capacity(m.base_ranges.len());
    for (n, r) in m.base_ranges.iter().enumerate() {
        let q = format!("{p}.meas.base_ranges[{n}]");
        let Some(&station) = index.get(&r.station) else {
            return Err(ctx.invalid(format!("{q}.station"), r.station, "unknown base station id"));
        };
        let rv = RawValue {
            truth: r.truth,
            value: r.value,
            lo: r.lo,
            hi: r.hi,
        };
        out.push(BaseRange {
            station_id: r.station,
            station,
            d: ctx.distance(&q, &rv)?,
        });
    }
    Ok(out)
}

fn coord(ctx: &Ctx, path: &str, c: Coord) -> R<Interval> {
    match c {
        Coord::Point(v) => Ok(Interval::point(ctx.finite(path, v)?)),
        Coord::Range(p) => ctx.pair(path, p),
    }
}

fn drone(
    ctx: &Ctx,
    k: usize,
    d: &RawDrone,
    landmark_index: &HashMap<i64, usize>,
    station_index: Option<&HashMap<i64, usize>>,
) -> R<DroneMeas> {
    let p = format!("drones[{k}]");
    if let Some(t) = &d.true_pose
        && !t.is_finite()
    {
        return Err(ctx.invalid(format!("{p}.true_pose"), format!("{t:?}"), "must be finite"));
    }
    let m = &d.meas;
    let base_ranges = base_ranges(ctx, &p, d, station_index)?;
    let mut image = Vec::with_capacity(m.image.len());
    for (n, o) in m.image.iter().enumerate() {
        let q = format!("{p}.meas.image[{n}]");
        let Some(&landmark) = landmark_index.get(&o.landmark) else {
            return Err(ctx.invalid(format!("{q}.landmark"), o.landmark, "unknown landmark id"));
        };
        let u = ctx.meas(&format!("{q}.u"), &o.u)?;
        let v = ctx.meas(&format!("{q}.v"), &o.v)?;
        let true_uv = o.u.truth.zip(o.v.truth);
        image.push(ImageObs {
            landmark_id: o.landmark,
            landmark,
            u,
            v,
            true_uv,
        });
    }
    let prior = Prior {
        x: ctx.pair(&format!("{p}.prior.x"), d.prior.x)?,
        y: ctx.pair(&format!("{p}.prior.y"), d.prior.y)?,
        yaw: ctx.pair(&format!("{p}.prior.yaw"), d.prior.yaw)?,
    };
    Ok(DroneMeas {
        id: d.id,
        true_pose: d.true_pose,
        z: ctx.meas(&format!("{p}.meas.z"), &m.z)?,
        roll: ctx.meas(&format!("{p}.meas.roll"), &m.roll)?,
        pitch: ctx.meas(&format!("{p}.meas.pitch"), &m.pitch)?,
        base_ranges,
        image,
        prior,
    })
}
