//! The OpenFAST export of series cases: `openfast/<case_id>.out` in OpenFAST's text format, the
//! channels OpenFAST has under its own names and units, for users' existing post-processing,
//! and the writer of OpenFAST text files itself.

use crate::error::{Error, Result};
use crate::excitation::files::time_problem;
use crate::model::ChannelInfo;
use crate::output::layout::RunFolder;
use crate::reduce::LaneResult;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::Path;

/// OpenFAST's names and units for the drivelanes channels it has (reference 4.4), with the
/// factor from SI; every other channel keeps its own name, in SI.
/// The folder of a run's OpenFAST files, beside its tables' folders.
pub const OPENFAST_DIR: &str = "openfast";

pub const OPENFAST_NAMES: &[(&str, &str, &str, f64)] = &[
    ("aero_torque_nm", "RtAeroMxh", "N-m", 1.0),
    ("generator_torque_nm", "GenTq", "kN-m", 1e-3),
    ("rotor_speed_rpm", "RotSpeed", "rpm", 1.0),
    ("generator_speed_rpm", "GenSpeed", "rpm", 1.0),
    (
        "pitch_angle_rad",
        "BldPitch1",
        "deg",
        180.0 / std::f64::consts::PI,
    ),
    ("wind_speed_mps", "Wind1VelX", "m/s", 1.0),
    ("lss_torque_nm", "LSShftTq", "kN-m", 1e-3),
    ("hss_torque_nm", "HSShftTq", "kN-m", 1e-3),
    ("hss_speed_rpm", "HSShftV", "rpm", 1.0),
    ("generator_power_w", "GenPwr", "kW", 1e-3),
];

/// A drivelanes unit as OpenFAST spells units: no spaces (`N m` is `N-m`), `-` for none.
fn openfast_unit(unit: &str) -> String {
    match unit.trim() {
        "" | "1" | "-" => "-".into(),
        u => u.replace(' ', "-"),
    }
}

/// How a run decimates, which of its channels a series keeps (all when `keep` is empty), and
/// which OpenFAST files it writes.
pub struct SeriesSampling<'a> {
    pub series_every: u32,
    pub time_step_s: f64,
    pub keep: &'a [String],
    /// `openfast/<case_id>.out`
    pub text: bool,
    /// `openfast/<case_id>.outb`
    pub binary: bool,
}

