//! `drivelanes inspect FILE`: a series file's sample count, step and, per channel, its unit,
//! first, last and mean value, as aligned text or JSON.

use super::files::read_series_of;
use crate::error::Result;
use std::fmt::Write as _;
use std::path::Path;

/// What `drivelanes inspect FILE` prints.
#[derive(Debug, Clone, PartialEq)]
pub struct Inspect {
    pub samples: usize,
    pub dt_s: f64,
    /// name, unit, first, last, mean
    pub channels: Vec<(String, String, f64, f64, f64)>,
}

/// `case`: one case of a drivelanes series.parquet, as `read_series_of` picks it.
pub fn inspect(path: &Path, case: Option<&str>) -> Result<Inspect> {
    let s = read_series_of(path, case)?;
    let channels = s
        .channels
        .iter()
        .map(|c| {
            let v = &c.values;
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let first = v.first().copied().unwrap_or(f64::NAN);
            let last = v.last().copied().unwrap_or(f64::NAN);
            (c.name.clone(), c.unit.clone(), first, last, mean)
        })
        .collect();
    Ok(Inspect {
        samples: s.time_s.len(),
        dt_s: s.dt_s(),
        channels,
    })
}

fn json<T: serde::Serialize + ?Sized>(v: &T) -> String {
    // Strings and f64 always serialise (a non-finite f64 as null).
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}

/// Seven significant digits: enough to recognise a value, few enough to read.
fn short(x: f64) -> String {
    format!("{x:.6e}")
        .parse::<f64>()
        .map_or_else(|_| x.to_string(), |r| r.to_string())
}

impl Inspect {
    /// `{"samples": N, "dt_s": x, "channels": [{"name": "...", "unit": "...", "first": x,
    /// "last": x, "mean": x}]}`, numbers at full precision.
    pub fn to_json(&self) -> String {
        let channels: Vec<String> = self
            .channels
            .iter()
            .map(|(name, unit, first, last, mean)| {
                format!(
                    "{{\"name\": {}, \"unit\": {}, \"first\": {}, \"last\": {}, \"mean\": {}}}",
                    json(name),
                    json(unit),
                    json(first),
                    json(last),
                    json(mean)
                )
            })
            .collect();
        format!(
            "{{\"samples\": {}, \"dt_s\": {}, \"channels\": [{}]}}",
            self.samples,
            json(&self.dt_s),
            channels.join(", ")
        )
    }

    pub fn to_text(&self) -> String {
        let duration = self.dt_s * self.samples.saturating_sub(1) as f64;
        let mut out = format!(
            "{} samples, dt = {} s, {} s long\n",
            self.samples,
            short(self.dt_s),
            short(duration)
        );
        let mut rows = vec![["channel", "unit", "first", "last", "mean"].map(String::from)];
        rows.extend(
            self.channels
                .iter()
                .map(|(n, u, f, l, m)| [n.clone(), u.clone(), short(*f), short(*l), short(*m)]),
        );
        let mut width = [0usize; 5];
        for row in &rows {
            for (w, cell) in width.iter_mut().zip(row) {
                *w = (*w).max(cell.chars().count());
            }
        }
        for row in &rows {
            let mut line = String::new();
            for (j, (cell, w)) in row.iter().zip(width).enumerate() {
                if j < 2 {
                    let _ = write!(line, "{cell:<w$}  ");
                } else {
                    let _ = write!(line, "{cell:>w$}  ");
                }
            }
            out.push_str(line.trim_end());
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excitation::files::test_support::*;

    #[test]
    fn inspect_fastout_gives_json_and_text() {
        let i = inspect(&fixture("FASTOut.out"), None).unwrap();
        assert_eq!(i.samples, 21);
        // The values as printed in the file, for an independent mean.
        let printed = [
            944.1, 945.9, 951.9, 957.0, 962.7, 964.8, 970.7, 976.3, 982.0, 985.6, 990.6, 995.5,
            999.9, 1003.0, 1008.0, 1013.0, 1017.0, 1022.0, 1027.0, 1032.0, 1036.0,
        ];
        let mean = printed.iter().sum::<f64>() / 21.0;
        let v: serde_json::Value = serde_json::from_str(&i.to_json()).unwrap();
        assert_eq!(v["samples"], 21);
        assert_eq!(v["dt_s"], 0.1);
        let c = &v["channels"][0];
        assert_eq!(v["channels"].as_array().unwrap().len(), 1);
        assert_eq!(
            (c["name"].as_str(), c["unit"].as_str()),
            (Some("GenSpeed"), Some("rpm"))
        );
        assert_eq!(
            (c["first"].as_f64(), c["last"].as_f64()),
            (Some(944.1), Some(1036.0))
        );
        // Same values summed in the same order; serde_json's default float parsing may miss the
        // nearest f64 by an ulp, hence 1e-15.
        assert!(rel(c["mean"].as_f64().unwrap(), mean) < 1e-15);
        assert!(i.to_json().starts_with(
            "{\"samples\": 21, \"dt_s\": 0.1, \"channels\": [{\"name\": \"GenSpeed\", \"unit\": \
             \"rpm\", \"first\": 944.1, \"last\": 1036.0, \"mean\": "
        ));
        let text = i.to_text();
        assert!(
            text.starts_with("21 samples, dt = 0.1 s, 2 s long\n"),
            "{text}"
        );
        assert!(
            text.lines().nth(2).unwrap().starts_with("GenSpeed  rpm"),
            "{text}"
        );
    }
}
