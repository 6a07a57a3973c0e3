//! Time-series files for the decoupled method: loads, speeds and wind computed by OpenFAST or
//! TurbSim drive the drivetrain model, and results go back out as OpenFAST text so that the
//! usual post-processing tools read them. The layouts are those of reference/excitation_models.md
//! section 4.
//!
//! A reader either returns the whole file exactly or refuses it. Sizes and counts are checked
//! against what the file holds before anything is allocated, so a truncated or corrupt file gives
//! an error naming the file and the problem, never a shorter series, garbage or a panic.
//!
//! This module holds what every format shares: [`SeriesFile`] and [`FileChannel`], the
//! dispatch by extension in [`read_series`], and the checks and parsing the readers have in
//! common (uniform time, units in brackets, numbers with Fortran exponents). Each format has its
//! own file: `out` (OpenFAST text), `outb` (OpenFAST binary), `bts` (TurbSim full field), `hh`
//! (hub-height text), `csv` and `parquet`; `binary` is the little-endian cursor the two binary
//! formats read with.

mod binary;
mod bts;
pub(crate) mod csv;
pub mod dataset;
mod hh;
mod out;
mod outb;
pub mod parquet;

mod series;

use crate::error::{InputError, Result};
use std::path::Path;

pub(crate) use series::time_problem;
pub use series::{is_time_column, is_time_header, FileChannel, SeriesFile};

/// Reads any supported file, chosen by extension:
///
/// - `.out`: OpenFAST text output.
/// - `.outb`: OpenFAST binary output, FileID 1, 2, 3 or 4.
/// - `.bts`: TurbSim full field; the hub point (the grid row nearest hub height, the column
///   nearest y = 0, the first of two equally near) as channels `u`, `v`, `w` in m/s, from t = 0.
/// - `.hh`: TurbSim/InflowWind hub-height text; names and units from the file's header comment
///   when it has one, else InflowWind's column order (HorSpd, WndDir, VerSpd, HorShr, VerShr,
///   LnVShr, GstSpd, optionally Upflow).
/// - `.csv`: a header row of names, each optionally `name (unit)` or `name [unit]`; the one
///   column `time_index` finds (time, t, time_s, t_s, `Time [s]`, `Time (s)`) gives the time in
///   seconds; `#` lines are comments; pandas' unnamed index column is dropped.
/// - `.parquet`: wide (as CSV), or drivelanes' long series table (`RUN/series/`, a folder
///   standing for its Parquet files).
///
/// Any other extension (`.txt`, `.dat`, none) is read by its content: Parquet by its magic
/// bytes, OpenFAST binary by its FileID, OpenFAST text by its `Time` / `(s)` header rows, else
/// CSV.
pub fn read_series(path: &Path) -> Result<SeriesFile> {
    read_series_of(path, None)
}

/// [`read_series`], with `case` picking one case of a drivelanes `series.parquet` (required
/// where the file holds several; refused for a file that holds one series).
pub fn read_series_of(path: &Path, case: Option<&str>) -> Result<SeriesFile> {
    let src = path.display().to_string();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    const KNOWN: [&str; 6] = ["out", "outb", "bts", "hh", "csv", "parquet"];
    // A folder is a table's dataset (RUN/series/, its parts inside).
    let ext = if path.is_dir() { "parquet".into() } else { ext };
    let bytes = if ext == "parquet" {
        vec![]
    } else {
        std::fs::read(path)
            .map_err(|e| InputError::new(&src, format!("cannot read the file: {e}")))?
    };
    let format = if KNOWN.contains(&ext.as_str()) {
        ext.as_str()
    } else {
        sniff(&bytes).ok_or_else(|| {
            InputError::new(
                &src,
                format!("cannot tell the file's format from its extension `{ext}` or its content"),
            )
            .help(
                "supported: .out (OpenFAST text), .outb (OpenFAST binary), .bts (TurbSim full \
                 field), .hh (hub-height wind text), .csv, .parquet",
            )
        })?
    };
    if format != "parquet" && case.is_some() {
        return Err(InputError::new(
            &src,
            "holds one series, so there is no case to pick",
        )
        .help("--case picks one case of a drivelanes series table (RUN/series: case_id, channel, t_s, value)")
        .into());
    }
    match format {
        "parquet" => parquet::parse_parquet(&src, path, case),
        "out" => out::parse_out(&src, text(&src, &bytes)?),
        "outb" => outb::parse_outb(&src, &bytes).map(|(_, s)| s),
        "bts" => bts::parse_bts(&src, &bytes).map(|(_, s)| s),
        "hh" => hh::parse_hh(&src, text(&src, &bytes)?),
        _ => csv::parse_csv(&src, text(&src, &bytes)?),
    }
}