/// Writes one series case as OpenFAST text, `RUN/openfast/<case_id>.out`
/// (`RUN/openfast/part=I/` in a sharded run), and/or binary,
/// `.outb`, as `sampling` asks; time is the block centre; `description` goes on the
/// description line. A case without series writes nothing.
pub fn write_openfast_series(
    out: &RunFolder,
    case_id: &str,
    description: &str,
    channels: &[ChannelInfo],
    r: &LaneResult,
    sampling: &SeriesSampling,
) -> Result<()> {
    let Some(first) = r.series_first_block else {
        return Ok(());
    };
    let dir = out.table_dir(OPENFAST_DIR);
    std::fs::create_dir_all(&dir).map_err(|e| Error::output(&dir, e))?;
    let nc = channels.len();
    let every = sampling.series_every as f64;
    let dt = sampling.time_step_s;
    let keep = sampling.keep;
    let t0 = (first as f64 * every + 0.5 * (every - 1.0)) * dt;
    let time: Vec<f64> = (0..r.series.len() / nc)
        .map(|b| t0 + b as f64 * every * dt)
        .collect();
    let mut cols: Vec<(String, String, Vec<f64>)> = Vec::new();
    for (c, ch) in channels.iter().enumerate() {
        if !keep.is_empty() && !keep.contains(&ch.name) {
            continue;
        }
        let (name, unit, k) = match OPENFAST_NAMES.iter().find(|m| m.0 == ch.name) {
            Some(&(_, n, u, k)) => (n.to_string(), u.to_string(), k),
            None => (ch.name.clone(), openfast_unit(&ch.unit), 1.0),
        };
        cols.push((name, unit, r.series.chunks(nc).map(|b| b[c] * k).collect()));
    }
    let refs: Vec<(&str, &str, &[f64])> = cols
        .iter()
        .map(|(n, u, v)| (n.as_str(), u.as_str(), v.as_slice()))
        .collect();
    if sampling.text {
        write_openfast_out(
            &dir.join(format!("{case_id}.out")),
            description,
            &time,
            &refs,
        )?;
    }
    if sampling.binary {
        write_openfast_outb(
            &dir.join(format!("{case_id}.outb")),
            description,
            &time,
            &refs,
        )?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Writing OpenFAST text files

/// Fortran ES layout, ` 1.2345678901E+03`: OpenFAST's own, which every .out reader expects; the
/// leading blank keeps columns aligned when signs differ.
fn push_es(out: &mut String, x: f64, decimals: usize) {
    let start = out.len();
    if !x.is_sign_negative() {
        out.push(' ');
    }
    let _ = write!(out, "{x:.decimals$E}");
    // Rust writes `1.5E3`; Fortran writes a signed exponent of at least two digits.
    let Some(e) = out[start..].rfind('E').map(|i| start + i) else {
        return;
    };
    let Ok(exp) = out[e + 1..].parse::<i32>() else {
        return;
    };
    out.truncate(e + 1);
    let sign = if exp < 0 { '-' } else { '+' };
    let _ = write!(out, "{sign}{:02}", exp.unsigned_abs());
}

/// Writes an OpenFAST text .out file in OpenFAST's own layout (reference 4.2), so that readers
/// that count lines find everything where OpenFAST puts it: line 1 blank, line 2 "Predictions
/// were generated ... using drivelanes", line 3 " linked with ...", line 4 blank, line 5
/// "Description from the FAST input file: `description`", line 6 blank, line 7 the channel
/// names from `Time`, line 8 the units in parentheses from `(s)` (`(-)` for none), each
/// tab-separated and padded to OpenFAST's 10 characters (never cut), then one row per time.
/// Channels are `(name, unit, values)`. The date OpenFAST puts on line 2 is left out, so that
/// the same study writes the same file.
///
pub fn write_openfast_out(
    path: &Path,
    description: &str,
    time_s: &[f64],
    channels: &[(&str, &str, &[f64])],
) -> Result<()> {
    validate(path, description, time_s, channels)?;
    complete_or_nothing(path, |partial| {
        write_out_body(partial, description, time_s, channels)
    })
}

/// Writes `path` through `write` into `path.partial`, renamed to `path` once complete; on
/// failure the partial file is removed, so that no torn file looks like a result.
fn complete_or_nothing(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let Some(file_name) = path.file_name() else {
        return Err(Error::output(path, "the path has no file name"));
    };
    let mut partial_name = file_name.to_os_string();
    partial_name.push(".partial");
    let partial = path.with_file_name(partial_name);
    let written = write(&partial)
        .and_then(|()| std::fs::rename(&partial, path).map_err(|e| Error::output(path, e)));
    if written.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    written
}

/// What both writers refuse: what `read_series` would refuse back (a time step that is not
/// uniform, values that are not finite), names or units that would not split back, a channel of
/// the wrong length.
fn validate(
    path: &Path,
    description: &str,
    time_s: &[f64],
    channels: &[(&str, &str, &[f64])],
) -> Result<()> {
    let bad = |m: String| Error::output(path, m);
    if let Some((k, m)) = time_problem(time_s) {
        return Err(bad(format!("{m} (at sample {k})")));
    }
    if description.contains(['\n', '\r']) {
        return Err(bad("the description must be a single line".into()));
    }
    for (name, unit, values) in channels {
        if name.is_empty() || name.contains(char::is_whitespace) {
            return Err(bad(format!(
                "the channel name `{name}` is empty or holds white space, which splits it when \
                 read back"
            )));
        }
        if name.eq_ignore_ascii_case("time") {
            return Err(bad(
                "a channel is named `Time`; time is written from the time series".into(),
            ));
        }
        if unit.is_empty() || unit.contains(char::is_whitespace) || unit.contains(['(', ')']) {
            return Err(bad(format!(
                "the unit `{unit}` of {name} is empty or holds white space or a parenthesis \
                 (OpenFAST writes `kN-m`, and `-` for none)"
            )));
        }
        if values.len() != time_s.len() {
            return Err(bad(format!(
                "channel {name} has {} values for {} times",
                values.len(),
                time_s.len()
            )));
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!(
                "channel {name} is {} at t = {} s; only finite values are written",
                values[k], time_s[k]
            )));
        }
    }
    Ok(())
}

