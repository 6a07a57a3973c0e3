//! CSV series: a header row of `name (unit)` fields with a time column in seconds, `#` lines
//! as comments.

use super::{check_time, csv_name_unit, value, FileChannel, SeriesFile};
use crate::error::{Error, InputError, Result};

pub(super) fn parse_csv(src: &str, text: &str) -> Result<SeriesFile> {
    let at = |line: usize, m: String| -> Error { InputError::new(src, m).line(Some(line)).into() };
    let mut rows = text.lines().enumerate().filter(|(_, l)| {
        let t = l.trim();
        !t.is_empty() && !t.starts_with('#')
    });
    let Some((hi, header)) = rows.next() else {
        return Err(InputError::new(src, "holds no header row").into());
    };
    let heads: Vec<(String, String)> = header.split(',').map(csv_name_unit).collect();
    if let Some(j) = heads.iter().position(|(n, _)| n.is_empty()) {
        return Err(at(hi + 1, format!("column {} has no name", j + 1)));
    }
    let times: Vec<usize> = (0..heads.len())
        .filter(|&j| super::is_time_column(&heads[j].0, &heads[j].1))
        .collect();
    let names = || {
        heads
            .iter()
            .map(|(n, _)| n.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let ti = match times.as_slice() {
        [ti] => *ti,
        [] => {
            let sep = if header.contains(';') {
                " (fields must be separated by commas)"
            } else {
                ""
            };
            return Err(InputError::new(
                src,
                format!("has no time column; its columns are: {}{sep}", names()),
            )
            .line(Some(hi + 1))
            .help("name the time column time, t, time_s or t_s, or `Time [s]`, in seconds")
            .into());
        }
        _ => {
            return Err(at(
                hi + 1,
                format!("has more than one time column: {}", names()),
            ))
        }
    };
    let time_unit = heads[ti].1.as_str();
    if !["", "s", "sec"].contains(&time_unit) {
        return Err(at(
            hi + 1,
            format!("the time is in `{time_unit}`; drivelanes reads it in seconds (s)"),
        ));
    }
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); heads.len()];
    let mut row_lines = Vec::new();
    for (i, line) in rows {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != heads.len() {
            return Err(at(
                i + 1,
                format!(
                    "the row has {} fields for {} columns",
                    fields.len(),
                    heads.len()
                ),
            ));
        }
        for ((col, tok), (name, _)) in cols.iter_mut().zip(&fields).zip(&heads) {
            col.push(value(src, tok, name, i + 1)?);
        }
        row_lines.push(i + 1);
    }
    let time = std::mem::take(&mut cols[ti]);
    check_time(src, &time, &row_lines)?;
    let channels = cols
        .into_iter()
        .zip(heads)
        .enumerate()
        .filter(|(j, _)| *j != ti)
        .map(|(_, (values, (name, unit)))| FileChannel { name, unit, values })
        .collect();
    Ok(SeriesFile {
        source: src.to_string(),
        time_s: time,
        channels,
    })
}

#[cfg(test)]
mod tests {
    use super::super::read_series;
    use super::super::test_support::*;

    #[test]
    fn csv_reads_names_units_and_time() {
        let dir = scratch("csv");
        let p = dir.join("loads.csv");
        std::fs::write(
            &p,
            "# exported by a test\nRtAeroMxh (N-m), time [s], GenSpeed [rpm],flag\n\
             1.5e6, 0.0, 1000, 0\n1.6e6, 0.05, 1001.5, 1\n# pause\n1.7e6, 0.1, 1003, 0\r\n",
        )
        .unwrap();
        let s = read_series(&p).unwrap();
        assert_eq!(s.time_s, [0.0, 0.05, 0.1]);
        let names: Vec<(&str, &str)> = s
            .channels
            .iter()
            .map(|c| (c.name.as_str(), c.unit.as_str()))
            .collect();
        assert_eq!(
            names,
            [("RtAeroMxh", "N-m"), ("GenSpeed", "rpm"), ("flag", "")]
        );
        assert_eq!(
            s.channel("genspeed").unwrap().values,
            [1000.0, 1001.5, 1003.0]
        );
        assert_eq!(
            s.channel("RtAeroMxh").unwrap().values,
            [1.5e6, 1.6e6, 1.7e6]
        );

        let p = dir.join("short.csv");
        std::fs::write(&p, "t,a,b\n0,1,2\n1,1\n").unwrap();
        let e = error_of(&p);
        assert!(
            e.contains("short.csv:3:") && e.contains("2 fields for 3 columns"),
            "{e}"
        );
        let p = dir.join("notime.csv");
        std::fs::write(&p, "x;y\n0;1\n").unwrap();
        let e = error_of(&p);
        assert!(e.contains("no time column") && e.contains("commas"), "{e}");
        let p = dir.join("ms.csv");
        std::fs::write(&p, "time (ms),a\n0,1\n1,2\n").unwrap();
        assert!(error_of(&p).contains("seconds"));
    }
}