/// The format of a file without a known extension, from its first bytes: Parquet's `PAR1`,
/// OpenFAST binary's FileID (1 to 4, little-endian i16) ahead of bytes that are no text,
/// OpenFAST text's channel row (`Time` first) above its units row (`(s)` first), else CSV for
/// text whose header has commas.
fn sniff(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"PAR1") {
        return Some("parquet");
    }
    let head = &bytes[..bytes.len().min(4096)];
    let text = match std::str::from_utf8(head) {
        Ok(t) => t,
        // A cut in the middle of a character at the 4096th byte is still text.
        Err(e) if e.error_len().is_none() => std::str::from_utf8(&head[..e.valid_up_to()]).ok()?,
        Err(_) => {
            let id = bytes.get(..2).map(|b| i16::from_le_bytes([b[0], b[1]]));
            return id.is_some_and(|id| (1..=4).contains(&id)).then_some("outb");
        }
    };
    let lines: Vec<&str> = text.lines().take(40).collect();
    let first = |l: &str| l.split_whitespace().next().map(str::to_ascii_lowercase);
    let openfast = lines
        .windows(2)
        .any(|w| first(w[0]).as_deref() == Some("time") && first(w[1]).as_deref() == Some("(s)"));
    if openfast {
        return Some("out");
    }
    // CSV only where the first line that is not a comment has a comma: a space-separated table
    // (FAST's .wnd) is no CSV, and reading it as one would only give a one-column table.
    let header = lines
        .iter()
        .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))?;
    header.contains(',').then_some("csv")
}

fn text<'a>(src: &str, bytes: &'a [u8]) -> Result<&'a str> {
    std::str::from_utf8(bytes).map_err(|e| {
        InputError::new(
            src,
            format!(
                "is not text (no UTF-8 at byte {}): is it a binary file with a text file's \
                 extension?",
                e.valid_up_to()
            ),
        )
        .into()
    })
}

#[cfg(test)]
pub(crate) mod test_support {
    //! Fixtures and helpers the readers' tests (and the writer's) share.
    use super::read_series;
    use std::path::{Path, PathBuf};

    pub(crate) fn fixture(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/openfast")
            .join(name)
    }

