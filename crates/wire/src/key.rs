//! [`FleetKey`]: the fleet's shared secret, from a file or an environment variable.

use hmac::{Hmac, Mac};
use sha2::Sha256;
use std::fmt;
use std::path::{Path, PathBuf};

/// Shortest key accepted, in bytes (HMAC-SHA256 is only as strong as its key).
pub const MIN_KEY_LEN: usize = 16;

/// The secret every drone of a fleet shares; it keys the HMAC-SHA256 tag of each message.
///
/// Never taken from the command line: arguments are visible to every user of the machine
/// (`ps`, `/proc/*/cmdline`). `Debug` prints no key material.
#[derive(Clone)]
pub struct FleetKey {
    /// HMAC state with the key absorbed: cloned per message instead of re-hashing the key.
    mac: Hmac<Sha256>,
}

/// Why a fleet key could not be had.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    /// The environment variable is not set.
    #[error("fleet key: environment variable {var} is not set")]
    EnvMissing {
        /// Variable name.
        var: String,
    },
    /// The key file could not be read.
    #[error("fleet key: cannot read {}: {source}", path.display())]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Fewer than [`MIN_KEY_LEN`] bytes.
    #[error("fleet key from {from}: {len} bytes, need at least {MIN_KEY_LEN}")]
    TooShort {
        /// Where the key came from ("environment variable X", "file Y").
        from: String,
        /// Its length in bytes.
        len: usize,
    },
}

impl FleetKey {
    /// The key of `bytes` (`from` names their origin in the error).
    fn new(bytes: &[u8], from: impl FnOnce() -> String) -> Result<FleetKey, KeyError> {
        if bytes.len() < MIN_KEY_LEN {
            return Err(KeyError::TooShort {
                from: from(),
                len: bytes.len(),
            });
        }
        let mac = Hmac::<Sha256>::new_from_slice(bytes).expect("HMAC accepts keys of any length");
        Ok(FleetKey { mac })
    }

    /// A key from raw bytes (tests, or a key already in memory).
    pub fn from_bytes(bytes: &[u8]) -> Result<FleetKey, KeyError> {
        FleetKey::new(bytes, || "memory".to_owned())
    }

    /// The bytes of environment variable `var` (taken as they are).
    pub fn from_env(var: &str) -> Result<FleetKey, KeyError> {
        let value = std::env::var_os(var).ok_or_else(|| KeyError::EnvMissing {
            var: var.to_owned(),
        })?;
        FleetKey::new(value.as_encoded_bytes(), || {
            format!("environment variable {var}")
        })
    }

    /// The bytes of file `path`, less one trailing line ending (`\n` or `\r\n`) that an editor
    /// or `echo` adds.
    pub fn from_file(path: impl AsRef<Path>) -> Result<FleetKey, KeyError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| KeyError::Read {
            path: path.to_owned(),
            source,
        })?;
        let key = bytes
            .strip_suffix(b"\r\n")
            .or_else(|| bytes.strip_suffix(b"\n"))
            .unwrap_or(&bytes);
        FleetKey::new(key, || format!("file {}", path.display()))
    }

    /// HMAC-SHA256 of `data` under this key (what [`crate::Sealer`] appends to a body).
    pub fn tag(&self, data: &[u8]) -> [u8; crate::TAG_LEN] {
        let mut m = self.mac.clone();
        m.update(data);
        m.finalize().into_bytes().into()
    }

    /// True if `tag` is the tag of `data` (constant-time comparison).
    pub(crate) fn check(&self, data: &[u8], tag: &[u8]) -> bool {
        let mut m = self.mac.clone();
        m.update(data);
        m.verify_slice(tag).is_ok()
    }
}

impl fmt::Debug for FleetKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("FleetKey(<secret>)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, content: &[u8]) -> PathBuf {
        let p = std::env::temp_dir().join(format!("setloc-wire-{}-{name}", std::process::id()));
        std::fs::write(&p, content).unwrap();
        p
    }

    #[test]
    fn a_file_key_drops_one_line_ending_and_keys_the_same_tag_as_memory() {
        let p = temp("ok", b"0123456789abcdef\r\n");
        let k = FleetKey::from_file(&p).unwrap();
        let m = FleetKey::from_bytes(b"0123456789abcdef").unwrap();
        assert_eq!(k.tag(b"x"), m.tag(b"x"));
        assert_ne!(
            k.tag(b"x"),
            FleetKey::from_bytes(b"0123456789abcdeg").unwrap().tag(b"x")
        );
        assert!(k.check(b"x", &m.tag(b"x")));
        assert!(!k.check(b"y", &m.tag(b"x")));
        assert_eq!(format!("{k:?}"), "FleetKey(<secret>)");
        std::fs::remove_file(p).unwrap();
    }

    #[test]
    fn short_missing_and_unreadable_keys_say_where_and_why() {
        let p = temp("short", b"fifteen bytes!!\n");
        let e = FleetKey::from_file(&p).unwrap_err();
        assert!(matches!(e, KeyError::TooShort { len: 15, .. }), "{e}");
        assert!(e.to_string().contains(&p.display().to_string()), "{e}");
        std::fs::remove_file(&p).unwrap();

        let e = FleetKey::from_file(&p).unwrap_err();
        assert!(matches!(e, KeyError::Read { .. }), "{e}");
        assert!(e.to_string().contains(&p.display().to_string()), "{e}");

        let var = "SETLOC_WIRE_TEST_KEY_NEVER_SET";
        let e = FleetKey::from_env(var).unwrap_err();
        assert!(matches!(e, KeyError::EnvMissing { .. }), "{e}");
        assert!(e.to_string().contains(var), "{e}");
    }

    #[test]
    fn an_environment_key_is_read_and_checked() {
        // Variables cargo sets for the test process (setting our own would need `unsafe`).
        let dir = "CARGO_MANIFEST_DIR";
        let k = FleetKey::from_env(dir).unwrap();
        let want = FleetKey::from_bytes(env!("CARGO_MANIFEST_DIR").as_bytes()).unwrap();
        assert_eq!(k.tag(b"m"), want.tag(b"m"));
        let major = "CARGO_PKG_VERSION_MAJOR";
        let e = FleetKey::from_env(major).unwrap_err();
        let len = env!("CARGO_PKG_VERSION_MAJOR").len();
        assert!(
            matches!(e, KeyError::TooShort { len: l, .. } if l == len),
            "{e}"
        );
        assert!(e.to_string().contains(major), "{e}");
    }
}
