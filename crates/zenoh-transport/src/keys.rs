//! Key expressions of the position boxes: `setloc/<fleet>/<id>/box`.

use setloc_wire::FleetId;

/// The key drone `id` of `fleet` publishes its boxes on.
pub fn box_key(fleet: &FleetId, id: u32) -> String {
    format!("setloc/{fleet}/{id}/box")
}

/// The selector matching every drone's box key in `fleet`.
pub fn fleet_selector(fleet: &FleetId) -> String {
    format!("setloc/{fleet}/*/box")
}

/// The drone id of box key `key` of `fleet`, or None if `key` is not one.
pub fn parse_box_key(fleet: &FleetId, key: &str) -> Option<u32> {
    let rest = key.strip_prefix("setloc/")?.strip_prefix(fleet.as_str())?;
    let id = rest.strip_prefix('/')?.strip_suffix("/box")?;
    // Canonical decimal only: "007" or "+7" would let one drone speak on two keys.
    if id.is_empty()
        || (id.len() > 1 && id.starts_with('0'))
        || !id.bytes().all(|b| b.is_ascii_digit())
    {
        return None;
    }
    id.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_keys_round_trip_and_others_are_refused() {
        let f = FleetId::new("demo").unwrap();
        assert_eq!(box_key(&f, 12), "setloc/demo/12/box");
        assert_eq!(parse_box_key(&f, &box_key(&f, 12)), Some(12));
        assert_eq!(parse_box_key(&f, &box_key(&f, u32::MAX)), Some(u32::MAX));
        for bad in [
            "setloc/demo/012/box",
            "setloc/demo/+1/box",
            "setloc/demo//box",
            "setloc/demo/1/pose",
            "setloc/other/1/box",
            "setloc/demox/1/box",
            "setloc/demo/4294967296/box",
            "setloc/demo/1/box/x",
        ] {
            assert_eq!(parse_box_key(&f, bad), None, "{bad}");
        }
    }
}