fn write_out_body(
    partial: &Path,
    description: &str,
    time_s: &[f64],
    channels: &[(&str, &str, &[f64])],
) -> Result<()> {
    let io = |e: std::io::Error| Error::output(partial, e);
    let mut w = BufWriter::new(File::create(partial).map_err(io)?);
    let mut line = String::new();
    let _ = writeln!(
        line,
        "\nPredictions were generated using drivelanes {}, a drivetrain model in the decoupled \
         method (not OpenFAST)",
        env!("CARGO_PKG_VERSION")
    );
    line.push_str(
        " linked with  no OpenFAST modules; channels in OpenFAST's names and units \
         where OpenFAST has them, in SI otherwise\n\n",
    );
    let _ = writeln!(
        line,
        "Description from the FAST input file: {description}\n"
    );
    // OpenFAST's A10 fields: padded to ten characters; a longer name is kept whole.
    let pad = |line: &mut String, field: &str| {
        let _ = write!(line, "{field:<10}");
    };
    pad(&mut line, "Time");
    for (name, _, _) in channels {
        line.push('\t');
        pad(&mut line, name);
    }
    line.push('\n');
    pad(&mut line, "(s)");
    for (_, unit, _) in channels {
        line.push('\t');
        pad(&mut line, &format!("({unit})"));
    }
    line.push('\n');
    w.write_all(line.as_bytes()).map_err(io)?;
    for (k, t) in time_s.iter().enumerate() {
        line.clear();
        // Sixteen digits for time: with eleven, t = 3600 s carries 1e-7 s of rounding, which
        // at a 1 ms step breaks the 1e-6 uniformity the reader demands.
        push_es(&mut line, *t, 15);
        for (_, _, values) in channels {
            line.push('\t');
            // Eleven significant digits: 5e-11 relative, far below any load's uncertainty.
            push_es(&mut line, values[k], 10);
        }
        line.push('\n');
        w.write_all(line.as_bytes()).map_err(io)?;
    }
    let file = w.into_inner().map_err(|e| io(e.into_error()))?;
    // On disk before the rename, so a crash cannot leave a complete-looking empty file.
    file.sync_all().map_err(io)
}

// ---------------------------------------------------------------------------------------------
// Writing OpenFAST binary files

/// OpenFAST's int16 packing range (NWTC_IO `WrBinFAST`): IntMin, IntMax.
const INT_MIN: f64 = -32768.0;
const INT_MAX: f64 = 32767.0;

