//! TurbSim and InflowWind hub-height wind text, `.hh`: names and units from the header
//! comment when the file has one, else InflowWind's uniform-wind column order.

use super::series::{bare_unit, check_time, is_bracketed, value, FileChannel, SeriesFile};
use crate::error::{Error, InputError, Result};

/// InflowWind's uniform-wind columns after time, for files without a header comment.
const HH_COLUMNS: [(&str, &str); 8] = [
    ("HorSpd", "m/s"),
    ("WndDir", "deg"),
    ("VerSpd", "m/s"),
    ("HorShr", "-"),
    ("VerShr", "-"),
    ("LnVShr", "-"),
    ("GstSpd", "m/s"),
    ("Upflow", "deg"),
];

fn hh_comment(line: &str) -> Option<&str> {
    let t = line.trim_start();
    t.starts_with(['!', '#', '%'])
        .then(|| t.trim_start_matches(['!', '#', '%']))
}

pub(super) fn parse_hh(src: &str, text: &str) -> Result<SeriesFile> {
    let at = |line: usize, m: String| -> Error { InputError::new(src, m).line(Some(line)).into() };
    let lines: Vec<&str> = text.lines().collect();
    // TurbSim's header ends with a comment row of names from `Time` and a row of units.
    let mut header: Option<(Vec<&str>, Option<Vec<&str>>)> = None;
    for (i, line) in lines.iter().enumerate() {
        let Some(body) = hh_comment(line) else {
            continue;
        };
        let names: Vec<&str> = body.split_whitespace().collect();
        if names
            .first()
            .is_some_and(|n| n.eq_ignore_ascii_case("time"))
        {
            let units = lines
                .get(i + 1)
                .and_then(|l| hh_comment(l))
                .map(|b| b.split_whitespace().collect::<Vec<_>>())
                .filter(|u| u.len() == names.len() && u.iter().all(|u| is_bracketed(u)));
            header = Some((names, units));
            break;
        }
    }
    let mut cols: Vec<Vec<f64>> = Vec::new();
    let mut row_lines = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() || hh_comment(line).is_some() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if cols.is_empty() {
            cols = vec![Vec::new(); fields.len()];
        }
        if fields.len() != cols.len() {
            return Err(at(
                i + 1,
                format!(
                    "the row has {} values, the first row {}",
                    fields.len(),
                    cols.len()
                ),
            ));
        }
        for (j, (col, tok)) in cols.iter_mut().zip(&fields).enumerate() {
            col.push(value(src, tok, &format!("column {}", j + 1), i + 1)?);
        }
        row_lines.push(i + 1);
    }
    let ncol = cols.len();
    let first_row = row_lines.first().copied();
    let named: Vec<(String, String)> = match header {
        Some((names, units)) if names.len() == ncol => names
            .iter()
            .enumerate()
            .skip(1)
            .map(|(j, n)| {
                let unit = match &units {
                    Some(u) => bare_unit(u[j]),
                    None => HH_COLUMNS
                        .iter()
                        .find(|(c, _)| c.eq_ignore_ascii_case(n))
                        .map_or(String::new(), |(_, u)| u.to_string()),
                };
                (n.to_string(), unit)
            })
            .collect(),
        Some((names, _)) if ncol > 0 => {
            return Err(at(
                first_row.unwrap_or(1),
                format!(
                    "the rows have {ncol} values, but the header comment names {} columns",
                    names.len()
                ),
            ))
        }
        _ if ncol == 8 || ncol == 9 => HH_COLUMNS[..ncol - 1]
            .iter()
            .map(|(n, u)| (n.to_string(), u.to_string()))
            .collect(),
        _ if ncol == 0 => {
            return Err(InputError::new(src, "holds no data rows").into());
        }
        _ => {
            return Err(at(
                first_row.unwrap_or(1),
                format!(
                    "the rows have {ncol} values; a hub-height file without a header comment has \
                     8 or 9 columns: Time, HorSpd, WndDir, VerSpd, HorShr, VerShr, LnVShr, \
                     GstSpd and optionally Upflow"
                ),
            ))
        }
    };
    let mut cols = cols.into_iter();
    let time = cols.next().unwrap_or_default();
    check_time(src, &time, &row_lines)?;
    let channels = cols
        .zip(named)
        .map(|(values, (name, unit))| FileChannel { name, unit, values })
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
    fn hub_height_text_reads_turbsim_layout() {
        let dir = scratch("hh");
        let p = dir.join("wind.hh");
        // TurbSim's WrHH_ADtxtfile layout, F8.3,3F8.2,3F8.3,F8.2.
        std::fs::write(
            &p,
            "! This hub-height wind-speed file was generated by TurbSim (v2.00) on 01-Jan-2024.\n\
             !\n\
             ! The requested statistics for this data were:\n\
             !    Mean Total Wind Speed =   11.400 m/s\n\
             !\n\
             !   Time  HorSpd  WndDir  VerSpd  HorShr  VerShr  LnVShr  GstSpd\n\
             !  (sec)   (m/s)   (deg)   (m/s)     (-)     (-)     (-)   (m/s)\n\
             \x20  0.000   11.40   -0.00    0.01   0.000   0.200   0.000    0.00\n\
             \x20  0.050   11.52    2.31   -0.12   0.000   0.200   0.000    0.00\n\
             \x20  0.100   11.61    3.05   -0.20   0.000   0.200   0.000    0.00\n",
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
            [
                ("HorSpd", "m/s"),
                ("WndDir", "deg"),
                ("VerSpd", "m/s"),
                ("HorShr", "-"),
                ("VerShr", "-"),
                ("LnVShr", "-"),
                ("GstSpd", "m/s")
            ]
        );
        assert_eq!(s.channel("HorSpd").unwrap().values, [11.40, 11.52, 11.61]);
        assert_eq!(s.channel("WndDir").unwrap().values[2], 3.05);

        // InflowWind's own files need no header: nine columns, the last the upflow angle.
        let p = dir.join("bare.hh");
        std::fs::write(
            &p,
            "# uniform wind\n0 8 0 0 0 0.2 0 0 1\n10 9 0 0 0 0.2 0 0 1\n",
        )
        .unwrap();
        let s = read_series(&p).unwrap();
        assert_eq!(s.channels.len(), 8);
        assert_eq!(
            (s.channels[7].name.as_str(), s.channels[7].unit.as_str()),
            ("Upflow", "deg")
        );
        assert_eq!(s.dt_s(), 10.0);
    }
}