    /// A fresh directory per test, so tests running in parallel do not meet.
    pub(crate) fn scratch(test: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("drivelanes-files-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    pub(crate) fn error_of(path: &Path) -> String {
        match read_series(path) {
            Ok(s) => panic!(
                "{} was read ({} samples), but should be refused",
                path.display(),
                s.time_s.len()
            ),
            Err(e) => e.to_string(),
        }
    }

    pub(crate) fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    pub(crate) fn i32_at(b: &[u8], at: usize) -> i32 {
        i32::from_le_bytes(b[at..at + 4].try_into().unwrap())
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::*;
    use super::*;

    #[test]
    fn truncated_files_are_refused() {
        let dir = scratch("truncated");
        for name in ["FASTOut.out", "FASTOutBin.outb", "TurbSim_FAST.bts"] {
            let bytes = std::fs::read(fixture(name)).unwrap();
            for (cut, len) in [
                ("half", bytes.len() / 2),
                ("head", 20),
                ("last", bytes.len() - 1),
            ] {
                let path = dir.join(format!("{cut}-{name}"));
                std::fs::write(&path, &bytes[..len]).unwrap();
                let e = error_of(&path);
                assert!(e.contains(&path.display().to_string()), "{e}");
                assert!(e.contains("truncated"), "{name} cut to {len} bytes: {e}");
            }
        }
        // Half of FASTOut.out ends exactly after `9.459E+02`, a row that still parses: only
        // its missing line end gives it away.
        let e = error_of(&dir.join("half-FASTOut.out"));
        assert!(e.contains(":10:") && e.contains("no line end"), "{e}");
    }

    #[test]
    fn corrupted_headers_are_refused() {
        let dir = scratch("corrupted");
        let write = |name: &str, bytes: &[u8]| {
            let p = dir.join(name);
            std::fs::write(&p, bytes).unwrap();
            p
        };
        let outb = std::fs::read(fixture("FASTOutBin.outb")).unwrap();
        let with_i32 = |b: &[u8], at: usize, v: i32| {
            let mut b = b.to_vec();
            b[at..at + 4].copy_from_slice(&v.to_le_bytes());
            b
        };
        // One channel more: every later header field moves, and the description length read
        // from the wrong place runs past the end.
        let e = error_of(&write("chans.outb", &with_i32(&outb, 2, 11)));
        assert!(e.contains("chans.outb") && e.contains("corrupt"), "{e}");
        // NT far beyond the file: refused by size, before any allocation.
        let e = error_of(&write("nt.outb", &with_i32(&outb, 6, i32::MAX)));
        assert!(
            e.contains("2147483647 time steps") && e.contains("truncated"),
            "{e}"
        );
        let e = error_of(&write("neg.outb", &with_i32(&outb, 6, -5)));
        assert!(e.contains("NT = -5") && e.contains("negative"), "{e}");
        let e = error_of(&write("fewer.outb", &with_i32(&outb, 6, 200)));
        assert!(e.contains("20 bytes are left over"), "{e}");
        let mut id = outb.clone();
        id[0] = 9;
        let e = error_of(&write("id.outb", &id));
        assert!(e.contains("FileID is 9"), "{e}");
        let mut trailing = outb.clone();
        trailing.extend_from_slice(&[0, 0]);
        let e = error_of(&write("trailing.outb", &trailing));
        assert!(e.contains("2 bytes are left over"), "{e}");

        let bts = std::fs::read(fixture("TurbSim_FAST.bts")).unwrap();
        let e = error_of(&write("nz.bts", &with_i32(&bts, 2, 4)));
        assert!(e.contains("nz.bts") && e.contains("(4 × 3 grid"), "{e}");
        let e = error_of(&write("nt.bts", &with_i32(&bts, 14, i32::MAX)));
        assert!(e.contains("2147483647 time steps"), "{e}");
        let mut bad_dt = bts.clone();
        bad_dt[26..30].copy_from_slice(&f32::NAN.to_le_bytes());
        let e = error_of(&write("dt.bts", &bad_dt));
        assert!(e.contains("time step is NaN"), "{e}");

        let out = std::fs::read_to_string(fixture("FASTOut.out")).unwrap();
        let e = error_of(&write(
            "letter.out",
            out.replace("9.570E+02", "9.5x0E+02").as_bytes(),
        ));
        assert!(
            e.contains("letter.out:12:") && e.contains("`9.5x0E+02`"),
            "{e}"
        );
        let e = error_of(&write(
            "column.out",
            out.replace("\t 9.627E+02", "").as_bytes(),
        ));
        assert!(
            e.contains("column.out:13:") && e.contains("1 values for 2 columns"),
            "{e}"
        );
        let e = error_of(&write(
            "nan.out",
            out.replace("9.648E+02", "NaN").as_bytes(),
        ));
        assert!(e.contains("nan.out:14:") && e.contains("finite"), "{e}");
        let e = error_of(&write("units.out", out.replace("(rpm)", "").as_bytes()));
        assert!(
            e.contains("units.out:8:") && e.contains("1 entries for 2"),
            "{e}"
        );
        // A binary file under a text extension.
        let e = error_of(&write("binary.out", &outb));
        assert!(e.contains("not text"), "{e}");
    }

    #[test]
    fn times_printed_to_four_decimals_keep_their_uniform_step() {
        // OpenFAST prints time F10.4: its 0.00625 s step reads 0.0063, 0.0125, 0.0188, each
        // within half a printed digit of k dt. The step is the mean, 0.2125 s over 34 steps, to
        // round-off (1e-15 s); a dropped sample at the same resolution is still refused.
        let s = read_series(&fixture("5MW_Land_DLL_WTurb.out")).unwrap();
        assert_eq!(s.time_s.len(), 35);
        assert!((s.dt_s() - 0.00625).abs() < 1e-15, "{}", s.dt_s());
        let dir = scratch("printed");
        let p = dir.join("dropped.csv");
        std::fs::write(&p, "time,x\n0,1\n0.0063,2\n0.0125,3\n0.0250,4\n0.0313,5\n").unwrap();
        assert!(error_of(&p).contains("not uniform"));
    }

    #[test]
    fn non_uniform_time_is_refused() {
        let dir = scratch("uniform");
        let p = dir.join("gap.csv");
        std::fs::write(&p, "time,x\n0,1\n0.1,2\n0.2,3\n0.35,4\n").unwrap();
        let e = error_of(&p);
        assert!(e.contains("gap.csv:5:") && e.contains("not uniform"), "{e}");
        let p = dir.join("back.csv");
        std::fs::write(&p, "t,x\n1,1\n0,2\n").unwrap();
        assert!(error_of(&p).contains("does not increase"));
        let p = dir.join("one.csv");
        std::fs::write(&p, "t,x\n0,1\n").unwrap();
        assert!(error_of(&p).contains("1 sample;"));
    }

    #[test]
    fn missing_channel_lists_the_channels() {
        let s = read_series(&fixture("FASTOutBin.outb")).unwrap();
        assert_eq!(s.channel("genpwr").unwrap().name, "GenPwr");
        let e = s.channel("GenPwer").unwrap_err().to_string();
        assert!(
            e.contains("FASTOutBin.outb") && e.contains("no channel `GenPwer`"),
            "{e}"
        );
        assert!(e.contains("did you mean `GenPwr`"), "{e}");
        assert!(
            e.contains(
                "Wind1VelX, Wind1VelY, Wind1VelZ, RotSpeed, BldPitch1, RtTSR, RtAeroCp, \
                 RtAeroCt, RtSkew, GenPwr"
            ),
            "{e}"
        );
        assert!(s.channel("Time").is_err());
    }

    #[test]
    fn unsupported_or_missing_files_are_refused() {
        let dir = scratch("missing");
        let e = error_of(&dir.join("nothing.out"));
        assert!(
            e.contains("nothing.out") && e.contains("cannot read"),
            "{e}"
        );
        // OpenFAST's own files under other extensions are read by content, as themselves.
        for (name, copy) in [("FASTOut.out", "fast.txt"), ("FASTOutBin.outb", "fast.dat")] {
            let q = dir.join(copy);
            std::fs::copy(fixture(name), &q).unwrap();
            assert_eq!(read_series(&q).unwrap(), {
                let mut s = read_series(&fixture(name)).unwrap();
                s.source = q.display().to_string();
                s
            });
        }
        let p = dir.join("wind.wnd");
        std::fs::write(&p, "0 1\n").unwrap();
        assert!(error_of(&p).contains("extension `wnd`"));
    }
}
