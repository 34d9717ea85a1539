//! [`FleetId`]: the name of a fleet, safe inside a Zenoh key expression.

use std::fmt;

/// Longest fleet id, in bytes.
const MAX_LEN: usize = 32;

/// A fleet's name: 1 to 32 characters among `A–Z a–z 0–9 _ -`, so that it can stand as one
/// chunk of a key expression (`setloc/<fleet>/<id>/box`) without escaping.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct FleetId(String);

/// Why a string is not a fleet id.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FleetIdError {
    /// Empty or longer than 32 bytes.
    #[error("fleet id {id:?}: length {len} is not within 1..=32")]
    Length {
        /// The rejected id.
        id: String,
        /// Its length in bytes.
        len: usize,
    },
    /// A character outside `A–Z a–z 0–9 _ -`.
    #[error("fleet id {id:?}: character {bad:?} is not one of A-Z a-z 0-9 _ -")]
    Char {
        /// The rejected id.
        id: String,
        /// The first bad character.
        bad: char,
    },
}

impl FleetId {
    /// Checks `id` and wraps it.
    pub fn new(id: &str) -> Result<FleetId, FleetIdError> {
        if id.is_empty() || id.len() > MAX_LEN {
            return Err(FleetIdError::Length {
                id: id.to_owned(),
                len: id.len(),
            });
        }
        if let Some(bad) = id
            .chars()
            .find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-'))
        {
            return Err(FleetIdError::Char {
                id: id.to_owned(),
                bad,
            });
        }
        Ok(FleetId(id.to_owned()))
    }

    /// The id as a string.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for FleetId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_key_safe_names_and_rejects_the_rest() {
        assert_eq!(FleetId::new("demo-1_A").unwrap().as_str(), "demo-1_A");
        assert!(FleetId::new(&"a".repeat(32)).is_ok());
        assert!(matches!(
            FleetId::new(&"a".repeat(33)),
            Err(FleetIdError::Length { len: 33, .. })
        ));
        assert!(matches!(
            FleetId::new(""),
            Err(FleetIdError::Length { len: 0, .. })
        ));
        for (s, bad) in [
            ("a/b", '/'),
            ("a*", '*'),
            ("x y", ' '),
            ("é", 'é'),
            ("$a", '$'),
        ] {
            let e = FleetId::new(s).unwrap_err();
            assert_eq!(e, FleetIdError::Char { id: s.into(), bad }, "{s}");
            assert!(e.to_string().contains(&format!("{bad:?}")), "{e}");
        }
    }
}
