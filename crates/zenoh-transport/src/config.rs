//! [`PeerConfig`]: how a drone's Zenoh session finds the others.

use std::str::FromStr;
use zenoh::config::EndPoint;

/// Zenoh session settings for one drone: peer mode, multicast scouting off (nothing leaves the
/// hosts named by the endpoints), TCP only.
#[derive(Clone, Debug, PartialEq)]
pub struct PeerConfig {
    /// Endpoints to listen on, e.g. `tcp/127.0.0.1:7447`. Default: `tcp/127.0.0.1:0` (loopback,
    /// port chosen by the system).
    pub listen: Vec<String>,
    /// Endpoints of other drones to connect to (retried until they answer).
    pub connect: Vec<String>,
    /// Gossip scouting: peers tell each other the endpoints they know, so that a drone
    /// connected to one peer reaches the others (Zenoh peers do not relay for each other).
    pub gossip: bool,
    /// First retry delay of a failed connect, milliseconds (Zenoh doubles it up to 4 s).
    pub connect_retry_ms: u64,
    /// Allow listening on an unspecified address (`0.0.0.0`, `[::]`: every interface). Off by
    /// default: a fleet's network is chosen, never implied.
    pub allow_any_interface: bool,
}

impl Default for PeerConfig {
    fn default() -> Self {
        PeerConfig {
            listen: vec!["tcp/127.0.0.1:0".to_owned()],
            connect: Vec::new(),
            gossip: true,
            connect_retry_ms: 100,
            allow_any_interface: false,
        }
    }
}

/// Why a [`PeerConfig`] cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// Not a Zenoh endpoint.
    #[error("{field} endpoint {endpoint:?}: {reason}")]
    Endpoint {
        /// `listen` or `connect`.
        field: &'static str,
        /// The endpoint given.
        endpoint: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Zenoh refused a setting (a bug of this crate if it happens).
    #[error("zenoh configuration {key}: {reason}")]
    Zenoh {
        /// Configuration key.
        key: &'static str,
        /// Zenoh's message.
        reason: String,
    },
}

fn check(field: &'static str, endpoints: &[String], listen_any: bool) -> Result<(), ConfigError> {
    for e in endpoints {
        let bad = |reason: String| ConfigError::Endpoint {
            field,
            endpoint: e.clone(),
            reason,
        };
        let ep = EndPoint::from_str(e).map_err(|err| bad(err.to_string()))?;
        let loc = ep.address();
        if ep.protocol().as_str() != "tcp" {
            return Err(bad(format!(
                "protocol {:?} not built in (tcp only)",
                ep.protocol().as_str()
            )));
        }
        if e.contains(['"', '\\']) {
            return Err(bad("quotes and backslashes are not allowed".into()));
        }
        let host = loc.as_str().rsplit_once(':').map_or("", |(h, _)| h);
        if field == "listen" && !listen_any && matches!(host, "0.0.0.0" | "[::]" | "::" | "") {
            return Err(bad(
                "listens on every interface; name one address (e.g. 127.0.0.1) or set allow_any_interface"
                    .into(),
            ));
        }
    }
    Ok(())
}

fn json_list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("\"{s}\"")).collect();
    format!("[{}]", quoted.join(","))
}

impl PeerConfig {
    /// The Zenoh configuration, after checking every endpoint.
    pub fn to_zenoh(&self) -> Result<zenoh::Config, ConfigError> {
        check("listen", &self.listen, self.allow_any_interface)?;
        check("connect", &self.connect, true)?;
        let mut c = zenoh::Config::default();
        let settings: [(&'static str, String); 7] = [
            ("mode", "\"peer\"".into()),
            ("scouting/multicast/enabled", "false".into()),
            ("scouting/gossip/enabled", self.gossip.to_string()),
            ("listen/endpoints", json_list(&self.listen)),
            ("connect/endpoints", json_list(&self.connect)),
            (
                "connect/retry",
                format!("{{ period_init_ms: {} }}", self.connect_retry_ms),
            ),
            // Session open must not wait for peers that are not up yet.
            ("open/return_conditions/connect_scouted", "false".into()),
        ];
        for (key, value) in settings {
            c.insert_json5(key, &value)
                .map_err(|e| ConfigError::Zenoh {
                    key,
                    reason: e.to_string(),
                })?;
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_listens_on_loopback_only_and_scouts_no_multicast() {
        let c = PeerConfig::default().to_zenoh().unwrap();
        let listen = c.get_json("listen/endpoints").unwrap();
        assert!(listen.contains("tcp/127.0.0.1:0"), "{listen}");
        assert!(!listen.contains("[::]"), "{listen}");
        assert_eq!(c.get_json("scouting/multicast/enabled").unwrap(), "false");
        assert_eq!(c.get_json("mode").unwrap(), "\"peer\"");
    }

    #[test]
    fn bad_or_wide_endpoints_are_refused_with_their_field() {
        let with = |listen: &str, connect: &str| PeerConfig {
            listen: vec![listen.into()],
            connect: if connect.is_empty() {
                vec![]
            } else {
                vec![connect.into()]
            },
            ..Default::default()
        };
        for (cfg, field, why) in [
            (with("tcp/0.0.0.0:7447", ""), "listen", "every interface"),
            (with("tcp/[::]:0", ""), "listen", "every interface"),
            (with("udp/127.0.0.1:7447", ""), "listen", "tcp only"),
            (
                with("tcp/127.0.0.1:1", "quic/127.0.0.1:2"),
                "connect",
                "tcp only",
            ),
            (with("nonsense", ""), "listen", ""),
        ] {
            let e = cfg.to_zenoh().unwrap_err().to_string();
            assert!(e.starts_with(field) && e.contains(why), "{e}");
        }
        let any = PeerConfig {
            allow_any_interface: true,
            ..with("tcp/0.0.0.0:7447", "")
        };
        assert!(any.to_zenoh().is_ok());
    }
}
