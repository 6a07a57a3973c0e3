//! CSV tables: a header row of `name (unit)` or `name [unit]` fields, `#` lines as comments,
//! fields split by the `csv` crate (so quoted fields may hold commas). A series is such a table
//! with one time column in seconds; `rate` reads LDD tables of the same form.

use super::series::{check_time, csv_name_unit, value, FileChannel, SeriesFile};
use crate::error::{Error, InputError, Result};

/// Every column of a CSV as numbers, with the header split into name and unit.
pub(crate) struct CsvTable {
    /// (name, unit) per column, the unit empty where the header gives none.
    pub heads: Vec<(String, String)>,
    pub columns: Vec<Vec<f64>>,
    /// The 1-based line of each data row, for messages about a row.
    pub row_lines: Vec<usize>,
    pub header_line: usize,
}

/// Parses a CSV table. A first column whose header is empty is pandas' row index (what
/// `DataFrame.to_csv()` writes by default) and is dropped; any other column without a name is
/// refused, since nothing could select it.
pub(crate) fn parse_csv_table(src: &str, text: &str) -> Result<CsvTable> {
    let at = |line: usize, m: String| -> Error { InputError::new(src, m).line(Some(line)).into() };
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(::csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut records = reader.records().filter(|r| {
        // A line of only commas or spaces carries nothing, like an empty line.
        r.as_ref().map_or(true, |r| r.iter().any(|f| !f.is_empty()))
    });
    let line_of = |r: &::csv::StringRecord| r.position().map_or(0, |p| p.line() as usize);
    let header = match records.next() {
        None => return Err(InputError::new(src, "holds no header row").into()),
        Some(Err(e)) => return Err(csv_error(src, e)),
        Some(Ok(h)) => h,
    };
    let header_line = line_of(&header);
    if header.len() == 1 && header[0].contains(';') {
        return Err(at(
            header_line,
            format!(
                "the header `{}` is one field: fields must be separated by commas",
                &header[0]
            ),
        ));
    }
    let mut heads: Vec<(String, String)> = header.iter().map(csv_name_unit).collect();
    let index_column = heads.len() > 1 && heads[0].0.is_empty();
    if index_column {
        heads.remove(0);
    }
    if let Some(j) = heads.iter().position(|(n, _)| n.is_empty()) {
        return Err(at(
            header_line,
            format!("column {} has no name", j + 1 + usize::from(index_column)),
        ));
    }
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); heads.len()];
    let mut row_lines = Vec::new();
    let skip = usize::from(index_column);
    let width = heads.len() + skip;
    for record in records {
        let record = record.map_err(|e| csv_error(src, e))?;
        let line = line_of(&record);
        if record.len() != width {
            return Err(at(
                line,
                format!("the row has {} fields for {} columns", record.len(), width),
            ));
        }
        for ((col, tok), (name, _)) in columns.iter_mut().zip(record.iter().skip(skip)).zip(&heads)
        {
            col.push(value(src, tok, name, line)?);
        }
        row_lines.push(line);
    }
    Ok(CsvTable {
        heads,
        columns,
        row_lines,
        header_line,
    })
}

fn csv_error(src: &str, e: ::csv::Error) -> Error {
    let line = e.position().map(|p| p.line() as usize);
    let message = match e.kind() {
        ::csv::ErrorKind::Utf8 { .. } => "is not UTF-8 text".to_string(),
        _ => format!("is not a readable CSV table: {e}"),
    };
    InputError::new(src, message).line(line).into()
}

pub(super) fn parse_csv(src: &str, text: &str) -> Result<SeriesFile> {
    let mut table = parse_csv_table(src, text)?;
    let ti = super::series::time_index(
        src,
        &table.heads,
        Some(table.header_line),
        text.contains(';'),
    )?;
    let time = std::mem::take(&mut table.columns[ti]);
    check_time(src, &time, &table.row_lines)?;
    let channels = table
        .columns
        .into_iter()
        .zip(table.heads)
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
        assert!(e.contains("one field") && e.contains("commas"), "{e}");
        // pandas' `to_csv()` with its index, quoted names holding commas: the index column is
        // dropped, the quotes are the CSV's, not the name's.
        let p = dir.join("pandas.csv");
        std::fs::write(
            &p,
            ",Time [s],\"torque, hss (N m)\"\n0,0.0,1.5\n1,0.5,2.5\n",
        )
        .unwrap();
        let s = read_series(&p).unwrap();
        assert_eq!(s.time_s, [0.0, 0.5]);
        assert_eq!(s.channels.len(), 1);
        assert_eq!(
            (s.channels[0].name.as_str(), s.channels[0].unit.as_str()),
            ("torque, hss", "N m")
        );
        assert_eq!(s.channels[0].values, [1.5, 2.5]);
        // An unnamed column elsewhere could not be selected.
        let p = dir.join("unnamed.csv");
        std::fs::write(&p, "t,,x\n0,1,2\n1,1,2\n").unwrap();
        assert!(error_of(&p).contains("column 2 has no name"));
        // The same table under an extension drivelanes does not know is read by its content.
        let p = dir.join("loads.txt");
        std::fs::write(&p, "time_s,x\n0,1\n1,2\n").unwrap();
        assert_eq!(read_series(&p).unwrap().channels[0].values, [1.0, 2.0]);
        let p = dir.join("ms.csv");
        std::fs::write(&p, "time (ms),a\n0,1\n1,2\n").unwrap();
        assert!(error_of(&p).contains("seconds"));
    }
}
