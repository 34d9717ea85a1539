//! Serde helpers for settings that JSON cannot hold as numbers.

/// `[f64; N]` with infinities and NaN: a finite value as a JSON number, any other as the
/// string `"inf"`, `"-inf"` or `"nan"` (serde_json writes a non-finite double as `null`,
/// which reads back as an error, not as the value written).
pub mod extended_f64s {
    use serde::de::Error;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Ext {
        Num(f64),
        Word(String),
    }

    fn to_ext(v: f64) -> Ext {
        if v.is_finite() {
            Ext::Num(v)
        } else if v.is_nan() {
            Ext::Word("nan".into())
        } else if v > 0.0 {
            Ext::Word("inf".into())
        } else {
            Ext::Word("-inf".into())
        }
    }

    /// Writes each value as a number or a word.
    pub fn serialize<S: Serializer, const N: usize>(v: &[f64; N], s: S) -> Result<S::Ok, S::Error> {
        let e: Vec<Ext> = v.iter().map(|&x| to_ext(x)).collect();
        e.serialize(s)
    }

    /// Reads what [`serialize`] writes.
    pub fn deserialize<'de, D: Deserializer<'de>, const N: usize>(
        d: D,
    ) -> Result<[f64; N], D::Error> {
        let e = Vec::<Ext>::deserialize(d)?;
        let n = e.len();
        let v: Vec<f64> = e
            .into_iter()
            .map(|x| match x {
                Ext::Num(v) => Ok(v),
                Ext::Word(w) => match w.as_str() {
                    "inf" => Ok(f64::INFINITY),
                    "-inf" => Ok(f64::NEG_INFINITY),
                    "nan" => Ok(f64::NAN),
                    other => Err(D::Error::custom(format!(
                        "{other:?}: expected a number, \"inf\", \"-inf\" or \"nan\""
                    ))),
                },
            })
            .collect::<Result<_, _>>()?;
        v.try_into()
            .map_err(|_| D::Error::custom(format!("{n} values, expected {N}")))
    }
}

#[cfg(test)]
mod tests {
    use crate::csp::SolveOptions;

    #[test]
    fn solve_options_round_trip_with_infinite_precisions() {
        let o = SolveOptions {
            attitude_eps: [f64::INFINITY, 0.5, f64::NEG_INFINITY],
            ..Default::default()
        };
        let json = serde_json::to_string(&o).unwrap();
        assert!(
            json.contains("\"inf\"") && json.contains("\"-inf\""),
            "{json}"
        );
        let back: SolveOptions = serde_json::from_str(&json).unwrap();
        assert_eq!(back, o);
        let bad = json.replace("\"-inf\"", "\"huge\"");
        let err = serde_json::from_str::<SolveOptions>(&bad)
            .unwrap_err()
            .to_string();
        assert!(err.contains("huge"), "{err}");
    }
}
