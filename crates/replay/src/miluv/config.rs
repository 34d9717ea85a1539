//! The devkit's configuration files: anchors, tags (lever arms), height bias, and the run's
//! anchor constellation (`experiments.csv`).
//!
//! The YAML files are fixed two-level maps of quoted keys to quoted scalars; a tiny reader for
//! exactly that shape keeps a YAML dependency out (anything else is reported as malformed).

use crate::ReplayError;
use std::path::{Path, PathBuf};

/// One fixed UWB anchor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    /// Anchor id (0–5).
    pub id: u32,
    /// Position in the motion-capture frame (m).
    pub position: [f64; 3],
}

/// One UWB tag on a drone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tag {
    /// Tag id (e.g. 10).
    pub id: u32,
    /// Lever arm in the drone's body frame (m).
    pub lever: [f64; 3],
}

/// What the devkit's `config/` says about one run.
#[derive(Clone, Debug)]
pub struct Config {
    /// The anchors of the run's constellation, by id.
    pub anchors: Vec<Anchor>,
    /// Per drone name, its tags.
    pub tags: Vec<(String, Vec<Tag>)>,
    /// Per drone name, the floor's offset from the motion-capture origin (m), subtracted from
    /// the height measurements.
    pub height_bias: Vec<(String, f64)>,
    /// The constellation used (`experiments.csv`).
    pub constellation: String,
}

impl Config {
    /// Whether `id` is an anchor of the run's constellation or a tag of `tags.yaml`.
    pub fn knows_id(&self, id: u32) -> bool {
        self.anchors.iter().any(|a| a.id == id)
            || self.tags.iter().any(|(_, t)| t.iter().any(|t| t.id == id))
    }

    /// Reads `config_dir` (the devkit's `config/`) for the run named `run`.
    pub fn read(config_dir: &Path, run: &str) -> Result<Config, ReplayError> {
        let constellation = constellation_of(&config_dir.join("experiments.csv"), run)?;
        let anchors_path = config_dir.join("uwb/anchors.yaml");
        let anchors_doc = read_yaml(&anchors_path)?;
        let Some(entry) = anchors_doc.iter().find(|e| e.key == constellation) else {
            return Err(malformed(
                &anchors_path,
                0,
                &constellation,
                format!(
                    "no anchor constellation `{constellation}` (named by experiments.csv for {run})"
                ),
            ));
        };
        let mut anchors = Vec::new();
        for (id, value, line) in entry.map(&anchors_path)? {
            anchors.push(Anchor {
                id: parse_id(&anchors_path, *line, id)?,
                position: parse_vec3(&anchors_path, *line, id, value)?,
            });
        }
        let tags_path = config_dir.join("uwb/tags.yaml");
        let mut tags = Vec::new();
        for e in read_yaml(&tags_path)? {
            let mut list = Vec::new();
            for (id, value, line) in e.map(&tags_path)? {
                list.push(Tag {
                    id: parse_id(&tags_path, *line, id)?,
                    lever: parse_vec3(&tags_path, *line, id, value)?,
                });
            }
            tags.push((e.key.clone(), list));
        }
        let bias_path = config_dir.join("height/bias.yaml");
        let mut height_bias = Vec::new();
        for e in read_yaml(&bias_path)? {
            let (value, line) = e.scalar(&bias_path)?;
            let b = value
                .parse::<f64>()
                .ok()
                .filter(|b| b.is_finite())
                .ok_or_else(|| {
                    malformed(
                        &bias_path,
                        line,
                        &e.key,
                        format!("`{value}` is not a number"),
                    )
                })?;
            height_bias.push((e.key.clone(), b));
        }
        Ok(Config {
            anchors,
            tags,
            height_bias,
            constellation,
        })
    }
}

fn malformed(path: &Path, line: usize, field: &str, message: String) -> ReplayError {
    ReplayError::Malformed {
        path: path.to_path_buf(),
        line,
        field: field.to_string(),
        message,
    }
}