/// Writes an OpenFAST binary .outb in OpenFAST's layout (reference 4.3): each channel packed to
/// int16 over its own range, as OpenFAST's `WrBinFAST` packs it (ColScl = 65535 / (max - min),
/// 1 for a constant channel, ColOff = -32768 - ColScl min, both f32; value = NINT(ColScl x +
/// ColOff)), so that a channel is resolved to (max - min) / 65535; time as its first value and
/// step. FileID 2 (names and units in 10 characters) where every name and unit fits, else
/// FileID 4, whose header gives the name length, so that no name is cut. The same checks as
/// `write_openfast_out`, and the same `.partial` then rename.
pub fn write_openfast_outb(
    path: &Path,
    description: &str,
    time_s: &[f64],
    channels: &[(&str, &str, &[f64])],
) -> Result<()> {
    validate(path, description, time_s, channels)?;
    let bad = |m: String| Error::output(path, m);
    if !description.is_ascii() {
        return Err(bad("the description must be ASCII in a binary .outb".into()));
    }
    let labels = |f: &dyn Fn(&(&str, &str, &[f64])) -> String| -> Vec<String> {
        channels.iter().map(f).collect()
    };
    let names: Vec<String> = std::iter::once("Time".to_string())
        .chain(labels(&|c| c.0.to_string()))
        .collect();
    let units: Vec<String> = std::iter::once("(s)".to_string())
        .chain(labels(&|c| format!("({})", c.1)))
        .collect();
    if names.iter().chain(&units).any(|n| !n.is_ascii()) {
        return Err(bad(
            "channel names and units must be ASCII in a binary .outb".into(),
        ));
    }
    let longest = names
        .iter()
        .chain(&units)
        .map(String::len)
        .max()
        .unwrap_or(0);
    let (file_id, name_len) = if longest <= 10 {
        (2i16, 10)
    } else {
        (4i16, longest)
    };
    let nt = time_s.len();
    let mut b: Vec<u8> = Vec::with_capacity(64 + 2 * nt * channels.len());
    b.extend(file_id.to_le_bytes());
    if file_id == 4 {
        b.extend((name_len as i16).to_le_bytes());
    }
    b.extend((channels.len() as i32).to_le_bytes());
    b.extend((nt as i32).to_le_bytes());
    let dt = (time_s[nt - 1] - time_s[0]) / (nt - 1) as f64;
    b.extend(time_s[0].to_le_bytes());
    b.extend(dt.to_le_bytes());
    let (scl, off): (Vec<f32>, Vec<f32>) = channels
        .iter()
        .map(|(_, _, v)| {
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let scl = if hi > lo {
                ((INT_MAX - INT_MIN) / (hi - lo)) as f32
            } else {
                1.0
            };
            (scl, (INT_MIN - f64::from(scl) * lo) as f32)
        })
        .unzip();
    scl.iter().for_each(|x| b.extend(x.to_le_bytes()));
    off.iter().for_each(|x| b.extend(x.to_le_bytes()));
    b.extend((description.len() as i32).to_le_bytes());
    b.extend(description.as_bytes());
    for label in names.iter().chain(&units) {
        b.extend(format!("{label:<name_len$}").as_bytes());
    }
    for k in 0..nt {
        for (c, (_, _, v)) in channels.iter().enumerate() {
            let packed = (f64::from(scl[c]) * v[k] + f64::from(off[c])).clamp(INT_MIN, INT_MAX);
            // NINT: half away from zero, as f64::round.
            b.extend((packed.round() as i16).to_le_bytes());
        }
    }
    complete_or_nothing(path, |partial| {
        let io = |e: std::io::Error| Error::output(partial, e);
        let mut f = File::create(partial).map_err(io)?;
        f.write_all(&b).map_err(io)?;
        f.sync_all().map_err(io)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excitation::files::read_series;
    use crate::excitation::files::test_support::{rel, scratch};

    #[test]
    fn written_out_file_reads_back() {
        let dir = scratch("roundtrip");
        let path = dir.join("result.out");
        // Start far from zero with a small step: the time digits must keep the step uniform.
        let time: Vec<f64> = (0..400).map(|k| 3600.0 + k as f64 * 0.001).collect();
        let torque: Vec<f64> = time
            .iter()
            .map(|t| 4.2e6 * (1.0 + 0.1 * (7.0 * t).sin()))
            .collect();
        let speed: Vec<f64> = time.iter().map(|t| -1173.7 + 1e-3 * t.cos()).collect();
        let tiny: Vec<f64> = time.iter().map(|t| 3.3e-9 * (t * 13.0).sin()).collect();
        let zero = vec![0.0; time.len()];
        let chans: [(&str, &str, &[f64]); 4] = [
            ("RtAeroMxh", "N-m", &torque),
            ("GenSpeed", "rpm", &speed),
            ("Tiny", "kN-m", &tiny),
            ("Zero", "-", &zero),
        ];
        write_openfast_out(&path, "drivelanes round trip", &time, &chans).unwrap();
        assert!(!dir.join("result.out.partial").exists());

        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        // OpenFAST's own FASTOut.out, line by line: the same line holds the same thing.
        let fixture = std::fs::read_to_string(crate::excitation::files::test_support::fixture(
            "FASTOut.out",
        ))
        .unwrap();
        let theirs: Vec<&str> = fixture.lines().collect();
        for k in [0, 3, 5] {
            assert_eq!((lines[k], theirs[k]), ("", ""), "line {}", k + 1);
        }
        assert!(
            lines[1].starts_with("Predictions were generated")
                && lines[1].contains("using drivelanes")
        );
        assert!(theirs[1].starts_with("Predictions were generated"));
        assert!(lines[2].starts_with(" linked with ") && theirs[2].starts_with(" linked with "));
        let described = "Description from the FAST input file: ";
        assert_eq!(lines[4], format!("{described}drivelanes round trip"));
        assert!(theirs[4].starts_with(described));
        // Names and units as OpenFAST pads them: `Time      \tGenSpeed  `, `(s)       \t(rpm)     `.
        assert_eq!(&theirs[6][..21], "Time      \tGenSpeed  ");
        assert_eq!(&theirs[7][..21], "(s)       \t(rpm)     ");
        assert_eq!(
            lines[6],
            "Time      \tRtAeroMxh \tGenSpeed  \tTiny      \tZero      "
        );
        assert_eq!(
            lines[7],
            "(s)       \t(N-m)     \t(rpm)     \t(kN-m)    \t(-)       "
        );
        assert!(
            lines[8].starts_with(" 3.600000000000000E+03\t "),
            "{}",
            lines[8]
        );

        let s = read_series(&path).unwrap();
        assert_eq!(s.time_s.len(), 400);
        // The brief's bound; eleven significant digits give 5e-11 relative.
        for (t, r) in time.iter().zip(&s.time_s) {
            assert!(rel(*r, *t) < 1e-9);
        }
        for (name, unit, values) in chans {
            let c = s.channel(name).unwrap();
            assert_eq!(c.unit, unit);
            for (v, r) in values.iter().zip(&c.values) {
                assert!(
                    *v == 0.0 && *r == 0.0 || rel(*r, *v) < 1e-9,
                    "{name}: {v} read as {r}"
                );
            }
        }
        assert!(rel(s.dt_s(), 0.001) < 1e-9);
    }

    #[test]
    fn written_outb_reads_back_within_its_packing() {
        let dir = scratch("outb");
        let time: Vec<f64> = (0..500).map(|k| 12.0 + k as f64 * 0.002).collect();
        let torque: Vec<f64> = time
            .iter()
            .map(|t| 4.2e6 * (1.0 + 0.1 * (7.0 * t).sin()))
            .collect();
        let constant = vec![973.5; time.len()];
        for (name, file_id) in [("GenTq", 2i16), ("hss_mesh_force_n", 4)] {
            let path = dir.join(format!("{name}.outb"));
            let chans: [(&str, &str, &[f64]); 2] =
                [(name, "kN-m", &torque), ("Const", "-", &constant)];
            write_openfast_outb(&path, "drivelanes binary", &time, &chans).unwrap();
            let bytes = std::fs::read(&path).unwrap();
            assert_eq!(i16::from_le_bytes([bytes[0], bytes[1]]), file_id);
            let s = read_series(&path).unwrap();
            assert_eq!(s.time_s.len(), time.len());
            for (a, b) in s.time_s.iter().zip(&time) {
                assert!((a - b).abs() < 1e-12, "{a} against {b}");
            }
            let c = s.channel(name).unwrap();
            assert_eq!(c.unit, "kN-m");
            // Half a packing level, (max - min) / 65535 / 2, and f32 scale and offset: 1e-6
            // of the values.
            let (lo, hi) = (3.78e6, 4.62e6);
            let level = (hi - lo) / 65535.0;
            for (r, v) in c.values.iter().zip(&torque) {
                assert!(
                    (r - v).abs() <= 0.5 * level + 1e-6 * v.abs(),
                    "{name}: {v} as {r}"
                );
            }
            // A constant channel keeps its value (ColScl = 1).
            for r in &s.channel("Const").unwrap().values {
                assert!((r - 973.5).abs() < 1e-3, "{r}");
            }
        }
    }

    #[test]
    fn writer_refuses_what_the_reader_would_refuse() {
        let dir = scratch("refuse");
        let path = dir.join("bad.out");
        let time = [0.0, 0.1, 0.2];
        let e = |chans: &[(&str, &str, &[f64])], time: &[f64]| {
            write_openfast_out(&path, "x", time, chans)
                .unwrap_err()
                .to_string()
        };
        assert!(e(&[("A", "-", &[1.0, 2.0][..])], &time).contains("2 values for 3 times"));
        assert!(e(&[("A B", "-", &[1.0; 3][..])], &time).contains("white space"));
        assert!(e(&[("A", "kN m", &[1.0; 3][..])], &time).contains("white space"));
        assert!(e(&[("A", "-", &[1.0, f64::NAN, 3.0][..])], &time).contains("NaN at t = 0.1 s"));
        assert!(e(&[("A", "-", &[1.0; 3][..])], &[0.0, 0.1, 0.3]).contains("not uniform"));
        assert!(!path.exists() && !dir.join("bad.out.partial").exists());
    }
}
