//! OpenFAST text output, `.out`: header lines, a row of channel names from `Time`, a row of
//! units in parentheses, then one row of numbers per time step.

use super::series::{bare_unit, check_time, is_bracketed, value, FileChannel, SeriesFile};
use crate::error::{Error, InputError, Result};

/// A header row's fields: OpenFAST separates them by tabs (TabDelim) or by spaces.
fn header_fields(line: &str) -> Vec<&str> {
    if line.contains('\t') {
        line.split('\t')
            .map(str::trim)
            .filter(|f| !f.is_empty())
            .collect()
    } else {
        line.split_whitespace().collect()
    }
}

pub(super) fn parse_out(src: &str, text: &str) -> Result<SeriesFile> {
    let at = |line: usize, m: String| -> Error { InputError::new(src, m).line(Some(line)).into() };
    let lines: Vec<&str> = text.lines().collect();
    let Some(hi) = lines.iter().position(|l| {
        l.split_whitespace()
            .next()
            .is_some_and(|t| t.eq_ignore_ascii_case("time"))
    }) else {
        return Err(InputError::new(
            src,
            "has no channel-name row: OpenFAST text output names its channels in a row that \
             starts with `Time`",
        )
        .help(
            "is this an OpenFAST .out file, and complete? One truncated within its header has \
             no such row",
        )
        .into());
    };
    let names = header_fields(lines[hi]);
    let Some(unit_line) = lines.get(hi + 1) else {
        return Err(at(
            hi + 1,
            "the file ends after the channel-name row, without the units row: it is truncated"
                .into(),
        ));
    };
    let units = header_fields(unit_line);
    if units.len() != names.len() {
        return Err(at(
            hi + 2,
            format!(
                "the units row has {} entries for {} channel names",
                units.len(),
                names.len()
            ),
        ));
    }
    // A units row is what tells a header from data; without this check a file that lacks one
    // would lose its first sample to it.
    if let Some(u) = units.iter().find(|u| !is_bracketed(u)) {
        return Err(at(
            hi + 2,
            format!("`{u}` in the units row is not in parentheses like `(s)`"),
        ));
    }
    let ncol = names.len();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); ncol];
    let mut row_lines = Vec::new();
    let mut end = lines.len();
    for (i, line) in lines.iter().enumerate().skip(hi + 2) {
        let t = line.trim();
        // Older FAST versions close the table with a "This output file was closed ..." line;
        // openfast_toolbox and ROSCO skip such lines.
        if t.starts_with("This") {
            continue;
        }
        if t.is_empty() {
            end = i;
            break;
        }
        let fields: Vec<&str> = t.split_whitespace().collect();
        if fields.len() != ncol {
            return Err(at(
                i + 1,
                format!("the row has {} values for {ncol} columns", fields.len()),
            ));
        }
        for ((col, tok), name) in cols.iter_mut().zip(&fields).zip(&names) {
            col.push(value(src, tok, name, i + 1)?);
        }
        row_lines.push(i + 1);
    }
    if let Some(i) = (end..lines.len()).find(|&i| {
        let t = lines[i].trim();
        !t.is_empty() && !t.starts_with("This")
    }) {
        return Err(at(
            i + 1,
            "text after the end of the table (a blank line ends it)".into(),
        ));
    }
    // OpenFAST ends every row with a line end; a row without one was cut, and might still parse
    // (`9.459E+0` of `9.459E+02`).
    if row_lines.last() == Some(&lines.len()) && !text.ends_with('\n') {
        return Err(at(
            lines.len(),
            "the last row has no line end: the file is truncated".into(),
        ));
    }
    let mut cols = cols.into_iter();
    let time = cols.next().unwrap_or_default();
    check_time(src, &time, &row_lines)?;
    let channels = cols
        .zip(names.iter().zip(&units).skip(1))
        .map(|(values, (name, unit))| FileChannel {
            name: name.to_string(),
            unit: bare_unit(unit),
            values,
        })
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
    fn fastout_text_reads_as_printed() {
        let s = read_series(&fixture("FASTOut.out")).unwrap();
        assert_eq!(s.channels.len(), 1);
        let g = s.channel("GenSpeed").unwrap();
        assert_eq!((g.name.as_str(), g.unit.as_str()), ("GenSpeed", "rpm"));
        assert_eq!(s.time_s.len(), 21);
        assert_eq!(g.values.len(), 21);
        // Times printed to four decimals, 0.0000 to 2.0000: the mean step is 2/20, exact to
        // the f64 rounding of the parsed decimals.
        assert!(rel(s.dt_s(), 0.1) < 1e-12, "dt {}", s.dt_s());
        assert_eq!(s.time_s[0], 0.0);
        assert_eq!(s.time_s[20], 2.0);
        // Values parsed from the printed decimal compare exactly with the same decimal written
        // as a literal: both are the nearest f64.
        assert_eq!(g.values[0], 944.1);
        assert_eq!(g.values[1], 945.9);
        assert_eq!(g.values[18], 1027.0);
        assert_eq!(g.values[19], 1032.0);
        assert_eq!(g.values[20], 1036.0);
    }
}
