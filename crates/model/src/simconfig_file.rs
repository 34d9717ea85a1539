//! A [`SimConfig`] from a JSON file in which every field is optional (`setloc sim --config`):
//! the file's fields over the defaults, objects merged field by field (`{"faults":
//! {"nlos_rate": 0.1}}` changes one rate), arrays and numbers replaced whole. A field the
//! config does not have is an error (a misspelt rate must not be silently ignored), as is
//! any value the whole config's check ([`SimConfig::check`]) refuses; errors name the file
//! and the field.

use std::path::Path;

use serde_json::{Map, Value};

use crate::error::{Ctx, DataError};
use crate::simconfig::{FaultConfig, SimConfig};

/// Reads a partial simulator configuration from `path` (see the module doc).
pub fn read_sim_config(path: impl AsRef<Path>) -> Result<SimConfig, DataError> {
    let (file, text) = DataError::read_file(path.as_ref())?;
    sim_config_from_json_str(&text, &file)
}

/// As [`read_sim_config`], from JSON text; `origin` names the source in errors.
pub fn sim_config_from_json_str(text: &str, origin: &str) -> Result<SimConfig, DataError> {
    let given: Value = DataError::parse(text, origin)?;
    let ctx = Ctx::new(origin);
    let mut merged = defaults();
    merge(&mut merged, &given, "", &ctx)?;
    let cfg: SimConfig = serde_path_to_error::deserialize(&merged).map_err(|e| {
        let path = e.path().to_string();
        let value = lookup(&merged, e.path()).map_or(String::new(), Value::to_string);
        ctx.invalid(path, value, e.into_inner())
    })?;
    cfg.check_in(&ctx)?;
    Ok(cfg)
}

/// The default config as JSON, with every field (also those a dataset file leaves out at
/// their defaults: the faults, the layout, the tile size and the base ranges' limits).
fn defaults() -> Value {
    let d = SimConfig::default();
    let mut v = serde_json::to_value(&d).expect("the config serializes");
    let o = v.as_object_mut().expect("the config is an object");
    let faults = serde_json::to_value(FaultConfig::default()).expect("the faults serialize");
    o.insert("faults".into(), faults);
    let layout = serde_json::to_value(d.layout).expect("the layout serializes");
    o.insert("layout".into(), layout);
    o.insert("tile_drones".into(), d.tile_drones.into());
    o.insert("base_range_m".into(), Value::Null);
    o.insert("max_base_ranges".into(), Value::Null);
    v
}

/// Writes `given` over `base`: objects field by field, anything else whole. `path` is where
/// `given` sits (for errors).
fn merge(base: &mut Value, given: &Value, path: &str, ctx: &Ctx) -> Result<(), DataError> {
    match (base, given) {
        (Value::Object(b), Value::Object(g)) => {
            for (k, v) in g {
                let here = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match b.get_mut(k) {
                    Some(slot) => merge(slot, v, &here, ctx)?,
                    None => return Err(unknown(&here, b, ctx)),
                }
            }
            Ok(())
        }
        (base, given) => {
            if base.is_object() && !given.is_object() {
                let shown = if path.is_empty() { "." } else { path };
                return Err(ctx.invalid(shown, given, "expected an object"));
            }
            *base = given.clone();
            Ok(())
        }
    }
}

fn unknown(path: &str, known: &Map<String, Value>, ctx: &Ctx) -> DataError {
    let names: Vec<&str> = known.keys().map(String::as_str).collect();
    ctx.invalid(
        path,
        "(a field)",
        format!("unknown field; expected one of {}", names.join(", ")),
    )
}

/// The value at `path` in `v`, if there is one.
fn lookup<'a>(v: &'a Value, path: &serde_path_to_error::Path) -> Option<&'a Value> {
    use serde_path_to_error::Segment;
    path.iter().try_fold(v, |v, s| match s {
        Segment::Seq { index } => v.get(index),
        Segment::Map { key } => v.get(key),
        Segment::Enum { .. } | Segment::Unknown => Some(v),
    })
}
