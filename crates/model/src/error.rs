//! [`DataError`]: what goes wrong reading or writing scenario, dataset and result files.
//!
//! Every variant names the file (or the origin name given for an in-memory string); the syntax
//! and validation variants also name the field as a JSON path (`drones[2].meas.image[0].u.lo`)
//! and, when there is one, the offending value.

use std::fmt::Display;

/// An error reading, validating or writing a setloc data file.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The file could not be read or written.
    #[error("{file}: {source}")]
    Io {
        /// File path.
        file: String,
        /// Underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not UTF-8 text (JSON is UTF-8).
    #[error("{file}: invalid UTF-8 at byte {offset}")]
    Utf8 {
        /// File path.
        file: String,
        /// Offset of the first byte that is not part of a valid UTF-8 sequence.
        offset: usize,
    },
    /// What would be produced exceeds a size limit (checked before allocating anything).
    #[error("{file}: {what} would take about {} MB, over the limit of {} MB", mb(*estimate), mb(*limit))]
    TooLarge {
        /// File path or origin name.
        file: String,
        /// What was estimated.
        what: String,
        /// Estimated size (bytes).
        estimate: u64,
        /// The limit (bytes).
        limit: u64,
    },
    /// Not JSON, or JSON of the wrong shape (missing field, wrong type, `NaN` token, ...).
    #[error("{file}:{line}:{column}: at `{path}`: {message}")]
    Syntax {
        /// File path or origin name.
        file: String,
        /// JSON path of the field where parsing stopped (`.` for the root).
        path: String,
        /// 1-based line (0 if unknown).
        line: usize,
        /// 1-based column (0 if unknown).
        column: usize,
        /// The parser's message (it quotes the offending value when it has one).
        message: String,
    },
    /// Well-formed JSON whose content breaks a rule of the format.
    #[error("{file}: `{path}` = {value}: {reason}")]
    Invalid {
        /// File path or origin name.
        file: String,
        /// JSON path of the offending field.
        path: String,
        /// The offending value, as written in JSON.
        value: String,
        /// Which rule it breaks.
        reason: String,
    },
}

impl DataError {
    /// Reads a whole text file: `(name for error messages, contents)`, or an `Io` error naming
    /// the file, or a `Utf8` error naming the first byte that is not UTF-8 (the standard
    /// library's message gives no position).
    pub(crate) fn read_file(path: &std::path::Path) -> Result<(String, String), DataError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| DataError::Io {
            file: file.clone(),
            source,
        })?;
        match String::from_utf8(bytes) {
            Ok(text) => Ok((file, text)),
            Err(e) => Err(DataError::Utf8 {
                file,
                offset: e.utf8_error().valid_up_to(),
            }),
        }
    }

    /// The JSON path of the offending field, if the error has one.
    pub fn path(&self) -> Option<&str> {
        match self {
            DataError::Io { .. } | DataError::Utf8 { .. } | DataError::TooLarge { .. } => None,
            DataError::Syntax { path, .. } | DataError::Invalid { path, .. } => Some(path),
        }
    }

    /// Parses `text` as `T`, mapping any serde failure to [`DataError::Syntax`] with the field path.
    pub(crate) fn parse<T: serde::de::DeserializeOwned>(
        text: &str,
        file: &str,
    ) -> Result<T, DataError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let value: T = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            syntax(file, path, &inner)
        })?;
        de.end().map_err(|e| syntax(file, ".".into(), &e))?;
        Ok(value)
    }
}

/// Bytes in MB (10^6), to one decimal below 10 MB.
fn mb(bytes: u64) -> String {
    let m = bytes as f64 / 1e6;
    if m < 10.0 {
        format!("{m:.1}")
    } else {
        format!("{m:.0}")
    }
}

fn syntax(file: &str, path: String, e: &serde_json::Error) -> DataError {
    // serde_json appends " at line L column C" to its Display; keep the bare message.
    let full = e.to_string();
    let message = full
        .rsplit_once(" at line ")
        .map_or(full.as_str(), |(m, _)| m)
        .to_string();
    DataError::Syntax {
        file: file.to_string(),
        path,
        line: e.line(),
        column: e.column(),
        message,
    }
}

/// Builds [`DataError::Invalid`] errors for one file, with a path prefix (e.g. `epochs[3].scenario.`).
#[derive(Clone, Debug)]
pub(crate) struct Ctx<'a> {
    pub file: &'a str,
    pub prefix: String,
}

impl<'a> Ctx<'a> {
    /// A context for `file` with no path prefix.
    pub fn new(file: &'a str) -> Self {
        Ctx {
            file,
            prefix: String::new(),
        }
    }

    /// The error "`prefix + path` = `value`: `reason`".
    pub fn invalid(
        &self,
        path: impl Display,
        value: impl Display,
        reason: impl Display,
    ) -> DataError {
        DataError::Invalid {
            file: self.file.to_string(),
            path: format!("{}{path}", self.prefix),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Deserialize, Debug)]
    #[allow(dead_code)]
    struct T {
        a: Vec<f64>,
    }

    #[test]
    fn syntax_error_names_path_line_and_column() {
        let e = DataError::parse::<T>("{\n \"a\": [1.0,\n NaN]}", "f.json").unwrap_err();
        let s = e.to_string();
        assert!(s.starts_with("f.json:3:"), "{s}");
        assert_eq!(e.path(), Some("a[1]"));
    }

    #[test]
    fn invalid_utf8_names_the_byte_offset() {
        let dir = std::env::temp_dir().join(format!("setloc-utf8-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.json");
        std::fs::write(&path, b"{\"a\": [1.0, \xff]}").unwrap();
        let e = DataError::read_file(&path).unwrap_err();
        assert!(matches!(e, DataError::Utf8 { offset: 12, .. }), "{e:?}");
        assert!(
            e.to_string()
                .ends_with("bad.json: invalid UTF-8 at byte 12"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn trailing_garbage_is_an_error() {
        assert!(DataError::parse::<T>("{\"a\": []} x", "g").is_err());
    }
}