/// The `anchor_constellation` of `run` in the devkit's `experiments.csv`.
fn constellation_of(path: &Path, run: &str) -> Result<String, ReplayError> {
    let text = read_text(path)?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h.trim() == name)
            .ok_or_else(|| malformed(path, 1, name, "missing column".to_string()))
    };
    let (exp, con) = (col("experiment")?, col("anchor_constellation")?);
    for (i, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.get(exp).map(|c| c.trim()) == Some(run) {
            return match cells.get(con).map(|c| c.trim()) {
                Some(c) if !c.is_empty() => Ok(c.to_string()),
                _ => Err(malformed(
                    path,
                    i + 2,
                    "anchor_constellation",
                    "empty".to_string(),
                )),
            };
        }
    }
    Err(malformed(
        path,
        0,
        "experiment",
        format!("no row for the run `{run}`"),
    ))
}

fn read_text(path: &Path) -> Result<String, ReplayError> {
    crate::read::read_text(path)
}

/// A top-level YAML entry: a key with either a scalar or a map of scalars below it.
struct Entry {
    key: String,
    line: usize,
    scalar: Option<(String, usize)>,
    map: Vec<(String, String, usize)>,
}

impl Entry {
    fn map(&self, path: &Path) -> Result<&[(String, String, usize)], ReplayError> {
        if self.scalar.is_some() || self.map.is_empty() {
            return Err(malformed(
                path,
                self.line,
                &self.key,
                "expected a map of ids to values".into(),
            ));
        }
        Ok(&self.map)
    }
    fn scalar(&self, path: &Path) -> Result<(&str, usize), ReplayError> {
        match &self.scalar {
            Some((v, l)) if self.map.is_empty() => Ok((v, *l)),
            _ => Err(malformed(
                path,
                self.line,
                &self.key,
                "expected one value".into(),
            )),
        }
    }
}

fn unquote(s: &str) -> &str {
    let s = s.trim();
    s.strip_prefix('"')
        .and_then(|s| s.strip_suffix('"'))
        .unwrap_or(s)
}

/// Reads a two-level map of the devkit's shape (comments, blank lines allowed).
fn read_yaml(path: &Path) -> Result<Vec<Entry>, ReplayError> {
    let text = read_text(path)?;
    let mut out: Vec<Entry> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let body = raw.split('#').next().unwrap_or("");
        if body.trim().is_empty() {
            continue;
        }
        let indented = body.starts_with(' ') || body.starts_with('\t');
        let kv = body
            .trim()
            .split_once(':')
            .map(|(k, v)| (unquote(k), unquote(v)));
        if !indented {
            match kv {
                Some((k, "")) => out.push(Entry {
                    key: k.to_string(),
                    line,
                    scalar: None,
                    map: Vec::new(),
                }),
                _ => {
                    return Err(malformed(
                        path,
                        line,
                        body.trim(),
                        "expected `key:` at the top level".into(),
                    ));
                }
            }
            continue;
        }
        let Some(e) = out.last_mut() else {
            return Err(malformed(
                path,
                line,
                body.trim(),
                "indented line before any key".into(),
            ));
        };
        match kv {
            // A quoted scalar may itself contain no `: `, so a line with a colon is a map entry.
            Some((k, v)) if !body.trim().starts_with('"') || body.trim().contains("\":") => {
                e.map.push((k.to_string(), v.to_string(), line))
            }
            _ if e.scalar.is_none() => e.scalar = Some((unquote(body).to_string(), line)),
            _ => return Err(malformed(path, line, &e.key.clone(), "two values".into())),
        }
    }
    Ok(out)
}

fn parse_id(path: &Path, line: usize, s: &str) -> Result<u32, ReplayError> {
    s.parse().map_err(|_| {
        malformed(
            path,
            line,
            s,
            format!("`{s}` is not an id (a non-negative integer)"),
        )
    })
}

/// `"[x, y, z]"` (commas or spaces between the numbers).
fn parse_vec3(path: &Path, line: usize, field: &str, s: &str) -> Result<[f64; 3], ReplayError> {
    let bad = || {
        malformed(
            path,
            line,
            field,
            format!("`{s}` is not a vector [x, y, z] of finite numbers"),
        )
    };
    let inner = s
        .trim()
        .strip_prefix('[')
        .and_then(|s| s.strip_suffix(']'))
        .ok_or_else(bad)?;
    let nums: Vec<f64> = inner
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    <[f64; 3]>::try_from(nums).map_err(|_| bad())
}

/// The devkit's `config/` for a run directory: beside it (`<run>/../config`).
pub fn config_dir_of(run_dir: &Path) -> PathBuf {
    run_dir.parent().unwrap_or(Path::new(".")).join("config")
}
